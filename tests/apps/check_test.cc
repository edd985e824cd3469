// `intentsim check` as a CI job runs it: pass/fail per expectation and the exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/run_intentsim.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;

std::string WriteEpisode(const std::string& name, const std::string& expect) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "check_test";
  fs::create_directories(dir);
  const fs::path path = dir / (name + ".json");
  std::ofstream(path) << R"({"name": ")" << name << R"(", "seed": 11,
    "actions": [{"object": "cup_red", "placement": "table_cup1", "gaze_lead_sec": 1.2, "idle_sec": 1.1}],
    "expect": [)" << expect
                      << "]}";
  return path.string();
}

TEST(CheckCommandTest, ExitCodeFollowsTheExpectations) {
  const std::string good =
      WriteEpisode("good", R"({"predictor": "gaze", "predicts": "cup_red", "at_sec": -0.2})");
  const std::string bad =
      WriteEpisode("bad", R"({"predictor": "gaze", "predicts": "jug", "at_sec": -0.2})");
  auto r = RunIntentsim("check " + good);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("pass  gaze predicts cup_red at -0.20 s"));
  EXPECT_THAT(r.out, HasSubstr("1 passed, 0 failed"));
  r = RunIntentsim("check " + good + " " + bad);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.out, HasSubstr("FAIL  gaze predicts jug at -0.20 s"));
  EXPECT_THAT(r.out, HasSubstr("observed: 0 of 1 frames; first miss at -0.20 s: cup_red"));
  EXPECT_THAT(r.out, HasSubstr("1 of 2 episodes passed"));
}

TEST(CheckCommandTest, BrokenFilesGiveClearErrors) {
  const fs::path path = fs::path(INTENTSIM_TEST_TMPDIR) / "check_test" / "broken.json";
  fs::create_directories(path.parent_path());
  std::ofstream(path) << "{\"name\": \"x\", \"actions\": [";
  auto r = RunIntentsim("check " + path.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("intentsim check: episode " + path.string() + ": (file): not valid JSON"));
  r = RunIntentsim("check /nonexistent.json");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace intentsim::apps
