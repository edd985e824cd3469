#pragma once
// Motion primitives of the scripted human: minimum-jerk profiles (Flash & Hogan 1985), a smooth
// trapezoidal walking profile, the analytic right-arm inverse kinematics, the intrinsic X-Y-Z
// angle decomposition of the MoGaze joints, and the whole-body posture composer that turns a
// compact body command (base, gait, lean, crouch, head, right-hand pose) into the 66 MoGaze joint
// values.
//
// Frames: world W (z up, metres); the base frame B of the person is the floor point under the
// pelvis, yawed with the body (forward = -Y_B, left = +X_B, up = +Z_B) as in the MoGaze model.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "intentsim/sim/human_model.h"

namespace intentsim::sim {

/// Minimum-jerk position, velocity and acceleration of a unit move at normalised time tau.
struct MinimumJerkSample {
  double s = 0.0;    ///< position in [0, 1]: 10 tau^3 - 15 tau^4 + 6 tau^5
  double ds = 0.0;   ///< d s / d tau
  double dds = 0.0;  ///< d^2 s / d tau^2
};

/// The minimum-jerk profile (Flash & Hogan 1985) at tau, clamped to [0, 1]. Zero velocity and
/// acceleration at both ends; peak velocity 1.875 at tau = 0.5.
MinimumJerkSample MinimumJerk(double tau);

/// A straight walk of length `length` (metres) with a smooth trapezoidal speed profile: the
/// speed rises along a minimum-jerk ramp of `ramp_sec` to `cruise_speed` (m/s), stays, and falls
/// again. Short walks never reach the cruise speed (the ramps meet).
class WalkProfile {
 public:
  /// Throws std::invalid_argument when length < 0, cruise_speed <= 0 or ramp_sec <= 0.
  WalkProfile(double length, double cruise_speed, double ramp_sec);
  /// Total duration, seconds.
  double duration_sec() const { return duration_sec_; }
  /// Distance travelled after t seconds (clamped to [0, length]).
  double Distance(double t_sec) const;
  /// Speed after t seconds, m/s.
  double Speed(double t_sec) const;

