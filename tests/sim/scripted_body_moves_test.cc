// The body's moves on an open floor: standing, turning on the spot, walking a straight path.
#include <gtest/gtest.h>

#include <cmath>

#include "angles.h"
#include "scripted/body_moves.h"
#include "sim/open_floor_moves_test_util.h"

namespace intentsim::sim::scripted {
namespace {

class BodyMovesTest : public OpenFloorMovesTest {};

TEST_F(BodyMovesTest, StandingKeepsThePlace) {
  moves_.Stand(0.5);
  ASSERT_EQ(moves_.frame(), 60);
  for (const ScriptFrame& f : moves_.frames) {
    EXPECT_EQ(f.cmd.p_W_base, Eigen::Vector2d(0, 0));
    EXPECT_EQ(f.cmd.gait_amplitude, 0.0);
    EXPECT_EQ(f.held, -1);
  }
}

TEST_F(BodyMovesTest, TurnReachesItsYawInTheTimeOfTheTurnRate) {
  EXPECT_EQ(moves_.Turn(0.5 * kPi), 0);
  // 90 degrees at 250 deg/s plus the 0.2 s of settling.
  const MotionParams& m = participant_.motion;
  const int expected = static_cast<int>(
      std::lround((90.0 / m.turn_rate_deg_per_sec + m.walking.turn_settle_sec) * kFps));
  ASSERT_EQ(moves_.frame(), expected);
  EXPECT_NEAR(moves_.frames.back().cmd.yaw, 0.5 * kPi, 1e-12);
  EXPECT_NEAR(moves_.yaw(), 0.5 * kPi, 1e-12);
  for (const ScriptFrame& f : moves_.frames) EXPECT_EQ(f.cmd.p_W_base, Eigen::Vector2d(0, 0));
  // A turn smaller than WalkParams::min_turn_deg is not made.
  EXPECT_EQ(moves_.Turn(0.5 * kPi + 10.0 * kDegToRad), 0);
  EXPECT_EQ(moves_.frame(), expected);
}

TEST_F(BodyMovesTest, WalkEndsAtThePathsEndFacingAlongIt) {
  // Forward is -y at yaw 0: a 3 m walk straight ahead.
  const std::vector<Eigen::Vector2d> path{{0, 0}, {0, -3}};
  const double speed = participant_.motion.walk_speed;
  EXPECT_EQ(moves_.Walk(path, speed), 0);
  ASSERT_GT(moves_.frame(), 0);
  EXPECT_TRUE(moves_.frames.back().cmd.p_W_base.isApprox(Eigen::Vector2d(0, -3), 1e-9));
  EXPECT_EQ(moves_.base(), Eigen::Vector2d(0, -3));
  const double rate = participant_.motion.walking.gait_amplitude_rate;
  double peak = 0.0, widest_amp = 0.0;
  for (int k = 1; k < moves_.frame(); ++k) {
    const BodyCommand& a = moves_.frames[k - 1].cmd;
    const BodyCommand& b = moves_.frames[k].cmd;
    ASSERT_LE(b.p_W_base.y(), a.p_W_base.y() + 1e-12) << k;  // always forward
    ASSERT_NEAR(b.p_W_base.x(), 0.0, 1e-12) << k;
    ASSERT_LE(std::abs(b.gait_amplitude - a.gait_amplitude), rate + 1e-12) << k;
    ASSERT_NEAR(b.yaw, 0.0, 1e-9) << k;  // facing along the path
    peak = std::max(peak, (b.p_W_base - a.p_W_base).norm() * kFps);
    widest_amp = std::max(widest_amp, b.gait_amplitude);
  }
  EXPECT_NEAR(peak, speed, 0.02 * speed);  // cruising at the walk speed
  EXPECT_NEAR(widest_amp, 1.0, 1e-9);      // full steps in the middle
}

}  // namespace
}  // namespace intentsim::sim::scripted
