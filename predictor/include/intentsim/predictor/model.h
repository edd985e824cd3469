#pragma once
// A trained LSTM-ensemble model: the network, its input features and their normalisation, the
// variant and its inference settings. Saved as HDF5 with PyTorch's dataset names (see
// docs/predictor.md for the layout and a five-line PyTorch loader).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/features.h"
#include "intentsim/predictor/lstm.h"

namespace intentsim::predictor {

/// The model variants of the paper.
enum class Variant {
  kLstm,        ///< "lstm": all features, whole history
  kLstmSelect,  ///< "lstm-select": selected features, whole history
  kLstmBuff,    ///< "lstm-buff": selected features, last 20 samples
  kEnhanced,    ///< "enhanced": lstm-buff plus the score and gaze threshold rules
  kLstmNoGaze,  ///< "lstm-nogaze": head and hand cues only, 40 hidden units, last 20 samples
};

/// The variant's command-line and file name ("lstm", "lstm-select", ...).
const std::string& VariantName(Variant variant);
/// Inverse of VariantName. Throws std::invalid_argument listing the known names.
Variant ParseVariant(const std::string& name);
/// All variants, in declaration order.
const std::vector<Variant>& AllVariants();

/// The paper's settings of a variant.
struct VariantSpec {
  std::vector<std::string> features;  ///< input feature names (features.h)
  int hidden_size = 20;
  int window_samples = 0;       ///< 0 = whole history, else the last N samples
  int sample_step_frames = 10;  ///< one network input every N frames (12 Hz at 120 Hz)
  bool enhanced = false;        ///< applies the threshold rules
};
/// Settings of `variant` as in the paper (docs/predictor.md).
VariantSpec DefaultVariantSpec(Variant variant);

/// Thresholds of the enhanced rules: if the highest score > score_threshold take it; else if the
/// smallest gaze distance < gaze_threshold_m take the gazed goal; else the highest score.
struct EnhancedThresholds {
  double score_threshold = 0.49;
  double gaze_threshold_m = 0.2;
};

/// A trained model. Immutable once built; predictors hold it by shared pointer.
struct LstmModel {
  Variant variant = Variant::kLstmBuff;
  std::vector<std::string> feature_names;  ///< I input names, in input order
  Eigen::VectorXd feature_mean;            ///< I training-set means of the raw inputs
  LstmWeights weights;                     ///< input_size() == I
  int window_samples = 0;                  ///< 0 = whole history
  int sample_step_frames = 10;
  /// Present exactly for the enhanced variant.
  std::optional<EnhancedThresholds> thresholds;
  /// The ray distance the model was trained with; its predictor computes its features so.
  RayDistance ray_distance = RayDistance::kLine;

  int input_size() const { return static_cast<int>(feature_names.size()); }
  /// Throws std::invalid_argument on inconsistent sizes (feature names vs means vs weight
  /// columns), unknown feature names, non-positive means, a negative window, a step < 1, or
  /// thresholds present on a non-enhanced variant (or missing on an enhanced one).
  void Validate() const;
};

/// Writes `model` to `path` (HDF5, overwritten). Throws std::invalid_argument when the model is
/// invalid and std::runtime_error naming the path on I/O failure.
void SaveModel(const LstmModel& model, const std::string& path);
/// Reads a model written by SaveModel (or by PyTorch in the same layout). Throws
/// std::runtime_error naming the path and the dataset or attribute that is missing or malformed,
/// and std::invalid_argument (with the path) when the contents are inconsistent.
LstmModel LoadModel(const std::string& path);
/// LoadModel, then checks the variant. Throws std::invalid_argument naming both variants.
LstmModel LoadModel(const std::string& path, Variant expected_variant);

}  // namespace intentsim::predictor
