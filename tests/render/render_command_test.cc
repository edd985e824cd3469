// `intentsim render` as a user runs it, on a recording written here: a person in front of the
// LAIVA shelf looking at the red cup, then taking it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/run_intentsim.h"
#include "intentsim/render/image.h"
#include "intentsim/render/snapshot.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::render {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kRightAngle = 1.57079632679489661923;  // radians
constexpr int kFrames = 240;
constexpr int kGrasp = 180;

test::CommandResult RunRender(const std::string& args) {
  return test::RunIntentsim("render " + args);
}

// The recording: scene bodies at their scene poses, the person 0.9 m in front of the shelf
// facing it, the goggles turned towards the red cup.
fs::path WriteShelfRecording() {
  // One folder per process: CTest runs the tests of this suite in parallel processes.
  const fs::path dir =
      fs::path(INTENTSIM_TEST_TMPDIR) / ("render_command-" + std::to_string(::getpid())) / "data";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const sim::SceneModel& scene = sim::SceneModel::Default();
  const sim::SceneBody& shelf = scene.body(*scene.FindBody("laiva_shelf"));
  const Eigen::Vector3d open_W = shelf.X_WB.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d p_WBase = shelf.X_WB.translation() + 0.9 * open_W +
                                  Eigen::Vector3d(0, 0, 0.95 - shelf.X_WB.translation().z());
  sim::Recording rec;
  rec.name = "p2_1";
  rec.joints = sim::JointTrajectory::Zero(kFrames, sim::kNumJointColumns);
  const double yaw = std::atan2(-open_W.y(), -open_W.x()) + kRightAngle;  // body forward is -y
  for (int i = 0; i < kFrames; ++i) {
    rec.joints.row(i).head<3>() = p_WBase.transpose();
    rec.joints(i, 5) = yaw;
  }
  rec.offsets = sim::HumanModel::MoGaze().default_offsets();
  auto add = [&](const std::string& name, const Eigen::Isometry3d& X_WB) {
    sim::RecordedBody b;
    b.name = name;
    b.kind = sim::InferBodyKind(name);
    const Eigen::Quaterniond q(X_WB.linear());
    b.poses.resize(kFrames, 7);
    for (int i = 0; i < kFrames; ++i) {
      b.poses.row(i) << X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z(),
          q.x(), q.y(), q.z(), q.w();
    }
    rec.bodies.push_back(b);
  };
  for (const sim::SceneBody& body : scene.bodies()) add(body.name, body.X_WB);
  // The goggles on the face (the model's goggles point), upright, their tracker's forward axis
  // (+z; calibration identity) on the cup, so that the visor drawn there faces the cup.
  sim::HumanPose pose;
  sim::ForwardKinematics(sim::HumanModel::MoGaze(), rec.offsets, rec.joints.row(0).transpose(),
                         &pose);
  const Eigen::Vector3d p_WEye = pose.X_WGoggles.translation();
  const Eigen::Vector3d p_WCup =
      scene.body(*scene.FindBody("cup_red")).X_WB.translation() + Eigen::Vector3d(0, 0, 0.04);
  const Eigen::Vector3d forward_W = (p_WCup - p_WEye).normalized();
  const Eigen::Vector3d right_W = forward_W.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d X_WGoggles = Eigen::Isometry3d::Identity();
  X_WGoggles.translation() = p_WEye;
  X_WGoggles.linear() << right_W, forward_W.cross(right_W), forward_W;  // tracker x, y (down), z
  add("goggles", X_WGoggles);
  sim::AssignBodyIds(&rec.bodies);
  rec.gaze.emplace();
  rec.gaze->samples = sim::GazeSamples::Zero(kFrames, 6);
  rec.gaze->samples.col(4).setConstant(1000.0);
  rec.gaze->samples.col(5).setConstant(0.95);
  rec.segments = {{0, kGrasp - 1, "null"}, {kGrasp, kFrames - 1, "cup_red"}};
  sim::WriteRecording((dir / "p2_1").string(), rec);
  return dir;
}

class RenderCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { data_ = new fs::path(WriteShelfRecording()); }
  static void TearDownTestSuite() { delete data_; }
  static std::string Data() { return "--data " + data_->string() + " --recording p2_1"; }
  static fs::path Out(const std::string& name) { return data_->parent_path() / name; }
  static fs::path* data_;
};
fs::path* RenderCommandTest::data_ = nullptr;

TEST_F(RenderCommandTest, EyeViewLooksAlongTheGazeAtItsHit) {
  const fs::path out = Out("eye.png");
  const auto r = RunRender(Data() + " --frame 120 --camera eye --no-labels --size 161x121 --out " +
                           out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("pipe"));  // the GL renderer is reported
  const Image image = ReadPng(out.string());
  ASSERT_EQ(image.width_px, 161);
  ASSERT_EQ(image.height_px, 121);
  // The gaze is seen end-on: its hit point on the cup lies at the image centre.
  const Eigen::Vector3i cyan = (kGazeColour * 255.0).array().round().cast<int>();
  EXPECT_LE((image.Pixel(80, 60) - cyan).cwiseAbs().maxCoeff(), 2) << image.Pixel(80, 60);
}

TEST_F(RenderCommandTest, SequenceAndContactSheet) {
  const fs::path dir = Out("sequence");
  fs::remove_all(dir);
  auto r = RunRender(Data() + " --frame 100 --every 60 --size 96x72 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The approach [0, 180): frames 0, 60, 120.
  for (const char* name : {"p2_1_000000.png", "p2_1_000060.png", "p2_1_000120.png"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "p2_1_000180.png"));
  const fs::path sheet = Out("sheet.png");
  r = RunRender(Data() + " --frame 100 --every 60 --sheet --columns 2 --size 96x72 --out " +
                sheet.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image image = ReadPng(sheet.string());
  EXPECT_EQ(image.width_px, 6 + 2 * (96 + 6));
  EXPECT_EQ(image.height_px, 6 + 2 * (72 + 18 + 6));
}

TEST_F(RenderCommandTest, BadRequestsFailWithClearMessages) {
  const std::string out = " --out " + Out("bad.png").string();
  auto r = RunRender(Data() + " --frame 10 --size 640" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("intentsim render: --size '640' is not WxH"));
  r = RunRender(Data() + " --frame 10 --size 0x480" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--size '0x480': the width 0 is outside 1 to 8192 pixels"));
  r = RunRender(Data() + " --frame 999" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--frame 999 is outside [0, 240)"));
  r = RunRender(Data() + " --frame 10 --camera 1,2:0,0,0" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("is not overview, eye, top or x,y,z:tx,ty,tz"));
  r = RunRender(Data() + " --frame 10 --sheet" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--sheet needs --every K"));
  EXPECT_FALSE(fs::exists(Out("bad.png")));
}

// ffprobe's value of one stream field of `video`'s first video stream ("" when ffprobe fails).
std::string Probe(const fs::path& video, const std::string& field) {
  const auto r = test::RunCommand(
      "ffprobe -v error -select_streams v:0 -count_frames "
      "-show_entries stream=" +
      field + " -of default=nw=1:nk=1 " + video.string());
  std::string value = r.exit_code == 0 ? r.out : "";
  while (!value.empty() && (value.back() == '\n' || value.back() == '\r')) value.pop_back();
  return value;
}

// Frame `index` of `video` decoded by ffmpeg into a PNG.
Image DecodeFrame(const fs::path& video, int index, const fs::path& png) {
  const auto r =
      test::RunCommand("ffmpeg -v error -y -i " + video.string() + " -vf 'select=eq(n\\," +
                       std::to_string(index) + ")' -vframes 1 " + png.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return ReadPng(png.string());
}

// The approach [0, 180) at 30 fps: every 4th frame, 45 frames; the strip chart (a quarter of
// the scene's height, at least 40 px) under a 160x120 scene.
TEST_F(RenderCommandTest, VideoOfASegmentHasItsFramesSizeAndRate) {
  const fs::path out = Out("approach.mp4");
  const auto r = RunRender(Data() + " --segment 0 --size 160x120 --force --video " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote 45 frames"));
  EXPECT_EQ(Probe(out, "nb_read_frames"), "45");
  EXPECT_EQ(Probe(out, "width"), "160");
  EXPECT_EQ(Probe(out, "height"), "160");
  EXPECT_EQ(Probe(out, "r_frame_rate"), "30/1");
  const std::string codec = Probe(out, "codec_name");
  EXPECT_TRUE(codec == "h264" || codec == "mpeg4") << codec;
  // A frame range at 10 fps: frames 180, 192, ..., 228 (5 frames); WebM.
  const fs::path webm = Out("carry.webm");
  const auto w = RunRender(Data() + " --from 180 --to 239 --fps 10 --size 96x72 --force --video " +
                           webm.string());
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(Probe(webm, "nb_read_frames"), "5");
  EXPECT_EQ(Probe(webm, "r_frame_rate"), "10/1");
  const std::string vp = Probe(webm, "codec_name");
  EXPECT_TRUE(vp == "vp9" || vp == "vp8") << vp;
}

// The scene part of a decoded video frame is the snapshot `render --frame` draws of the same
// recording frame, within the codec's loss; the same clip twice gives the same bytes.
TEST_F(RenderCommandTest, VideoFramesAreTheSnapshotsAndTheBytesRepeat) {
  const fs::path out = Out("match.mp4");
  auto r = RunRender(Data() + " --segment 0 --size 160x120 --force --video " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const int index : {0, 30}) {
    const fs::path png = Out("snapshot.png");
    r = RunRender(Data() + " --frame " + std::to_string(4 * index) +
                  " --size 160x120 --force --out " + png.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image snapshot = ReadPng(png.string());
    const Image decoded = DecodeFrame(out, index, Out("decoded.png"));
    ASSERT_EQ(decoded.width_px, 160);
    ASSERT_EQ(decoded.height_px, 160);
    double sum = 0.0;
    for (size_t i = 0; i < snapshot.rgb.size(); ++i) {
      sum += std::abs(static_cast<int>(snapshot.rgb[i]) - static_cast<int>(decoded.rgb[i]));
    }
    EXPECT_LT(sum / static_cast<double>(snapshot.rgb.size()), 4.0) << "video frame " << index;
  }
  const fs::path again = Out("match_again.mp4");
  r = RunRender(Data() + " --segment 0 --size 160x120 --force --video " + again.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::RunCommand("cmp " + out.string() + " " + again.string()).exit_code, 0);
}

TEST_F(RenderCommandTest, BadVideoRequestsFailWithClearMessages) {
  const std::string video = " --video " + Out("bad.mp4").string();
  auto r = RunRender(Data() + " --segment 0 --video " + Out("bad.avi").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("has the extension '.avi'; hint: .mp4 (H.264) or .webm (VP9)"));
  r = RunRender(Data() + " --segment 0 --size 161x121" + video);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("size 161x121 is not even on both sides"));
  r = RunRender(Data() + " --segment 2" + video);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--segment 2 is outside the 2 segments of"));
  r = RunRender(Data() + " --from 10" + video);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--video needs --segment N or both --from F and --to G"));
  r = RunRender(Data() + " --from 100 --to 50" + video);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--from 100 --to 50 is not a range within [0, 239]"));
  r = RunRender(Data() + " --segment 0 --frame 10" + video);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--video takes the clip from --segment or --from/--to"));
  r = RunRender(Data() + " --segment 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("render needs --frame F and --out FILE"));
  EXPECT_FALSE(fs::exists(Out("bad.mp4")));
}

}  // namespace
}  // namespace intentsim::render
