#include "hdf5_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "address_space.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/sim/huge_pages.h"

namespace intentsim::sim::h5 {
namespace {

// Whether the last HDF5 call that failed on this thread failed to allocate memory (its error
// stack names the "resource unavailable" class or a failed allocation). HDF5 clears the stack
// at the next call (closing the objects the failed read left), so it is noted when the call
// fails, by the error handler below.
thread_local bool last_failure_was_memory = false;

herr_t NoteAllocationFailure(unsigned /*n*/, const H5E_error2_t* entry, void* /*data*/) {
  if (entry->maj_num == H5E_RESOURCE || entry->min_num == H5E_CANTALLOC ||
      entry->min_num == H5E_NOSPACE) {
    last_failure_was_memory = true;
  }
  return 0;
}

// Called by HDF5 when one of its calls fails, in place of printing the error stack (we report
// through exceptions): notes whether it was out of memory.
herr_t OnHdf5Failure(hid_t stack, void* /*data*/) {
  last_failure_was_memory = false;
  H5Ewalk2(stack, H5E_WALK_DOWNWARD, NoteAllocationFailure, nullptr);
  return 0;
}

// The handler is per thread in a thread-safe HDF5, so every thread that opens a file sets it.
void QuietThisThread() {
  thread_local const bool quiet = [] {
    H5Eset_auto2(H5E_DEFAULT, OnHdf5Failure, nullptr);
    // Back to silence before HDF5 closes itself at exit (its atexit handler, registered before
    // this one, runs after it): a handler that walks the stack while the library closes kept
    // it from closing ("HDF5: infinite loop closing library" after any failed open).
    static const bool restore = [] {
      return std::atexit([] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }) == 0;
    }();
    static_cast<void>(restore);
    return true;
  }();
  static_cast<void>(quiet);
}

// Whether MemoryFile writes around the page cache by default: yes, unless the environment
// variable INTENTSIM_DIRECT_WRITES is 0.
bool DirectWritesByDefault() {
  const char* v = std::getenv("INTENTSIM_DIRECT_WRITES");
  return v == nullptr || std::string(v) != "0";
}

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  ThrowIfOutOfMemory(where);
  throw std::runtime_error(where + ": " + what);
}

std::vector<std::string> ReadStrings(const H5::Attribute& attr, const std::string& where) {
  H5::DataType type = attr.getDataType();
  if (type.getClass() != H5T_STRING) Fail(where, "expected strings, found another type");
  H5::StrType str_type = attr.getStrType();
  H5::DataSpace space = attr.getSpace();
  const hssize_t n = space.getSimpleExtentNpoints();
  std::vector<std::string> out;
  if (str_type.isVariableStr()) {
    std::vector<char*> raw(n, nullptr);
    H5::StrType mem(H5::PredType::C_S1, H5T_VARIABLE);
    mem.setCset(str_type.getCset());
    attr.read(mem, raw.data());
    for (char* s : raw) out.emplace_back(s ? s : "");
    H5Dvlen_reclaim(mem.getId(), space.getId(), H5P_DEFAULT, raw.data());
  } else {
    const size_t len = str_type.getSize();
    std::vector<char> buf(len * n);
    attr.read(str_type, buf.data());
    for (hssize_t i = 0; i < n; ++i) {
      const char* s = buf.data() + i * len;
      out.emplace_back(s, strnlen(s, len));
    }
  }
  return out;
}

}  // namespace

OutOfMemory::OutOfMemory(const std::string& where) {
  std::snprintf(what_, sizeof(what_), "HDF5 could not allocate memory for %s", where.c_str());
}

void CheckOpenHeadroom(const std::string& path) {
  // HDF5 writes through a failed allocation while it opens a file (H5AC_create under H5Fopen:
  // SIGSEGV at ulimit -v 360000, a few MB short); a file is opened with 16 MB to spare.
  constexpr std::size_t kOpenHeadroomBytes = 16 * kMiB;
  const auto headroom = ReadAddressSpace().headroom_bytes();
  if (headroom && *headroom < kOpenHeadroomBytes) {
    throw OutOfMemory(path + " (opening a file needs about 16 MB of address space, " +
                      std::to_string(*headroom / kMiB) + " MB left under the limit of ulimit -v)");
  }
}

