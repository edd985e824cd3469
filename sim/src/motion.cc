#include "intentsim/sim/motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "angles.h"
#include "check.h"

namespace intentsim::sim {
namespace {

// The left arm fully tucked (BodyCommand::arm_tuck = 1): the extra shoulder flexion, shoulder
// adduction and elbow flexion, radians (the swing shrinks by kArmTuckSwingCut).
constexpr double kTuckShoulderFlex = 0.15, kTuckShoulderIn = 0.22, kTuckElbowFlex = 0.6;

int Col(HumanJoint joint) { return 3 + 3 * static_cast<int>(joint); }

void SetAngles(Eigen::Ref<Eigen::VectorXd> values, HumanJoint joint, double a, double b, double c) {
  const int k = Col(joint);
  values[k] = a;
  values[k + 1] = b;
  values[k + 2] = c;
}

void SetAngles(Eigen::Ref<Eigen::VectorXd> values, HumanJoint joint, const Eigen::Vector3d& abc) {
  SetAngles(values, joint, abc.x(), abc.y(), abc.z());
}

// Any unit vector orthogonal to `v` (unit).
Eigen::Vector3d AnyOrthogonal(const Eigen::Vector3d& v) {
  const Eigen::Vector3d other =
      std::abs(v.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(other).normalized();
}

// The rotation that maps the orthonormal frame (a, b, a x b) onto (A, B, A x B).
Eigen::Matrix3d AlignFrames(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& A, const Eigen::Vector3d& B) {
  Eigen::Matrix3d local, world;
  local << a, b, a.cross(b);
  world << A, B, A.cross(B);
  return world * local.transpose();
}

}  // namespace

MinimumJerkSample MinimumJerk(double tau) {
  const double t = std::clamp(tau, 0.0, 1.0);
  const double t2 = t * t, t3 = t2 * t;
  MinimumJerkSample m;
  m.s = t3 * (10.0 - 15.0 * t + 6.0 * t2);
  m.ds = 30.0 * t2 * (1.0 - 2.0 * t + t2);
  m.dds = 60.0 * t * (1.0 - 3.0 * t + 2.0 * t2);
  return m;
}

WalkProfile::WalkProfile(double length, double cruise_speed, double ramp_sec)
    : length_(length), speed_(cruise_speed), ramp_sec_(ramp_sec) {
  if (!(length >= 0.0) || !(cruise_speed > 0.0) || !(ramp_sec > 0.0)) {
    throw std::invalid_argument(
        "WalkProfile: length = " + std::to_string(length) + ", cruise_speed = " +
        std::to_string(cruise_speed) + ", ramp_sec = " + std::to_string(ramp_sec) +
        ". Violated constraint: length >= 0, cruise_speed > 0, ramp_sec > 0");
  }
  // Each ramp covers speed * ramp / 2. When the ramps alone are longer than the walk, the peak
  // speed drops so that they meet in the middle.
  if (speed_ * ramp_sec_ > length_) speed_ = length_ / ramp_sec_;
  duration_sec_ = speed_ > 0.0 ? 2.0 * ramp_sec_ + (length_ - speed_ * ramp_sec_) / speed_ : 0.0;
}

double WalkProfile::Distance(double t_sec) const {
  if (duration_sec_ <= 0.0) return 0.0;
  const double t = std::clamp(t_sec, 0.0, duration_sec_);
  // Integral of the minimum-jerk ramp: tau^4 (2.5 - 3 tau + tau^2) * ramp.
  auto ramp_integral = [this](double tau) {
    tau = std::clamp(tau, 0.0, 1.0);
    const double t4 = tau * tau * tau * tau;
    return speed_ * ramp_sec_ * t4 * (2.5 - 3.0 * tau + tau * tau);
  };
  if (t < ramp_sec_) return ramp_integral(t / ramp_sec_);
  const double cruise_end = duration_sec_ - ramp_sec_;
  if (t <= cruise_end) return 0.5 * speed_ * ramp_sec_ + speed_ * (t - ramp_sec_);
  return length_ - ramp_integral((duration_sec_ - t) / ramp_sec_);
}

double WalkProfile::Speed(double t_sec) const {
  if (t_sec <= 0.0 || t_sec >= duration_sec_) return 0.0;
  if (t_sec < ramp_sec_) return speed_ * MinimumJerk(t_sec / ramp_sec_).s;
  if (t_sec > duration_sec_ - ramp_sec_) {
    return speed_ * MinimumJerk((duration_sec_ - t_sec) / ramp_sec_).s;
  }
  return speed_;
}

Eigen::Vector3d DecomposeXyz(const Eigen::Matrix3d& R) {
  // R = Rx(a) Ry(b) Rz(c): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
  // R01 = -cos b sin c, R00 = cos b cos c.
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  if (std::abs(R(0, 2)) > 1.0 - 1e-12) {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a.
    return Eigen::Vector3d(std::atan2(R(2, 1), R(1, 1)), b, 0.0);
  }
  return Eigen::Vector3d(std::atan2(-R(1, 2), R(2, 2)), b, std::atan2(-R(0, 1), R(0, 0)));
}

Eigen::Vector3d LimitSwivel(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                            const Eigen::Vector3d& axis, double max_step, bool* limited) {
  Eigen::Vector3d p = from - from.dot(axis) * axis;
  if (!(p.norm() >= 1e-6)) return to;  // along the new line (or not a direction at all)
  p.normalize();
  const double angle = std::atan2(axis.dot(p.cross(to)), p.dot(to));
  if (std::abs(angle) <= max_step) return to;
  if (limited != nullptr) *limited = true;
  const double step = std::copysign(max_step, angle);
  return std::cos(step) * p + std::sin(step) * axis.cross(p);
}

ArmIkSolution SolveRightArmIk(const HumanModel& model, const BoneOffsets& offsets,
                              const Eigen::Isometry3d& X_WInner, const ArmIkTarget& target) {
  ArmIkSolution out;
  const Eigen::Vector3d t_se = offsets.col(static_cast<int>(HumanJoint::kRElbow));
  const Eigen::Vector3d t_ew = offsets.col(static_cast<int>(HumanJoint::kRWrist));
  const Eigen::Vector3d p_JHand = model.right_hand().p_JP;
  const double l1 = t_se.norm(), l2 = t_ew.norm();
  const Eigen::Vector3d p_WS =
      X_WInner * offsets.col(static_cast<int>(HumanJoint::kRShoulder)).eval();
  const Eigen::Vector3d p_WW = target.p_WHand - target.R_WHand * p_JHand;

  Eigen::Vector3d d = p_WW - p_WS;
  double dist = d.norm();
  const Eigen::Vector3d d_hat =
      dist > 1e-9 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  // The elbow folds no further than its flexion limit (kMinElbowIncludedDeg).
  const double min_dist = std::sqrt(l1 * l1 + l2 * l2 -
                                    2.0 * l1 * l2 * std::cos(kMinElbowIncludedDeg * kDegToRad)),
               max_dist = l1 + l2 - 1e-6;
  if (dist > max_dist || dist < min_dist) {
    out.reachable = false;
    dist = std::clamp(dist, min_dist, max_dist);
  }
  // Elbow on the circle of the two-link solution, toward the hint.
  const double cos_alpha =
      std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * dist), -1.0, 1.0);
  const double sin_alpha = std::sqrt(std::max(0.0, 1.0 - cos_alpha * cos_alpha));
  Eigen::Vector3d e = target.elbow_hint_W - target.elbow_hint_W.dot(d_hat) * d_hat;
  if (e.norm() < 1e-6) {
    e = -Eigen::Vector3d::UnitZ() - (-Eigen::Vector3d::UnitZ()).dot(d_hat) * d_hat;
    if (e.norm() < 1e-6) e = AnyOrthogonal(d_hat);
  }
  e.normalize();
  if (target.previous_elbow_dir_W) {
    e = LimitSwivel(*target.previous_elbow_dir_W, e, d_hat, target.max_swivel_step,
                    &out.swivel_limited);
  }
  out.elbow_dir_W = e;
  const Eigen::Vector3d p_WE = p_WS + l1 * (cos_alpha * d_hat + sin_alpha * e);
  const Eigen::Vector3d p_WWreach = p_WS + dist * d_hat;
  const Eigen::Vector3d u = (p_WE - p_WS) / l1;
  // Plane normal of the arm: continuous as the arm straightens (does not depend on the bend).
  const Eigen::Vector3d n = e.cross(d_hat).normalized();
  const Eigen::Vector3d n_perp = (n - n.dot(u) * u).normalized();

