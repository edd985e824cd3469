#pragma once
// The data that the scripted human's passes hand on (private to intentsim::sim): the body script
// of pass 1 (one body command per frame and the events of each action), which the gaze timeline
// (pass 2) and the realization in the world (pass 3) read; the frame rate; the components of the
// recording's random streams.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <utility>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/motion.h"

namespace intentsim::sim::scripted {

inline constexpr double kFps = predictor::kMoGazeFps;
inline constexpr double kDt = 1.0 / kFps;

/// Components of the random streams (DeriveSeed): a recording's, and the one that draws the
/// parameters of participants beyond the seven of the table. The values are part of the seeds:
/// changing one changes the data set.
enum Component : int {
  kTaskStream = 1,          ///< the task program
  kMotionStream = 2,        ///< the body script (pass 1)
  kGazeStream = 3,          ///< the gaze timeline (pass 2)
  kTrackerStream = 4,       ///< the eye tracker's errors (TrackerErrorModel)
  kCalibrationStream = 14,  ///< the tracker's mounting rotation
  kBlinkStream = 24,        ///< blinks with large gaze shifts
  kParticipantStream = 99,  ///< ParticipantParams::Default of participants > 7 (seed 0x5eed)
};

/// One frame of the body script.
struct ScriptFrame {
  BodyCommand cmd;
  int held = -1;             ///< goal body index attached to the hand in this frame
  bool hand_flight = false;  ///< the hand moves to a grasp or place target
  double motion = 0.0;       ///< walking intensity in [0, 1]
  /// Emitted by a walk (BodyMoves::Walk): the footstep plan steps with the gait there.
  bool walking = false;
  /// The right-hand target is the walking pose swung with the gait (BodyMoves' walking hand,
  /// SwingAboutShoulder), as the footstep plan may swing it again with its own gait phase.
  bool hand_swings = false;
  /// The legs stand still (a retract's drawing the hand out, before the trunk and feet move):
  /// the footstep plan takes no short step over these frames.
  bool feet_still = false;
};

/// Fixed choices of a scripted action (ScriptedAction with names resolved to indices).
struct ActionChoices {
  bool scripted = false;
  int index = -1;  ///< position in EpisodeSpec::script
  std::optional<double> idle_sec, gaze_lead_sec;
  bool look_at_object = true;
  std::vector<int> distractors;  ///< scene body indices
};

/// The frames of one action's events and what the gaze and the objects need of it.
struct ActionEvents {
  int body = 0, goal = 0, from = 0, to = 0;  ///< scene body, goal index, placements
  ActionChoices choices;
  /// A point at the pick furniture well away from the object, for approaches that must not
  /// look at the object before the lead (or at all).
  Eigen::Vector3d look_away = Eigen::Vector3d::Zero();
  int idle_start = 0, walk_pick_start = 0, walk_pick_end = 0;
  int reach_onset = 0, contact = 0, lift = 0;
  int walk_place_start = 0, walk_place_end = 0, place_onset = 0, release = 0, done = 0;
  Eigen::Isometry3d X_HandObj = Eigen::Isometry3d::Identity();  ///< object in the hand frame
  Eigen::Isometry3d X_WObj_place = Eigen::Isometry3d::Identity();
  Eigen::Vector3d pick_destination = Eigen::Vector3d::Zero();  ///< walk gaze target
  Eigen::Vector3d place_destination = Eigen::Vector3d::Zero();
  Eigen::Vector3d place_spot = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_pick = Eigen::Vector3d::Zero(), hand_place = Eigen::Vector3d::Zero();
  /// Every other goal when the object is picked: (goal index, distance in metres).
  std::vector<std::pair<int, double>> neighbours;
};

/// Pass 1's result: one frame per recorded frame, one entry per action in order.
struct BodyScript {
  std::vector<ScriptFrame> frames;
  std::vector<ActionEvents> events;
};

}  // namespace intentsim::sim::scripted
