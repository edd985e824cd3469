#pragma once
// Task programs like MoGaze's instructions (set the table for 1-4 persons, clear the table, put
// given objects on a shelf) and their expansion into pick-and-place actions over the placements
// of a scene.

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {

/// One instruction given to the participant.
struct TaskProgram {
  enum class Kind {
    kSetTable,    ///< `persons` plates and cups on the table, plus the jug or the bowl
    kClearTable,  ///< every object on the table goes to a shelf
    kPutOnShelf,  ///< the listed objects go to the shelf `location`
  };
  Kind kind = Kind::kSetTable;
  int persons = 1;  ///< kSetTable: 1..4
  std::vector<std::string>
      objects;           ///< kPutOnShelf: goal names, or types ("cup") for all of a type
  std::string location;  ///< kPutOnShelf: the macro location (a shelf body name)
  /// Text of the instruction, as in MoGaze's instructions.csv ("Set the table for 2 persons").
  std::string Text() const;
};

/// One pick-and-place action: a goal moves from one placement to another.
struct PickPlaceAction {
  int body = 0;  ///< index into SceneModel::bodies() of the goal
  int from = 0;  ///< index into SceneModel::placements() where it stands
  int to = 0;    ///< index into SceneModel::placements() where it goes
  int task = 0;  ///< index of the task in the program it came from
};

/// Where each goal stands: placement index per goal (SceneModel::goal_bodies() order).
struct SceneState {
  std::vector<int> placement_of_goal;
  /// The scene's start state (every goal on its start placement).
  static SceneState Start(const SceneModel& scene);
  /// True when some goal stands on `placement`.
  bool Occupied(int placement) const;
};

/// Which placements a person may put a goal on: (goal body index, placement index) -> allowed.
/// Empty: every placement that accepts the goal's type.
using PlacementFilter = std::function<bool(int body, int placement)>;

/// Expands one task into actions from `state`, updating `state`. Free placements are chosen at
/// random from `rng` among those that accept the object's type (and that `can_place` allows);
/// objects already where the task wants them do not move. Throws std::invalid_argument when the
/// task names an unknown object or location, or asks for more persons than the table has
/// settings.
std::vector<PickPlaceAction> ExpandTask(const SceneModel& scene, const TaskProgram& task,
                                        int task_index, SceneState* state, std::mt19937_64& rng,
                                        const PlacementFilter& can_place = {});

/// A session's instructions in MoGaze style: tasks drawn at random (set the table for 1-4, clear
/// the table, put objects on a shelf) until at least `min_actions` actions result. Returns the
/// tasks; `actions` receives the expanded actions (truncated to exactly `min_actions`).
/// `start`: where the objects stand at the beginning (nullptr: SceneState::Start); `can_place`
/// as in ExpandTask.
std::vector<TaskProgram> RandomSessionProgram(const SceneModel& scene, int min_actions,
                                              std::mt19937_64& rng,
                                              std::vector<PickPlaceAction>* actions,
                                              const SceneState* start = nullptr,
                                              const PlacementFilter& can_place = {});

}  // namespace intentsim::sim
