#pragma once
// Where the scripted human stands to take an object from a placement or put it on one (private
// to intentsim::sim): the side of the furniture, the stand point, the grasp direction and the
// trunk posture from which the right hand reaches without the body entering the furniture
// (checked in the planning world), and whether a person can use a high board at all.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <tuple>

#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"
#include "scripted/floor_grid.h"
#include "scripted/planning_world.h"

namespace intentsim::sim::scripted {

/// Where the person stands to handle an object at a placement.
struct Site {
  Eigen::Vector2d base = Eigen::Vector2d::Zero();   ///< stand point of the base, world
  Eigen::Vector2d outward = Eigen::Vector2d(0, 1);  ///< unit, from the furniture into the room
  double yaw = 0.0;                                 ///< facing the furniture, radians
  double lean = 0.0, crouch = 0.0;                  ///< trunk posture (radians, metres)
  Eigen::Isometry3d X_WHand = Eigen::Isometry3d::Identity();  ///< the grasp or place hand pose
  int elbow = 0;  ///< index into kElbowVariants_B of the posture that keeps the arm clear
  bool reachable = true;
  double depth = 0.0;  ///< deepest penetration into furniture of the grasp posture, metres
};

/// A side of a furniture body to stand at.
struct FurnitureSide {
  Eigen::Vector2d outward;  ///< unit outward normal, world
  double edge = 0.0;        ///< distance from the placement point to that edge, metres (>= 0)
};

/// The right hand's pose in world for a grasp approached along a horizontal unit direction.
using HandPoseFn = std::function<Eigen::Isometry3d(const Eigen::Vector2d& approach)>;

/// The stand point search of one participant in one scene. Draws random numbers only in Find
/// (the lateral offset), from the stream it is given.
class StandSiteSearch {
 public:
  /// `grid` (the walking grid, for the room behind a stand point) and `planning` are used, not
  /// owned.
  StandSiteSearch(const SceneModel& scene, const ParticipantParams& participant,
                  const FloorGrid& grid, PlanningWorld* planning);

  /// The mean position of the scene's location bodies, world (floor).
  const Eigen::Vector2d& room_centre() const { return room_centre_; }

  /// The side of the furniture under `placement` to stand at. Shelves: their open side (local
  /// +y toward the room). Tables: the edge nearest the placement, avoiding sides where another
  /// body leaves no room to stand and step back; with `toward`, sides facing that point score
  /// up to StandSiteParams::toward_side_weight_m of edge distance more (people reach across from
  /// the side they arrive at).
  FurnitureSide ChooseSide(int placement, std::optional<Eigen::Vector2d> toward = {}) const;

  /// The site from which the hand reaches `hand_of(approach)` at `placement` for a person now
  /// at `p_W_person`: at a table the side facing the person first, then (when no stand point
  /// there keeps the body within 5 mm of the furniture) the side nearest the placement, the
  /// better of the two kept (a reachable one first, then the shallower). Draws the preferred
  /// lateral offset from `rng` (MotionParams::stand_lateral_sd_m).
  Site Find(int placement, const HandPoseFn& hand_of, const Eigen::Vector2d& p_W_person,
            std::mt19937_64* rng);

  /// The search at one side: lateral offsets (`lateral_share` of the shoulder-aligned one
  /// first), grasp directions turned by 0, +-40 and +-80 degrees about the vertical, crouches
  /// and squats, the stand point moved closer in 4 cm steps, the trunk leaning forward in steps
  /// of 5 degrees, until the IK reaches and the grasp, pre-grasp and draw-back postures keep
  /// the body within 5 mm of the furniture; else the least deep; unreachable when none reaches.
  Site FindAt(int placement, const HandPoseFn& hand_of, const FurnitureSide& side,
              double lateral_share);

  /// Whether this person can put `body` on `placement` and take it from there with the body
  /// within StandSiteParams::clean_depth_m (2 cm) of the furniture: true for supports up to
  /// StandSiteParams::high_board_z_m; above, FindAt decides (with the shoulder-aligned lateral
  /// offset in place of the random one, so no random numbers are drawn). Searched once for each
  /// (object geometry, placement).
  bool CanPlace(int body, int placement);

  /// How far to step back from a stand point at furniture `body` along `outward`: up to 0.3 m,
  /// less where the floor behind is within the hard margin of another body (a chair), metres.
  double StepBack(const Eigen::Vector2d& stand, const Eigen::Vector2d& outward, int body) const;

 private:
  // The preferred lateral offset of the stand point, as a share of the shoulder-aligned one.
  double DrawLateral(std::mt19937_64* rng) const;

  const SceneModel& scene_;
  const ParticipantParams& p_;
  const MotionParams& m_;
  const StandSiteParams& site_;
  const FloorGrid& grid_;
  PlanningWorld* planning_;
  Eigen::Vector2d room_centre_;
  // CanPlace's answers by (footprint radius, height, top grasp, placement).
  std::map<std::tuple<double, double, bool, int>, bool> can_place_;
};

}  // namespace intentsim::sim::scripted
