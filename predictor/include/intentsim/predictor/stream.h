#pragma once
// The stream types every predictor consumes. Real MoGaze recordings and simulated episodes both
// produce them through FrameSource, so a predictor never knows where its data came from.
//
// Frames: world frame W of the MoGaze motion capture, z up, metres. One Frame per 120 Hz sample.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace intentsim::predictor {

/// MoGaze's sample rate.
inline constexpr double kMoGazeFps = 120.0;

/// Converts a frame count at `fps` to seconds (the one place frames become seconds).
inline double FramesToSeconds(double frames, double fps = kMoGazeFps) { return frames / fps; }
/// Converts seconds to a (fractional) frame count at `fps`.
inline double SecondsToFrames(double seconds, double fps = kMoGazeFps) { return seconds * fps; }

/// The tracked joints a Frame carries, in this order.
enum class TrackedJoint : int {
  kHead = 0,
  kTorso,
  kPelvis,
  kLeftHand,
  kRightHand,
  kLeftShoulder,
  kRightShoulder,
};
inline constexpr int kNumTrackedJoints = 7;

/// Short stable names of the tracked joints ("head", "torso", "pelvis", "lhand", "rhand",
/// "lshoulder", "rshoulder"), indexed by TrackedJoint.
const std::array<std::string, kNumTrackedJoints>& TrackedJointNames();

/// A gaze ray in the world frame. `direction_W` is unit length when `valid`.
struct GazeRay {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();
  /// False when the sample is missing, below the confidence threshold, or not finite.
  bool valid = false;
};

/// What the gaze ray hits first in a simulated scene (filled by world playback only).
struct GazeHit {
  std::string body;  ///< scene body name, e.g. "table" or "cup_red"
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  double distance = 0.0;  ///< metres from the ray origin
};

/// One 120 Hz sample of the stream.
struct Frame {
  int index = 0;        ///< frame number in the recording
  double time_sec = 0;  ///< index / fps
  /// World poses of the tracked joints, indexed by TrackedJoint. The rotation is the joint's body
  /// frame (MoGaze model: forward = -Y, up = +Z, left = +X); the hands are the wrist joints.
  std::array<Eigen::Isometry3d, kNumTrackedJoints> X_WJ;
  GazeRay gaze;
  /// Goal positions, one row per goal in GoalSet order (num_goals x 3). Sized once by the source.
  Eigen::Matrix<double, Eigen::Dynamic, 3> p_WG;
  /// Macro location index (into GoalSet::locations) where each goal stands now (num_goals).
  Eigen::VectorXi goal_location;
  /// First body the gaze ray hits, when a scene is attached and the ray hits something.
  std::optional<GazeHit> gaze_hit;
  /// Whether each goal is visible from the eye (num_goals); empty when no scene is attached.
  std::vector<bool> goal_visible;

  const Eigen::Isometry3d& pose(TrackedJoint j) const { return X_WJ[static_cast<int>(j)]; }
};

/// The goals a predictor chooses among, and the macro locations they can stand at.
struct GoalSet {
  std::vector<std::string> names;      ///< goal object names, e.g. "cup_red"
  std::vector<std::string> locations;  ///< macro locations, e.g. "table", "laiva_shelf"
  int size() const { return static_cast<int>(names.size()); }
  /// Index of `name` in names, or nullopt.
  std::optional<int> Find(const std::string& name) const;
  /// Index of `name` in locations, or nullopt.
  std::optional<int> FindLocation(const std::string& name) const;
};

/// A labelled interval of frames, inclusive at both ends: [start, end].
/// Label "null" means no object moves; any other label is the object being carried.
struct Segment {
  int start = 0;
  int end = 0;
  std::string label;
  bool is_null() const { return label == "null"; }
  int length() const { return end - start + 1; }
};

/// The approach before a grasp: a null segment followed by an object segment.
struct PickSegment {
  int start = 0;     ///< first frame of the approach
  int grasp = 0;     ///< frame of the grasp (start of the object segment)
  int goal = 0;      ///< index into GoalSet::names of the grasped object
  int location = 0;  ///< index into GoalSet::locations where the object stood
  int frames() const { return grasp - start; }  ///< frames [start, grasp)
};

/// A source of frames: a recording read from files, or a simulation. Random access; a source
/// must return the same frame for the same index every time.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Recording name, e.g. "p1_1".
  virtual std::string name() const = 0;
  /// Participant number (1-based), or 0 when unknown.
  virtual int participant() const = 0;
  virtual int num_frames() const = 0;
  virtual double fps() const { return kMoGazeFps; }
  /// False when the recording has no gaze at all (MoGaze p3_1).
  virtual bool has_gaze() const = 0;
  virtual const GoalSet& goals() const = 0;
  virtual const std::vector<Segment>& segments() const = 0;
  /// Fills `frame` (whose buffers are reused; no allocation once sized) with frame `index`.
  /// Throws std::out_of_range when index is outside [0, num_frames()).
  virtual void ReadFrame(int index, Frame* frame) const = 0;
};

/// A split of recordings opened one at a time, so that only the recordings being processed are in
/// memory (Evaluate and TrainModel hold at most one per thread). Open may be called from several
/// threads at once; each call returns a source of its own.
class FrameSourceSet {
 public:
  virtual ~FrameSourceSet() = default;
  /// Number of recordings in the split.
  virtual int size() const = 0;
  /// Opens recording `k` (0 .. size() - 1); it stays in memory while the pointer lives. Throws
  /// std::out_of_range outside that range, and what the underlying reader throws.
  virtual std::shared_ptr<const FrameSource> Open(int k) const = 0;
};

/// A FrameSourceSet over sources held by the caller (not owned; they must outlive the set).
class FrameSourceList : public FrameSourceSet {
 public:
  explicit FrameSourceList(std::vector<const FrameSource*> sources)
      : sources_(std::move(sources)) {}
  int size() const override { return static_cast<int>(sources_.size()); }
  /// The k-th source, or nullptr when the caller gave a null pointer.
  std::shared_ptr<const FrameSource> Open(int k) const override;

 private:
  std::vector<const FrameSource*> sources_;
};

/// A Frame sized for `goals` (buffers allocated once).
Frame MakeFrame(const GoalSet& goals);

/// Pick segments of a segmentation: every null segment directly followed by a segment whose label
/// is a goal. The location of each pick comes from `location_at_grasp(goal, grasp_frame)`.
/// Consecutive null segments are merged into one approach (a known glitch of the real files).
template <typename LocationFn>
std::vector<PickSegment> FindPickSegments(const std::vector<Segment>& segments,
                                          const GoalSet& goals, LocationFn location_at_grasp);

}  // namespace intentsim::predictor

#include "intentsim/predictor/stream_inl.h"
