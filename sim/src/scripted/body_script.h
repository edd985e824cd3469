#pragma once
// Pass 1 of the scripted human (private to intentsim::sim): the body's timeline. For each
// pick-and-place action the person idles, walks to a stand point at the object, reaches,
// grasps, lifts and steps back, carries it to the placement, places, releases and draws the hand
// back; every movement is checked in the planning world and replanned when a link would enter
// the furniture. The result is one body command per frame and the frames of each action's
// events (docs/synthetic-humans.md, "Motion").

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "intentsim/sim/human_model.h"
#include "intentsim/sim/motion.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"
#include "intentsim/sim/task_program.h"
#include "scripted/script.h"

namespace intentsim::sim::scripted {

/// The body script of one participant in one scene, drawing from the motion stream.
class BodyScripter {
 public:
  /// `composer` (the participant's) and `rng` (the motion stream) are used, not owned; they
  /// must outlive the scripter.
  BodyScripter(const SceneModel& scene, const HumanModel& model,
               const ParticipantParams& participant, PostureComposer* composer,
               std::mt19937_64* rng);
  ~BodyScripter();

  /// Whether this person can put `body` on `placement` and take it from there with the body
  /// clear of the furniture (StandSiteSearch::CanPlace). Draws no random numbers; task
  /// programs put nothing where this is false.
  bool CanPlace(int body, int placement);

  /// Scripts `actions` in order. `choices` is empty or has one entry per action;
  /// `start_poses` is the pose of every scene body at the start. Throws EpisodeCancelled when
  /// `cancel` (if any) returns true before an action, std::invalid_argument naming the action
  /// when a scripted action's object cannot be reached, std::runtime_error when the scene
  /// leaves no path between two locations. Call once.
  BodyScript Run(const std::vector<PickPlaceAction>& actions,
                 const std::vector<ActionChoices>& choices,
                 const std::vector<Eigen::Isometry3d>& start_poses,
                 const std::function<bool()>& cancel);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace intentsim::sim::scripted
