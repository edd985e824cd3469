// Fuzzes the scene parser (sim::SceneModel::Parse, scene JSON as in scenes/*.json) with arbitrary
// text; the corpus starts from the project's scenes and the dictionary holds the schema's field
// names. A scene that parses must be usable: every goal stands on its start placement, and a
// Bullet World of it is built, stepped and ray cast. Rejections are std::invalid_argument with a
// message; anything else (a crash, a sanitizer report, a hang) is a bug.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/world.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace intentsim::sim;
  std::optional<SceneModel> parsed;
  try {
    parsed =
        SceneModel::Parse(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const std::invalid_argument&) {
    return 0;  // a rejection with a message: what the parser must do with bad input
  }
  const SceneModel& scene = *parsed;
  for (int g : scene.goal_bodies()) {
    scene.FootprintRadius(g);
    for (int p = 0; p < static_cast<int>(scene.placements().size()); ++p) {
      scene.PoseAtPlacement(g, p);
    }
  }
  World world(scene);
  for (int i = 0; i < 3; ++i) world.Step();
  intentsim::predictor::GazeRay gaze;
  gaze.origin_W = Eigen::Vector3d(0, 0, 1.6);
  gaze.valid = true;
  const Eigen::Vector3d directions[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                        Eigen::Vector3d(0.3, 0.3, -1).normalized()};
  for (const Eigen::Vector3d& v : directions) {
    gaze.direction_W = v;
    world.CastGazeRay(gaze);
  }
  std::vector<bool> visible;
  world.GoalVisibility(Eigen::Vector3d(0, 0, 1.6), &visible);
  return 0;
}
