#pragma once
// How the scripted human's right hand takes an object (private to intentsim::sim): the object's
// size, the natural hand pose of a side or top grasp, and the distances of the hand and arm
// around a grasp (the elbow postures the guarded movements try: scripted/variants.h).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim::scripted {

/// The size of a goal object at rest and how it is grasped.
struct ObjectGeometry {
  double radius = 0.05;    ///< horizontal footprint radius, metres
  double height = 0.1;     ///< vertical extent at rest, metres
  bool top_grasp = false;  ///< low objects (plates) are picked at the rim from above
};

/// The geometry of scene body `body` (a goal) in its rest orientation.
ObjectGeometry GeometryOf(const SceneModel& scene, int body, const GraspParams& grasp);

/// The natural right-hand pose (rWrist frame, hand centre) in world for an object standing with
/// its footprint centre at p_floor (on the support surface), approached along the horizontal
/// unit direction `a2`. `high_grip`: a side grasp takes the object up to 3 cm higher, nearer
/// its top (near high boards, StandSiteParams::high_board_z_m: the forearm passes over the
/// board's front edge instead of through it). `tilt_rad`: a side grasp's hand plane leans back this
/// much from the vertical (MotionParams::side_grasp_tilt_deg).
Eigen::Isometry3d NaturalHand(const GraspParams& grasp, const ObjectGeometry& g,
                              const Eigen::Vector3d& p_floor, const Eigen::Vector2d& a2,
                              bool high_grip, double tilt_rad);

/// Footprint centre of an object on placement `placement`: PoseAtPlacement puts the object's
/// lowest point on the placement point p_WP.
Eigen::Vector3d FootprintCentre(const SceneModel& scene, int placement);

/// The right shoulder is this far right of the base centre (MoGaze p1_1 skeleton), metres.
inline constexpr double kShoulderOffset = 0.17;
/// After a grasp or a release the hand is first drawn back this far along the approach, metres.
inline constexpr double kDrawBack = 0.28;

}  // namespace intentsim::sim::scripted