 private:
  double length_ = 0.0, speed_ = 0.0, ramp_sec_ = 0.0, duration_sec_ = 0.0;
};

/// Intrinsic X-Y-Z angles (a, b, c) with R = Rx(a) Ry(b) Rz(c), b in [-pi/2, pi/2]; the inverse of
/// JointRotation away from b = +-pi/2.
Eigen::Vector3d DecomposeXyz(const Eigen::Matrix3d& R);

/// Inputs of the right-arm inverse kinematics.
struct ArmIkTarget {
  /// Desired right-hand pose: rotation of the rWrist body frame in world and the position of the
  /// hand centre (HumanModel::right_hand()) in world.
  Eigen::Matrix3d R_WHand = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WHand = Eigen::Vector3d::Zero();
  /// Preferred direction of the elbow away from the shoulder-wrist line, world (need not be
  /// unit, must not be parallel to that line; the solver falls back to the body's down axis).
  Eigen::Vector3d elbow_hint_W = -Eigen::Vector3d::UnitZ();
  /// Continuity with the previous frame: when set, the elbow's direction about the
  /// shoulder-wrist line (ArmIkSolution::elbow_dir_W of that frame) turns from this one toward
  /// the hint's by at most `max_swivel_step` radians. Where the hint passes close to the line its
  /// projection swings round the line within a frame or two; the elbow then follows at the limit.
  std::optional<Eigen::Vector3d> previous_elbow_dir_W;
  double max_swivel_step = 0.0;
};

/// The smallest angle between the upper arm and the forearm the arm IK gives, degrees: the
/// elbow's flexion is limited to about 145-150 deg (Soucie et al. 2011, normal joint range of
/// motion).
inline constexpr double kMinElbowIncludedDeg = 31.0;

/// Result of the right-arm inverse kinematics: local joint angles for the 66-column row.
struct ArmIkSolution {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();  ///< rShoulderRotX/Y/Z
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();     ///< rElbowRotX/Y/Z
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();     ///< rWristRotX/Y/Z
  /// False when the wrist target was out of reach; the arm is then stretched toward it.
  bool reachable = true;
  /// Unit direction, world, from the shoulder-wrist line toward the elbow (perpendicular to it).
  Eigen::Vector3d elbow_dir_W = -Eigen::Vector3d::UnitZ();
  /// True when ArmIkTarget::max_swivel_step held the elbow back from the hint's direction.
  bool swivel_limited = false;
};

/// `to` (a unit vector perpendicular to the unit `axis`), or, when it lies more than `max_step`
/// radians about `axis` from `from` projected onto the plane perpendicular to `axis`, that
/// projection turned toward `to` by `max_step` (then `*limited`, when given, is set true). `to`
/// when `from` lies along `axis`.
Eigen::Vector3d LimitSwivel(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                            const Eigen::Vector3d& axis, double max_step, bool* limited = nullptr);

/// Analytic inverse kinematics of the MoGaze right arm (shoulder 3 DoF, elbow, wrist 3 DoF):
/// the elbow lies on the circle of the two-link solution in the direction of the hint, the
/// upper arm is aligned with the shoulder-elbow line, the elbow turns the forearm onto the
/// elbow-wrist line and the wrist takes the remaining rotation. `X_WInner` is the world pose of
/// the rinnerShoulder frame (from forward kinematics of the trunk). No allocation.
ArmIkSolution SolveRightArmIk(const HumanModel& model, const BoneOffsets& offsets,
                              const Eigen::Isometry3d& X_WInner, const ArmIkTarget& target);

/// A compact description of the whole body at one instant; PostureComposer turns it into joint
/// values.
/// Share of the arm swing that a full arm tuck (BodyCommand::arm_tuck = 1) removes, for the left
/// arm here and for the right hand's swing planned by the scripted human.
inline constexpr double kArmTuckSwingCut = 0.7;

struct BodyCommand {
  Eigen::Vector2d p_W_base = Eigen::Vector2d::Zero();  ///< floor position of the base, world
  double yaw = 0.0;             ///< heading: rotation of the base about world z, radians
  double gait_phase = 0.0;      ///< stride phase, radians (one stride = 2 pi)
  double gait_amplitude = 0.0;  ///< 0 standing, 1 full walking amplitude
  /// 0: the left arm hangs and swings freely; 1: drawn in to the body with little swing, as
  /// people hold their arms passing between obstacles.
  double arm_tuck = 0.0;
  double lean = 0.0;    ///< forward trunk pitch at the pelvis and torso, radians
  double crouch = 0.0;  ///< knee-bend drop of the pelvis, metres (>= 0)
  /// Desired head direction relative to the trunk: yaw (left positive) and pitch (down
  /// positive), radians. Split between the neck and head joints.
  double head_yaw = 0.0, head_pitch = 0.0;
  /// Right-hand target (IK) in world.
  ArmIkTarget right_hand;
};

/// Kinematic parameters of the posture composer (per participant).
struct PostureParams {
  double hip_swing = 0.38;   ///< hip flexion amplitude at full gait, radians (~22 deg)
  double knee_swing = 0.95;  ///< peak knee flexion in swing at full gait, radians (~55 deg)
  double arm_swing = 0.30;   ///< left-arm swing amplitude at full gait, radians (~17 deg)
  double pelvis_bob = 0.02;  ///< vertical pelvis oscillation at full gait, metres
  double trunk_sway = 0.05;  ///< trunk yaw counter-rotation at full gait, radians
  double head_share = 0.6;   ///< share of head rotation taken by the head joint (rest: neck)
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Builds the 66 MoGaze joint values of a BodyCommand: legs from gait and crouch, trunk from lean
/// and gait, neck/head from the head angles, the left arm from the gait swing, the right arm by
/// SolveRightArmIk. Holds its FK scratch; not thread-safe, one per thread.
class PostureComposer {
 public:
  PostureComposer(const HumanModel& model, const BoneOffsets& offsets, const PostureParams& params);
  /// Writes the joint values (66) into `values` and the forward kinematics into `pose`.
  /// Returns the IK result of the right arm. No allocation.
  ArmIkSolution Compose(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values,
                        HumanPose* pose);
  /// The right arm's IK result for `command` as Compose gives it, and the right hand point it
  /// puts the hand at (`p_WRHand`), computed along the base-to-hand chain only: for searches that
  /// ask whether a posture reaches. `values` is scratch (66). No allocation.
  ArmIkSolution Reach(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values,
                      Eigen::Vector3d* p_WRHand);
  /// Standing base height (base origin above the floor with straight legs), metres.
  double standing_height() const { return standing_height_; }
  /// Height of the right shoulder joint above the floor when standing upright, metres.
  double shoulder_height() const { return shoulder_height_; }
  /// Upper arm + forearm length, metres.
  double arm_reach() const { return arm_reach_; }
  /// The right hand's neutral pose (arm hanging, slightly flexed) in the base frame B.
  const Eigen::Isometry3d& neutral_hand_B() const { return neutral_hand_B_; }
  /// The right hand's carrying pose (forearm forward at waist height) in the base frame B.
  const Eigen::Isometry3d& carry_hand_B() const { return carry_hand_B_; }
  const BoneOffsets& offsets() const { return offsets_; }

 private:
  void FillBody(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values) const;

  const HumanModel& model_;
  BoneOffsets offsets_;
  PostureParams params_;
  HumanPose chain_pose_;  // Reach's scratch
  double standing_height_ = 0.0, shoulder_height_ = 0.0, arm_reach_ = 0.0;
  double thigh_ = 0.0, shank_ = 0.0;
  Eigen::Isometry3d neutral_hand_B_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d carry_hand_B_ = Eigen::Isometry3d::Identity();
};

/// The base frame B of a body command in world (floor point, yaw about z).
Eigen::Isometry3d BaseFrame(const Eigen::Vector2d& p_W_base, double yaw);

}  // namespace intentsim::sim
