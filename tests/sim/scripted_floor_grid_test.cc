// The scripted human's floor: margins by height, A* around a box, corner cutting, polylines.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "scripted/floor_grid.h"

namespace intentsim::sim::scripted {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A tall box (1 m high, 1.0 x 0.4 m) at the origin and a low one (0.4 m high) at x = 3.
const char* const kTwoBoxes = R"({
  "name": "two_boxes",
  "bodies": [
    {"name": "tall", "kind": "furniture", "xyz": [0, 0, 0.5],
     "shapes": [{"type": "box", "size": [1.0, 0.4, 1.0]}]},
    {"name": "low", "kind": "obstacle", "xyz": [3, 0, 0.2],
     "shapes": [{"type": "box", "size": [0.4, 0.4, 0.4]}]}
  ],
  "placements": []
})";

// Four walls closing in the square |x|, |y| < 1.
const char* const kWalls = R"({
  "name": "walls",
  "bodies": [
    {"name": "north", "kind": "obstacle", "xyz": [0, 1.2, 0.5],
     "shapes": [{"type": "box", "size": [2.8, 0.2, 1.0]}]},
    {"name": "south", "kind": "obstacle", "xyz": [0, -1.2, 0.5],
     "shapes": [{"type": "box", "size": [2.8, 0.2, 1.0]}]},
    {"name": "east", "kind": "obstacle", "xyz": [1.2, 0, 0.5],
     "shapes": [{"type": "box", "size": [0.2, 2.8, 1.0]}]},
    {"name": "west", "kind": "obstacle", "xyz": [-1.2, 0, 0.5],
     "shapes": [{"type": "box", "size": [0.2, 2.8, 1.0]}]}
  ],
  "placements": []
})";

// Horizontal distance from p to the footprint |x| <= 0.5, |y| <= 0.2 of the tall box.
double DistanceToTallBox(const Eigen::Vector2d& p) {
  const Eigen::Vector2d half(0.5, 0.2);
  return (p.cwiseAbs() - half).cwiseMax(0.0).norm();
}

TEST(FloorGridTest, HardMarginDependsOnHowHighTheShapeReaches) {
  const SceneModel scene = SceneModel::Parse(kTwoBoxes, "two_boxes");
  const FloorGrid grid = WalkingGrid(scene, WalkParams{}, false);
  // 0.28 m from either box: inside the tall box's 0.32 m margin, outside the low box's 0.24 m.
  EXPECT_EQ(grid.HardBodyAt(Eigen::Vector2d(0.5 + 0.28, 0.0)), 0);
  EXPECT_EQ(grid.HardBodyAt(Eigen::Vector2d(3.2 + 0.28, 0.0)), -1);
  EXPECT_EQ(grid.HardBodyAt(Eigen::Vector2d(3.2 + 0.20, 0.0)), 1);
  // Beyond the margins the floor is clear; the soft margin is walkable, not clear.
  const auto [ix, iy] = grid.Cell(Eigen::Vector2d(0.5 + 0.38, 0.0));
  EXPECT_TRUE(grid.Free(ix, iy));
  EXPECT_FALSE(grid.Clear(ix, iy));
  const auto [jx, jy] = grid.Cell(Eigen::Vector2d(0.5 + 0.6, 0.0));
  EXPECT_TRUE(grid.Clear(jx, jy));
}

TEST(FloorGridTest, PlanGoesAroundTheBoxOutsideItsHardMargin) {
  const SceneModel scene = SceneModel::Parse(kTwoBoxes, "two_boxes");
  const FloorGrid grid = WalkingGrid(scene, WalkParams{}, false);
  const Eigen::Vector2d start(-1.5, 0.05), goal(1.5, 0.05);
  const std::vector<Eigen::Vector2d> path = grid.Plan(start, goal);
  ASSERT_GE(path.size(), 3u);  // the straight line crosses the box
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  // Every point of the path, 1 cm apart, keeps out of the box's hard margin (0.32 m, less the
  // cell's half diagonal that a shortcut may cut).
  const Polyline line(path);
  for (double d = 0.0; d <= line.length(); d += 0.01) {
    ASSERT_GT(DistanceToTallBox(line.At(d)), 0.32 - 0.036) << "at " << d << " m";
  }
  // Around, not far around: the shortest way round the margin-inflated box is about 3.2 m.
  EXPECT_GT(line.length(), 3.1);
  EXPECT_LT(line.length(), 3.6);
}

