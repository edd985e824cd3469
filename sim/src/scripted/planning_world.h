#pragma once
// The planning world of the scripted human (private to intentsim::sim): a Bullet world of the
// scene in which the body script's candidate postures are checked against the furniture before
// they are taken (pass 1). Nothing in it moves but the human.

#include <Eigen/Core>
#include <limits>
#include <span>

#include "intentsim/sim/human_model.h"
#include "intentsim/sim/motion.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/world.h"

namespace intentsim::sim::scripted {

/// Candidate postures, composed by the participant's PostureComposer (not owned, used by the
/// caller too), in the scene's planning world. Holds its scratch: no allocation per check.
class PlanningWorld {
 public:
  PlanningWorld(const SceneModel& scene, const HumanModel& model, PostureComposer* composer);

  /// Deepest penetration of the body into furniture in the posture of `c`, metres (a depth >=
  /// `enough` once it reaches that). Non-empty `joints`: only the links of those joints count.
  double Penetration(const BodyCommand& c, double enough = std::numeric_limits<double>::infinity(),
                     std::span<const int> joints = {});
  /// The parts of PartPenetrations.
  enum Part : int { kLeftLeg = 0, kRightLeg = 1, kUpperBody = 2, kNumParts = 3 };
  /// Deepest penetration into furniture of each Part's links (a leg: its hip, knee, ankle and
  /// toe joints' links; the upper body: the others) in the posture of `c`, metres (a depth >=
  /// `enough` once it reaches that), from one composition of the posture.
  void PartPenetrations(const BodyCommand& c, double enough, double depth[kNumParts]);
  /// The right arm's IK for `c` and the point it puts the right hand at (PostureComposer::Reach).
  ArmIkSolution Reach(const BodyCommand& c, Eigen::Vector3d* p_WRHand);
  PostureComposer& composer() { return *composer_; }

 private:
  PostureComposer* composer_;
  World world_;
  Eigen::VectorXd values_;  // joint values scratch (66)
};

}  // namespace intentsim::sim::scripted
