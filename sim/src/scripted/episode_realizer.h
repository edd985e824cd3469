#pragma once
// Pass 3 of the scripted human (private to intentsim::sim): the body script and the gaze
// timeline played in the Bullet world, frame by frame. The posture of each frame (the arm IK's
// elbow held back between frames unless that puts the arm into furniture; the head pitched or
// turned back where it would meet a board), the objects (attached at lift-off, carried, put on
// their placement at release and settled by Bullet), the goggles and the eye tracker's samples,
// assembled into the MoGaze recording with its segments.

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "intentsim/sim/human_model.h"
#include "intentsim/sim/motion.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"
#include "intentsim/sim/world.h"
#include "scripted/gaze_timeline.h"
#include "scripted/script.h"

namespace intentsim::sim::scripted {

/// The goal objects' state between frames: the one in the hand and the released ones that
/// Bullet still settles.
struct ObjectState {
  explicit ObjectState(const SceneModel& scene);
  int held = -1;                                                ///< scene body in the hand, or -1
  Eigen::Isometry3d X_HandObj = Eigen::Isometry3d::Identity();  ///< its pose in the hand frame
  std::vector<int> settling;    ///< bodies released and not yet at rest
  std::vector<int> rest_count;  ///< per scene body: frames at rest in a row while settling
};

/// The objects in frame `frame`: the object of `action` (the action under way, or nullptr) is
/// attached at its lift frame, follows the hand pose `X_WHand` (world, rWrist frame at the hand
/// centre), and at its release frame is put exactly on its placement pose and let go. While a
/// released object is settling the world advances one frame; an object is settled once at rest
/// for `settle_rest_frames` frames in a row (ClearanceParams::settle_rest_frames) or asleep.
/// Returns the Bullet steps spent (2 per frame advanced).
int StepObjects(const ActionEvents* action, int frame, const Eigen::Isometry3d& X_WHand,
                int settle_rest_frames, World* world, ObjectState* state);

/// Plays `script` and `fixations` of one episode (pass 3) and returns its recording (bodies in
/// file key order, ids from AssignBodyIds). `start_poses`: every scene body's pose at the start;
/// `composer`: the participant's, used. Seeds the tracker, calibration and blink streams from
/// `spec`. Fills `stats` (all of it). Throws EpisodeCancelled as SimulateEpisode does.
Recording RealizeEpisode(const SceneModel& scene, const HumanModel& model,
                         const ParticipantParams& participant, const EpisodeSpec& spec,
                         const std::vector<Eigen::Isometry3d>& start_poses,
                         const BodyScript& script, const std::vector<Fixation>& fixations,
                         PostureComposer* composer, EpisodeStats* stats);

}  // namespace intentsim::sim::scripted
