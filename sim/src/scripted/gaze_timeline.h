#pragma once
// Pass 2 of the scripted human (private to intentsim::sim): the gaze timeline, a list of
// fixations (time, target) built from the body script's action events (docs/synthetic-humans.md,
// "Gaze": idle, walking, the object from the lead until lift-off or contact, the placement,
// look-aheads, scripted leads and distractors).

#include <Eigen/Core>
#include <random>
#include <vector>

#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/scene_model.h"
#include "scripted/script.h"

namespace intentsim::sim::scripted {

/// What the eyes look at: a goal object (its current centre), a world point, or the walking path
/// (the floor where the person will be GazeParams::path_lookahead_m later).
struct GazeTarget {
  enum class Kind { kGoal, kPoint, kPath };
  Kind kind = Kind::kPoint;
  int goal = -1;                                     ///< kGoal: goal index
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< kPoint, world
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< re-fixation jitter, world, metres
};

/// A fixation from time `t` (seconds) until the next one.
struct Fixation {
  double t = 0.0;
  GazeTarget target;
  /// True: the eyes must arrive (the ray within 0.1 m of the target) at t, so the saccade starts
  /// early by its duration (scripted gaze leads).
  bool arrive = false;
};

/// The fixations of an episode, ordered by time, from the action events and frames of `script`
/// (where the person stands and faces, for scripted glances), drawing from `rng` (the gaze
/// stream). Throws std::invalid_argument naming the action (EpisodeSpec::script[i]) when a
/// scripted gaze lead or its distractors do not fit.
std::vector<Fixation> BuildGazeTimeline(const SceneModel& scene, const GazeParams& params,
                                        const BodyScript& script, std::mt19937_64* rng);

}  // namespace intentsim::sim::scripted
