#pragma once
// Playback of a recording through the World: a FrameSource decorator that adds what the scene
// knows to each frame (the gaze ray's first hit, goal visibility).
//
// Per frame: furniture, obstacles and goals are posed from the recording's body poses (bodies
// matched by name; scene bodies the recording does not carry keep their scene pose; recorded
// bodies the scene does not know, such as the goggles, are ignored), the human from forward
// kinematics of the frame's joint values. Playback is purely kinematic (no physics step), so a
// frame depends on its index only: random access and repeated reads give identical frames.

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/world.h"

namespace intentsim::sim {

/// Settings of a WorldPlayback.
struct PlaybackOptions {
  /// Fill Frame::goal_visible (one extra ray or two per goal and frame).
  bool compute_visibility = true;
  /// Settings of the World the playback owns.
  WorldOptions world;
  /// Throws std::invalid_argument naming the violated constraint (delegates to world).
  void Validate() const;
};

/// A FrameSource that reads frames from a RecordingSource and fills Frame::gaze_hit and
/// Frame::goal_visible from a World of `scene`. Goal order and locations are the source's.
/// ReadFrame is serialised by a mutex (the World is mutable state); for parallel playback give
/// each thread its own WorldPlayback.
class WorldPlayback : public predictor::FrameSource {
 public:
  /// Keeps `source` alive; `scene` and `human` must outlive the playback. Throws
  /// std::invalid_argument on invalid options or a null source.
  WorldPlayback(std::shared_ptr<const RecordingSource> source, const SceneModel& scene,
                const PlaybackOptions& options = {},
                const HumanModel& human = HumanModel::MoGaze());
  ~WorldPlayback() override;

  std::string name() const override { return source_->name(); }
  int participant() const override { return source_->participant(); }
  int num_frames() const override { return source_->num_frames(); }
  double fps() const override { return source_->fps(); }
  bool has_gaze() const override { return source_->has_gaze(); }
  const predictor::GoalSet& goals() const override { return source_->goals(); }
  const std::vector<predictor::Segment>& segments() const override { return source_->segments(); }
  /// The source's frame plus gaze_hit (nullopt when the gaze is invalid or hits nothing) and
  /// goal_visible (one entry per source goal; false for goals the scene does not have).
  /// Throws std::out_of_range as the source does.
  void ReadFrame(int index, predictor::Frame* frame) const override;

  /// Poses the World at frame `index` (bodies and human) without reading a Frame; then
  /// world() answers queries about that frame. Throws std::out_of_range on a bad index.
  void PoseWorld(int index) const;
  /// The World as posed by the last ReadFrame or PoseWorld.
  const World& world() const { return *world_; }
  const RecordingSource& source() const { return *source_; }

 private:
  void PoseWorldLocked(int index) const;

  std::shared_ptr<const RecordingSource> source_;
  PlaybackOptions options_;
  mutable std::unique_ptr<World> world_;
  mutable HumanPose pose_;
  mutable std::vector<bool> scene_visible_;
  mutable std::mutex mutex_;
  std::vector<int> body_to_scene_;  // recording body index -> scene body index or -1
  std::vector<int> goal_to_scene_;  // source goal index -> scene goal index or -1
};

/// The first scene body the gaze ray of frame `frame` of `source` hits, in a World of `scene`
/// posed from that frame (as WorldPlayback does); nullopt when the gaze is invalid or the ray hits
/// nothing. Builds a World per call (milliseconds): for one-off queries such as `inspect`; use
/// WorldPlayback for streams. Throws std::out_of_range on a bad frame.
std::optional<predictor::GazeHit> GazeHitAtFrame(const RecordingSource& source, int frame,
                                                 const SceneModel& scene = SceneModel::Default());

}  // namespace intentsim::sim
