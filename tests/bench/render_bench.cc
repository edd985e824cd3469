// Rendering benchmarks: one 640x480 snapshot of the MoGaze room with the human, the gaze line and
// all overlays (score rings, markers, labels, legend), and a contact sheet of 12 snapshots.
// Run: build/tests/bench/render_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "intentsim/render/renderer.h"
#include "intentsim/render/video.h"

namespace intentsim::render {
namespace {

// A person standing in front of the LAIVA shelf, looking at the red cup.
Snapshot MakeSnapshot(int width_px, int height_px, double time_to_grasp_sec) {
  const sim::SceneModel& scene = sim::SceneModel::Default();
  Snapshot s;
  s.scene = &scene;
  const sim::HumanModel& model = sim::HumanModel::MoGaze();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(sim::kNumJointColumns);
  values.head<3>() = Eigen::Vector3d(-0.25, 0.0, 0.95);
  values[5] = -1.5708;  // facing -x, the shelf
  sim::HumanPose pose;
  sim::ForwardKinematics(model, model.default_offsets(), values, &pose);
  s.human_pose = pose;
  const Eigen::Vector3d eye = pose[sim::HumanJoint::kHead].translation();
  const Eigen::Vector3d cup = scene.body(*scene.FindBody("cup_red")).X_WB.translation();
  s.gaze = GazeOverlay{eye, cup - eye, cup, 3.0};
  s.goal_scores = Eigen::VectorXd::LinSpaced(scene.num_goals(), 0.05, 0.9);
  s.predicted_goal = 0;
  s.true_goal = 1;
  s.predictor_name = "gaze";
  s.time_to_grasp_sec = time_to_grasp_sec;
  s.title = "benchmark";
  s.camera = OverviewCamera(scene);
  s.width_px = width_px;
  s.height_px = height_px;
  return s;
}

void BM_Snapshot640x480WithOverlays(benchmark::State& state) {
  Renderer renderer;
  const Snapshot s = MakeSnapshot(640, 480, -1.0);
  Image image;
  for (auto _ : state) {
    renderer.Render(s, &image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetLabel(renderer.gl_renderer());
}
BENCHMARK(BM_Snapshot640x480WithOverlays)->Unit(benchmark::kMillisecond);

// The same scene and human without overlays or text: the OpenGL part alone.
void BM_Snapshot640x480SceneOnly(benchmark::State& state) {
  RenderOptions options;
  options.draw_labels = false;
  Renderer renderer(options);
  Snapshot s = MakeSnapshot(640, 480, -1.0);
  s.gaze.reset();
  s.goal_scores.resize(0);
  s.predicted_goal.reset();
  s.true_goal.reset();
  Image image;
  for (auto _ : state) {
    renderer.Render(s, &image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
}
BENCHMARK(BM_Snapshot640x480SceneOnly)->Unit(benchmark::kMillisecond);

void BM_EncodePng640x480(benchmark::State& state) {
  Renderer renderer;
  const Image image = renderer.Render(MakeSnapshot(640, 480, -1.0));
  for (auto _ : state) benchmark::DoNotOptimize(EncodePng(image));
}
BENCHMARK(BM_EncodePng640x480)->Unit(benchmark::kMillisecond);

// Twelve 320x240 snapshots (different times to grasp) in a 4-column sheet.
void BM_ContactSheet12x320x240(benchmark::State& state) {
  Renderer renderer;
  std::vector<Snapshot> snapshots;
  for (int i = 0; i < 12; ++i) snapshots.push_back(MakeSnapshot(320, 240, -3.0 + 0.25 * i));
  std::vector<Image> tiles(snapshots.size());
  std::vector<std::string> captions;
  for (int i = 0; i < 12; ++i) captions.push_back("frame " + std::to_string(30 * i));
  for (auto _ : state) {
    for (size_t i = 0; i < snapshots.size(); ++i) renderer.Render(snapshots[i], &tiles[i]);
    benchmark::DoNotOptimize(ContactSheet(tiles, captions).rgb.data());
  }
}
BENCHMARK(BM_ContactSheet12x320x240)->Unit(benchmark::kMillisecond);

// Video: 60 frames of 640x480 snapshots (the person turning, so frames differ) into an MP4, the
// encoder alone (frames drawn beforehand) and drawing and encoding overlapped as `render --video`
// does. items_per_second = video frames per second.
constexpr int kVideoFrames = 60;

std::vector<Snapshot> TurningSnapshots() {
  std::vector<Snapshot> snapshots;
  for (int i = 0; i < kVideoFrames; ++i) {
    Snapshot s = MakeSnapshot(640, 480, -3.0 + 0.05 * i);
    s.goal_scores = Eigen::VectorXd::LinSpaced(s.goal_scores.size(), 0.01 * i, 0.9);
    snapshots.push_back(std::move(s));
  }
  return snapshots;
}

std::string VideoPath() {
  return (std::filesystem::temp_directory_path() /
          ("intentsim-bench-" + std::to_string(::getpid()) + ".mp4"))
      .string();
}

void BM_EncodeVideo640x480(benchmark::State& state) {
  Renderer renderer;
  std::vector<Image> frames;
  for (const Snapshot& s : TurningSnapshots()) frames.push_back(renderer.Render(s));
  const std::string path = VideoPath();
  std::string codec;
  for (auto _ : state) {
    VideoWriter writer(path, 640, 480, VideoOptions{});
    for (const Image& f : frames) writer.Add(f);
    writer.Finish();
    codec = writer.codec();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * kVideoFrames);
  state.SetLabel(codec);
}
BENCHMARK(BM_EncodeVideo640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderAndEncodeVideo640x480(benchmark::State& state) {
  Renderer renderer;
  const std::vector<Snapshot> snapshots = TurningSnapshots();
  const std::string path = VideoPath();
  for (auto _ : state) {
    VideoWriter writer(path, 640, 480, VideoOptions{});
    for (const Snapshot& s : snapshots) writer.Add(renderer.Render(s));
    writer.Finish();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * kVideoFrames);
}
BENCHMARK(BM_RenderAndEncodeVideo640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace intentsim::render

BENCHMARK_MAIN();
