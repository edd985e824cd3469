#pragma once
// MoGaze recordings: the four HDF5 files of a recording plus scene.xml, read into memory and
// written back in exactly the MoGaze layout (see docs/mogaze-format.md).
//
//   <dir>/pP_S_human_data.hdf5     /data (N x 66) + description, startframe, keys/values_fixed
//   <dir>/pP_S_gaze_data.hdf5      /gaze (N x C >= 6) + calibration (x, y, z, w); optional
//   <dir>/pP_S_object_data.hdf5    /bodies/<"tok id"> (N x 7: x y z qx qy qz qw)
//   <dir>/pP_S_segmentations.hdf5  /segments {start, end, label S32} + labels
//   <dir>/scene.xml                body id -> name (shared by the recordings of a folder)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"
#include "intentsim/sim/human_model.h"

namespace intentsim::sim {

/// Joint values, one frame per row (N x 66), columns in HumanModel::column_names() order.
using JointTrajectory = Eigen::Matrix<double, Eigen::Dynamic, kNumJointColumns, Eigen::RowMajor>;
/// Rigid-body poses, one frame per row (N x 7): x, y, z, qx, qy, qz, qw (MoGaze order).
using BodyTrajectory = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;

/// The pose in row `index` of `poses` (x y z qx qy qz qw; the quaternion normalised).
Eigen::Isometry3d PoseFromRow(const BodyTrajectory& poses, int index);
/// Raw eye-tracker samples, one frame per row (N x C, C >= 6): columns 2..4 the gaze vector in
/// the eye-tracker frame, the last column the confidence in [0, 1].
using GazeSamples = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// What a body is in the scene (scene.xml carries it as an extra `kind` attribute; for files
/// without it the kind is inferred from the name).
enum class BodyKind { kGoal, kLocation, kObstacle, kTracker, kOther };

struct RecordedBody {
  std::string name;  ///< scene.xml name, e.g. "cup_red"
  int id = 0;        ///< scene.xml id, the second token of the dataset key
  BodyKind kind = BodyKind::kOther;
  BodyTrajectory poses;
  /// Colour for scene.xml (r, g, b, a in [0, 1]) and mesh path; written, not needed to read.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.6, 0.6, 0.6, 1.0);
  std::string mesh;
};

/// The scene.xml id of a MoGaze body name, chosen so that the byte-wise order of the dataset keys
/// "body <id>" reproduces the body order of the real files (table, cup_red, laiva_shelf, ...);
/// nullopt for names MoGaze does not have.
std::optional<int> MoGazeBodyId(const std::string& name);
/// Gives every body an id: MoGazeBodyId where it has one, otherwise the next free id from 17 on.
void AssignBodyIds(std::vector<RecordedBody>* bodies);
/// The kind a body of this name has when scene.xml does not say (goggles: tracker; names with
/// "table" or "shelf": location; "chair": obstacle; cup/plate/jug/bowl: goal).
BodyKind InferBodyKind(const std::string& name);
const char* BodyKindName(BodyKind kind);

struct RecordedGaze {
  GazeSamples samples;
  /// Rotation from the eye-tracker frame to the goggles body frame (attribute `calibration`).
  Eigen::Quaterniond calibration = Eigen::Quaterniond::Identity();
};

/// Counts of the real files' quirks met while reading (FORMAT quirks are handled, not fatal).
struct ReadReport {
  int frames_human = 0, frames_objects = 0, frames_gaze = 0;  ///< rows per stream before truncation
  int truncated_frames = 0;        ///< rows dropped to make the streams equal (shortest wins)
  int segment_ends_adjusted = 0;   ///< segments whose end overlapped the next start
  int null_segments_merged = 0;    ///< consecutive null segments joined
  int segment_ends_clamped = 0;    ///< ends one past the last frame, clamped
  int nan_joint_frames = 0;        ///< joint rows with NaN, filled from the nearest valid row
  int nan_body_frames = 0;         ///< body rows with NaN, filled from the nearest valid row
  int invalid_gaze_frames = 0;     ///< gaze samples below the confidence threshold or not finite
  bool gaze_file_missing = false;  ///< no pP_S_gaze_data.hdf5 (MoGaze p3_1)
};

/// A whole recording in memory.
struct Recording {
  std::string name;  ///< "p1_1"
  int participant = 0;
  int session = 0;
  JointTrajectory joints;
  BoneOffsets offsets = BoneOffsets::Zero();
  std::optional<RecordedGaze> gaze;
  std::vector<RecordedBody> bodies;  ///< in the file's key order
  std::vector<predictor::Segment> segments;
  /// Extra string attributes written on /data (seed, generator version); MoGaze readers ignore
  /// them.
  std::map<std::string, std::string> attributes;
  ReadReport report;

  int num_frames() const { return static_cast<int>(joints.rows()); }
  const RecordedBody* FindBody(const std::string& body_name) const;
};

struct ReadOptions {
  /// Gaze samples with confidence below this are invalid (Z's MoGaze preprocessing uses 0.6).
  double min_gaze_confidence = 0.6;
  void Validate() const;
};

/// Reads the recording at `prefix` ("<dir>/p1_1"). Handles the quirks of the real files (see
/// ReadReport). Throws std::runtime_error naming the file, the dataset and expected vs found on
/// missing files, missing datasets, wrong shapes or dtypes, unknown joint names, bad segments.
Recording ReadRecording(const std::string& prefix, const ReadOptions& options = {},
                        const HumanModel& model = HumanModel::MoGaze());

/// Writes `recording` at `prefix` in the MoGaze layout (and `<dir>/scene.xml` with its bodies).
/// Files are written to temporary names and renamed, so a crash leaves no half-written file.
void WriteRecording(const std::string& prefix, const Recording& recording,
                    const HumanModel& model = HumanModel::MoGaze());

/// Recording prefixes ("<dir>/pP_S") found in `dir` (those with a human_data file), sorted.
std::vector<std::string> FindRecordings(const std::string& dir);

/// Parses "p6_2" (or a path ending in it) into participant 6, session 2. Throws on other names.
std::pair<int, int> ParseRecordingName(const std::string& name);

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
  bool has_gaze() const override { return recording_->gaze.has_value(); }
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

/// Opens a recording as a FrameSource (ReadRecording + RecordingSource).
std::unique_ptr<RecordingSource> OpenRecording(const std::string& prefix,
                                               const ReadOptions& options = {});

/// Opens every recording in `dir` whose participant is in `participants`, in name order.
/// Throws std::invalid_argument naming the folder when a participant has no recording there, and
/// std::runtime_error as ReadRecording does.
std::vector<std::unique_ptr<RecordingSource>> OpenParticipants(const std::string& dir,
                                                               const std::vector<int>& participants,
                                                               const ReadOptions& options = {});

}  // namespace intentsim::sim
