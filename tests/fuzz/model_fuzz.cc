// Fuzzes the model loader (predictor::LoadModel) through the structure it validates: the fuzzer's
// bytes decide which datasets and attributes exist, their ranks, shapes and dtypes, scalar or
// array dataspaces, fixed- or variable-length strings of any length, the integer attributes
// (negative, huge, stored as floats or strings), the thresholds and weights (NaN and infinity
// included). Each file is written with the HDF5 C++ API and read with LoadModel; a model that
// loads is then run for a few frames. Rejections are exceptions; anything else (a crash, a
// sanitizer report, a hang, running out of memory) is a bug.
#include <H5Cpp.h>
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/features.h"
#include "intentsim/predictor/model.h"

namespace {

namespace fs = std::filesystem;
namespace ip = intentsim::predictor;

double Value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 11)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 1e300;
    case 4:
      return 0.0;
    default:
      return in.ConsumeFloatingPointInRange<double>(-2.0, 2.0);
  }
}

// A dataspace of `rank` dimensions (0 = scalar) with the given extents.
H5::DataSpace Space(int rank, const std::vector<hsize_t>& dims) {
  if (rank == 0) return H5::DataSpace(H5S_SCALAR);
  return H5::DataSpace(rank, dims.data());
}

// An extent near `want`: usually equal, sometimes one off, zero or larger.
hsize_t Near(FuzzedDataProvider& in, hsize_t want) {
  switch (in.ConsumeIntegralInRange<int>(0, 9)) {
    case 0:
      return want + 1;
    case 1:
      return want > 0 ? want - 1 : 0;
    case 2:
      return 0;
    default:
      return want;
  }
}

// Dataset `name` meant to be (rows x cols), or a vector of rows when cols == 0.
void Dataset(FuzzedDataProvider& in, H5::H5File& file, const char* name, hsize_t rows,
             hsize_t cols) {
  const int what = in.ConsumeIntegralInRange<int>(0, 19);
  if (what == 0) return;  // missing
  if (what == 1) {        // a group of that name
    file.createGroup(name);
    return;
  }
  int rank = cols == 0 ? 1 : 2;
  if (what == 2) rank = in.ConsumeIntegralInRange<int>(0, 4);
  std::vector<hsize_t> dims = {Near(in, rows), Near(in, cols == 0 ? 1 : cols), 1, 2};
  dims.resize(std::max(rank, 1));
  hsize_t n = 1;
  for (int k = 0; k < rank; ++k) n *= dims[k];
  const H5::DataSpace space = Space(rank, dims);
  if (what == 3) {  // strings instead of numbers
    H5::StrType t(H5::PredType::C_S1, 8);
    std::vector<char> buf(8 * n, 'x');
    file.createDataSet(name, t, space).write(buf.data(), t);
    return;
  }
  std::vector<double> v(n);
  for (double& x : v) x = in.ConsumeIntegralInRange<int>(0, 30) == 0 ? Value(in) : 0.25;
  const H5::PredType& type = what == 4   ? H5::PredType::IEEE_F32LE
                             : what == 5 ? H5::PredType::STD_I32LE
                                         : H5::PredType::IEEE_F64LE;
  H5::DataSet ds = file.createDataSet(name, type, space);
  if (n > 0) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

// A string attribute (or a list of them): fixed or variable length, scalar or array, any length;
// sometimes a number instead.
void StringAttr(FuzzedDataProvider& in, H5::H5Object& obj, const char* name,
                std::vector<std::string> values, bool list) {
  const int what = in.ConsumeIntegralInRange<int>(0, 15);
  if (what == 0) return;  // missing
  if (what == 1) {
    const long long x = 7;
    obj.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_LLONG, &x);
    return;
  }
  const int damage = in.ConsumeIntegralInRange<int>(0, 2);
  for (int i = 0; i < damage && !values.empty(); ++i) {
    values[in.ConsumeIntegralInRange<size_t>(0, values.size() - 1)] =
        in.ConsumeRandomLengthString(300);
  }
  if (in.ConsumeIntegralInRange<int>(0, 5) == 0 && !values.empty()) values.pop_back();
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0) values.push_back(values.empty() ? "" : values[0]);
  // Lists are arrays; a single value is scalar unless the fuzzer says otherwise.
  const bool scalar =
      !list ? in.ConsumeIntegralInRange<int>(0, 5) != 0 : in.ConsumeIntegralInRange<int>(0, 9) == 0;
  if (scalar && values.empty()) values.push_back("");
  const hsize_t n = scalar ? 1 : values.size();
  const H5::DataSpace space = scalar ? H5::DataSpace(H5S_SCALAR) : Space(1, {n});
  if (in.ConsumeBool()) {
    std::vector<const char*> p;
    for (hsize_t i = 0; i < n; ++i) p.push_back(values[i].c_str());
    H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    if (n > 0) {
      obj.createAttribute(name, t, space).write(t, p.data());
    } else {
      obj.createAttribute(name, t, space);
    }
  } else {
    const size_t len = in.ConsumeIntegralInRange<size_t>(1, 64);
    std::vector<char> buf(len * std::max<hsize_t>(n, 1), 0);
    for (hsize_t i = 0; i < n; ++i) {
      std::memcpy(&buf[i * len], values[i].data(), std::min(len, values[i].size()));
    }
    H5::StrType t(H5::PredType::C_S1, len);
    if (in.ConsumeBool()) t.setStrpad(H5T_STR_NULLPAD);
    H5::Attribute a = obj.createAttribute(name, t, space);
    if (n > 0) a.write(t, buf.data());
  }
}

