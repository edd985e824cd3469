// Rendering benchmarks: one 640x480 snapshot of the MoGaze room with the human, the gaze line and
// all overlays (score rings, markers, labels, legend), and a contact sheet of 12 snapshots.
// Run: build/tests/bench/render_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "intentsim/render/renderer.h"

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

}  // namespace
}  // namespace intentsim::render

BENCHMARK_MAIN();
