#pragma once
// The predictor interface and the single-cue baselines.
//
// A predictor is reset at the start of each pick segment with the stream's goal set, then updated
// with every 120 Hz frame of the segment. After each update it holds one score per goal (higher
// means more likely the goal) and a predicted goal.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "intentsim/predictor/features.h"
#include "intentsim/predictor/stream.h"

namespace intentsim::predictor {

/// A streaming goal predictor.
class Predictor {
 public:
  virtual ~Predictor() = default;
  /// Display and JSON name, e.g. "gaze" or "lstm-buff".
  virtual const std::string& name() const = 0;
  /// Starts a new segment over `goals`. Allocates; Update does not.
  virtual void Reset(const GoalSet& goals) = 0;
  /// Consumes the next frame of the segment (frames in order, one per 120 Hz sample).
  virtual void Update(const Frame& frame) = 0;
  /// One score per goal (num_goals); higher means more likely.
  virtual const Eigen::VectorXd& scores() const = 0;
  /// Index of the predicted goal. Default: the highest score, ties to the lowest index.
  virtual int PredictedGoal() const;
  /// Whether scores() are probabilities in [0, 1], one per goal, so that the evaluation reports
  /// their calibration and the confidence-threshold curve (metrics.h). Default: false (scores
  /// that only rank the goals, e.g. negated distances).
  virtual bool scores_are_probabilities() const { return false; }
};

/// Index of the largest value, ties to the lowest index. Throws std::invalid_argument when empty.
int ArgMax(const Eigen::Ref<const Eigen::VectorXd>& values);

/// A predictor computed from the raw features (features.h). It owns a FeatureExtractor for
/// Update(Frame); Observe lets an evaluation compute the features once and feed many predictors.
class FeaturePredictor : public Predictor {
 public:
  explicit FeaturePredictor(FeatureOptions options = {}) : extractor_(options) {}
  void Reset(const GoalSet& goals) final;
  void Update(const Frame& frame) final;

  /// Starts a new segment with `num_goals` goals. Throws std::invalid_argument when < 1.
  virtual void ResetGoals(int num_goals) = 0;
  /// Consumes the raw features of the next frame (num_goals x kNumFeatures). Throws
  /// std::invalid_argument on a goal count other than the Reset one or a non-finite value.
  virtual void Observe(const FeatureMatrix& raw) = 0;
  /// The extractor behind Update(Frame) (its skipped and invalid-gaze counts).
  const FeatureExtractor& extractor() const { return extractor_; }

 private:
  FeatureExtractor extractor_;
};

/// A single-cue baseline: at each frame, the goal with the smallest feature value (the largest
/// for cumulative gaze). Scores are -value (+value for cumulative gaze).
class SingleCuePredictor : public FeaturePredictor {
 public:
  /// `feature` is a column of FeatureMatrix. Throws std::invalid_argument when out of range.
  explicit SingleCuePredictor(int feature, FeatureOptions options = {});
  const std::string& name() const override { return name_; }
  void ResetGoals(int num_goals) override;
  void Observe(const FeatureMatrix& raw) override;
  const Eigen::VectorXd& scores() const override { return scores_; }
  int feature() const { return feature_; }

 private:
  int feature_;
  std::string name_;
  Eigen::VectorXd scores_;
};

}  // namespace intentsim::predictor
