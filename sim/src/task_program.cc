#include "intentsim/sim/task_program.h"

#include <algorithm>
#include <stdexcept>

namespace intentsim::sim {
namespace {

bool IsTableLocation(const SceneModel& scene, int location) {
  return scene.body(scene.location_bodies()[location]).surface == SurfaceKind::kTable;
}

int TableLocation(const SceneModel& scene) {
  for (int l = 0; l < static_cast<int>(scene.locations().size()); ++l) {
    if (IsTableLocation(scene, l)) return l;
  }
  throw std::invalid_argument("scene '" + scene.name() +
                              "' has no furniture with surface \"table\" holding placements; hint: "
                              "give the table's body \"surface\": \"table\"");
}

std::vector<int> ShelfLocations(const SceneModel& scene) {
  std::vector<int> out;
  for (int l = 0; l < static_cast<int>(scene.locations().size()); ++l) {
    if (!IsTableLocation(scene, l)) out.push_back(l);
  }
  return out;
}

const std::string& TypeOfGoal(const SceneModel& scene, int goal) {
  return scene.body(scene.goal_bodies()[goal]).type;
}

// A random free placement at `location` (or any of `locations`) accepting goal `goal` (its type,
// and `can_place` when given).
std::optional<int> FreePlacement(const SceneModel& scene, const SceneState& state,
                                 const std::vector<int>& locations, int goal,
                                 const PlacementFilter& can_place, std::mt19937_64& rng) {
  const std::string& type = TypeOfGoal(scene, goal);
  std::vector<int> free;
  for (int p = 0; p < static_cast<int>(scene.placements().size()); ++p) {
    const ScenePlacement& pl = scene.placements()[p];
    if (std::find(locations.begin(), locations.end(), pl.location) == locations.end()) continue;
    if (!pl.Accepts(type) || state.Occupied(p)) continue;
    if (can_place && !can_place(scene.goal_bodies()[goal], p)) continue;
    free.push_back(p);
  }
  if (free.empty()) return std::nullopt;
  return free[std::uniform_int_distribution<size_t>(0, free.size() - 1)(rng)];
}

void Move(const SceneModel& scene, int goal, int to, int task_index, SceneState* state,
          std::vector<PickPlaceAction>* out) {
  out->push_back({scene.goal_bodies()[goal], state->placement_of_goal[goal], to, task_index});
  state->placement_of_goal[goal] = to;
}

int LocationOf(const SceneModel& scene, const SceneState& state, int goal) {
  return scene.placements()[state.placement_of_goal[goal]].location;
}

}  // namespace

std::string TaskProgram::Text() const {
  switch (kind) {
    case Kind::kSetTable:
      return "Set the table for " + std::to_string(persons) +
             (persons == 1 ? " person" : " persons");
    case Kind::kClearTable:
      return "Clear table";
    case Kind::kPutOnShelf: {
      std::string list;
      for (size_t i = 0; i < objects.size(); ++i) {
        list += (i == 0 ? "" : (i + 1 == objects.size() ? " and " : ", ")) + objects[i];
      }
      return "Put " + list + " on " + location;
    }
  }
  return "";
}

SceneState SceneState::Start(const SceneModel& scene) {
  SceneState s;
  for (int b : scene.goal_bodies()) s.placement_of_goal.push_back(*scene.body(b).start_placement);
  return s;
}

bool SceneState::Occupied(int placement) const {
  return std::find(placement_of_goal.begin(), placement_of_goal.end(), placement) !=
         placement_of_goal.end();
}

std::vector<PickPlaceAction> ExpandTask(const SceneModel& scene, const TaskProgram& task,
                                        int task_index, SceneState* state, std::mt19937_64& rng,
                                        const PlacementFilter& can_place) {
  std::vector<PickPlaceAction> out;
  const int num_goals = scene.num_goals();
  if (static_cast<int>(state->placement_of_goal.size()) != num_goals) {
    throw std::invalid_argument(
        "ExpandTask: state has " + std::to_string(state->placement_of_goal.size()) +
        " goals, scene '" + scene.name() + "' has " + std::to_string(num_goals));
  }
  std::vector<int> order(num_goals);
  for (int g = 0; g < num_goals; ++g) order[g] = g;
  std::shuffle(order.begin(), order.end(), rng);

  switch (task.kind) {
    case TaskProgram::Kind::kSetTable: {
      const int table = TableLocation(scene);
      int settings = 0;
      for (const ScenePlacement& p : scene.placements()) {
        settings += p.location == table && p.Accepts("plate") ? 1 : 0;
      }
      if (task.persons < 1 || task.persons > settings) {
        throw std::invalid_argument("ExpandTask: set the table for " +
                                    std::to_string(task.persons) + " persons, but the table of '" +
                                    scene.name() + "' has " + std::to_string(settings) +
                                    " plate settings");
      }
      // Wanted per type: persons plates and cups, one of the jug and the bowl.
      const std::string centre_type =
          std::uniform_int_distribution<int>(0, 1)(rng) == 0 ? "jug" : "bowl";
      for (const std::string& type : {std::string("plate"), std::string("cup"), centre_type}) {
        const int wanted = type == centre_type ? 1 : task.persons;
        int have = 0;
        for (int g = 0; g < num_goals; ++g) {
          have += TypeOfGoal(scene, g) == type && LocationOf(scene, *state, g) == table ? 1 : 0;
        }
        for (int g : order) {
          if (have >= wanted) break;
          if (TypeOfGoal(scene, g) != type || LocationOf(scene, *state, g) == table) continue;
          const auto to = FreePlacement(scene, *state, {table}, g, can_place, rng);
          if (!to) continue;  // none free for this one (a filter may still allow the next)
          Move(scene, g, *to, task_index, state, &out);
          ++have;
        }
      }
      break;
    }
    case TaskProgram::Kind::kClearTable: {
      const int table = TableLocation(scene);
      const std::vector<int> shelves = ShelfLocations(scene);
      for (int g : order) {
        if (LocationOf(scene, *state, g) != table) continue;
        const auto to = FreePlacement(scene, *state, shelves, g, can_place, rng);
        if (to) Move(scene, g, *to, task_index, state, &out);
      }
      break;
    }
    case TaskProgram::Kind::kPutOnShelf: {
      const auto location = scene.goal_set().FindLocation(task.location);
      if (!location) {
        throw std::invalid_argument("ExpandTask: unknown location '" + task.location +
                                    "' in scene '" + scene.name() + "'");
      }
      for (const std::string& name : task.objects) {
        bool known = scene.goal_set().Find(name).has_value();
        for (int g = 0; g < num_goals && !known; ++g) known = TypeOfGoal(scene, g) == name;
        if (!known) {
          throw std::invalid_argument("ExpandTask: unknown object or type '" + name +
                                      "' in scene '" + scene.name() + "'");
        }
      }
      for (int g : order) {
        const std::string& goal_name = scene.goal_set().names[g];
        const bool listed = std::any_of(
            task.objects.begin(), task.objects.end(),
            [&](const std::string& n) { return n == goal_name || n == TypeOfGoal(scene, g); });
        if (!listed || LocationOf(scene, *state, g) == *location) continue;
        const auto to = FreePlacement(scene, *state, {*location}, g, can_place, rng);
        if (to) Move(scene, g, *to, task_index, state, &out);
      }
      break;
    }
  }
  return out;
}

std::vector<TaskProgram> RandomSessionProgram(const SceneModel& scene, int min_actions,
                                              std::mt19937_64& rng,
                                              std::vector<PickPlaceAction>* actions,
                                              const SceneState* start,
                                              const PlacementFilter& can_place) {
  if (min_actions < 1) {
    throw std::invalid_argument("RandomSessionProgram: min_actions = " +
                                std::to_string(min_actions) + ". Violated constraint: >= 1");
  }
  const int table = TableLocation(scene);
  const std::vector<int> shelves = ShelfLocations(scene);
  if (shelves.empty()) {
    throw std::invalid_argument("scene '" + scene.name() + "' has no shelf location");
  }
  int settings = 0;
  for (const ScenePlacement& p : scene.placements()) {
    settings += p.location == table && p.Accepts("plate") ? 1 : 0;
  }
  std::vector<TaskProgram> tasks;
  actions->clear();
  SceneState state = start ? *start : SceneState::Start(scene);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int empty_in_a_row = 0;
  while (static_cast<int>(actions->size()) < min_actions) {
    bool table_busy = false;
    for (int g = 0; g < scene.num_goals(); ++g) table_busy |= LocationOf(scene, state, g) == table;
    TaskProgram task;
    const double u = uni(rng);
    if (!table_busy && u < 0.75) {
      task.kind = TaskProgram::Kind::kSetTable;
      task.persons = std::uniform_int_distribution<int>(1, std::max(1, std::min(4, settings)))(rng);
    } else if (table_busy && u < 0.6) {
      task.kind = TaskProgram::Kind::kClearTable;
    } else {
      task.kind = TaskProgram::Kind::kPutOnShelf;
      task.location = scene.locations()[shelves[std::uniform_int_distribution<size_t>(
          0, shelves.size() - 1)(rng)]];
      // MoGaze-style object groups: all of a type, or two colours.
      static const char* kTypes[] = {"cup", "plate", "jug", "bowl"};
      static const char* kColours[] = {"red", "green", "blue", "pink"};
      const int pick = std::uniform_int_distribution<int>(0, 3)(rng);
      if (pick == 0) {
        task.objects = {"cup"};
      } else if (pick == 1) {
        task.objects = {"jug", "bowl"};
      } else if (pick == 2) {
        task.objects = {kTypes[std::uniform_int_distribution<int>(0, 1)(rng)]};
      } else {
        const int a = std::uniform_int_distribution<int>(0, 3)(rng);
        const int b = (a + 1 + std::uniform_int_distribution<int>(0, 2)(rng)) % 4;
        for (int g = 0; g < scene.num_goals(); ++g) {
          const std::string& colour = scene.body(scene.goal_bodies()[g]).color_name;
          if (colour == kColours[a] || colour == kColours[b]) {
            task.objects.push_back(scene.goal_set().names[g]);
          }
        }
        if (task.objects.empty()) task.objects = {"cup"};
      }
      // Keep only names the scene knows.
      std::vector<std::string> known;
      for (const std::string& n : task.objects) {
        bool ok = scene.goal_set().Find(n).has_value();
        for (int g = 0; g < scene.num_goals() && !ok; ++g) ok = TypeOfGoal(scene, g) == n;
        if (ok) known.push_back(n);
      }
      task.objects = known;
      if (task.objects.empty()) {
        if (++empty_in_a_row > 200)
          throw std::runtime_error("RandomSessionProgram: no task fits scene '" + scene.name() +
                                   "'");
        continue;
      }
    }
    std::vector<PickPlaceAction> expanded =
        ExpandTask(scene, task, static_cast<int>(tasks.size()), &state, rng, can_place);
    if (expanded.empty()) {
      if (++empty_in_a_row > 200) {
        throw std::runtime_error("RandomSessionProgram: no task moves any object in scene '" +
                                 scene.name() + "'");
      }
      continue;
    }
    empty_in_a_row = 0;
    tasks.push_back(task);
    actions->insert(actions->end(), expanded.begin(), expanded.end());
  }
  actions->resize(min_actions);
  return tasks;
}

}  // namespace intentsim::sim
