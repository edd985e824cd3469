#pragma once
// The paper's figures as PNG plots (cairo), each with a CSV of its numbers beside it:
// accuracy-vs-time-to-grasp curves with the AUC in the legend (paper Fig. 4/5/7), the feature
// correlation matrix as a heat map (Fig. 3), one segment's per-goal feature and score over
// time with the grasped goal in green and the others in black (Fig. 6), and the reliability
// diagram of predictors' probabilities (accuracy against confidence per bin, Guo et al. 2017).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "intentsim/render/image.h"

namespace intentsim::render {

/// Size and text of a plot.
struct PlotOptions {
  int width_px = 720;
  int height_px = 480;
  double font_size_px = 13.0;  ///< tick labels and legend; titles are 1.25 times larger
  /// Throws std::invalid_argument naming the violated constraint (sides in [200, 8192], font in
  /// [6, 64]).
  void Validate() const;
};

/// One predictor's accuracy curve.
struct AccuracyCurve {
  std::string name;  ///< legend name, e.g. "gaze", "lstm-buff"
  double auc = 0.0;  ///< area under the curve as the evaluation reports it (paper: max 360)
  /// Fraction of segments predicted correctly, in [0, 1]; value i at time to grasp
  /// start_sec + i * step_sec (the paper: 360 values, -3 s ... -1/120 s).
  std::vector<double> accuracy;
};

/// Fig. 4/5/7: accuracy against time to grasp for several predictors.
struct AccuracyFigure {
  std::string title;  ///< e.g. "Object prediction, participants 6-7"
  std::vector<AccuracyCurve> curves;
  double start_sec = -3.0;        ///< time to grasp of accuracy[0], seconds
  double step_sec = 1.0 / 120.0;  ///< seconds between values, > 0
  /// Throws std::invalid_argument when there are no curves, a curve is empty, curves differ in
  /// length, a value is outside [0, 1] or not finite, or step_sec <= 0 (naming the curve).
  void Validate() const;
};

/// Fig. 3: a correlation matrix (symmetric, values in [-1, 1]) with its feature names.
struct CorrelationFigure {
  std::string title;
  std::vector<std::string> names;  ///< n names
  Eigen::MatrixXd correlation;     ///< n x n
  /// Throws std::invalid_argument on a non-square matrix, a size other than names.size(), or a
  /// value outside [-1, 1] (1e-9 tolerance) or not finite.
  void Validate() const;
};

/// One goal's series over a segment.
struct GoalSeries {
  std::string name;             ///< goal name
  bool grasped = false;         ///< the goal grasped at the end of the segment (drawn green)
  std::vector<double> feature;  ///< the feature per time step (same length as times_sec)
  std::vector<double> score;    ///< the model's score per time step (same length)
};

/// Fig. 6: every goal's feature and score over one segment (top: feature, bottom: score).
struct SegmentFigure {
  std::string title;              ///< e.g. "p6_1, segment 12: gaze distance and lstm score"
  std::string feature_name;       ///< y label of the top panel, e.g. "gaze distance [m]"
  std::string score_name;         ///< y label of the bottom panel, e.g. "score"
  std::vector<double> times_sec;  ///< time to grasp of each step, seconds, increasing
  std::vector<GoalSeries> goals;
  /// Throws std::invalid_argument when empty, a series' length differs from times_sec (naming
  /// the goal), times are not increasing, or values are not finite.
  void Validate() const;
};

/// One predictor's reliability: per equal-width confidence bin, the mean confidence and the
/// accuracy of the ticks in it.
struct ReliabilityCurve {
  std::string name;  ///< legend name, e.g. "lstm-buff"
  double ece = 0.0;  ///< expected calibration error, in [0, 1]
  /// Per bin (the same bins for every curve): ticks in it, and for a bin with ticks its mean
  /// confidence and accuracy, both in [0, 1] (ignored for empty bins).
  std::vector<long long> ticks;
  std::vector<double> mean_confidence;
  std::vector<double> accuracy;
};

/// Reliability diagram: accuracy against confidence, one curve per predictor, the diagonal of
/// perfect calibration.
struct ReliabilityFigure {
  std::string title;              ///< e.g. "Calibration, objects (participants 6, 7)"
  std::vector<double> bin_edges;  ///< bins + 1 increasing edges, e.g. 0, 0.1, ..., 1
  std::vector<ReliabilityCurve> curves;
  /// Throws std::invalid_argument when there are no curves, fewer than two edges or edges that
  /// do not increase, a curve whose vectors are not one per bin, a negative tick count, a value
  /// of a non-empty bin outside [0, 1] or not finite, or an ECE outside [0, 1] (naming the
  /// curve).
  void Validate() const;
};

/// Draws the accuracy curves (x: time to grasp in seconds, y: accuracy 0..1, legend "name
/// (AUC 123.4)"). Throws std::invalid_argument as Validate does.
Image PlotAccuracy(const AccuracyFigure& figure, const PlotOptions& options = {});
/// Draws the correlation heat map (diverging blue-white-red scale, values in the cells, names on
/// both axes, a colour bar).
Image PlotCorrelation(const CorrelationFigure& figure, const PlotOptions& options = {});
/// Draws the two panels of a segment figure.
Image PlotSegment(const SegmentFigure& figure, const PlotOptions& options = {});
/// Draws the reliability diagram (x: confidence 0..1, y: accuracy 0..1; a marker per non-empty
/// bin at (mean confidence, accuracy), joined per curve; legend "name (ECE 0.123)").
Image PlotReliability(const ReliabilityFigure& figure, const PlotOptions& options = {});

/// CSV of an accuracy figure: header "time_to_grasp_sec,<name>,..." then one row per step; a
/// last row "auc,<auc>,..." .
std::string AccuracyCsv(const AccuracyFigure& figure);
/// CSV of a correlation matrix: header ",<names>" then one row per feature.
std::string CorrelationCsv(const CorrelationFigure& figure);
/// CSV of a segment figure: header "time_to_grasp_sec,<goal>_feature,<goal>_score,..." (the
/// grasped goal's columns marked with a trailing '*') then one row per step.
std::string SegmentCsv(const SegmentFigure& figure);

/// CSV of a reliability figure: header "bin_lower,bin_upper,<name>_ticks,<name>_confidence,
/// <name>_accuracy,..." then one row per bin (empty cells for empty bins); a last row
/// "ece,,<ece>,,,...".
std::string ReliabilityCsv(const ReliabilityFigure& figure);

/// The figures `intentsim evaluate --plots DIR` writes. Empty parts are skipped.
struct PaperPlots {
  /// Accuracy figures, each written as <stem>.png and <stem>.csv, e.g. {"objects", ...}.
  std::vector<std::pair<std::string, AccuracyFigure>> accuracy;
  /// Correlation figures, e.g. {"feature_correlation", ...}.
  std::vector<std::pair<std::string, CorrelationFigure>> correlation;
  /// Segment figures, e.g. {"segment_p6_1_12", ...}.
  std::vector<std::pair<std::string, SegmentFigure>> segments;
  /// Reliability diagrams, e.g. {"reliability", ...}.
  std::vector<std::pair<std::string, ReliabilityFigure>> reliability;
  PlotOptions options;
};

/// Writes every figure of `plots` into `dir` (created if missing) as <stem>.png plus <stem>.csv
/// and returns the paths written, in order. Throws std::invalid_argument on an invalid figure or
/// a stem that is empty or contains '/', std::runtime_error naming the path on I/O failure.
std::vector<std::string> WritePaperPlots(const PaperPlots& plots, const std::string& dir);

}  // namespace intentsim::render
