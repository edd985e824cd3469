#include "intentsim/render/snapshot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace intentsim::render {
namespace {

std::string Num(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

}  // namespace

void RenderOptions::Validate() const {
  if (!(gaze_line_width_px >= 1.0 && gaze_line_width_px <= 32.0)) {
    throw std::invalid_argument("RenderOptions::gaze_line_width_px = " + Num(gaze_line_width_px) +
                                ". Violated constraint: 1 <= gaze_line_width_px <= 32");
  }
  if (max_size_px < 1 || max_size_px > 16384) {
    throw std::invalid_argument("RenderOptions::max_size_px = " + std::to_string(max_size_px) +
                                ". Violated constraint: 1 <= max_size_px <= 16384");
  }
}

Eigen::Vector3d ScoreColour(double score) {
  if (std::isnan(score)) return Eigen::Vector3d(0.5, 0.5, 0.5);
  // Five samples of matplotlib's viridis, linearly interpolated.
  static const std::array<Eigen::Vector3d, 5> kStops = {
      Eigen::Vector3d(0.267, 0.005, 0.329), Eigen::Vector3d(0.229, 0.322, 0.546),
      Eigen::Vector3d(0.128, 0.567, 0.551), Eigen::Vector3d(0.369, 0.789, 0.383),
      Eigen::Vector3d(0.993, 0.906, 0.144)};
  const double s = std::clamp(score, 0.0, 1.0) * (kStops.size() - 1);
  const int i = std::min(static_cast<int>(s), static_cast<int>(kStops.size()) - 2);
  const double f = s - i;
  return (1.0 - f) * kStops[i] + f * kStops[i + 1];
}

Eigen::VectorXd GazeBaselineScores(
    const predictor::GazeRay& gaze,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3>>& p_WG, double length_scale,
    predictor::RayDistance rule) {
  if (!(length_scale > 0.0)) {
    throw std::invalid_argument("GazeBaselineScores: length_scale = " + Num(length_scale) +
                                ". Violated constraint: length_scale > 0");
  }
  Eigen::VectorXd scores = Eigen::VectorXd::Zero(p_WG.rows());
  if (!gaze.valid || gaze.direction_W.norm() < 1e-12) return scores;
  const Eigen::Vector3d v = gaze.direction_W.normalized();
  for (int g = 0; g < p_WG.rows(); ++g) {
    const double d = predictor::RayDistanceTo(rule, p_WG.row(g).transpose(), gaze.origin_W, v);
    scores[g] = std::exp(-d / length_scale);
  }
  return scores;
}

void ValidateSnapshot(const Snapshot& s, const RenderOptions& options) {
  if (s.scene == nullptr) {
    throw std::invalid_argument(
        "Snapshot: scene is null; set it to the scene to draw, e.g. &SceneModel::Default()");
  }
  if (s.width_px < 1 || s.height_px < 1 || s.width_px > options.max_size_px ||
      s.height_px > options.max_size_px) {
    throw std::invalid_argument("Snapshot: width_px = " + std::to_string(s.width_px) +
                                ", height_px = " + std::to_string(s.height_px) +
                                ". Violated constraint: 1 <= width_px, height_px <= " +
                                std::to_string(options.max_size_px));
  }
  const sim::SceneModel& scene = *s.scene;
  if (!s.X_WB.empty() && static_cast<int>(s.X_WB.size()) != scene.num_bodies()) {
    throw std::invalid_argument("Snapshot: X_WB has " + std::to_string(s.X_WB.size()) +
                                " poses, the scene '" + scene.name() + "' has " +
                                std::to_string(scene.num_bodies()) +
                                " bodies; give one pose per body or none");
  }
  for (size_t i = 0; i < s.X_WB.size(); ++i) {
    if (!s.X_WB[i].matrix().allFinite()) {
      throw std::invalid_argument("Snapshot: X_WB[" + std::to_string(i) + "] (body '" +
                                  scene.body(static_cast<int>(i)).name + "') is not finite");
    }
  }
  if (s.goal_scores.size() != 0 && s.goal_scores.size() != scene.num_goals()) {
    throw std::invalid_argument("Snapshot: goal_scores has " +
                                std::to_string(s.goal_scores.size()) + " values, the scene '" +
                                scene.name() + "' has " + std::to_string(scene.num_goals()) +
                                " goals");
  }
  for (const auto& [field, goal] :
       {std::pair{"predicted_goal", s.predicted_goal}, std::pair{"true_goal", s.true_goal}}) {
    if (goal && (*goal < 0 || *goal >= scene.num_goals())) {
      throw std::invalid_argument(
          std::string("Snapshot: ") + field + " = " + std::to_string(*goal) + " is outside [0, " +
          std::to_string(scene.num_goals()) + ") of scene '" + scene.name() + "'");
    }
  }
  if (s.human_pose && s.human_model == nullptr) {
    throw std::invalid_argument("Snapshot: human_pose is set but human_model is null");
  }
  if (s.X_WGoggles) {
    const Eigen::Matrix3d& R = s.X_WGoggles->linear();
    if (!s.X_WGoggles->matrix().allFinite() ||
        !((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6)) {
      throw std::invalid_argument(
          "Snapshot: X_WGoggles must be finite with an orthonormal rotation (a pose of the "
          "goggles in world); hint: leave it empty to draw the visor from the head's frame");
    }
  }
  if (s.gaze) {
    if (!s.gaze->origin_W.allFinite() || !s.gaze->direction_W.allFinite() ||
        s.gaze->direction_W.norm() < 1e-12) {
      throw std::invalid_argument(
          "Snapshot: gaze origin and direction must be finite and the direction non-zero");
    }
    if (!(s.gaze->miss_length > 0.0)) {
      throw std::invalid_argument("Snapshot: gaze miss_length = " + Num(s.gaze->miss_length) +
                                  ". Violated constraint: miss_length > 0");
    }
  }
  s.camera.Validate();
}

}  // namespace intentsim::render
