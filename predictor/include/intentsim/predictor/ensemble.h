#pragma once
// The LSTM ensemble: one shared network run for every goal, on that goal's features.
//
// Every `sample_step_frames` frames (frame 0 of the segment, 10, 20, ... at the default step) the
// predictor normalises the model's input features of each goal, advances the network and
// refreshes the scores; between samples the scores are held. Whole-history models carry the LSTM
// state forward (one step per tick); windowed models ("buff") re-run the last `window_samples`
// inputs from a zero state at each tick. The enhanced variant applies its threshold rules in
// PredictedGoal at every frame, on the held scores and the current gaze distances.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "intentsim/predictor/model.h"
#include "intentsim/predictor/predictor.h"

namespace intentsim::predictor {

/// Streaming ensemble predictor over one LstmModel.
class LstmEnsemblePredictor : public FeaturePredictor {
 public:
  /// Validates `model` (throws std::invalid_argument). `name` defaults to the variant name.
  explicit LstmEnsemblePredictor(std::shared_ptr<const LstmModel> model, std::string name = "",
                                 FeatureOptions options = {});

  const std::string& name() const override { return name_; }
  void ResetGoals(int num_goals) override;
  /// Consumes one frame's raw features; runs the network on sample frames. No allocation.
  void Observe(const FeatureMatrix& raw) override;
  /// Goal probabilities of the last sample (num_goals); 0.5 before the first.
  const Eigen::VectorXd& scores() const override { return scores_; }
  /// True: each score is the network's softmax probability of "the goal".
  bool scores_are_probabilities() const override { return true; }
  /// Highest score; for the enhanced variant, the threshold rules.
  int PredictedGoal() const override;

  /// Whether the last Observe was a sample frame (the scores were refreshed).
  bool sampled() const { return sampled_; }
  /// Normalised network inputs of the last sample (input_size x num_goals, one goal per column).
  const Eigen::MatrixXd& inputs() const { return x_; }
  const LstmModel& model() const { return *model_; }

 private:
  std::shared_ptr<const LstmModel> model_;
  std::string name_;
  std::vector<int> columns_;  // feature column of each input
  Eigen::VectorXd inv_mean_;  // 1 / feature_mean
  LstmState state_;
  Eigen::MatrixXd x_;                  // I x G inputs of the last sample
  std::vector<Eigen::MatrixXd> ring_;  // windowed models: the last window_samples inputs
  int ring_size_ = 0;                  // filled entries
  int ring_next_ = 0;                  // slot of the next input
  Eigen::VectorXd scores_;
  Eigen::VectorXd gaze_m_;  // current raw gaze distance per goal
  int frame_ = 0;           // frames observed since ResetGoals
  bool sampled_ = false;
};

/// Applies the enhanced rules to `scores` and `gaze_m` (both num_goals): returns argmax scores
/// when its value > score_threshold; else argmin gaze when its value < gaze_threshold_m; else
/// argmax scores. Ties go to the lowest index.
int EnhancedDecision(const Eigen::Ref<const Eigen::VectorXd>& scores,
                     const Eigen::Ref<const Eigen::VectorXd>& gaze_m,
                     const EnhancedThresholds& thresholds);

}  // namespace intentsim::predictor
