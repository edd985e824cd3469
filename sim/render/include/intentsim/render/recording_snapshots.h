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

/// The pose of the goggles with the human's body-frame axes (forward -Y, up +Z, left +X), world,
/// from row `index` of a recording's goggles body and the gaze calibration q_c (eye tracker ->
/// goggles body): X_WV = (p_G, R_WG R_c R_GT^T), R_GT the eye tracker's camera axes (+z forward,
/// +y down, +x right) in the body convention (sim::TrackerCalibration without a mounting error).
/// The visor then faces the eye tracker's forward axis, whatever axes the goggles body has;
/// for synthetic recordings (R_c = R_mount R_GT, R_WG the head's) it is the head's frame turned
/// by the mounting error. nullopt when the row's quaternion is zero or not finite. Throws
/// std::out_of_range on a bad index.
std::optional<Eigen::Isometry3d> GogglesPose(const sim::BodyTrajectory& goggles, int index,
                                             const Eigen::Quaterniond& calibration);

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

  /// A snapshot of the current frame. Goals the scene does not have are not drawn. The visor
  /// is drawn at GogglesPose of the recording's goggles body (kind tracker) when the recording
  /// has one and a gaze file (for the calibration), else (and on frames whose goggles row is
  /// lost) from the head's frame.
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
  int goggles_body_ = -1;                     // recording body of kind tracker, -1: none
  predictor::Frame frame_;
  int index_ = -1;
};

}  // namespace intentsim::render
