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

/// Version of the generator, written into every synthetic recording and manifest.
inline constexpr const char* kGeneratorVersion = "intentsim-generate 1";

/// Timing and speed of the body (defaults: GAZE.md section 6, docs/synthetic-humans.md).
struct MotionParams {
  double walk_speed = 1.35;              ///< cruise walking speed, m/s (Bohannon 1997)
  double walk_ramp_sec = 0.5;            ///< speed ramp at the start and end of a walk
  double carry_speed_factor = 0.90;      ///< walking speed factor while carrying the jug or bowl
  double turn_rate_deg_per_sec = 250.0;  ///< turning on the spot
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
  double retract_sec = 0.50;       ///< hand back to carry/neutral
  /// Idle at the previous placement, including the decision time (lognormal; median ×
  /// participant factor in ParticipantParams::Default).
  double idle_median_sec = 0.5;
  double idle_sigma_log = 0.6;
  double idle_max_sec = 6.0;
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
struct ScriptedAction {
  std::string object;                    ///< goal body to pick (required)
  std::string placement;                 ///< placement to put it on (required)
  std::optional<double> gaze_lead_sec;   ///< eyes land on the object this long before reach onset
  std::vector<std::string> distractors;  ///< bodies glanced at during the approach, in order
  bool look_at_object = true;      ///< false: the eyes never fixate the object before the grasp
  std::optional<double> idle_sec;  ///< idle before the action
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
