// The rules of docs/reliability.md ("Rules") as a user meets them on the command line: outputs
// that are devices, FIFOs, links or the command's own inputs are refused even with --force,
// temporaries of killed runs are removed by the next run, and `generate` refuses (or with --force
// replaces) a folder of other parameters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <utility>
#include <vector>

#include "common/run_intentsim.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path RulesRoot() {
  return fs::path(INTENTSIM_TEST_TMPDIR) / "rules_test" / std::to_string(::getpid());
}

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// A pid that ran and has ended (a killed run's).
pid_t EndedPid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  int status = 0;
  waitpid(pid, &status, 0);
  return pid;
}

// A generated data set (participant 1, one session of 2 actions) and a model trained on it.
class RulesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(RulesRoot());
    data_ = new std::string((RulesRoot() / "data").string());
    model_ = new std::string((RulesRoot() / "model.h5").string());
    const auto g = RunIntentsim("generate --out " + *data_ +
                                " --participants 1 --one-session --actions 2 --threads 1");
    ASSERT_EQ(g.exit_code, 0) << g.err;
    const auto t =
        RunIntentsim("train --data " + *data_ + " --participants 1 --epochs 1 --out " + *model_);
    ASSERT_EQ(t.exit_code, 0) << t.err;
  }
  static void TearDownTestSuite() {
    delete data_;
    delete model_;
    fs::remove_all(RulesRoot());
  }
  static fs::path Dir(const std::string& name) {
    const fs::path dir = RulesRoot() / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }
  std::string Predict(const std::string& json) const {
    return "predict --model " + *model_ + " --data " + *data_ + " --recording p1_1 --json " + json;
  }
  static std::string* data_;
  static std::string* model_;
};
std::string* RulesTest::data_ = nullptr;
std::string* RulesTest::model_ = nullptr;

