#pragma once
// The gaze model of the scripted human: eye-hand timing, fixations and saccades, glances, head-eye
// coordination, blinks, dropouts and eye-tracker errors, with every parameter a plain field with
// its default (sources in docs/synthetic-humans.md). The tracker writes samples as MoGaze stores
// them: a gaze vector in the eye-tracker frame (camera style: +z forward, +x right, +y down) of
// length kGazeVectorLength, the calibration rotation tracker -> goggles, and a confidence.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace intentsim::sim {

/// Length of the synthetic gaze vector g (columns 2..4). Large, so humoro's normalize(R g - p)
/// and the exact normalize(R g) agree to ~0.1 degree.
inline constexpr double kGazeVectorLength = 1000.0;

/// Per-participant gaze parameters (defaults and their sources: docs/synthetic-humans.md).
struct GazeParams {
  // Eye-hand timing (Land et al. 1999; Johansson et al. 2001; Bowman et al. 2009).
  double lead_median_sec = 0.55;  ///< gaze on the object before reach onset, median
  double lead_sigma_log = 0.30;   ///< lognormal spread of the lead
  double lead_min_sec = 0.30;     ///< clamp of the long-lead component
  double lead_max_sec = 0.90;
  double short_lead_probability = 0.25;  ///< share of grasps with a short lead (Wolf 2021)
  double short_lead_min_sec = 0.10, short_lead_max_sec = 0.30;
  /// Share of grasps whose gaze lands on the object only around reach onset (late component).
  double late_lead_probability = 0.40;
  /// Late leads: the eyes arrive between this long after and before reach onset (min < 0 =
  /// after the hand has started).
  double late_lead_min_sec = -0.55, late_lead_max_sec = 0.10;
  double exit_delay_median_sec = 0.10;  ///< gaze leaves the object after lift-off, median
  double exit_delay_sigma_log = 0.50;
  /// The drawn exit delay is clamped to [exit_delay_min_sec, exit_delay_max_sec] (X).
  double exit_delay_min_sec = 0.03, exit_delay_max_sec = 0.4;
  /// Share of grasps whose gaze exit is timed from contact (grasp completion), not lift-off.
  double exit_at_contact_probability = 0.5;
  /// Share of grasps whose gaze leaves the object for the next target before the hand is on it,
  /// between early_exit_max_sec and early_exit_min_sec before contact (the eyes move on to the
  /// next target about when the grasp is made, Johansson et al. 2001, and often before the
  /// current manipulation is complete, Land & Hayhoe 2001; in MoGaze the hand's distance
  /// becomes the better cue in the last moments before the grasp; calibrated).
  double early_exit_probability = 0.3;
  double early_exit_min_sec = 0.05, early_exit_max_sec = 0.35;
  double place_lead_min_sec = 0.50;  ///< placement fixated at least this long before release
  double release_hold_sec = 0.10;    ///< gaze stays on the placement after release
  // Fixations and saccades (Carpenter 1988; Cohen & Fischer; Helsen et al. 1998).
  double fixation_median_sec = 0.30, fixation_sigma_log = 0.50;
  double fixation_min_sec = 0.08, fixation_max_sec = 1.50;
  double refixation_amplitude_deg = 1.5;  ///< small re-fixations on the same target
  /// Re-fixations of one target (the object, the placement) follow each other after the drawn
  /// fixation time, at least this long (X).
  double refixation_min_sec = 0.25;
  double saccade_slope_ms_per_deg = 2.2, saccade_intercept_ms = 21.0;
  double hypometric_gain = 0.93;       ///< primary saccade lands at this share (> 10 deg)
  double corrective_delay_sec = 0.15;  ///< corrective saccade after the primary
  // Glances (Land & Hayhoe 2001; Mennie et al. 2007; Patla & Vickers 2003).
  double distractor_rate_hz = 0.20;       ///< glances at other objects while busy
  double idle_distractor_rate_hz = 0.50;  ///< glances at other objects while idle
  double look_ahead_probability = 0.35;   ///< look-ahead to the next object 2-4 s early
  /// A look-ahead starts between these two times before the next reach onset and lasts
  /// between look_ahead_duration_min_sec and _max_sec (uniform).
  double look_ahead_min_sec = 2.0, look_ahead_max_sec = 4.0;
  double look_ahead_duration_min_sec = 0.2, look_ahead_duration_max_sec = 0.4;
  /// No look-ahead falls on the hand's flight to the object: from the object's fixation until
  /// this long after contact (nor on the placement's fixation; X).
  double busy_after_contact_sec = 0.1;
  /// Scripted distractors (ScriptedAction::distractors) share the approach before the object's
  /// fixation, up to scripted_glance_end_sec before it, in equal slots of at least
  /// scripted_glance_min_slot_sec. Each glance lasts scripted_glance_slot_share of its slot, at
  /// most scripted_glance_max_sec, and starts where its target is most in front of the body:
  /// start times tried every scripted_glance_step_sec, the angle to the target taken every
  /// scripted_glance_check_sec over the glance (X).
  double scripted_glance_end_sec = 0.05, scripted_glance_min_slot_sec = 0.15;
  double scripted_glance_slot_share = 0.8, scripted_glance_max_sec = 0.5;
  double scripted_glance_step_sec = 0.05, scripted_glance_check_sec = 0.1;
  /// Share of distractor glances at another object; the rest go to a macro location's
  /// furniture.
  double distractor_object_share = 0.75;
  /// Fixations while idle and while walking last the drawn fixation time (fixation_*) times
  /// these factors.
  double idle_fixation_factor = 1.5, walk_fixation_factor = 1.6;
  /// Re-fixation jitter: standard deviation per axis of the fixated point about its target,
  /// metres, on an object (held, located while idle, or a distractor), on the placement before
  /// release, on the previous placement and on the object or its neighbours while walking, on
  /// a walk's destination, and on furniture glanced at as a distractor.
  double object_jitter_m = 0.01, spot_jitter_m = 0.015, approach_jitter_m = 0.02,
         destination_jitter_m = 0.05, furniture_jitter_m = 0.15;
  /// A walk's destination (between the furniture's origin and the placement point) and the
  /// look-away point are fixated destination_height_m above the placement point, the placement
  /// spot_height_m above it. The look-away point (approaches that must not look at the object)
  /// lies look_away_side_m along the furniture's front from the object, on the side nearer the
  /// furniture's centre (X).
  double destination_height_m = 0.05, spot_height_m = 0.01, look_away_side_m = 0.4;
  double path_fixation_share = 0.30;    ///< share of a walk spent looking at the path ahead
  double path_lookahead_m = 1.5;        ///< path fixations this far ahead of the feet
  double destination_switch_sec = 1.0;  ///< gaze moves from the destination to the object
  /// Share of the idle fixations that locate the next object (Land, Mennie & Rusted 1999).
  double idle_next_object_share = 0.40;
  /// Share of destination fixations (walking and deciding) on a neighbour of the object
  /// (another object within neighbour_radius_m) instead of the object or its furniture.
  double neighbour_share = 0.60;
  double neighbour_radius_m = 0.7;
  /// After the switch, share of fixations on the object itself (the rest: its neighbours).
  double switch_object_share = 0.45;
  /// Share of actions that re-fixate the previous placement once during the approach.
  double previous_spot_probability = 0.10;
  // Head-eye coordination (Freedman & Sparks 1997; Stahl 1999; Freedman 2008).
  /// Gaze shifts within this amplitude (about the head's present direction) are made by the
  /// eyes alone (the eye-only range, 15-20 deg, Stahl 1999); larger ones recruit the head.
  double head_dead_zone_deg = 14.0;
  /// The head's share of a shift's amplitude beyond the dead zone (slope 0.6-0.9 of head over
  /// gaze amplitude, Stahl 1999; Freedman & Sparks 1997). Pitch and yaw alike: looking down at a
  /// table flexes the neck.
  double head_gain = 0.80;
  /// The head's share in pitch relative to its share in yaw (1: the same).
  double head_pitch_share = 1.0;
  /// The head's move to its goal: critically damped, 90 % done in head_settle_sec (head
  /// movements of 20-60 deg gaze shifts last 0.2-0.5 s, Freedman & Sparks 1997; 0.28 s calibrated
  /// on S2 of `intentsim stats`), never faster
  /// than head_max_speed_deg_per_sec (peaks of 200-400 deg/s in reaching, Freedman 2008).
  double head_settle_sec = 0.28;
  double head_max_speed_deg_per_sec = 300.0;
  /// After a large shift the eyes stay at most this far from the head's direction (the rest of
  /// the shift is the head's).
  double eye_residual_max_deg = 20.0;
  /// Eye-in-head limit: beyond it the gaze waits for the head (oculomotor range about 45-50
  /// deg, Guitton & Volle 1987).
  double eye_range_deg = 45.0;
  double head_hand_weight = 0.10;  ///< head pulled toward the hand goal during reaches
  /// The eyes' rest direction, this far below the head's forward axis (the normal line of
  /// sight, 10-15 deg below the horizontal with the head erect). The head's dead zone is about
  /// it; the eyes reach eye_range_deg above the forward axis and eye_range_deg below the rest.
  double eye_rest_pitch_deg = 10.0;
  /// The head's limits relative to the base frame: yaw either way, pitch up and down.
  double head_yaw_max_deg = 80.0, head_pitch_up_max_deg = 40.0, head_pitch_down_max_deg = 60.0;
  /// Stride-locked head yaw at full gait amplitude, radians (1.7 deg).
  double stride_head_yaw_rad = 0.03;
  /// Saccades larger than this land at hypometric_gain; shifts larger than blink_shift_min_deg
  /// may come with a blink of blink_on_large_shift_probability, lasting (lognormal, blink_*)
  /// shift_blink_min_sec to shift_blink_max_sec.
  double hypometric_min_deg = 10.0, blink_shift_min_deg = 40.0;
  double shift_blink_min_sec = 0.08, shift_blink_max_sec = 0.5;
  /// A fixation that must arrive (a scripted lead) has arrived when the ray is this close to
  /// its target, metres.
  double arrive_radius_m = 0.1;
  /// No path fixation lasts into a walk's last path_fixation_end_sec (the floor ahead is under
  /// the furniture there).
  double path_fixation_end_sec = 0.8;
  // Blinks and dropouts (Bentivoglio et al. 1997; Stern et al. 1984; Nyström et al. 2024).
  double blink_rate_per_min = 15.0;
  double blink_duration_median_sec = 0.20, blink_duration_sigma_log = 0.35;
  double blink_on_large_shift_probability = 0.40;  ///< blink with shifts beyond 40 deg
  double dropout_rate_per_min = 1.0;               ///< non-blink data loss
  double dropout_max_sec = 0.40;
  // Tracker errors (Kassner et al. 2014; MacInnes et al. 2018; Ehinger et al. 2019).
  double bias_deg = 1.0;             ///< per-session calibration bias magnitude
  double noise_deg = 0.20;           ///< white noise, RMS per axis
  double drift_deg_per_10min = 0.4;  ///< random-walk drift of the bias
  double motion_noise_deg = 0.5;     ///< extra noise at full walking speed
  double confidence_mean = 0.93;     ///< confidence of good samples
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Saccade duration for an amplitude in degrees: D = slope * A + intercept (Carpenter 1988).
double SaccadeDurationSec(const GazeParams& params, double amplitude_deg);

/// Draws from a lognormal with the given median and sigma of log, clamped to [lo, hi].
double SampleLogNormal(std::mt19937_64& rng, double median, double sigma_log, double lo, double hi);

/// The head's part of a gaze shift of `amplitude_deg` about the head's present direction
/// (degrees): zero within the dead zone, head_gain times the excess beyond it.
double HeadShiftDeg(const GazeParams& params, double amplitude_deg);

/// Rotation from the camera-style eye-tracker frame (+z forward, +x right, +y down) to the
/// goggles frame (MoGaze body convention: forward -Y, left +X, up +Z), with a small mounting
/// rotation `mount` (axis-angle, radians, in the goggles frame).
Eigen::Quaterniond TrackerCalibration(const Eigen::Vector3d& mount);

/// Sample-level errors of the eye tracker over one recording: calibration bias with slow drift,
/// white noise, blinks and dropouts with confidence ramps. Precomputed for `num_frames` frames at
/// `fps` from its own random stream; then queried per frame without allocation.
class TrackerErrorModel {
 public:
  TrackerErrorModel(const GazeParams& params, int num_frames, double fps, std::uint64_t seed);
  /// Adds a blink of `duration_sec` starting at frame `start` (blinks tied to large gaze shifts).
  void AddBlink(int start, double duration_sec);
  /// Applies the errors of frame `index` to the true unit gaze direction in the tracker frame:
  /// writes the measured direction (unit) and the confidence in [0, 1]. `motion` in [0, 1]
  /// scales the motion noise (walking).
  void Apply(int index, double motion, const Eigen::Vector3d& true_T, Eigen::Vector3d* measured_T,
             double* confidence);
  /// Number of frames with confidence below 0.6 so far applied.
  int low_confidence_frames() const { return low_confidence_frames_; }

 private:
  GazeParams params_;
  double fps_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector2d bias_rad_ = Eigen::Vector2d::Zero();
  std::vector<float> loss_;             // per frame: 0 = good, 1 = fully lost (blink or dropout)
  std::vector<Eigen::Vector2f> drift_;  // per frame drift of the bias, radians
  int low_confidence_frames_ = 0;
};

}  // namespace intentsim::sim
