// Fuzzes the MoGaze recording reader through the structure it validates: the fuzzer's bytes
// decide which files and datasets exist, their shapes and dtypes, the attribute values (NaN and
// infinity included), the segment ranges and label lengths, and scene.xml. Every file is written
// with the HDF5 C++ API, then read with ReadRecording and every frame is read through
// RecordingSource. Rejections are exceptions; anything else (a crash, a sanitizer report, a hang)
// is a bug.
#include <H5Cpp.h>
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "intentsim/sim/recording_source.h"

namespace {

namespace fs = std::filesystem;
using intentsim::sim::HumanModel;

double Value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 9)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -1e300;
    default:
      return in.ConsumeFloatingPointInRange<double>(-3.0, 3.0);
  }
}

const H5::PredType& DType(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      return H5::PredType::IEEE_F32LE;
    case 1:
      return H5::PredType::STD_I32LE;
    default:
      return H5::PredType::IEEE_F64LE;
  }
}

void Matrix(FuzzedDataProvider& in, H5::H5Location& where, const std::string& name, hsize_t rows,
            hsize_t cols) {
  std::vector<double> v(rows * cols);
  for (double& x : v) x = Value(in);
  hsize_t d[2] = {rows, cols};
  H5::DataSet ds = where.createDataSet(name, DType(in), H5::DataSpace(2, d));
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

void Strings(FuzzedDataProvider& in, H5::H5Object& obj, const char* name,
             std::vector<std::string> v) {
  // Damage a few names, sometimes drop one.
  const int damage = in.ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < damage && !v.empty(); ++i) {
    v[in.ConsumeIntegralInRange<size_t>(0, v.size() - 1)] = in.ConsumeRandomLengthString(40);
  }
  if (in.ConsumeBool() && !v.empty()) v.pop_back();
  const bool variable = in.ConsumeBool();
  hsize_t d[1] = {v.size()};
  if (variable) {
    std::vector<const char*> p;
    for (const auto& s : v) p.push_back(s.c_str());
    H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    obj.createAttribute(name, t, H5::DataSpace(1, d)).write(t, p.data());
  } else {
    const size_t len = in.ConsumeIntegralInRange<size_t>(1, 40);
    std::vector<char> buf(len * v.size(), 0);
    for (size_t i = 0; i < v.size(); ++i) {
      std::memcpy(&buf[i * len], v[i].data(), std::min(len, v[i].size()));
    }
    H5::StrType t(H5::PredType::C_S1, len);
    obj.createAttribute(name, t, H5::DataSpace(1, d)).write(t, buf.data());
  }
}

void Doubles(FuzzedDataProvider& in, H5::H5Object& obj, const char* name, size_t n) {
  std::vector<double> v(n);
  for (double& x : v) x = Value(in);
  hsize_t d[1] = {n};
  obj.createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(1, d))
      .write(H5::PredType::NATIVE_DOUBLE, v.data());
}

