#include "intentsim/sim/human_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "angles.h"

namespace intentsim::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

Eigen::VectorXd ZeroRow() { return Eigen::VectorXd::Zero(kNumJointColumns); }

int Col(const HumanModel& m, const std::string& name) {
  const auto& c = m.column_names();
  return static_cast<int>(std::find(c.begin(), c.end(), name) - c.begin());
}

// A second, independent formulation: the URDF chain of elementary joints (prismatic X, Y, Z, then
// revolute X, Y, Z about the moved axes) composed as 4x4 homogeneous matrices with AngleAxis.
Eigen::Matrix4d ChainPose(const HumanModel& m, const BoneOffsets& t, const Eigen::VectorXd& q,
                          int joint) {
  std::vector<int> chain;
  for (int j = joint; j >= 0; j = m.joint(j).parent) chain.insert(chain.begin(), j);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int j : chain) {
    const Eigen::Vector3d trans = j == 0 ? Eigen::Vector3d(q.head<3>()) : Eigen::Vector3d(t.col(j));
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
      P(axis, 3) = trans[axis];
      T = T * P;
    }
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
      R.topLeftCorner<3, 3>() =
          Eigen::AngleAxisd(q[3 + 3 * j + axis], Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      T = T * R;
    }
  }
  return T;
}

TEST(HumanModelTest, EmbeddedModelHasTheMoGazeTree) {
  const HumanModel& m = HumanModel::MoGaze();
  ASSERT_EQ(m.num_joints(), 21);
  EXPECT_EQ(m.column_names().size(), 66u);
  EXPECT_EQ(m.column_names()[0], "baseTransX");
  EXPECT_EQ(m.column_names()[15], "headRotX");
  EXPECT_EQ(m.column_names()[39], "rWristRotX");
  EXPECT_EQ(m.column_names()[65], "rToeRotZ");
  EXPECT_EQ(m.fixed_key_names().size(), 60u);
  EXPECT_EQ(m.fixed_key_names()[0], "pelvisTransX");
  EXPECT_EQ(m.fixed_key_names()[59], "rToeTransZ");
  EXPECT_EQ(m.joint(*m.FindJoint("lHip")).parent, 0);  // hips hang from the base, not the pelvis
  EXPECT_EQ(m.joint(*m.FindJoint("rWrist")).parent, *m.FindJoint("rElbow"));
  EXPECT_EQ(m.joint(*m.FindJoint("head")).shapes.at(0).type, LinkShape::Type::kSphere);
  EXPECT_DOUBLE_EQ(m.joint(*m.FindJoint("head")).shapes.at(0).size.x(), 0.13);
}

TEST(HumanModelTest, JointRotationIsIntrinsicXyz) {
  const double a = 0.3, b = -0.7, c = 1.1;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  EXPECT_TRUE(JointRotation(a, b, c).isApprox(expected, 1e-12));
}

// Units in the last place between two doubles of the same sign (0 when equal).
double UlpsApart(double a, double b) {
  if (a == b) return 0.0;
  const double ulp = std::nextafter(std::abs(b), INFINITY) - std::abs(b);
  return std::abs(a - b) / ulp;
}

