// The footstep plan and the leg IK: planted feet on a straight walk and in a turn on the spot,
// in the open, and the lower foot over a generated recording.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "angles.h"
#include "intentsim/predictor/stream.h"
#include "scripted/body_moves.h"
#include "scripted/footsteps.h"
#include "sim/open_floor_moves_test_util.h"

namespace intentsim::sim::scripted {
namespace {

constexpr HumanJoint kFootJoints[] = {HumanJoint::kLAnkle, HumanJoint::kLToe, HumanJoint::kRAnkle,
                                      HumanJoint::kRToe};

// Forward kinematics of every frame of a script (its feet planned).
struct Played {
  std::vector<HumanPose> poses;
  Eigen::MatrixXd rows;  // one frame per row, 66 joint values
};

class FootstepsTest : public OpenFloorMovesTest {
 protected:
  // Plans the feet of the moves so far and plays them.
  Played PlanAndPlay() {
    PlanFootsteps(participant_, composer_, &moves_.frames);
    Played out;
    const int n = moves_.frame();
    out.poses.resize(n);
    out.rows.resize(n, kNumJointColumns);
    Eigen::VectorXd row(kNumJointColumns);
    for (int k = 0; k < n; ++k) {
      composer_.Compose(moves_.frames[k].cmd, row, &out.poses[k]);
      out.rows.row(k) = row.transpose();
    }
    return out;
  }

  // A straight walk of 4 m along -y (the body faces it) between two stands.
  Played StraightWalk() {
    moves_.Stand(0.5);
    moves_.Walk({Eigen::Vector2d(0, 0), Eigen::Vector2d(0, -4)}, participant_.motion.walk_speed);
    moves_.Stand(1.0);
    return PlanAndPlay();
  }

