#pragma once
// Per-frame, per-goal cues of the LSTM-ensemble method (Petkovic et al., "Ensemble of LSTMs and
// feature selection for human action prediction"): distances of the tracked joints, of their
// orientation rays and of the gaze ray to each goal, and the cumulative gaze count.
//
// Raw features are in metres (distances) or frames (cumulative gaze). Models divide them by the
// training-set mean (FeatureNormalizer). A FeatureMatrix holds one goal per row and one feature per
// column, in FeatureNames() order.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"

namespace intentsim::predictor {

/// Number of features: Euclidean and orientation distance of each tracked joint, gaze distance,
/// cumulative gaze.
inline constexpr int kNumFeatures = 2 * kNumTrackedJoints + 2;
/// Column of the Euclidean distance of joint `j` to the goal (metres).
constexpr int EuclideanFeature(TrackedJoint j) { return static_cast<int>(j); }
/// Column of the orientation distance of joint `j`: the goal's distance to the joint's forward
/// ray, forward = -Y of the joint's body frame (metres; to the ray's whole line unless
/// FeatureOptions::ray_distance says the half-line).
constexpr int OrientationFeature(TrackedJoint j) { return kNumTrackedJoints + static_cast<int>(j); }
/// Column of the gaze distance: the goal's distance to the gaze ray (metres).
inline constexpr int kGazeFeature = 2 * kNumTrackedJoints;
/// Column of the cumulative gaze: frames since the segment start whose gaze distance to the goal
/// was under FeatureOptions::cumulative_gaze_threshold_m.
inline constexpr int kCumulativeGazeFeature = 2 * kNumTrackedJoints + 1;

/// Raw features of all goals at one frame: one goal per row (num_goals x kNumFeatures).
using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, kNumFeatures, Eigen::RowMajor>;

/// Stable feature names indexed by column: "<joint>_euc" (7), "<joint>_ori" (7), "gaze",
/// "cum_gaze", with joint names from TrackedJointNames().
const std::array<std::string, kNumFeatures>& FeatureNames();
/// Column of the feature called `name`. Throws std::invalid_argument listing the known names.
int FeatureIndex(const std::string& name);
/// Columns of `names`, in order. Throws std::invalid_argument on an unknown or repeated name.
std::vector<int> FeatureIndices(const std::vector<std::string>& names);
/// Whether a larger value means "more likely the goal" (true only for cumulative gaze).
bool FeatureHigherIsBetter(int feature);

/// The reduced set of the paper's feature selection: gaze, cumulative gaze, head orientation,
/// hand position and hand orientation (the right hand; see docs/predictor.md).
const std::vector<std::string>& SelectedFeatureNames();
/// The set without gaze: head and hand positions and orientations.
const std::vector<std::string>& NoGazeFeatureNames();
/// All kNumFeatures names as a vector.
std::vector<std::string> AllFeatureNames();

/// Distance (metres) from point `p_W` to the half-line from `origin_W` along the unit vector
/// `direction_W`. A point behind the origin is at its distance to the origin.
double PointToRayDistance(const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                          const Eigen::Vector3d& direction_W);
/// Distance (metres) from point `p_W` to the whole line through `origin_W` along the unit vector
/// `direction_W`: a point behind the origin is at its distance to the line as well.
double PointToLineDistance(const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                           const Eigen::Vector3d& direction_W);

/// What the orientation and gaze distances measure to (docs/predictor.md, "Goals behind a
/// ray"): the whole line of the direction (the default) or the half-line ahead of the origin.
enum class RayDistance { kLine, kHalfLine };
/// "line" or "half-line".
const std::string& RayDistanceName(RayDistance rule);
/// Inverse of RayDistanceName. Throws std::invalid_argument listing the known names.
RayDistance ParseRayDistance(const std::string& name);
/// PointToLineDistance or PointToRayDistance, as `rule` says.
double RayDistanceTo(RayDistance rule, const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                     const Eigen::Vector3d& direction_W);

/// Options of the feature extractor.
struct FeatureOptions {
  /// A frame counts towards cumulative gaze when the gaze distance is below this (metres).
  double cumulative_gaze_threshold_m = 0.1;
  /// Gaze distance used before the first valid gaze sample of a segment (metres). Invalid samples
  /// after that hold the last valid distance.
  double missing_gaze_distance_m = 2.0;
  /// The orientation features and the gaze distance measure to the line or to the half-line.
  RayDistance ray_distance = RayDistance::kLine;
  /// Throws std::invalid_argument unless both values are finite and positive.
  void Validate() const;
};

/// Streaming feature computation: one Update per 120 Hz frame, O(num_goals), no allocation once
/// Reset has sized the buffers.
///
/// Frames whose joint poses or goal positions are not finite, or so large that a distance
/// overflows (1e300 m), are skipped: the features keep their previous values and
/// skipped_frames() counts them. A gaze sample whose distance overflows counts as invalid. Invalid
/// gaze samples hold the previous gaze distance and do not count towards cumulative gaze;
/// invalid_gaze_frames() counts them.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(FeatureOptions options = {});

