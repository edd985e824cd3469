// The planning world: a posture's depth in the furniture, and the reach along the arm's chain
// against the full composition.
#include <gtest/gtest.h>

#include "intentsim/sim/scripted_human.h"
#include "scripted/planning_world.h"

namespace intentsim::sim::scripted {
namespace {

// A 1 m cube of furniture centred 2 m in front of the origin.
const char* const kCube = R"({
  "name": "cube",
  "bodies": [
    {"name": "cube", "kind": "furniture", "xyz": [0, -2, 0.5],
     "shapes": [{"type": "box", "size": [1.0, 1.0, 1.0]}]}
  ],
  "placements": []
})";

class PlanningWorldTest : public ::testing::Test {
 protected:
  PlanningWorldTest()
      : scene_(SceneModel::Parse(kCube, "cube")),
        participant_(ParticipantParams::Default(1)),
        composer_(HumanModel::MoGaze(), participant_.Offsets(), participant_.motion.posture),
        planning_(scene_, HumanModel::MoGaze(), &composer_) {}
  // Standing at `p_W_base` facing -y, the right hand hanging.
  BodyCommand StandingAt(const Eigen::Vector2d& p_W_base) const {
    BodyCommand c;
    c.p_W_base = p_W_base;
    const Eigen::Isometry3d X_WHand = BaseFrame(p_W_base, 0.0) * composer_.neutral_hand_B();
    c.right_hand.R_WHand = X_WHand.linear();
    c.right_hand.p_WHand = X_WHand.translation();
    return c;
  }
  SceneModel scene_;
  ParticipantParams participant_;
  PostureComposer composer_;
  PlanningWorld planning_;
};

TEST_F(PlanningWorldTest, PenetrationIsZeroInTheOpenAndDeepInsideTheCube) {
  EXPECT_EQ(planning_.Penetration(StandingAt(Eigen::Vector2d(0, 0))), 0.0);
  // The base 0.3 m inside the cube's front face: the body is well into it.
  EXPECT_GT(planning_.Penetration(StandingAt(Eigen::Vector2d(0, -1.8))), 0.1);
  // `enough` stops the check once reached: the answer is then at least that.
  EXPECT_GE(planning_.Penetration(StandingAt(Eigen::Vector2d(0, -1.8)), 0.05), 0.05);
}

TEST_F(PlanningWorldTest, ReachAgreesWithTheFullComposition) {
  BodyCommand c = StandingAt(Eigen::Vector2d(0.3, 0.1));
  c.lean = 0.3;
  c.crouch = 0.1;
  c.right_hand.p_WHand += Eigen::Vector3d(0.05, -0.25, 0.35);
  Eigen::Vector3d p_WRHand;
  const ArmIkSolution reach = planning_.Reach(c, &p_WRHand);
  Eigen::VectorXd values(kNumJointColumns);
  HumanPose pose;
  const ArmIkSolution full = composer_.Compose(c, values, &pose);
  EXPECT_EQ(reach.reachable, full.reachable);
  EXPECT_TRUE(full.reachable);
  EXPECT_LT((p_WRHand - pose.p_WRHand).norm(), 1e-12);
  EXPECT_LT((pose.p_WRHand - c.right_hand.p_WHand).norm(), 1e-6);
}

}  // namespace
}  // namespace intentsim::sim::scripted
