#include "intentsim/predictor/predictor.h"

#include <cmath>
#include <stdexcept>

namespace intentsim::predictor {

int ArgMax(const Eigen::Ref<const Eigen::VectorXd>& values) {
  if (values.size() == 0) {
    throw std::invalid_argument("ArgMax of an empty score vector; hint: call Reset first");
  }
  int best = 0;
  for (int i = 1; i < values.size(); ++i) {
    if (values(i) > values(best)) best = i;
  }
  return best;
}

int Predictor::PredictedGoal() const { return ArgMax(scores()); }

void FeaturePredictor::Reset(const GoalSet& goals) {
  extractor_.Reset(goals.size());
  ResetGoals(goals.size());
}

void FeaturePredictor::Update(const Frame& frame) {
  extractor_.Update(frame);
  Observe(extractor_.features());
}

SingleCuePredictor::SingleCuePredictor(int feature, FeatureOptions options)
    : FeaturePredictor(options), feature_(feature) {
  if (feature < 0 || feature >= kNumFeatures) {
    throw std::invalid_argument("SingleCuePredictor: feature index " + std::to_string(feature) +
                                " outside [0, " + std::to_string(kNumFeatures) + ")");
  }
  name_ = FeatureNames()[feature];
}

void SingleCuePredictor::ResetGoals(int num_goals) {
  if (num_goals < 1) {
    throw std::invalid_argument("SingleCuePredictor::ResetGoals: num_goals = " +
                                std::to_string(num_goals));
  }
  scores_.setZero(num_goals);
}

void SingleCuePredictor::Observe(const FeatureMatrix& raw) {
  if (raw.rows() != scores_.size()) {
    throw std::invalid_argument("SingleCuePredictor '" + name_ +
                                "': " + std::to_string(raw.rows()) + " goals, expected " +
                                std::to_string(scores_.size()) + "; hint: call ResetGoals");
  }
  const double sign = FeatureHigherIsBetter(feature_) ? 1.0 : -1.0;
  for (int g = 0; g < raw.rows(); ++g) {
    const double v = raw(g, feature_);
    if (!std::isfinite(v)) {
      throw std::invalid_argument("SingleCuePredictor '" + name_ + "': feature of goal " +
                                  std::to_string(g) + " is not finite; hint: compute features " +
                                  "with FeatureExtractor, which skips non-finite frames");
    }
    scores_(g) = sign * v;
  }
}

}  // namespace intentsim::predictor
