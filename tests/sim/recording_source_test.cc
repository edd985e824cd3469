// Recording source tests on files written here directly in the MoGaze layout (not through the
// project's writer): frames read from a recording, a missing gaze file, invalid samples, and the
// participants' recordings of a folder.
#include "intentsim/sim/recording_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "sim/raw_recording_util.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(RecordingSourceTest, FramesCarryJointsGazeAndObjects) {
  const fs::path dir = FreshDir("frames");
  RawRecording raw;
  raw.Write(dir, "p1_1");
  auto source = OpenRecording((dir / "p1_1").string());
  ASSERT_EQ(source->goals().names, std::vector<std::string>{"cup_red"});
  ASSERT_EQ(source->goals().locations, (std::vector<std::string>{"table", "laiva_shelf"}));
  predictor::Frame frame = predictor::MakeFrame(source->goals());
  source->ReadFrame(10, &frame);
  // Head by hand: base at (0.21, 0.5, 0.9) turned +90° about Z; the head offset (0, -0.0181, ...)
  // turns to (+0.0181, 0, ...).
  const Eigen::Vector3d head(0.2 + 0.001 * 10 + 0.0181, 0.5,
                             0.9 + 0.0741 + 0.2008 + 0.2336 + 0.1399);
  EXPECT_TRUE(frame.pose(predictor::TrackedJoint::kHead).translation().isApprox(head, 1e-9));
  const Eigen::Vector3d forward =
      frame.pose(predictor::TrackedJoint::kHead).linear() * Eigen::Vector3d(0, -1, 0);
  EXPECT_TRUE(forward.isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  // Gaze: from the goggles body, along their +z turned to world +X.
  ASSERT_TRUE(frame.gaze.valid);
  EXPECT_TRUE(frame.gaze.origin_W.isApprox(Eigen::Vector3d(0.25, 0.5, 1.6), 1e-12));
  EXPECT_TRUE(frame.gaze.direction_W.isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_TRUE(frame.p_WG.row(0).isApprox(Eigen::RowVector3d(2.0, 0.5, 1.6), 1e-12));
  EXPECT_EQ(source->goals().locations[frame.goal_location[0]], "table");
  EXPECT_DOUBLE_EQ(frame.time_sec, 10.0 / 120.0);
}

TEST(RecordingSourceTest, MissingGazeFileMeansInvalidGazeNotAnError) {
  const fs::path dir = FreshDir("nogaze");
  RawRecording raw;
  raw.write_gaze = false;
  raw.Write(dir, "p3_1");
  auto source = OpenRecording((dir / "p3_1").string());
  EXPECT_FALSE(source->has_gaze());
  EXPECT_TRUE(source->recording().report.gaze_file_missing);
  predictor::Frame frame = predictor::MakeFrame(source->goals());
  source->ReadFrame(5, &frame);
  EXPECT_FALSE(frame.gaze.valid);
  EXPECT_EQ(source->num_frames(), 40);
}

TEST(RecordingSourceTest, LowConfidenceAndNanAreHandled) {
  const fs::path dir = FreshDir("nan");
  RawRecording raw;
  raw.low_confidence_row = 7;
  raw.nan_joint_row = 3;
  raw.fixed_length_description = false;  // variable-length strings read as well
  raw.Write(dir, "p2_1");
  auto source = OpenRecording((dir / "p2_1").string());
  EXPECT_EQ(source->recording().report.invalid_gaze_frames, 1);
  EXPECT_EQ(source->recording().report.nan_joint_frames, 1);
  EXPECT_TRUE(source->recording().joints.row(3).isApprox(source->recording().joints.row(2), 0));
  predictor::Frame frame = predictor::MakeFrame(source->goals());
  source->ReadFrame(7, &frame);
  EXPECT_FALSE(frame.gaze.valid);
  source->ReadFrame(8, &frame);
  EXPECT_TRUE(frame.gaze.valid);
}

TEST(RecordingSourceTest, OpenParticipantsSelectsBySplitAndNamesMissingOnes) {
  const fs::path dir = FreshDir("split");
  RawRecording raw;
  raw.Write(dir, "p2_1");
  raw.Write(dir, "p1_2");
  raw.Write(dir, "p1_1");
  const auto sources = OpenParticipants(dir.string(), {1});
  ASSERT_EQ(sources.size(), 2u);
  EXPECT_EQ(sources[0]->name(), "p1_1");
  EXPECT_EQ(sources[1]->name(), "p1_2");
  EXPECT_THAT(
      [&] {
        OpenParticipants(dir.string(), {2, 3});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("participant 3 has no recording in")));
}

}  // namespace
}  // namespace intentsim::sim