  // Upper arm: the bone direction onto u, the local z (made orthogonal) onto the plane normal.
  const Eigen::Vector3d a = t_se.normalized();
  Eigen::Vector3d b = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(a) * a;
  b = b.norm() > 1e-6 ? Eigen::Vector3d(b.normalized()) : AnyOrthogonal(a);
  const Eigen::Matrix3d R_WS = AlignFrames(a, b, u, n_perp);
  // Elbow: turn the forearm bone onto the elbow-wrist line.
  const Eigen::Vector3d f_local = R_WS.transpose() * (p_WWreach - p_WE);
  const Eigen::Matrix3d R_SE = Eigen::Quaterniond::FromTwoVectors(t_ew, f_local).toRotationMatrix();
  const Eigen::Matrix3d R_WE = R_WS * R_SE;
  out.shoulder = DecomposeXyz(X_WInner.linear().transpose() * R_WS);
  out.elbow = DecomposeXyz(R_SE);
  out.wrist = DecomposeXyz(R_WE.transpose() * target.R_WHand);
  return out;
}

void PostureParams::Validate() const {
  const char* t = "PostureParams";
  CheckRange(t, "hip_swing", hip_swing, 0.0, 1.0);
  CheckRange(t, "knee_swing", knee_swing, 0.0, 1.6);
  CheckRange(t, "arm_swing", arm_swing, 0.0, 1.0);
  CheckRange(t, "pelvis_bob", pelvis_bob, 0.0, 0.1);
  CheckRange(t, "trunk_sway", trunk_sway, 0.0, 0.5);
  CheckRange(t, "head_share", head_share, 0.0, 1.0);
  CheckRange(t, "min_knee_flex", min_knee_flex, 0.0, 0.5);
}

