#pragma once
// Snapshots of a recording's frames: the scene posed from the recording's body poses, the human
// from forward kinematics, the gaze line to its first hit, and given goal scores. Used by
// `intentsim render` and `intentsim demo`.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/render/snapshot.h"
#include "intentsim/sim/playback.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::render {

/// The room overview, top view or the person's own view ("overview", "top", "eye": along the gaze
/// when valid, else the head's forward axis), or "x,y,z:tx,ty,tz" (position and look-at, world,
/// metres). Throws std::invalid_argument on another text.
Camera ParseCamera(const std::string& spec, const sim::SceneModel& scene,
                   const predictor::Frame& frame);

/// What a snapshot shows besides the recording: the predictor's view of the frame.
struct FrameAnnotation {
  /// One score per source goal (RecordingSource::goals() order) in [0, 1]; empty = no rings.
  Eigen::VectorXd scores;
  std::optional<int> predicted_goal;           ///< source goal index
  std::optional<predictor::PickSegment> pick;  ///< the approach the frame lies in (true goal)
  std::string predictor_name;
};

/// Reads frames of one recording through a WorldPlayback and turns them into Snapshots.
class RecordingSnapshots {
 public:
  /// `scene` must outlive this object. Throws as WorldPlayback does.
  RecordingSnapshots(std::shared_ptr<const sim::RecordingSource> source,
                     const sim::SceneModel& scene, bool compute_visibility = false);

  /// Reads frame `index` (with the gaze hit); the frame stays current until the next Read.
  /// Throws std::out_of_range on a bad index.
  const predictor::Frame& Read(int index);
  const predictor::Frame& frame() const { return frame_; }

  /// A snapshot of the current frame. Goals the scene does not have are not drawn.
  Snapshot Make(const FrameAnnotation& annotation, const Camera& camera, int width_px,
                int height_px) const;

  /// The gaze baseline's annotation of the current frame: scores from the distance of each goal
  /// to the gaze ray, predicted goal = the nearest (none when the gaze is invalid).
  FrameAnnotation GazeBaseline(const std::optional<predictor::PickSegment>& pick) const;

  const sim::RecordingSource& source() const { return *source_; }
  const sim::SceneModel& scene() const { return scene_; }

 private:
  std::shared_ptr<const sim::RecordingSource> source_;
  const sim::SceneModel& scene_;
  sim::WorldPlayback playback_;
  std::vector<std::optional<int>> to_scene_;  // source goal -> scene goal
  predictor::Frame frame_;
  int index_ = -1;
};

}  // namespace intentsim::render
