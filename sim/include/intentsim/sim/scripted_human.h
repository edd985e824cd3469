#pragma once
// The scripted human: a participant (skeleton, speed, gaze parameters) carries out a session's task
// program in the Bullet world and produces a complete MoGaze recording: 66 joint values per frame,
// the poses of every scene body and of the goggles, eye-tracker samples with calibration and
// confidence, and the segmentation (null while no object moves, the object's name from lift-off to
// release).
//
// Each pick-and-place action: idle, walk to the object on a collision-free path (A* on a floor
// grid around the furniture, corners cut, smooth speed ramps, turning on the spot), reach with the
// right hand (two overlapping minimum-jerk sub-movements via a pre-grasp point, trunk lean and
// crouch for low targets, analytic arm IK), grasp, lift, carry to the placement, place (the object
// is released and settles on its support in Bullet), return the hand to neutral. Gaze follows the
// event timeline of docs/synthetic-humans.md.

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/motion.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/task_program.h"

namespace intentsim::sim {

/// Walking: the floor grid the paths are planned on, the heading, the steps near the ends of a
/// walk and the arms drawn in past furniture (docs/synthetic-humans.md, "Paths", "Arms drawn
/// in").
struct WalkParams {
  double grid_cell_m = 0.05;  ///< floor grid cell size
  /// Shapes count on the floor grid when they reach above grid_min_top_m and start below
  /// grid_max_bottom_m (between ankle and head height); the grid reaches grid_border_m beyond
  /// the outermost footprint.
  double grid_min_top_m = 0.05, grid_max_bottom_m = 1.9, grid_border_m = 2.0;
  /// Hard margins of the floor grid by how high a shape reaches: below the hanging hands
  /// (0.5 m), up to the hands (0.8 m), above them; while carrying, above the hands.
  double margin_legs_m = 0.24, margin_low_m = 0.22, margin_high_m = 0.32;
  double carry_margin_high_m = 0.42;
  double soft_margin_m = 0.10;  ///< the costly margin beyond the hard one
  /// A walk to a stand point closer than straight_path_m goes straight; else it is planned to
  /// the approach point in front of the stand point: the first free cell from approach_max_m out
  /// inward in approach_step_m steps (approach_step_m out when none is free), metres.
  double straight_path_m = 0.6, approach_max_m = 0.35, approach_step_m = 0.05;
  /// A walk sets off once the turn on the spot toward the path is within this angle.
  double set_off_turn_deg = 80.0;
  double min_turn_deg = 20.0;  ///< smaller turns on the spot are not made
  /// A turn on the spot lasts its angle at turn_rate_deg_per_sec plus turn_settle_sec, with
  /// small steps at step_hz (as while stepping back).
  double turn_settle_sec = 0.2, step_hz = 0.8;
  /// Each walk's speed is walk_speed times a factor drawn uniformly from this range.
  double speed_factor_min = 0.92, speed_factor_max = 1.08;
  /// The heading follows the path this far ahead with a first-order filter of this time
  /// constant.
  double heading_lookahead_m = 0.15;
  double heading_time_constant_sec = 0.18;
  /// Over the walk's last face_turn_m the heading turns to the stand point's facing and its
  /// filter stiffens; the body turns at most final_turn_rate_deg_per_sec there (a corner of the
  /// path turned it at up to ~1,600 deg/s, swinging a foot 10 cm a frame; 360 deg/s all along
  /// the walk put hips and elbows into the shelves during arrivals). A walk that ends 20 deg or
  /// more short of its final heading turns the rest on the spot.
  double face_turn_m = 0.6;
  double final_turn_rate_deg_per_sec = 300.0;
  /// Elsewhere along a walk the heading turns at most this fast (a walk setting off with up to
  /// set_off_turn_deg left of its turn had turned at up to 850 deg/s; people turn their trunk
  /// at 100-200 deg/s while walking, X).
  double walk_turn_rate_deg_per_sec = 200.0;
  /// The gait amplitude changes by at most this much a frame (full to none in 0.25 s).
  double gait_amplitude_rate = 1.0 / 30.0;
  /// Shorter steps near the ends of a walk: within near_end_start_m of the start and
  /// near_end_stop_m of the end, easing to full steps over near_end_blend_m beyond.
  double near_end_start_m = 0.5, near_end_stop_m = 0.8, near_end_blend_m = 0.3;
  /// Arms drawn in where a shape reaching the hands is within tuck_full_m of the base centre
  /// (none beyond tuck_none_m), from tuck_lead_sec ahead; not for the furniture at either end
  /// within tuck_free_ends_m of the path's ends.
  double tuck_full_m = 0.30, tuck_none_m = 0.42, tuck_lead_sec = 0.4, tuck_free_ends_m = 0.8;
  /// The arms draw in (and out) at most this much a second, from the tuck before the walk and
  /// back to none at its end (a walk that set off beside a chair drew the right hand in 15 cm
  /// within a frame; X).
  double tuck_rate_per_sec = 4.0;
  /// The right hand drawn in moves by this much, base frame (+x left, +y back, +z up), metres.
  Eigen::Vector3d tucked_hand_shift_B = Eigen::Vector3d(0.11, -0.02, 0.10);
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// The hand movements: reach, place and retract (docs/synthetic-humans.md, "Reach", "Retract").
struct HandMoveParams {
  double min_reach_sec = 0.45;  ///< the sampled reach and place durations are clamped to
  double max_reach_sec = 1.3;   ///< [min_reach_sec, max_reach_sec]
  /// The two sub-movements: the first (to the pre-grasp point, or the draw-back of a retract)
  /// ends at this share of a reach or place (of a retract); the second starts at
  /// second_start_share.
  double reach_first_share = 0.62, retract_first_share = 0.5, second_start_share = 0.5;
  /// Relative to the body, the hand's sub-movements peak at most at this speed: a long way
  /// lengthens the reach, place or retract beyond its sampled duration (unhurried prehension
  /// peaks at about 1-2 m/s, Jeannerod 1984; a 0.9 m rise to a high board in 0.37 s peaked at
  /// 4.5 m/s), m/s.
  double peak_speed_m_per_sec = 2.0;
  /// A lengthened reach or place begins earlier, during the arrival, up to this long before the
  /// person has arrived (else a slower rise lets the walking body carry the hand into a table
  /// edge), seconds.
  double max_paced_lead_sec = 1.0;
  /// Extra heights of the pre-grasp point the guarded reaches and places try, metres.
  double pre_lift_step_m = 0.06;
  /// A reach that rises first does so this far in front of the stand point, metres.
  double rise_front_m = 0.10;
  /// Gait amplitude of the arrival's last steps in the short-step variant.
  double short_arrival_step = 0.3;
  /// Share of the movement by which the lean lags the crouch in the ducking variant.
  double duck_lean_lag = 0.6;
  /// The retract lasts retract_sec times retract_factor; trunk and feet move from
  /// retract_trunk_start of it on.
  double retract_factor = 1.2, retract_trunk_start = 0.45;
  /// Retract variants: the draw-back point retract_lift_m higher, then far_draw_up_m higher and
  /// far_draw_back_m further back, metres.
  double retract_lift_m = 0.03, far_draw_up_m = 0.05, far_draw_back_m = 0.15;
  /// The pre-grasp point is this much above the grasp (side grasps; top grasps and places:
  /// pre_grasp_rise_top_m); the object is lifted by lift_m as it is drawn out; after a release
  /// the hand is drawn out release_rise_m higher, metres.
  double pre_grasp_rise_m = 0.05, pre_grasp_rise_top_m = 0.06, lift_m = 0.015;
  double release_rise_m = 0.03;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// How the right hand takes an object (docs/synthetic-humans.md, "Grasp").
struct GraspParams {
  double top_grasp_height_m = 0.03;  ///< objects lower than this (plates) are grasped from above
  /// Top grasps hold the rim rim_inset_m in from the edge; the hand's centre is palm_offset_m
  /// off the object's surface (above a plate, out from a cup's side).
  double rim_inset_m = 0.035, palm_offset_m = 0.016;
  /// Side grasps hold the object at grip_share of its height, clamped to [grip_min_m,
  /// grip_max_m]; near a high board up to high_grip_raise_m higher, at most at
  /// high_grip_max_share of the height.
  double grip_share = 0.5, grip_min_m = 0.045, grip_max_m = 0.13;
  double high_grip_raise_m = 0.03, high_grip_max_share = 0.9;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Where to stand for a reach or a placement (docs/synthetic-humans.md, "Stand points").
struct StandSiteParams {
  /// A table side facing the person scores this much more (metres of edge distance).
  double toward_side_weight_m = 0.45;
  /// Of two table sides equally near the placement, the one facing the room centre scores up
  /// to this much more (metres of edge distance).
  double room_side_weight_m = 0.05;
  /// A table side scores blocked_side_penalty_m less for each point, every side_check_step_m
  /// out to step_back_m beyond its stand point, in the hard margin of another body (a chair).
  double blocked_side_penalty_m = 10.0, side_check_step_m = 0.1;
  double step_back_m = 0.3;  ///< after a grasp or a release the person steps back up to this
  /// The step back is the longest multiple of step_back_step_m up to step_back_m that keeps
  /// clear of other bodies' hard margins.
  double step_back_step_m = 0.05;
  /// Supports higher than this are high boards: side grasps near the top, and CanPlace asks the
  /// search whether the body stays within clean_depth_m of the furniture there.
  double high_board_z_m = 1.40;
  double clean_depth_m = 0.02;
  double clear_depth_m = 0.005;  ///< a candidate this shallow ends the search
  double closer_step_m = 0.04;   ///< the stand point moves closer in these steps
  /// The trunk leans forward in lean_step_deg steps up to max_lean_deg, with lean_slack_deg
  /// more once the hand reaches; an unreachable site leans unreachable_lean_deg.
  double lean_step_deg = 5.0, max_lean_deg = 70.0, lean_slack_deg = 5.0;
  double unreachable_lean_deg = 60.0;
  double reach_tolerance_m = 2e-3;  ///< the IK's hand this close to its target reaches it
  /// Crouch for low targets: crouch_gain x (crouch_top_m - hand height), at most max_crouch_m.
  double crouch_top_m = 0.85, crouch_gain = 0.6, max_crouch_m = 0.22;
  /// Squats under a board: squat_gain x (squat_top_m (+ squat_step_m) - hand height), the
  /// clamped difference at most max_squat_m.
  double squat_top_m = 1.05, squat_step_m = 0.2, squat_gain = 0.9, max_squat_m = 0.5;
  /// The random lateral offset of the stand point is clamped to [lateral_min_m, lateral_max_m].
  double lateral_min_m = -0.25, lateral_max_m = 0.45;
  /// The pre-grasp and draw-back postures checked with a site are this much higher, metres.
  double pre_grasp_lift_m = 0.05, draw_back_lift_m = 0.03;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// The checks against the furniture: in the planning world (pass 1) and of the head and the
/// elbow in the recorded frames (pass 3; docs/synthetic-humans.md, "Arm IK", GazeParams'
/// head pitch limit).
struct ClearanceParams {
  double plan_clearance_m = 0.01;  ///< movements deeper than this into furniture are replanned
  /// The head is checked while the walking intensity is below head_check_motion (or the hand
  /// moves to a grasp or place): pitched down more than head_check_pitch_deg, turned more than
  /// head_check_turn_deg; while the head or neck is deeper than head_clearance_m the angles
  /// shrink by head_back_factor, up to head_back_steps times.
  double head_check_motion = 0.3;
  double head_check_pitch_deg = 10.0, head_check_turn_deg = 10.0;
  double head_back_factor = 0.7;
  int head_back_steps = 4;
  double head_clearance_m = 0.005;
  /// A head still in a board pitches down from under it with the trunk leaning more than this.
  double head_down_lean_deg = 20.0;
  /// The elbow turns about the shoulder-wrist line at most this fast between frames, unless
  /// held back the right arm would be deeper than arm_clearance_m in furniture.
  double max_elbow_swivel_deg_per_sec = 360.0;
  double arm_clearance_m = 0.01;
  /// A released object is settled once at rest for this many frames in a row (or asleep).
  int settle_rest_frames = 24;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Timing and speed of the body (defaults and their sources: docs/synthetic-humans.md).
struct MotionParams {
  double walk_speed = 1.14;              ///< cruise walking speed, m/s (short indoor walks; X)
  double walk_ramp_sec = 0.7;            ///< speed ramp at the start and end of a walk
  double carry_speed_factor = 0.90;      ///< walking speed factor carrying an open container
  double turn_rate_deg_per_sec = 150.0;  ///< turning on the spot
  double reach_duration_sec = 0.60;      ///< reach movement time, mean (Jeannerod 1984; X)
  double reach_duration_sd_sec = 0.10;
  /// The reach (and the place) begins this long before the person has arrived: during the
  /// last steps and the final turn (at most the whole arrival).
  double reach_overlap_sec = 0.8;
  double place_duration_factor = 1.15;  ///< transport/place MT relative to reach (Valevicius 2018)
  double pre_grasp_distance = 0.12;  ///< pre-grasp point this far back along the approach, metres
  /// Share of a reach or a place over which the hand turns to its grasp orientation, in step
  /// with the transport's minimum-jerk profile: 1 turns it over the whole movement (orientation
  /// and transport coupled, Desmurget et al. 1996; calibration step 12); 0.62 was the share of
  /// the first sub-movement, to the pre-grasp point, before.
  double hand_turn_share = 1.0;
  /// A side grasp's hand plane leans back from the vertical by this much, toward the forearm
  /// that comes down to the object from the shoulder, degrees (X; calibration step 12).
  double side_grasp_tilt_deg = 20.0;
  double grasp_hold_sec = 0.03;    ///< hand on the object before lift-off (X; calibrated)
  double release_hold_sec = 0.12;  ///< hand stays after release
  double retract_sec = 0.70;       ///< hand back to carry/neutral (with the step back)
  /// Idle at the previous placement, including the decision time (lognormal; median ×
  /// participant factor in ParticipantParams::Default).
  double idle_median_sec = 0.5;
  double idle_sigma_log = 0.6;
  /// The drawn idle is clamped to [idle_min_sec, idle_max_sec] (X).
  double idle_min_sec = 0.2;
  double idle_max_sec = 6.0;
  /// The first action's idle (no previous placement to leave): a fixed stand, seconds.
  double first_idle_sec = 0.4;
  /// Before the first action of each task of a random session the person stands for the next
  /// instruction (lognormal: median, sigma of log, clamped to [task_pause_min_sec,
  /// task_pause_max_sec]). In MoGaze the instructions are given one task at a time: p1_1's
  /// first instruction comes at frame 1,415 and its first pick at frame 2,027, 17 s into the
  /// recording, while its approaches and carries last 3.2-3.6 s (X; calibrated). Scripted
  /// episodes have no tasks and no pauses.
  double task_pause_median_sec = 8.0, task_pause_sigma_log = 0.4;
  double task_pause_min_sec = 3.0, task_pause_max_sec = 25.0;
  /// The recording ends standing closing_stand_sec plus a uniform draw up to
  /// closing_stand_random_max_sec after the last action.
  double closing_stand_sec = 0.5, closing_stand_random_max_sec = 0.5;
  /// Standing in front of the object before the reach (deciding, looking over the shelf or
  /// table; lognormal, median, sigma of log, max).
  double decide_median_sec = 0.3;
  double decide_sigma_log = 0.8;
  double decide_max_sec = 0.0;  ///< 0: off (decision time is spent at the previous placement)
  double stride_length = 1.30;  ///< metres per stride (two steps) at cruise speed
  double stand_off = 0.28;      ///< base centre this far from the furniture edge, metres
  /// Random lateral offset (SD, metres) of the preferred stand point from the shoulder-aligned
  /// one: people stand roughly in front of the shelf section, not of each object.
  double stand_lateral_sd_m = 0.25;
  PostureParams posture;
  GaitParams gait;
  GraspParams grasp;
  WalkParams walking;
  HandMoveParams hands;
  StandSiteParams site;
  ClearanceParams clearance;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Everything that makes one synthetic participant.
struct ParticipantParams {
  int participant = 1;        ///< 1-based id
  double height_scale = 1.0;  ///< scales all bone offsets (MoGaze p1_1 skeleton = 1)
  double arm_scale = 1.0;     ///< extra scale of the arm bones
  bool has_gaze = true;       ///< false: no gaze file is written (MoGaze p3)
  MotionParams motion;
  GazeParams gaze;
  /// The default participant `p` (1..7 from a fixed table; others derived from p).
  static ParticipantParams Default(int participant);
  /// Bone offsets of this participant.
  BoneOffsets Offsets(const HumanModel& model = HumanModel::MoGaze()) const;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// One scripted pick-and-place with fixed choices (anything unset is drawn from the seed).
/// Limits of a scripted action's times (docs/reliability.md, "Limits"), checked before any frame
/// is simulated: an idle of 10 minutes is 72,000 frames (MoGaze's longest pause is seconds), and
/// the eyes lead the hand by well under a second in MoGaze.
inline constexpr double kMaxIdleSec = 600.0;
inline constexpr double kMaxGazeLeadSec = 10.0;

struct ScriptedAction {
  std::string object;     ///< goal body to pick (required)
  std::string placement;  ///< placement to put it on (required)
  /// Eyes land on the object this long before reach onset; 0 to kMaxGazeLeadSec.
  std::optional<double> gaze_lead_sec;
  std::vector<std::string> distractors;  ///< bodies glanced at during the approach, in order
  bool look_at_object = true;      ///< false: the eyes never fixate the object before the grasp
  std::optional<double> idle_sec;  ///< idle before the action; 0 to kMaxIdleSec
};

/// One recording to simulate.
struct EpisodeSpec {
  int participant = 1;
  int session = 1;
  int actions = 10;        ///< pick-and-place actions (the task program is cut to this)
  std::uint64_t seed = 1;  ///< the data set seed; each component derives its own
  /// Non-empty: these actions instead of a task program; `actions` is ignored. SimulateEpisode
  /// throws std::invalid_argument naming the action index when an object or placement is
  /// unknown, the placement is occupied or does not accept the object, the object cannot be
  /// reached where it stands, a distractor is not a scene body, or a gaze lead does not fit
  /// between the previous release and the reach onset.
  std::vector<ScriptedAction> script = {};
  /// Object -> placement overrides of the scene's start placements (names). Throws as above
  /// on unknown names, a placement that does not accept the object, or two objects on one
  /// placement.
  std::vector<std::pair<std::string, std::string>> start_placements = {};
  /// Non-empty: asked between actions and every 1,200 recorded frames (10 s); once it returns
  /// true, SimulateEpisode throws EpisodeCancelled. It does not change what is simulated.
  std::function<bool()> cancel = {};
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Thrown by SimulateEpisode when EpisodeSpec::cancel asks it to stop.
struct EpisodeCancelled : std::runtime_error {
  EpisodeCancelled() : std::runtime_error("the episode's simulation was cancelled") {}
};

/// Frames of the events of one action (indices into the recording, 120 Hz).
struct ActionFrames {
  int idle_start = 0;   ///< the idle before the action begins
  int walk_start = 0;   ///< the walk to the object begins
  int walk_end = 0;     ///< the person stands at the object (the reach may have begun)
  int reach_onset = 0;  ///< the hand starts toward the object
  int contact = 0;      ///< the hand closes on the object
  int lift = 0;         ///< the object moves with the hand (its segment starts)
  int carry_start = 0;  ///< the walk to the placement begins
  int carry_end = 0;    ///< the person stands at the placement (the place may have begun)
  int place_onset = 0;  ///< the hand starts toward the placement
  int release = 0;      ///< the object is let go (its segment ends)
  int done = 0;         ///< the hand is back at the side
};

/// What a simulated episode did.
struct EpisodeStats {
  int actions = 0;
  int frames = 0;
  double seconds = 0.0;
  int unreachable_frames = 0;               ///< frames where the arm IK could not reach its target
  int unreachable_flight_frames = 0;        ///< of those, while the hand moves to a grasp or place
  double unreachable_max_miss = 0.0;        ///< largest hand-to-target distance there, metres
  double unreachable_miss_sum = 0.0;        ///< sum of those distances (mean = sum / frames)
  double max_hand_error = 0.0;              ///< largest IK hand position error, metres
  int low_confidence_frames = 0;            ///< gaze samples with confidence < 0.6
  int gaze_on_goal_frames = 0;              ///< frames whose gaze ray first hits a goal object
  int settle_steps = 0;                     ///< Bullet steps spent settling released objects
  std::vector<ActionFrames> action_frames;  ///< per action, in order
};

/// A seed for one component of one recording: SplitMix64 over (seed, participant, session,
/// component). Independent of thread count and shard split.
std::uint64_t DeriveSeed(std::uint64_t seed, int participant, int session, int component);

/// Simulates one episode and returns the recording (bodies in file key order, ids from
/// AssignBodyIds). Deterministic for a given scene, participant and spec. Throws
/// std::invalid_argument on invalid parameters and std::runtime_error when the scene leaves no
/// path between two locations.
Recording SimulateEpisode(const SceneModel& scene, const ParticipantParams& participant,
                          const EpisodeSpec& spec, EpisodeStats* stats = nullptr,
                          const HumanModel& model = HumanModel::MoGaze());

}  // namespace intentsim::sim