void GaitParams::Validate() const {
  const char* t = "GaitParams";
  CheckRange(t, "stance_share", stance_share, 0.5, 0.8);
  CheckRange(t, "walk_ratio_m_s", walk_ratio_m_s, 0.1, 1.0);
  CheckRange(t, "plant_share", plant_share, 0.0, 1.0);
  CheckRange(t, "heel_strike_pitch_deg", heel_strike_pitch_deg, 0.0, 40.0);
  CheckRange(t, "loading_share", loading_share, 0.0, 0.5);
  CheckRange(t, "loading_max_sec", loading_max_sec, 0.0, 1.0);
  CheckRange(t, "heel_rise_share", heel_rise_share, loading_share, 1.0);
  CheckRange(t, "heel_rise_max_sec", heel_rise_max_sec, 0.0, 1.0);
  CheckRange(t, "toe_off_pitch_deg", toe_off_pitch_deg, 0.0, 70.0);
  CheckRange(t, "swing_lift_m", swing_lift_m, 0.0, 0.3);
  CheckRange(t, "shuffle_lift_m", shuffle_lift_m, 0.0, swing_lift_m);
  CheckRange(t, "swing_ramp_share", swing_ramp_share, 0.05, 0.5);
  CheckRange(t, "min_swing_sec", min_swing_sec, 0.05, 2.0);
  CheckRange(t, "max_swing_sec", max_swing_sec, min_swing_sec, 5.0);
  CheckRange(t, "step_tolerance_m", step_tolerance_m, 0.01, 1.0);
  CheckRange(t, "step_tolerance_deg", step_tolerance_deg, 1.0, 90.0);
  CheckRange(t, "shuffle_sec", shuffle_sec, 0.05, 2.0);
  CheckRange(t, "shuffle_lead_sec", shuffle_lead_sec, 0.0, 2.0);
  CheckRange(t, "min_double_support_sec", min_double_support_sec, 0.0, 1.0);
  CheckRange(t, "max_twist_deg", max_twist_deg, step_tolerance_deg, 90.0);
  CheckRange(t, "pelvis_smooth_sec", pelvis_smooth_sec, 0.0, 1.0);
  CheckRange(t, "max_pelvis_drop_m", max_pelvis_drop_m, 0.0, 0.5);
  CheckRange(t, "furniture_blend_sec", furniture_blend_sec, 0.0, 2.0);
  CheckRange(t, "hand_swing_fade_sec", hand_swing_fade_sec, 0.01, 2.0);
}

