#pragma once
// The immutable scene: furniture, obstacles, the goal objects and the discrete placements where
// goal objects may stand. Built from a scene file (JSON, schema in docs/scenes.md); the MoGaze
// room (scenes/mogaze.json) is embedded in the binary as SceneModel::Default().
//
// Frames: world frame W of the MoGaze motion capture, z up, metres. Every body B has a pose X_WB;
// its shapes S are fixed in the body frame (X_BS), so a shape's world pose is X_WB * X_BS. Body
// frames follow MoGaze's tracked rigid bodies (table origin on the top face, shelves at their
// centre, chairs and bowl with +y up), so poses from a recording apply directly.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "intentsim/predictor/stream.h"

namespace intentsim::sim {

/// A primitive collision and drawing shape of a scene body.
struct SceneShape {
  enum class Type { kBox, kCylinder };
  Type type = Type::kBox;
  /// Box: full extents (x, y, z). Cylinder: (radius, length along the shape's local z, 0).
  /// The same convention as LinkShape of the human model. Metres.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// Shape pose in its body frame.
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  /// Colour, red, green, blue, alpha in [0, 1].
  Eigen::Vector4d rgba = Eigen::Vector4d::Ones();
  /// True when the top face of this box is a support surface (a table top, a shelf board)
  /// on which placements may stand. Only boxes whose local z is world up can be supports.
  bool support = false;
};

/// What a body is for.
enum class SceneBodyKind {
  kFurniture,  ///< static; holds placements and is a macro location when it does
  kGoal,       ///< a pickable object the predictors choose among
  kObstacle,   ///< static, holds no placements (chairs)
};

/// Name of a body kind as in scene files: "furniture", "goal", "obstacle".
std::string_view SceneBodyKindName(SceneBodyKind kind);

/// What the support surfaces of a furniture body holding placements are; it decides how a person
/// stands at it and what the tasks do with it.
enum class SurfaceKind {
  kTable,  ///< a free-standing top, reached from any side; the surface a table is set on
  kShelf,  ///< boards reached from the front (the body's local y toward the room); storage
};

/// Name of a surface kind as in scene files: "table", "shelf".
std::string_view SurfaceKindName(SurfaceKind kind);

/// One body of the scene.
struct SceneBody {
  std::string name;  ///< unique, e.g. "laiva_shelf", "cup_red"
  SceneBodyKind kind = SceneBodyKind::kFurniture;
  /// Object type of a goal ("cup", "plate", "jug", "bowl", ...), matched against
  /// ScenePlacement::accepts; for furniture and obstacles a free descriptive word.
  std::string type;
  /// Furniture and obstacles: their pose in the scene. Goals: the pose standing on their start
  /// placement (see SceneModel::PoseAtPlacement).
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  /// At least one shape, in the body frame.
  std::vector<SceneShape> shapes;
  /// Goals: mass in kilograms (> 0). Zero for furniture and obstacles (static).
  double mass = 0.0;
  /// Goals: the body orientation relative to the location's frame when the object stands on a
  /// placement (e.g. the MoGaze bowl stands with its +y up). Identity for the others.
  Eigen::Matrix3d R_LB_rest = Eigen::Matrix3d::Identity();
  /// Goals: index into SceneModel::placements() of the start placement.
  std::optional<int> start_placement;
  /// Furniture holding placements: the kind of its support surfaces (scene field `surface`,
  /// required there). Nullopt for other bodies.
  std::optional<SurfaceKind> surface;
  /// Goals: an open container (a jug, a bowl: scene field `open_container`, default false),
  /// carried at MotionParams::carry_speed_factor times the walking speed.
  bool open_container = false;
  /// Goals: the colour word the task program's colour groups use ("put the red and the blue
  /// objects on the shelf"; scene field `color_name`). Empty when not given: in no colour group.
  std::string color_name;
};

/// A discrete place where a goal object may stand: a table setting or a shelf slot.
struct ScenePlacement {
  std::string name;  ///< unique, e.g. "laiva_shelf_l2_left"
  /// Index into SceneModel::locations() (the macro location, a furniture body name).
  int location = 0;
  /// Index into SceneModel::bodies() of the furniture body the placement belongs to.
  int body = 0;
  /// The point on the support surface under the object's centre, in world. Metres.
  Eigen::Vector3d p_WP = Eigen::Vector3d::Zero();
  /// The same point in the frame of its furniture body (as written in the scene file).
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
  /// Radius of the footprint the placement reserves, metres. Objects placed here must have a
  /// footprint no larger (within 5 mm); placements on one surface must not overlap.
  double radius = 0.0;
  /// Object types that may stand here (SceneBody::type of goals).
  std::vector<std::string> accepts;

