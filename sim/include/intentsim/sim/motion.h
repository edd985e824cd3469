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

/// Share of the arm swing that a full arm tuck (BodyCommand::arm_tuck = 1) removes, for the left
/// arm here and for the right hand's swing planned by the scripted human.
inline constexpr double kArmTuckSwingCut = 0.7;

/// One foot placed in world: where the ankle joint is and how the foot is turned. The foot frame
/// is the ankle's body frame (forward -Y, left +X, up +Z as the base's, when flat).
struct FootTarget {
  Eigen::Vector3d p_WAnkle = Eigen::Vector3d::Zero();  ///< ankle joint position, world, metres
  double yaw = 0.0;  ///< heading of the foot about world z, radians (as BodyCommand::yaw)
  /// Rotation of the foot about its lateral axis (after the yaw), radians: > 0 heel up (the foot
  /// rolls over the toe joint at push-off), < 0 toes up (heel strike).
  double pitch = 0.0;
  /// Toe joint flexion (RotX), radians: -pitch keeps the toes flat on the floor while the heel
  /// is up.
  double toe = 0.0;
};

/// Both feet placed in world by a footstep plan (scripted/footsteps.h) and the pelvis drop that
/// keeps them within the legs' reach.
struct FeetCommand {
  FootTarget left, right;
  /// The base (pelvis) lowered by this much below the standing height, beyond the crouch,
  /// metres (>= 0).
  double pelvis_drop = 0.0;
};

/// The planted-foot gait of the scripted human: the footstep plan (scripted/footsteps.h) and
/// its steps (defaults and sources: docs/synthetic-humans.md, "Gait").
struct GaitParams {
  /// Share of a foot's gait cycle on the floor while walking (Perry 1992: ~60 %).
  double stance_share = 0.60;
  /// Step length while walking: height_scale x sqrt(walk_ratio_m_s x speed), metres: the walk
  /// ratio (step length over cadence) is about constant across speeds (Sekiya et al. 1997:
  /// ~0.0064 m/(steps/min) = 0.384 m s); 0.28 m s here (calibrated: the legs of the MoGaze
  /// skeleton, whose hips do not turn with the pelvis, reach real-length steps only with the
  /// pelvis ~10 cm down): 0.62 m and 2.2 steps/s at 1.35 m/s, 0.53 m and 1.9 steps/s at 1 m/s.
  double walk_ratio_m_s = 0.28;
  /// The landing foot is placed under its hip as the hip will be at this share of its stance
  /// (the heel strikes ahead of the hip, the toes leave the floor further behind).
  double plant_share = 0.45;
  /// Heel-toe roll at full gait amplitude: the foot lands toes up by heel_strike_pitch_deg and
  /// rolls flat about the heel over loading_share of the stance (at most loading_max_sec); the
  /// heel rises from heel_rise_share of the stance (at most heel_rise_max_sec before the
  /// toe-off) and the foot rolls over the toe joint to toe_off_pitch_deg.
  double heel_strike_pitch_deg = 15.0, loading_share = 0.17, loading_max_sec = 0.12;
  double heel_rise_share = 0.70, heel_rise_max_sec = 0.25, toe_off_pitch_deg = 50.0;
  /// Lift of the swinging ankle above the straight line from lift-off to landing, highest at
  /// 40 % of the swing (the knee flexes, the heel comes up behind): shuffle_lift_m plus
  /// swing_lift_m - shuffle_lift_m at full gait amplitude; shuffle_lift_m for the steps while
  /// standing.
  double swing_lift_m = 0.12, shuffle_lift_m = 0.02;
  /// The swing's horizontal movement speeds up and slows down along minimum-jerk ramps over
  /// this share of it at each end, at a constant speed between (the foot's peak speed is
  /// 1 / (1 - share) times its mean).
  double swing_ramp_share = 0.3;
  /// A walking swing that the gait phase does not end (the walk stops) lands after at least
  /// min_swing_sec; no swing lasts longer than max_swing_sec.
  double min_swing_sec = 0.2, max_swing_sec = 0.8;
  /// Standing, turning on the spot and stepping: a planted foot further than step_tolerance_m
  /// or step_tolerance_deg from its place under the hip shuffle_lead_sec ahead (the legs absorb
  /// less) takes a step of shuffle_sec toward its place shuffle_lead_sec after the landing, once
  /// the other foot has been down for min_double_support_sec.
  double step_tolerance_m = 0.10, step_tolerance_deg = 25.0;
  double shuffle_sec = 0.25, shuffle_lead_sec = 0.15, min_double_support_sec = 0.06;
  /// A planted foot turned further than this from the body's heading pivots on the ball of the
  /// foot (the toe joint) to stay within it: the legs twist no further, degrees.
  double max_twist_deg = 35.0;
  /// The pelvis drop that keeps the feet within reach is smoothed over this long, seconds, and
  /// at most max_pelvis_drop_m (a foot further out is reached for with a straight leg).
  double pelvis_smooth_sec = 0.01, max_pelvis_drop_m = 0.15;
  /// Where a planted leg would go into the furniture (the plan does not see it), the leg goes
  /// over to the swinging leg that pass 1 checked, blended in and out over this long, seconds.
  double furniture_blend_sec = 0.25;
  /// The right hand's swing goes over to the plan's gait phase (from pass 1's) over this long
  /// after a frame whose hand does not swing and back before the next one, seconds.
  double hand_swing_fade_sec = 0.3;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// A compact description of the whole body at one instant; PostureComposer turns it into joint
/// values.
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
  /// Feet placed in world: the legs by SolveLegIk onto them, the base at the standing height
  /// less crouch and FeetCommand::pelvis_drop. None: the legs swing sinusoidally with the gait
  /// phase and amplitude about hips that move with the base (no foot planted), the pelvis bobs
  /// by PostureParams::pelvis_bob.
  std::optional<FeetCommand> feet;
};