  /// Starts a new segment with `num_goals` goals: cumulative gaze and gaze history cleared.
  /// Throws std::invalid_argument when num_goals < 1.
  void Reset(int num_goals);
  /// Computes the features of `frame`. Returns false when the frame was skipped (not finite).
  /// Throws std::invalid_argument when frame.p_WG does not have num_goals() rows.
  bool Update(const Frame& frame);

  /// Raw features of the last frame (num_goals x kNumFeatures); zero before the first Update.
  const FeatureMatrix& features() const { return features_; }
  int num_goals() const { return static_cast<int>(features_.rows()); }
  /// Frames skipped since construction because a pose or goal position was not finite.
  int skipped_frames() const { return skipped_frames_; }
  /// Frames since construction whose gaze sample was invalid (held the previous distance).
  int invalid_gaze_frames() const { return invalid_gaze_frames_; }
  const FeatureOptions& options() const { return options_; }

 private:
  FeatureOptions options_;
  FeatureMatrix features_;
  FeatureMatrix previous_;  // the features before the frame being computed
  bool have_gaze_ = false;  // a valid gaze sample was seen in this segment
  int skipped_frames_ = 0;
  int invalid_gaze_frames_ = 0;
};

/// Running sums of raw features for the training-set mean (Welford-free: plain sums, the counts
/// are small enough for double precision).
class FeatureMeanAccumulator {
 public:
  FeatureMeanAccumulator();
  /// Adds every row of `features` (one goal per row).
  void Add(const FeatureMatrix& features);
  /// Adds the rows another accumulator saw (partial sums of one recording, merged in a fixed
  /// order so that the mean does not depend on the thread count).
  void Merge(const FeatureMeanAccumulator& other);
  /// Number of rows added.
  long long count() const { return count_; }
  /// Mean of each feature (kNumFeatures). A mean that is not positive (for example cumulative
  /// gaze that never fired) is replaced by 1 so that normalisation is the identity for it.
  /// Throws std::invalid_argument when nothing was added.
  Eigen::VectorXd Mean() const;

 private:
  Eigen::Matrix<double, kNumFeatures, 1> sum_;
  long long count_ = 0;
};

/// Pearson correlations between the features over many (frame, goal) rows.
class FeatureCorrelationAccumulator {
 public:
  FeatureCorrelationAccumulator();
  /// Adds every row of `features`.
  void Add(const FeatureMatrix& features);
  /// Adds the rows another accumulator saw (as FeatureMeanAccumulator::Merge).
  void Merge(const FeatureCorrelationAccumulator& other);
  long long count() const { return count_; }
  /// Correlation matrix (kNumFeatures x kNumFeatures); 0 off the diagonal for constant features,
  /// 1 on the diagonal. Throws std::invalid_argument with fewer than two rows.
  Eigen::MatrixXd Correlation() const;

 private:
  Eigen::Matrix<double, kNumFeatures, 1> sum_;
  Eigen::Matrix<double, kNumFeatures, kNumFeatures> sum_outer_;
  long long count_ = 0;
};

}  // namespace intentsim::predictor
