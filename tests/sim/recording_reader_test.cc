// RecordingReader and StreamedRecordingSource against ReadRecording and RecordingSource: the same
// frames for every window size (quirks included), the same evaluation, and the frames held in
// memory bounded by the window, not by the recording.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "common/test_recordings.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/sim/generator.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "recording_reader" / name;
  fs::remove_all(dir);
  return dir;
}

// A recording with the quirks the reader fills or cuts: NaN joint rows (leading, inside, last),
// NaN body rows (leading, a run, the last of a body longer than the others), gaze one row longer
// than the joints and the goal body two rows longer, low-confidence gaze, a walk so that frames
// differ.
std::string WriteQuirkyRecording(const fs::path& dir) {
  constexpr int kFrames = 300;
  Recording rec = test::StandingLookingAtCup(kFrames, "p2_1");
  for (int i = 0; i < kFrames; ++i) rec.joints(i, 0) = 0.01 * i;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int r : {0, 1, 150, 151, 152, kFrames - 1}) rec.joints(r, 7) = nan;
  rec.gaze->samples.conservativeResize(kFrames + 1, Eigen::NoChange);
  rec.gaze->samples.row(kFrames) = rec.gaze->samples.row(0);
  for (int r = 100; r < 140; ++r) rec.gaze->samples(r, 5) = 0.1;
  for (RecordedBody& b : rec.bodies) {
    for (int i = 0; i < kFrames; ++i) b.poses(i, 0) += 0.001 * i;
    if (b.name != "cup_red") continue;
    b.poses.conservativeResize(kFrames + 2, Eigen::NoChange);
    b.poses.row(kFrames) = b.poses.row(kFrames - 1);
    b.poses.row(kFrames + 1) = b.poses.row(kFrames - 1);
    b.poses(0, 1) = nan;
    for (int r = 60; r < 75; ++r) b.poses(r, 2) = nan;
    b.poses(kFrames + 1, 0) = nan;
  }
  rec.segments = {{0, 99, "null"}, {100, 199, "cup_red"}, {200, 299, "null"}};
  return test::WriteInto(dir, rec);
}

void ExpectSameFrame(const predictor::Frame& a, const predictor::Frame& b, int index) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.time_sec, b.time_sec) << index;
  for (int j = 0; j < predictor::kNumTrackedJoints; ++j) {
    EXPECT_TRUE(a.X_WJ[j].matrix() == b.X_WJ[j].matrix()) << "frame " << index << " joint " << j;
  }
  EXPECT_EQ(a.gaze.valid, b.gaze.valid) << index;
  EXPECT_TRUE(a.gaze.origin_W == b.gaze.origin_W) << index;
  EXPECT_TRUE(a.gaze.direction_W == b.gaze.direction_W) << index;
  EXPECT_TRUE(a.p_WG == b.p_WG) << index;
  EXPECT_TRUE(a.goal_location == b.goal_location) << index;
}

TEST(RecordingReaderTest, HeaderIsReadRecordingsWithoutFrames) {
  const std::string prefix = WriteQuirkyRecording(Fresh("header"));
  const Recording whole = ReadRecording(prefix);
  const RecordingReader reader(prefix);
  const Recording& h = reader.header();
  EXPECT_EQ(reader.num_frames(), whole.num_frames());
  EXPECT_EQ(h.num_frames(), 0);
  const ReadReport &a = h.report, &b = whole.report;
  EXPECT_EQ(a.frames_human, b.frames_human);
  EXPECT_EQ(a.frames_objects, b.frames_objects);
  EXPECT_EQ(a.frames_gaze, b.frames_gaze);
  EXPECT_EQ(a.truncated_frames, b.truncated_frames);
  EXPECT_EQ(a.nan_joint_frames, b.nan_joint_frames);
  EXPECT_EQ(a.nan_body_frames, b.nan_body_frames);
  EXPECT_EQ(a.invalid_gaze_frames, b.invalid_gaze_frames);
  // The quirks are there to be handled: 300 frames kept of 302, 6 NaN joint rows, 17 NaN body
  // rows (one of them past the 300 frames), 40 low-confidence samples.
  EXPECT_EQ(b.truncated_frames, 2);
  EXPECT_EQ(b.nan_joint_frames, 6);
  EXPECT_EQ(b.nan_body_frames, 17);
  EXPECT_EQ(b.invalid_gaze_frames, 40);
  EXPECT_EQ(h.segments.size(), whole.segments.size());
  EXPECT_EQ(h.attributes, whole.attributes);
  EXPECT_TRUE(h.offsets == whole.offsets);
}

