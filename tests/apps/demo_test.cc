// `intentsim demo` end to end on a small data set: the table, the results, plots and snapshots.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/run_intentsim.h"
#include "intentsim/predictor/model.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;

TEST(DemoCommandTest, RunsThePipelineAndSaysWhereEverythingIs) {
  const fs::path out = fs::path(INTENTSIM_TEST_TMPDIR) / "demo_test";
  fs::remove_all(out);
  const auto r = RunIntentsim("demo --out " + out.string() + " --actions 4 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The paper-style table has every baseline and every variant.
  for (const char* name : {"gaze", "cum_gaze", "rhand_euc", "head_ori", "lstm", "lstm-select",
                           "lstm-buff", "enhanced", "lstm-nogaze"}) {
    EXPECT_THAT(r.out, HasSubstr(std::string("\n") + name + " ")) << name;
  }
  EXPECT_THAT(r.out, HasSubstr("plots:"));
  EXPECT_THAT(r.err, HasSubstr("[4/5] rendering snapshots"));
  // 11 recordings in the MoGaze layout, p3 without gaze.
  EXPECT_TRUE(fs::exists(out / "data" / "p6_2_human_data.hdf5"));
  EXPECT_TRUE(fs::exists(out / "data" / "p3_1_human_data.hdf5"));
  EXPECT_FALSE(fs::exists(out / "data" / "p3_1_gaze_data.hdf5"));
  for (const char* m : {"lstm", "lstm-select", "lstm-buff", "enhanced", "lstm-nogaze"}) {
    EXPECT_TRUE(fs::exists(out / "models" / (std::string(m) + ".h5"))) << m;
  }
  std::ifstream in(out / "results.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["objects"]["lstm-buff"]["accuracy"].size(), 360u);
  EXPECT_GT(j["segments"]["total"].get<int>(), 0);
  for (const char* p : {"objects.png", "objects.csv", "macro.png", "baselines.png", "nogaze.png",
                        "feature_correlation.png"}) {
    EXPECT_TRUE(fs::exists(out / "plots" / p)) << p;
  }
  EXPECT_TRUE(fs::exists(out / "snapshots" / "contact_sheet.png"));
  // A clip beside each snapshot kind, readable by ffprobe: the last 3 s (or the whole approach)
  // at 30 fps.
  EXPECT_THAT(r.out, HasSubstr("clips:"));
  int clips = 0;
  for (const char* kind : {"early", "late", "miss"}) {
    if (!fs::exists(out / "snapshots" / (std::string(kind) + "_overview.png"))) continue;
    const fs::path clip = out / "clips" / (std::string(kind) + ".mp4");
    ASSERT_TRUE(fs::exists(clip)) << kind;
    const auto probe = test::RunCommand(
        "ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames "
        "-of default=nw=1:nk=1 " +
        clip.string());
    ASSERT_EQ(probe.exit_code, 0) << probe.err;
    EXPECT_GE(std::stoi(probe.out), 10) << kind;
    EXPECT_LE(std::stoi(probe.out), 91) << kind;
    ++clips;
  }
  EXPECT_GT(clips, 0);
}

// `--ray-distance` reaches the model file (train) and the results (evaluate, predict).
TEST(TrainCommandTest, RayDistanceIsStoredInTheModelAndReported) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "ray_distance_test";
  fs::remove_all(dir);
  ASSERT_EQ(RunIntentsim("generate --out " + (dir / "data").string() +
                         " --participants 1,6 --actions 3 --threads 2")
                .exit_code,
            0);
  const std::string model = (dir / "m.h5").string();
  const auto trained =
      RunIntentsim("train --data " + (dir / "data").string() +
                   " --participants 1 --epochs 1 --ray-distance half-line --out " + model);
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  EXPECT_EQ(predictor::LoadModel(model).ray_distance, predictor::RayDistance::kHalfLine);
  const std::string results = (dir / "r.json").string();
  const auto evaluated = RunIntentsim("evaluate --data " + (dir / "data").string() +
                                      " --participants 6 --models " + model + " --json " + results);
  ASSERT_EQ(evaluated.exit_code, 0) << evaluated.err;
  std::ifstream in(results);
  EXPECT_EQ(nlohmann::json::parse(in)["ray_distance"], "line");  // the baselines' default
  const std::string predicted = (dir / "p.json").string();
  ASSERT_EQ(RunIntentsim("predict --data " + (dir / "data").string() +
                         " --recording p6_1 --model " + model + " --json " + predicted)
                .exit_code,
            0);
  std::ifstream pin(predicted);
  EXPECT_EQ(nlohmann::json::parse(pin)["model"]["ray_distance"], "half-line");
  const auto bad = RunIntentsim("train --data " + (dir / "data").string() +
                                " --ray-distance ray --out " + (dir / "bad.h5").string());
  EXPECT_EQ(bad.exit_code, 2);  // kExitUsage
  EXPECT_THAT(bad.err, HasSubstr("--ray-distance"));
}

// Counts below their least value are refused with the option, the least value and what was given.
TEST(GenerateCommandTest, RejectsCountsBelowTheirLeastValue) {
  for (const char* args : {"generate --out /tmp/intentsim-never --threads 0",
                           "generate --out /tmp/intentsim-never --threads 2x"}) {
    const auto r = RunIntentsim(args);
    EXPECT_EQ(r.exit_code, 2) << args;  // kExitUsage
    EXPECT_THAT(r.err, HasSubstr(": must be a whole number of at least ")) << args;
  }
  // --actions has an upper limit too (docs/reliability.md, "Limits").
  const auto actions = RunIntentsim("generate --out /tmp/intentsim-never --actions -1");
  EXPECT_EQ(actions.exit_code, 2);
  EXPECT_THAT(actions.err, HasSubstr("--actions: must be a whole number from 0 to 1000 (actions "
                                     "per recording), got '-1'"));
  const auto r = RunIntentsim("render --every 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--every: must be a whole number of at least 1, got '0'"));
}

