#include "intentsim/render/recording_snapshots.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "intentsim/sim/gaze_model.h"
#include "intentsim/sim/recording.h"

namespace intentsim::render {
namespace {

Eigen::Vector3d ParseTriple(const std::string& text, const std::string& whole) {
  std::stringstream in(text);
  std::string part;
  Eigen::Vector3d v;
  int i = 0;
  while (std::getline(in, part, ',')) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = std::string::npos;
    }
    if (i >= 3 || used != part.size()) {
      i = 4;
      break;
    }
    v[i++] = x;
  }
  if (i != 3) {
    throw std::invalid_argument("--camera '" + whole +
                                "' is not overview, eye, top or x,y,z:tx,ty,tz (metres); hint: "
                                "--camera 2,-1,2.2:0,0.8,0.8");
  }
  return v;
}

sim::PlaybackOptions Playback(bool visibility) {
  sim::PlaybackOptions o;
  o.compute_visibility = visibility;
  return o;
}

}  // namespace

Camera ParseCamera(const std::string& spec, const sim::SceneModel& scene,
                   const predictor::Frame& frame) {
  if (spec == "overview") return OverviewCamera(scene);
  if (spec == "top") return TopCamera(scene);
  if (spec == "eye") {
    // Along the gaze when it is valid, else along the head's forward axis (-y of its frame).
    const Eigen::Isometry3d& X_WH = frame.pose(predictor::TrackedJoint::kHead);
    const Eigen::Vector3d p_WE =
        frame.gaze.valid ? frame.gaze.origin_W : Eigen::Vector3d(X_WH.translation());
    const Eigen::Vector3d v_W =
        frame.gaze.valid ? frame.gaze.direction_W : Eigen::Vector3d(-X_WH.linear().col(1));
    return EyeCamera(p_WE, v_W);
  }
  const auto colon = spec.find(':');
  if (colon == std::string::npos) ParseTriple("", spec);  // throws the format message
  Camera camera = LookAtCamera(ParseTriple(spec.substr(0, colon), spec),
                               ParseTriple(spec.substr(colon + 1), spec));
  camera.Validate();
  return camera;
}

std::optional<Eigen::Isometry3d> GogglesPose(const sim::BodyTrajectory& goggles, int index,
                                             const Eigen::Quaterniond& calibration) {
  if (index < 0 || index >= goggles.rows()) {
    throw std::out_of_range("GogglesPose: frame " + std::to_string(index) + " outside [0, " +
                            std::to_string(goggles.rows()) + ") of the goggles poses");
  }
  const Eigen::Quaterniond q_WG = sim::QuaternionFromRow(goggles, index);
  const double norm = q_WG.coeffs().norm();
  if (!(norm > 0.0) || !std::isfinite(norm) || !goggles.row(index).head<3>().allFinite()) {
    return std::nullopt;
  }
  static const Eigen::Matrix3d R_GT =
      sim::TrackerCalibration(Eigen::Vector3d::Zero()).toRotationMatrix();
  Eigen::Isometry3d X_WV = Eigen::Isometry3d::Identity();
  X_WV.linear() = q_WG.normalized().toRotationMatrix() *
                  calibration.normalized().toRotationMatrix() * R_GT.transpose();
  X_WV.translation() = goggles.row(index).head<3>().transpose();
  return X_WV;
}

RecordingSnapshots::RecordingSnapshots(std::shared_ptr<const sim::RecordingSource> source,
                                       const sim::SceneModel& scene, bool compute_visibility)
    : source_(std::move(source)),
      scene_(scene),
      playback_(source_, scene, Playback(compute_visibility)),
      frame_(predictor::MakeFrame(source_->goals())) {
  const predictor::GoalSet& goals = source_->goals();
  to_scene_.resize(goals.size());
  for (int g = 0; g < goals.size(); ++g) to_scene_[g] = scene.goal_set().Find(goals.names[g]);
  const sim::Recording& rec = source_->recording();
  for (size_t b = 0; b < rec.bodies.size() && rec.gaze; ++b) {
    if (rec.bodies[b].kind == sim::BodyKind::kTracker) goggles_body_ = static_cast<int>(b);
  }
}

const predictor::Frame& RecordingSnapshots::Read(int index) {
  playback_.ReadFrame(index, &frame_);
  index_ = index;
  return frame_;
}

Snapshot RecordingSnapshots::Make(const FrameAnnotation& a, const Camera& camera, int width_px,
                                  int height_px) const {
  if (index_ < 0) throw std::logic_error("RecordingSnapshots::Make before Read");
  Snapshot s;
  s.scene = &scene_;
  s.X_WB.resize(scene_.num_bodies());
  for (int b = 0; b < scene_.num_bodies(); ++b) s.X_WB[b] = playback_.world().BodyPose(b);
  sim::HumanPose pose;
  source_->Pose(index_, &pose);
  s.human_pose = pose;
  if (goggles_body_ >= 0) {
    const sim::Recording& rec = source_->recording();
    s.X_WGoggles = GogglesPose(rec.bodies[goggles_body_].poses, index_, rec.gaze->calibration);
  }
  if (frame_.gaze.valid) {
    GazeOverlay gaze;
    gaze.origin_W = frame_.gaze.origin_W;
    gaze.direction_W = frame_.gaze.direction_W;
    if (frame_.gaze_hit) gaze.hit_W = frame_.gaze_hit->point_W;
    s.gaze = gaze;
  }
  if (a.scores.size() > 0) {
    if (a.scores.size() != static_cast<Eigen::Index>(to_scene_.size())) {
      throw std::invalid_argument("FrameAnnotation: " + std::to_string(a.scores.size()) +
                                  " scores for " + std::to_string(to_scene_.size()) + " goals");
    }
    s.goal_scores = Eigen::VectorXd::Zero(scene_.num_goals());
    for (size_t g = 0; g < to_scene_.size(); ++g) {
      if (to_scene_[g]) s.goal_scores[*to_scene_[g]] = a.scores[g];
    }
  }
  if (a.predicted_goal) s.predicted_goal = to_scene_.at(*a.predicted_goal);
  if (a.pick) {
    s.true_goal = to_scene_.at(a.pick->goal);
    s.time_to_grasp_sec = predictor::FramesToSeconds(index_ - a.pick->grasp, source_->fps());
  }
  s.predictor_name = a.predictor_name;
  s.title = source_->name() + " frame " + std::to_string(index_);
  s.camera = camera;
  s.width_px = width_px;
  s.height_px = height_px;
  return s;
}

FrameAnnotation RecordingSnapshots::GazeBaseline(
    const std::optional<predictor::PickSegment>& pick) const {
  FrameAnnotation a;
  a.scores = GazeBaselineScores(frame_.gaze, frame_.p_WG);
  if (frame_.gaze.valid && a.scores.size() > 0) {
    Eigen::Index best = 0;
    a.scores.maxCoeff(&best);
    a.predicted_goal = static_cast<int>(best);
  }
  a.pick = pick;
  a.predictor_name = "gaze (distance to the gaze ray)";
  return a;
}

}  // namespace intentsim::render
