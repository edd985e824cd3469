#include "intentsim/sim/playback.h"

#include <stdexcept>

namespace intentsim::sim {
namespace {

// Recording body index -> scene body index (or -1), matched by name.
std::vector<int> MatchBodies(const Recording& recording, const SceneModel& scene) {
  std::vector<int> out(recording.bodies.size(), -1);
  for (size_t b = 0; b < recording.bodies.size(); ++b) {
    out[b] = scene.FindBody(recording.bodies[b].name).value_or(-1);
  }
  return out;
}

// Poses the scene bodies the recording carries (finite rows only) and the human.
void PoseFromRecording(const RecordingSource& source, const std::vector<int>& body_to_scene,
                       int index, HumanPose* pose, World* world) {
  const Recording& recording = source.recording();
  for (size_t b = 0; b < body_to_scene.size(); ++b) {
    if (body_to_scene[b] < 0) continue;
    const BodyTrajectory& poses = recording.bodies[b].poses;
    if (index >= poses.rows() || !poses.row(index).allFinite()) continue;
    world->SetBodyPose(body_to_scene[b], PoseFromRow(poses, index));
  }
  source.Pose(index, pose);
  world->SetHumanPose(*pose);
}

}  // namespace

void PlaybackOptions::Validate() const { world.Validate(); }

WorldPlayback::WorldPlayback(std::shared_ptr<const RecordingSource> source, const SceneModel& scene,
                             const PlaybackOptions& options, const HumanModel& human)
    : source_(std::move(source)), options_(options) {
  if (!source_) throw std::invalid_argument("WorldPlayback: source is null");
  options_.Validate();
  world_ = std::make_unique<World>(scene, human, options_.world);
  body_to_scene_ = MatchBodies(source_->recording(), scene);
  const predictor::GoalSet& goals = source_->goals();
  goal_to_scene_.assign(goals.size(), -1);
  for (int g = 0; g < goals.size(); ++g) {
    const std::optional<int> found = scene.goal_set().Find(goals.names[g]);
    if (found) goal_to_scene_[g] = *found;
  }
  scene_visible_.assign(scene.num_goals(), false);
}

WorldPlayback::~WorldPlayback() = default;

void WorldPlayback::PoseWorldLocked(int index) const {
  if (index < 0 || index >= num_frames()) {
    throw std::out_of_range("WorldPlayback: frame " + std::to_string(index) + " outside [0, " +
                            std::to_string(num_frames()) + ") of " + source_->name());
  }
  PoseFromRecording(*source_, body_to_scene_, index, &pose_, world_.get());
}

void WorldPlayback::PoseWorld(int index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  PoseWorldLocked(index);
}

void WorldPlayback::ReadFrame(int index, predictor::Frame* frame) const {
  std::lock_guard<std::mutex> lock(mutex_);
  source_->ReadFrame(index, frame);
  PoseWorldLocked(index);
  frame->gaze_hit.reset();
  if (const std::optional<RayHit> hit = world_->CastGazeRay(frame->gaze)) {
    predictor::GazeHit& out = frame->gaze_hit.emplace();
    out.body.assign(hit->name.data(), hit->name.size());
    out.point_W = hit->point_W;
    out.distance = hit->distance;
  }
  frame->goal_visible.assign(goal_to_scene_.size(), false);
  if (options_.compute_visibility && frame->gaze.valid) {
    world_->GoalVisibility(frame->gaze.origin_W, &scene_visible_);
    for (size_t g = 0; g < goal_to_scene_.size(); ++g) {
      if (goal_to_scene_[g] >= 0) frame->goal_visible[g] = scene_visible_[goal_to_scene_[g]];
    }
  }
}

std::optional<predictor::GazeHit> GazeHitAtFrame(const RecordingSource& source, int frame,
                                                 const SceneModel& scene) {
  if (frame < 0 || frame >= source.num_frames()) {
    throw std::out_of_range("GazeHitAtFrame: frame " + std::to_string(frame) + " outside [0, " +
                            std::to_string(source.num_frames()) + ") of " + source.name());
  }
  World world(scene, source.model());
  HumanPose pose;
  PoseFromRecording(source, MatchBodies(source.recording(), scene), frame, &pose, &world);
  predictor::Frame f = predictor::MakeFrame(source.goals());
  source.ReadFrame(frame, &f);
  const std::optional<RayHit> hit = world.CastGazeRay(f.gaze);
  if (!hit) return std::nullopt;
  return predictor::GazeHit{std::string(hit->name), hit->point_W, hit->distance};
}

}  // namespace intentsim::sim
