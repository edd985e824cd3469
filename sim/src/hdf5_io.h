#pragma once
// Thin helpers over the HDF5 C++ API for the MoGaze files. Every failure throws
// std::runtime_error naming the file, the object and what was expected vs found.

#include <H5Cpp.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace intentsim::sim::h5 {

using MatrixRM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Opens `path` read-only; throws when missing or not HDF5.
H5::H5File OpenRead(const std::string& path);
/// Creates `path` for writing as a file in memory (HDF5's core driver): nothing is on disk until
/// WriteToDisk. HDF5 reports a full disk only from destructors that swallow the error, and a
/// file it failed to close crashes the library at exit, so the disk writes are done by us.
H5::H5File Create(const std::string& path);
/// Writes the in-memory file `file` (from Create) to `path` with checked writes. Throws
/// std::runtime_error naming `path` and the reason (e.g. "No space left on device"); a partial
/// file is removed.
void WriteToDisk(const H5::H5File& file, const std::string& path);

/// Reads a 2-D floating-point dataset as doubles. `cols` = required column count, or -1 for any;
/// `min_cols` the minimum when cols is -1.
MatrixRM ReadMatrix(const H5::H5File& file, const std::string& file_name, const std::string& name,
                    int cols, int min_cols = 1);
/// Dataset creation properties without object modification times, so the same content gives the
/// same bytes (HDF5 stamps datasets and groups with the time by default).
H5::DSetCreatPropList UntimedDataset();
/// Creates group `name` without modification times.
H5::Group CreateUntimedGroup(H5::H5Location& where, const std::string& name);
/// Writes a 2-D float64 dataset (rows x cols).
void WriteMatrix(H5::H5Location& where, const std::string& name, const double* data, hsize_t rows,
                 hsize_t cols);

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
void WriteStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value);

}  // namespace intentsim::sim::h5
