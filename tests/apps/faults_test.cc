// The commands under faults: outputs that exist (refused without --force), folders that cannot
// take files, a full disk (a file size limit on the child: `ulimit -f` with SIGXFSZ ignored, so
// writes fail with EFBIG as on a full disk; this works for root too, unlike chmod), missing or
// unreadable inputs, and SIGINT during long work. Every rejection exits 1 or 2 with a message
// naming the file, and leaves no partial or temporary file behind.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "common/run_intentsim.h"
#include "intentsim/predictor/model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;
using test::RunIntentsim;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;

// Per process: ctest runs the tests of this file in parallel processes.
fs::path Root() {
  return fs::path(INTENTSIM_TEST_TMPDIR) / "faults_test" / std::to_string(::getpid());
}

// A person walking between a table and a shelf and looking ahead, alternately picking a cup and
// a plate: `frames` frames with a pick segment every 360 frames.
sim::Recording PickingRecording(const std::string& name, int frames) {
  sim::Recording rec;
  rec.name = name;
  rec.joints = sim::JointTrajectory::Zero(frames, sim::kNumJointColumns);
  for (int i = 0; i < frames; ++i) {
    const double t = i / 120.0;
    rec.joints(i, 0) = 0.3 * std::sin(0.5 * t);
    rec.joints(i, 1) = 0.8 + 0.3 * std::cos(0.4 * t);
    rec.joints(i, 2) = 0.9;
    rec.joints(i, 5) = 1.2 + 0.8 * std::sin(0.3 * t);
  }
  rec.offsets = sim::HumanModel::MoGaze().default_offsets();
  auto body = [&](const std::string& body_name, Eigen::Vector3d p) {
    sim::RecordedBody b;
    b.name = body_name;
    b.kind = sim::InferBodyKind(body_name);
    b.poses.resize(frames, 7);
    for (int i = 0; i < frames; ++i) {
      const Eigen::Vector3d q =
          body_name == "goggles" ? Eigen::Vector3d(rec.joints(i, 0), rec.joints(i, 1), 1.6) : p;
      b.poses.row(i) << q.x(), q.y(), q.z(), 0, 0, 0, 1;
    }
    rec.bodies.push_back(b);
  };
  body("goggles", {});
  body("cup_red", {1.6, 0.8, 0.75});
  body("plate_blue", {0.6, 2.2, 0.72});
  body("table", {0.6, 2.2, 0.69});
  body("laiva_shelf", {-1.1, 0.0, 0.8});
  sim::AssignBodyIds(&rec.bodies);
  rec.gaze.emplace();
  rec.gaze->samples = sim::GazeSamples::Zero(frames, 6);
  rec.gaze->samples.col(4).setConstant(1000.0);
  rec.gaze->samples.col(5).setConstant(0.9);
  for (int start = 0, k = 0; start + 359 < frames; start += 360, ++k) {
    rec.segments.push_back({start, start + 299, "null"});
    rec.segments.push_back({start + 300, start + 359, k % 2 ? "plate_blue" : "cup_red"});
  }
  return rec;
}

// A folder with recording p1_1 and `copies` more of it (hard links p1_2, ...); returns it.
fs::path WriteDataSet(const std::string& name, int frames, int copies = 0) {
  const fs::path dir = Root() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  sim::WriteRecording((dir / "p1_1").string(), PickingRecording("p1_1", frames));
  for (int c = 0; c < copies; ++c) {
    for (const char* part : {"human_data", "gaze_data", "object_data", "segmentations"}) {
      fs::create_hard_link(dir / (std::string("p1_1_") + part + ".hdf5"),
                           dir / ("p1_" + std::to_string(c + 2) + "_" + part + ".hdf5"));
    }
  }
  return dir;
}