/// Kinematic parameters of the posture composer (per participant).
struct PostureParams {
  double hip_swing = 0.38;   ///< hip flexion amplitude at full gait, radians (~22 deg)
  double knee_swing = 0.95;  ///< peak knee flexion in swing at full gait, radians (~55 deg)
  double arm_swing = 0.30;   ///< left-arm swing amplitude at full gait, radians (~17 deg)
  double pelvis_bob = 0.02;  ///< vertical pelvis oscillation at full gait, metres
  double trunk_sway = 0.05;  ///< trunk yaw counter-rotation at full gait, radians
  double head_share = 0.6;   ///< share of head rotation taken by the head joint (rest: neck)
  /// The leg IK never straightens a knee further than this, radians (~5 deg; a standing knee is
  /// flexed 0-5 deg): the footstep plan lowers the pelvis instead.
  double min_knee_flex = 0.09;
  /// Throws std::invalid_argument naming the violated constraint.
  void Validate() const;
};

/// Left (0) and right (1) leg.
enum class Leg : int { kLeft = 0, kRight = 1 };

/// One participant's leg geometry from the bone offsets (metres), indexed by Leg.
struct LegGeometry {
  /// The hip joints relative to the base origin, base frame: the base origin is at the hips'
  /// height.
  Eigen::Vector3d p_BHip[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double thigh[2] = {0.0, 0.0};  ///< hip-knee lengths
  double shank[2] = {0.0, 0.0};  ///< knee-ankle lengths
  /// The shank bone's tilt about the knee axis from the thigh's line at a zero knee angle,
  /// radians (the knee-ankle offset is not quite along the thigh: the bones' angle is the knee
  /// joint's plus this).
  double knee_tilt[2] = {0.0, 0.0};
  /// The ankle joint above the floor with the foot flat on it (the toe box on the floor).
  double sole = 0.0;
  /// The toe joint and the heel's floor contact point in the foot (ankle) frame.
  Eigen::Vector3d p_AToe = Eigen::Vector3d::Zero(), p_AHeel = Eigen::Vector3d::Zero();
  /// The base above the floor standing on flat feet with the right (MoGaze: the shorter) leg
  /// straight.
  double standing_height = 0.0;
  /// Hip-ankle distance of `leg` with the knee flexed by `knee_flex` radians.
  double Reach(Leg leg, double knee_flex) const;
};

/// The leg geometry of `offsets` (MoGaze joint order).
LegGeometry LegGeometryOf(const BoneOffsets& offsets);

/// Result of the leg inverse kinematics: local joint angles for the 66-column row.
struct LegIkSolution {
  Eigen::Vector3d hip = Eigen::Vector3d::Zero();    ///< l/rHipRotX/Y/Z
  Eigen::Vector3d knee = Eigen::Vector3d::Zero();   ///< l/rKneeRotX/Y/Z (flexion about X >= 0)
  Eigen::Vector3d ankle = Eigen::Vector3d::Zero();  ///< l/rAnkleRotX/Y/Z
  Eigen::Vector3d toe = Eigen::Vector3d::Zero();    ///< l/rToeRotX/Y/Z
  /// False when the ankle target was further from the hip than the leg reaches with the knee
  /// at `min_knee_flex` (or closer than it folds): the leg is then stretched toward it.
  bool reachable = true;
};

/// Analytic two-link inverse kinematics of a MoGaze leg: the knee on the circle of the hip-ankle
/// solution toward the foot's forward direction (never bending backward, flexed at least
/// `min_knee_flex` radians), the thigh aligned with hip -> knee (hip flexion, abduction and
/// rotation), the knee a hinge onto knee -> ankle, the ankle turning the foot to the target's
/// yaw and pitch, the toe joint as given. `X_WBase` is the world pose of the base frame (the
/// hips' parent). Exact when reachable. No allocation.
LegIkSolution SolveLegIk(const BoneOffsets& offsets, Leg leg, const Eigen::Isometry3d& X_WBase,
                         const FootTarget& target, double min_knee_flex);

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
  /// Compose without the right arm's IK: the right arm's joints are zero in `values` and
  /// `pose` (for checks of the other links). No allocation.
  void ComposeBody(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values,
                   HumanPose* pose) const;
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
  const LegGeometry& legs() const { return legs_; }
  const PostureParams& params() const { return params_; }

 private:
  void FillBody(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values) const;

  const HumanModel& model_;
  BoneOffsets offsets_;
  PostureParams params_;
  HumanPose chain_pose_;  // Reach's scratch
  double standing_height_ = 0.0, shoulder_height_ = 0.0, arm_reach_ = 0.0;
  double thigh_ = 0.0, shank_ = 0.0;
  LegGeometry legs_;
  Eigen::Isometry3d neutral_hand_B_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d carry_hand_B_ = Eigen::Isometry3d::Identity();
};

/// The base frame B of a body command in world (floor point, yaw about z).
Eigen::Isometry3d BaseFrame(const Eigen::Vector2d& p_W_base, double yaw);

}  // namespace intentsim::sim