// A numeric attribute meant to hold `value`: integer or float, scalar or an array of 1..3,
// sometimes a string, sometimes far out of range.
void NumberAttr(FuzzedDataProvider& in, H5::H5Object& obj, const char* name, double value) {
  const int what = in.ConsumeIntegralInRange<int>(0, 19);
  if (what == 0) return;  // missing
  if (what == 1) {
    StringAttr(in, obj, name, {"12"}, false);
    return;
  }
  switch (in.ConsumeIntegralInRange<int>(0, 11)) {
    case 0:
      value = -value - 1;
      break;
    case 1:
      value = 4294967296.0 + value;
      break;  // wraps to `value` in 32 bits
    case 2:
      value = 1e12;
      break;
    case 3:
      value = Value(in);
      break;
    case 4:
      value += 1;
      break;
    default:
      break;
  }
  const bool scalar = in.ConsumeIntegralInRange<int>(0, 5) != 0;
  const hsize_t n = scalar ? 1 : in.ConsumeIntegralInRange<hsize_t>(0, 3);
  const H5::DataSpace space = scalar ? H5::DataSpace(H5S_SCALAR) : Space(1, {n});
  std::vector<double> v(std::max<hsize_t>(n, 1), value);
  const bool as_float = in.ConsumeIntegralInRange<int>(0, 5) == 0 || value != value;
  H5::Attribute a = obj.createAttribute(
      name, as_float ? H5::PredType::IEEE_F64LE : H5::PredType::STD_I64LE, space);
  if (n == 0) return;
  if (as_float) {
    a.write(H5::PredType::NATIVE_DOUBLE, v.data());
  } else {
    std::vector<long long> iv(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      iv[i] = std::abs(v[i]) < 9e18 ? static_cast<long long>(v[i]) : 0;
    }
    a.write(H5::PredType::NATIVE_LLONG, iv.data());
  }
}

void WriteModel(FuzzedDataProvider& in, const std::string& path) {
  static const std::vector<std::string> kVariants = {"lstm", "lstm-select", "lstm-buff", "enhanced",
                                                     "lstm-nogaze"};
  const std::string variant = kVariants[in.ConsumeIntegralInRange<size_t>(0, 4)];
  std::vector<std::string> features;
  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0:
      features = ip::AllFeatureNames();
      break;
    case 1:
      features = ip::SelectedFeatureNames();
      break;
    default:
      features = ip::NoGazeFeatureNames();
      break;
  }
  features.resize(in.ConsumeIntegralInRange<size_t>(1, features.size()));
  const hsize_t inputs = features.size();
  const hsize_t hidden = in.ConsumeIntegralInRange<hsize_t>(1, 4);

  H5::H5File file(path, H5F_ACC_TRUNC);
  H5::Group root = file.openGroup("/");
  StringAttr(in, root, "format", {"intentsim-lstm-ensemble"}, false);
  NumberAttr(in, root, "format_version", in.ConsumeIntegralInRange<int>(1, 2));
  StringAttr(in, root, "ray_distance", {in.ConsumeBool() ? "line" : "half-line"}, false);
  StringAttr(in, root, "variant", {variant}, false);
  StringAttr(in, root, "feature_names", features, true);
  NumberAttr(in, root, "hidden_size", static_cast<double>(hidden));
  NumberAttr(in, root, "window", in.ConsumeBool() ? 0.0 : 3.0);
  NumberAttr(in, root, "sample_step", in.ConsumeIntegralInRange<int>(1, 3));
  if (variant == "enhanced" || in.ConsumeIntegralInRange<int>(0, 7) == 0) {
    NumberAttr(in, root, "score_threshold", 0.49);
    NumberAttr(in, root, "gaze_threshold", 0.2);
  }
  Dataset(in, file, "weight_ih_l0", 4 * hidden, inputs);
  Dataset(in, file, "weight_hh_l0", 4 * hidden, hidden);
  Dataset(in, file, "bias_ih_l0", 4 * hidden, 0);
  Dataset(in, file, "bias_hh_l0", 4 * hidden, 0);
  Dataset(in, file, "fc_weight", 2, hidden);
  Dataset(in, file, "fc_bias", 2, 0);
  Dataset(in, file, "feature_mean", inputs, 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      (fs::temp_directory_path() / ("intentsim-model-fuzz-" + std::to_string(::getpid()) + ".h5"))
          .string();
  H5::Exception::dontPrint();
  FuzzedDataProvider in(data, size);
  try {
    WriteModel(in, path);
  } catch (const H5::Exception&) {
    return 0;  // the fuzzer asked for a file HDF5 itself refuses to write
  }
  try {
    auto model = std::make_shared<ip::LstmModel>(ip::LoadModel(path));
    // A model that loads must run: a few frames for three goals, features all positive.
    ip::LstmEnsemblePredictor predictor(model);
    predictor.ResetGoals(3);
    ip::FeatureMatrix raw = ip::FeatureMatrix::Constant(3, ip::kNumFeatures, 0.5);
    for (int f = 0; f < 12; ++f) predictor.Observe(raw);
    predictor.PredictedGoal();
  } catch (const std::exception&) {
    // A rejection with a message: what the loader must do with bad input.
  }
  return 0;
}