// A small untrained model file (`variant` lstm-buff unless given; `hidden` units).
fs::path WriteModel(const fs::path& path, int hidden = 8,
                    predictor::Variant variant = predictor::Variant::kLstmBuff) {
  const predictor::VariantSpec spec = predictor::DefaultVariantSpec(variant);
  predictor::LstmModel m;
  m.variant = variant;
  m.feature_names = spec.features;
  m.feature_mean = Eigen::VectorXd::Constant(m.input_size(), 0.5);
  m.weights = predictor::InitLstmWeights(m.input_size(), hidden, 3);
  m.window_samples = spec.window_samples;
  m.sample_step_frames = spec.sample_step_frames;
  predictor::SaveModel(m, path.string());
  return path;
}

// A fresh, empty output folder.
fs::path OutDir(const std::string& name) {
  const fs::path dir = Root() / ("out_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    names.insert(fs::relative(e.path(), dir).string());
  }
  return names;
}

// Runs the command with a file size limit of `blocks` 512-byte blocks and SIGXFSZ ignored, so a
// write past the limit fails with EFBIG the way a write to a full disk fails with ENOSPC. Both
// streams come back through the pipe (a file would be under the limit too), in `err`.
test::CommandResult RunWithFileSizeLimit(int blocks, const std::string& args) {
  const std::string cmd = "ulimit -f " + std::to_string(blocks) + "; trap '' XFSZ; " +
                          INTENTSIM_BINARY + " " + args + " 2>&1";
  test::CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) r.err.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Every rejection: exit 1 or 2 (never a signal), the message names the file.
void ExpectRejected(const test::CommandResult& r, const std::string& names) {
  EXPECT_THAT(r.exit_code, AnyOf(1, 2)) << r.err;
  EXPECT_THAT(r.err, HasSubstr(names));
}

class FaultsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new fs::path(WriteDataSet("small", 2200));
    model_ = new fs::path(WriteModel(data_->parent_path() / "small_model.h5"));
  }
  static void TearDownTestSuite() {
    delete data_;
    delete model_;
    fs::remove_all(Root());
  }
  std::string Data() const { return data_->string(); }
  std::string Model() const { return model_->string(); }
  static fs::path* data_;
  static fs::path* model_;
};
fs::path* FaultsTest::data_ = nullptr;
fs::path* FaultsTest::model_ = nullptr;

// The commands and their output option, writing into `out` (a file name in a fresh folder).
std::vector<std::pair<std::string, std::string>> WritingCommands(const std::string& data,
                                                                 const std::string& model) {
  return {
      {"train", "train --data " + data + " --participants 1 --epochs 1 --out "},
      {"evaluate", "evaluate --data " + data + " --participants 1 --models " + model + " --json "},
      {"predict", "predict --model " + model + " --data " + data + " --recording p1_1 --json "},
      {"render", "render --data " + data + " --recording p1_1 --frame 10 --size 64x48 --out "},
  };
}

TEST_F(FaultsTest, ExistingOutputIsRefusedUnlessForce) {
  for (const auto& [name, command] : WritingCommands(Data(), Model())) {
    const fs::path dir = OutDir("exists_" + name);
    const fs::path out = dir / "result.out";
    std::ofstream(out) << "keep me";
    const auto r = RunIntentsim(command + out.string());
    ExpectRejected(r, "intentsim " + name + ": ");
    EXPECT_THAT(r.err, HasSubstr(out.string() + ": the file already exists; hint: add --force"));
    EXPECT_EQ(test::ReadFileBytes(out), "keep me") << name;
    const auto forced = RunIntentsim(command + out.string() + " --force");
    EXPECT_EQ(forced.exit_code, 0) << name << ": " << forced.err;
    EXPECT_NE(test::ReadFileBytes(out), "keep me") << name;
    EXPECT_EQ(Listing(dir), std::set<std::string>{"result.out"}) << name;
  }
}

