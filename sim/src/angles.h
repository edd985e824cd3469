#pragma once
// Angles and horizontal directions shared by the sources of intentsim::sim (private): pi and
// degrees, wrapping, the facing of the MoGaze base (forward = -Y_B, left = +X_B), and the slerp
// of two unit vectors.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace intentsim::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

/// `a` wrapped into [-pi, pi], radians.
inline double WrapAngle(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

/// Yaw of the MoGaze base whose forward (-Y_B) points along the horizontal `dir`, radians.
inline double YawFacing(const Eigen::Vector2d& dir) { return std::atan2(dir.x(), -dir.y()); }

/// The horizontal forward direction (-Y_B, unit) of a base with this yaw.
inline Eigen::Vector2d Forward(double yaw) {
  return Eigen::Vector2d(std::sin(yaw), -std::cos(yaw));
}

/// `f` turned 90 degrees to the left (counter-clockwise seen from above).
inline Eigen::Vector2d LeftOf(const Eigen::Vector2d& f) { return Eigen::Vector2d(-f.y(), f.x()); }

/// Spherical interpolation from the unit vector `a` (s = 0) to the unit vector `b` (s = 1);
/// `b` when they coincide, the normalised lerp when they are opposite.
inline Eigen::Vector3d Slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle < 1e-9) return b;
  const double sn = std::sin(angle);
  if (sn < 1e-9) return (a * (1.0 - s) + b * s).normalized();
  return (a * std::sin((1.0 - s) * angle) + b * std::sin(s * angle)) / sn;
}

}  // namespace intentsim::sim