void ThrowIfOutOfMemory(const std::string& where) {
  if (!last_failure_was_memory) return;
  last_failure_was_memory = false;
  throw OutOfMemory(where);
}

H5::H5File OpenRead(const std::string& path) {
  QuietThisThread();
  if (!std::filesystem::exists(path)) Fail(path, "file not found");
  // No FIFO (HDF5's open would block on it), device or folder; no absurd size.
  predictor::CheckInputFile("recording file", path, predictor::kMaxRecordingFileBytes);
  CheckOpenHeadroom(path);
  try {
    return H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    Fail(path, "not a readable HDF5 file");
  }
}

// The core driver's memory, allocated and released through HDF5's file image callbacks so that
// closing the file hands it to us instead of freeing it.
struct MemoryFile::Image {
  void* mem = nullptr;
  size_t size = 0;
  bool closed = false;  // HDF5 has handed `mem` over (closed the file)

  ~Image() {
    if (closed) std::free(mem);
  }

  // In-memory file access: the core driver growing by kMetadataBlock (for either block size),
  // metadata in blocks of `metadata_block`, this Image's callbacks.
  H5::FileAccPropList AccessProps(hsize_t metadata_block) {
    H5::FileAccPropList props;
    props.setCore(kMetadataBlock, /*backing_store=*/false);
    H5FD_file_image_callbacks_t callbacks{&Malloc,    &Memcpy,    &Realloc, &Free,
                                          &CopyUdata, &FreeUdata, this};
    // Closing the file closes its open objects too, so it really closes (and hands the memory
    // over).
    if (H5Pset_meta_block_size(props.getId(), metadata_block) < 0 ||
        H5Pset_fclose_degree(props.getId(), H5F_CLOSE_STRONG) < 0 ||
        H5Pset_file_image_callbacks(props.getId(), &callbacks) < 0) {
      throw std::runtime_error("HDF5 refused the in-memory file settings");
    }
    return props;
  }

  // A new file starts without memory and grows by Realloc; Malloc would only serve opening an
  // existing image, which a MemoryFile never does.
  static void* Malloc(size_t size, H5FD_file_image_op_t, void* udata) {
    if (static_cast<Image*>(udata)->mem != nullptr) return nullptr;
    return Realloc(nullptr, size, H5FD_FILE_IMAGE_OP_FILE_RESIZE, udata);
  }
  static void* Memcpy(void* dest, const void* src, size_t size, H5FD_file_image_op_t, void*) {
    return std::memcpy(dest, src, size);
  }
  static void* Realloc(void* ptr, size_t size, H5FD_file_image_op_t, void* udata) {
    Image* image = static_cast<Image*>(udata);
    void* grown = std::realloc(ptr, size);
    if (grown == nullptr) return nullptr;  // HDF5 keeps `ptr` and reports the failure
    image->mem = grown;
    image->size = size;
    return grown;
  }
  static herr_t Free(void* ptr, H5FD_file_image_op_t op, void* udata) {
    Image* image = static_cast<Image*>(udata);
    if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE && ptr == image->mem) {
      image->closed = true;  // kept for WriteToDisk; ~Image frees it
    } else {
      std::free(ptr);
    }
    return 0;
  }
  // One Image per file: the copies HDF5 makes of the property list share it.
  static void* CopyUdata(void* udata) { return udata; }
  static herr_t FreeUdata(void*) { return 0; }
};

