// Generation speed of synthetic MoGaze recordings as a multiple of real time: task program,
// script, forward kinematics, arm IK, Bullet updates (human links, held and settling objects),
// one gaze ray per frame, and writing the HDF5 files.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "intentsim/sim/generator.h"
#include "intentsim/sim/huge_pages.h"
#include "intentsim/sim/recording.h"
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

// One recording on one core: simulate and write.
void BM_SimulateAndWriteEpisode(benchmark::State& state) {
  const fs::path dir = BenchDir("episode");
  const SceneModel& scene = SceneModel::Default();
  const ParticipantParams participant = ParticipantParams::Default(1);
  EpisodeSpec spec;
  spec.actions = static_cast<int>(state.range(0));
  double simulated = 0.0;
  std::int64_t frames = 0;
  for (auto _ : state) {
    ++spec.seed;
    EpisodeStats stats;
    const Recording rec = SimulateEpisode(scene, participant, spec, &stats);
    WriteRecording((dir / "p1_1").string(), rec);
    simulated += stats.seconds;
    frames += stats.frames;
    // Generation writes new files; replacing the last iteration's (the kernel dropping their
    // pages) is not part of it.
    state.PauseTiming();
    fs::remove_all(dir);
    fs::create_directories(dir);
    state.ResumeTiming();
  }
  state.counters["x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["frames_per_sec"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  fs::remove_all(dir);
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