// The library's values are within about an ulp of the exact ones; CosSin's within 2.5.
TEST(HumanModelTest, CosSinIsWithinThreeUlpOfTheLibrary) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> joint(-40.0, 40.0), wide(-1e5, 1e5), narrow(-1.0, 1.0);
  double worst = 0.0;
  auto check = [&](double x) {
    const auto [c, s] = CosSin(x);
    worst = std::max({worst, UlpsApart(c, std::cos(x)), UlpsApart(s, std::sin(x))});
    ASSERT_LE(UlpsApart(c, std::cos(x)), 3.0) << "cos " << x;
    ASSERT_LE(UlpsApart(s, std::sin(x)), 3.0) << "sin " << x;
  };
  for (int i = 0; i < 200000; ++i) check(joint(rng));
  for (int i = 0; i < 200000; ++i) check(wide(rng));
  for (int i = 0; i < 100000; ++i) check(narrow(rng) * 1e-3);
  // Next to the quadrant boundaries, where the reduced angle is smallest, and large angles.
  for (int k = -64; k <= 64; ++k) {
    const double x = k * (kPi / 2);
    for (double v : {x, std::nextafter(x, -INFINITY), std::nextafter(x, INFINITY), x + 1e-9}) {
      if (v != 0.0) check(v);
    }
  }
  for (double x : {1e3, -2.5e4, 99999.9, 12345.678}) check(x);
  EXPECT_GT(worst, 0.0);  // not the library itself
  // Zeros keep their sign; beyond 1e5 and for infinities and NaN the library's values.
  EXPECT_EQ(CosSin(0.0), std::make_pair(1.0, 0.0));
  EXPECT_TRUE(std::signbit(CosSin(-0.0).second));
  EXPECT_EQ(CosSin(3e7), std::make_pair(std::cos(3e7), std::sin(3e7)));
  EXPECT_TRUE(std::isnan(CosSin(INFINITY).first));
  EXPECT_TRUE(std::isnan(CosSin(NAN).second));
}

TEST(HumanModelTest, ZeroPoseStacksTheOffsets) {
  const HumanModel& m = HumanModel::MoGaze();
  const BoneOffsets t = m.default_offsets();
  Eigen::VectorXd q = ZeroRow();
  q.head<3>() << 1.0, 2.0, 0.9;
  HumanPose pose;
  ForwardKinematics(m, t, q, &pose);
  // Head = base + pelvis + torso + neck + head offsets, by hand.
  const Eigen::Vector3d head(1.0, 2.0 - 0.0181, 0.9 + 0.0741 + 0.2008 + 0.2336 + 0.1399);
  EXPECT_TRUE(pose[HumanJoint::kHead].translation().isApprox(head, 1e-12));
  // Right wrist: torso + rinnerShoulder + rShoulder + rElbow + rWrist.
  const Eigen::Vector3d rwrist(1.0 - 0.0357 - 0.1528 - 0.2434 - 0.2671, 2.0 + 0.0003 - 0.0018,
                               0.9 + 0.0741 + 0.2008 + 0.1833 + 0.0003);
  EXPECT_TRUE(pose[HumanJoint::kRWrist].translation().isApprox(rwrist, 1e-12));
  // Hand centre sits 0.08825 m further out along -X, 0.00437 up.
  EXPECT_TRUE(pose.p_WRHand.isApprox(rwrist + Eigen::Vector3d(-0.08825, 0, 0.00437), 1e-12));
  EXPECT_TRUE(pose[HumanJoint::kHead].linear().isIdentity(1e-12));
}

