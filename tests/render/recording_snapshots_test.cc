#include "intentsim/render/recording_snapshots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"

namespace intentsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr int kPoseFrames = 4;

// The head's goggles frame of a person standing at (0, 1) and turned by `yaw` about world z.
Eigen::Isometry3d HeadGoggles(double yaw) {
  const sim::HumanModel& model = sim::HumanModel::MoGaze();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(sim::kNumJointColumns);
  values.head<3>() = Eigen::Vector3d(0.0, 1.0, 0.95);
  values[5] = yaw;
  sim::HumanPose pose;
  sim::ForwardKinematics(model, model.default_offsets(), values, &pose);
  return pose.X_WGoggles;
}

sim::BodyTrajectory Rows(const Eigen::Isometry3d& X_WB) {
  sim::BodyTrajectory poses(kPoseFrames, 7);
  for (int i = 0; i < kPoseFrames; ++i) poses.row(i) = sim::RowFromPose(X_WB);
  return poses;
}

void ExpectPosesNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tolerance) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tolerance) << a.matrix() << "\n"
                                                                        << b.matrix();
}

TEST(GogglesPoseTest, SyntheticCalibrationGivesTheHeadFrameTurnedByTheMount) {
  const Eigen::Isometry3d X_WH = HeadGoggles(0.7);
  const sim::BodyTrajectory goggles = Rows(X_WH);
  // Without a mounting error the visor frame is the head's goggles frame.
  const auto exact = GogglesPose(goggles, 2, sim::TrackerCalibration(Eigen::Vector3d::Zero()));
  ASSERT_TRUE(exact);
  ExpectPosesNear(*exact, X_WH, 1e-12);
  // A mounting error turns it by that rotation, in the goggles frame.
  const Eigen::Vector3d mount(0.02, -0.05, 0.03);
  const auto tilted = GogglesPose(goggles, 2, sim::TrackerCalibration(mount));
  ASSERT_TRUE(tilted);
  Eigen::Isometry3d expected = X_WH;
  expected.linear() = X_WH.linear() * Eigen::AngleAxisd(mount.norm(), mount.normalized()).matrix();
  ExpectPosesNear(*tilted, expected, 1e-12);
}

TEST(GogglesPoseTest, TheVisorFacesTheTrackersForwardAxisWhateverTheBodyAxes) {
  // A goggles body whose own axes are the world's, with the tracker's forward axis (+z) mapped
  // onto the body's +x by the calibration: the visor faces world +x, its up is world +z.
  Eigen::Matrix3d R_GT;  // tracker x (right) -> body -y, y (down) -> -z, z (forward) -> +x
  R_GT << 0, 0, 1,       //
      -1, 0, 0,          //
      0, -1, 0;
  const Eigen::Isometry3d X_WG(Eigen::Translation3d(1.0, 2.0, 1.6));
  const auto X_WV = GogglesPose(Rows(X_WG), 0, Eigen::Quaterniond(R_GT));
  ASSERT_TRUE(X_WV);
  const Eigen::Vector3d forward_W = X_WV->linear() * -Eigen::Vector3d::UnitY();
  const Eigen::Vector3d up_W = X_WV->linear() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((forward_W - Eigen::Vector3d::UnitX()).norm(), 1e-12) << forward_W.transpose();
  EXPECT_LT((up_W - Eigen::Vector3d::UnitZ()).norm(), 1e-12) << up_W.transpose();
  EXPECT_EQ(X_WV->translation(), Eigen::Vector3d(1.0, 2.0, 1.6));
}

TEST(GogglesPoseTest, LostTrackingGivesNothingAndBadFramesThrow) {
  sim::BodyTrajectory goggles = Rows(HeadGoggles(0.0));
  goggles.row(1).tail<4>().setZero();
  goggles(3, 0) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Quaterniond q_c = sim::TrackerCalibration(Eigen::Vector3d::Zero());
  EXPECT_TRUE(GogglesPose(goggles, 0, q_c));
  EXPECT_FALSE(GogglesPose(goggles, 1, q_c));
  EXPECT_FALSE(GogglesPose(goggles, 3, q_c));
  EXPECT_THAT([&] { GogglesPose(goggles, kPoseFrames, q_c); },
              ThrowsMessage<std::out_of_range>(HasSubstr("GogglesPose: frame 4 outside [0, 4)")));
}

// A recording of the person standing still with its goggles body turned 90 degrees away from
// the head, with or without a gaze file.
std::shared_ptr<const sim::RecordingSource> TurnedGogglesRecording(bool with_gaze) {
  const sim::SceneModel& scene = sim::SceneModel::Default();
  auto rec = std::make_shared<sim::Recording>();
  rec->name = "p1_1";
  rec->participant = 1;
  rec->joints = sim::JointTrajectory::Zero(kPoseFrames, sim::kNumJointColumns);
  for (int i = 0; i < kPoseFrames; ++i) rec->joints.row(i).head<3>() << 0.0, 1.0, 0.95;
  rec->offsets = sim::HumanModel::MoGaze().default_offsets();
  for (const sim::SceneBody& body : scene.bodies()) {
    sim::RecordedBody b;
    b.name = body.name;
    b.kind = sim::InferBodyKind(body.name);
    b.poses = Rows(body.X_WB);
    rec->bodies.push_back(b);
  }
  Eigen::Isometry3d X_WG = HeadGoggles(0.0);
  X_WG.linear() = Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitZ()).matrix() * X_WG.linear();
  sim::RecordedBody goggles;
  goggles.name = "goggles";
  goggles.kind = sim::BodyKind::kTracker;
  goggles.poses = Rows(X_WG);
  rec->bodies.push_back(goggles);
  sim::AssignBodyIds(&rec->bodies);
  if (with_gaze) {
    rec->gaze.emplace();
    rec->gaze->samples = sim::GazeSamples::Zero(kPoseFrames, 6);
    rec->gaze->samples.col(4).setConstant(1000.0);
    rec->gaze->samples.col(5).setConstant(0.95);
    rec->gaze->calibration = sim::TrackerCalibration(Eigen::Vector3d::Zero());
  }
  rec->segments = {{0, kPoseFrames - 1, "null"}};
  return std::make_shared<sim::RecordingSource>(std::move(rec));
}

TEST(RecordingSnapshotsTest, VisorIsAtTheRecordedGogglesWhenTheCalibrationIsKnown) {
  const sim::SceneModel& scene = sim::SceneModel::Default();
  RecordingSnapshots with(TurnedGogglesRecording(true), scene);
  with.Read(1);
  const Snapshot s = with.Make({}, OverviewCamera(scene), 64, 48);
  ASSERT_TRUE(s.X_WGoggles);
  const sim::Recording& rec = with.source().recording();
  ExpectPosesNear(*s.X_WGoggles, sim::PoseFromRow(rec.bodies.back().poses, 1), 1e-9);
  // Without a gaze file there is no calibration to say where the tracker faces: the head's frame.
  RecordingSnapshots without(TurnedGogglesRecording(false), scene);
  without.Read(1);
  EXPECT_FALSE(without.Make({}, OverviewCamera(scene), 64, 48).X_WGoggles);
}

}  // namespace
}  // namespace intentsim::render
