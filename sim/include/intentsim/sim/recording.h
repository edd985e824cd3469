#pragma once
// A MoGaze recording in memory: joints, gaze, body poses and segments, the bodies' ids and kinds,
// and the one place where MoGaze's pose rows (x y z qx qy qz qw) become poses and back. Reading
// and writing the files: recording_io.h; a recording as a predictor FrameSource:
// recording_source.h. The files (see docs/mogaze-format.md):
//
//   <dir>/pP_S_human_data.hdf5     /data (N x 66) + description, startframe, keys/values_fixed
//   <dir>/pP_S_gaze_data.hdf5      /gaze (N x C >= 6) + calibration (x, y, z, w); optional
//   <dir>/pP_S_object_data.hdf5    /bodies/<"tok id"> (N x 7: x y z qx qy qz qw)
//   <dir>/pP_S_segmentations.hdf5  /segments {start, end, label S32} + labels
//   <dir>/scene.xml                body id -> name (shared by the recordings of a folder)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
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

/// Raw eye-tracker samples, one frame per row (N x C, C >= 6): columns 2..4 the gaze vector in
/// the eye-tracker frame, the last column the confidence in [0, 1].
using GazeSamples = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// One rigid-body pose as a MoGaze row (1 x 7): x, y, z, qx, qy, qz, qw.
using BodyRow = Eigen::Matrix<double, 1, 7>;

/// The quaternion of MoGaze's (x, y, z, w) coefficients, as given (not normalised). MoGaze's
/// order becomes Eigen's (whose constructor takes w first) here only.
Eigen::Quaterniond QuaternionFromXyzw(double x, double y, double z, double w);
/// The quaternion in row `index` of `poses`, as stored (not normalised; zero in a bad file).
Eigen::Quaterniond QuaternionFromRow(const BodyTrajectory& poses, int index);
/// The pose X_WB in row `index` of `poses` (the quaternion normalised).
Eigen::Isometry3d PoseFromRow(const BodyTrajectory& poses, int index);
/// The MoGaze row of pose X_WB (X.linear() a rotation); PoseFromRow(RowFromPose(X)) == X up to
/// rounding.
BodyRow RowFromPose(const Eigen::Isometry3d& X_WB);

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

/// Parses "p6_2" (or a path ending in it) into participant 6, session 2. Throws on other names.
std::pair<int, int> ParseRecordingName(const std::string& name);

}  // namespace intentsim::sim
