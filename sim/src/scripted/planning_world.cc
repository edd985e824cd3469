#include "scripted/planning_world.h"

namespace intentsim::sim::scripted {

PlanningWorld::PlanningWorld(const SceneModel& scene, const HumanModel& model,
                             PostureComposer* composer)
    : composer_(composer), world_(scene, model), values_(Eigen::VectorXd::Zero(kNumJointColumns)) {}

double PlanningWorld::Penetration(const BodyCommand& c, double enough,
                                  std::span<const int> joints) {
  HumanPose pose;
  composer_->Compose(c, values_, &pose);
  world_.SetHumanPose(pose);
  return world_.HumanFurniturePenetration(enough, joints);
}

ArmIkSolution PlanningWorld::Reach(const BodyCommand& c, Eigen::Vector3d* p_WRHand) {
  return composer_->Reach(c, values_, p_WRHand);
}

}  // namespace intentsim::sim::scripted
