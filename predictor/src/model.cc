#include "intentsim/predictor/model.h"

#include <array>
#include <cmath>
#include <stdexcept>

#include "intentsim/predictor/features.h"

namespace intentsim::predictor {
namespace {
struct VariantEntry {
  Variant variant;
  std::string name;
};
const std::array<VariantEntry, 5>& Variants() {
  static const std::array<VariantEntry, 5> kVariants = {{
      {Variant::kLstm, "lstm"},
      {Variant::kLstmSelect, "lstm-select"},
      {Variant::kLstmBuff, "lstm-buff"},
      {Variant::kEnhanced, "enhanced"},
      {Variant::kLstmNoGaze, "lstm-nogaze"},
  }};
  return kVariants;
}
}  // namespace

const std::string& VariantName(Variant variant) {
  for (const auto& e : Variants()) {
    if (e.variant == variant) return e.name;
  }
  throw std::invalid_argument("unknown Variant value " + std::to_string(static_cast<int>(variant)));
}

Variant ParseVariant(const std::string& name) {
  for (const auto& e : Variants()) {
    if (e.name == name) return e.variant;
  }
  std::string known;
  for (const auto& e : Variants()) known += " " + e.name;
  throw std::invalid_argument("unknown variant '" + name + "'; hint: one of" + known);
}

const std::vector<Variant>& AllVariants() {
  static const std::vector<Variant> kAll = {Variant::kLstm, Variant::kLstmSelect,
                                            Variant::kLstmBuff, Variant::kEnhanced,
                                            Variant::kLstmNoGaze};
  return kAll;
}

VariantSpec DefaultVariantSpec(Variant variant) {
  VariantSpec spec;
  switch (variant) {
    case Variant::kLstm:
      spec.features = AllFeatureNames();
      break;
    case Variant::kLstmSelect:
      spec.features = SelectedFeatureNames();
      break;
    case Variant::kLstmBuff:
      spec.features = SelectedFeatureNames();
      spec.window_samples = 20;
      break;
    case Variant::kEnhanced:
      spec.features = SelectedFeatureNames();
      spec.window_samples = 20;
      spec.enhanced = true;
      break;
    case Variant::kLstmNoGaze:
      spec.features = NoGazeFeatureNames();
      spec.hidden_size = 40;
      spec.window_samples = 20;
      break;
  }
  return spec;
}

void LstmModel::Validate() const {
  const std::string where = "model (variant " + VariantName(variant) + "): ";
  if (feature_names.empty()) throw std::invalid_argument(where + "no input features");
  FeatureIndices(feature_names);  // throws on unknown or repeated names
  if (feature_mean.size() != input_size()) {
    throw std::invalid_argument(where + std::to_string(feature_names.size()) +
                                " feature names but " + std::to_string(feature_mean.size()) +
                                " feature means");
  }
  for (int k = 0; k < feature_mean.size(); ++k) {
    if (!(feature_mean(k) > 0.0) || !std::isfinite(feature_mean(k))) {
      throw std::invalid_argument(where + "feature_mean of '" + feature_names[k] + "' is " +
                                  std::to_string(feature_mean(k)) + "; violated constraint: > 0");
    }
  }
  weights.Validate();
  if (weights.input_size() != input_size()) {
    throw std::invalid_argument(where + "weight_ih has " + std::to_string(weights.input_size()) +
                                " input columns but the model lists " +
                                std::to_string(input_size()) +
                                " features; hint: the file was written for another feature set");
  }
  if (window_samples < 0) {
    throw std::invalid_argument(where + "window = " + std::to_string(window_samples) +
                                "; violated constraint: >= 0 (0 = whole history)");
  }
  if (sample_step_frames < 1) {
    throw std::invalid_argument(where + "sample_step = " + std::to_string(sample_step_frames) +
                                "; violated constraint: >= 1");
  }
  const bool enhanced = variant == Variant::kEnhanced;
  if (enhanced != thresholds.has_value()) {
    throw std::invalid_argument(where + (enhanced ? "enhanced rules need thresholds"
                                                  : "thresholds given for a non-enhanced variant"));
  }
  if (thresholds && (!std::isfinite(thresholds->score_threshold) ||
                     !std::isfinite(thresholds->gaze_threshold_m))) {
    throw std::invalid_argument(where + "thresholds must be finite");
  }
}

LstmModel LoadModel(const std::string& path, Variant expected_variant) {
  LstmModel model = LoadModel(path);
  if (model.variant != expected_variant) {
    throw std::invalid_argument("model " + path + " is variant '" + VariantName(model.variant) +
                                "', expected '" + VariantName(expected_variant) +
                                "'; hint: train it with --variant " +
                                VariantName(expected_variant));
  }
  return model;
}

}  // namespace intentsim::predictor