TEST_F(FaultsTest, NonEmptyOutputFolderIsRefusedUnlessForce) {
  const fs::path plots = OutDir("plots");
  std::ofstream(plots / "notes.txt") << "mine";
  const std::string json = (OutDir("plots_json") / "e.json").string();
  const std::string args = "evaluate --data " + Data() + " --participants 1 --json " + json +
                           " --plots " + plots.string();
  const auto r = RunIntentsim(args);
  ExpectRejected(r, plots.string() + ": the folder already exists and is not empty");
  EXPECT_THAT(r.err, HasSubstr("--force"));
  EXPECT_FALSE(fs::exists(json));
  const auto forced = RunIntentsim(args + " --force");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  // The plots join the file already there, which stays.
  const auto names = Listing(plots);
  EXPECT_TRUE(names.count("notes.txt"));
  EXPECT_GT(names.size(), 4u);
  EXPECT_EQ(test::ReadFileBytes(plots / "notes.txt"), "mine");
}

TEST_F(FaultsTest, OutputFolderThatCannotTakeFilesIsAClearError) {
  // A path under a regular file: no folder can be created there, root or not.
  const fs::path dir = OutDir("under_file");
  const fs::path file = dir / "plain_file";
  std::ofstream(file) << "x";
  for (const auto& [name, command] : WritingCommands(Data(), Model())) {
    const std::string out = (file / "sub" / "result.out").string();
    const auto r = RunIntentsim(command + out);
    ExpectRejected(r, "--");
    EXPECT_THAT(r.err, HasSubstr(out + ": " + file.string() + " is a file, not a folder")) << name;
  }
  EXPECT_EQ(Listing(dir), std::set<std::string>{"plain_file"});
  // A folder no one can create files in, root included.
  auto proc = RunIntentsim("predict --model " + Model() + " --data " + Data() +
                           " --recording p1_1 --json /proc/intentsim-no-such/p.json");
  ExpectRejected(proc, "cannot create files in folder /proc");
  // A link to a folder that does not exist: refused before the work.
  fs::create_symlink(dir / "gone", dir / "dangling");
  proc = RunIntentsim("predict --model " + Model() + " --data " + Data() +
                      " --recording p1_1 --json " + (dir / "dangling" / "p.json").string());
  ExpectRejected(proc, (dir / "dangling").string() + " is a link to " + (dir / "gone").string());
  fs::remove(dir / "dangling");
  // A folder without write permission (root writes anyway: then the folder is made).
  const fs::path locked = OutDir("locked");
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const bool root = ::geteuid() == 0;
  const auto r = RunIntentsim("predict --model " + Model() + " --data " + Data() +
                              " --recording p1_1 --json " + (locked / "a" / "p.json").string());
  fs::permissions(locked, fs::perms::owner_all);
  if (root) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
  } else {
    ExpectRejected(r, "cannot create files in folder " + locked.string());
    EXPECT_TRUE(fs::is_empty(locked));
  }
}

// `--models` takes a comma list as well as separate words; each model is reported by its name.
TEST_F(FaultsTest, ModelsMayBeSeparatedByCommasOrSpaces) {
  const fs::path dir = OutDir("model_list");
  fs::copy_file(Model(), dir / "second.h5");
  const std::string models[] = {Model() + "," + (dir / "second.h5").string(),
                                Model() + " " + (dir / "second.h5").string()};
  for (const std::string& list : models) {
    const fs::path json = dir / "e.json";
    const auto r = RunIntentsim("evaluate --data " + Data() + " --participants 1 --models " + list +
                                " --json " + json.string() + " --force");
    ASSERT_EQ(r.exit_code, 0) << list << ": " << r.err;
    std::ifstream in(json);
    const auto j = nlohmann::json::parse(in);
    EXPECT_TRUE(j["objects"].contains(fs::path(Model()).stem().string())) << list;
    EXPECT_TRUE(j["objects"].contains("second")) << list;
  }
}

