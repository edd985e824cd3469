// World playback speed: per frame, forward kinematics of the 21-joint human, posing its 19
// kinematic links in the Bullet world, and one gaze ray into the MoGaze room. One core.
//
//   build/tests/bench/world_bench --benchmark_counters_tabular=true
//
// Counters: frames_per_sec, and x_realtime = frames_per_sec / 120 (MoGaze runs at 120 Hz).
// BM_BuildAndTearDownWorld/<goals>: a World of a scene with that many goals made and destroyed
// (the scale of scenes, docs/reliability.md); Google Benchmark fits its growth (BigO, RMS).

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/many_goals_scene.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/world.h"

namespace intentsim::sim {
namespace {

constexpr int kFrames = 1200;  // 10 s of motion, replayed in a loop

// A person walking past the LAIVA shelf while moving every joint and looking at the objects.
struct Motion {
  std::vector<Eigen::VectorXd> joints;
  std::vector<Eigen::Vector3d> gaze_targets;
};

Motion MakeMotion(const SceneModel& scene) {
  Motion m;
  for (int i = 0; i < kFrames; ++i) {
    Eigen::VectorXd v(kNumJointColumns);
    const double t = i / 120.0;
    v.head<3>() << -0.4 + 0.1 * std::sin(t), -0.3 + 0.6 * (i % 600) / 600.0, 0.9;
    for (int c = 3; c < kNumJointColumns; ++c) v[c] = 0.2 * std::sin(1.3 * t + 0.7 * c);
    m.joints.push_back(v);
    const int goal = scene.goal_bodies()[(i / 60) % scene.num_goals()];
    m.gaze_targets.push_back(scene.body(goal).X_WB.translation());
  }
  return m;
}

void BM_PlaybackFkPoseGazeRay(benchmark::State& state) {
  const SceneModel& scene = SceneModel::Default();
  const HumanModel& model = HumanModel::MoGaze();
  const BoneOffsets offsets = model.default_offsets();
  const Motion motion = MakeMotion(scene);
  World world(scene, model);
  HumanPose pose;
  predictor::GazeRay gaze;
  gaze.valid = true;
  int frame = 0, hits = 0;
  for (auto _ : state) {
    ForwardKinematics(model, offsets, motion.joints[frame], &pose);
    world.SetHumanPose(pose);
    gaze.origin_W = pose.X_WGoggles.translation();
    gaze.direction_W = (motion.gaze_targets[frame] - gaze.origin_W).normalized();
    const std::optional<RayHit> hit = world.CastGazeRay(gaze);
    hits += hit.has_value();
    benchmark::DoNotOptimize(hit);
    frame = frame + 1 == kFrames ? 0 : frame + 1;
  }
  state.counters["frames_per_sec"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) / 120.0,
                                                    benchmark::Counter::kIsRate);
  state.counters["hit_fraction"] =
      static_cast<double>(hits) / static_cast<double>(std::max<int64_t>(1, state.iterations()));
}
BENCHMARK(BM_PlaybackFkPoseGazeRay);

// The same plus goal visibility (up to two rays per goal) each frame.
void BM_PlaybackWithVisibility(benchmark::State& state) {
  const SceneModel& scene = SceneModel::Default();
  const HumanModel& model = HumanModel::MoGaze();
  const BoneOffsets offsets = model.default_offsets();
  const Motion motion = MakeMotion(scene);
  World world(scene, model);
  HumanPose pose;
  predictor::GazeRay gaze;
  gaze.valid = true;
  std::vector<bool> visible;
  int frame = 0;
  for (auto _ : state) {
    ForwardKinematics(model, offsets, motion.joints[frame], &pose);
    world.SetHumanPose(pose);
    gaze.origin_W = pose.X_WGoggles.translation();
    gaze.direction_W = (motion.gaze_targets[frame] - gaze.origin_W).normalized();
    benchmark::DoNotOptimize(world.CastGazeRay(gaze));
    world.GoalVisibility(gaze.origin_W, &visible);
    benchmark::DoNotOptimize(visible.size());
    benchmark::ClobberMemory();
    frame = frame + 1 == kFrames ? 0 : frame + 1;
  }
  state.counters["frames_per_sec"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) / 120.0,
                                                    benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlaybackWithVisibility);

// Physics: 1 s of settling (240 fixed steps) of a cup released 3 cm above its board.
void BM_SettleOneSecond(benchmark::State& state) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int cup = *scene.FindBody("cup_red");
  for (auto _ : state) {
    Eigen::Isometry3d X = scene.body(cup).X_WB;
    X.translation().z() += 0.03;
    world.SetBodyPose(cup, X);
    world.Release(cup);
    world.Advance(1.0);
    benchmark::DoNotOptimize(world.BodyPose(cup));
  }
  state.counters["steps_per_sec"] = benchmark::Counter(
      240.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SettleOneSecond);

// Construction and teardown of the world of a scene with state.range(0) goals on one table
// (tests/common/many_goals_scene.h). The scene is parsed once, outside the timing.
void BM_BuildAndTearDownWorld(benchmark::State& state) {
  const int goals = static_cast<int>(state.range(0));
  const SceneModel scene = SceneModel::Parse(test::ManyGoalsSceneJson(goals), "many_goals");
  for (auto _ : state) {
    World world(scene);
    benchmark::DoNotOptimize(world.BodyPose(scene.goal_bodies().back()));
  }
  state.SetComplexityN(goals);
  state.counters["sec_per_goal"] =
      benchmark::Counter(static_cast<double>(goals) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BuildAndTearDownWorld)
    ->Arg(625)
    ->Arg(1250)
    ->Arg(2500)
    ->Arg(5000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
}  // namespace intentsim::sim

BENCHMARK_MAIN();
