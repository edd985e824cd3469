#include "scripted/grasp_geometry.h"

#include <algorithm>
#include <cmath>

namespace intentsim::sim::scripted {

ObjectGeometry GeometryOf(const SceneModel& scene, int body, const GraspParams& grasp) {
  ObjectGeometry g;
  const SceneBody& b = scene.body(body);
  g.radius = scene.FootprintRadius(body);
  double lo = 1e9, hi = -1e9;
  for (const SceneShape& s : b.shapes) {
    const Eigen::Matrix3d R = b.R_LB_rest * s.X_BS.linear();
    const double cz = (b.R_LB_rest * s.X_BS.translation()).z();
    double ext;
    if (s.type == SceneShape::Type::kBox) {
      ext = 0.5 * (R.row(2).cwiseAbs().dot(s.size));
    } else {
      const double c = std::abs(R(2, 2));
      ext = c * 0.5 * s.size.y() + std::sqrt(std::max(0.0, 1.0 - c * c)) * s.size.x();
    }
    lo = std::min(lo, cz - ext);
    hi = std::max(hi, cz + ext);
  }
  g.height = hi - lo;
  g.top_grasp = g.height < grasp.top_grasp_height_m;  // plates: at the rim from above
  return g;
}

Eigen::Isometry3d NaturalHand(const GraspParams& grasp, const ObjectGeometry& g,
                              const Eigen::Vector3d& p_floor, const Eigen::Vector2d& a2,
                              bool high_grip, double tilt_rad) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a(a2.x(), a2.y(), 0.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (g.top_grasp) {
    // Fingers (-x of the wrist) along the approach, palm (z) down, at the near rim.
    X.linear() << -a, up.cross(a), -up;
    X.translation() = p_floor - a * std::max(0.0, g.radius - grasp.rim_inset_m) +
                      up * (g.height + grasp.palm_offset_m);
  } else {
    // Side grasp: fingers wrap to the left, palm normal back toward the body, thumb up and
    // leaning back by the tilt (about the finger axis: the hand's centre stays where it is).
    const Eigen::Vector3d right = a.cross(up);
    const Eigen::Vector3d thumb = std::cos(tilt_rad) * up - std::sin(tilt_rad) * a;
    X.linear() << right, thumb, right.cross(thumb);
    const double usual =
        std::clamp(grasp.grip_share * g.height, grasp.grip_min_m, grasp.grip_max_m);
    const double grip = high_grip ? std::max(usual, std::min(grasp.high_grip_max_share * g.height,
                                                             usual + grasp.high_grip_raise_m))
                                  : usual;
    X.translation() = p_floor - a * (g.radius + grasp.palm_offset_m) + up * grip;
  }
  return X;
}

Eigen::Vector3d FootprintCentre(const SceneModel& scene, int placement) {
  return scene.placements()[placement].p_WP;
}

}  // namespace intentsim::sim::scripted
