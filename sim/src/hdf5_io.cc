#include "hdf5_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace intentsim::sim::h5 {
namespace {

// The HDF5 library prints its own error stack by default; we report through exceptions.
struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
const QuietHdf5 kQuiet;

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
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

H5::H5File OpenRead(const std::string& path) {
  if (!std::filesystem::exists(path)) Fail(path, "file not found");
  try {
    return H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception&) {
    Fail(path, "not a readable HDF5 file");
  }
}

H5::H5File Create(const std::string& path) {
  try {
    H5::FileAccPropList in_memory;
    in_memory.setCore(1 << 20, /*backing_store=*/false);
    return H5::H5File(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, in_memory);
  } catch (const H5::Exception& e) {
    Fail(path, "cannot create the file in memory (" + e.getDetailMsg() + ")");
  }
}

void WriteToDisk(const H5::H5File& file, const std::string& path) {
  // The file's bytes are the core driver's memory up to the end of the allocated space; its
  // handle is that memory (HDF5's core driver hands out &mem), written without a copy.
  const unsigned char* image = nullptr;
  size_t size = 0;
  try {
    file.flush(H5F_SCOPE_GLOBAL);
    const ssize_t n = H5Fget_file_image(file.getId(), nullptr, 0);
    if (n <= 0) Fail(path, "HDF5 gave no file image");
    size = static_cast<size_t>(n);
    void* handle = nullptr;
    if (H5Fget_vfd_handle(file.getId(), H5P_DEFAULT, &handle) < 0 || handle == nullptr) {
      Fail(path, "HDF5 gave no handle to the file in memory");
    }
    image = *static_cast<const unsigned char* const*>(handle);
  } catch (const H5::Exception& e) {
    Fail(path, "HDF5 could not finish the file (" + e.getDetailMsg() + ")");
  }
  // The memory's superblock (version 0, as HDF5 writes by default) still says "open for
  // writing" in its file consistency flags (bytes 20-23); the written file says closed, as
  // H5Fget_file_image would.
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::array<unsigned char, 24> header{};
  if (image == nullptr || size < header.size() ||
      std::memcmp(image, kSignature, sizeof kSignature) != 0 || image[8] > 1) {
    Fail(path, "the HDF5 core driver's memory is not a version 0/1 superblock as expected");
  }
  std::memcpy(header.data(), image, header.size());
  std::fill(header.begin() + 20, header.end(), 0);
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (!out) {
    Fail(path, std::string("cannot create the file: ") + std::strerror(errno) +
                   " (is the folder writable?)");
  }
  const bool wrote =
      std::fwrite(header.data(), 1, header.size(), out) == header.size() &&
      std::fwrite(image + header.size(), 1, size - header.size(), out) == size - header.size() &&
      std::fflush(out) == 0;
  const int write_errno = errno;
  if (std::fclose(out) != 0 || !wrote) {
    const int err = wrote ? errno : write_errno;
    std::remove(path.c_str());
    Fail(path, std::string("write failed: ") + std::strerror(err) +
                   " (disk full or over the file size limit?)");
  }
}

MatrixRM ReadMatrix(const H5::H5File& file, const std::string& file_name, const std::string& name,
                    int cols, int min_cols) {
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
  MatrixRM m(dims[0], dims[1]);
  ds.read(m.data(), H5::PredType::NATIVE_DOUBLE);
  return m;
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

void WriteMatrix(H5::H5Location& where, const std::string& name, const double* data, hsize_t rows,
                 hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  H5::DataSpace space(2, dims);
  H5::DataSet ds = where.createDataSet(name, H5::PredType::IEEE_F64LE, space, UntimedDataset());
  ds.write(data, H5::PredType::NATIVE_DOUBLE);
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
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::DataSpace scalar(H5S_SCALAR);
  const char* p = value.c_str();
  obj.createAttribute(name, type, scalar).write(type, &p);
}

}  // namespace intentsim::sim::h5
