// Generator: determinism over threads and shards, atomic rerun, manifest, reader vs live stream.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "intentsim/sim/generator.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/simulation_stream.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / ("generate_" + name);
  fs::remove_all(dir);
  return dir;
}

GenerateOptions Small(const fs::path& dir) {
  GenerateOptions o;
  o.out_dir = dir.string();
  o.participants = {1, 3};
  o.mogaze_sessions = false;
  o.actions_per_recording = 2;
  o.seed = 9;
  return o;
}

void ExpectSameRecording(const std::string& a, const std::string& b) {
  const Recording ra = ReadRecording(a), rb = ReadRecording(b);
  ASSERT_EQ(ra.num_frames(), rb.num_frames()) << a;
  EXPECT_TRUE(ra.joints == rb.joints) << a;
  EXPECT_TRUE(ra.offsets == rb.offsets) << a;
  ASSERT_EQ(ra.gaze.has_value(), rb.gaze.has_value()) << a;
  if (ra.gaze) {
    EXPECT_TRUE(ra.gaze->samples == rb.gaze->samples) << a;
  }
  ASSERT_EQ(ra.bodies.size(), rb.bodies.size());
  for (size_t i = 0; i < ra.bodies.size(); ++i) {
    EXPECT_EQ(ra.bodies[i].name, rb.bodies[i].name);
    EXPECT_TRUE(ra.bodies[i].poses == rb.bodies[i].poses) << a << " " << ra.bodies[i].name;
  }
  ASSERT_EQ(ra.segments.size(), rb.segments.size());
  for (size_t i = 0; i < ra.segments.size(); ++i) {
    EXPECT_EQ(ra.segments[i].start, rb.segments[i].start);
    EXPECT_EQ(ra.segments[i].end, rb.segments[i].end);
    EXPECT_EQ(ra.segments[i].label, rb.segments[i].label);
  }
}

TEST(GenerateTest, OneAndTwoThreadsWriteTheSameData) {
  GenerateOptions one = Small(TempDir("t1"));
  GenerateOptions two = Small(TempDir("t2"));
  two.threads = 2;
  const GenerateSummary s1 = Generate(one);
  const GenerateSummary s2 = Generate(two);
  EXPECT_EQ(s1.written, 2);
  EXPECT_EQ(s2.written, 2);
  EXPECT_EQ(s1.frames, s2.frames);
  for (const char* name : {"p1_1", "p3_1"}) {
    ExpectSameRecording((fs::path(one.out_dir) / name).string(),
                        (fs::path(two.out_dir) / name).string());
  }
  // p3 has no gaze file, as in MoGaze.
  EXPECT_FALSE(fs::exists(fs::path(one.out_dir) / "p3_1_gaze_data.hdf5"));
  EXPECT_TRUE(fs::exists(fs::path(one.out_dir) / "p1_1_gaze_data.hdf5"));
  EXPECT_TRUE(fs::exists(fs::path(one.out_dir) / "scene.xml"));
}

TEST(GenerateTest, ShardsTogetherEqualTheWhole) {
  GenerateOptions whole = Small(TempDir("whole"));
  GenerateOptions part = Small(TempDir("parts"));
  Generate(whole);
  part.shard_count = 2;
  part.shard_index = 1;
  const GenerateSummary a = Generate(part);
  part.shard_index = 2;
  const GenerateSummary b = Generate(part);
  EXPECT_EQ(a.written, 1);
  EXPECT_EQ(b.written, 1);
  for (const char* name : {"p1_1", "p3_1"}) {
    ExpectSameRecording((fs::path(whole.out_dir) / name).string(),
                        (fs::path(part.out_dir) / name).string());
  }
  // Every shard writes the manifest of the whole set.
  std::ifstream m1(fs::path(whole.out_dir) / "manifest.json"),
      m2(fs::path(part.out_dir) / "manifest.json");
  const std::string t1((std::istreambuf_iterator<char>(m1)), {}),
      t2((std::istreambuf_iterator<char>(m2)), {});
  EXPECT_EQ(t1, t2);
  EXPECT_NE(t1.find("\"seed\": 9"), std::string::npos);
  EXPECT_NE(t1.find("hash_fnv1a64"), std::string::npos);
}

// The pid of a process that has ended.
pid_t EndedProcess() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

TEST(GenerateTest, RerunSkipsCompleteRecordingsAndCompletesTheSet) {
  GenerateOptions o = Small(TempDir("rerun"));
  Generate(o);
  // A killed run: one recording lost its human_data (written last) and has a stray temp file.
  const fs::path dir(o.out_dir);
  fs::remove(dir / "p3_1_human_data.hdf5");
  const fs::path orphan = dir / ("p3_1_human_data.hdf5.tmp-" + std::to_string(EndedProcess()));
  std::ofstream(orphan) << "the first bytes of a file";
  // A temporary of a process that runs (pid 1), as of another shard writing into the folder.
  const fs::path running = dir / "p5_1_object_data.hdf5.tmp-1";
  std::ofstream(running) << "being written";
  const GenerateSummary s = Generate(o);
  EXPECT_EQ(s.skipped, 1);
  EXPECT_EQ(s.written, 1);
  EXPECT_NO_THROW(ReadRecording((dir / "p3_1").string()));
  EXPECT_FALSE(fs::exists(orphan));
  EXPECT_TRUE(fs::exists(running));
}