TEST(FloorGridTest, PlanIsEmptyWhenTheGoalIsInTheHardMargin) {
  const SceneModel scene = SceneModel::Parse(kTwoBoxes, "two_boxes");
  const FloorGrid grid = WalkingGrid(scene, WalkParams{}, false);
  EXPECT_TRUE(grid.Plan(Eigen::Vector2d(-1.5, 0.0), Eigen::Vector2d(0.6, 0.0)).empty());
  EXPECT_FALSE(grid.Plan(Eigen::Vector2d(-1.5, 0.0), Eigen::Vector2d(1.0, 0.0)).empty());
}

TEST(FloorGridTest, CutCornersKeepsTheEndsAndCutsTheCorner) {
  const std::vector<Eigen::Vector2d> l{{0, 0}, {1, 0}, {1, 1}};
  const std::vector<Eigen::Vector2d> once = CutCorners(l, 1);
  ASSERT_EQ(once.size(), 4u);
  EXPECT_EQ(once[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(once[1], Eigen::Vector2d(0.75, 0));
  EXPECT_EQ(once[2], Eigen::Vector2d(1, 0.25));
  EXPECT_EQ(once[3], Eigen::Vector2d(1, 1));
  // Two points have no corner.
  EXPECT_EQ(CutCorners({{0, 0}, {2, 1}}, 2).size(), 2u);
}

TEST(FloorGridTest, PolylineIsParametrisedByArcLength) {
  const Polyline line({{0, 0}, {1, 0}, {1, 2}});
  EXPECT_DOUBLE_EQ(line.length(), 3.0);
  EXPECT_TRUE(line.At(0.5).isApprox(Eigen::Vector2d(0.5, 0)));
  EXPECT_TRUE(line.At(2.0).isApprox(Eigen::Vector2d(1, 1)));
  EXPECT_TRUE(line.At(9.0).isApprox(Eigen::Vector2d(1, 2)));  // clamped to the end
  EXPECT_TRUE(line.Tangent(0.5).isApprox(Eigen::Vector2d(1, 0)));
  EXPECT_TRUE(line.Tangent(2.0).isApprox(Eigen::Vector2d(0, 1)));
}

TEST(FloorGridTest, PathToAStandPointEndsThereFromTheApproachSide) {
  const SceneModel scene = SceneModel::Parse(kTwoBoxes, "two_boxes");
  const FloorGrid grid = WalkingGrid(scene, WalkParams{}, false);
  // A stand point 0.28 m in front of the tall box's +y side, walked to from behind the box.
  const Eigen::Vector2d stand(0.0, 0.2 + 0.28), outward(0, 1);
  const std::vector<Eigen::Vector2d> path = PathToStandPoint(
      grid, WalkParams{}, Eigen::Vector2d(0.0, -1.5), stand, outward, scene.name());
  EXPECT_EQ(path.front(), Eigen::Vector2d(0.0, -1.5));
  EXPECT_EQ(path.back(), stand);
  // It comes round the box: some point is beside it (|x| beyond the margin).
  double widest = 0.0;
  for (const Eigen::Vector2d& p : path) widest = std::max(widest, std::abs(p.x()));
  EXPECT_GT(widest, 0.5 + 0.32 - 0.036);
}

TEST(FloorGridTest, PathToAStandPointThrowsWhenTheWallsCloseItIn) {
  const SceneModel scene = SceneModel::Parse(kWalls, "walls");
  const FloorGrid grid = WalkingGrid(scene, WalkParams{}, false);
  EXPECT_THAT(
      [&] {
        PathToStandPoint(grid, WalkParams{}, Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 0),
                         Eigen::Vector2d(1, 0), scene.name());
      },
      ThrowsMessage<std::runtime_error>(
          HasSubstr("no collision-free path in scene 'walls' from (0.000000, 0.000000)")));
}

}  // namespace
}  // namespace intentsim::sim::scripted