double LegGeometry::Reach(Leg leg, double knee_flex) const {
  const int i = static_cast<int>(leg);
  return std::sqrt(thigh[i] * thigh[i] + shank[i] * shank[i] +
                   2.0 * thigh[i] * shank[i] * std::cos(knee_flex + knee_tilt[i]));
}

namespace {

// LegGeometry::knee_tilt of the bones hip-knee `t_hk` and knee-ankle `t_ka`.
double KneeTilt(const Eigen::Vector3d& t_hk, const Eigen::Vector3d& t_ka) {
  return std::atan2(t_ka.y(), -t_ka.z()) - std::atan2(t_hk.y(), -t_hk.z());
}

}  // namespace

LegGeometry LegGeometryOf(const BoneOffsets& offsets) {
  auto col = [&](HumanJoint j) { return offsets.col(static_cast<int>(j)); };
  LegGeometry g;
  g.p_BHip[0] = col(HumanJoint::kLHip);
  g.p_BHip[1] = col(HumanJoint::kRHip);
  g.thigh[0] = col(HumanJoint::kLKnee).norm();
  g.thigh[1] = col(HumanJoint::kRKnee).norm();
  g.shank[0] = col(HumanJoint::kLAnkle).norm();
  g.shank[1] = col(HumanJoint::kRAnkle).norm();
  g.knee_tilt[0] = KneeTilt(col(HumanJoint::kLKnee), col(HumanJoint::kLAnkle));
  g.knee_tilt[1] = KneeTilt(col(HumanJoint::kRKnee), col(HumanJoint::kRAnkle));
  g.p_AToe = col(HumanJoint::kRToe);
  // Sole below the ankle: the toe joint drop plus half the toe box height.
  g.sole = -g.p_AToe.z() + 0.0273;
  // The heel: the back end of the foot box (0.052 m behind the ankle in MoGaze p1_1, 0.385 of
  // the ankle-toe length), on the floor.
  g.p_AHeel = Eigen::Vector3d(0.0, -0.385 * g.p_AToe.y(), -g.sole);
  g.standing_height = g.thigh[1] + g.shank[1] + g.sole;
  return g;
}