TEST(HumanModelTest, BaseYawTurnsTheWholeBody) {
  const HumanModel& m = HumanModel::MoGaze();
  const BoneOffsets t = m.default_offsets();
  Eigen::VectorXd q = ZeroRow();
  q[5] = kPi / 2;  // baseRotZ: forward (-Y) becomes +X
  HumanPose pose;
  ForwardKinematics(m, t, q, &pose);
  // The left hip offset (+0.0903, 0, 0) turns to (0, +0.0903, 0).
  EXPECT_TRUE(pose[HumanJoint::kLHip].translation().isApprox(Eigen::Vector3d(0, 0.0903, 0), 1e-9));
  const Eigen::Vector3d forward = pose[HumanJoint::kHead].linear() * Eigen::Vector3d(0, -1, 0);
  EXPECT_TRUE(forward.isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
}

TEST(HumanModelTest, ElbowBendMovesOnlyTheForearm) {
  const HumanModel& m = HumanModel::MoGaze();
  const BoneOffsets t = m.default_offsets();
  Eigen::VectorXd q = ZeroRow();
  q[Col(m, "rElbowRotZ")] = kPi / 2;  // forearm (-X) swings to -Y (forward)
  HumanPose pose, rest;
  ForwardKinematics(m, t, q, &pose);
  ForwardKinematics(m, t, ZeroRow(), &rest);
  const Eigen::Vector3d elbow = rest[HumanJoint::kRElbow].translation();
  EXPECT_TRUE(pose[HumanJoint::kRElbow].translation().isApprox(elbow, 1e-12));
  const Eigen::Vector3d expected = elbow + Eigen::Vector3d(-0.0018, 0.2671, 0.0003);
  // Rz(90°) maps (-0.2671, -0.0018, 0.0003) to (0.0018, -0.2671, 0.0003).
  EXPECT_TRUE(pose[HumanJoint::kRWrist].translation().isApprox(
      elbow + Eigen::Vector3d(0.0018, -0.2671, 0.0003), 1e-9))
      << pose[HumanJoint::kRWrist].translation().transpose() << " vs " << expected.transpose();
  EXPECT_TRUE(pose[HumanJoint::kLWrist].translation().isApprox(
      rest[HumanJoint::kLWrist].translation(), 1e-12));
}

TEST(HumanModelTest, MatchesTheElementaryJointChainOnRandomPoses) {
  const HumanModel& m = HumanModel::MoGaze();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi), len(-0.4, 0.4);
  for (int trial = 0; trial < 20; ++trial) {
    BoneOffsets t = BoneOffsets::Zero();
    for (int j = 1; j < kNumHumanJoints; ++j) t.col(j) << len(rng), len(rng), len(rng);
    Eigen::VectorXd q(kNumJointColumns);
    for (int c = 0; c < kNumJointColumns; ++c) q[c] = c < 3 ? len(rng) * 5 : angle(rng);
    HumanPose pose;
    ForwardKinematics(m, t, q, &pose);
    for (int j = 0; j < kNumHumanJoints; ++j) {
      const Eigen::Matrix4d T = ChainPose(m, t, q, j);
      EXPECT_TRUE(pose.X_WJ[j].matrix().isApprox(T, 1e-9)) << "joint " << m.joint(j).name;
    }
  }
}

TEST(HumanModelTest, UpdatingASubtreeEqualsTheFullForwardKinematics) {
  const HumanModel& model = HumanModel::MoGaze();
  const BoneOffsets offsets = model.default_offsets();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int shoulder = *model.FindJoint("rShoulder");
  auto below_shoulder = [&](int j) {
    for (int k = j; k >= 0; k = model.joint(k).parent) {
      if (k == shoulder) return true;
    }
    return false;
  };
  int moved = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd values(kNumJointColumns);
    for (int i = 0; i < kNumJointColumns; ++i) values[i] = u(rng);
    HumanPose updated;
    ForwardKinematics(model, offsets, values, &updated);
    // New angles for the right shoulder and the joints below it only.
    for (int j = 1; j < kNumHumanJoints; ++j) {
      if (!below_shoulder(j)) continue;
      for (int a = 0; a < 3; ++a) values[3 + 3 * j + a] = u(rng);
      ++moved;
    }
    UpdateForwardKinematics(model, offsets, values, shoulder, &updated);
    HumanPose full;
    ForwardKinematics(model, offsets, values, &full);
    for (int j = 0; j < kNumHumanJoints; ++j) {
      EXPECT_TRUE(updated.X_WJ[j].isApprox(full.X_WJ[j], 1e-12)) << model.joint(j).name;
    }
    EXPECT_TRUE(updated.p_WRHand.isApprox(full.p_WRHand, 1e-12));
    EXPECT_TRUE(updated.p_WLHand.isApprox(full.p_WLHand, 1e-12));
    EXPECT_TRUE(updated.X_WGoggles.isApprox(full.X_WGoggles, 1e-12));
  }
  EXPECT_EQ(moved, 20 * 3);  // shoulder, elbow, wrist
  HumanPose pose;
  EXPECT_THROW(
      UpdateForwardKinematics(model, offsets, Eigen::VectorXd::Zero(kNumJointColumns), 0, &pose),
      std::invalid_argument);
}

