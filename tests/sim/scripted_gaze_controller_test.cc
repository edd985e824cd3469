// The scripted human's eyes and head, frame by frame: the response to a step of the target.
#include <gtest/gtest.h>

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

TEST(GazeControllerTest, EyesJumpFirstAndTheHeadFollowsWithItsLag) {
  const GazeParams gaze;  // dead zone 14 deg, gain 0.8, lag 0.15 s
  const Response r = RunFrames(gaze, TargetStep(1.0, 30.0), 360);
  const int step = 120;  // t = 1 s
  EXPECT_NEAR(r.gaze_deg[step - 1], 0.0, 1e-9);
  EXPECT_NEAR(r.head_deg[step - 1], 0.0, 1e-9);
  // The primary saccade (2.2 ms/deg x 30 deg + 21 ms = 87 ms) lands at the hypometric gain;
  // the corrective saccade follows after 0.15 s.
  const int primary_end = step + 11;  // 92 ms
  EXPECT_NEAR(r.gaze_deg[primary_end], gaze.hypometric_gain * 30.0, 1e-6);
  EXPECT_NEAR(r.gaze_deg[step + 40], 30.0, 1e-6);  // 333 ms: on the target
  // The head has barely begun when the eyes are there, and never passes its goal.
  const double goal = gaze.head_gain * (30.0 - gaze.head_dead_zone_deg);
  EXPECT_GT(r.head_deg[primary_end], 0.0);
  EXPECT_LT(r.head_deg[primary_end], 0.5 * goal);
  for (int f = step; f < 360; ++f) {
    ASSERT_GE(r.head_deg[f], r.head_deg[f - 1]) << f;
    ASSERT_LE(r.head_deg[f], goal + 1e-9) << f;
  }
  // With the gaze still, the head closes the same share of the rest each frame: a first-order
  // lag with head_time_constant_sec.
  const double alpha = 1.0 - std::exp(-kDt / gaze.head_time_constant_sec);
  for (int f = step + 60; f < step + 80; ++f) {
    EXPECT_NEAR(r.head_deg[f + 1] - r.head_deg[f], alpha * (goal - r.head_deg[f]), 1e-9) << f;
  }
  EXPECT_NEAR(r.head_deg[359], goal, 0.01 * goal);  // 2 s = 13 time constants on
}

TEST(GazeControllerTest, EyeRangePullsTheHeadAlong) {
  GazeParams gaze;
  gaze.head_gain = 0.3;  // alone the head would turn 0.3 x (60 - 14) = 13.8 deg
  gaze.blink_on_large_shift_probability = 1.0;
  const Response r = RunFrames(gaze, TargetStep(1.0, 60.0), 360);
  for (int f = 0; f < 360; ++f) {
    ASSERT_LE(r.gaze_deg[f] - r.head_deg[f], gaze.eye_range_deg + 1e-9) << f;
  }
  EXPECT_NEAR(r.head_deg[359], 60.0 - gaze.eye_range_deg, 1e-6);
  // The 60 degree shift comes with one blink, at its start.
  ASSERT_EQ(r.blink_frames.size(), 1u);
  EXPECT_EQ(r.blink_frames[0], 120);
  EXPECT_GE(r.blink_sec[0], 0.08);
  EXPECT_LE(r.blink_sec[0], 0.5);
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
  // 50 degrees to the side: held at 35.
  const Eigen::Vector3d side = PointAt(50.0).normalized() - Eigen::Vector3d(0, 0, 0);
  const Eigen::Vector3d d_side(side.x(), side.y(), 0.0);
  const Eigen::Vector3d held = LimitToEyeRange(params, R_WG, d_side.normalized());
  EXPECT_NEAR(std::acos(held.dot(forward)) / kDegToRad, 35.0, 1e-9);
  EXPECT_NEAR(YawDeg(held), 35.0, 1e-9);
  // 45 degrees down: the range reaches the rest's 15 degrees further down (50): not held.
  const Eigen::Vector3d down(0, -std::cos(45.0 * kDegToRad), -std::sin(45.0 * kDegToRad));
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