namespace {

// Writes `size` bytes at `offset` of `fd`; false with errno set on failure.
bool WriteAt(int fd, const unsigned char* data, size_t size, off_t offset) {
  while (size > 0) {
    const ssize_t n = ::pwrite(fd, data, size, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
    offset += n;
  }
  return true;
}

}  // namespace

bool WriteStaged(int fd, const unsigned char* image, size_t image_size,
                 const std::vector<FilePiece>& pieces, std::uint64_t end) {
  struct FreeAligned {
    void operator()(unsigned char* p) const { std::free(p); }
  };
  const std::unique_ptr<unsigned char, FreeAligned> stage(
      static_cast<unsigned char*>(std::aligned_alloc(kDirectAlign, kStageBytes)));
  if (!stage) {
    errno = ENOMEM;
    return false;
  }
  const int flags = ::fcntl(fd, F_GETFL);
  bool direct = flags >= 0 && (flags & O_DIRECT) != 0;
  size_t k = 0;  // the first piece not yet wholly staged
  for (std::uint64_t chunk = 0; chunk < end; chunk += kStageBytes) {
    const std::uint64_t chunk_end = std::min<std::uint64_t>(end, chunk + kStageBytes);
    std::uint64_t pos = chunk;  // file bytes chunk..pos are staged, at stage[0..pos - chunk)
    // The image's bytes, or zeros past it, up to file byte `to`.
    auto fill = [&](std::uint64_t to) {
      if (pos < image_size && pos < to) {
        const std::uint64_t n = std::min<std::uint64_t>(to, image_size) - pos;
        std::memcpy(stage.get() + (pos - chunk), image + pos, n);
        pos += n;
      }
      if (pos < to) std::memset(stage.get() + (pos - chunk), 0, to - pos);
      pos = std::max(pos, to);
    };
    for (; k < pieces.size() && pieces[k].offset < chunk_end; ++k) {
      const FilePiece& p = pieces[k];
      const std::uint64_t from = std::max(p.offset, pos);
      const std::uint64_t to = std::min(p.offset + p.size, chunk_end);
      fill(from);
      std::memcpy(stage.get() + (from - chunk), p.data + (from - p.offset), to - from);
      pos = to;
      if (to < p.offset + p.size) break;  // the piece goes on in the next chunk
    }
    const size_t length = static_cast<size_t>(chunk_end - chunk);
    fill(chunk_end);
    if (direct) {
      // Past `end` the last block is padded with zeros, cut off by the caller's ftruncate.
      const size_t padded = (length + kDirectAlign - 1) / kDirectAlign * kDirectAlign;
      std::memset(stage.get() + length, 0, padded - length);
      if (WriteAt(fd, stage.get(), padded, static_cast<off_t>(chunk))) continue;
      // Refused (an alignment the device does not take, or cut short by a limit the padding
      // crosses): this chunk and the rest through the page cache, where a real failure (a full
      // disk) fails again and reports itself.
      direct = false;
      if (::fcntl(fd, F_SETFL, flags & ~O_DIRECT) != 0) return false;
    }
    if (!WriteAt(fd, stage.get(), length, static_cast<off_t>(chunk))) return false;
  }
  return true;
}

MemoryFile::MemoryFile(std::string path, hsize_t metadata_block)
    : path_(std::move(path)), image_(new Image), direct_writes_(DirectWritesByDefault()) {
  QuietThisThread();
  CheckOpenHeadroom(path_);
  try {
    file_ = H5::H5File(path_, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT,
                       image_->AccessProps(metadata_block));
  } catch (const H5::Exception& e) {
    Fail(path_, "cannot create the file in memory (" + e.getDetailMsg() + ")");
  }
}

MemoryFile::~MemoryFile() {
  try {
    file_.close();
  } catch (const H5::Exception&) {
    // Nothing to report from a destructor.
  }
  // A file HDF5 failed to close may still call back into its Image (at library shutdown at the
  // latest): that Image must outlive us, so it is left to the process.
  if (!image_->closed) static_cast<void>(image_.release());
}

H5::DataSet MemoryFile::CreateMatrix(H5::H5Location& where, const std::string& name,
                                     const double* data, hsize_t rows, hsize_t cols) {
  static_assert(std::endian::native == std::endian::little,
                "the values are written as they lie in memory, as IEEE float64 little-endian");
  hsize_t dims[2] = {rows, cols};
  H5::DataSpace space(2, dims);
  H5::DSetCreatPropList props = UntimedDataset();
  // The values' place is reserved now and never filled by HDF5: WriteToDisk writes them.
  if (H5Pset_alloc_time(props.getId(), H5D_ALLOC_TIME_EARLY) < 0 ||
      H5Pset_fill_time(props.getId(), H5D_FILL_TIME_NEVER) < 0) {
    Fail(path_ + ", dataset " + name, "HDF5 refused the allocation settings");
  }
  H5::DataSet ds = where.createDataSet(name, H5::PredType::IEEE_F64LE, space, props);
  const size_t bytes = static_cast<size_t>(rows * cols) * sizeof(double);
  if (bytes > 0) {
    const haddr_t offset = H5Dget_offset(ds.getId());
    if (offset == HADDR_UNDEF) Fail(path_ + ", dataset " + name, "HDF5 reserved no place for it");
    values_.push_back({offset, data, bytes});
  }
  return ds;
}

void MemoryFile::WriteToDisk() {
  try {
    file_.close();
  } catch (const H5::Exception& e) {
    Fail(path_, "HDF5 could not finish the file (" + e.getDetailMsg() + ")");
  }
  if (!image_->closed) Fail(path_, "HDF5 did not release the file it built in memory");
  const auto* image = static_cast<const unsigned char*>(image_->mem);
  // Version 0/1 superblock (what HDF5 writes by default), 8-byte addresses: the consistency
  // flags (bytes 20-23), the v1 B-tree K (v1 only), then the base, free-space and end-of-file
  // addresses.
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (image == nullptr || image_->size < 64 ||
      std::memcmp(image, kSignature, sizeof kSignature) != 0 || image[8] > 1 || image[13] != 8) {
    Fail(path_, "the HDF5 core driver's memory is not a version 0/1 superblock as expected");
  }
  auto address = [&](size_t at) {
    std::uint64_t a = 0;
    for (int i = 7; i >= 0; --i) a = (a << 8) | image[at + i];
    return a;
  };
  const size_t base_at = image[8] == 0 ? 24 : 28;
  const std::uint64_t base = address(base_at), end = address(base_at + 16);
  static_assert(sizeof(off_t) == 8, "file offsets of 64 bits");
  if (base != 0 || end < 64 || end >= (std::uint64_t{1} << 62)) {
    Fail(path_, "the HDF5 superblock gives base address " + std::to_string(base) +
                    " and end of file " + std::to_string(end) + " (expected 0 and a length)");
  }
  std::array<unsigned char, 24> header{};
  std::memcpy(header.data(), image, header.size());
  // The memory's superblock may still say "open for writing"; the written file says closed.
  std::fill(header.begin() + 20, header.end(), 0);

  // The values over the place HDF5 reserved for them, in the file's order.
  std::vector<FilePiece> pieces{{0, header.data(), header.size()}};
  for (const Values& v : values_) {
    pieces.push_back({v.offset, reinterpret_cast<const unsigned char*>(v.data), v.bytes});
  }
  std::sort(pieces.begin(), pieces.end(),
            [](const FilePiece& a, const FilePiece& b) { return a.offset < b.offset; });
  for (size_t i = 0; i < pieces.size(); ++i) {
    const FilePiece& p = pieces[i];
    if (p.offset > end || p.size > end - p.offset) {
      Fail(path_, "a dataset's values lie past the end of the HDF5 file");
    }
    if (i + 1 < pieces.size() && p.offset + p.size > pieces[i + 1].offset) {
      Fail(path_, "two datasets' values overlap in the HDF5 file");
    }
  }

  // O_DIRECT where the file system takes it (WriteStaged); some refuse it at open (EINVAL).
  const int create = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
  int fd = ::open(path_.c_str(), create | (direct_writes_ ? O_DIRECT : 0), 0666);
  if (fd < 0 && errno == EINVAL && direct_writes_) fd = ::open(path_.c_str(), create, 0666);
  if (fd < 0) {
    Fail(path_, std::string("cannot create the file: ") + std::strerror(errno) +
                    " (is the folder writable?)");
  }
  // The metadata HDF5 built in memory, the values over it, the length HDF5 recorded (a gap the
  // metadata left at the end reads as zeros).
  bool wrote = WriteStaged(fd, image, std::min<size_t>(image_->size, end), pieces, end);
  wrote = wrote && ::ftruncate(fd, static_cast<off_t>(end)) == 0;
  const int write_errno = errno;
  if (::close(fd) != 0 || !wrote) {
    const int err = wrote ? errno : write_errno;
    std::remove(path_.c_str());
    Fail(path_, std::string("write failed: ") + std::strerror(err) +
                    (err == ENOMEM ? " (out of memory; hint: free memory or raise ulimit -v)"
                                   : " (disk full or over the file size limit?)"));
  }
}

H5::DataSet OpenMatrix(const H5::H5File& file, const std::string& file_name,
                       const std::string& name, int cols, int min_cols, hsize_t* rows_out,
                       hsize_t* cols_out) {
  const std::string where = file_name + ", dataset " + name;
  if (!file.nameExists(name)) Fail(where, "dataset missing");
  H5::DataSet ds;
  try {
    ds = file.openDataSet(name);
  } catch (const H5::Exception&) {
    Fail(where, "not a dataset");
  }
  if (ds.getTypeClass() != H5T_FLOAT) {
    Fail(where, "expected a floating-point dataset, found another dtype (class " +
                    std::to_string(static_cast<int>(ds.getTypeClass())) + ")");
  }
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank != 2) Fail(where, "expected 2 dimensions, found " + std::to_string(rank));
  hsize_t dims[2];
  space.getSimpleExtentDims(dims);
  if (cols >= 0 && dims[1] != static_cast<hsize_t>(cols)) {
    Fail(where, "expected " + std::to_string(cols) + " columns, found " + std::to_string(dims[1]));
  }
  if (cols < 0 && dims[1] < static_cast<hsize_t>(min_cols)) {
    Fail(where, "expected at least " + std::to_string(min_cols) + " columns, found " +
                    std::to_string(dims[1]));
  }
  if (dims[0] == 0) Fail(where, "dataset has no rows");
  // The declared rows are checked against the bytes the file stores before anything is allocated:
  // a 7 MB file declaring 10^9 rows made the reader allocate 500 GB (std::bad_alloc). An
  // uncompressed dataset stores every value; a compressed one is allowed 1024 x its storage.
  const long double declared = static_cast<long double>(dims[0]) *
                               static_cast<long double>(dims[1]) *
                               static_cast<long double>(ds.getDataType().getSize());
  const hsize_t stored = ds.getStorageSize();
  const bool compressed = ds.getCreatePlist().getNfilters() > 0;
  if (declared > static_cast<long double>(stored) * (compressed ? 1024.0L : 1.0L)) {
    std::ostringstream text;
    text << "declares " << dims[0] << " rows of " << dims[1] << " values (" << std::fixed
         << std::setprecision(0) << declared << " bytes) but stores " << stored << " bytes"
         << (compressed ? " compressed" : "")
         << "; hint: the file is truncated or its row count is damaged";
    Fail(where, text.str());
  }
  *rows_out = dims[0];
  *cols_out = dims[1];
  return ds;
}

