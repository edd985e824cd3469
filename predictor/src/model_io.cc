// HDF5 reading and writing of LstmModel. HDF5 stays in this file (PRIVATE dependency).
#include <H5Cpp.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "intentsim/predictor/file_rules.h"
#include "intentsim/predictor/model.h"

namespace intentsim::predictor {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr const char* kFormat = "intentsim-lstm-ensemble";
// Version 2 added `ray_distance`; version 1 files were trained with the half-line.
constexpr long long kFormatVersion = 2;
// Largest window (samples) and sample step (frames) a model file may ask for: far beyond any
// trained model (the paper uses 20 samples and 10 frames), small enough to allocate.
constexpr long long kMaxWindow = 100000;
constexpr long long kMaxSampleStep = 100000;

void WriteMatrix(H5::H5File& file, const char* name, const Eigen::MatrixXd& m, bool vector) {
  const RowMajor rm = m;
  hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  H5::DataSpace space(vector ? 1 : 2, dims);
  // No modification times: the same model gives the same bytes.
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  H5::DataSet ds = file.createDataSet(name, H5::PredType::IEEE_F64LE, space, props);
  ds.write(rm.data(), H5::PredType::NATIVE_DOUBLE);
}

void WriteString(H5::H5Object& obj, const char* name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute attr = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attr.write(type, value);
}

void WriteInt(H5::H5Object& obj, const char* name, long long value) {
  H5::Attribute attr =
      obj.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  attr.write(H5::PredType::NATIVE_LLONG, &value);
}

void WriteDouble(H5::H5Object& obj, const char* name, double value) {
  H5::Attribute attr =
      obj.createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_SCALAR));
  attr.write(H5::PredType::NATIVE_DOUBLE, &value);
}

void WriteStrings(H5::H5Object& obj, const char* name, const std::vector<std::string>& values) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  hsize_t dims[1] = {values.size()};
  H5::Attribute attr = obj.createAttribute(name, type, H5::DataSpace(1, dims));
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  attr.write(type, ptrs.data());
}

// Reads dataset `name`, checking its rank and shape; `cols` < 0 means a vector of `rows`.
Eigen::MatrixXd ReadMatrix(H5::H5File& file, const std::string& path, const char* name,
                           Eigen::Index rows, Eigen::Index cols) {
  if (!file.nameExists(name)) {
    throw std::runtime_error("model " + path + ": dataset '" + name +
                             "' missing; hint: the file is not an intentsim model");
  }
  if (file.childObjType(name) != H5O_TYPE_DATASET) {
    throw std::runtime_error("model " + path + ": '" + name +
                             "' is not a dataset; hint: the file is not an intentsim model");
  }
  H5::DataSet ds = file.openDataSet(name);
  if (ds.getTypeClass() != H5T_FLOAT && ds.getTypeClass() != H5T_INTEGER) {
    throw std::runtime_error("model " + path + ": dataset '" + name +
                             "' does not hold numbers; hint: the file is not an intentsim model");
  }
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank < 1 || rank > 2) {
    throw std::runtime_error("model " + path + ": dataset '" + name + "' has rank " +
                             std::to_string(rank) + ", expected " + (cols < 0 ? "1" : "2"));
  }
  hsize_t dims[2] = {0, 0};
  space.getSimpleExtentDims(dims);
  const bool vector = cols < 0;
  const hsize_t want_cols = vector ? 1 : static_cast<hsize_t>(cols);
  const hsize_t got_cols = rank == 2 ? dims[1] : 1;
  if (rank != (vector ? 1 : 2) || dims[0] != static_cast<hsize_t>(rows) || got_cols != want_cols) {
    std::ostringstream msg;
    msg << "model " << path << ": dataset '" << name << "' has shape " << dims[0];
    if (rank == 2) msg << "x" << dims[1];
    msg << " (rank " << rank << "), expected " << rows;
    if (!vector) msg << "x" << cols;
    msg << "; hint: the attributes (hidden_size, feature_names) do not match the weights";
    throw std::runtime_error(msg.str());
  }
  RowMajor rm(rows, vector ? 1 : cols);
  ds.read(rm.data(), H5::PredType::NATIVE_DOUBLE);
  if (!rm.allFinite()) {
    throw std::runtime_error("model " + path + ": dataset '" + name +
                             "' holds NaN or infinite values; hint: the training diverged");
  }
  return rm;
}

H5::Attribute OpenAttribute(H5::H5Object& obj, const std::string& path, const char* name) {
  if (!obj.attrExists(name)) {
    throw std::runtime_error("model " + path + ": attribute '" + name +
                             "' missing; hint: the file is not an intentsim model");
  }
  return obj.openAttribute(name);
}

// Opens an attribute that must hold exactly one value (scalar, or an array of one): the HDF5
// reads below write one value, so a longer array would overflow it.
H5::Attribute OpenScalarAttribute(H5::H5Object& obj, const std::string& path, const char* name) {
  H5::Attribute attr = OpenAttribute(obj, path, name);
  const hssize_t n = attr.getSpace().getSimpleExtentNpoints();
  if (n != 1) {
    throw std::runtime_error("model " + path + ": attribute '" + name + "' holds " +
                             std::to_string(n) + " values, expected one");
  }
  return attr;
}

