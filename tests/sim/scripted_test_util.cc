#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {

SceneModel TableWithCupsAndPlate() {
  return SceneModel::Parse(R"({
    "name": "table_with_cups",
    "bodies": [
      {"name": "table", "kind": "furniture", "type": "table", "surface": "table", "xyz": [0, 0, 0.7],
       "shapes": [{"type": "box", "size": [0.8, 0.8, 0.03], "support": true}]},
      {"name": "cup_a", "kind": "goal", "type": "cup", "mass": 0.25, "start": "left",
       "shapes": [{"type": "cylinder", "radius": 0.041, "length": 0.08}]},
      {"name": "cup_b", "kind": "goal", "type": "cup", "mass": 0.25, "start": "right",
       "shapes": [{"type": "cylinder", "radius": 0.041, "length": 0.08}]},
      {"name": "plate", "kind": "goal", "type": "plate", "mass": 0.4, "start": "plate_spot",
       "shapes": [{"type": "cylinder", "radius": 0.12, "length": 0.02}]}
    ],
    "placements": [
      {"name": "left", "location": "table", "xyz": [-0.2, 0, 0.015], "radius": 0.05,
       "accepts": ["cup"]},
      {"name": "right", "location": "table", "xyz": [0.2, 0, 0.015], "radius": 0.05,
       "accepts": ["cup"]},
      {"name": "middle", "location": "table", "xyz": [0, 0.2, 0.015], "radius": 0.05,
       "accepts": ["cup"]},
      {"name": "plate_spot", "location": "table", "xyz": [0, -0.2, 0.015], "radius": 0.13,
       "accepts": ["plate"]}
    ]
  })",
                           "table_with_cups");
}

SceneModel OpenFloor() {
  return SceneModel::Parse(R"({
    "name": "open_floor",
    "bodies": [
      {"name": "post", "kind": "obstacle", "xyz": [8, 8, 0.5],
       "shapes": [{"type": "box", "size": [0.2, 0.2, 1.0]}]}
    ],
    "placements": []
  })",
                           "open_floor");
}

}  // namespace intentsim::sim::scripted