void ReadValues(const H5::DataSet& dataset, double* data, std::size_t count,
                const std::string& where) {
  try {
    const hssize_t values = dataset.getSpace().getSimpleExtentNpoints();
    if (values < 0 || static_cast<std::size_t>(values) != count) {
      Fail(where,
           "holds " + std::to_string(values) + " values, the buffer " + std::to_string(count));
    }
    AdviseHugePages(data, count * sizeof(double));
    dataset.read(data, H5::PredType::NATIVE_DOUBLE);
  } catch (const H5::Exception& e) {
    Fail(where, "HDF5 cannot read the values (" + e.getDetailMsg() + ")");
  }
}

void ReadRows(const H5::DataSet& dataset, hsize_t start, hsize_t count, hsize_t cols, double* data,
              const std::string& where) {
  try {
    H5::DataSpace file_space = dataset.getSpace();
    hsize_t dims[2] = {0, 0};
    if (file_space.getSimpleExtentNdims() != 2) Fail(where, "expected 2 dimensions");
    file_space.getSimpleExtentDims(dims);
    if (dims[1] != cols || start > dims[0] || count > dims[0] - start) {
      Fail(where, "rows [" + std::to_string(start) + ", " + std::to_string(start + count) +
                      ") of " + std::to_string(cols) + " columns outside its " +
                      std::to_string(dims[0]) + " x " + std::to_string(dims[1]));
    }
    if (count == 0) return;
    const hsize_t offset[2] = {start, 0};
    const hsize_t extent[2] = {count, cols};
    file_space.selectHyperslab(H5S_SELECT_SET, extent, offset);
    H5::DataSpace memory_space(2, extent);
    dataset.read(data, H5::PredType::NATIVE_DOUBLE, memory_space, file_space);
  } catch (const H5::Exception& e) {
    Fail(where, "HDF5 cannot read rows " + std::to_string(start) + " to " +
                    std::to_string(start + count) + " (" + e.getDetailMsg() + ")");
  }
}

