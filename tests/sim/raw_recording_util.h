#pragma once
// A writer of small recordings in the MoGaze layout, independent of the project's (the HDF5 C++
// API directly), for the tests of the reader and of the recording source.

#include <H5Cpp.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "angles.h"
#include "intentsim/sim/human_model.h"

namespace intentsim::sim {

/// The folder `name` under the tests' temporary folder, emptied.
std::filesystem::path FreshDir(const std::string& name);

/// Attribute `name` of `obj`: variable-length strings.
void VarStringsAttr(H5::H5Object& obj, const char* name, const std::vector<std::string>& v);
/// Attribute `name` of `obj`: fixed-length strings of 32 bytes.
void FixedStringsAttr(H5::H5Object& obj, const char* name, const std::vector<std::string>& v);
/// Data set `name` in `where` of `rows` x `cols` values (row-major `v`) stored as `type`.
H5::DataSet Matrix(H5::H5Location& where, const std::string& name, const std::vector<double>& v,
                   hsize_t rows, hsize_t cols, const H5::PredType& type = H5::PredType::IEEE_F64LE);

struct RawSegment {
  long long start, end;
  std::string label;
};

/// The layout of a small MoGaze recording: a person standing with a gaze straight ahead.
struct RawRecording {
  int human_rows = 40, object_rows = 41, gaze_rows = 41;
  bool fixed_length_description = true;
  bool write_gaze = true;
  std::vector<std::string> columns = HumanModel::MoGaze().column_names();
  std::vector<RawSegment> segments = {{0, 10, "null"},
                                      {10, 20, "cup_red"},
                                      {21, 25, "null"},
                                      {25, 30, "null"},
                                      {31, 40, "cup_red"}};
  double yaw = kPi / 2;  // base yaw: the person faces world +X
  int nan_joint_row = -1;
  int low_confidence_row = -1;
  /// The file's column c holds the model's column column_order[c] (empty: the model's order).
  std::vector<int> column_order;

  Eigen::Vector3d base() const { return {0.2, 0.5, 0.9}; }

  /// Writes the four files `name`_*.hdf5 and scene.xml into `dir`.
  void Write(const std::filesystem::path& dir, const std::string& name) const;
};

}  // namespace intentsim::sim
