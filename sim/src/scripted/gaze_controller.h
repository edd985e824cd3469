#pragma once
// The eyes and the head of the scripted human frame by frame (private to intentsim::sim): which
// fixation of the timeline is active, the saccade to it (minimum-jerk, hypometric primary and
// corrective saccade, blinks on large shifts), the head's share of each shift beyond its dead
// zone, reached by a critically damped, speed-limited move, and the eyes' range about the head.
// Immutable parameters, mutable state, one step per frame (docs/synthetic-humans.md, "Gaze").
//
// Angles: yaw left positive and pitch down positive, relative to the base frame B (level,
// yawed with the body), radians.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "angles.h"
#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/motion.h"
#include "scripted/gaze_timeline.h"

namespace intentsim::sim::scripted {

/// The controller's parameters, derived once from the participant's GazeParams.
struct GazeControlParams {
  explicit GazeControlParams(const GazeParams& gaze);
  GazeParams gaze;
  double head_omega;      ///< natural frequency of the head's move, rad/s (head_settle_sec)
  double head_max_speed;  ///< GazeParams::head_max_speed_deg_per_sec, rad/s
  double eye_range;       ///< GazeParams::eye_range_deg, radians
  double eye_rest;  ///< GazeParams::eye_rest_pitch_deg (below the head's forward axis), radians
  double eye_residual_max;  ///< GazeParams::eye_residual_max_deg, radians
};

/// The eyes' and the head's state, carried from frame to frame.
struct GazeControlState {
  size_t fixation = 0;                                ///< index of the active fixation
  size_t previous_fixation = 0;                       ///< the one the saccade comes from
  double saccade_start_sec = 0.0, saccade_sec = 0.0;  ///< primary saccade: start, duration
  double saccade_gain = 1.0;    ///< share of the shift the primary saccade covers
  double corrective_sec = 0.0;  ///< duration of the corrective saccade
  Eigen::Vector3d last_dir_W = Eigen::Vector3d(0, -1, 0);  ///< last frame's gaze, world, unit
  double head_yaw = 0.0, head_pitch = 0.0;                 ///< radians
  Eigen::Vector2d head_rate = Eigen::Vector2d::Zero();     ///< yaw and pitch rates, rad/s
  /// The eyes' offset from the head that the head keeps for the active fixation (yaw, pitch
  /// about the eyes' rest): what is left of the shift to it after the head's share.
  Eigen::Vector2d eye_residual = Eigen::Vector2d::Zero();
  bool residual_set = false;  ///< eye_residual was set for the first fixation
  /// The base frame's yaw in the last frame (the head's speed limit holds in the world).
  std::optional<double> base_yaw;
  /// Added to the head's goal: where the head was kept clear of furniture it keeps away from
  /// it for a while (AdoptHeadChange adds to it; it fades with kClearanceMemorySec).
  Eigen::Vector2d clearance_offset = Eigen::Vector2d::Zero();
};

/// The time constant with which GazeControlState::clearance_offset fades, seconds.
inline constexpr double kClearanceMemorySec = 0.5;

/// The world point of a gaze target in the current frame.
using GazeTargetFn = std::function<Eigen::Vector3d(const GazeTarget&)>;

/// What one frame's step needs of the body.
struct GazeStepInputs {
  double t_sec = 0.0;                                  ///< time of the frame
  Eigen::Vector3d p_WE = Eigen::Vector3d::Zero();      ///< eye position (last frame's goggles)
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< rotation of the base frame
  /// The right hand's target while it moves to a grasp or place: the head turns toward it too
  /// (GazeParams::head_hand_weight).
  std::optional<Eigen::Vector3d> p_WHandGoal;
};

/// What one frame's step gives besides the state.
struct GazeStepResult {
  Eigen::Vector2d gaze_angles = Eigen::Vector2d::Zero();  ///< the gaze's yaw and pitch
  /// A blink comes with the saccade that starts in this frame: its duration, seconds.
  std::optional<double> blink_sec;
};

/// One frame: moves to the fixation due at `in.t_sec` (early for one that must arrive at its
/// time), starts the saccade to it (drawing a blink from `blink_rng` for large shifts) and sets
/// the head's share of the shift, then moves the head toward its goal (the gaze less the eyes'
/// residual offset), critically damped and speed-limited, within its limits. `fixations`
/// non-empty, ordered by time.
GazeStepResult StepGaze(const GazeControlParams& params, const std::vector<Fixation>& fixations,
                        const GazeTargetFn& target_point, const GazeStepInputs& in,
                        std::mt19937_64* blink_rng, GazeControlState* state);

/// The direction of the eyes from `p_WE` at `t_sec` (world, unit): toward the active target,
/// between the previous target and it while the saccades of `state` are under way.
Eigen::Vector3d GazeDirection(const GazeControlParams& params,
                              const std::vector<Fixation>& fixations,
                              const GazeTargetFn& target_point, const GazeControlState& state,
                              double t_sec, const Eigen::Vector3d& p_WE);

/// `d_W` (unit) limited to the eyes' range about the goggles' forward axis (-Y of R_WG): beyond
/// it the gaze waits for the head and body. The range reaches eye_rest further down.
Eigen::Vector3d LimitToEyeRange(const GazeControlParams& params, const Eigen::Matrix3d& R_WG,
                                const Eigen::Vector3d& d_W);

/// After the head's angles of `state` were changed from outside the controller (the head kept
/// clear of furniture): the change from `yaw0`, `pitch0` (the angles the step gave) is held to
/// what the head's speed limit allows in one frame, the head's
/// rates take the change, and the head's goal keeps the whole change for the next frames
/// (clearance_offset).
void AdoptHeadChange(const GazeControlParams& params, double yaw0, double pitch0,
                     GazeControlState* state);

/// Writes the head's angles of `state` into `cmd`, the yaw with the stride-locked oscillation
/// of the gait (GazeParams::stride_head_yaw_rad at full amplitude).
void CommandHead(const GazeParams& params, const GazeControlState& state, BodyCommand* cmd);

}  // namespace intentsim::sim::scripted
