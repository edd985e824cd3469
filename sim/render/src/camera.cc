#include "intentsim/render/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "angles.h"

namespace intentsim::render {
namespace {

using sim::kPi;

std::string Num(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

std::string Vec(const Eigen::Vector3d& v) {
  return "(" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + ")";
}

// Corners of a box or cylinder shape in world (a cylinder by its bounding box).
void ExtendBox(const Eigen::Isometry3d& X_WS, const Eigen::Vector3d& half,
               Eigen::AlignedBox3d* box) {
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector3d c((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                      (i & 4) ? half.z() : -half.z());
    box->extend(X_WS * c);
  }
}

}  // namespace

void Camera::Validate() const {
  if (!p_WC.allFinite() || !p_WT.allFinite() || !up_W.allFinite()) {
    throw std::invalid_argument("Camera: position " + Vec(p_WC) + ", target " + Vec(p_WT) +
                                " and up " + Vec(up_W) + " must be finite");
  }
  if (!(fov_y_deg > 0.0 && fov_y_deg < 170.0)) {
    throw std::invalid_argument("Camera::fov_y_deg = " + Num(fov_y_deg) +
                                ". Violated constraint: 0 < fov_y_deg < 170");
  }
  if (!(near > 0.0 && far > near)) {
    throw std::invalid_argument("Camera::near = " + Num(near) + ", far = " + Num(far) +
                                ". Violated constraint: 0 < near < far");
  }
  const Eigen::Vector3d forward = p_WT - p_WC;
  if (forward.norm() < 1e-9) {
    throw std::invalid_argument("Camera: position and target are the same point " + Vec(p_WC) +
                                "; look at a different point");
  }
  if (up_W.norm() < 1e-9 || forward.normalized().cross(up_W.normalized()).norm() < 1e-6) {
    throw std::invalid_argument("Camera: up_W " + Vec(up_W) +
                                " is zero or parallel to the view direction " +
                                Vec(forward.normalized()) + "; choose another up_W");
  }
}

Eigen::Isometry3d Camera::X_CW() const {
  // Columns of R_WC: camera x (right), y (up), z (backwards) in world.
  const Eigen::Vector3d z_W = (p_WC - p_WT).normalized();
  const Eigen::Vector3d x_W = up_W.cross(z_W).normalized();
  const Eigen::Vector3d y_W = z_W.cross(x_W);
  Eigen::Matrix3d R_WC;
  R_WC << x_W, y_W, z_W;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R_WC;
  X_WC.translation() = p_WC;
  return X_WC.inverse();
}

Eigen::Matrix4d Camera::Projection(double aspect) const {
  // gluPerspective.
  const double f = 1.0 / std::tan(0.5 * fov_y_deg * kPi / 180.0);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (far + near) / (near - far);
  P(2, 3) = 2.0 * far * near / (near - far);
  P(3, 2) = -1.0;
  return P;
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& p_W, int width_px,
                                               int height_px) const {
  const Eigen::Vector3d p_C = X_CW() * p_W;
  if (-p_C.z() < near || -p_C.z() > far) return std::nullopt;
  const Eigen::Vector4d clip =
      Projection(static_cast<double>(width_px) / height_px) * p_C.homogeneous();
  const double x_ndc = clip.x() / clip.w();
  const double y_ndc = clip.y() / clip.w();
  return Eigen::Vector2d(0.5 * (x_ndc + 1.0) * width_px, 0.5 * (1.0 - y_ndc) * height_px);
}

Camera LookAtCamera(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_WT, double fov_y_deg) {
  Camera camera;
  camera.p_WC = p_WC;
  camera.p_WT = p_WT;
  camera.fov_y_deg = fov_y_deg;
  const Eigen::Vector3d forward = p_WT - p_WC;
  if (forward.norm() > 1e-9 && forward.normalized().cross(Eigen::Vector3d::UnitZ()).norm() < 1e-3) {
    camera.up_W = Eigen::Vector3d::UnitY();
  }
  return camera;
}

Eigen::AlignedBox3d SceneBounds(const sim::SceneModel& scene) {
  Eigen::AlignedBox3d box;
  for (const sim::SceneBody& body : scene.bodies()) {
    for (const sim::SceneShape& shape : body.shapes) {
      const Eigen::Vector3d half =
          shape.type == sim::SceneShape::Type::kBox
              ? Eigen::Vector3d(0.5 * shape.size)
              : Eigen::Vector3d(shape.size.x(), shape.size.x(), 0.5 * shape.size.y());
      ExtendBox(sim::ShapeWorldPose(body, shape), half, &box);
    }
  }
  if (box.isEmpty()) box.extend(Eigen::Vector3d::Zero());
  return box;
}

Camera OverviewCamera(const sim::SceneModel& scene) {
  const Eigen::AlignedBox3d box = SceneBounds(scene);
  const Eigen::Vector3d centre = box.center();
  const double radius = 0.5 * box.diagonal().norm();
  Camera camera =
      LookAtCamera(Eigen::Vector3d(centre.x() + 1.15 * radius, centre.y() - 1.3 * radius, 0.0) +
                       Eigen::Vector3d(0.0, 0.0, box.max().z() + 1.1 * radius),
                   Eigen::Vector3d(centre.x(), centre.y(), 0.35 * box.max().z()), 45.0);
  return camera;
}

Camera TopCamera(const sim::SceneModel& scene) {
  const Eigen::AlignedBox3d box = SceneBounds(scene);
  const Eigen::Vector3d centre = box.center();
  const double half_extent = 0.5 * std::max(box.sizes().x(), box.sizes().y()) + 0.3;
  Camera camera;
  camera.fov_y_deg = 40.0;
  const double height = half_extent / std::tan(0.5 * camera.fov_y_deg * kPi / 180.0);
  camera.p_WT = Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  camera.p_WC = camera.p_WT + Eigen::Vector3d(0.0, 0.0, box.max().z() + height);
  camera.up_W = Eigen::Vector3d::UnitY();
  camera.far = camera.p_WC.z() + 5.0;
  return camera;
}

Camera EyeCamera(const Eigen::Vector3d& p_WE, const Eigen::Vector3d& v_W, double fov_y_deg) {
  if (!v_W.allFinite() || v_W.norm() < 1e-9) {
    throw std::invalid_argument("EyeCamera: view direction " + Vec(v_W) +
                                " must be finite and non-zero");
  }
  Camera camera = LookAtCamera(p_WE, p_WE + v_W.normalized(), fov_y_deg);
  camera.near = 0.03;
  return camera;
}

}  // namespace intentsim::render