  /// True when `type` is in accepts.
  bool Accepts(std::string_view type) const;
};

/// The immutable scene. Cheap to copy; share it by const reference.
class SceneModel {
 public:
  /// Parses and validates a scene description (JSON, docs/scenes.md). `where` names the source in
  /// error messages (usually the file path). Throws std::invalid_argument with the source, the
  /// field (e.g. "bodies[3] 'cup_red'.shapes[0].size") and the reason on unknown fields, missing
  /// or malformed values, duplicate names, placements not on a support surface ("in the air"),
  /// overlapping placements, and goal objects whose start placement puts them inside furniture.
  static SceneModel Parse(std::string_view json_text, const std::string& where);
  /// Reads and parses a scene file. Throws std::runtime_error when the file cannot be read, and
  /// std::invalid_argument as Parse does.
  static SceneModel Load(const std::string& path);
  /// The MoGaze room embedded in the binary (a copy of scenes/mogaze.json).
  static const SceneModel& Default();
  /// A scene embedded in the binary by name: "mogaze" or "two_tables". Throws
  /// std::invalid_argument naming the known scenes for any other name.
  static const SceneModel& Embedded(std::string_view name);
  /// Names of the embedded scenes.
  static std::vector<std::string> EmbeddedNames();
  /// The file text of an embedded scene (for hashing it into manifests). Throws
  /// std::invalid_argument as Embedded does.
  static std::string_view EmbeddedText(std::string_view name);

  /// Scene name (the file's "name" field).
  const std::string& name() const { return name_; }
  /// Free text from the file's "description" field.
  const std::string& description() const { return description_; }

  /// All bodies in file order.
  const std::vector<SceneBody>& bodies() const { return bodies_; }
  const SceneBody& body(int i) const { return bodies_.at(i); }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  /// Index of the body called `name`, or nullopt.
  std::optional<int> FindBody(std::string_view name) const;

  /// Body indices of the goals, in goal order (the order of goal_set().names).
  const std::vector<int>& goal_bodies() const { return goal_bodies_; }
  int num_goals() const { return static_cast<int>(goal_bodies_.size()); }
  /// Macro locations: names of the furniture bodies that hold placements, in body order.
  const std::vector<std::string>& locations() const { return locations_; }
  /// Body index of each macro location (same order as locations()).
  const std::vector<int>& location_bodies() const { return location_bodies_; }
  /// Goal names and macro locations as the predictor sees them.
  const predictor::GoalSet& goal_set() const { return goal_set_; }

  /// All placements in file order.
  const std::vector<ScenePlacement>& placements() const { return placements_; }
  /// Index of the placement called `name`, or nullopt.
  std::optional<int> FindPlacement(std::string_view name) const;

  /// World pose of goal body `body` standing on placement `placement`: oriented like the
  /// placement's furniture (yaw) times the body's rest rotation, its lowest point on p_WP.
  /// Throws std::invalid_argument when `body` is not a goal or an index is out of range.
  Eigen::Isometry3d PoseAtPlacement(int body, int placement) const;
  /// Radius of a body's footprint about its origin when standing at rest (horizontal extent of
  /// its shapes), metres.
  double FootprintRadius(int body) const;

 private:
  friend class SceneParser;
  std::string name_;
  std::string description_;
  std::vector<SceneBody> bodies_;
  std::vector<int> goal_bodies_;
  std::vector<std::string> locations_;
  std::vector<int> location_bodies_;
  std::vector<ScenePlacement> placements_;
  predictor::GoalSet goal_set_;
};

/// World pose of shape `shape` of body `body` at the scene pose: X_WB * X_BS.
inline Eigen::Isometry3d ShapeWorldPose(const SceneBody& body, const SceneShape& shape) {
  return body.X_WB * shape.X_BS;
}

}  // namespace intentsim::sim