LegIkSolution SolveLegIk(const BoneOffsets& offsets, Leg leg, const Eigen::Isometry3d& X_WBase,
                         const FootTarget& target, double min_knee_flex) {
  const bool left = leg == Leg::kLeft;
  const int hip = static_cast<int>(left ? HumanJoint::kLHip : HumanJoint::kRHip);
  const Eigen::Vector3d t_hk = offsets.col(hip + 1), t_ka = offsets.col(hip + 2);
  const double l1 = t_hk.norm(), l2 = t_ka.norm();
  const Eigen::Vector3d p_WH = X_WBase * offsets.col(hip).eval();
  const Eigen::Matrix3d R_WF = (Eigen::AngleAxisd(target.yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(target.pitch, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  LegIkSolution out;
  const Eigen::Vector3d d = target.p_WAnkle - p_WH;
  double dist = d.norm();
  const Eigen::Vector3d d_hat =
      dist > 1e-9 ? Eigen::Vector3d(d / dist) : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  // The knee joint flexed at least min_knee_flex and at most ~160 deg.
  const double tilt = KneeTilt(t_hk, t_ka);
  const double max_dist =
      std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(min_knee_flex + tilt));
  const double min_dist = std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(2.8));
  if (dist > max_dist + 1e-9 || dist < min_dist) {
    out.reachable = false;
    dist = std::clamp(dist, min_dist, max_dist);
  }
  const double cos_alpha =
      std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * dist), -1.0, 1.0);
  const double sin_alpha = std::sqrt(std::max(0.0, 1.0 - cos_alpha * cos_alpha));
  // The knee points along the foot's heading (the leg's plane holds it and the hip-ankle line).
  const Eigen::Vector3d forward(std::sin(target.yaw), -std::cos(target.yaw), 0.0);
  Eigen::Vector3d e = forward - forward.dot(d_hat) * d_hat;
  if (e.norm() < 1e-6) {
    const Eigen::Vector3d body = X_WBase.linear() * Eigen::Vector3d(0.0, -1.0, 0.0);
    e = body - body.dot(d_hat) * d_hat;
    if (e.norm() < 1e-6) e = AnyOrthogonal(d_hat);
  }
  e.normalize();
  const Eigen::Vector3d p_WK = p_WH + l1 * (cos_alpha * d_hat + sin_alpha * e);
  const Eigen::Vector3d u = (p_WK - p_WH) / l1;
  // The knee axis: the thigh's local x (left) across the leg's plane.
  const Eigen::Vector3d n = e.cross(d_hat).normalized();
  const Eigen::Vector3d n_perp = (n - n.dot(u) * u).normalized();
  const Eigen::Vector3d a = t_hk.normalized();
  Eigen::Vector3d b = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(a) * a;
  b = b.norm() > 1e-6 ? Eigen::Vector3d(b.normalized()) : AnyOrthogonal(a);
  const Eigen::Matrix3d R_WT = AlignFrames(a, b, u, n_perp);
  // The knee turns the shank onto knee -> ankle (about the thigh's x but for the bone's small
  // sideways offset).
  const Eigen::Vector3d s_T = R_WT.transpose() * (p_WH + dist * d_hat - p_WK);
  const Eigen::Matrix3d R_TK = Eigen::Quaterniond::FromTwoVectors(t_ka, s_T).toRotationMatrix();
  out.hip = DecomposeXyz(X_WBase.linear().transpose() * R_WT);
  out.knee = DecomposeXyz(R_TK);
  out.ankle = DecomposeXyz((R_WT * R_TK).transpose() * R_WF);
  out.toe = Eigen::Vector3d(target.toe, 0.0, 0.0);
  return out;
}

Eigen::Isometry3d BaseFrame(const Eigen::Vector2d& p_W_base, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(p_W_base.x(), p_W_base.y(), 0.0);
  return X;
}

PostureComposer::PostureComposer(const HumanModel& model, const BoneOffsets& offsets,
                                 const PostureParams& params)
    : model_(model), offsets_(offsets), params_(params) {
  params_.Validate();
  auto col = [&](HumanJoint j) { return offsets_.col(static_cast<int>(j)); };
  legs_ = LegGeometryOf(offsets_);
  thigh_ = legs_.thigh[1];
  shank_ = legs_.shank[1];
  standing_height_ = legs_.standing_height;
  shoulder_height_ = standing_height_ + col(HumanJoint::kPelvis).z() + col(HumanJoint::kTorso).z() +
                     col(HumanJoint::kRInnerShoulder).z();
  arm_reach_ = col(HumanJoint::kRElbow).norm() + col(HumanJoint::kRWrist).norm();

  // Neutral and carrying hand poses from joint-space arm poses at the origin.
  HumanPose pose;
  Eigen::VectorXd values = Eigen::VectorXd::Zero(kNumJointColumns);
  BodyCommand c;
  FillBody(c, values);
  SetAngles(values, HumanJoint::kRShoulder, 0.0, -1.40, 0.0);
  SetAngles(values, HumanJoint::kRElbow, 0.0, 0.0, 0.55);
  ForwardKinematics(model_, offsets_, values, &pose);
  neutral_hand_B_ = pose[HumanJoint::kRWrist];
  neutral_hand_B_.translation() = pose.p_WRHand;
  SetAngles(values, HumanJoint::kRShoulder, -0.25, -1.30, 0.0);
  SetAngles(values, HumanJoint::kRElbow, 0.0, 0.0, 1.45);
  ForwardKinematics(model_, offsets_, values, &pose);
  carry_hand_B_ = pose[HumanJoint::kRWrist];
  carry_hand_B_.translation() = pose.p_WRHand;
}

