// The rules of docs/reliability.md ("Rules") that the recording reader and writer and the scene
// parser enforce: strict body ids and keys, body names, int64 segment bounds, complete recordings.
#include <H5Cpp.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include "common/test_recordings.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"
#include "sim/raw_recording_util.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// The recording of test::StandingLookingAtCup with a pick, written into a fresh folder `name`.
std::string WrittenRecording(const std::string& name) {
  Recording rec = test::StandingLookingAtCup(60, "p1_1");
  rec.segments = {{0, 29, "null"}, {30, 59, "cup_red"}};
  return test::WriteInto(FreshDir(name), rec);
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Renames the dataset `from` of group bodies in the object_data of `prefix` to `to`.
void RenameBodyKey(const std::string& prefix, const std::string& from, const std::string& to) {
  H5::H5File f(prefix + "_object_data.hdf5", H5F_ACC_RDWR);
  ASSERT_GE(H5Lmove(f.getId(), ("bodies/" + from).c_str(), f.getId(), ("bodies/" + to).c_str(),
                    H5P_DEFAULT, H5P_DEFAULT),
            0);
}

TEST(RecordingRulesTest, ObjectKeysAreParsedStrictly) {
  const std::string prefix = WrittenRecording("strict_keys");
  const std::string scene = ReadText(fs::path(prefix).parent_path() / "scene.xml");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(scene, m, std::regex(R"re(id="(\d+)" name="cup_red")re")));
  const std::string cup = "body " + m[1].str();
  std::string current = cup;
  for (const std::string& bad :
       {"body 0" + m[1].str(), "body +" + m[1].str(), cup + " extra", "thing " + m[1].str()}) {
    RenameBodyKey(prefix, current, bad);
    current = bad;
    EXPECT_THAT([&] { ReadRecording(prefix); },
                ThrowsMessage<std::runtime_error>(HasSubstr("bodies/" + bad + ": the key must be")))
        << bad;
  }
  RenameBodyKey(prefix, current, cup);
  EXPECT_NO_THROW(ReadRecording(prefix));
}

TEST(RecordingRulesTest, SceneXmlIdsAndNamesAreCheckedAndDuplicatesRejected) {
  const std::string prefix = WrittenRecording("scene_xml_rules");
  const fs::path xml = fs::path(prefix).parent_path() / "scene.xml";
  const std::string good = ReadText(xml);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(good, m, std::regex(R"re(id="(\d+)" name="cup_red")re")));
  const std::string cup_id = m[1].str();
  // 4294967306 = 2^32 + 10 wrapped to 10 before.
  const std::string wide = std::to_string((1LL << 32) + std::stoll(cup_id));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::regex_replace(good, std::regex("id=\"" + cup_id + "\""), "id=\"" + wide + "\""),
       "'" + wide + "' is not a body id"},
      {std::regex_replace(good, std::regex("id=\"" + cup_id + "\""), "id=\"0" + cup_id + "\""),
       "is not a body id"},
      {std::regex_replace(good, std::regex("name=\"table\""), "name=\"cup_red\""),
       "body name 'cup_red' given to ids"},
      {std::regex_replace(good, std::regex("name=\"table\""), "name=\"null\""), "is reserved"},
      {std::regex_replace(good, std::regex("name=\"table\""), "name=\"ta&quot;ble\""),
       "holds the character \""},
  };
  for (const auto& [text, message] : cases) {
    ASSERT_NE(text, good) << message;
    std::ofstream(xml, std::ios::trunc) << text;
    EXPECT_THAT([&] { ReadRecording(prefix); },
                ThrowsMessage<std::runtime_error>(HasSubstr(message)))
        << text;
  }
}

