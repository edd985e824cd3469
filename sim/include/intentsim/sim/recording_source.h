#pragma once
// A recording in memory as a predictor FrameSource (forward kinematics per frame), and opening
// recordings from files as such sources.

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/human_model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::sim {

/// A FrameSource over a recording in memory: forward kinematics for the joints, the world gaze
/// ray from the goggles pose, the calibration and the gaze vector, object positions per frame.
class RecordingSource : public predictor::FrameSource {
 public:
  struct Options {
    /// When true, direction = normalize(R_g R_c g - p) as humoro draws it; otherwise the exact
    /// normalize(R_g R_c g). They agree when |g| is large (synthetic files use |g| ~ 1000).
    bool humoro_gaze_direction = false;
    double min_gaze_confidence = 0.6;
  };

  /// Goals: the bodies whose kind is kGoal, in body order; locations: the kLocation bodies.
  explicit RecordingSource(std::shared_ptr<const Recording> recording,
                           const HumanModel& model = HumanModel::MoGaze());
  RecordingSource(std::shared_ptr<const Recording> recording, Options options,
                  const HumanModel& model = HumanModel::MoGaze());

  std::string name() const override { return recording_->name; }
  int participant() const override { return recording_->participant; }
  int num_frames() const override { return recording_->num_frames(); }
  /// True when the recording has gaze and a goggles body (kind tracker) to place it: gaze without
  /// the goggles pose gives no ray, so such a recording counts as one without gaze.
  bool has_gaze() const override { return gaze_problem().empty(); }
  /// Why the gaze is unusable ("no gaze file", "no goggles body ..."); empty when has_gaze().
  std::string gaze_problem() const;
  const predictor::GoalSet& goals() const override { return goals_; }
  const std::vector<predictor::Segment>& segments() const override { return recording_->segments; }
  void ReadFrame(int index, predictor::Frame* frame) const override;

  /// FK of frame `index` (all 21 joints and derived points).
  void Pose(int index, HumanPose* pose) const;
  /// The macro location (index into goals().locations) nearest to goal `goal` at frame `index`.
  int LocationOf(int goal, int index) const;
  const Recording& recording() const { return *recording_; }
  const HumanModel& model() const { return model_; }

 private:
  std::shared_ptr<const Recording> recording_;
  Options options_;
  const HumanModel& model_;
  predictor::GoalSet goals_;
  std::vector<int> goal_bodies_;      // index into recording_->bodies per goal
  std::vector<int> location_bodies_;  // index into recording_->bodies per location
  int goggles_body_ = -1;
};

/// A FrameSource over a recording on disk that holds only a window of its frames in memory: the
/// window of `window_frames` frames (aligned to multiples of it) that holds the frame asked for
/// is read when a frame outside the current one is asked for (RecordingReader). Its frames are
/// exactly those of RecordingSource over ReadRecording, so evaluations over either agree bit for
/// bit; reading frames in order (as evaluation and training do) reads each window once.
/// ReadFrame is thread-safe (windows are swapped under a lock), but meant for one thread.
class StreamedRecordingSource : public predictor::FrameSource {
 public:
  /// A window of 4096 frames is about 6 MB for a MoGaze recording (66 joint values, 16 bodies,
  /// gaze).
  static constexpr int kDefaultWindowFrames = 4096;

  /// Opens the recording at `prefix` (RecordingReader: reads no frame beyond its scan). Throws
  /// std::invalid_argument when window_frames < 1, and what ReadRecording throws.
  explicit StreamedRecordingSource(const std::string& prefix, const ReadOptions& options = {},
                                   int window_frames = kDefaultWindowFrames);
  ~StreamedRecordingSource() override;

  std::string name() const override { return inner_.name(); }
  int participant() const override { return inner_.participant(); }
  int num_frames() const override { return reader_.num_frames(); }
  bool has_gaze() const override { return inner_.has_gaze(); }
  /// RecordingSource::gaze_problem.
  std::string gaze_problem() const { return inner_.gaze_problem(); }
  const predictor::GoalSet& goals() const override { return inner_.goals(); }
  const std::vector<predictor::Segment>& segments() const override { return inner_.segments(); }
  void ReadFrame(int index, predictor::Frame* frame) const override;
  /// The recording without its frames (RecordingReader::header).
  const Recording& header() const { return reader_.header(); }

 private:
  RecordingReader reader_;
  int window_frames_;
  std::shared_ptr<Recording> window_;  // header() with frames [window_start_, + its rows)
  RecordingSource inner_;              // over window_, rows counted from window_start_
  mutable std::mutex mutex_;
  mutable int window_start_ = -1;  // -1: no frames read
};

/// Frames the windows of every StreamedRecordingSource of the process hold now, and the most
/// they held at once since ResetPeakStreamedFrames (instrumentation for the memory bound's
/// tests).
long long StreamedFramesInMemory();
long long PeakStreamedFramesInMemory();
/// Sets the peak to the frames held now.
void ResetPeakStreamedFrames();

/// True when the gaze vector `g` gives a direction: its norm is positive and finite. A vector of
/// magnitude beyond about 1e154 (|g|^2 overflows; 1e300) is not usable, so its sample is invalid.
bool GazeVectorUsable(const Eigen::Vector3d& g);

/// The world gaze direction (unit) of sample `index`: R(q_g) R(q_c) g with g the sample's gaze
/// vector (mirrored when g_z < 0, as humoro does), q_c the calibration and q_g the goggles
/// orientation in row `index` of `goggles`; with `humoro_direction`, normalize(R(q_g) R(q_c) g -
/// p_g) as humoro draws it. nullopt when the vector is not usable (GazeVectorUsable), or the
/// goggles quaternion is zero. The confidence is not looked at.
std::optional<Eigen::Vector3d> GazeDirection(const RecordedGaze& gaze,
                                             const BodyTrajectory& goggles, int index,
                                             bool humoro_direction);

/// Opens a recording as a FrameSource (ReadRecording + RecordingSource).
std::unique_ptr<RecordingSource> OpenRecording(const std::string& prefix,
                                               const ReadOptions& options = {});

/// The recordings of some participants in a folder, opened one at a time (a
/// StreamedRecordingSource on each Open) so that a split of any size is evaluated or trained in
/// bounded memory. Open is thread-safe.
class RecordingFiles : public predictor::FrameSourceSet {
 public:
  /// The recordings in `dir` whose participant is in `participants`, in name order (as
  /// OpenParticipants). Reads no frame. Throws std::invalid_argument naming the folder when a
  /// participant has no recording there.
  RecordingFiles(const std::string& dir, const std::vector<int>& participants,
                 const ReadOptions& options = {},
                 int window_frames = StreamedRecordingSource::kDefaultWindowFrames);
  int size() const override { return static_cast<int>(prefixes_.size()); }
  /// Opens recording `k` as a StreamedRecordingSource of `window_frames` (only a window of its
  /// frames in memory at a time); throws std::out_of_range outside [0, size()) and
  /// std::runtime_error as ReadRecording does.
  std::shared_ptr<const predictor::FrameSource> Open(int k) const override;
  /// Recording prefixes ("<dir>/pP_S"), in the order of Open.
  const std::vector<std::string>& prefixes() const { return prefixes_; }

 private:
  std::vector<std::string> prefixes_;
  ReadOptions options_;
  int window_frames_;
};

/// Opens every recording in `dir` whose participant is in `participants`, in name order.
/// Throws std::invalid_argument naming the folder when a participant has no recording there, and
/// std::runtime_error as ReadRecording does.
std::vector<std::unique_ptr<RecordingSource>> OpenParticipants(const std::string& dir,
                                                               const std::vector<int>& participants,
                                                               const ReadOptions& options = {});

}  // namespace intentsim::sim
