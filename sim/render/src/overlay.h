#pragma once
// Private: the 2-D overlays drawn with cairo over the GL image (score rings, target markers,
// labels, title and legend).

#include <cairo.h>

#include <Eigen/Geometry>

#include "intentsim/render/snapshot.h"

namespace intentsim::render::internal {

/// Pose of scene body `body` in the snapshot (its X_WB entry, else the scene pose).
const Eigen::Isometry3d& BodyPose(const Snapshot& snapshot, int body);
/// World bounding box of a body's shapes at pose X_WB.
Eigen::AlignedBox3d BodyBox(const sim::SceneBody& body, const Eigen::Isometry3d& X_WB);
/// Draws the overlays of `snapshot` on `cr` (the GL image already painted).
void DrawOverlays(cairo_t* cr, const Snapshot& snapshot, const RenderOptions& options);

}  // namespace intentsim::render::internal
