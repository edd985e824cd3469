#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Height of the lowest point of a goal standing at its start pose (cylinders with vertical axes).
double BottomZ(const SceneModel& scene, int body) {
  double bottom = 1e9;
  for (const SceneShape& s : scene.body(body).shapes) {
    const Eigen::Isometry3d X_WS = ShapeWorldPose(scene.body(body), s);
    EXPECT_EQ(s.type, SceneShape::Type::kCylinder);
    EXPECT_GT(std::abs(X_WS.linear()(2, 2)), 0.999) << scene.body(body).name << " is not upright";
    bottom = std::min(bottom, X_WS.translation().z() - 0.5 * s.size.y());
  }
  return bottom;
}

TEST(SceneModelTest, DefaultSceneIsTheMoGazeRoom) {
  const SceneModel& scene = SceneModel::Default();
  EXPECT_EQ(scene.name(), "mogaze");
  EXPECT_THAT(scene.goal_set().names,
              ::testing::ElementsAre("cup_red", "cup_green", "cup_blue", "cup_pink", "plate_red",
                                     "plate_green", "plate_blue", "plate_pink", "jug", "bowl"));
  EXPECT_THAT(scene.locations(), ::testing::ElementsAre("table", "laiva_shelf", "vesken_shelf"));
  EXPECT_EQ(scene.goal_set().locations, scene.locations());
  for (const char* name : {"red_chair", "blue_chair"}) {
    ASSERT_TRUE(scene.FindBody(name)) << name;
    EXPECT_EQ(scene.body(*scene.FindBody(name)).kind, SceneBodyKind::kObstacle);
  }
  // Participant 1 starts with every object on the LAIVA shelf.
  const int laiva = *scene.FindBody("laiva_shelf");
  for (int b : scene.goal_bodies()) {
    ASSERT_TRUE(scene.body(b).start_placement);
    EXPECT_EQ(scene.placements()[*scene.body(b).start_placement].body, laiva) << scene.body(b).name;
  }
}

TEST(SceneModelTest, SupportLevelsMatchMoGaze) {
  const SceneModel& scene = SceneModel::Default();
  std::map<std::string, std::set<long>> levels_mm;
  for (const ScenePlacement& p : scene.placements()) {
    levels_mm[scene.locations()[p.location]].insert(std::lround(p.p_WP.z() * 1000.0));
  }
  EXPECT_THAT(levels_mm["laiva_shelf"], ::testing::ElementsAre(480, 830, 1185, 1535));
  EXPECT_THAT(levels_mm["vesken_shelf"], ::testing::ElementsAre(635, 930));
  EXPECT_THAT(levels_mm["table"], ::testing::ElementsAre(712));
}

TEST(SceneModelTest, GoalsStandOnTheirStartPlacement) {
  const SceneModel& scene = SceneModel::Default();
  for (int b : scene.goal_bodies()) {
    const ScenePlacement& p = scene.placements()[*scene.body(b).start_placement];
    EXPECT_NEAR(BottomZ(scene, b), p.p_WP.z(), 1e-9) << scene.body(b).name;
    EXPECT_NEAR((scene.body(b).X_WB.translation() - p.p_WP).head<2>().norm(), 0.0, 1e-9);
  }
  // cup_red: centre origin, 8 cm tall, on the top board at 1.535 m.
  const int cup = *scene.FindBody("cup_red");
  EXPECT_NEAR(scene.body(cup).X_WB.translation().z(), 1.535 + 0.04, 1e-6);
}

TEST(SceneModelTest, BowlStandsWithItsYAxisUp) {
  const SceneModel& scene = SceneModel::Default();
  const SceneBody& bowl = scene.body(*scene.FindBody("bowl"));
  EXPECT_GT(bowl.X_WB.linear().col(1).z(), 0.999);
}

