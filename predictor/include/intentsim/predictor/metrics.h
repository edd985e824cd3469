#pragma once
// Segment metrics of a predictor, beside the accuracy curve of evaluation.h: from when before the
// grasp the prediction is right and stays right, how many segments it gets right at least once
// and at the end, how accurate it is when it answers only above a confidence threshold (the
// "act or hold" curve), and how well its per-goal probabilities are calibrated (Brier score,
// expected calibration error, reliability bins). docs/predictor.md, "Segment metrics", gives each
// definition with its source.
//
// The input is, per pick segment, the predictor's ticks in time order: its answer (a class: a goal,
// or a macro location) and, where the predictor has them, its probabilities. Evaluate's ticks are
// the frames of the accuracy curve's horizon; a tick's time is `frames_before_grasp`, the grasp
// frame minus the tick's frame (the last frame before the grasp is 1).
//
// ComputeSegmentMetrics is the batch form over hand-built segments; SegmentMetricsAccumulator
// the streaming form that Evaluate feeds tick by tick and merges recording by recording.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"

namespace intentsim::predictor {

/// What a predictor gives beside its answer; it decides which metrics apply.
enum class ConfidenceKind {
  /// Scores that are not probabilities (the single-cue baselines' distances and counts): the
  /// timing and hit metrics only.
  kNone,
  /// A probability in [0, 1] of its answer (MetricTick::confidence): also the threshold curve.
  kAnswer,
  /// A probability in [0, 1] per class (MetricTick::probabilities): also the Brier score and the
  /// calibration; the confidence is the probability of the answer.
  kPerClass,
};

/// "none", "answer" or "per_class".
std::string ConfidenceKindName(ConfidenceKind kind);

/// Options of the segment metrics.
struct SegmentMetricsOptions {
  /// Confidence thresholds of the act-or-hold curve: strictly increasing, in [0, 1]. A tick is
  /// answered at threshold t when its confidence >= t.
  std::vector<double> thresholds = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  /// Equal-width confidence bins over [0, 1] for the calibration error and the reliability
  /// diagram (Guo et al. 2017 use 10).
  int calibration_bins = 10;
  /// Frames per second of the ticks' times (seconds = frames_before_grasp / fps).
  double fps = kMoGazeFps;
  /// Throws std::invalid_argument naming the violated constraint (thresholds strictly increasing
  /// in [0, 1]; 1 <= calibration_bins <= 1000; fps > 0).
  void Validate() const;
};

/// What a predictor said at one tick of a segment.
struct MetricTick {
  /// Grasp frame minus the tick's frame, >= 1; strictly decreasing from tick to tick.
  int frames_before_grasp = 1;
  /// The answer: a class index >= 0 (correct when it equals the segment's truth).
  int predicted = 0;
  /// ConfidenceKind::kAnswer only: the probability of `predicted`, in [0, 1].
  double confidence = 0.0;
  /// ConfidenceKind::kPerClass only: one probability per class, each in [0, 1] (they need not
  /// sum to 1: the LSTM ensemble's are one binary probability per goal). `predicted` and the
  /// segment's truth must be classes of it.
  Eigen::VectorXd probabilities;
};

/// One pick segment: its true class and the predictor's ticks in time order.
struct MetricSegment {
  int truth = 0;                  ///< the grasped goal (or its macro location), >= 0
  std::vector<MetricTick> ticks;  ///< at least one
};

/// First quartile, median and third quartile (linear interpolation between order statistics:
/// the value at rank p (n - 1) of the sorted values, Hyndman & Fan 1996 type 7, numpy's default).
struct Quartiles {
  double q1 = 0.0;
  double median = 0.0;
  double q3 = 0.0;
};

/// One point of the act-or-hold curve.
struct ThresholdPoint {
  double threshold = 0.0;
  long long answered = 0;  ///< ticks with confidence >= threshold
  long long correct = 0;   ///< answered ticks whose answer is right
  double coverage = 0.0;   ///< answered / all ticks (0 without ticks)
  /// correct / answered; nullopt when no tick is answered.
  std::optional<double> accuracy;
};

/// One equal-width confidence bin [lower, upper) of the reliability diagram (the last bin holds 1).
struct ReliabilityBin {
  double lower = 0.0;
  double upper = 0.0;
  long long ticks = 0;  ///< ticks whose confidence falls in the bin
  /// Mean confidence and accuracy of those ticks; nullopt when the bin is empty.
  std::optional<double> mean_confidence;
  std::optional<double> accuracy;
};

/// Calibration of per-class probabilities over every tick (brier and ece are 0 without ticks).
struct Calibration {
  long long ticks = 0;
  /// Mean over ticks of sum over classes of (p_c - y_c)^2, y the one-hot truth (Brier 1950); in
  /// [0, classes] when the probabilities need not sum to 1, in [0, 2] when they do.
  double brier = 0.0;
  /// Expected calibration error: sum over bins of ticks_b / ticks * |accuracy_b -
  /// mean_confidence_b| over the confidence of the answer (Guo et al. 2017), in [0, 1].
  double ece = 0.0;
  std::vector<ReliabilityBin> bins;  ///< SegmentMetricsOptions::calibration_bins
};

/// The segment metrics of one predictor for one question (objects or macro locations).
struct SegmentMetrics {
  ConfidenceKind kind = ConfidenceKind::kNone;
  int segments = 0;
  long long ticks = 0;
  int right_at_least_once = 0;  ///< segments whose answer is right at one tick or more
  int right_at_last_tick = 0;   ///< segments whose answer is right at their last tick
  /// Per segment right at its last tick, in segment order: the earliest time before the grasp
  /// (seconds, frames_before_grasp / fps of a tick) from which the answer is right at every tick
  /// up to the grasp. Segments wrong at their last tick have none.
  std::vector<double> stays_right_sec;
  /// Quartiles of stays_right_sec; nullopt when it is empty.
  std::optional<Quartiles> stays_right;
  /// One point per threshold; empty for ConfidenceKind::kNone.
  std::vector<ThresholdPoint> threshold_curve;
  /// ConfidenceKind::kPerClass only.
  std::optional<Calibration> calibration;
};

/// Quartiles of `values` (any order) as Quartiles says; nullopt when empty.
std::optional<Quartiles> ComputeQuartiles(std::vector<double> values);

/// Streaming SegmentMetrics: BeginSegment, AddTick per tick, EndSegment; Merge appends another
/// accumulator's segments (merging in a fixed order gives the same bits whatever the order in
/// which the parts were computed). No allocation per tick.
class SegmentMetricsAccumulator {
 public:
  /// Throws std::invalid_argument on invalid options.
  explicit SegmentMetricsAccumulator(ConfidenceKind kind = ConfidenceKind::kNone,
                                     SegmentMetricsOptions options = {});
  /// Starts a segment whose true class is `truth` (>= 0). Throws std::logic_error inside a
  /// segment, std::invalid_argument on a negative truth.
  void BeginSegment(int truth);
  /// Adds one tick of the open segment; reads the fields the kind uses. Throws
  /// std::invalid_argument on a tick that breaks MetricTick's constraints (naming the field and
  /// the value), std::logic_error outside a segment.
  void AddTick(const MetricTick& tick);
  /// Closes the segment. Throws std::invalid_argument when it has no tick.
  void EndSegment();
  /// Appends `other`'s segments after this one's. Throws std::invalid_argument when the kinds or
  /// options differ, std::logic_error when either has an open segment.
  void Merge(const SegmentMetricsAccumulator& other);
  /// The metrics of the closed segments. Throws std::logic_error inside a segment.
  SegmentMetrics Metrics() const;