std::string ReadString(H5::H5Object& obj, const std::string& path, const char* name) {
  H5::Attribute attr = OpenScalarAttribute(obj, path, name);
  if (attr.getTypeClass() != H5T_STRING) {
    throw std::runtime_error("model " + path + ": attribute '" + name + "' is not a string");
  }
  H5::StrType type = attr.getStrType();
  std::string value;
  attr.read(type, value);
  return value;
}

long long ReadInt(H5::H5Object& obj, const std::string& path, const char* name) {
  H5::Attribute attr = OpenScalarAttribute(obj, path, name);
  if (attr.getTypeClass() != H5T_INTEGER) {
    throw std::runtime_error("model " + path + ": attribute '" + name + "' is not an integer");
  }
  long long value = 0;
  attr.read(H5::PredType::NATIVE_LLONG, &value);
  return value;
}

double ReadDouble(H5::H5Object& obj, const std::string& path, const char* name) {
  H5::Attribute attr = OpenScalarAttribute(obj, path, name);
  if (attr.getTypeClass() != H5T_FLOAT && attr.getTypeClass() != H5T_INTEGER) {
    throw std::runtime_error("model " + path + ": attribute '" + name + "' is not a number");
  }
  double value = 0;
  attr.read(H5::PredType::NATIVE_DOUBLE, &value);
  return value;
}

std::vector<std::string> ReadStrings(H5::H5Object& obj, const std::string& path, const char* name) {
  H5::Attribute attr = OpenAttribute(obj, path, name);
  if (attr.getTypeClass() != H5T_STRING) {
    throw std::runtime_error("model " + path + ": attribute '" + name +
                             "' is not an array of strings");
  }
  H5::DataSpace space = attr.getSpace();
  const hssize_t n = space.getSimpleExtentNpoints();
  H5::StrType type = attr.getStrType();
  std::vector<std::string> out;
  if (type.isVariableStr()) {
    std::vector<char*> ptrs(n, nullptr);
    attr.read(type, ptrs.data());
    for (char* p : ptrs) {
      out.emplace_back(p ? p : "");
      H5free_memory(p);
    }
  } else {
    const size_t len = type.getSize();
    std::vector<char> buf(len * n + 1, '\0');
    attr.read(type, buf.data());
    for (hssize_t k = 0; k < n; ++k) {
      const char* s = buf.data() + k * len;
      size_t l = 0;
      while (l < len && s[l] != '\0') ++l;
      out.emplace_back(s, l);
    }
  }
  return out;
}

}  // namespace

void SaveModel(const LstmModel& model, const std::string& path) {
  model.Validate();
  // The file is built in memory (HDF5's core driver) and then written with checked writes: when
  // HDF5 itself meets a full disk, its close fails inside destructors that swallow the error,
  // and the half-closed file crashes the library at exit.
  std::vector<char> image;
  try {
    H5::Exception::dontPrint();
    H5::FileAccPropList in_memory;
    in_memory.setCore(1 << 16, /*backing_store=*/false);
    H5::H5File file(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, in_memory);
    const LstmWeights& w = model.weights;
    WriteMatrix(file, "weight_ih_l0", w.weight_ih, false);
    WriteMatrix(file, "weight_hh_l0", w.weight_hh, false);
    WriteMatrix(file, "bias_ih_l0", w.bias_ih, true);
    WriteMatrix(file, "bias_hh_l0", w.bias_hh, true);
    WriteMatrix(file, "fc_weight", w.fc_weight, false);
    WriteMatrix(file, "fc_bias", w.fc_bias, true);
    WriteMatrix(file, "feature_mean", model.feature_mean, true);
    H5::Group root = file.openGroup("/");
    WriteString(root, "format", kFormat);
    WriteInt(root, "format_version", kFormatVersion);
    WriteStrings(root, "feature_names", model.feature_names);
    WriteString(root, "variant", VariantName(model.variant));
    WriteInt(root, "hidden_size", w.hidden_size());
    WriteInt(root, "window", model.window_samples);
    WriteInt(root, "sample_step", model.sample_step_frames);
    WriteString(root, "ray_distance", RayDistanceName(model.ray_distance));
    if (model.thresholds) {
      WriteDouble(root, "score_threshold", model.thresholds->score_threshold);
      WriteDouble(root, "gaze_threshold", model.thresholds->gaze_threshold_m);
    }
    file.flush(H5F_SCOPE_GLOBAL);
    const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);
    if (size <= 0) throw std::runtime_error("cannot write model " + path + ": no file image");
    image.resize(static_cast<size_t>(size));
    H5Fget_file_image(file.getId(), image.data(), image.size());
  } catch (const H5::Exception& e) {
    throw std::runtime_error("cannot write model " + path + ": " + e.getDetailMsg());
  }
  const std::string tmp = TemporaryName(path, ::getpid());
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  if (!out) {
    throw std::runtime_error("cannot write model " + path + ": " + std::strerror(errno) +
                             "; hint: check that the directory exists and is writable");
  }
  const bool wrote =
      std::fwrite(image.data(), 1, image.size(), out) == image.size() && std::fflush(out) == 0;
  const int write_errno = errno;
  if (std::fclose(out) != 0 || !wrote) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write model " + path + ": " +
                             std::strerror(wrote ? errno : write_errno) +
                             " (disk full or over the file size limit?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write model " + path + ": rename from " + tmp + " failed");
  }
}

