// The scripted human's eyes and head, frame by frame: the response to a step of the target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "scripted/gaze_controller.h"

namespace intentsim::sim::scripted {
namespace {

constexpr double kEyeHeight = 1.6;

// A point 2 m from the eye at `yaw_deg` (left positive) of the base's forward (-Y), eye height.
Eigen::Vector3d PointAt(double yaw_deg) {
  const double a = yaw_deg * kDegToRad;
  return Eigen::Vector3d(2.0 * std::sin(a), -2.0 * std::cos(a), kEyeHeight);
}

double YawDeg(const Eigen::Vector3d& v) { return std::atan2(v.x(), -v.y()) / kDegToRad; }

// Straight ahead, then at `t_step` the target at `yaw_deg`.
std::vector<Fixation> TargetStep(double t_step, double yaw_deg, bool arrive = false) {
  Fixation ahead, side;
  ahead.target.point = PointAt(0.0);
  side.t = t_step;
  side.target.point = PointAt(yaw_deg);
  side.arrive = arrive;
  return {ahead, side};
}

// The gaze and head yaw (degrees) of `frames` frames from a still eye at the base origin, and
// the blinks the steps asked for.
struct Response {
  std::vector<double> gaze_deg, head_deg;
  std::vector<int> blink_frames;
  std::vector<double> blink_sec;
};

Response RunFrames(const GazeParams& gaze, const std::vector<Fixation>& fixations, int frames) {
  const GazeControlParams params(gaze);
  GazeControlState state;
  const GazeTargetFn target = [](const GazeTarget& t) { return t.point; };
  std::mt19937_64 blink_rng(5);
  Response r;
  GazeStepInputs in;
  in.p_WE = Eigen::Vector3d(0, 0, kEyeHeight);
  for (int f = 0; f < frames; ++f) {
    in.t_sec = f * kDt;
    const GazeStepResult step = StepGaze(params, fixations, target, in, &blink_rng, &state);
    if (step.blink_sec) {
      r.blink_frames.push_back(f);
      r.blink_sec.push_back(*step.blink_sec);
    }
    const Eigen::Vector3d d = GazeDirection(params, fixations, target, state, in.t_sec, in.p_WE);
    state.last_dir_W = d;
    r.gaze_deg.push_back(YawDeg(d));
    r.head_deg.push_back(state.head_yaw / kDegToRad);
  }
  return r;
}

// The head's yaw goal after a shift from straight ahead to `yaw_deg` at eye height: the shift
// runs from the head's direction to the target about the eyes' rest (down by eye_rest), the head
// takes head_gain of its amplitude beyond the dead zone, the eyes keep at most
// eye_residual_max_deg.
double HeadYawGoalDeg(const GazeParams& g, double yaw_deg) {
  const Eigen::Vector2d shift(yaw_deg, -g.eye_rest_pitch_deg);
  const double amp = shift.norm();
  const double head_part = g.head_gain * std::max(0.0, amp - g.head_dead_zone_deg) / amp;
  Eigen::Vector2d residual =
      shift - head_part * Eigen::Vector2d(shift.x(), g.head_pitch_share * shift.y());
  if (residual.norm() > g.eye_residual_max_deg) {
    residual *= g.eye_residual_max_deg / residual.norm();
  }
  return yaw_deg - residual.x();
}

TEST(GazeControllerTest, EyesJumpFirstAndTheHeadFollowsCriticallyDamped) {
  const GazeParams gaze;  // dead zone 14 deg, gain 0.8, 90 % in 0.4 s
  const Response r = RunFrames(gaze, TargetStep(1.0, 30.0), 360);
  const int step = 120;  // t = 1 s
  EXPECT_NEAR(r.gaze_deg[step - 1], 0.0, 1e-9);
  EXPECT_NEAR(r.head_deg[step - 1], 0.0, 1e-9);
  // The primary saccade (2.2 ms/deg x 30 deg + 21 ms = 87 ms) lands at the hypometric gain;
  // the corrective saccade follows after 0.15 s.
  const int primary_end = step + 11;  // 92 ms
  EXPECT_NEAR(r.gaze_deg[primary_end], gaze.hypometric_gain * 30.0, 1e-6);
  EXPECT_NEAR(r.gaze_deg[step + 40], 30.0, 1e-6);  // 333 ms: on the target
  // The head has barely begun when the eyes are there, never passes its goal and never turns
  // faster than its limit.
  const double goal = HeadYawGoalDeg(gaze, 30.0);
  EXPECT_GT(goal, 5.0);
  EXPECT_LT(goal, 30.0 - gaze.head_dead_zone_deg);
  EXPECT_GT(r.head_deg[primary_end], 0.0);
  EXPECT_LT(r.head_deg[primary_end], 0.5 * goal);
  for (int f = step; f < 360; ++f) {
    ASSERT_GE(r.head_deg[f], r.head_deg[f - 1] - 1e-9) << f;
    ASSERT_LE(r.head_deg[f], goal + 1e-6) << f;
    ASSERT_LE((r.head_deg[f] - r.head_deg[f - 1]) / kDt, gaze.head_max_speed_deg_per_sec + 1e-6)
        << f;
  }
  // 90 % of the way in head_settle_sec (one frame of the discrete step either way), at rest
  // on the goal after 2 s.
  const int settle = step + static_cast<int>(std::lround(gaze.head_settle_sec / kDt));
  EXPECT_NEAR(r.head_deg[settle], 0.9 * goal, 0.03 * goal);
  EXPECT_NEAR(r.head_deg[359], goal, 0.01 * goal);
}

TEST(GazeControllerTest, AfterALargeShiftTheEyesKeepAtMostTheirResidual) {
  GazeParams gaze;
  gaze.head_gain = 0.3;  // alone the head would leave the eyes 46 deg off
  gaze.blink_on_large_shift_probability = 1.0;
  const Response r = RunFrames(gaze, TargetStep(1.0, 60.0), 360);
  const double goal = HeadYawGoalDeg(gaze, 60.0);
  EXPECT_GT(goal, 60.0 - gaze.eye_residual_max_deg);  // the pitch takes part of the residual
  EXPECT_NEAR(r.head_deg[359], goal, 0.01 * goal);
  // The 60 degree shift comes with one blink, at its start.
  ASSERT_EQ(r.blink_frames.size(), 1u);
  EXPECT_EQ(r.blink_frames[0], 120);
  EXPECT_GE(r.blink_sec[0], 0.08);
  EXPECT_LE(r.blink_sec[0], 0.5);
}

TEST(GazeControllerTest, HeadSpeedLimitHoldsInTheWorldWhileTheBodyTurns) {
  // The body turns left at 500 deg/s while the eyes go to a target 90 deg to the left: the
  // head turns with the body, and its own turn on top is held to the limit in the world.
  const GazeParams gaze;
  const GazeControlParams params(gaze);
  GazeControlState state;
  const std::vector<Fixation> fixations = TargetStep(0.05, 90.0);
  const GazeTargetFn target = [](const GazeTarget& t) { return t.point; };
  std::mt19937_64 blink_rng(5);
  GazeStepInputs in;
  in.p_WE = Eigen::Vector3d(0, 0, kEyeHeight);
  double last_world_yaw = 0.0;
  const double body_rate = 500.0 * kDegToRad;
  double max_world_rate = 0.0;
  for (int f = 0; f < 60; ++f) {
    in.t_sec = f * kDt;
    const double body_yaw = std::min(body_rate * in.t_sec, 0.5 * kPi);
    in.R_WB = Eigen::AngleAxisd(body_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    StepGaze(params, fixations, target, in, &blink_rng, &state);
    state.last_dir_W = GazeDirection(params, fixations, target, state, in.t_sec, in.p_WE);
    const double world_yaw = body_yaw + state.head_yaw;
    if (f > 0) max_world_rate = std::max(max_world_rate, (world_yaw - last_world_yaw) / kDt);
    last_world_yaw = world_yaw;
  }
  EXPECT_GT(max_world_rate / kDegToRad, 0.9 * gaze.head_max_speed_deg_per_sec);
  EXPECT_LE(max_world_rate / kDegToRad, gaze.head_max_speed_deg_per_sec + 1e-6);
}

TEST(GazeControllerTest, ArrivingFixationLandsOnItsTime) {
  const GazeParams gaze;
  const Response r = RunFrames(gaze, TargetStep(1.0, 30.0, /*arrive=*/true), 240);
  // Still ahead 0.2 s before; within 0.1 m (at 2 m: 2.9 deg) of the target at 1 s, without the
  // hypometric undershoot.
  EXPECT_NEAR(r.gaze_deg[96], 0.0, 1e-9);
  EXPECT_GT(r.gaze_deg[120], 30.0 - std::atan2(0.1, 2.0) / kDegToRad - 0.3);
  EXPECT_NEAR(r.gaze_deg[200], 30.0, 1e-6);
}

TEST(GazeControllerTest, LimitToEyeRangeHoldsTheGazeAtTheRange) {
  const GazeControlParams params{GazeParams{}};
  const Eigen::Matrix3d R_WG = Eigen::Matrix3d::Identity();  // goggles forward: -Y
  const Eigen::Vector3d forward(0, -1, 0);
  // 60 degrees to the side: held at 45.
  const Eigen::Vector3d side = PointAt(60.0).normalized() - Eigen::Vector3d(0, 0, 0);
  const Eigen::Vector3d d_side(side.x(), side.y(), 0.0);
  const Eigen::Vector3d held = LimitToEyeRange(params, R_WG, d_side.normalized());
  EXPECT_NEAR(std::acos(held.dot(forward)) / kDegToRad, 45.0, 1e-9);
  EXPECT_NEAR(YawDeg(held), 45.0, 1e-9);
  // 54 degrees down: the range reaches the rest's 10 degrees further down (55): not held.
  const Eigen::Vector3d down(0, -std::cos(54.0 * kDegToRad), -std::sin(54.0 * kDegToRad));
  EXPECT_TRUE(LimitToEyeRange(params, R_WG, down).isApprox(down, 1e-12));
}

TEST(GazeControllerTest, HeadCommandAddsTheStrideLockedYaw) {
  GazeControlState state;
  state.head_yaw = 0.2;
  state.head_pitch = 0.1;
  BodyCommand cmd;
  cmd.gait_amplitude = 1.0;
  cmd.gait_phase = 0.5 * kPi;
  CommandHead(GazeParams{}, state, &cmd);
  EXPECT_DOUBLE_EQ(cmd.head_yaw, 0.2 + GazeParams{}.stride_head_yaw_rad);
  EXPECT_DOUBLE_EQ(cmd.head_pitch, 0.1);
}

}  // namespace
}  // namespace intentsim::sim::scripted