TEST(HumanModelTest, ChainForwardKinematicsGivesTheChainsFramesAndLeavesTheRest) {
  const HumanModel& model = HumanModel::MoGaze();
  const BoneOffsets offsets = model.default_offsets();
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int joint = 0; joint < kNumHumanJoints; ++joint) {
    Eigen::VectorXd values(kNumJointColumns);
    for (int i = 0; i < kNumJointColumns; ++i) values[i] = u(rng);
    HumanPose full;
    ForwardKinematics(model, offsets, values, &full);
    HumanPose chain;
    const Eigen::Isometry3d untouched(Eigen::Translation3d(9, 9, 9));
    chain.X_WJ.fill(untouched);
    ChainForwardKinematics(model, offsets, values, joint, &chain);
    std::vector<bool> on_chain(kNumHumanJoints, false);
    for (int k = joint; k >= 0; k = model.joint(k).parent) on_chain[k] = true;
    for (int j = 0; j < kNumHumanJoints; ++j) {
      EXPECT_EQ(chain.X_WJ[j].matrix(), (on_chain[j] ? full.X_WJ[j] : untouched).matrix())
          << model.joint(joint).name << " / " << model.joint(j).name;
    }
  }
  // In two steps, the second below a joint the first computed: the same frames.
  Eigen::VectorXd values(kNumJointColumns);
  for (int i = 0; i < kNumJointColumns; ++i) values[i] = u(rng);
  const int shoulder = *model.FindJoint("rinnerShoulder"), wrist = *model.FindJoint("rWrist");
  HumanPose one, two;
  ChainForwardKinematics(model, offsets, values, wrist, &one);
  ChainForwardKinematics(model, offsets, values, shoulder, &two);
  ChainForwardKinematics(model, offsets, values, wrist, &two, shoulder);
  for (int j = wrist; j >= 0; j = model.joint(j).parent) {
    EXPECT_EQ(two.X_WJ[j].matrix(), one.X_WJ[j].matrix()) << model.joint(j).name;
  }
  HumanPose pose;
  EXPECT_THROW(ChainForwardKinematics(model, offsets, Eigen::VectorXd::Zero(kNumJointColumns),
                                      kNumHumanJoints, &pose),
               std::invalid_argument);
  EXPECT_THROW(
      ChainForwardKinematics(model, offsets, values, wrist, &pose, *model.FindJoint("lShoulder")),
      std::invalid_argument);
}

TEST(HumanModelTest, FixedValuesRoundTripInAnyOrder) {
  const HumanModel& m = HumanModel::MoGaze();
  BoneOffsets t = m.default_offsets();
  t(1, 4) = 0.123;  // headTransY
  std::vector<std::string> keys = m.fixed_key_names();
  std::vector<double> values = m.FixedFromOffsets(t);
  std::reverse(keys.begin(), keys.end());
  std::reverse(values.begin(), values.end());
  EXPECT_TRUE(m.OffsetsFromFixed(keys, values).isApprox(t, 0));
}

TEST(HumanModelTest, FixedValuesErrorsNameTheKey) {
  const HumanModel& m = HumanModel::MoGaze();
  std::vector<std::string> keys = m.fixed_key_names();
  std::vector<double> values(keys.size(), 0.0);
  keys[3] = "torsoTransQ";
  EXPECT_THAT(
      [&] { m.OffsetsFromFixed(keys, values); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("unknown joint offset name 'torsoTransQ'")));
  keys = m.fixed_key_names();
  keys.pop_back();
  values.pop_back();
  EXPECT_THAT([&] { m.OffsetsFromFixed(keys, values); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'rToeTransZ' is missing")));
  EXPECT_THAT([&] { m.OffsetsFromFixed(keys, {1.0}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("must match")));
}

TEST(HumanModelTest, ParseRejectsBrokenDescriptions) {
  EXPECT_THAT([] { HumanModel::Parse("{", "m.json"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("m.json: not valid JSON")));
  EXPECT_THAT([] { HumanModel::Parse(R"({"joints": []})", "m.json"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected 21 joints, got 0")));
}

TEST(HumanModelTest, ForwardKinematicsRejectsWrongRowLength) {
  HumanPose pose;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(65);
  EXPECT_THAT([&] { ForwardKinematics(HumanModel::MoGaze(), BoneOffsets::Zero(), q, &pose); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected 66 joint values, got 65")));
}

}  // namespace
}  // namespace intentsim::sim
