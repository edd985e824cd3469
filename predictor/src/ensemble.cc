#include "intentsim/predictor/ensemble.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace intentsim::predictor {

int EnhancedDecision(const Eigen::Ref<const Eigen::VectorXd>& scores,
                     const Eigen::Ref<const Eigen::VectorXd>& gaze_m,
                     const EnhancedThresholds& thresholds) {
  const int best = ArgMax(scores);
  if (scores(best) > thresholds.score_threshold) return best;
  int gazed = 0;
  for (int g = 1; g < gaze_m.size(); ++g) {
    if (gaze_m(g) < gaze_m(gazed)) gazed = g;
  }
  if (gaze_m.size() > 0 && gaze_m(gazed) < thresholds.gaze_threshold_m) return gazed;
  return best;
}

namespace {
// The features as the model was trained on them: its ray distance replaces the options' own.
FeatureOptions ModelFeatures(FeatureOptions options, const LstmModel* model) {
  if (model == nullptr) throw std::invalid_argument("LstmEnsemblePredictor: null model");
  options.ray_distance = model->ray_distance;
  return options;
}
}  // namespace

LstmEnsemblePredictor::LstmEnsemblePredictor(std::shared_ptr<const LstmModel> model,
                                             std::string name, FeatureOptions options)
    : FeaturePredictor(ModelFeatures(options, model.get())),
      model_(std::move(model)),
      name_(std::move(name)) {
  model_->Validate();
  if (name_.empty()) name_ = VariantName(model_->variant);
  columns_ = FeatureIndices(model_->feature_names);
  inv_mean_ = model_->feature_mean.cwiseInverse();
}

void LstmEnsemblePredictor::ResetGoals(int num_goals) {
  if (num_goals < 1) {
    throw std::invalid_argument("LstmEnsemblePredictor::ResetGoals: num_goals = " +
                                std::to_string(num_goals));
  }
  const int inputs = model_->input_size();
  state_.Resize(model_->weights.hidden_size(), num_goals);
  x_.setZero(inputs, num_goals);
  ring_.resize(model_->window_samples);
  for (auto& m : ring_) m.setZero(inputs, num_goals);
  ring_size_ = 0;
  ring_next_ = 0;
  scores_.setConstant(num_goals, 0.5);
  gaze_m_.setConstant(num_goals, std::numeric_limits<double>::infinity());
  frame_ = 0;
  sampled_ = false;
}

void LstmEnsemblePredictor::Observe(const FeatureMatrix& raw) {
  const int goals = static_cast<int>(scores_.size());
  if (raw.rows() != goals) {
    throw std::invalid_argument("LstmEnsemblePredictor '" + name_ +
                                "': " + std::to_string(raw.rows()) + " goals, expected " +
                                std::to_string(goals) + "; hint: call ResetGoals");
  }
  gaze_m_ = raw.col(kGazeFeature);
  sampled_ = frame_ % model_->sample_step_frames == 0;
  ++frame_;
  if (!sampled_) return;

  for (int k = 0; k < static_cast<int>(columns_.size()); ++k) {
    x_.row(k) = raw.col(columns_[k]).transpose() * inv_mean_(k);
  }
  if (!x_.allFinite()) {
    throw std::invalid_argument("LstmEnsemblePredictor '" + name_ +
                                "': non-finite input at frame " + std::to_string(frame_ - 1) +
                                " of the segment; hint: compute " +
                                "features with FeatureExtractor, which skips non-finite frames");
  }
  const LstmWeights& w = model_->weights;
  if (model_->window_samples == 0) {
    LstmStep(w, x_, &state_);
  } else {
    ring_[ring_next_] = x_;
    ring_next_ = (ring_next_ + 1) % model_->window_samples;
    if (ring_size_ < model_->window_samples) ++ring_size_;
    // Oldest entry first: ring_next_ - ring_size_ (mod window).
    const int window = model_->window_samples;
    int slot = (ring_next_ - ring_size_ + window) % window;
    state_.SetZero();
    for (int s = 0; s < ring_size_; ++s) {
      LstmStep(w, ring_[slot], &state_);
      slot = (slot + 1) % window;
    }
  }
  LstmGoalProbability(w, &state_, scores_);
}

int LstmEnsemblePredictor::PredictedGoal() const {
  if (model_->thresholds) return EnhancedDecision(scores_, gaze_m_, *model_->thresholds);
  return ArgMax(scores_);
}

}  // namespace intentsim::predictor
