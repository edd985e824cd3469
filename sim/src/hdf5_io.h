#pragma once
// Thin helpers over the HDF5 C++ API for the MoGaze files. Every failure throws
// std::runtime_error naming the file, the object and what was expected vs found.

#include <H5Cpp.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace intentsim::sim::h5 {

using MatrixRM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// An HDF5 call that failed for want of memory (under `ulimit -v` a valid file's H5Dread): the
/// commands report it as out of memory with a hint, exit 1. what() names the file and dataset.
class OutOfMemory : public std::bad_alloc {
 public:
  explicit OutOfMemory(const std::string& where);
  const char* what() const noexcept override { return what_; }

 private:
  char what_[320];
};

/// Throws OutOfMemory naming `where` when the last HDF5 call that failed on this thread failed
/// to allocate memory (HDF5's error stack, noted when the call failed); else returns. Called
/// where an H5::Exception is turned into an error message, before the message.
void ThrowIfOutOfMemory(const std::string& where);

/// Throws OutOfMemory naming `path` when the process runs under a finite address-space limit
/// with less than 16 MB to spare: HDF5 opening a file then wrote through a failed allocation
/// (SIGSEGV). Called before every file HDF5 opens or creates.
void CheckOpenHeadroom(const std::string& path);

/// Opens `path` read-only; throws when missing or not HDF5.
H5::H5File OpenRead(const std::string& path);
/// An HDF5 file built in memory (HDF5's core driver) and written to disk by WriteToDisk. HDF5
/// reports a full disk only from destructors that swallow the error, and a file it failed to close
/// crashes the library at exit, so the disk writes are done by us. The values of the large
/// datasets (CreateMatrix) do not pass through HDF5 at all: HDF5 only reserves their place in the
/// file, and WriteToDisk writes them there straight from the caller's memory.
class MemoryFile {
 public:
  /// Metadata (object headers, attributes, a group's index) goes into blocks of this size. One
  /// block, placed before the first dataset's values, holds all of a MoGaze file's, so the core
  /// driver's memory never reaches over the values (it would have to zero-fill them).
  static constexpr hsize_t kMetadataBlock = 64 * 1024;
  /// HDF5's default, for files without CreateMatrix datasets.
  static constexpr hsize_t kSmallMetadataBlock = 2048;

  /// Creates the file for `path` in memory; nothing is on disk until WriteToDisk.
  explicit MemoryFile(std::string path, hsize_t metadata_block = kMetadataBlock);
  ~MemoryFile();
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  H5::H5File& file() { return file_; }

  /// Creates a 2-D float64 dataset of `rows` x `cols` values, row-major in `data`, which must stay
  /// valid and unchanged until WriteToDisk.
  H5::DataSet CreateMatrix(H5::H5Location& where, const std::string& name, const double* data,
                           hsize_t rows, hsize_t cols);

  /// Closes the file (and every object of it still open) and writes it to the path. Throws
  /// std::runtime_error naming the path and the reason (e.g. "No space left on device"); a
  /// partial file is removed.
  void WriteToDisk();

  /// Whether WriteToDisk may write around the kernel's page cache (O_DIRECT, where the file
  /// system takes it; on by default unless the environment variable INTENTSIM_DIRECT_WRITES is
  /// 0). The file's bytes are the same either way.
  void set_direct_writes(bool direct) { direct_writes_ = direct; }
  bool direct_writes() const { return direct_writes_; }

 private:
  struct Image;  // the core driver's memory, managed through HDF5's file image callbacks

  struct Values {
    haddr_t offset;  // in the file
    const double* data;
    size_t bytes;
  };
  std::string path_;
  std::unique_ptr<Image> image_;  // outlives file_, whose closing hands the memory back
  H5::H5File file_;
  std::vector<Values> values_;
  bool direct_writes_;
};

/// Bytes that lie at `offset` of a file being written.
struct FilePiece {
  std::uint64_t offset;
  const unsigned char* data;
  size_t size;
};

/// O_DIRECT's alignment of the buffer, the file offsets and the lengths (the logical block of
/// every common disk and file system divides it), and WriteStaged's buffer size.
inline constexpr size_t kDirectAlign = 4096;
inline constexpr size_t kStageBytes = size_t{4} << 20;

