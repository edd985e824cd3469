// `intentsim inspect` as scripts use it: the JSON shape, the gaze hit, and the errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/run_intentsim.h"
#include "common/test_recordings.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;
using ::testing::Not;

// A standing person facing +X with the gaze straight ahead at a cup 1.5 m away; `edit` may
// change the recording before it is written.
std::string WriteLookingAtCup(const fs::path& dir,
                              const std::function<void(sim::Recording*)>& edit = {}) {
  fs::remove_all(dir);
  sim::Recording rec = test::StandingLookingAtCup(12);
  rec.segments = {{0, 5, "null"}, {6, 11, "cup_red"}};
  if (edit) edit(&rec);
  return test::WriteInto(dir, rec);
}

TEST(InspectCommandTest, FrameJsonHasJointsGazeHitAndObjects) {
  const std::string prefix =
      WriteLookingAtCup(fs::path(INTENTSIM_TEST_TMPDIR) / "inspect_test" / "cup");
  const auto r = RunIntentsim("inspect " + prefix + " --frame 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["recording"], "p2_1");
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["fps"], 120.0);
  ASSERT_EQ(j["segments"].size(), 2u);
  EXPECT_EQ(j["segments"][1]["label"], "cup_red");
  EXPECT_EQ(j["segments"][1]["start"], 6);
  EXPECT_EQ(j["frame"]["index"], 4);
  EXPECT_EQ(j["frame"]["joints"].size(), 21u);
  EXPECT_NEAR(j["frame"]["joints"]["base"][1].get<double>(), 0.8, 1e-12);
  EXPECT_TRUE(j["frame"]["gaze"]["valid"].get<bool>());
  EXPECT_NEAR(j["frame"]["gaze"]["direction"][0].get<double>(), 1.0, 1e-9);
  ASSERT_TRUE(j["frame"]["gaze"]["hit"].is_object()) << j["frame"]["gaze"].dump();
  EXPECT_EQ(j["frame"]["gaze"]["hit"]["body"], "cup_red");
  // The cup (radius 0.041 m in the default scene) is hit on its near side.
  EXPECT_NEAR(j["frame"]["gaze"]["hit"]["point"][0].get<double>(), 1.6 - 0.041, 0.01);
  EXPECT_NEAR(j["frame"]["objects"]["table"][1].get<double>(), 2.2, 1e-12);
}

TEST(InspectCommandTest, ContactsReportHowDeepTheBodyGoesIntoTheFurniture) {
  // Frames 0-5 stand in the free floor between the chairs; frames 6-11 stand in the middle of
  // the table, whose top (0.68-0.71 m) then cuts through the thighs.
  const std::string prefix = WriteLookingAtCup(
      fs::path(INTENTSIM_TEST_TMPDIR) / "inspect_test" / "contacts", [](sim::Recording* rec) {
        for (int i = 6; i < rec->num_frames(); ++i) {
          rec->joints(i, 0) = 0.6;
          rec->joints(i, 1) = 2.2;
        }
      });
  auto r = RunIntentsim("inspect " + prefix + " --contacts --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto c = nlohmann::json::parse(r.out)["contacts"];
  EXPECT_EQ(c["frames_checked"], 12);
  EXPECT_EQ(c["frames_over_2cm"], 6);
  ASSERT_TRUE(c["deepest"].is_object()) << c.dump();
  EXPECT_GE(c["deepest"]["frame"].get<int>(), 6);
  EXPECT_EQ(c["deepest"]["body"], "table");
  EXPECT_GT(c["deepest"]["depth_m"].get<double>(), 0.02);
  ASSERT_FALSE(c["pairs"].empty());
  for (const auto& pair : c["pairs"]) EXPECT_EQ(pair["body"], "table") << pair.dump();
  // Every second frame: 6 checked, 3 of them in the table.
  r = RunIntentsim("inspect " + prefix + " --contacts --contact-step 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  c = nlohmann::json::parse(r.out)["contacts"];
  EXPECT_EQ(c["frames_checked"], 6);
  EXPECT_EQ(c["frames_over_2cm"], 3);
  // The text form names the deepest contact.
  r = RunIntentsim("inspect " + prefix + " --contacts");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("12 frames checked, step 1"));
  EXPECT_THAT(r.out, HasSubstr("in table)"));
  r = RunIntentsim("inspect " + prefix + " --contacts --contact-step 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--contact-step"));
}

TEST(InspectCommandTest, BadInputGivesAClearErrorAndNonZeroExit) {
  auto r = RunIntentsim("inspect /nonexistent/p1_1 --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("intentsim inspect: /nonexistent/p1_1_human_data.hdf5: file not found"));
  const std::string prefix =
      WriteLookingAtCup(fs::path(INTENTSIM_TEST_TMPDIR) / "inspect_test" / "range");
  r = RunIntentsim("inspect " + prefix + " --frame 12 --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--frame 12 is outside [0, 12)"));
  r = RunIntentsim("inspect");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("prefix is required"));
}

TEST(InspectCommandTest, GazeWithoutTheGogglesBodyIsReportedUnusableNotPresent) {
  const std::string prefix = WriteLookingAtCup(
      fs::path(INTENTSIM_TEST_TMPDIR) / "inspect_test" / "no_goggles", [](sim::Recording* rec) {
        std::erase_if(rec->bodies, [](const sim::RecordedBody& b) { return b.name == "goggles"; });
      });
  const auto text = RunIntentsim("inspect " + prefix);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("gaze unusable: no body of kind tracker (the goggles) in "
                                  "scene.xml, so the gaze has no origin or orientation"));
  EXPECT_THAT(text.out, Not(HasSubstr("gaze present")));
  const auto r = RunIntentsim("inspect " + prefix + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["has_gaze"].get<bool>());
  EXPECT_THAT(j["gaze_unusable"].get<std::string>(), HasSubstr("no body of kind tracker"));
}

// A segment label that is not UTF-8 ended `inspect --json` in the JSON library's "invalid UTF-8
// byte"; it is no goal's name, so the reader refuses it naming the file, the field and the bytes.
TEST(InspectCommandTest, ANonUtf8SegmentLabelIsRefusedNamingTheFileAndField) {
  const std::string prefix = WriteLookingAtCup(
      fs::path(INTENTSIM_TEST_TMPDIR) / "inspect_test" / "non_utf8", [](sim::Recording* rec) {
        rec->segments = {{0, 5, "null"}, {6, 11, "cup\xff\xfe"}};
      });
  const auto r = RunIntentsim("inspect " + prefix + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.err, HasSubstr("intentsim inspect: " + prefix +
                               "_segmentations.hdf5, dataset segments: segment [6, 11] label "
                               "'cup\\xFF\\xFE' is no body of scene.xml"));
  EXPECT_THAT(r.err, Not(HasSubstr("UTF-8")));
}

}  // namespace
}  // namespace intentsim::apps
