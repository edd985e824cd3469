#pragma once
// A fixture for the tests of the body's moves: participant 1 standing at the origin of an open
// floor (OpenFloor), facing -Y, the right hand in its neutral pose.

#include <gtest/gtest.h>

#include "intentsim/sim/scripted_human.h"
#include "scripted/body_moves.h"
#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {

class OpenFloorMovesTest : public ::testing::Test {
 protected:
  OpenFloorMovesTest()
      : scene_(OpenFloor()),
        participant_(ParticipantParams::Default(1)),
        composer_(HumanModel::MoGaze(), participant_.Offsets(), participant_.motion.posture),
        grid_(WalkingGrid(scene_, participant_.motion.walking, false)),
        planning_(scene_, HumanModel::MoGaze(), &composer_),
        moves_(participant_, &composer_, grid_, &planning_) {
    moves_.set_base(Eigen::Vector2d(0, 0));
    moves_.set_yaw(0.0);
    moves_.set_hand_rel(composer_.neutral_hand_B());
  }
  SceneModel scene_;
  ParticipantParams participant_;
  PostureComposer composer_;
  FloorGrid grid_;
  PlanningWorld planning_;
  BodyMoves moves_;
};

}  // namespace intentsim::sim::scripted
