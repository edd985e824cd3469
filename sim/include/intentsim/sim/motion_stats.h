#pragma once
// How far a folder of MoGaze-layout recordings (real or synthetic) is from the real MoGaze: the
// published statistics of the real recordings, computed by their own protocols (S1, the
// zero-velocity forecast error; S2, the mean head-gaze angle), and plausibility statistics of the
// motion (head and wrist speeds, walking and foot skating, elbow angles, placed objects,
// furniture penetration), each with its real reference or physical limit. docs/stats.md gives
// the protocols.
//
//   MotionStats s = ComputeMotionStats(HumanModel::MoGaze(), recording, params);
//   StatsSummary all = ComputeFolderStats("data", {}, params);
//   std::cout << FormatStatsTable(all, params);

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "intentsim/predictor/features.h"
#include "intentsim/sim/contact_survey.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {

/// Horizons of S1 (zero-velocity forecast error), in samples at 30 Hz: 100, 200, 300, 500, 700 and
/// 1000 ms.
inline constexpr std::array<int, 6> kForecastHorizons = {3, 6, 9, 15, 21, 30};

/// A real-MoGaze reference of S1 for one test participant: the error at kForecastHorizons and the
/// mean over horizons 1..30, millimetres.
struct ForecastReference {
  int participant = 0;
  std::array<double, 7> error_mm{};
};

/// S1, the zero-velocity ("repeat the last observed pose") forecast error of the real MoGaze
/// recordings per test participant (Hu et al., GazeMotion, IROS 2024, its baseline columns).
inline constexpr std::array<ForecastReference, 4> kRealZeroVelocityErrorMm = {{
    {1, {64.9, 130.7, 197.0, 328.9, 456.1, 628.6, 334.5}},
    {2, {67.9, 137.7, 208.9, 352.9, 494.4, 687.0, 361.4}},
    {6, {62.0, 124.6, 187.4, 312.6, 434.0, 598.4, 318.3}},
    {7, {60.2, 121.1, 182.1, 304.8, 427.8, 595.2, 313.4}},
}};

/// A real-MoGaze reference of S2 for one test participant, degrees.
struct HeadGazeReference {
  int participant = 0;
  double test_deg = 0.0;   ///< on the test participant
  double other_deg = 0.0;  ///< on the other (training) participants
};

/// S2, the mean angle between the head's forward axis and the gaze direction on the real MoGaze
/// recordings per test participant (Hu et al., Pose2Gaze, TVCG 2024, its head-direction baseline).
inline constexpr std::array<HeadGazeReference, 4> kRealHeadGazeAngleDeg = {{
    {1, 13.9, 17.7},
    {4, 13.0, 17.5},
    {6, 20.4, 16.9},
    {7, 22.4, 15.7},
}};

/// Share by which a figure may leave the real range of S1 and S2 and still be in the band.
inline constexpr double kRealBandMargin = 0.15;

/// The real range of S1 (lowest and highest over kRealZeroVelocityErrorMm) at `column` of
/// ForecastReference::error_mm (0-5: kForecastHorizons, 6: the mean), millimetres. Throws
/// std::out_of_range on another column.
std::pair<double, double> RealForecastRangeMm(int column);
/// The real range of S2 over the test participants (HeadGazeReference::test_deg), degrees.
std::pair<double, double> RealHeadGazeRangeDeg();

/// Parameters of the statistics: the protocols' choices (defaults = the published protocols) and
/// the plausibility thresholds.
struct StatsParams {
  /// Recordings left out (by name, e.g. "p3_1"): MoGaze's p3_1 has no gaze, and the publications
  /// drop p7_2 for its poor gaze.
  std::vector<std::string> skip_recordings = {"p3_1", "p7_2"};
  /// Gaze samples below this confidence are bad (trimming, the share rule, held directions).
  double min_gaze_confidence = 0.6;
  /// A trimmed segment is kept when at least this share of its samples is good.
  double min_good_share = 0.8;
  /// Downsampling: every N-th frame from the segment's start (120 Hz -> 30 Hz).
  int sample_step_frames = 4;
  /// S1 windows: observed and predicted samples.
  int observed_samples = 10;
  int predicted_samples = 30;
  /// S2: each kept segment is cut to its last this many frames (3 s at 120 Hz).
  int head_gaze_last_frames = 360;
  /// Gaze direction normalize(R_g R_c g - p), as humoro and the publications compute it; false:
  /// the exact normalize(R_g R_c g). Equal for synthetic files (|g| ~ 1000).
  bool humoro_gaze_direction = true;

