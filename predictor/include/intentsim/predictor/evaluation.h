#pragma once
// Evaluation of predictors on pick segments: accuracy per frame over the last `horizon_frames`
// frames before each grasp (3 s = 360 frames at 120 Hz), its area (AUC, the sum of the accuracies:
// at most 360, 36 for a random guess over 10 goals), for objects and for macro locations, plus the
// Pearson correlations of the features (the paper's feature-selection report).
//
// Offset index i of a curve is the frame grasp - horizon + i: index 0 is 3 s before the grasp,
// index horizon - 1 the last frame before it. A segment shorter than the horizon contributes only
// to the indices it covers; segments_per_offset says how many segments stand behind each index.
//
// Beside the curves, each predictor gets the segment metrics of metrics.h over the same frames
// (every frame of the horizon is a tick): when the answer becomes right for good, the segments
// right at least once and at the end, and for predictors whose scores are probabilities the
// act-or-hold curve and the calibration.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/features.h"
#include "intentsim/predictor/metrics.h"
#include "intentsim/predictor/model.h"
#include "intentsim/predictor/stream.h"

namespace intentsim::predictor {

/// Three seconds at 120 Hz.
inline constexpr int kDefaultHorizonFrames = 360;

/// Pick segments of `source` (FindPickSegments over its segmentation); the location of each pick
/// is goal_location of the grasped goal at the last frame before the grasp.
std::vector<PickSegment> FindPicks(const FrameSource& source);

/// Area under an accuracy curve: the sum of its values (one per frame).
double AreaUnderCurve(const Eigen::Ref<const Eigen::VectorXd>& accuracy);

/// Accuracy per offset before the grasp, accumulated over segments.
class AccuracyCurve {
 public:
  /// Throws std::invalid_argument when horizon_frames < 1.
  explicit AccuracyCurve(int horizon_frames = kDefaultHorizonFrames);
  /// Records one prediction at offset index `index` (0 .. horizon - 1). Throws
  /// std::out_of_range outside that range.
  void Add(int index, bool correct);
  /// Fraction correct per index (horizon); 0 where no segment contributed.
  Eigen::VectorXd Accuracy() const;
  /// Adds the predictions recorded in `other`. Throws std::invalid_argument when the horizons
  /// differ.
  void Merge(const AccuracyCurve& other);
  /// AreaUnderCurve(Accuracy()).
  double Auc() const;
  const Eigen::VectorXi& counts() const { return counts_; }
  const Eigen::VectorXi& correct() const { return correct_; }
  int horizon() const { return static_cast<int>(counts_.size()); }

 private:
  Eigen::VectorXi counts_;
  Eigen::VectorXi correct_;
};

/// A model to evaluate and the name it is reported under.
struct NamedModel {
  std::string name;
  std::shared_ptr<const LstmModel> model;
};

/// Options of Evaluate.
struct EvaluationOptions {
  int horizon_frames = kDefaultHorizonFrames;
  /// Include every single-cue baseline (one per feature).
  bool baselines = true;
  FeatureOptions features;
  /// Thresholds, bins and frame rate (frames to seconds, 120 Hz) of the segment metrics.
  SegmentMetricsOptions metrics;
  /// Recordings evaluated in parallel (each thread holds one recording in memory). The result is
  /// the same for every value.
  int threads = 1;
  /// Throws std::invalid_argument on horizon_frames < 1, threads < 1, bad feature or metrics
  /// options.
  void Validate() const;
};

/// Curves and segment metrics of one predictor.
struct PredictorCurves {
  std::string name;
  AccuracyCurve objects;
  AccuracyCurve macro;
  /// Objects: the answer is the predicted goal; a predictor whose scores are probabilities
  /// (Predictor::scores_are_probabilities) has ConfidenceKind::kPerClass, the others kNone.
  SegmentMetrics objects_metrics;
  /// Macro locations: the answer is the current location of the predicted goal; its confidence
  /// is the probability of the predicted goal (kAnswer) where the scores are probabilities (the
  /// per-goal probabilities give no probability per location), else kNone.
  SegmentMetrics macro_metrics;
};

/// What Evaluate found.
struct EvaluationResult {
  /// Baselines first (FeatureNames() order), then the models in the order given.
  std::vector<PredictorCurves> predictors;
  Eigen::VectorXi segments_per_offset;  ///< horizon: segments covering each offset index
  int segments = 0;                     ///< pick segments evaluated
  int recordings = 0;                   ///< recordings with at least one pick segment
  int skipped_recordings = 0;           ///< recordings without gaze (excluded, like MoGaze p3)
  long long frames = 0;                 ///< frames read
  int skipped_frames = 0;               ///< frames with non-finite poses (features held)
  int invalid_gaze_frames = 0;          ///< frames whose gaze was invalid (distance held)
  /// Pearson correlation of the raw features over every (frame, goal) of the segments,
  /// kNumFeatures x kNumFeatures in FeatureNames() order.
  Eigen::MatrixXd correlation;
  /// The curves called `name`, or nullptr.
  const PredictorCurves* Find(const std::string& name) const;
};

/// Progress callback: `done` of `total` recordings processed (the number of pick segments is known
/// only once every recording has been read). Called on the thread that called Evaluate.
using EvaluationProgress = std::function<void(int done, int total)>;

/// Runs every baseline and every model over the pick segments of `sources` (the test split),
/// opening options.threads recordings at a time and dropping each when its segments are done:
/// peak memory does not grow with the number of recordings. The result does not depend on the
/// thread count (integer counts, and the correlation sums merged in recording order). Throws
/// std::invalid_argument when `sources` is empty, opens a null source, yields no pick segment, or
/// when two predictors share a name; what Open throws (the first by recording order).
EvaluationResult Evaluate(const FrameSourceSet& sources, const std::vector<NamedModel>& models,
                          const EvaluationOptions& options = {},
                          const EvaluationProgress& progress = {});

/// Evaluate over sources held by the caller (FrameSourceList).
EvaluationResult Evaluate(const std::vector<const FrameSource*>& sources,
                          const std::vector<NamedModel>& models,
                          const EvaluationOptions& options = {},
                          const EvaluationProgress& progress = {});

/// The paper-style table as text: per predictor the AUC of objects and macro locations, then four
/// object metrics: the median time before the grasp from which the answer stays right, the share
/// of segments right at the last frame, Brier score and ECE ("-" where they do not apply).
std::string FormatAucTable(const EvaluationResult& result);

/// Participant numbers from "1,2,4,5", "1-7" or a mix ("1-2,4"). Throws std::invalid_argument.
std::vector<int> ParseParticipants(const std::string& text);

/// The sources whose participant() is in `participants`. Throws std::invalid_argument naming the
/// participant when one has no source.
std::vector<const FrameSource*> SelectParticipants(const std::vector<const FrameSource*>& sources,
                                                   const std::vector<int>& participants);

/// One network tick of PredictSegments.
struct PredictionTick {
  int frame = 0;           ///< frame index in the recording
  Eigen::VectorXd scores;  ///< num_goals goal probabilities
  int predicted_goal = 0;  ///< PredictedGoal() at this frame
  Eigen::MatrixXd inputs;  ///< input_size x num_goals normalised network inputs
};

/// A pick segment and the model's ticks over it.
struct SegmentPrediction {
  PickSegment pick;
  std::vector<PredictionTick> ticks;
};

/// Runs `model` over every pick segment of `source` and records each sample tick.
std::vector<SegmentPrediction> PredictSegments(const FrameSource& source,
                                               std::shared_ptr<const LstmModel> model,
                                               const FeatureOptions& options = {});

}  // namespace intentsim::predictor