TEST(RecordingRulesTest, WrittenSceneXmlIsEscapedAndBadNamesAreNotWritten) {
  Recording rec = test::StandingLookingAtCup(30, "p1_1");
  rec.segments = {{0, 29, "cup_red"}};
  rec.bodies[1].mesh = "meshes/a\"b&<c>.obj";
  const std::string prefix = test::WriteInto(FreshDir("escaped_xml"), rec);
  EXPECT_EQ(ReadRecording(prefix).bodies[1].mesh, "meshes/a\"b&<c>.obj");
  for (const std::string& bad :
       std::vector<std::string>{"null", std::string("cup\0red", 7), "cup\"red", ""}) {
    Recording named = test::StandingLookingAtCup(30, "p1_1");
    named.segments = {{0, 29, "null"}};
    named.bodies[1].name = bad;
    EXPECT_THAT([&] { test::WriteInto(FreshDir("bad_name_xml"), named); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("body name")))
        << bad;
  }
}

TEST(RecordingRulesTest, SceneGoalNamesMustNotBeReservedOrHoldQuotesOrNul) {
  const std::string mogaze(SceneModel::EmbeddedText("mogaze"));
  const std::string cup = "\"name\": \"cup_red\"";
  ASSERT_NE(mogaze.find(cup), std::string::npos);
  for (const char* name : {"null", "goggles", "cup\\\"red", "cup\\u0000red"}) {
    std::string text = mogaze;
    text.replace(text.find(cup), cup.size(), "\"name\": \"" + std::string(name) + "\"");
    EXPECT_THAT([&] { SceneModel::Parse(text, "room.json"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr(".name")))
        << name;
  }
  // The message says which rule and echoes a long name cut short.
  std::string text = mogaze;
  text.replace(text.find(cup), cup.size(), "\"name\": \"null\"");
  EXPECT_THAT([&] { SceneModel::Parse(text, "room.json"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("is reserved")));
  text = mogaze;
  text.replace(text.find(cup), cup.size(), "\"name\": \"" + std::string(5000, 'x') + "\"");
  try {
    SceneModel::Parse(text, "room.json");
    ADD_FAILURE() << "a 5,000-byte name was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("(5000 bytes)"));
    EXPECT_LT(std::string(e.what()).size(), 1000u);
  }
}

TEST(RecordingRulesTest, SegmentBoundsBeyondIntAreRefusedNotWrapped) {
  const fs::path dir = FreshDir("wide_segments");
  RawRecording raw;
  const long long wrap = 1LL << 32;
  for (RawSegment& s : raw.segments) {
    s.start += wrap;
    s.end += wrap;
  }
  raw.Write(dir, "p1_1");
  EXPECT_THAT([&] { ReadRecording((dir / "p1_1").string()); },
              ThrowsMessage<std::runtime_error>(HasSubstr(
                  "row 0, field start: " + std::to_string(wrap) + " is not a frame index")));
}

TEST(RecordingRulesTest, ARecordingWithADeletedFileIsIncomplete) {
  const std::string prefix = WrittenRecording("deleted_gaze");
  EXPECT_TRUE(MissingRecordingFiles(prefix).empty());
  fs::remove(prefix + "_gaze_data.hdf5");
  EXPECT_EQ(MissingRecordingFiles(prefix), std::vector<std::string>{prefix + "_gaze_data.hdf5"});
  // Not read as a recording without gaze.
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(HasSubstr(
                  prefix + "_gaze_data.hdf5: file not found, but " + prefix + "_human_data.hdf5")));
}

TEST(RecordingRulesTest, StaleTemporariesOfOneOutputAreRemovedOthersKept) {
  const fs::path dir = FreshDir("stale_temporaries");
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  ASSERT_GT(dead, 0);
  int status = 0;
  waitpid(dead, &status, 0);
  const std::string d = std::to_string(dead), live = std::to_string(::getpid());
  for (const std::string& name :
       {"m.h5.tmp-" + d + ".tmp", "m.h5.tmp-" + d, "m.h5.tmp-" + d + ".tmp-" + d,
        "m.h5.tmp-" + live, "other.h5.tmp-" + d, std::string("m.h5")}) {
    std::ofstream(dir / name) << "x";
  }
  EXPECT_EQ(predictor::RemoveStaleTemporaries(dir.string(), "m.h5"), 3);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"m.h5", "m.h5.tmp-" + live, "other.h5.tmp-" + d}));
}