TEST(GenerateTest, StopEndsTheRunWithTheRecordingsWrittenSoFar) {
  GenerateOptions o = Small(TempDir("stop"));
  std::atomic<bool> stop{false};
  o.stop = [&] { return stop.load(); };
  // One worker: the stop comes with the first recording written; the second, simulated
  // meanwhile, is cancelled or, finished first, dropped unwritten (the worker asks before it hands
  // a recording to its writer), so exactly one is written.
  const GenerateSummary s =
      Generate(o, [&](int, int, const std::string&, const EpisodeStats&) { stop = true; });
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.written, 1);
  EXPECT_EQ(FindRecordings(o.out_dir).size(), 1u);
  for (const auto& e : fs::directory_iterator(o.out_dir)) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  // A stop asked for before the start writes nothing; a rerun without one completes the set.
  const GenerateSummary none = Generate(o);
  EXPECT_TRUE(none.stopped);
  EXPECT_EQ(none.written, 0);
  o.stop = nullptr;
  const GenerateSummary rest = Generate(o);
  EXPECT_FALSE(rest.stopped);
  EXPECT_EQ(rest.skipped, 1);
  EXPECT_EQ(rest.written, 1);
  GenerateOptions whole = Small(TempDir("stop_whole"));
  Generate(whole);
  for (const char* name : {"p1_1", "p3_1"}) {
    ExpectSameRecording((fs::path(whole.out_dir) / name).string(),
                        (fs::path(o.out_dir) / name).string());
  }
}

// The recordings are written on threads of their own while the workers simulate on: a write that
// fails there (a full disk, simulated by a file size limit in a child process, SIGXFSZ ignored)
// ends the run with its error, naming the file (with two workers, of whichever recording failed
// first), and leaves no recording and no temporary.
TEST(GenerateTest, AFailedWriteEndsTheRunWithItsError) {
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    GenerateOptions o = Small(TempDir("full_disk"));
    o.threads = threads;
    fs::create_directories(o.out_dir);
    const pid_t pid = fork();
    if (pid == 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{66000, 66000};
      setrlimit(RLIMIT_FSIZE, &limit);
      int code = 3;
      try {
        Generate(o);
        code = 4;  // nothing failed
      } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        code = what.find("File too large") != std::string::npos &&
                       (what.find(o.out_dir + "/p1_1_") != std::string::npos ||
                        (threads > 1 && what.find(o.out_dir + "/p3_1_") != std::string::npos))
                   ? 0
                   : 5;
        if (code != 0) std::fprintf(stderr, "message: %s\n", e.what());
      }
      std::fflush(stderr);
      std::_Exit(code);  // the run's threads have all ended: Generate joined them
    }
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "the run died of signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << "3: other exception, 4: no failure, 5: message";
    EXPECT_TRUE(FindRecordings(o.out_dir).empty());
    for (const auto& e : fs::directory_iterator(o.out_dir)) {
      EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
    }
  }
}

TEST(GenerateTest, RejectsBadShards) {
  GenerateOptions o = Small(TempDir("bad"));
  o.shard_index = 3;
  o.shard_count = 2;
  try {
    Generate(o);
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shard"), std::string::npos);
  }
}

TEST(GenerateTest, PlanIsMoGazeSizedByDefault) {
  GenerateOptions o;
  o.out_dir = "unused";
  const auto plan = PlanRecordings(o);
  ASSERT_EQ(plan.size(), 11u);
  EXPECT_EQ(plan[0].name(), "p1_1");
  EXPECT_EQ(plan[1].name(), "p1_2");
  EXPECT_EQ(plan.back().name(), "p7_3");
  int actions = 0;
  for (const auto& r : plan) actions += r.actions;
  EXPECT_NEAR(actions, 1627, 20);
}

TEST(GenerateTest, ReadBackGivesTheFramesOfTheLiveStream) {
  const fs::path dir = TempDir("stream");
  EpisodeSpec spec{2, 1, 2, 5};
  SimulationStream live(SceneModel::Default(), ParticipantParams::Default(2), spec);
  fs::create_directories(dir);
  WriteRecording((dir / "p2_1").string(), *live.recording());
  auto read = OpenRecording((dir / "p2_1").string());
  ASSERT_EQ(read->num_frames(), live.num_frames());
  EXPECT_EQ(read->goals().names, live.goals().names);
  EXPECT_EQ(read->segments().size(), live.segments().size());
  predictor::Frame a = predictor::MakeFrame(live.goals()), b = predictor::MakeFrame(read->goals());
  for (int f = 0; f < live.num_frames(); f += 97) {
    live.ReadFrame(f, &a);
    read->ReadFrame(f, &b);
    for (int j = 0; j < predictor::kNumTrackedJoints; ++j) {
      EXPECT_LT((a.X_WJ[j].matrix() - b.X_WJ[j].matrix()).norm(), 1e-12) << "frame " << f;
    }
    EXPECT_EQ(a.gaze.valid, b.gaze.valid);
    if (a.gaze.valid) {
      EXPECT_LT((a.gaze.direction_W - b.gaze.direction_W).norm(), 1e-12);
    }
    EXPECT_LT((a.p_WG - b.p_WG).norm(), 1e-12);
    EXPECT_TRUE(a.goal_location == b.goal_location);
  }
}

}  // namespace
}  // namespace intentsim::sim
