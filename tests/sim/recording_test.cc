// The recording's data types without files: MoGaze's pose rows and body ids.
#include "intentsim/sim/recording.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace intentsim::sim {
namespace {

TEST(RecordingTest, RowFromPoseAndPoseFromRowAreInverse) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, -2, 0.5).normalized()).matrix();
  X_WB.translation() = Eigen::Vector3d(1.25, -0.5, 0.75);
  BodyTrajectory poses(2, 7);
  poses.row(0) = RowFromPose(X_WB);
  poses.row(1) = RowFromPose(Eigen::Isometry3d::Identity());
  EXPECT_TRUE(PoseFromRow(poses, 0).isApprox(X_WB, 1e-12));
  // MoGaze's order: position, then the quaternion x y z and w last.
  const Eigen::Quaterniond q(X_WB.linear());
  EXPECT_EQ(poses(0, 3), q.x());
  EXPECT_EQ(poses(0, 6), q.w());
  EXPECT_EQ(poses(1, 6), 1.0);
  EXPECT_EQ(poses(0, 0), 1.25);
}

TEST(RecordingTest, RowsAreNormalisedOnlyAsPoses) {
  BodyTrajectory poses(1, 7);
  poses.row(0) << 0, 0, 0, 0, 0, 0, 2;  // an unnormalised identity, as a bad file may hold
  EXPECT_EQ(QuaternionFromRow(poses, 0).w(), 2.0);
  EXPECT_TRUE(PoseFromRow(poses, 0).linear().isApprox(Eigen::Matrix3d::Identity()));
  const Eigen::Quaterniond q = QuaternionFromXyzw(0.1, 0.2, 0.3, 0.9);
  EXPECT_EQ(q.x(), 0.1);
  EXPECT_EQ(q.w(), 0.9);
}

TEST(RecordingTest, MoGazeBodyIdsReproduceTheRealKeyOrder) {
  const std::vector<std::string> real_order = {
      "table",    "cup_red",     "laiva_shelf", "vesken_shelf", "plate_blue", "jug",
      "goggles",  "plate_green", "plate_red",   "cup_green",    "cup_blue",   "red_chair",
      "cup_pink", "plate_pink",  "bowl",        "blue_chair"};
  std::vector<std::string> keys;
  for (const auto& n : real_order) keys.push_back("body " + std::to_string(*MoGazeBodyId(n)));
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, keys);
}

}  // namespace
}  // namespace intentsim::sim
