// `intentsim stats` as a user runs it: the table, the JSON fields, the output rules and the
// errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/run_intentsim.h"
#include "common/test_recordings.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;

// p1_1 and p7_2: standing people looking at a cup for 10 s, p1_1 walking along +X at 0.9 m/s;
// an approach [0, 399], a carry [400, 799] and the last segment.
fs::path WriteFolder(const std::string& name) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "stats_test" / name;
  fs::remove_all(dir);
  for (const std::string recording : {"p1_1", "p7_2"}) {
    sim::Recording rec = test::StandingLookingAtCup(1200, recording);
    rec.segments = {{0, 399, "null"}, {400, 799, "cup_red"}, {800, 1199, "null"}};
    if (recording == "p1_1") {
      for (int i = 0; i < rec.num_frames(); ++i) rec.joints(i, 0) = 0.9 * i / 120.0;
    }
    test::WriteInto(dir, rec);
  }
  return dir;
}

TEST(StatsCommandTest, PrintsTheTableAndWritesTheJson) {
  const fs::path dir = WriteFolder("table");
  const fs::path out = dir / "results" / "stats.json";  // the folder is created
  auto r = RunIntentsim("stats " + dir.string() + " --json " + out.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 recordings of participants 1 (skipped: p7_2)"));
  // 0.9 m/s: 30 mm per 30 Hz sample, 90 mm at 100 ms: above the band (51.2-78.1).
  EXPECT_THAT(r.out, ContainsRegex("\np1_1 +122 +90\\.0 OUT +180\\.0 OUT +270\\.0 OUT "));
  EXPECT_THAT(r.out, ContainsRegex("\n  real p1 +64\\.9 "));
  EXPECT_THAT(r.out, HasSubstr("S2 mean head-gaze angle"));
  EXPECT_THAT(r.out, ContainsRegex("wrist speed max, m/s +0\\.90 ok +0\\.90 ok +< 4"));
  EXPECT_THAT(r.out, HasSubstr("wrote " + out.string()));
  EXPECT_THAT(r.err, HasSubstr("intentsim stats: 1/1 recordings (100%)"));

  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["skipped"], nlohmann::json::array({"p7_2"}));
  ASSERT_EQ(j["recordings"].size(), 1u);
  EXPECT_EQ(j["recordings"][0]["recording"], "p1_1");
  const auto& o = j["overall"];
  EXPECT_EQ(o["selection"]["segments"], 2);
  EXPECT_EQ(o["selection"]["segments_kept"], 2);
  EXPECT_EQ(o["s1"]["windows"], 122);
  EXPECT_NEAR(o["s1"]["error_mm"]["100ms"].get<double>(), 90.0, 1e-6);
  EXPECT_NEAR(o["s1"]["error_mm"]["1000ms"].get<double>(), 900.0, 1e-6);
  EXPECT_NEAR(o["s1"]["mean_mm"].get<double>(), 465.0, 1e-6);
  EXPECT_EQ(o["s1"]["per_horizon_mm"].size(), 30u);
  EXPECT_FALSE(o["s1"]["in_band"].get<bool>());
  // The default gaze direction is humoro's, a hair off the head's forward axis.
  EXPECT_NEAR(o["s2"]["angle_deg"].get<double>(), 0.0, 0.15);
  EXPECT_EQ(o["s2"]["samples"], 182);
  EXPECT_FALSE(o["s2"]["in_band"].get<bool>());
  EXPECT_NEAR(o["wrist"]["speed_max_m_per_sec"].get<double>(), 0.9, 1e-6);
  EXPECT_NEAR(o["walking"]["share"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(o["walking"]["foot_speed_median_m_per_sec"].get<double>(), 0.9, 1e-6);
  EXPECT_EQ(o["head"]["frames_over_limit"], 0);
  EXPECT_TRUE(o["elbow"]["angle_min_deg"].is_number());
  EXPECT_EQ(o["placed_objects"]["releases"], 1);
  EXPECT_EQ(o["gaze_on_target"]["on_target"], 1);
  EXPECT_TRUE(o["contacts"].is_null());
  EXPECT_EQ(j["participants"][0]["participant"], 1);
  EXPECT_EQ(j["real"]["s1"][0]["error_mm"]["100ms"], 64.9);
  EXPECT_EQ(j["real"]["s2"][3]["test_deg"], 22.4);
  EXPECT_EQ(j["params"]["skip_recordings"], nlohmann::json::array({"p3_1", "p7_2"}));

  // The JSON exists now: refused without --force, replaced with it.
  r = RunIntentsim("stats " + dir.string() + " --json " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("intentsim stats: "));
  EXPECT_THAT(r.err, HasSubstr("--force"));
  r = RunIntentsim("stats " + dir.string() + " --json " + out.string() + " --force --skip none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream again(out);
  EXPECT_EQ(nlohmann::json::parse(again)["recordings"].size(), 2u);
}

TEST(StatsCommandTest, ContactsCountFramesInTheFurniture) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "stats_test" / "contacts";
  fs::remove_all(dir);
  sim::Recording rec = test::StandingLookingAtCup(12, "p2_1");
  rec.segments = {{0, 5, "null"}, {6, 11, "cup_red"}};
  for (int i = 6; i < 12; ++i) {  // in the middle of the table
    rec.joints(i, 0) = 0.6;
    rec.joints(i, 1) = 2.2;
  }
  test::WriteInto(dir, rec);
  const fs::path out = dir / "stats.json";
  const auto r =
      RunIntentsim("stats " + dir.string() + " --contacts --contact-step 2 --json " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, ContainsRegex("furniture: frames deeper than 2 cm +3 OUT +3 OUT +0"));
  std::ifstream in(out);
  const auto c = nlohmann::json::parse(in)["overall"]["contacts"];
  EXPECT_EQ(c["frames_checked"], 6);
  EXPECT_EQ(c["frames_over_2cm"], 3);
  EXPECT_EQ(c["deepest"]["body"], "table");
  EXPECT_EQ(c["deepest"]["recording"], "p2_1");
}

TEST(StatsCommandTest, ErrorsSayWhatIsWrong) {
  auto r = RunIntentsim("stats /nonexistent/data");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("intentsim stats: /nonexistent/data: not a folder"));
  const fs::path empty = fs::path(INTENTSIM_TEST_TMPDIR) / "stats_test" / "empty";
  fs::create_directories(empty);
  r = RunIntentsim("stats " + empty.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no recordings"));
  const fs::path dir = WriteFolder("errors");
  r = RunIntentsim("stats " + dir.string() + " --participants 1,4");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("participant 4 has no recording in " + dir.string()));
  r = RunIntentsim("stats " + dir.string() + " --threads 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--threads"));
  r = RunIntentsim("stats");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("data is required"));
  r = RunIntentsim("stats --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--contacts"));
  EXPECT_THAT(r.out, HasSubstr("--participants"));
}

}  // namespace
}  // namespace intentsim::apps