void WriteFiles(FuzzedDataProvider& in, const fs::path& dir) {
  const HumanModel& m = HumanModel::MoGaze();
  const std::string prefix = (dir / "p1_1").string();
  const hsize_t rows = in.ConsumeIntegralInRange<hsize_t>(0, 6);
  auto rows_near = [&] {
    return in.ConsumeIntegralInRange<hsize_t>(rows > 0 ? rows - 1 : 0, rows + 1);
  };
  if (in.ConsumeIntegralInRange<int>(0, 15) != 0) {
    H5::H5File f(prefix + "_human_data.hdf5", H5F_ACC_TRUNC);
    if (in.ConsumeIntegralInRange<int>(0, 15) != 0) {
      const hsize_t cols = in.ConsumeIntegralInRange<int>(0, 7) == 0 ? 65 : 66;
      Matrix(in, f, "data", rows, cols);
      H5::DataSet ds = f.openDataSet("data");
      if (in.ConsumeIntegralInRange<int>(0, 7) != 0)
        Strings(in, ds, "description", m.column_names());
      if (in.ConsumeIntegralInRange<int>(0, 7) != 0)
        Strings(in, ds, "keys_fixed", m.fixed_key_names());
      if (in.ConsumeIntegralInRange<int>(0, 7) != 0) {
        Doubles(in, ds, "values_fixed", in.ConsumeIntegralInRange<size_t>(58, 61));
      }
    }
  }
  if (in.ConsumeBool()) {
    H5::H5File f(prefix + "_gaze_data.hdf5", H5F_ACC_TRUNC);
    Matrix(in, f, "gaze", rows_near(), in.ConsumeIntegralInRange<hsize_t>(4, 8));
    H5::DataSet ds = f.openDataSet("gaze");
    if (in.ConsumeIntegralInRange<int>(0, 7) != 0) {
      Doubles(in, ds, "calibration", in.ConsumeIntegralInRange<size_t>(3, 5));
    }
  }
  const int num_bodies = in.ConsumeIntegralInRange<int>(0, 4);
  std::vector<int> ids;
  if (in.ConsumeIntegralInRange<int>(0, 15) != 0) {
    H5::H5File f(prefix + "_object_data.hdf5", H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("bodies");
    for (int b = 0; b < num_bodies; ++b) {
      const int id = in.ConsumeIntegralInRange<int>(0, 20);
      std::string key = in.ConsumeIntegralInRange<int>(0, 7) == 0 ? in.ConsumeRandomLengthString(12)
                                                                  : "body " + std::to_string(id);
      if (key.empty() || key.find('/') != std::string::npos || key == "." || g.nameExists(key))
        continue;
      ids.push_back(id);
      Matrix(in, g, key, rows_near(), in.ConsumeIntegralInRange<int>(0, 7) == 0 ? 6 : 7);
    }
  }
  if (in.ConsumeIntegralInRange<int>(0, 15) != 0) {
    H5::H5File f(prefix + "_segmentations.hdf5", H5F_ACC_TRUNC);
    const size_t label_len = in.ConsumeIntegralInRange<size_t>(1, 40);
    const size_t stride = 16 + label_len;
    H5::CompType t(stride);
    t.insertMember("start", 0, H5::PredType::NATIVE_LLONG);
    t.insertMember(in.ConsumeIntegralInRange<int>(0, 15) == 0 ? "stop" : "end", 8,
                   H5::PredType::NATIVE_LLONG);
    t.insertMember("label", 16, H5::StrType(H5::PredType::C_S1, label_len));
    const size_t n = in.ConsumeIntegralInRange<size_t>(0, 6);
    std::vector<char> buf(stride * n, 0);
    for (size_t i = 0; i < n; ++i) {
      const long long s = in.ConsumeIntegralInRange<long long>(-2, 8);
      const long long e = in.ConsumeIntegralInRange<long long>(-2, 8);
      std::memcpy(&buf[i * stride], &s, 8);
      std::memcpy(&buf[i * stride + 8], &e, 8);
      const std::string label = in.ConsumeBool() ? "null" : in.ConsumeRandomLengthString(label_len);
      std::memcpy(&buf[i * stride + 16], label.data(), std::min(label.size(), label_len));
    }
    hsize_t d[1] = {n};
    H5::DataSet ds = f.createDataSet("segments", t, H5::DataSpace(1, d));
    if (n > 0) ds.write(buf.data(), t);
  }
  std::ofstream xml(dir / "scene.xml");
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0) {
    xml << in.ConsumeRandomLengthString(200);
  } else {
    static const char* kNames[] = {"goggles", "table", "cup_red", "laiva_shelf", "chair", "x"};
    xml << "<scene>";
    for (int id : ids) {
      xml << "<body id=\"" << (in.ConsumeIntegralInRange<int>(0, 7) == 0 ? id + 1 : id)
          << "\" name=\"" << kNames[in.ConsumeIntegralInRange<int>(0, 5)] << "\"><color>"
          << in.ConsumeRandomLengthString(20) << "</color></body>";
    }
    xml << "</scene>";
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path dir =
      fs::temp_directory_path() / ("intentsim-recording-fuzz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  FuzzedDataProvider in(data, size);
  try {
    WriteFiles(in, dir);
  } catch (const H5::Exception&) {
    return 0;  // the fuzzer asked for a file HDF5 itself refuses to write
  }
  try {
    auto source = intentsim::sim::OpenRecording((dir / "p1_1").string());
    intentsim::predictor::Frame frame = intentsim::predictor::MakeFrame(source->goals());
    for (int i = 0; i < source->num_frames(); ++i) source->ReadFrame(i, &frame);
  } catch (const std::exception&) {
    // A rejection with a message: what the reader must do with bad input.
  }
  return 0;
}