// Progress in a log file is whole lines, a few per run; on a terminal one line is rewritten.
TEST_F(FaultsTest, ProgressIsWholeLinesInALogAndOneLineOnATerminal) {
  const fs::path dir = OutDir("progress");
  const std::string evaluate = "evaluate --data " + Data() + " --participants 1 --json ";
  const auto logged = RunIntentsim(evaluate + (dir / "a.json").string());
  ASSERT_EQ(logged.exit_code, 0) << logged.err;
  EXPECT_EQ(logged.err.find('\r'), std::string::npos) << logged.err;
  int lines = 0;
  for (size_t at = logged.err.find("pick segments"); at != std::string::npos;
       at = logged.err.find("pick segments", at + 1)) {
    ++lines;
  }
  // Evaluate reports per recording (the segment count is known only once each is read); this
  // participant has one.
  EXPECT_GE(lines, 1);
  EXPECT_LE(lines, 11);
  EXPECT_THAT(logged.err, HasSubstr("pick segments (100%)\n"));
  const auto trained = RunIntentsim(
      "train --data " + Data() + " --participants 1 --epochs 2 --out " + (dir / "m.h5").string());
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  EXPECT_EQ(trained.err.find('\r'), std::string::npos);
  EXPECT_THAT(trained.err, HasSubstr("epoch 1/2"));
  EXPECT_THAT(trained.err, HasSubstr("epoch 2/2"));
  // Under a pseudo-terminal (util-linux `script`), the same run rewrites its line in place.
  const std::string tty_log = (dir / "tty.log").string();
  const std::string command =
      std::string(INTENTSIM_BINARY) + " " + evaluate + (dir / "b.json").string() + " >/dev/null";
  ASSERT_EQ(std::system(("script -qec '" + command + "' " + tty_log + " >/dev/null").c_str()), 0);
  const std::string tty = test::ReadFileBytes(tty_log);
  EXPECT_THAT(tty, HasSubstr("\rintentsim evaluate: "));
  EXPECT_THAT(tty, HasSubstr("(100%)"));
}

// Output folders that do not exist are created with their missing parents, as `mkdir -p`
// would, for files (--json, --out of train and render) and folders (--plots, render --every).
TEST_F(FaultsTest, MissingOutputFoldersAreCreatedWithTheirParents) {
  const fs::path dir = OutDir("missing_parents");
  for (const auto& [name, command] : WritingCommands(Data(), Model())) {
    const fs::path out = dir / name / "a" / "b" / "result.out";
    const auto r = RunIntentsim(command + out.string());
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_TRUE(fs::is_regular_file(out)) << name;
    EXPECT_EQ(Listing(out.parent_path()), std::set<std::string>{"result.out"}) << name;
  }
  const fs::path plots = dir / "plots" / "x" / "y";
  auto r = RunIntentsim("evaluate --data " + Data() + " --participants 1 --json " +
                        (dir / "e" / "e.json").string() + " --plots " + plots.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(plots / "objects.png"));
  const fs::path snaps = dir / "snaps" / "deep";
  r = RunIntentsim("render --data " + Data() +
                   " --recording p1_1 --frame 10 --every 100 --size 64x48 --out " + snaps.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::is_empty(snaps));
  // A relative path from a folder without any of it (the README's `demo --out out/demo`).
  const std::string relative =
      "cd " + dir.string() + " && " + INTENTSIM_BINARY + " render --data " + Data() +
      " --recording p1_1 --frame 10 --size 64x48 --out " + "rel/x/snap.png 2>/dev/null";
  EXPECT_EQ(std::system(relative.c_str()), 0);
  EXPECT_TRUE(fs::is_regular_file(dir / "rel" / "x" / "snap.png"));
  // A path that names a file where a folder should be is still refused.
  std::ofstream(dir / "plain") << "x";
  r = RunIntentsim("render --data " + Data() +
                   " --recording p1_1 --frame 10 --every 100 --size 64x48 --out " +
                   (dir / "plain").string());
  ExpectRejected(r, "is a file, expected a folder");
}