void PostureComposer::FillBody(const BodyCommand& c, Eigen::Ref<Eigen::VectorXd> values) const {
  values.setZero();
  const double amp = std::clamp(c.gait_amplitude, 0.0, 1.0);
  const double phi = c.gait_phase;
  values[0] = c.p_W_base.x();
  values[1] = c.p_W_base.y();
  SetAngles(values, HumanJoint::kBase, 0.0, 0.0, c.yaw);
  if (c.feet) {
    // Planted feet: the legs by IK from hips at the base's height onto the targets.
    values[2] = standing_height_ - std::max(0.0, c.crouch) - std::max(0.0, c.feet->pelvis_drop);
    Eigen::Isometry3d X_WBase = BaseFrame(c.p_W_base, c.yaw);
    X_WBase.translation().z() = values[2];
    for (const Leg leg : {Leg::kLeft, Leg::kRight}) {
      const bool left = leg == Leg::kLeft;
      const LegIkSolution ik = SolveLegIk(
          offsets_, leg, X_WBase, left ? c.feet->left : c.feet->right, params_.min_knee_flex);
      SetAngles(values, left ? HumanJoint::kLHip : HumanJoint::kRHip, ik.hip);
      SetAngles(values, left ? HumanJoint::kLKnee : HumanJoint::kRKnee, ik.knee);
      SetAngles(values, left ? HumanJoint::kLAnkle : HumanJoint::kRAnkle, ik.ankle);
      SetAngles(values, left ? HumanJoint::kLToe : HumanJoint::kRToe, ik.toe);
    }
  } else {
    // Pelvis bob at twice the stride frequency (lowest at double support).
    const double bob = params_.pelvis_bob * amp * 0.5 * (1.0 - std::cos(2.0 * phi));
    values[2] = standing_height_ - std::max(0.0, c.crouch) - params_.pelvis_bob * amp + bob;
    // Knee-bend crouch: hip flexed theta, knee 2 theta, ankle back by theta (foot flat under
    // hip).
    const double legs = thigh_ + shank_;
    const double crouch_theta =
        std::acos(std::clamp((legs - std::max(0.0, c.crouch)) / legs, 0.3, 1.0));
    auto leg = [&](HumanJoint hip, HumanJoint knee, HumanJoint ankle, double phase) {
      const double flex = params_.hip_swing * amp * std::sin(phase);
      const double swing = std::max(0.0, std::cos(phase));
      const double knee_flex = params_.knee_swing * amp * swing * swing + 0.08 * amp;
      const double hip_x = -(crouch_theta + flex);
      const double knee_x = 2.0 * crouch_theta + knee_flex;
      SetAngles(values, hip, hip_x, 0.0, 0.0);
      SetAngles(values, knee, knee_x, 0.0, 0.0);
      SetAngles(values, ankle, -(hip_x + knee_x), 0.0, 0.0);
    };
    leg(HumanJoint::kLHip, HumanJoint::kLKnee, HumanJoint::kLAnkle, phi);
    leg(HumanJoint::kRHip, HumanJoint::kRKnee, HumanJoint::kRAnkle, phi + kPi);
  }

  // Trunk: lean split over pelvis and torso; the thorax counter-rotates against the pelvis.
  const double sway = params_.trunk_sway * amp * std::sin(phi);
  SetAngles(values, HumanJoint::kPelvis, 0.5 * c.lean, 0.0, sway);
  SetAngles(values, HumanJoint::kTorso, 0.5 * c.lean, 0.0, -sway);

  // Head relative to the base frame: undo the trunk lean, split between neck and head.
  const double pitch = c.head_pitch - c.lean;
  const double yaw = c.head_yaw;
  const double s = params_.head_share;
  SetAngles(values, HumanJoint::kNeck, (1.0 - s) * pitch, 0.0, (1.0 - s) * yaw);
  SetAngles(values, HumanJoint::kHead, s * pitch, 0.0, s * yaw);

  // Left arm hangs and swings against the left leg; with the trunk leaning it swings back (for
  // balance) instead of hanging into the furniture in front. Tucked, it swings less and the
  // hand comes in to the front of the thigh.
  const double tuck = std::clamp(c.arm_tuck, 0.0, 1.0);
  SetAngles(values, HumanJoint::kLShoulder,
            params_.arm_swing * amp * (1.0 - kArmTuckSwingCut * tuck) * std::sin(phi) +
                0.5 * c.lean + kTuckShoulderFlex * tuck,
            1.40 + kTuckShoulderIn * tuck, 0.0);
  SetAngles(values, HumanJoint::kLElbow, 0.0, 0.0, -0.35 - 0.15 * amp - kTuckElbowFlex * tuck);
}