TEST(RecordingRulesTest, AGazeVectorWhoseNormOverflowsIsInvalidNotADirectionOfZero) {
  Recording rec = test::StandingLookingAtCup(20, "p1_1");
  rec.segments = {{0, 19, "null"}};
  // |g|^2 overflows to inf: was valid with direction (0, 0, 0).
  rec.gaze->samples.row(5).segment<3>(2) << 0, 0, 1e300;
  rec.gaze->samples.row(6).segment<3>(2) << 0, 0, 1e150;
  const std::string prefix = test::WriteInto(FreshDir("huge_gaze"), rec);
  const auto source = OpenRecording(prefix);
  EXPECT_EQ(source->recording().report.invalid_gaze_frames, 1);
  predictor::Frame frame = predictor::MakeFrame(source->goals());
  source->ReadFrame(5, &frame);
  EXPECT_FALSE(frame.gaze.valid) << frame.gaze.direction_W.transpose();
  source->ReadFrame(6, &frame);
  ASSERT_TRUE(frame.gaze.valid);
  EXPECT_NEAR(frame.gaze.direction_W.x(), 1.0, 1e-9);
  EXPECT_NEAR(frame.gaze.direction_W.norm(), 1.0, 1e-12);
}

TEST(RecordingRulesTest, SegmentLabelsThatAreNoGoalAreRefusedNotDropped) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"teapot", "label 'teapot' is no body of scene.xml, so its pick would be dropped"},
      {"table", "label 'table' is a body that is not a goal"},
  };
  for (const auto& [label, message] : cases) {
    Recording rec = test::StandingLookingAtCup(60, "p1_1");
    rec.segments = {{0, 29, "null"}, {30, 59, label}};
    const std::string prefix = test::WriteInto(FreshDir("unknown_label"), rec);
    EXPECT_THAT([&] { ReadRecording(prefix); },
                ThrowsMessage<std::runtime_error>(
                    AllOf(HasSubstr(prefix + "_segmentations.hdf5, dataset segments: segment "
                                             "[30, 59]"),
                          HasSubstr(message), HasSubstr("the goals are cup_red"))))
        << label;
  }
}

TEST(RecordingRulesTest, SegmentOverlapsBeyondTwoFramesAreRefusedNotTruncated) {
  Recording rec = test::StandingLookingAtCup(300, "p1_1");
  rec.segments = {{0, 229, "null"}, {30, 299, "cup_red"}};
  const std::string prefix = test::WriteInto(FreshDir("overlap"), rec);
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("segment [0, 229] 'null' overlaps the next one [30, 299] 'cup_red' "
                            "by 200 frames (at most 2 are pulled back)")));
  // One or two frames are the streams' usual off-by-one: pulled back and counted.
  rec.segments = {{0, 31, "null"}, {30, 299, "cup_red"}};
  const std::string slack = test::WriteInto(FreshDir("overlap"), rec);
  const Recording read = ReadRecording(slack);
  EXPECT_EQ(read.report.segment_ends_adjusted, 1);
  ASSERT_EQ(read.segments.size(), 2u);
  EXPECT_EQ(read.segments[0].end, 29);
}

TEST(RecordingRulesTest, DeclaredRowsBeyondTheStoredBytesAreRefusedBeforeAllocation) {
  const std::string prefix = WrittenRecording("declared_rows");
  {
    // A dataset declaring 10^9 rows that stores nothing: the file stays a few kB.
    H5::H5File f(prefix + "_human_data.hdf5", H5F_ACC_RDWR);
    const hsize_t cols = f.openDataSet("data").getSpace().getSimpleExtentNpoints() / 60;
    f.unlink("data");
    const hsize_t dims[2] = {1000000000, cols};
    f.createDataSet("data", H5::PredType::IEEE_F64LE, H5::DataSpace(2, dims));
  }
  EXPECT_THAT([&] { ReadRecording(prefix); },
              ThrowsMessage<std::runtime_error>(AllOf(
                  HasSubstr(prefix + "_human_data.hdf5, dataset data: declares 1000000000 rows"),
                  HasSubstr("but stores 0 bytes; hint: the file is truncated"))));
}

}  // namespace
}  // namespace intentsim::sim