TEST_F(FaultsTest, FullDiskLeavesNoPartialOutput) {
  for (const auto& [name, command] : WritingCommands(Data(), Model())) {
    const fs::path dir = OutDir("full_" + name);
    const auto r = RunWithFileSizeLimit(1, command + (dir / "result.out").string());
    ExpectRejected(r, "intentsim " + name + ": cannot write " + (dir / "result.out").string());
    EXPECT_THAT(r.err, HasSubstr("nothing written")) << name;
    EXPECT_TRUE(fs::is_empty(dir)) << name << ": " << *Listing(dir).begin();
  }
  // A folder of snapshots, and the plots of evaluate.
  const fs::path snaps = OutDir("full_snaps") / "snaps";
  auto r = RunWithFileSizeLimit(4, "render --data " + Data() +
                                       " --recording p1_1 --frame 10 --every 100 --size 64x48 "
                                       "--out " +
                                       snaps.string());
  ExpectRejected(r, "cannot write into " + snaps.string());
  EXPECT_TRUE(fs::is_empty(snaps.parent_path()));
  const fs::path plots = OutDir("full_plots") / "plots";
  r = RunWithFileSizeLimit(4, "evaluate --data " + Data() + " --participants 1 --json " +
                                  (plots.parent_path() / "e.json").string() + " --plots " +
                                  plots.string());
  ExpectRejected(r, "cannot write into " + plots.string());
  EXPECT_FALSE(fs::exists(plots));
  for (const auto& f : Listing(plots.parent_path())) EXPECT_THAT(f, Not(HasSubstr("tmp")));
}

TEST_F(FaultsTest, GenerateOnAFullDiskNamesTheOutputFileAndLeavesNoTemporary) {
  // 1 block: the manifest fails; 200 blocks: the first recording file.
  for (const auto& [blocks, file] :
       std::vector<std::pair<int, std::string>>{{1, "manifest.json"}, {200, "p1_1_"}}) {
    const fs::path dir = OutDir("full_generate_" + std::to_string(blocks));
    const auto r = RunWithFileSizeLimit(
        blocks, "generate --out " + dir.string() + " --participants 1 --one-session --actions 2");
    ExpectRejected(r, "intentsim generate: " + (dir / file).string());
    EXPECT_THAT(r.err, HasSubstr("File too large")) << blocks;
    EXPECT_THAT(r.err, Not(HasSubstr(".tmp-"))) << blocks;
    for (const auto& f : Listing(dir)) {
      EXPECT_THAT(f, Not(AnyOf(HasSubstr(".tmp-"), HasSubstr("human_data")))) << blocks;
    }
  }
}

