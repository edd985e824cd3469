#pragma once
// The mutable physical world of a scene (Bullet inside, Eigen outside): furniture and obstacles
// as static shapes, goal objects as rigid bodies, the human's links as kinematic bodies posed
// from forward kinematics. Fixed-step stepping; ray casts, goal visibility and contacts.
//
// Frames: world frame W, z up, metres, seconds. Scene body indices are those of
// SceneModel::bodies(); human links are indexed by joint (HumanJoint).
//
// Shapes: boxes and cylinders exactly as in the scene file (cups and the jug are cylinders, plates
// thin cylinders, the bowl a cylinder); human links use HumanModel's LinkShapes (spheres,
// cylinders, boxes) at their X_JS poses.
//
// A World is not thread-safe, its const queries included (they keep caches); give each thread its
// own (they share the immutable models).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {

/// Settings of a World.
struct WorldOptions {
  /// Fixed physics step, seconds (Bullet steps at exactly this step, never a variable one).
  double time_step_sec = 1.0 / 240.0;
  /// Gravity in world, m/s^2.
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// Length of gaze rays, metres.
  double gaze_ray_length = 10.0;
  /// Coulomb friction coefficient of every contact (objects, furniture, human links).
  double friction = 0.8;
  /// A released object is at rest when its linear speed is below this (m/s) ...
  double rest_linear_speed = 0.01;
  /// ... and its angular speed below this (rad/s).
  double rest_angular_speed = 0.1;
  /// A released goal that stays below both rest thresholds for this long is put to sleep: Bullet
  /// no longer simulates it or its contacts until something moving touches it, so resting
  /// objects cost nothing and do not drift. Seconds; 0 = never (Bullet's own 2 s rule applies).
  double sleep_after_rest_sec = 0.1;
  /// When true, the kinematic human links push released objects during Step(); when false the
  /// human passes through them (contacts are still reported by the contact queries).
  bool human_pushes_objects = false;

  /// Throws std::invalid_argument naming the violated constraint, e.g.
  /// "WorldOptions::time_step_sec = 0. Violated constraint: time_step_sec > 0".
  void Validate() const;
};

/// The first thing a ray hits.
struct RayHit {
  /// Index into SceneModel::bodies() of the body hit, or -1 when a human link was hit.
  int body = -1;
  /// Joint index (HumanJoint) of the human link hit, or -1 when a scene body was hit.
  int human_joint = -1;
  /// Name of what was hit: the scene body name, or "human/<joint name>" for a human link.
  /// Points into storage owned by the World (valid while it lives).
  std::string_view name;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();    ///< hit point in world, metres
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< surface normal at the hit, unit
  double distance = 0.0;                                ///< from the ray origin, metres
};

/// Which bodies a ray can hit.
enum class RayFilter {
  kSceneOnly,   ///< furniture, obstacles and goals; the human's own links are transparent
  kEverything,  ///< scene bodies and human links
};

/// One contact between a human link and a scene body (the deepest point of that pair).
struct Contact {
  int body = -1;         ///< index into SceneModel::bodies()
  int human_joint = -1;  ///< joint index (HumanJoint) of the human link
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< on the scene body's surface, world
  /// Penetration depth, metres, >= 0 (0 = the surfaces touch).
  double penetration = 0.0;
};