namespace {

void CheckValues(const char* what, const Eigen::Ref<Eigen::VectorXd>& values) {
  if (values.size() != kNumJointColumns) {
    throw std::invalid_argument(std::string("PostureComposer::") + what + ": values has " +
                                std::to_string(values.size()) + " entries, expected 66");
  }
}

void SetArm(const ArmIkSolution& ik, Eigen::Ref<Eigen::VectorXd> values) {
  SetAngles(values, HumanJoint::kRShoulder, ik.shoulder);
  SetAngles(values, HumanJoint::kRElbow, ik.elbow);
  SetAngles(values, HumanJoint::kRWrist, ik.wrist);
}

}  // namespace

ArmIkSolution PostureComposer::Reach(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values,
                                     Eigen::Vector3d* p_WRHand) {
  CheckValues("Reach", values);
  FillBody(command, values);
  constexpr int kShoulder = static_cast<int>(HumanJoint::kRInnerShoulder);
  ChainForwardKinematics(model_, offsets_, values, kShoulder, &chain_pose_);
  const ArmIkSolution ik = SolveRightArmIk(
      model_, offsets_, chain_pose_[HumanJoint::kRInnerShoulder], command.right_hand);
  SetArm(ik, values);
  const HumanPoint& hand = model_.right_hand();
  ChainForwardKinematics(model_, offsets_, values, hand.joint, &chain_pose_, kShoulder);
  *p_WRHand = chain_pose_.X_WJ[hand.joint] * hand.p_JP;
  return ik;
}

void PostureComposer::ComposeBody(const BodyCommand& command, Eigen::Ref<Eigen::VectorXd> values,
                                  HumanPose* pose) const {
  CheckValues("ComposeBody", values);
  FillBody(command, values);
  ForwardKinematics(model_, offsets_, values, pose);
}

ArmIkSolution PostureComposer::Compose(const BodyCommand& command,
                                       Eigen::Ref<Eigen::VectorXd> values, HumanPose* pose) {
  CheckValues("Compose", values);
  FillBody(command, values);
  ForwardKinematics(model_, offsets_, values, pose);
  const ArmIkSolution ik =
      SolveRightArmIk(model_, offsets_, (*pose)[HumanJoint::kRInnerShoulder], command.right_hand);
  SetArm(ik, values);
  // Only the right arm from the shoulder down changed.
  UpdateForwardKinematics(model_, offsets_, values, static_cast<int>(HumanJoint::kRShoulder), pose);
  return ik;
}

}  // namespace intentsim::sim