H5::DSetCreatPropList UntimedDataset() {
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  return props;
}

H5::Group CreateUntimedGroup(H5::H5Location& where, const std::string& name) {
  const hid_t props = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(props, false);
  const hid_t id = H5Gcreate2(where.getId(), name.c_str(), H5P_DEFAULT, props, H5P_DEFAULT);
  H5Pclose(props);
  if (id < 0) Fail(name, "cannot create the group");
  H5::Group group(id);
  H5Gclose(id);  // the Group holds its own reference
  return group;
}

bool HasAttr(const H5::H5Object& obj, const std::string& name) { return obj.attrExists(name); }

std::vector<std::string> ReadStringsAttr(const H5::H5Object& obj, const std::string& where,
                                         const std::string& name) {
  const std::string w = where + ", attribute " + name;
  if (!obj.attrExists(name)) Fail(w, "attribute missing");
  return ReadStrings(obj.openAttribute(name), w);
}

std::string ReadStringAttr(const H5::H5Object& obj, const std::string& where,
                           const std::string& name) {
  auto v = ReadStringsAttr(obj, where, name);
  if (v.size() != 1) Fail(where + ", attribute " + name, "expected one string");
  return v[0];
}

std::vector<double> ReadDoublesAttr(const H5::H5Object& obj, const std::string& where,
                                    const std::string& name) {
  const std::string w = where + ", attribute " + name;
  if (!obj.attrExists(name)) Fail(w, "attribute missing");
  H5::Attribute attr = obj.openAttribute(name);
  const H5T_class_t cls = attr.getTypeClass();
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) Fail(w, "expected numbers, found another type");
  const hssize_t n = attr.getSpace().getSimpleExtentNpoints();
  std::vector<double> v(n);
  attr.read(H5::PredType::NATIVE_DOUBLE, v.data());
  return v;
}