/// The Bullet world of one scene and one human.
class World {
 public:
  /// Builds the world: every scene body at its scene pose, goals at their start placements and at
  /// rest, the human absent until the first SetHumanPose. Keeps references to `scene` and
  /// `human`, which must outlive the World. Throws std::invalid_argument on invalid options.
  explicit World(const SceneModel& scene, const HumanModel& human = HumanModel::MoGaze(),
                 const WorldOptions& options = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const SceneModel& scene() const;
  const HumanModel& human_model() const;
  const WorldOptions& options() const;

  /// Back to the state right after construction (time 0, goals at their start placements).
  void Reset();
  /// Simulated time since construction or Reset, seconds (steps * time_step_sec).
  double time_sec() const;
  /// Number of fixed steps taken since construction or Reset.
  std::int64_t step_count() const;

  /// Poses every human link from forward kinematics (link pose = X_WJ * X_JS per shape).
  /// No allocation.
  void SetHumanPose(const HumanPose& pose);
  /// True once SetHumanPose was called (after construction or Reset).
  bool has_human() const;
  /// World pose of the collision body of human joint `joint` (the joint frame X_WJ it was last
  /// posed at). Throws std::out_of_range when the joint has no shapes or is out of range.
  Eigen::Isometry3d HumanLinkPose(int joint) const;

  /// Sets the pose of scene body `body`. Furniture and obstacles move as static shapes; a goal
  /// becomes held: kinematic at this pose with zero velocity until Release. No allocation.
  /// Throws std::out_of_range on a bad index.
  void SetBodyPose(int body, const Eigen::Isometry3d& X_WB);
  /// Current pose of scene body `body`.
  Eigen::Isometry3d BodyPose(int body) const;
  /// Lets a held goal go: it becomes a dynamic rigid body with zero velocity. Throws
  /// std::invalid_argument when `body` is not a goal.
  void Release(int body);
  /// True while goal `body` is held (after SetBodyPose, before Release).
  bool IsHeld(int body) const;
  /// Puts goal `body` on placement `placement` (SceneModel::PoseAtPlacement) and releases it.
  void PlaceAt(int body, int placement);
  /// Linear velocity of a goal's origin, world, m/s (zero for static and held bodies).
  Eigen::Vector3d LinearVelocity(int body) const;
  /// Angular velocity of a goal, world, rad/s.
  Eigen::Vector3d AngularVelocity(int body) const;
  /// True when goal `body` is held, or released and slower than the rest thresholds.
  bool IsAtRest(int body) const;
  /// True when goal `body` is released and asleep (WorldOptions::sleep_after_rest_sec).
  bool IsAsleep(int body) const;

  /// Advances the simulation by one fixed step.
  void Step();
  /// Advances by round(duration_sec / time_step_sec) fixed steps. Throws std::invalid_argument
  /// when duration_sec is negative.
  void Advance(double duration_sec);

  /// First hit of the ray from p_W along v_W (need not be unit; must be non-zero) within
  /// max_distance metres; nullopt when it hits nothing. No allocation.
  std::optional<RayHit> CastRay(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                                double max_distance,
                                RayFilter filter = RayFilter::kSceneOnly) const;
  /// First scene body hit by a gaze ray (options().gaze_ray_length long). The person's own links
  /// never count, although the ray starts inside the head. nullopt when the ray is invalid or
  /// hits nothing.
  std::optional<RayHit> CastGazeRay(const predictor::GazeRay& gaze) const;

  /// Centre of goal `goal` (index into SceneModel::goal_bodies()) in world: the centre of its
  /// shapes' bounding box at the current pose.
  Eigen::Vector3d GoalCentre(int goal) const;
  /// For each goal (goal order), whether it is visible from the eye at p_WE: a ray from the eye
  /// to the goal's centre, or to a point just below its top, reaches the goal before any other
  /// scene body. The person's own links do not occlude. `visible` is resized to num_goals (no
  /// allocation once sized).
  void GoalVisibility(const Eigen::Vector3d& p_WE, std::vector<bool>* visible) const;

  /// Contacts of the two hands (lWrist, rWrist links) with goal objects, one per touching pair,
  /// the deepest point. Replaces the contents of `contacts`. Empty before SetHumanPose.
  void HandObjectContacts(std::vector<Contact>* contacts) const;
  /// Contacts of any human link with furniture and obstacles, one per touching pair; only the
  /// links of `joints` when that is not empty. Replaces the contents of `contacts`. A link's
  /// contacts are kept until it or the furniture moves, so asking again is cheap.
  void HumanFurnitureContacts(std::vector<Contact>* contacts,
                              std::span<const int> joints = {}) const;
  /// The deepest penetration of any human link (of `joints` when that is not empty) into
  /// furniture or obstacles, 0 when none: the largest HumanFurnitureContacts penetration. Once
  /// the deepest so far reaches `enough`, the remaining links are not checked and that depth
  /// (>= enough) is returned.
  double HumanFurniturePenetration(double enough = std::numeric_limits<double>::infinity(),
                                   std::span<const int> joints = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace intentsim::sim