// Participant lists and shards are read whole: "9x" is not participant 9.
TEST(GenerateCommandTest, RejectsMalformedParticipantsAndShards) {
  for (const char* bad : {"9x", "1-", "0", "3-1", ""}) {
    const auto r = RunIntentsim(
        std::string("generate --out /tmp/intentsim-never --participants '") + bad + "'");
    EXPECT_EQ(r.exit_code, 1) << bad;  // kExitUserError
    EXPECT_THAT(r.err, HasSubstr("--participants")) << bad;
  }
  for (const char* bad : {"2x/8", "1/", "/2", "1-2"}) {
    const auto r = RunIntentsim(std::string("generate --out /tmp/intentsim-never --shard ") + bad);
    EXPECT_EQ(r.exit_code, 1) << bad;  // kExitUserError
    EXPECT_THAT(r.err, HasSubstr("is not K/N")) << bad;
  }
  EXPECT_FALSE(fs::exists("/tmp/intentsim-never"));
}

TEST(DemoCommandTest, RejectsBadOptions) {
  const auto r = RunIntentsim("demo --actions 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--actions"));
}

// `demo --force` into a folder whose data/p1_1 another run wrote (seed 7, 2 actions): the old
// demo kept that recording as "already complete" and trained on it.
TEST(DemoCommandTest, ForceReplacesAForeignRecordingInsteadOfKeepingIt) {
  const fs::path out = fs::path(INTENTSIM_TEST_TMPDIR) / "demo_force_test";
  fs::remove_all(out);
  const std::string data = (out / "data").string();
  ASSERT_EQ(RunIntentsim("generate --out " + data +
                         " --participants 1 --one-session --actions 2 --seed 7 --threads 1")
                .exit_code,
            0);
  ASSERT_EQ(sim::ReadRecordingAttributes(data + "/p1_1").at("seed"), "7");
  const auto r = RunIntentsim("demo --out " + out.string() + " --actions 3 --threads 2 --force");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto attributes = sim::ReadRecordingAttributes(data + "/p1_1");
  EXPECT_EQ(attributes.at("seed"), "1");
  EXPECT_EQ(attributes.at("actions_per_recording"), "3");
  EXPECT_THAT(r.err, HasSubstr("(0 already there)"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace intentsim::apps