void WriteStringsAttr(H5::H5Object& obj, const std::string& name,
                      const std::vector<std::string>& values) {
  size_t len = 1;
  for (const auto& s : values) len = std::max(len, s.size());
  std::vector<char> buf(len * values.size(), '\0');
  for (size_t i = 0; i < values.size(); ++i) {
    std::copy(values[i].begin(), values[i].end(), buf.begin() + i * len);
  }
  H5::StrType type(H5::PredType::C_S1, len);
  type.setStrpad(H5T_STR_NULLPAD);
  hsize_t dims[1] = {values.size()};
  H5::DataSpace space(1, dims);
  obj.createAttribute(name, type, space).write(type, buf.data());
}

void WriteVarStringsAttr(H5::H5Object& obj, const std::string& name,
                         const std::vector<std::string>& values) {
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  hsize_t dims[1] = {values.size()};
  H5::DataSpace space(1, dims);
  obj.createAttribute(name, type, space).write(type, ptrs.data());
}

void WriteDoublesAttr(H5::H5Object& obj, const std::string& name,
                      const std::vector<double>& values) {
  hsize_t dims[1] = {values.size()};
  H5::DataSpace space(1, dims);
  obj.createAttribute(name, H5::PredType::IEEE_F64LE, space)
      .write(H5::PredType::NATIVE_DOUBLE, values.data());
}

void WriteInt64Attr(H5::H5Object& obj, const std::string& name, long long value) {
  H5::DataSpace scalar(H5S_SCALAR);
  obj.createAttribute(name, H5::PredType::STD_I64LE, scalar)
      .write(H5::PredType::NATIVE_LLONG, &value);
}

void WriteStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, std::max<size_t>(1, value.size()));
  type.setStrpad(H5T_STR_NULLPAD);
  type.setCset(H5T_CSET_UTF8);
  std::vector<char> buf(type.getSize(), '\0');
  std::copy(value.begin(), value.end(), buf.begin());
  obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, buf.data());
}

}  // namespace intentsim::sim::h5
