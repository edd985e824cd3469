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

// Several files: each is checked, and each error names its file ("EpisodeSpec::script[0]: ..."
// named none, and the first error stopped the run).
TEST(CheckCommandTest, EveryFileIsCheckedAndEachErrorNamesItsFile) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "check_test";
  fs::create_directories(dir);
  const fs::path broken = dir / "several_broken.json";
  std::ofstream(broken, std::ios::trunc) << "{\"name\": \"x\", \"actions\": [";
  // Parses, but its gaze lead does not fit before the first reach: an error of the simulation.
  const fs::path no_fit = dir / "several_no_fit.json";
  std::ofstream(no_fit, std::ios::trunc)
      << R"({"name": "no_fit", "seed": 11, "actions": [{"object": "cup_red", )"
      << R"("placement": "table_cup1", "gaze_lead_sec": 9.5, "idle_sec": 0}], )"
      << R"("expect": [{"predictor": "gaze", "predicts": "cup_red", "at_sec": -0.2}]})";
  const std::string good = WriteEpisode(
      "several_good", R"({"predictor": "gaze", "predicts": "cup_red", "at_sec": -0.2})");
  const auto r = RunIntentsim("check " + broken.string() + " " + no_fit.string() + " " + good);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(
      r.err, HasSubstr("intentsim check: episode " + broken.string() + ": (file): not valid JSON"));
  EXPECT_THAT(
      r.err, HasSubstr("intentsim check: episode " + no_fit.string() + ": EpisodeSpec::script[0]"));
  EXPECT_THAT(r.out, HasSubstr("pass  gaze predicts cup_red at -0.20 s"));
  EXPECT_THAT(r.out, HasSubstr("1 of 3 episodes passed; 1 passed, 0 failed; 2 episodes could not "
                               "be run (errors above)"));
}

}  // namespace
}  // namespace intentsim::apps
