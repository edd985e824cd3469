// The task program keys on the scene's attributes, not on names.
#include "intentsim/sim/task_program.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace intentsim::sim {
namespace {

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

struct Session {
  std::vector<TaskProgram> tasks;
  std::vector<PickPlaceAction> actions;
};

Session Draw(const SceneModel& scene, unsigned seed) {
  Session s;
  std::mt19937_64 rng(seed);
  s.tasks = RandomSessionProgram(scene, 60, rng, &s.actions);
  return s;
}

TEST(TaskProgramTest, RenamedObjectsAndTableWithTheSameAttributesGiveTheSameActions) {
  // No name keeps its colour word or "table": the colour groups follow color_name and the
  // table its surface.
  std::string text(SceneModel::EmbeddedText("mogaze"));
  for (const auto& [from, to] :
       std::vector<std::pair<std::string, std::string>>{{"\"cup_red\"", "\"mug_1\""},
                                                        {"\"cup_blue\"", "\"mug_2\""},
                                                        {"\"plate_red\"", "\"dish_1\""},
                                                        {"\"plate_pink\"", "\"dish_2\""},
                                                        {"\"table\"", "\"desk\""}}) {
    text = ReplaceAll(text, from, to);
  }
  text = ReplaceAll(text, R"("surface": "desk")", R"("surface": "table")");
  const SceneModel renamed = SceneModel::Parse(text, "renamed.json");
  ASSERT_TRUE(renamed.FindBody("mug_1").has_value());
  ASSERT_FALSE(renamed.FindBody("table").has_value());
  int colour_groups_with_renamed = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Session a = Draw(SceneModel::Default(), seed);
    const Session b = Draw(renamed, seed);
    ASSERT_EQ(a.actions.size(), b.actions.size()) << "seed " << seed;
    for (size_t i = 0; i < a.actions.size(); ++i) {
      EXPECT_EQ(a.actions[i].body, b.actions[i].body) << "seed " << seed << ", action " << i;
      EXPECT_EQ(a.actions[i].to, b.actions[i].to) << "seed " << seed << ", action " << i;
    }
    for (const TaskProgram& t : b.tasks) {
      colour_groups_with_renamed += std::count(t.objects.begin(), t.objects.end(), "mug_1") +
                                    std::count(t.objects.begin(), t.objects.end(), "dish_2");
    }
  }
  // The renamed objects were chosen by colour at least once (the comparison covered groups).
  EXPECT_GT(colour_groups_with_renamed, 0);
}

}  // namespace
}  // namespace intentsim::sim