  /// Frames whose head (and neck) forward axis turns faster are counted, degrees per second.
  double head_speed_limit_deg_per_sec = 600.0;
  /// Window before each grasp in which the right wrist's peak speed is taken, seconds.
  double pregrasp_window_sec = 1.5;
  /// A frame is walking when the pelvis moves horizontally faster than this, m/s ...
  double walking_speed_m_per_sec = 0.25;
  /// ... its speed taken over this long either side of the frame (centred difference), seconds.
  double walking_half_window_sec = 0.1;
  /// The lower foot's speed is taken over this long either side of the frame, seconds.
  double foot_half_window_sec = 1.0 / 120.0;
  /// A released object has settled this long after its release, seconds.
  double settle_sec = 0.5;
  /// A settled object that moves farther than this before it is grasped again counts, metres.
  double placed_move_limit_m = 0.01;
  /// Gaze on the target: the gaze is checked this long before each grasp, seconds.
  double gaze_lead_sec = 0.35;

  /// Also survey human-furniture contacts (World::HumanFurnitureContacts; expensive).
  bool contacts = false;
  /// With `contacts`: every N-th frame.
  int contact_step = 1;
  /// Gaze on target: which distance to the gaze ray ranks the goals (the predictor's gaze cue).
  predictor::RayDistance gaze_ray_distance = predictor::RayDistance::kLine;

  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// A distribution of values in fixed-width bins: quantiles to within one bin (clamped to the
/// exact minimum and maximum, so a constant value comes back exactly), exact count, min and max.
/// Memory is fixed whatever the number of values (a recording's 100,000 frames or forty).
/// Values outside [lo, hi) fall in the first or last bin. Merging adds counts (order-free).
class Histogram {
 public:
  Histogram() = default;
  /// Bins of width `bin` over [lo, hi). Throws std::invalid_argument unless lo < hi and bin > 0.
  Histogram(double lo, double hi, double bin);
  void Add(double value);
  /// Adds the counts of `other`, which must have the same bins (std::invalid_argument).
  void Merge(const Histogram& other);
  std::int64_t count() const { return count_; }
  /// Smallest and largest value added; nullopt when empty.
  std::optional<double> min() const;
  std::optional<double> max() const;
  /// The q-quantile (q in [0, 1]) by numpy's linear rule, each value placed in its bin
  /// (the smallest and the largest exactly); nullopt when empty.
  std::optional<double> Quantile(double q) const;

 private:
  double OrderStatistic(std::int64_t r) const;  // the r-th smallest value (0-based), estimated

  double lo_ = 0.0, bin_ = 1.0;
  std::vector<std::int64_t> counts_;
  std::int64_t count_ = 0;
  double min_ = 0.0, max_ = 0.0;
};

/// The statistics of one recording, or of several merged. Sums and counts, so that merging
/// recordings gives the statistics of their union.
struct MotionStats {
  // Selection.
  int segments = 0;         ///< segments considered (all but the last)
  int segments_kept = 0;    ///< of them, kept by the confidence rules
  int segments_s1 = 0;      ///< kept segments of at least observed + predicted samples
  std::int64_t frames = 0;  ///< frames of the recordings (plausibility statistics)

  // S1: sum over windows of the mean joint distance at horizon k = 1..predicted (metres).
  std::vector<double> forecast_error_sum_m;
  std::int64_t forecast_windows = 0;
  // S2: sum of the head-gaze angles (degrees) and the number of samples.
  double head_gaze_sum_deg = 0.0;
  std::int64_t head_gaze_samples = 0;

