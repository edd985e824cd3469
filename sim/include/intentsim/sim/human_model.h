#pragma once
// The MoGaze kinematic human (immutable model) and its forward kinematics.
//
// 21 joints, each three revolute axes applied as intrinsic X-Y-Z rotations, R = Rx(a) Ry(b) Rz(c).
// Bone lengths are prismatic offsets t_J of each joint from its parent, per recording
// (`keys_fixed`/`values_fixed` of human_data). A row of joint values holds 66 numbers:
// baseTransX/Y/Z (world, metres) then <joint>RotX/Y/Z for the 21 joints (radians).
// Body frames: forward = -Y, up = +Z, left = +X.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace intentsim::sim {

inline constexpr int kNumHumanJoints = 21;
inline constexpr int kNumJointColumns = 3 + 3 * kNumHumanJoints;   // 66
inline constexpr int kNumFixedValues = 3 * (kNumHumanJoints - 1);  // 60

/// Joint indices in the MoGaze order (the order of columns and of keys_fixed).
enum class HumanJoint : int {
  kBase = 0,
  kPelvis,
  kTorso,
  kNeck,
  kHead,
  kLInnerShoulder,
  kLShoulder,
  kLElbow,
  kLWrist,
  kRInnerShoulder,
  kRShoulder,
  kRElbow,
  kRWrist,
  kLHip,
  kLKnee,
  kLAnkle,
  kLToe,
  kRHip,
  kRKnee,
  kRAnkle,
  kRToe,
};

/// Bone offsets: column j is t_J of joint j in its parent's frame, metres (3 x 21).
/// Column 0 (base) is unused and zero: the base is placed by the baseTrans columns.
using BoneOffsets = Eigen::Matrix<double, 3, kNumHumanJoints>;

/// A collision/drawing primitive attached to a joint's body frame.
struct LinkShape {
  enum class Type { kBox, kCylinder, kSphere };
  Type type = Type::kSphere;
  /// Box: full extents (x, y, z). Cylinder: (radius, length along local z, 0). Sphere: (radius, 0,
  /// 0).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_JS = Eigen::Isometry3d::Identity();  ///< shape pose in the joint frame
};

struct HumanJointSpec {
  std::string name;
  int parent = -1;  ///< index of the parent joint; -1 for the base
  Eigen::Vector3d default_offset = Eigen::Vector3d::Zero();
  std::vector<LinkShape> shapes;
};

/// A point fixed to a joint's body frame (hand centres, goggles).
struct HumanPoint {
  int joint = 0;
  Eigen::Vector3d p_JP = Eigen::Vector3d::Zero();
};

/// The immutable human model: joint tree, column names, default offsets, link shapes.
class HumanModel {
 public:
  /// Parses a model description (JSON, see assets/human/mogaze_human.json). `where` names the
  /// source in error messages. Throws std::invalid_argument on a malformed description.
  static HumanModel Parse(std::string_view json_text, const std::string& where);
  /// Reads and parses a model file. Throws std::runtime_error when unreadable.
  static HumanModel Load(const std::string& path);
  /// The MoGaze model embedded in the binary (a copy of assets/human/mogaze_human.json).
  static const HumanModel& MoGaze();

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const HumanJointSpec& joint(int i) const { return joints_.at(i); }
  const std::vector<HumanJointSpec>& joints() const { return joints_; }
  std::optional<int> FindJoint(std::string_view name) const;

  /// The 66 column names of human_data, in order.
  const std::vector<std::string>& column_names() const { return columns_; }
  /// The 60 keys_fixed names, in order: <joint>TransX/Y/Z for joints 1..20.
  const std::vector<std::string>& fixed_key_names() const { return fixed_keys_; }

  /// Default bone offsets (the MoGaze p1_1 skeleton).
  BoneOffsets default_offsets() const;
  /// Offsets from keys_fixed/values_fixed. Keys may come in any order; each of the 60 must
  /// appear exactly once. Throws std::invalid_argument naming an unknown or missing key.
  BoneOffsets OffsetsFromFixed(const std::vector<std::string>& keys,
                               const std::vector<double>& values) const;
  /// The 60 values_fixed in fixed_key_names() order.
  std::vector<double> FixedFromOffsets(const BoneOffsets& offsets) const;

  const HumanPoint& left_hand() const { return left_hand_; }
  const HumanPoint& right_hand() const { return right_hand_; }
  /// The eye-tracker goggles (origin of the gaze ray), on the head.
  const HumanPoint& goggles() const { return goggles_; }

 private:
  std::vector<HumanJointSpec> joints_;
  std::vector<std::string> columns_;
  std::vector<std::string> fixed_keys_;
  HumanPoint left_hand_, right_hand_, goggles_;
};

/// World poses of all joints plus the derived points, for one frame. Preallocated; FK fills it.
struct HumanPose {
  std::array<Eigen::Isometry3d, kNumHumanJoints> X_WJ;           ///< joint body frames in world
  Eigen::Vector3d p_WLHand = Eigen::Vector3d::Zero();            ///< left hand centre
  Eigen::Vector3d p_WRHand = Eigen::Vector3d::Zero();            ///< right hand centre
  Eigen::Isometry3d X_WGoggles = Eigen::Isometry3d::Identity();  ///< goggles: head rotation

  const Eigen::Isometry3d& operator[](HumanJoint j) const { return X_WJ[static_cast<int>(j)]; }
};

/// Rotation of one MoGaze joint from its three angles: Rx(a) * Ry(b) * Rz(c) (intrinsic XYZ).
Eigen::Matrix3d JointRotation(double a, double b, double c);

/// (cos x, sin x) as JointRotation computes them: the angle reduced to [-pi/4, pi/4] about the
/// nearest multiple of pi/2 and the two series summed there, within 2.5 units in the last
/// place of the exact values (2e-16 absolute) for |x| <= 1e5; std::cos and std::sin beyond, and
/// for infinities and NaN. Assumes the default rounding mode (to nearest). Forward kinematics takes
/// most of its time here, and the C library's sincos costs two to three times as much (it saves and
/// restores the rounding mode).
std::pair<double, double> CosSin(double x);

/// Forward kinematics of one row of 66 joint values (FORMAT: T_J = (R_p Rxyz, t_p + R_p t_J)).
/// No allocation. Throws std::invalid_argument when `values` does not have 66 entries.
void ForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                       const Eigen::Ref<const Eigen::VectorXd>& values, HumanPose* pose);

/// Forward kinematics of the joints from `joint` down (its subtree) in a `pose` that holds the
/// forward kinematics of `values` for every other joint (only the subtree's values changed
/// since), and the hand and goggles points. Gives the same pose as ForwardKinematics. No
/// allocation. Throws std::invalid_argument on a wrong `values` size or joint index.
void UpdateForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                             const Eigen::Ref<const Eigen::VectorXd>& values, int joint,
                             HumanPose* pose);

/// Forward kinematics of `joint` and its ancestors only (the chain from the base): their frames
/// in `pose` are what ForwardKinematics gives, every other frame and the points are left as they
/// were. `known`: an ancestor of `joint` whose frame `pose` already holds for these `values`
/// (with its own ancestors'); only the chain below it is computed. -1: the whole chain. No
/// allocation. Throws std::invalid_argument on a wrong `values` size, joint index, or a `known`
/// that is not an ancestor.
void ChainForwardKinematics(const HumanModel& model, const BoneOffsets& offsets,
                            const Eigen::Ref<const Eigen::VectorXd>& values, int joint,
                            HumanPose* pose, int known = -1);

}  // namespace intentsim::sim