/// Writes a file of `end` bytes to `fd` from offset 0: the first `image_size` bytes of `image`,
/// `pieces` over them (ascending, not overlapping, within `end`), zeros elsewhere. The bytes pass
/// through an aligned staging buffer of kStageBytes, so that `fd` may have been opened with
/// O_DIRECT: the kernel then takes them from the buffer to the disk instead of copying them into
/// its page cache first (that copy was 16 % of the time of `intentsim generate`,
/// docs/benchmarks.md). Direct writes are whole aligned blocks, the last one padded with zeros
/// past `end` (the caller cuts the file to `end`). Where a direct write fails (EINVAL: an
/// alignment the device does not take; a file size limit the padding crosses), O_DIRECT is
/// cleared and that chunk and the rest are written through the page cache. False with errno set
/// on failure.
bool WriteStaged(int fd, const unsigned char* image, size_t image_size,
                 const std::vector<FilePiece>& pieces, std::uint64_t end);

/// Opens a 2-D floating-point dataset with at least one row and returns its shape. `cols` =
/// required column count, or -1 for any; `min_cols` the minimum when cols is -1.
H5::DataSet OpenMatrix(const H5::H5File& file, const std::string& file_name,
                       const std::string& name, int cols, int min_cols, hsize_t* rows_out,
                       hsize_t* cols_out);
/// Reads all of `dataset` as doubles into `data`, which holds `count` values (on huge pages where
/// the kernel offers them). Throws std::runtime_error naming `where` when the dataset holds
/// another number of values or HDF5 cannot read them.
void ReadValues(const H5::DataSet& dataset, double* data, std::size_t count,
                const std::string& where);

/// Reads rows [start, start + count) of a 2-D dataset of `cols` columns (OpenMatrix's) as doubles
/// into `data` (count x cols, row-major): an HDF5 hyperslab, so only those rows are read. Throws
/// std::runtime_error naming `where` when the rows lie outside the dataset or HDF5 cannot read
/// them.
void ReadRows(const H5::DataSet& dataset, hsize_t start, hsize_t count, hsize_t cols, double* data,
              const std::string& where);

/// Reads a 2-D floating-point dataset (OpenMatrix's checks) as doubles into a row-major Eigen
/// matrix of type `Matrix`, without an intermediate copy. A matrix type with a fixed column
/// count requires `cols` to be that count.
template <typename Matrix = MatrixRM>
Matrix ReadMatrix(const H5::H5File& file, const std::string& file_name, const std::string& name,
                  int cols, int min_cols = 1) {
  static_assert(Matrix::IsRowMajor && Matrix::ColsAtCompileTime != 1, "a row-major matrix");
  if constexpr (Matrix::ColsAtCompileTime != Eigen::Dynamic) {
    if (cols != Matrix::ColsAtCompileTime) {
      throw std::invalid_argument("h5::ReadMatrix: cols = " + std::to_string(cols) +
                                  " for a matrix type of " +
                                  std::to_string(Matrix::ColsAtCompileTime) + " columns");
    }
  }
  hsize_t rows = 0, columns = 0;
  const H5::DataSet ds = OpenMatrix(file, file_name, name, cols, min_cols, &rows, &columns);
  Matrix m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(columns));
  ReadValues(ds, m.data(), static_cast<std::size_t>(m.size()), file_name + ", dataset " + name);
  return m;
}

/// Dataset creation properties without object modification times, so the same content gives the
/// same bytes (HDF5 stamps datasets and groups with the time by default).
H5::DSetCreatPropList UntimedDataset();
/// Creates group `name` without modification times.
H5::Group CreateUntimedGroup(H5::H5Location& where, const std::string& name);

/// A string array attribute stored as fixed- or variable-length strings.
std::vector<std::string> ReadStringsAttr(const H5::H5Object& obj, const std::string& where,
                                         const std::string& name);
std::vector<double> ReadDoublesAttr(const H5::H5Object& obj, const std::string& where,
                                    const std::string& name);
bool HasAttr(const H5::H5Object& obj, const std::string& name);
/// Reads a scalar string attribute (fixed or variable length).
std::string ReadStringAttr(const H5::H5Object& obj, const std::string& where,
                           const std::string& name);

/// Writes a 1-D array of fixed-length ASCII strings (S<longest>).
void WriteStringsAttr(H5::H5Object& obj, const std::string& name,
                      const std::vector<std::string>& values);
/// Writes a 1-D array of variable-length UTF-8 strings (what h5py writes for a list of str).
void WriteVarStringsAttr(H5::H5Object& obj, const std::string& name,
                         const std::vector<std::string>& values);
void WriteDoublesAttr(H5::H5Object& obj, const std::string& name,
                      const std::vector<double>& values);
void WriteInt64Attr(H5::H5Object& obj, const std::string& name, long long value);
/// Writes a scalar fixed-length UTF-8 string (a variable-length one would put a global heap after
/// the dataset's values, see MemoryFile).
void WriteStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value);

}  // namespace intentsim::sim::h5
