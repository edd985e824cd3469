#pragma once
// Pinhole cameras for snapshots: a position, a point looked at, an up direction and a vertical
// field of view. The same matrices drive OpenGL and Project(), so a test can find where a world
// point lands in the image.
//
// Frames: world frame W (z up, metres). Camera frame C: OpenGL convention, x right, y up, looking
// along -z. Pixels: x to the right, y down, origin at the top-left corner of the image; pixel
// (i, j) covers [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "intentsim/sim/scene_model.h"

namespace intentsim::render {

/// A perspective camera.
struct Camera {
  Eigen::Vector3d p_WC = Eigen::Vector3d(3.0, -3.0, 2.5);  ///< camera position, world, metres
  Eigen::Vector3d p_WT = Eigen::Vector3d::Zero();          ///< point looked at, world, metres
  Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();         ///< up direction, world (any length)
  double fov_y_deg = 50.0;  ///< vertical field of view, degrees, in (0, 170)
  double near = 0.05;       ///< near clipping distance, metres, > 0
  double far = 40.0;        ///< far clipping distance, metres, > near

  /// Throws std::invalid_argument naming the violated constraint, e.g.
  /// "Camera::fov_y_deg = 0. Violated constraint: 0 < fov_y_deg < 170", or when the camera looks
  /// at its own position or along up_W.
  void Validate() const;

  /// World-to-camera transform (OpenGL's modelview of the world), X_CW.
  Eigen::Isometry3d X_CW() const;
  /// OpenGL projection matrix for an image of this aspect ratio (width / height).
  Eigen::Matrix4d Projection(double aspect) const;
  /// Pixel coordinates (x right, y down, top-left origin) of world point p_W in a width_px x
  /// height_px image; nullopt when the point is behind the camera or outside the near/far range.
  /// The result may lie outside the image.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_W, int width_px,
                                         int height_px) const;
};

/// A camera at p_WC looking at p_WT, up = world z (world y when looking straight up or down).
Camera LookAtCamera(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_WT,
                    double fov_y_deg = 50.0);
/// The room seen from a high corner: the whole scene (its bodies' bounding box) in view.
Camera OverviewCamera(const sim::SceneModel& scene);
/// The room seen from straight above, world +y up in the image, the whole scene in view.
Camera TopCamera(const sim::SceneModel& scene);
/// The person's own view: from the eye p_WE along the gaze or head direction v_W (non-zero),
/// with a wide field of view. Throws std::invalid_argument when v_W is zero or not finite.
Camera EyeCamera(const Eigen::Vector3d& p_WE, const Eigen::Vector3d& v_W, double fov_y_deg = 75.0);

/// Axis-aligned bounding box of all shapes of a scene at its scene poses, world, metres.
Eigen::AlignedBox3d SceneBounds(const sim::SceneModel& scene);

}  // namespace intentsim::render
