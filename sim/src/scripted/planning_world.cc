#include "scripted/planning_world.h"

#include <vector>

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

void PlanningWorld::PartPenetrations(const BodyCommand& c, double enough, double depth[kNumParts]) {
  auto joint = [](HumanJoint j) { return static_cast<int>(j); };
  static const int kLeftLegJoints[] = {joint(HumanJoint::kLHip), joint(HumanJoint::kLKnee),
                                       joint(HumanJoint::kLAnkle), joint(HumanJoint::kLToe)};
  static const int kRightLegJoints[] = {joint(HumanJoint::kRHip), joint(HumanJoint::kRKnee),
                                        joint(HumanJoint::kRAnkle), joint(HumanJoint::kRToe)};
  // Every joint before the legs' (HumanJoint's order): the base, the trunk, the head, the arms.
  static const std::vector<int> kUpperJoints = [&] {
    std::vector<int> joints;
    for (int j = 0; j < joint(HumanJoint::kLHip); ++j) joints.push_back(j);
    return joints;
  }();
  HumanPose pose;
  composer_->Compose(c, values_, &pose);
  world_.SetHumanPose(pose);
  depth[kLeftLeg] = world_.HumanFurniturePenetration(enough, kLeftLegJoints);
  depth[kRightLeg] = world_.HumanFurniturePenetration(enough, kRightLegJoints);
  depth[kUpperBody] = world_.HumanFurniturePenetration(enough, kUpperJoints);
}

ArmIkSolution PlanningWorld::Reach(const BodyCommand& c, Eigen::Vector3d* p_WRHand) {
  return composer_->Reach(c, values_, p_WRHand);
}

}  // namespace intentsim::sim::scripted