LstmModel LoadModel(const std::string& path) {
  LstmModel model;
  // Said plainly before HDF5 is asked (its answer for a missing file is a failed call).
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory) {
      throw std::runtime_error("model " + path + ": " + ec.message());
    }
    throw std::runtime_error("model " + path +
                             ": no such file; hint: a model file written by "
                             "`intentsim train`, e.g. models/lstm-buff.h5");
  }
  if (std::filesystem::is_directory(status)) {
    throw std::runtime_error("model " + path + ": is a folder, expected a model file");
  }
  CheckInputFile("model", path, kMaxModelBytes);  // no FIFO, device or absurd size
  try {
    H5::Exception::dontPrint();
    if (!H5::H5File::isHdf5(path)) {
      throw std::runtime_error("model " + path + " is not an HDF5 file");
    }
    H5::H5File file(path, H5F_ACC_RDONLY);
    H5::Group root = file.openGroup("/");
    const std::string variant = ReadString(root, path, "variant");
    try {
      model.variant = ParseVariant(variant);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("model " + path + ": " + e.what());
    }
    model.feature_names = ReadStrings(root, path, "feature_names");
    const long long hidden = ReadInt(root, path, "hidden_size");
    if (hidden < 1 || hidden > 100000) {
      throw std::runtime_error("model " + path + ": hidden_size = " + std::to_string(hidden));
    }
    // Bounded before the narrowing to int (a huge window would also allocate a huge ring).
    const long long window = ReadInt(root, path, "window");
    if (window < 0 || window > kMaxWindow) {
      throw std::runtime_error("model " + path + ": window = " + std::to_string(window) +
                               ", expected 0 (whole history) to " + std::to_string(kMaxWindow) +
                               " samples");
    }
    model.window_samples = static_cast<int>(window);
    const long long step = ReadInt(root, path, "sample_step");
    if (step < 1 || step > kMaxSampleStep) {
      throw std::runtime_error("model " + path + ": sample_step = " + std::to_string(step) +
                               ", expected 1 to " + std::to_string(kMaxSampleStep) + " frames");
    }
    model.sample_step_frames = static_cast<int>(step);
    // Version 1 files (and files without a version, as PyTorch writes them) may lack
    // `ray_distance`: they were trained with the half-line. Version 2 files have it.
    long long version = 1;
    if (root.attrExists("format_version")) {
      version = ReadInt(root, path, "format_version");
      if (version < 1 || version > kFormatVersion) {
        throw std::runtime_error("model " + path + ": unsupported format_version " +
                                 std::to_string(version) + " (expected 1 to " +
                                 std::to_string(kFormatVersion) + ")");
      }
    }
    if (version >= 2 && !root.attrExists("ray_distance")) {
      throw std::runtime_error("model " + path +
                               ": format_version 2 without the attribute 'ray_distance'");
    }
    model.ray_distance = RayDistance::kHalfLine;
    if (root.attrExists("ray_distance")) {
      const std::string rule = ReadString(root, path, "ray_distance");
      try {
        model.ray_distance = ParseRayDistance(rule);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("model " + path + ": " + e.what());
      }
    }
    if (root.attrExists("score_threshold") || root.attrExists("gaze_threshold")) {
      EnhancedThresholds t;
      t.score_threshold = ReadDouble(root, path, "score_threshold");
      t.gaze_threshold_m = ReadDouble(root, path, "gaze_threshold");
      model.thresholds = t;
    }
    const Eigen::Index n_in = static_cast<Eigen::Index>(model.feature_names.size());
    const Eigen::Index h = static_cast<Eigen::Index>(hidden);
    LstmWeights& w = model.weights;
    w.weight_ih = ReadMatrix(file, path, "weight_ih_l0", 4 * h, n_in);
    w.weight_hh = ReadMatrix(file, path, "weight_hh_l0", 4 * h, h);
    w.bias_ih = ReadMatrix(file, path, "bias_ih_l0", 4 * h, -1);
    w.bias_hh = ReadMatrix(file, path, "bias_hh_l0", 4 * h, -1);
    w.fc_weight = ReadMatrix(file, path, "fc_weight", 2, h);
    w.fc_bias = ReadMatrix(file, path, "fc_bias", 2, -1);
    model.feature_mean = ReadMatrix(file, path, "feature_mean", n_in, -1);
  } catch (const H5::Exception& e) {
    throw std::runtime_error("cannot read model " + path + ": " + e.getDetailMsg() +
                             "; hint: check the path and that the file was written by intentsim "
                             "train");
  }
  try {
    model.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  return model;
}

}  // namespace intentsim::predictor