TEST(SceneModelTest, TwoTablesSceneHasFourteenGoalsAndFourLocations) {
  const SceneModel& scene = SceneModel::Embedded("two_tables");
  EXPECT_EQ(scene.num_goals(), 14);
  EXPECT_THAT(scene.locations(),
              ::testing::ElementsAre("table", "table_2", "laiva_shelf", "vesken_shelf"));
  std::set<int> starts;
  for (int b : scene.goal_bodies()) starts.insert(*scene.body(b).start_placement);
  EXPECT_EQ(starts.size(), 14u);
}

TEST(SceneModelTest, FileOnDiskEqualsEmbeddedScene) {
  const SceneModel loaded = SceneModel::Load(INTENTSIM_SOURCE_DIR "/scenes/mogaze.json");
  const SceneModel& embedded = SceneModel::Default();
  ASSERT_EQ(loaded.num_bodies(), embedded.num_bodies());
  for (int b = 0; b < loaded.num_bodies(); ++b) {
    EXPECT_EQ(loaded.body(b).name, embedded.body(b).name);
    EXPECT_TRUE(loaded.body(b).X_WB.isApprox(embedded.body(b).X_WB));
  }
  EXPECT_EQ(loaded.placements().size(), embedded.placements().size());
}

TEST(SceneModelTest, EmbeddedRejectsUnknownName) {
  EXPECT_THAT(
      [] { SceneModel::Embedded("kitchen"); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("embedded scenes: mogaze, two_tables")));
}

TEST(SceneModelTest, LoadReportsUnreadableFile) {
  EXPECT_THAT([] { SceneModel::Load("/nonexistent/room.json"); },
              ThrowsMessage<std::runtime_error>(
                  HasSubstr("scene /nonexistent/room.json: cannot open file")));
}

// A small valid scene: a 1 m table (top at 0.75 m) with a low shelf board above one end,
// two placements and one cup.
const char* const kSmallScene = R"({
  "name": "small",
  "bodies": [
    {"name": "table", "kind": "furniture", "surface": "table", "xyz": [0, 0, 0.75],
     "shapes": [
       {"type": "box", "size": [1.0, 1.0, 0.02], "xyz": [0, 0, -0.01], "support": true},
       {"type": "box", "size": [0.3, 1.0, 0.02], "xyz": [0.35, 0, 0.06]}
     ]},
    {"name": "cup", "kind": "goal", "type": "cup", "mass": 0.2, "start": "p1",
     "shapes": [{"type": "cylinder", "radius": 0.04, "length": 0.08}]}
  ],
  "placements": [
    {"name": "p1", "location": "table", "xyz": [-0.2, 0, 0], "radius": 0.05, "accepts": ["cup"]},
    {"name": "p2", "location": "table", "xyz": [0.0, 0, 0], "radius": 0.05, "accepts": ["cup"]}
  ]
})";