TEST_F(RulesTest, DevicesFifosLinksAndFoldersAreNeverReplacedEvenWithForce) {
  // /dev/full was replaced by a PNG (exit 0).
  const auto full =
      RunIntentsim("render --data " + *data_ + " --recording p1_1 --frame 10 --size 64x48 --out " +
                   "/dev/full --force");
  EXPECT_EQ(full.exit_code, 1) << full.err;
  EXPECT_THAT(full.err, HasSubstr("intentsim render: --out /dev/full: is a character device; only "
                                  "regular files are written or replaced, even with --force"));
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));

  const auto out = RunIntentsim(Predict("/dev/stdout --force"));
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_THAT(out.err, HasSubstr("--json /dev/stdout: is a"));

  const fs::path dir = Dir("irregular");
  const fs::path fifo = dir / "p.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto r = RunIntentsim(Predict(fifo.string() + " --force"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr(fifo.string() + ": is a FIFO (named pipe)"));
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));

  // A link: the rename would replace the link, not its target.
  std::ofstream(dir / "target.json") << "keep";
  fs::create_symlink(dir / "target.json", dir / "link.json");
  r = RunIntentsim(Predict((dir / "link.json").string() + " --force"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("link.json: is a symbolic link"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(test::ReadFileBytes(dir / "target.json"), "keep");
  EXPECT_EQ(Names(dir), (std::set<std::string>{"p.fifo", "target.json", "link.json"}));
}

TEST_F(RulesTest, AnOutputThatIsOneOfTheCommandsInputsIsRefusedEvenWithForce) {
  const std::string model_bytes = test::ReadFileBytes(*model_);
  auto r = RunIntentsim(Predict(*model_ + " --force"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--json " + *model_ + ": is an input of this command"));
  EXPECT_EQ(test::ReadFileBytes(*model_), model_bytes);

  const std::string human = *data_ + "/p1_1_human_data.hdf5";
  const std::string human_bytes = test::ReadFileBytes(human);
  r = RunIntentsim("render --data " + *data_ + " --recording p1_1 --frame 10 --size 64x48 --out " +
                   human + " --force");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--out " + human + ": is an input of this command"));
  EXPECT_EQ(test::ReadFileBytes(human), human_bytes);

  // A hard link to an input is the input.
  const fs::path dir = Dir("input_link");
  fs::create_hard_link(*data_ + "/p1_1_segmentations.hdf5", dir / "seg.json");
  r = RunIntentsim(Predict((dir / "seg.json").string() + " --force"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              HasSubstr("is an input of this command (" + *data_ + "/p1_1_segmentations.hdf5)"));
}

TEST_F(RulesTest, TheNextRunRemovesTheTemporariesAKilledRunOfItsOutputLeft) {
  const fs::path dir = Dir("stale");
  const std::string dead = std::to_string(EndedPid());
  // What a train killed at its renames leaves (the model's own temporary inside the command's).
  for (const std::string& name : {"m.h5.tmp-" + dead + ".tmp", "m.h5.tmp-" + dead,
                                  "m.h5.tmp-" + dead + ".tmp-" + dead, "other.h5.tmp-" + dead}) {
    std::ofstream(dir / name) << "partial";
  }
  const auto r = RunIntentsim("train --data " + *data_ + " --participants 1 --epochs 1 --out " +
                              (dir / "m.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Only those of its own output: another command's temporary stays.
  EXPECT_EQ(Names(dir), (std::set<std::string>{"m.h5", "other.h5.tmp-" + dead}));
}

TEST_F(RulesTest, GenerateRefusesAFolderOfOtherParametersUnlessForce) {
  const fs::path mix = Dir("mix");
  const std::string base =
      "generate --out " + mix.string() + " --participants 1 --one-session --threads 1 --actions 2";
  ASSERT_EQ(RunIntentsim(base + " --seed 1").exit_code, 0);
  const std::string human = (mix / "p1_1_human_data.hdf5").string();
  const std::string seed1 = test::ReadFileBytes(human);
  EXPECT_EQ(sim::ReadRecordingAttributes((mix / "p1_1").string()).at("seed"), "1");

  // Kept the seed-1 recordings, said "already complete", exit 0.
  auto r = RunIntentsim(base + " --seed 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("intentsim generate: --out " + mix.string() +
                               ": holds data of other parameters"));
  EXPECT_THAT(r.err, HasSubstr("seed 1 (this run: 2)"));
  EXPECT_THAT(r.err, HasSubstr("hint: choose another folder, or add --force"));
  EXPECT_EQ(test::ReadFileBytes(human), seed1);
  r = RunIntentsim("generate --out " + mix.string() +
                   " --participants 1 --one-session --threads 1 --actions 3 --seed 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("actions_per_recording 2 (this run: 3)"));
  r = RunIntentsim(base + " --seed 1 --scene " + std::string(INTENTSIM_SOURCE_DIR) +
                   "/scenes/two_tables.json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("scene_hash_fnv1a64"));

  // The same parameters: kept.
  r = RunIntentsim(base + " --seed 1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("(1 already complete)"));

  // --force replaces them.
  r = RunIntentsim(base + " --seed 2 --force");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("generated 1 recordings (0 already complete)"));
  EXPECT_EQ(sim::ReadRecordingAttributes((mix / "p1_1").string()).at("seed"), "2");
  EXPECT_NE(test::ReadFileBytes(human), seed1);
  EXPECT_THAT(test::ReadFileBytes(mix / "manifest.json"), HasSubstr("\"seed\": 2"));
}

TEST_F(RulesTest, GenerateRewritesARecordingWhoseGazeFileWasDeleted) {
  const fs::path dir = Dir("deleted_gaze");
  const std::string args =
      "generate --out " + dir.string() + " --participants 1 --one-session --threads 1 --actions 2";
  ASSERT_EQ(RunIntentsim(args).exit_code, 0);
  const fs::path gaze = dir / "p1_1_gaze_data.hdf5";
  const std::string bytes = test::ReadFileBytes(gaze);
  fs::remove(gaze);
  // evaluate skipped it as a participant without gaze.
  auto r = RunIntentsim("evaluate --data " + dir.string() + " --participants 1 --json " +
                        (dir / "e.json").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr(gaze.string() + ": file not found"));
  r = RunIntentsim(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("generated 1 recordings (0 already complete)"));
  EXPECT_EQ(test::ReadFileBytes(gaze), bytes);
}

TEST_F(RulesTest, OnlyRegularFilesAreReadSoAFifoOrDeviceNeverBlocks) {
  const fs::path dir = Dir("fifo_inputs");
  const fs::path fifo = dir / "in.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Each blocked forever (or read /dev/zero until std::bad_alloc); `timeout` ends a regression.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"generate --out " + (dir / "g").string() + " --participants 1 --actions 1 --scene " +
           fifo.string(),
       "--scene " + fifo.string() + ": is a FIFO (named pipe), expected a regular file"},
      {"generate --out " + (dir / "z").string() + " --participants 1 --actions 1 --scene /dev/zero",
       "--scene /dev/zero: is a character device, expected a regular file"},
      {"predict --model " + fifo.string() + " --data " + *data_ + " --recording p1_1 --json " +
           (dir / "p.json").string(),
       "model " + fifo.string() + ": is a FIFO"},
      {"check " + fifo.string(), "episode " + fifo.string() + ": is a FIFO"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = RunIntentsim("--version >/dev/null; timeout 20 " +
                                std::string(INTENTSIM_BINARY) + " " + args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
  }
  // A FIFO as a recording's gaze file, then as its scene.xml.
  const fs::path copy = Dir("fifo_recording");
  for (const auto& e : fs::directory_iterator(*data_))
    fs::copy(e.path(), copy / e.path().filename());
  fs::remove(copy / "p1_1_gaze_data.hdf5");
  ASSERT_EQ(::mkfifo((copy / "p1_1_gaze_data.hdf5").c_str(), 0600), 0);
  auto r = RunIntentsim("--version >/dev/null; timeout 20 " + std::string(INTENTSIM_BINARY) +
                        " inspect " + (copy / "p1_1").string() + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("p1_1_gaze_data.hdf5: is a FIFO"));
  fs::remove(copy / "scene.xml");
  fs::remove(copy / "p1_1_gaze_data.hdf5");
  fs::copy(*data_ + "/p1_1_gaze_data.hdf5", copy / "p1_1_gaze_data.hdf5");
  ASSERT_EQ(::mkfifo((copy / "scene.xml").c_str(), 0600), 0);
  r = RunIntentsim("--version >/dev/null; timeout 20 " + std::string(INTENTSIM_BINARY) +
                   " inspect " + (copy / "p1_1").string() + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("scene.xml " + (copy / "scene.xml").string() + ": is a FIFO"));
}

// A full disk (a file size limit) while writing a PNG: the message named the temporary
// (`x.png.tmp-PID`) and "check that the folder exists" instead of the target and the cause.
// Joint values of 1e300 (a root 1e300 m out) are finite, but every distance to such a frame
// overflows: evaluate stopped with "SingleCuePredictor 'head_euc': feature of goal 0 is not
// finite; hint: compute features with FeatureExtractor", an internal class and a hint for
// programmers. The frames are skipped like NaN ones and evaluate completes.
TEST_F(RulesTest, JointValuesSoLargeThatDistancesOverflowAreSkippedNotAnInternalError) {
  const fs::path dir = Dir("far");
  sim::Recording rec = sim::ReadRecording(*data_ + "/p1_1");
  rec.joints(10, 0) = 1e300;
  rec.joints(11, 5) = -1e300;
  sim::WriteRecording((dir / "p1_1").string(), rec);
  const auto r = RunIntentsim("evaluate --data " + dir.string() + " --participants 1 --models " +
                              *model_ + " --json " + (dir / "e.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("SingleCuePredictor")));
  EXPECT_THAT(r.err, Not(HasSubstr("FeatureExtractor")));
  EXPECT_TRUE(fs::exists(dir / "e.json"));
}

// A file that is not HDF5 is named, and nothing else is printed: HDF5's error handler, walking
// its stack while the library closed at exit, left "HDF5: infinite loop closing library" and a
// line of internal codes after the message.
TEST_F(RulesTest, ANonHdf5RecordingIsNamedAndHdf5ClosesQuietly) {
  const fs::path dir = Dir("not_hdf5");
  std::ofstream(dir / "p1_1_human_data.hdf5") << "garbage";
  const auto r = RunIntentsim("evaluate --data " + dir.string() + " --participants 1 --json " +
                              (dir / "e.json").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("p1_1_human_data.hdf5: not a readable HDF5 file"));
  EXPECT_THAT(r.err, Not(HasSubstr("infinite loop")));
}

TEST_F(RulesTest, AFullDiskPngErrorNamesTheTargetAndTheCause) {
  const fs::path out = Dir("full_png") / "x.png";
  const auto r = RunIntentsim("--version >/dev/null; ulimit -f 1; trap '' XFSZ; " +
                              std::string(INTENTSIM_BINARY) + " render --data " + *data_ +
                              " --recording p1_1 --frame 10 --size 320x240 --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("intentsim render: cannot write " + out.string() +
                               ": write failed: File too large (disk full or over the file size "
                               "limit?) (nothing written)"));
  EXPECT_THAT(r.err, Not(HasSubstr(".tmp-")));
  EXPECT_FALSE(fs::exists(out));
}

TEST(ArgumentRulesTest, SeedsAndParticipantsOutOfRangeAreRefusedNotWrapped) {
  const fs::path out = RulesRoot() / "never_written";
  for (const char* seed : {"-1", "18446744073709551616", "1e3", ""}) {
    const auto r = RunIntentsim("generate --out " + out.string() + " --seed '" + seed + "'");
    EXPECT_EQ(r.exit_code, 2) << seed << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("must be a whole number from 0 to 18446744073709551615")) << seed;
  }
  // Looped until std::bad_alloc; `stoi` for one beyond int.
  for (const char* range : {"2147483646-2147483647", "2147483648", "1-10000"}) {
    const auto r =
        RunIntentsim("--version >/dev/null; timeout 20 " + std::string(INTENTSIM_BINARY) +
                     " generate --out " + out.string() + " --participants " + range);
    EXPECT_EQ(r.exit_code, 1) << range << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("is beyond the limit of 9999")) << range;
    EXPECT_THAT(r.err, Not(HasSubstr("stoi")));
  }
  EXPECT_FALSE(fs::exists(out));
}

// Each limit of docs/reliability.md ("Limits") is refused with its field and value before any
// allocation or loop: these ran for minutes, grew without bound or ended in std::bad_alloc/stoi.
TEST(ArgumentRulesTest, LimitsAreCheckedBeforeAnyAllocationOrLoop) {
  const fs::path dir = RulesRoot() / "limits";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bounded = "--version >/dev/null; timeout 20 " + std::string(INTENTSIM_BINARY);
  auto r = RunIntentsim("generate --out " + (dir / "g").string() + " --actions 1001");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--actions: must be a whole number from 0 to 1000 (actions per "
                               "recording), got '1001'"));
  r = RunIntentsim("train --data " + (dir / "none").string() + " --participants 1 --out " +
                   (dir / "m.h5").string() + " --hidden 1000000");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--hidden: must be a whole number from 0 to 2048 (hidden units), "
                               "got '1000000'"));
  r = RunIntentsim("render --data " + (dir / "none").string() +
                   " --recording p1_1 --frame 0 --size 100000x100000 --out " +
                   (dir / "x.png").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--size '100000x100000': the width 100000 is outside 1 to 8192 "
                               "pixels"));
  r = RunIntentsim("render --data " + (dir / "none").string() +
                   " --recording p1_1 --frame 0 --size 640x0 --out " + (dir / "x.png").string());
  EXPECT_THAT(r.err, HasSubstr("the height 0 is outside 1 to 8192"));
  r = RunIntentsim("inspect " + (dir / "p99999999999_1").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("recording name 'p99999999999_1': participant 99999999999 is "
                               "beyond the limit of 9999"));
  EXPECT_THAT(r.err, Not(HasSubstr("stoi")));
  // Episode times: 1e7 s of idling grew `check` by 250 MB/s; 1e300 was blamed on gaze_lead_sec.
  const std::vector<std::pair<std::string, std::string>> episodes = {
      {R"("idle_sec": 1e7)", "actions[0].idle_sec: 1e+07 s is outside 0 to 600 s"},
      {R"("idle_sec": 1e300)", "actions[0].idle_sec: 1e+300 s is outside 0 to 600 s"},
      {R"("idle_sec": -1)", "actions[0].idle_sec: -1 s is outside 0 to 600 s"},
      {R"("gaze_lead_sec": 11)", "actions[0].gaze_lead_sec: 11 s is outside 0 to 10 s"},
  };
  for (const auto& [field, message] : episodes) {
    const fs::path episode = dir / "episode.json";
    std::ofstream(episode, std::ios::trunc)
        << R"({"name": "limits", "seed": 11, "actions": [{"object": "cup_red", )"
        << R"("placement": "table_cup1", )" << field
        << R"(}], "expect": [{"predictor": "gaze", "predicts": "cup_red", "at_sec": -0.2}]})";
    r = RunIntentsim(bounded + " check " + episode.string());
    EXPECT_EQ(r.exit_code, 1) << field << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << field;
    if (field.find("idle") != std::string::npos) {
      EXPECT_THAT(r.err, Not(HasSubstr("gaze_lead_sec"))) << field;
    }
  }
}

// Counts below their minimum are named with the rule, not CLI11's "Value 0 not in range 0.000000
// to 1797693134862315708145274237317043567980…" (the double range of PositiveNumber).
TEST(ArgumentRulesTest, CountsBelowTheirMinimumSayTheRule) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"evaluate --data . --threads 0", "--threads: must be a whole number of at least 1, got '0'"},
      {"train --data . --out m.h5 --threads 0",
       "--threads: must be a whole number of at least 1, got '0'"},
      {"render --data . --recording p1_1 --segment -1 --video v.mp4",
       "--segment: must be a whole number of at least 0, got '-1'"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = RunIntentsim(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_THAT(r.err, Not(HasSubstr("not in range"))) << args;
  }
}

TEST(ArgumentRulesTest, AnUnknownSubcommandIsNamedWithAHint) {
  for (const char* word : {"frobnicate", "inspekt"}) {
    const auto r = RunIntentsim(std::string(word) + " --data x");
    EXPECT_EQ(r.exit_code, 2) << word;
    EXPECT_THAT(r.err, HasSubstr(std::string("intentsim: unknown subcommand '") + word +
                                 "'; hint: intentsim --help"));
    EXPECT_THAT(r.err, Not(HasSubstr("A subcommand is required")));
  }
  EXPECT_EQ(RunIntentsim("--version").exit_code, 0);
}

}  // namespace
}  // namespace intentsim::apps
