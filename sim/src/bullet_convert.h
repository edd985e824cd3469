#pragma once
// The one place where Bullet's math types meet Eigen (private to intentsim::sim).

#include <btBulletDynamicsCommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace intentsim::sim::bullet {

inline btVector3 ToBt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}

inline Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

inline btMatrix3x3 ToBt(const Eigen::Matrix3d& R) {
  return btMatrix3x3(static_cast<btScalar>(R(0, 0)), static_cast<btScalar>(R(0, 1)),
                     static_cast<btScalar>(R(0, 2)), static_cast<btScalar>(R(1, 0)),
                     static_cast<btScalar>(R(1, 1)), static_cast<btScalar>(R(1, 2)),
                     static_cast<btScalar>(R(2, 0)), static_cast<btScalar>(R(2, 1)),
                     static_cast<btScalar>(R(2, 2)));
}

inline Eigen::Matrix3d ToEigen(const btMatrix3x3& R) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = R[r][c];
  }
  return out;
}

inline btTransform ToBt(const Eigen::Isometry3d& X) {
  return btTransform(ToBt(Eigen::Matrix3d(X.linear())), ToBt(Eigen::Vector3d(X.translation())));
}

inline Eigen::Isometry3d ToEigen(const btTransform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = ToEigen(X.getBasis());
  out.translation() = ToEigen(X.getOrigin());
  return out;
}

}  // namespace intentsim::sim::bullet
