#pragma once
// A scene with many goals, for the tests and benchmarks of scale: one square table, a grid of
// cup placements on it 12 cm apart, and a cup standing on each (docs/scenes.md).

#include <cmath>
#include <string>

namespace intentsim::test {

/// Scene JSON with `goals` cups (`cup0` ... on placements `p0` ...) on one table, `big_table`.
inline std::string ManyGoalsSceneJson(int goals) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(goals))));
  const double pitch = 0.12;
  const double table_size = side * pitch + 0.1;
  std::string bodies = R"({"name": "big_table", "kind": "furniture", "type": "table",
     "surface": "table", "xyz": [0, 0, 0.7], "shapes": [{"type": "box", "size": [)" +
                       std::to_string(table_size) + ", " + std::to_string(table_size) +
                       R"(, 0.03], "xyz": [0, 0, 0.005], "support": true}]})";
  std::string placements;
  for (int i = 0; i < goals; ++i) {
    const double x = (i % side - 0.5 * (side - 1)) * pitch;
    const double y = (i / side - 0.5 * (side - 1)) * pitch;
    const std::string n = std::to_string(i);
    placements += (i ? ",\n" : "") + std::string(R"({"name": "p)") + n +
                  R"(", "location": "big_table", "xyz": [)" + std::to_string(x) + ", " +
                  std::to_string(y) + R"(, 0.02], "radius": 0.05, "accepts": ["cup"]})";
    bodies += ",\n" + std::string(R"({"name": "cup)") + n +
              R"(", "kind": "goal", "type": "cup", "mass": 0.2, "start": "p)" + n +
              R"(", "shapes": [{"type": "cylinder", "radius": 0.04, "length": 0.1}]})";
  }
  return R"({"name": "many_goals", "bodies": [)" + bodies + R"(], "placements": [)" + placements +
         "]}";
}

}  // namespace intentsim::test