TEST(RecordingReaderTest, StreamedFramesEqualTheWholeRecordingsForEveryWindow) {
  const std::string prefix = WriteQuirkyRecording(Fresh("frames"));
  const auto whole = OpenRecording(prefix);
  for (int window : {1, 7, 64, 299, 300, 4096}) {
    SCOPED_TRACE("window " + std::to_string(window));
    const StreamedRecordingSource streamed(prefix, {}, window);
    ASSERT_EQ(streamed.num_frames(), whole->num_frames());
    EXPECT_EQ(streamed.goals().names, whole->goals().names);
    EXPECT_EQ(streamed.has_gaze(), whole->has_gaze());
    predictor::Frame a = predictor::MakeFrame(whole->goals());
    predictor::Frame b = predictor::MakeFrame(whole->goals());
    // In order, then backwards and jumping (windows read again).
    for (int f = 0; f < whole->num_frames(); ++f) {
      whole->ReadFrame(f, &a);
      streamed.ReadFrame(f, &b);
      ExpectSameFrame(a, b, f);
    }
    for (int f : {299, 0, 151, 72, 150, 1, 298}) {
      whole->ReadFrame(f, &a);
      streamed.ReadFrame(f, &b);
      ExpectSameFrame(a, b, f);
    }
  }
}

TEST(RecordingReaderTest, ErrorsAreReadRecordingsAndFramesOutsideThrow) {
  const fs::path dir = Fresh("errors");
  const std::string prefix = WriteQuirkyRecording(dir);
  const StreamedRecordingSource streamed(prefix, {}, 16);
  predictor::Frame frame = predictor::MakeFrame(streamed.goals());
  EXPECT_THAT([&] { streamed.ReadFrame(300, &frame); },
              ThrowsMessage<std::out_of_range>(HasSubstr("frame 300 outside [0, 300) of p2_1")));
  EXPECT_THAT([&] { StreamedRecordingSource(prefix, {}, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("window_frames = 0")));
  // A joint stream without a finite row: the message of ReadRecording.
  Recording rec = test::StandingLookingAtCup(20, "p4_1");
  rec.joints.setConstant(std::numeric_limits<double>::infinity());
  rec.segments = {{0, 19, "null"}};
  const std::string bad = test::WriteInto(dir, rec);
  EXPECT_THAT([&] { RecordingReader{bad}; },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("p4_1_human_data.hdf5, dataset data: every row holds NaN")));
  EXPECT_THAT([&] { ReadRecording(bad); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("p4_1_human_data.hdf5, dataset data: every row holds NaN")));
}

void ExpectSameEvaluation(const predictor::EvaluationResult& a,
                          const predictor::EvaluationResult& b) {
  ASSERT_EQ(a.predictors.size(), b.predictors.size());
  for (size_t p = 0; p < a.predictors.size(); ++p) {
    EXPECT_TRUE(a.predictors[p].objects.Accuracy() == b.predictors[p].objects.Accuracy())
        << a.predictors[p].name;
    EXPECT_TRUE(a.predictors[p].macro.Accuracy() == b.predictors[p].macro.Accuracy())
        << a.predictors[p].name;
  }
  EXPECT_TRUE(a.segments_per_offset == b.segments_per_offset);
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.skipped_frames, b.skipped_frames);
  EXPECT_EQ(a.invalid_gaze_frames, b.invalid_gaze_frames);
  EXPECT_TRUE(a.correlation == b.correlation);
}

// Evaluate over the files opened one window at a time gives the evaluation of the recordings read
// whole, bit for bit, while the windows hold at most threads x window frames.
TEST(RecordingReaderTest, EvaluationStreamsWindowsAndEqualsTheWholeReadOne) {
  const fs::path dir = Fresh("evaluate");
  GenerateOptions g;
  g.out_dir = dir.string();
  g.participants = {6, 7};
  g.mogaze_sessions = false;
  g.actions_per_recording = 3;
  g.seed = 5;
  g.threads = 2;
  Generate(g);

  const auto sources = OpenParticipants(dir.string(), {6, 7});
  std::vector<const predictor::FrameSource*> pointers;
  int most_frames = 0;
  for (const auto& s : sources) {
    pointers.push_back(s.get());
    most_frames = std::max(most_frames, s->num_frames());
  }
  const predictor::EvaluationResult whole = predictor::Evaluate(pointers, {});
  ASSERT_GT(whole.segments, 0);

  constexpr int kWindow = 128;
  ASSERT_GT(most_frames, 8 * kWindow);  // the bound below is far under a recording
  for (int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    ASSERT_EQ(StreamedFramesInMemory(), 0);
    ResetPeakStreamedFrames();
    const RecordingFiles files(dir.string(), {6, 7}, {}, kWindow);
    predictor::EvaluationOptions options;
    options.threads = threads;
    const predictor::EvaluationResult streamed = predictor::Evaluate(files, {}, options);
    ExpectSameEvaluation(whole, streamed);
    EXPECT_GT(PeakStreamedFramesInMemory(), 0);
    EXPECT_LE(PeakStreamedFramesInMemory(), threads * kWindow);
    EXPECT_EQ(StreamedFramesInMemory(), 0);  // every window released with its source
  }
}

}  // namespace
}  // namespace intentsim::sim
