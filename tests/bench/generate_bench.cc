// Generation speed of synthetic MoGaze recordings as a multiple of real time: task program,
// script, forward kinematics, arm IK, Bullet updates (human links, held and settling objects),
// one gaze ray per frame, and writing the HDF5 files.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "intentsim/sim/generator.h"
#include "intentsim/sim/huge_pages.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/scripted_human.h"

namespace {

namespace fs = std::filesystem;
using namespace intentsim::sim;

fs::path BenchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("intentsim_generate_bench_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// One recording after another on one core, as a worker of `intentsim generate` makes them:
// each recording is written on a thread of its own while the next one is simulated, and the
// next write waits for that one to finish. The writes wait for the disk (they go around the page
// cache), not for a core. Steady state: the first iteration has no write to wait for, and the
// last iteration's write ends outside the timing.
void BM_SimulateAndWriteEpisode(benchmark::State& state) {
  // Two folders in turn: the one written next is emptied while the other may be being written.
  const fs::path dirs[2] = {BenchDir("episode_a"), BenchDir("episode_b")};
  const SceneModel& scene = SceneModel::Default();
  const ParticipantParams participant = ParticipantParams::Default(1);
  EpisodeSpec spec;
  spec.actions = static_cast<int>(state.range(0));
  double simulated = 0.0;
  std::int64_t frames = 0;
  std::thread writer;
  for (auto _ : state) {
    ++spec.seed;
    EpisodeStats stats;
    auto rec = std::make_unique<const Recording>(SimulateEpisode(scene, participant, spec, &stats));
    if (writer.joinable()) writer.join();
    simulated += stats.seconds;
    frames += stats.frames;
    // Generation writes new files; replacing those of two iterations ago (the kernel dropping
    // their blocks) is not part of it.
    const fs::path& dir = dirs[spec.seed % 2];
    state.PauseTiming();
    fs::remove_all(dir);
    fs::create_directories(dir);
    state.ResumeTiming();
    writer = std::thread(
        [&dir, rec = std::move(rec)] { WriteRecording((dir / "p1_1").string(), *rec); });
  }
  if (writer.joinable()) writer.join();
  state.counters["x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["frames_per_sec"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  for (const fs::path& dir : dirs) fs::remove_all(dir);
}
// 8 actions: a short episode; 148: one recording of the MoGaze-sized default (1,628 actions / 11).
BENCHMARK(BM_SimulateAndWriteEpisode)
    ->Arg(8)
    ->Arg(148)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A small data set through Generate with 1 or 2 threads (7 participants, one session each).
void BM_GenerateDataSet(benchmark::State& state) {
  double simulated = 0.0;
  int run = 0;
  for (auto _ : state) {
    GenerateOptions o;
    o.out_dir = BenchDir("set" + std::to_string(run++)).string();
    o.mogaze_sessions = false;
    o.actions_per_recording = 4;
    o.threads = static_cast<int>(state.range(0));
    const GenerateSummary s = Generate(o);
    simulated += s.seconds;
    fs::remove_all(o.out_dir);
  }
  state.counters["x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateDataSet)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// As `intentsim` does: freed recordings' memory stays in the process for the next ones.
int main(int argc, char** argv) {
  RetainFreedMemory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
