#pragma once
// What one snapshot shows: a plain description the renderer draws without knowing where it came
// from (a recording, a simulation, a predictor or a test).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/features.h"
#include "intentsim/predictor/stream.h"
#include "intentsim/render/camera.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::render {

/// The gaze overlay: a line from the eye to what it hits first.
struct GazeOverlay {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();      ///< eye position, world, metres
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  ///< gaze direction, world, non-zero
  /// First hit of the ray, world; when nullopt the line is `miss_length` long and no hit point
  /// is drawn.
  std::optional<Eigen::Vector3d> hit_W;
  double miss_length = 3.0;  ///< metres, > 0
};

/// Everything a snapshot shows. Pointers are not owned and must outlive the Render call.
struct Snapshot {
  /// The scene to draw (required).
  const sim::SceneModel* scene = nullptr;
  /// Pose of every scene body (one per SceneModel::bodies(), same order), world; empty = the
  /// scene's own poses.
  std::vector<Eigen::Isometry3d> X_WB;

  /// The human: its model and a pose from forward kinematics; nothing drawn when `human_pose` is
  /// empty.
  const sim::HumanModel* human_model = &sim::HumanModel::MoGaze();
  std::optional<sim::HumanPose> human_pose;
  /// Pose of the eye-tracker goggles, world, with the human's body-frame axes (forward -Y, up +Z,
  /// left +X). A dark visor drawn there shows where the head faces. nullopt = the head's own frame
  /// at the model's goggles point (HumanPose::X_WGoggles). Drawn only with the human.
  std::optional<Eigen::Isometry3d> X_WGoggles;

  std::optional<GazeOverlay> gaze;

  /// One score per goal (SceneModel::goal_bodies() order) in [0, 1] (values outside are
  /// clamped for the colour scale); empty = no score rings. Each goal gets a ring coloured by
  /// its score (ScoreColour) and, with labels, its name and score.
  Eigen::VectorXd goal_scores;
  /// Index of the predicted goal (goal order): marked by an orange triangle above it.
  std::optional<int> predicted_goal;
  /// Index of the true (grasped) goal (goal order): marked by a green square around it.
  std::optional<int> true_goal;

  /// Legend lines: the predictor's name and the time to grasp (seconds, usually <= 0).
  std::string predictor_name;
  std::optional<double> time_to_grasp_sec;
  /// Free text for the top-left title (e.g. "p1_1 frame 3456").
  std::string title;

  Camera camera;
  int width_px = 640;
  int height_px = 480;
};

/// How snapshots are drawn.
struct RenderOptions {
  /// Lit, smoothly shaded surfaces. When false, every surface has exactly its rgba colour (used
  /// by pixel tests).
  bool lighting = true;
  bool draw_floor = true;
  /// Goal names and scores beside the rings, the title and the legend.
  bool draw_labels = true;
  /// Line width of the gaze line, pixels, >= 1.
  double gaze_line_width_px = 3.0;
  /// Largest accepted image side, pixels.
  int max_size_px = 8192;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Colour of the gaze line and hit point, 0..1 (cyan).
inline const Eigen::Vector3d kGazeColour(0.0, 0.85, 1.0);
/// Colour of the goggles' visor on the human's face, 0..1 (near black).
inline const Eigen::Vector3d kVisorColour(0.10, 0.11, 0.13);
/// Colour of the predicted-target marker, 0..1 (orange).
inline const Eigen::Vector3d kPredictedColour(1.0, 0.55, 0.0);
/// Colour of the true-target marker, 0..1 (green).
inline const Eigen::Vector3d kTrueColour(0.0, 0.75, 0.2);

/// The score colour scale, 0..1 per channel: dark blue (0) through teal and yellow-green to
/// yellow (1), perceptually ordered like viridis. Scores outside [0, 1] are clamped; NaN is grey.
Eigen::Vector3d ScoreColour(double score);

/// The gaze baseline's scores: goal g scores exp(-d_g / length_scale), d_g the distance from its
/// position (row g of p_WG, num_goals x 3) to the gaze ray as `rule` measures it (the line by
/// default, as `intentsim evaluate`'s gaze baseline). In (0, 1], 1 on the ray. All zero when the
/// ray is invalid. Throws std::invalid_argument when length_scale <= 0.
Eigen::VectorXd GazeBaselineScores(
    const predictor::GazeRay& gaze,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& p_WG,
    double length_scale = 0.15, predictor::RayDistance rule = predictor::RayDistance::kLine);

/// Checks a snapshot against RenderOptions. Throws std::invalid_argument with the field and
/// values, e.g. "Snapshot: width_px = 0, height_px = 480. Violated constraint: 1 <= size <= 8192".
void ValidateSnapshot(const Snapshot& snapshot, const RenderOptions& options = {});

}  // namespace intentsim::render