  ConfidenceKind kind() const { return kind_; }
  int segments() const { return segments_; }

 private:
  ConfidenceKind kind_;
  SegmentMetricsOptions options_;
  // The open segment.
  bool open_ = false;
  int truth_ = 0;
  int segment_ticks_ = 0;
  int last_frames_before_grasp_ = 0;
  bool right_once_ = false;
  bool last_right_ = false;
  int streak_start_frames_ = 0;  // frames_before_grasp of the first tick of the current right run
  // The closed segments.
  int segments_ = 0;
  long long ticks_ = 0;
  int right_at_least_once_ = 0;
  int right_at_last_tick_ = 0;
  std::vector<int> stays_right_frames_;
  std::vector<long long> answered_, answered_correct_;  // per threshold
  std::vector<long long> bin_ticks_, bin_correct_;      // per calibration bin
  std::vector<double> bin_confidence_;                  // per bin: sum of confidences
  double brier_sum_ = 0.0;
};

/// SegmentMetrics of `segments` (a loop over SegmentMetricsAccumulator). Throws what AddTick and
/// EndSegment throw, with the segment and tick index.
SegmentMetrics ComputeSegmentMetrics(const std::vector<MetricSegment>& segments,
                                     ConfidenceKind kind,
                                     const SegmentMetricsOptions& options = {});

}  // namespace intentsim::predictor