std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void ExpectRejected(const std::string& text, const std::string& message) {
  EXPECT_THAT([&] { SceneModel::Parse(text, "bad.json"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(message)));
}

TEST(SceneModelTest, SmallSceneIsValid) {
  const SceneModel scene = SceneModel::Parse(kSmallScene, "small.json");
  EXPECT_EQ(scene.num_goals(), 1);
  EXPECT_NEAR(scene.body(1).X_WB.translation().z(), 0.79, 1e-9);
}

TEST(SceneModelTest, RejectsUnknownField) {
  ExpectRejected(
      Edit(kSmallScene, R"("support": true)", R"("support": true, "colour": [1, 0, 0, 1])"),
      "scene bad.json: bodies[0] 'table'.shapes[0]: unknown field 'colour' (known "
      "fields: type, size, xyz, rpy_deg, color, support)");
  ExpectRejected(Edit(kSmallScene, R"("name": "small")", R"("name": "small", "gravity": 9.8)"),
                 "scene bad.json: (top level): unknown field 'gravity'");
}

TEST(SceneModelTest, RejectsMissingSize) {
  ExpectRejected(Edit(kSmallScene, R"("size": [0.3, 1.0, 0.02], )", ""),
                 "scene bad.json: bodies[0] 'table'.shapes[1]: missing field 'size' (a box needs "
                 "size [x, y, z], metres)");
  ExpectRejected(Edit(kSmallScene, R"("radius": 0.04, )", ""),
                 "scene bad.json: bodies[1] 'cup'.shapes[0]: missing field 'radius'");
}

TEST(SceneModelTest, RejectsPlacementInTheAir) {
  ExpectRejected(Edit(kSmallScene, R"("xyz": [0.0, 0, 0])", R"("xyz": [0.0, 0, 0.3])"),
                 "scene bad.json: placements[1] 'p2'.xyz: in the air: no support surface of "
                 "'table' under (0, 0, 0.3) (body frame); support tops at z = 0");
  ExpectRejected(Edit(kSmallScene, R"("xyz": [0.0, 0, 0])", R"("xyz": [0.7, 0, 0])"),
                 "placements[1] 'p2'.xyz: in the air");
}

TEST(SceneModelTest, RejectsObjectInsideFurniture) {
  // p2 at x = 0.3 is under the low board (bottom 5 cm above the top); an 8 cm cup cannot stand.
  const std::string text = Edit(Edit(kSmallScene, R"("xyz": [0.0, 0, 0])", R"("xyz": [0.3, 0, 0])"),
                                R"("start": "p1")", R"("start": "p2")");
  ExpectRejected(text,
                 "scene bad.json: bodies[1] 'cup'.start: standing on 'p2' it is inside 'table' "
                 "(shapes[1]) by 0.03 m");
}

TEST(SceneModelTest, RejectsOverlappingPlacements) {
  ExpectRejected(Edit(kSmallScene, R"("xyz": [0.0, 0, 0])", R"("xyz": [-0.12, 0, 0])"),
                 "scene bad.json: placements[1] 'p2': overlaps placements[0] 'p1': centres 0.08 m "
                 "apart, radii 0.05 + 0.05");
}

TEST(SceneModelTest, RejectsDuplicateNames) {
  ExpectRejected(Edit(kSmallScene, R"("name": "cup")", R"("name": "table")"),
                 "scene bad.json: bodies[1] 'table'.name: duplicate body name 'table'");
  ExpectRejected(Edit(kSmallScene, R"("name": "p2")", R"("name": "p1")"),
                 "scene bad.json: placements[1] 'p1'.name: duplicate placement name 'p1'");
}

TEST(SceneModelTest, RejectsBadStartPlacements) {
  ExpectRejected(Edit(kSmallScene, R"("start": "p1")", R"("start": "p9")"),
                 "scene bad.json: bodies[1] 'cup'.start: unknown placement 'p9'");
  ExpectRejected(Edit(kSmallScene, R"("radius": 0.04, )", R"("radius": 0.09, )"),
                 "bodies[1] 'cup'.start: footprint radius 0.09 m does not fit placement 'p1' "
                 "(radius 0.05 m)");
  ExpectRejected(Edit(kSmallScene, R"("type": "cup", )", R"("type": "jug", )"),
                 "bodies[1] 'cup'.start: placement 'p1' does not accept type 'jug'");
}

TEST(SceneModelTest, RejectsMalformedValues) {
  ExpectRejected(Edit(kSmallScene, R"("kind": "goal")", R"("kind": "prop")"),
                 "bodies[1] 'cup'.kind: kind 'prop' unknown; expected furniture, goal or obstacle");
  ExpectRejected(Edit(kSmallScene, R"("mass": 0.2)", R"("mass": -1)"),
                 "bodies[1] 'cup'.mass: expected a positive number (kilograms)");
  ExpectRejected(
      Edit(kSmallScene, R"("location": "table", "xyz": [0.0)", R"("location": "cup", "xyz": [0.0)"),
      "placements[1] 'p2'.location: 'cup' is not a furniture body (furniture: table)");
  ExpectRejected("{\"name\": ", "scene bad.json: (file): not valid JSON");
}

TEST(SceneModelTest, SurfaceAndOpenContainerAreRead) {
  const SceneModel& mogaze = SceneModel::Default();
  EXPECT_EQ(mogaze.body(*mogaze.FindBody("table")).surface, SurfaceKind::kTable);
  EXPECT_EQ(mogaze.body(*mogaze.FindBody("laiva_shelf")).surface, SurfaceKind::kShelf);
  EXPECT_EQ(mogaze.body(*mogaze.FindBody("red_chair")).surface, std::nullopt);
  EXPECT_TRUE(mogaze.body(*mogaze.FindBody("jug")).open_container);
  EXPECT_TRUE(mogaze.body(*mogaze.FindBody("bowl")).open_container);
  EXPECT_FALSE(mogaze.body(*mogaze.FindBody("cup_red")).open_container);
  // open_container defaults to false.
  EXPECT_FALSE(SceneModel::Parse(kSmallScene, "small.json").body(1).open_container);
  const SceneModel open = SceneModel::Parse(
      Edit(kSmallScene, R"("mass": 0.2)", R"("mass": 0.2, "open_container": true)"), "open.json");
  EXPECT_TRUE(open.body(1).open_container);
}

TEST(SceneModelTest, RejectsMissingOrBadSurface) {
  ExpectRejected(Edit(kSmallScene, R"("surface": "table", )", ""),
                 "scene bad.json: bodies[0] 'table'.surface: missing field 'surface' (the body "
                 "holds placements): expected \"table\" or \"shelf\"; hint: \"table\" is reached "
                 "from any side");
  ExpectRejected(Edit(kSmallScene, R"("surface": "table")", R"("surface": "desk")"),
                 "scene bad.json: bodies[0] 'table'.surface: expected \"table\" or \"shelf\", got "
                 "\"desk\"; hint: ");
  ExpectRejected(Edit(kSmallScene, R"("surface": "table")", R"("surface": 1)"),
                 "bodies[0] 'table'.surface: expected \"table\" or \"shelf\", got 1; hint: ");
  ExpectRejected(Edit(kSmallScene, R"("mass": 0.2)", R"("mass": 0.2, "surface": "table")"),
                 "bodies[1] 'cup': unknown field 'surface'");
}

TEST(SceneModelTest, ColorNameIsReadAndChecked) {
  const SceneModel& mogaze = SceneModel::Default();
  EXPECT_EQ(mogaze.body(*mogaze.FindBody("plate_pink")).color_name, "pink");
  EXPECT_EQ(mogaze.body(*mogaze.FindBody("jug")).color_name, "");
  ExpectRejected(Edit(kSmallScene, R"("mass": 0.2)", R"("mass": 0.2, "color_name": 3)"),
                 "scene bad.json: bodies[1] 'cup'.color_name: expected a colour word such as "
                 "\"red\", got 3; hint: the task program's colour groups (red, green, blue, pink) "
                 "match it");
  ExpectRejected(Edit(kSmallScene, R"("mass": 0.2)", R"("mass": 0.2, "color_name": "")"),
                 "bodies[1] 'cup'.color_name: expected a colour word");
}

TEST(SceneModelTest, RejectsNonBooleanOpenContainer) {
  ExpectRejected(Edit(kSmallScene, R"("mass": 0.2)", R"("mass": 0.2, "open_container": "yes")"),
                 "scene bad.json: bodies[1] 'cup'.open_container: expected true or false, got "
                 "\"yes\"; hint: true for an open container (a jug, a bowl), carried more slowly");
  ExpectRejected(Edit(kSmallScene, R"("surface": "table", )",
                      R"("surface": "table", "open_container": true, )"),
                 "bodies[0] 'table': unknown field 'open_container'");
}

// Found by scene_fuzz: a number beyond double made the JSON library throw out_of_range, which
// escaped as something other than std::invalid_argument.
TEST(SceneModelTest, RejectsNumberBeyondDouble) {
  ExpectRejected(Edit(kSmallScene, R"("radius": 0.04)", R"("radius": 0.1e30803)"),
                 "scene bad.json: (file): not valid JSON");
}

}  // namespace
}  // namespace intentsim::sim