  // Head and neck: angular speed of the forward axis between consecutive frames (deg/s; at most
  // 180 deg a frame, 21,600 deg/s).
  Histogram head_speed_deg_per_sec{0.0, 21600.0, 0.5};
  Histogram neck_speed_deg_per_sec{0.0, 21600.0, 0.5};
  std::int64_t head_frames_over_limit = 0;
  std::int64_t neck_frames_over_limit = 0;
  /// Elevation of the head's forward axis over all frames, and of the gaze over its good samples.
  Histogram head_elevation_deg{-90.0, 90.0, 0.01};
  Histogram gaze_elevation_deg{-90.0, 90.0, 0.01};
  // Wrists: speed of both wrists between consecutive frames (m/s).
  Histogram wrist_speed_m_per_sec{0.0, 20.0, 0.001};
  /// Peak right-wrist speed in the window before each grasp, one per grasp (m/s).
  std::vector<double> pregrasp_peak_speed_m_per_sec;
  // Walking.
  std::int64_t walking_frames = 0;
  Histogram walking_speed_m_per_sec{0.0, 10.0, 0.0005};
  /// The lower foot's horizontal speed over the walking frames (m/s).
  Histogram foot_speed_m_per_sec{0.0, 10.0, 0.0005};
  // Elbows: included angle shoulder-elbow-wrist of both arms (degrees).
  Histogram elbow_angle_deg{0.0, 180.0, 0.01};
  // Placed objects.
  int releases = 0;  ///< releases with a settled pose before the next grasp or the end
  double placed_max_move_m = 0.0;  ///< largest move of a settled object before its next grasp
  int releases_moved = 0;          ///< releases whose settled object moved beyond the limit
  double settling_max_m = 0.0;     ///< largest move from the release frame to the settled pose
  // Gaze on target.
  int grasps_with_gaze = 0;       ///< grasps with a good gaze sample at the checked frame
  int grasps_gaze_on_target = 0;  ///< of them, the nearest goal to the gaze line is the grasped
  // Furniture contacts (StatsParams::contacts).
  std::optional<ContactSurvey> contacts;

  /// Adds `other` (another recording) to these statistics.
  void Merge(const MotionStats& other);

  /// S1 error at horizon k (1-based, samples), millimetres; nullopt without windows.
  std::optional<double> ForecastErrorMm(int k) const;
  /// S1 mean over horizons 1..predicted, millimetres; nullopt without windows.
  std::optional<double> MeanForecastErrorMm() const;
  /// S2 mean head-gaze angle, degrees; nullopt without samples.
  std::optional<double> HeadGazeAngleDeg() const;
  /// Median of the pre-grasp peaks; nullopt without grasps.
  std::optional<double> MedianPregraspPeak() const;
};

/// A segment kept by the common selection, trimmed to its first and last good gaze sample
/// (frames, inclusive).
struct ActionWindow {
  int segment = 0;  ///< index into Recording::segments
  int start = 0;
  int end = 0;
};

/// The common selection of S1 and S2 (docs/stats.md): every segment but the last, trimmed to its
/// first and last good gaze sample (confidence >= min_gaze_confidence and a computable
/// direction), kept when at least min_good_share of the trimmed frames are good. Empty for a
/// recording without gaze or goggles.
std::vector<ActionWindow> SelectActionWindows(const Recording& recording,
                                              const StatsParams& params);

/// The statistics of one recording (docs/stats.md). Forward kinematics once per frame. Contacts
/// (params.contacts) need `scene`. Throws std::invalid_argument on invalid params, or contacts
/// without a scene.
MotionStats ComputeMotionStats(const HumanModel& model, const Recording& recording,
                               const StatsParams& params, const SceneModel* scene = nullptr);

/// The statistics of one recording, by name.
struct RecordingStats {
  std::string name;
  int participant = 0;
  MotionStats stats;
};

/// The statistics of a folder: per recording (name order), per participant, overall.
struct StatsSummary {
  std::string folder;
  std::vector<RecordingStats> recordings;
  std::vector<std::string> skipped;  ///< recordings left out by StatsParams::skip_recordings
  std::vector<std::pair<int, MotionStats>> participants;  ///< in participant order
  MotionStats overall;
};

/// Called after each recording: (recordings done, recordings in all). May throw to stop.
using StatsProgress = std::function<void(int done, int total)>;

/// Reads every recording in `dir` of the `participants` (all when empty) except the skipped
/// ones and computes their statistics on `threads` threads (the result does not depend on it).
/// Throws std::runtime_error when `dir` is not a folder or holds no recording,
/// std::invalid_argument when a participant has no recording there or every recording is
/// skipped, and what ReadRecording throws.
StatsSummary ComputeFolderStats(const std::string& dir, const std::vector<int>& participants,
                                const StatsParams& params, int threads = 1,
                                const StatsProgress& progress = {},
                                const SceneModel* scene = nullptr,
                                const HumanModel& model = HumanModel::MoGaze());

/// Whether `value` lies in the band of a real range [lo, hi]: [lo (1 - m), hi (1 + m)] with m =
/// kRealBandMargin.
bool InRealBand(double value, double lo, double hi);

/// The statistics as a text table: S1 and S2 per recording, participant and overall beside the
/// real references and their band, the plausibility statistics per participant and overall
/// beside their limits; each figure marked `ok` inside its band or limit, `OUT` outside.
std::string FormatStatsTable(const StatsSummary& summary, const StatsParams& params);

}  // namespace intentsim::sim