TEST_F(FaultsTest, MissingOrUnreadableInputIsAClearError) {
  const fs::path dir = OutDir("inputs");
  const std::string out = (dir / "p.json").string();
  // A folder where the model file should be.
  auto r = RunIntentsim("predict --model " + dir.string() + " --data " + Data() +
                        " --recording p1_1 --json " + out);
  ExpectRejected(r, "model " + dir.string() + ": is a folder, expected a model file");
  // A model file that is not there, for each command that reads models.
  const std::string missing = (dir / "no_such.h5").string();
  r = RunIntentsim("predict --model " + missing + " --data " + Data() +
                   " --recording p1_1 --json " + out);
  ExpectRejected(r, "model " + missing + ": no such file");
  r = RunIntentsim("evaluate --data " + Data() + " --participants 1 --models " + Model() + "," +
                   missing + " --json " + out);
  ExpectRejected(r, "model " + missing + ": no such file");
  EXPECT_THAT(r.err, Not(HasSubstr("H5F")));
  // A truncated model file.
  const fs::path truncated = dir / "truncated.h5";
  {
    const std::string bytes = test::ReadFileBytes(Model());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  r = RunIntentsim("predict --model " + truncated.string() + " --data " + Data() +
                   " --recording p1_1 --json " + out);
  ExpectRejected(r, truncated.string());
  // A file where the data folder should be.
  r = RunIntentsim("evaluate --data " + Model() + " --participants 1 --json " + out);
  ExpectRejected(r, Model() + ": not a folder");
  // A truncated recording.
  const fs::path broken = WriteDataSet("truncated", 400);
  {
    const fs::path human = broken / "p1_1_human_data.hdf5";
    const std::string bytes = test::ReadFileBytes(human);
    std::ofstream(human, std::ios::binary | std::ios::trunc) << bytes.substr(0, 3000);
  }
  r = RunIntentsim("render --data " + broken.string() + " --recording p1_1 --frame 1 --out " +
                   (dir / "r.png").string());
  ExpectRejected(r, (broken / "p1_1_human_data.hdf5").string());
  r = RunIntentsim("train --data " + broken.string() + " --participants 1 --out " +
                   (dir / "m.h5").string());
  ExpectRejected(r, (broken / "p1_1_human_data.hdf5").string());
  EXPECT_TRUE(fs::is_empty(dir) || Listing(dir) == std::set<std::string>{"truncated.h5"});
}

// Starts `intentsim <args>` with stdout and stderr into files; returns the child's pid.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(e, 2);
    ::dup2(null, 1);
    std::vector<char*> argv = {const_cast<char*>(INTENTSIM_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(INTENTSIM_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

struct Stopped {
  bool exited_in_time = false;
  int exit_code = -1;  // 128 + signal when killed by one
  double seconds = 0;  // from the signal to the exit
  std::string err;
};

// Starts `intentsim <args>`, sends `sig` once `ready()` holds (asked every millisecond, given the
// time since the start; no signal when the command ends first), waits up to `limit` for the exit.
Stopped SignalWhen(const std::vector<std::string>& args, int sig,
                   const std::function<bool(std::chrono::duration<double>)>& ready,
                   std::chrono::milliseconds limit) {
  const fs::path err = Root() / "signal-stderr.txt";
  fs::remove(err);  // an earlier call's text must not satisfy `ready`
  Stopped s;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = Spawn(args, err);
  int status = 0;
  bool ended = false;  // the command ended before the signal
  while (!ready(std::chrono::steady_clock::now() - start)) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto sent = std::chrono::steady_clock::now();
  s.exited_in_time = true;
  if (!ended) {
    ::kill(pid, sig);
    while (::waitpid(pid, &status, WNOHANG) != pid) {
      if (std::chrono::steady_clock::now() - sent > limit) {
        s.exited_in_time = false;
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  s.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  s.err = test::ReadFileBytes(err);
  return s;
}

// Sends SIGINT `after` the start once the command's stderr shows `working` (a command still
// starting up, slow under a sanitizer on a busy machine, is not yet at its interruptible work),
// or after 60 s without it (the test then fails on the missing message instead of hanging),
// waits up to `limit` for the exit.
Stopped InterruptWhenWorking(const std::vector<std::string>& args, const std::string& working,
                             std::chrono::milliseconds after, std::chrono::milliseconds limit) {
  return SignalWhen(
      args, SIGINT,
      [&](std::chrono::duration<double> t) {
        if (t >= std::chrono::seconds(60)) return true;
        return t >= after &&
               test::ReadFileBytes(Root() / "signal-stderr.txt").find(working) != std::string::npos;
      },
      limit);
}

TEST_F(FaultsTest, SigintStopsTrainingPromptlyAndLeavesNoModel) {
  const fs::path dir = OutDir("sigint_train");
  // Far more epochs than could finish: the run only ends through the interrupt.
  const Stopped s = InterruptWhenWorking({"train", "--data", Data(), "--participants", "1",
                                          "--epochs", "1000000", "--out", (dir / "m.h5").string()},
                                         "intentsim train: ", std::chrono::milliseconds(500),
                                         std::chrono::seconds(2));
  ASSERT_TRUE(s.exited_in_time) << s.err;
  EXPECT_EQ(s.exit_code, 130) << s.err;
  EXPECT_THAT(s.err, HasSubstr("intentsim train: interrupted"));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(InterruptTest, SigintStopsEvaluationPromptlyAndLeavesNoResults) {
  // About ten seconds of evaluation here: 40 copies of a 6000-frame recording and a wide model.
  const fs::path data = WriteDataSet("large", 6000, 39);
  const fs::path model =
      WriteModel(data.parent_path() / "wide_model.h5", 300, predictor::Variant::kLstmSelect);
  const fs::path dir = OutDir("sigint_evaluate");
  // Within 5 s of the signal: half the run that ignoring it would take, with room for a machine
  // busy with other jobs (2 s failed there now and then).
  const Stopped s = InterruptWhenWorking(
      {"evaluate", "--data", data.string(), "--participants", "1", "--models", model.string(),
       "--json", (dir / "e.json").string(), "--plots", (dir / "plots").string()},
      "intentsim evaluate: ", std::chrono::milliseconds(500), std::chrono::seconds(5));
  ASSERT_TRUE(s.exited_in_time) << s.err;
  EXPECT_EQ(s.exit_code, 130) << s.err;
  EXPECT_THAT(s.err, HasSubstr("intentsim evaluate: interrupted"));
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(Root());
}

// `intentsim generate` of 7 one-session recordings of `actions` actions on 2 threads into `out`.
std::vector<std::string> GenerateArgs(const fs::path& out, int actions) {
  return {"generate",   "--out",
          out.string(), "--participants",
          "1-7",        "--one-session",
          "--actions",  std::to_string(actions),
          "--threads",  "2",
          "--seed",     "5"};
}

std::string CommandLine(const std::vector<std::string>& args) {
  std::string line;
  for (const auto& a : args) line += (line.empty() ? "" : " ") + a;
  return line;
}

// Whether `dir` holds a complete recording (its human_data file, written last).
bool HasRecording(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().string().ends_with("_human_data.hdf5")) return true;
  }
  return false;
}

// `dir` holds exactly the files of `ref`, byte for byte.
void ExpectSameFiles(const fs::path& ref, const fs::path& dir, const std::string& context) {
  ASSERT_EQ(Listing(dir), Listing(ref)) << context;
  for (const auto& f : Listing(ref)) {
    EXPECT_TRUE(test::ReadFileBytes(dir / f) == test::ReadFileBytes(ref / f))
        << context << ": " << f << " differs";
  }
}

// What a stopped generation left in `dir`: every file complete (the bytes of the uninterrupted
// run in `ref`) and every recording whose human_data exists with all its files. After SIGKILL
// the killed process's temporaries may stay, and so may the first files of the recording it was
// writing; after SIGINT neither.
void ExpectOnlyCompleteFiles(const fs::path& ref, const fs::path& dir, bool killed,
                             const std::string& context) {
  if (!fs::exists(dir)) return;
  const std::set<std::string> names = Listing(dir);
  for (const auto& f : names) {
    if (f.find(".tmp-") != std::string::npos) {
      EXPECT_TRUE(killed) << context << ": temporary " << f << " left";
      continue;
    }
    ASSERT_TRUE(fs::exists(ref / f)) << context << ": unexpected file " << f;
    EXPECT_TRUE(test::ReadFileBytes(dir / f) == test::ReadFileBytes(ref / f))
        << context << ": " << f << " differs from the uninterrupted run's";
    if (!f.ends_with(".hdf5")) continue;
    const std::string recording = f.substr(0, f.find('_', f.find('_') + 1));
    const bool complete = names.count(recording + "_human_data.hdf5") > 0;
    EXPECT_TRUE(complete || killed) << context << ": " << f << " without its recording";
    if (!complete) continue;
    for (const auto& r : Listing(ref)) {
      if (r.starts_with(recording + "_")) {
        EXPECT_TRUE(names.count(r)) << context << ": no " << r;
      }
    }
  }
}

TEST(GenerateInterruptTest, SigintStopsPromptlyKeepsCompleteRecordingsAndARerunFinishes) {
  const fs::path ref = OutDir("generate_ref") / "data";
  const auto whole = RunIntentsim(CommandLine(GenerateArgs(ref, 8)));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  // SIGINT once the first recording is complete, while the others are being simulated.
  const fs::path dir = OutDir("generate_sigint") / "data";
  const Stopped s = SignalWhen(
      GenerateArgs(dir, 8), SIGINT,
      [&](std::chrono::duration<double>) { return HasRecording(dir); }, std::chrono::seconds(2));
  ASSERT_TRUE(s.exited_in_time) << s.err;
  EXPECT_EQ(s.exit_code, 130) << s.err;
  std::cout << "exit " << s.seconds << " s after SIGINT\n";
  EXPECT_THAT(s.err, HasSubstr("intentsim generate: interrupted"));
  EXPECT_THAT(s.err, HasSubstr("recordings complete; run the same command again"));
  ExpectOnlyCompleteFiles(ref, dir, /*killed=*/false, "after SIGINT");
  const auto rerun = RunIntentsim(CommandLine(GenerateArgs(dir, 8)));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_THAT(rerun.out, Not(HasSubstr("(0 already complete)")));
  ExpectSameFiles(ref, dir, "after the rerun");
  fs::remove_all(Root());
}

TEST(GenerateInterruptTest, SigkillAtAnyMomentThenARerunGivesTheBytesOfAnUninterruptedRun) {
  const fs::path ref = OutDir("generate_kill_ref") / "data";
  const auto start = std::chrono::steady_clock::now();
  const auto whole = RunIntentsim(CommandLine(GenerateArgs(ref, 5)));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // From before the folder exists to the last recording's files, and twice while a file is
  // being written (then its temporary stays until the rerun removes it).
  auto writing = [](const fs::path& dir) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().string().find(".tmp-") != std::string::npos) return true;
    }
    return false;
  };
  struct Moment {
    double fraction;  // of the uninterrupted run's wall time
    bool in_write;    // and then once a temporary file exists
  };
  int left_temporaries = 0;
  for (const Moment m :
       {Moment{0.01, false}, Moment{0.15, false}, Moment{0.35, false}, Moment{0.55, false},
        Moment{0.75, false}, Moment{0.95, false}, Moment{0.0, true}, Moment{0.5, true}}) {
    const std::string context = "SIGKILL " + std::string(m.in_write ? "in a write after " : "at ") +
                                std::to_string(m.fraction) + " of the run";
    const fs::path dir = OutDir("generate_kill") / "data";
    const Stopped s = SignalWhen(
        GenerateArgs(dir, 5), SIGKILL,
        [&](std::chrono::duration<double> t) {
          return t.count() >= m.fraction * wall && (!m.in_write || writing(dir));
        },
        std::chrono::seconds(2));
    ASSERT_TRUE(s.exited_in_time) << context;
    // Near the end the run may have finished first.
    EXPECT_THAT(s.exit_code, AnyOf(0, 128 + SIGKILL)) << context << ": " << s.err;
    ExpectOnlyCompleteFiles(ref, dir, /*killed=*/true, context);
    if (fs::exists(dir)) {
      for (const auto& f : Listing(dir)) left_temporaries += f.find(".tmp-") != std::string::npos;
    }
    const auto rerun = RunIntentsim(CommandLine(GenerateArgs(dir, 5)));
    ASSERT_EQ(rerun.exit_code, 0) << context << ": " << rerun.err;
    ExpectSameFiles(ref, dir, context + ", then a rerun");
  }
  std::cout << "temporaries left by the killed runs (removed by the reruns): " << left_temporaries
            << "\n";
  fs::remove_all(Root());
}

}  // namespace
}  // namespace intentsim::apps