  double FloorToe() const { return composer_.legs().sole + composer_.legs().p_AToe.z(); }
};

double HorizontalSpeed(const std::vector<HumanPose>& poses, HumanJoint j, int k) {
  return (poses[k][j].translation() - poses[k - 1][j].translation()).head<2>().norm() * kFps;
}

TEST(LegIkTest, PlacesTheFootAsForwardKinematicsFindsIt) {
  const HumanModel& model = HumanModel::MoGaze();
  const BoneOffsets offsets = model.default_offsets();
  const LegGeometry legs = LegGeometryOf(offsets);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd values = Eigen::VectorXd::Zero(kNumJointColumns);
  HumanPose pose;
  int reachable = 0;
  for (int i = 0; i < 200; ++i) {
    const Leg leg = i % 2 == 0 ? Leg::kLeft : Leg::kRight;
    const double yaw = 3.0 * u(rng);
    Eigen::Isometry3d X_WBase = BaseFrame(Eigen::Vector2d(u(rng), u(rng)), yaw);
    X_WBase.translation().z() = legs.standing_height - 0.3 * std::abs(u(rng));
    const Eigen::Vector3d hip = X_WBase * legs.p_BHip[static_cast<int>(leg)];
    FootTarget t;
    t.p_WAnkle = hip + Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), -0.45 - 0.3 * std::abs(u(rng)));
    t.yaw = yaw + 0.6 * u(rng);
    t.pitch = 0.5 * u(rng);
    t.toe = -std::max(0.0, t.pitch);
    const double min_flex = 0.09;
    const LegIkSolution ik = SolveLegIk(offsets, leg, X_WBase, t, min_flex);
    values.setZero();
    values.head<3>() = X_WBase.translation();
    values[5] = yaw;
    const int hip_j = static_cast<int>(leg == Leg::kLeft ? HumanJoint::kLHip : HumanJoint::kRHip);
    values.segment<3>(3 + 3 * hip_j) = ik.hip;
    values.segment<3>(3 + 3 * (hip_j + 1)) = ik.knee;
    values.segment<3>(3 + 3 * (hip_j + 2)) = ik.ankle;
    values.segment<3>(3 + 3 * (hip_j + 3)) = ik.toe;
    ForwardKinematics(model, offsets, values, &pose);
    // Never straighter than the limit, never bent backward.
    EXPECT_GE(ik.knee.x(), min_flex - 1e-6) << i;
    if (!ik.reachable) continue;
    ++reachable;
    EXPECT_LT((pose.X_WJ[hip_j + 2].translation() - t.p_WAnkle).norm(), 1e-9) << i;
    const Eigen::Matrix3d R_WF = (Eigen::AngleAxisd(t.yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(t.pitch, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
    EXPECT_LT(Eigen::AngleAxisd(pose.X_WJ[hip_j + 2].linear().transpose() * R_WF).angle(), 1e-9)
        << i;
    // The knee points along the foot's heading.
    const Eigen::Vector3d knee = pose.X_WJ[hip_j + 1].translation();
    const Eigen::Vector3d mid = 0.5 * (hip + t.p_WAnkle);
    EXPECT_GT((knee - mid).dot(Eigen::Vector3d(std::sin(t.yaw), -std::cos(t.yaw), 0.0)), 0.0) << i;
  }
  EXPECT_GT(reachable, 120);
}

TEST(LegIkTest, StretchesTowardTargetsOutOfReach) {
  const BoneOffsets offsets = HumanModel::MoGaze().default_offsets();
  FootTarget t;
  t.p_WAnkle = Eigen::Vector3d(0.09, -0.6, 0.0);
  Eigen::Isometry3d X_WBase = BaseFrame(Eigen::Vector2d::Zero(), 0.0);
  X_WBase.translation().z() = 0.8;
  const LegIkSolution ik = SolveLegIk(offsets, Leg::kLeft, X_WBase, t, 0.09);
  EXPECT_FALSE(ik.reachable);
  EXPECT_NEAR(ik.knee.x(), 0.09, 1e-6);
}

// On a straight walk the foot on the floor stays where it was put: the toe joints at floor
// height move less than a millimetre a frame (they moved with the walking speed before).
TEST_F(FootstepsTest, PlantedFootStaysPutOverItsStance) {
  const Played p = StraightWalk();
  int stance = 0;
  for (int k = 1; k < static_cast<int>(p.poses.size()); ++k) {
    for (const HumanJoint toe : {HumanJoint::kLToe, HumanJoint::kRToe}) {
      const bool down = p.poses[k][toe].translation().z() < FloorToe() + 1e-4 &&
                        p.poses[k - 1][toe].translation().z() < FloorToe() + 1e-4;
      if (!down) continue;
      ++stance;
      ASSERT_LT(HorizontalSpeed(p.poses, toe, k), 0.12) << "frame " << k;
    }
  }
  // Both feet down most of the time: more than the frames of one foot.
  EXPECT_GT(stance, moves_.frame());
}

// Each step of the walk: the foot leaves the floor, rises by 1.5 cm or more, lands ahead.
TEST_F(FootstepsTest, SwingFootLiftsAndLandsAhead) {
  const Played p = StraightWalk();
  const int n = static_cast<int>(p.poses.size());
  int steps = 0, long_steps = 0;
  for (const HumanJoint toe : {HumanJoint::kLToe, HumanJoint::kRToe}) {
    const HumanJoint ankle = toe == HumanJoint::kLToe ? HumanJoint::kLAnkle : HumanJoint::kRAnkle;
    int lift = -1;
    double top = 0.0;
    for (int k = 1; k < n; ++k) {
      const bool down = p.poses[k][toe].translation().z() < FloorToe() + 1e-4;
      const bool was_down = p.poses[k - 1][toe].translation().z() < FloorToe() + 1e-4;
      if (was_down && !down) {
        lift = k - 1;
        top = 0.0;
      }
      if (lift >= 0) top = std::max(top, p.poses[k][ankle].translation().z());
      if (!was_down && down && lift >= 0) {
        ++steps;
        // Ahead along the walk (-y); the ankle higher than standing by 1.5 cm or more.
        const double ahead =
            p.poses[lift][toe].translation().y() - p.poses[k][toe].translation().y();
        EXPECT_GT(ahead, -0.01) << "step landing at frame " << k;
        EXPECT_GT(top, composer_.legs().sole + 0.015) << "step landing at frame " << k;
        long_steps += ahead > 0.8;
        lift = -1;
      }
    }
  }
  // 4 m in steps of ~0.72 m (strides of ~1.4 m of each foot): at least 5 steps, most long.
  EXPECT_GE(steps, 5);
  EXPECT_GE(long_steps, 3);
}

// Over the walk: no foot joint below the floor, no knee straighter than the limit or bent
// backward, the feet where the plan put them (the legs reach), no jump between frames.
TEST_F(FootstepsTest, LegsReachTheFeetWithoutJumpsOrStraightKnees) {
  const Played p = StraightWalk();
  const int n = static_cast<int>(p.poses.size());
  const double min_flex = participant_.motion.posture.min_knee_flex;
  double fastest = 0.0;
  for (int k = 0; k < n; ++k) {
    const FeetCommand& feet = *moves_.frames[k].cmd.feet;
    for (const HumanJoint j : kFootJoints) {
      ASSERT_GT(p.poses[k][j].translation().z(), FloorToe() - 1e-6) << "frame " << k;
      if (k > 0) {
        fastest = std::max(
            fastest, (p.poses[k][j].translation() - p.poses[k - 1][j].translation()).norm() * kFps);
      }
    }
    for (const HumanJoint knee : {HumanJoint::kLKnee, HumanJoint::kRKnee}) {
      ASSERT_GE(p.rows(k, 3 + 3 * static_cast<int>(knee)), min_flex - 1e-6) << "frame " << k;
    }
    EXPECT_LT((p.poses[k][HumanJoint::kLAnkle].translation() - feet.left.p_WAnkle).norm(), 1e-6)
        << "frame " << k;
    EXPECT_LT((p.poses[k][HumanJoint::kRAnkle].translation() - feet.right.p_WAnkle).norm(), 1e-6)
        << "frame " << k;
  }
  EXPECT_LT(fastest, 6.0);
  EXPECT_GT(fastest, 2.0);  // the feet swing
}

// Turning half round on the spot: the feet step (the legs do not twist more than the pivot
// limit), and they end under the hips.
TEST_F(FootstepsTest, TurnOnTheSpotStepsInsteadOfTwistingTheLegs) {
  moves_.Stand(0.3);
  moves_.Turn(kPi - 0.01);
  moves_.Stand(1.0);
  const Played p = PlanAndPlay();
  const int n = static_cast<int>(p.poses.size());
  const double limit = participant_.motion.gait.max_twist_deg * kDegToRad;
  int lifts = 0;
  double worst = 0.0;
  for (int k = 1; k < n; ++k) {
    const double yaw = moves_.frames[k].cmd.yaw;
    for (const HumanJoint ankle : {HumanJoint::kLAnkle, HumanJoint::kRAnkle}) {
      const Eigen::Vector3d fwd = p.poses[k][ankle].linear() * Eigen::Vector3d(0, -1, 0);
      worst = std::max(worst, std::abs(WrapAngle(YawFacing(fwd.head<2>()) - yaw)));
    }
    for (const HumanJoint toe : {HumanJoint::kLToe, HumanJoint::kRToe}) {
      lifts += p.poses[k - 1][toe].translation().z() < FloorToe() + 1e-4 &&
               p.poses[k][toe].translation().z() >= FloorToe() + 1e-4;
    }
  }
  EXPECT_LE(worst, limit + 1e-6);
  EXPECT_GE(lifts, 3);
  // At the end both feet under their hips, turned with the body.
  for (const HumanJoint ankle : {HumanJoint::kLAnkle, HumanJoint::kRAnkle}) {
    const int hip = static_cast<int>(ankle) - 2;
    const Eigen::Vector3d d =
        p.poses[n - 1][ankle].translation() - p.poses[n - 1].X_WJ[hip].translation();
    EXPECT_LT(d.head<2>().norm(), participant_.motion.gait.step_tolerance_m + 0.01);
  }
}

// The plan draws nothing at random and depends on nothing but the script: twice the same.
TEST_F(FootstepsTest, IsDeterministic) {
  moves_.Stand(0.5);
  moves_.Walk({Eigen::Vector2d(0, 0), Eigen::Vector2d(1, -2)}, participant_.motion.walk_speed);
  moves_.Turn(1.0);
  std::vector<ScriptFrame> a = moves_.frames, b = moves_.frames;
  PlanFootsteps(participant_, composer_, &a);
  PlanFootsteps(participant_, composer_, &b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_TRUE(a[k].cmd.feet.has_value());
    EXPECT_EQ(a[k].cmd.feet->left.p_WAnkle, b[k].cmd.feet->left.p_WAnkle) << k;
    EXPECT_EQ(a[k].cmd.feet->right.p_WAnkle, b[k].cmd.feet->right.p_WAnkle) << k;
    EXPECT_EQ(a[k].cmd.feet->pelvis_drop, b[k].cmd.feet->pelvis_drop) << k;
    EXPECT_EQ(a[k].cmd.gait_phase, b[k].cmd.gait_phase) << k;
  }
}

// The lower foot (the toe joint with the smaller height) while the pelvis moves faster than
// 0.25 m/s (over +-0.1 s), in a recording of the default scene: its median horizontal speed
// (over +-1 frame) is below 0.1 m/s. The sinusoidal legs skated at ~0.7 m/s.
TEST(FootstepsEpisodeTest, LowerFootBarelyMovesWhileWalking) {
  EpisodeSpec spec;
  spec.participant = 2;
  spec.session = 1;
  spec.actions = 12;
  spec.seed = 4;
  const Recording rec = SimulateEpisode(SceneModel::Default(), ParticipantParams::Default(2), spec);
  const int n = rec.num_frames();
  std::vector<HumanPose> poses(n);
  for (int k = 0; k < n; ++k) {
    ForwardKinematics(HumanModel::MoGaze(), rec.offsets, rec.joints.row(k).transpose(), &poses[k]);
  }
  std::vector<double> speeds;
  const int half = 12;
  for (int k = 1; k + 1 < n; ++k) {
    const int lo = std::max(0, k - half), hi = std::min(n - 1, k + half);
    const double walk = (poses[hi][HumanJoint::kPelvis].translation() -
                         poses[lo][HumanJoint::kPelvis].translation())
                            .head<2>()
                            .norm() /
                        ((hi - lo) / kFps);
    if (walk <= 0.25) continue;
    const HumanJoint lower = poses[k][HumanJoint::kLToe].translation().z() <=
                                     poses[k][HumanJoint::kRToe].translation().z()
                                 ? HumanJoint::kLToe
                                 : HumanJoint::kRToe;
    speeds.push_back(
        (poses[k + 1][lower].translation() - poses[k - 1][lower].translation()).head<2>().norm() *
        kFps / 2.0);
  }
  ASSERT_GT(speeds.size(), 2000u);
  std::nth_element(speeds.begin(), speeds.begin() + speeds.size() / 2, speeds.end());
  EXPECT_LT(speeds[speeds.size() / 2], 0.1);
}

}  // namespace
}  // namespace intentsim::sim::scripted
