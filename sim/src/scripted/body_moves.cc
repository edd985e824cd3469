#include "scripted/body_moves.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "angles.h"

namespace intentsim::sim::scripted {
namespace {

// Joint sets for the planning checks: every link (empty); the legs and the left arm (what a
// reach or place that overlaps the end of a walk leaves as the walk made them, but for its
// crouch's bend of the legs and its lean's share of the left arm's swing; it checks those).
constexpr std::span<const int> kAllJoints;
constexpr int kWalkTailJoints[] = {
    static_cast<int>(HumanJoint::kLInnerShoulder), static_cast<int>(HumanJoint::kLShoulder),
    static_cast<int>(HumanJoint::kLElbow),         static_cast<int>(HumanJoint::kLWrist),
    static_cast<int>(HumanJoint::kLHip),           static_cast<int>(HumanJoint::kLKnee),
    static_cast<int>(HumanJoint::kLAnkle),         static_cast<int>(HumanJoint::kLToe),
    static_cast<int>(HumanJoint::kRHip),           static_cast<int>(HumanJoint::kRKnee),
    static_cast<int>(HumanJoint::kRAnkle),         static_cast<int>(HumanJoint::kRToe)};

}  // namespace

double RightArmSwing(const PostureParams& posture, double amp, double tuck, double phase) {
  return -posture.arm_swing * amp * (1.0 - kArmTuckSwingCut * tuck) * std::sin(phase);
}

Eigen::Isometry3d SwingAboutShoulder(double height, double angle) {
  const Eigen::Vector3d shoulder_B(0.0, 0.0, height);
  return Eigen::Translation3d(shoulder_B) * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()) *
         Eigen::Translation3d(-shoulder_B);
}

template <typename PhaseFn>
void BodyMoves::Guarded(int variants, PhaseFn phase, size_t rewrites, int fallbacks, size_t tail) {
  const State saved = Save();
  const size_t first = saved.frames - std::min(rewrites, saved.frames);
  const std::vector<ScriptFrame> before(frames.begin() + first, frames.end());
  double best = std::numeric_limits<double>::infinity();
  int best_variant = 0;
  auto attempt = [&](int v) {
    Restore(saved);
    std::copy(before.begin(), before.end(), frames.begin() + first);
    phase(v);
  };
  for (int v = 0; v < variants; ++v) {
    attempt(v);
    const bool fallback = fallbacks < 0 || v < fallbacks;
    // A variant no better than the best so far is not taken: its check may stop there.
    const size_t tail_from = frames.size() - std::min(tail, frames.size());
    const double depth =
        PhasePenetration(first, fallback ? best : m_.clearance.plan_clearance_m, tail_from);
    if (depth <= m_.clearance.plan_clearance_m) return;
    if (fallback && depth < best) {
      best = depth;
      best_variant = v;
    }
  }
  attempt(best_variant);
}

BodyMoves::State BodyMoves::Save() const {
  return {base_, yaw_, phase_, lean_, crouch_, hand_rel_, elbow_B_, frames.size()};
}

void BodyMoves::Restore(const State& s) {
  base_ = s.base;
  yaw_ = s.yaw;
  phase_ = s.phase;
  lean_ = s.lean;
  crouch_ = s.crouch;
  hand_rel_ = s.hand_rel;
  elbow_B_ = s.elbow_B;
  frames.resize(s.frames);
}

double BodyMoves::PhasePenetration(size_t first, double enough, size_t tail_from) {
  auto at = [&](size_t i) {
    return planning_->Penetration(frames[i].cmd, enough,
                                  i >= tail_from ? kWalkTailJoints : kAllJoints);
  };
  double worst = 0.0;
  for (size_t i = first; i < frames.size() && worst < enough; i += 2) {
    const double depth = at(i);
    worst = std::max(worst, depth);
    if (depth > 0.0 && worst < enough) {
      if (i > first) worst = std::max(worst, at(i - 1));
      if (i + 1 < frames.size() && worst < enough) worst = std::max(worst, at(i + 1));
    }
  }
  if (frames.size() > first && worst < enough) worst = std::max(worst, at(frames.size() - 1));
  return worst;
}

void BodyMoves::Emit(const Eigen::Isometry3d& X_WHand, double gait_amp, bool flight,
                     double motion) {
  ScriptFrame f;
  f.cmd.p_W_base = base_;
  f.cmd.yaw = yaw_;
  f.cmd.gait_phase = phase_;
  f.cmd.gait_amplitude = GaitAmp(gait_amp);
  f.cmd.arm_tuck = tuck_;
  f.cmd.lean = lean_;
  f.cmd.crouch = crouch_;
  f.cmd.right_hand.R_WHand = X_WHand.linear();
  f.cmd.right_hand.p_WHand = X_WHand.translation();
  f.cmd.right_hand.elbow_hint_W = ElbowHint();
  f.held = held_;
  f.hand_flight = flight;
  f.motion = motion;
  frames.push_back(f);
}

double BodyMoves::GaitAmp(double wanted) const {
  const double last = frames.empty() ? 0.0 : frames.back().cmd.gait_amplitude;
  return std::clamp(wanted, last - walk_.gait_amplitude_rate, last + walk_.gait_amplitude_rate);
}

void BodyMoves::EmitStep(double amp, double motion) {
  const double a = GaitAmp(amp);
  Emit(WalkingHand(a), a, false, motion);
  frames.back().walking = walking_;
  frames.back().hand_swings = true;
}

Eigen::Isometry3d BodyMoves::WalkingHand(double amp) const {
  Eigen::Isometry3d X = hand_rel_;
  if (held_ < 0) {
    // The arm swings as a pendulum about the shoulder, against the left arm: the hand's
    // orientation swings with it.
    X = SwingAboutShoulder(composer_->shoulder_height(),
                           RightArmSwing(p_.motion.posture, amp, tuck_, phase_)) *
        X;
    X.translation() += tuck_ * walk_.tucked_hand_shift_B;
  }
  return BaseFrame(base_, yaw_) * X;
}

void BodyMoves::Stand(double duration_sec) {
  const int n = std::max(1, static_cast<int>(std::lround(duration_sec * kFps)));
  // The steps of a turn or walk just before ease out (GaitAmp), the hand's swing with them.
  for (int k = 0; k < n; ++k) EmitStep(0.0, 0.0);
}

int BodyMoves::Turn(double target_yaw, double leave_deg, int overlap) {
  double delta = WrapAngle(target_yaw - yaw_);
  if (std::abs(delta) < std::max(walk_.min_turn_deg, leave_deg) * kDegToRad) return 0;
  delta -= std::copysign(leave_deg * kDegToRad, delta);
  overlap = std::clamp(overlap, 0, frame());
  int used = 0;
  Guarded(
      overlap > 0 ? 2 * kNumTurnStepVariants : kNumTurnStepVariants,
      [&](int v) {
        const int variant = v % kNumTurnStepVariants;
        const double amp = kTurnStepVariants[variant];
        const double d = variant == 4 ? delta - std::copysign(2.0 * kPi, delta) : delta;
        const double duration =
            std::abs(d) / (m_.turn_rate_deg_per_sec * kDegToRad) + walk_.turn_settle_sec;
        const int n = std::max(2, static_cast<int>(std::lround(duration * kFps)));
        const int back = v < kNumTurnStepVariants ? std::min(overlap, n - 1) : 0;
        used = back;
        const double yaw0 = yaw_;
        const size_t onset = frames.size() - back;
        for (int k = 1; k <= n; ++k) {
          yaw_ = yaw0 + d * MinimumJerk(static_cast<double>(k) / n).s;
          if (k <= back) {
            BodyCommand& c = frames[onset + k - 1].cmd;
            const Eigen::AngleAxisd turn(yaw_ - c.yaw, Eigen::Vector3d::UnitZ());
            const Eigen::Vector3d pivot(c.p_W_base.x(), c.p_W_base.y(), 0.0);
            c.right_hand.p_WHand = pivot + turn * (c.right_hand.p_WHand - pivot);
            c.right_hand.R_WHand = turn * c.right_hand.R_WHand;
            c.right_hand.elbow_hint_W = turn * c.right_hand.elbow_hint_W;
            c.yaw = yaw_;
            continue;
          }
          phase_ += 2.0 * kPi * walk_.step_hz * kDt;
          EmitStep(amp, 0.3 * amp / 0.25);
        }
        yaw_ = WrapAngle(yaw_);
      },
      static_cast<size_t>(overlap));
  return used;
}

std::vector<double> BodyMoves::ArmTuck(const std::vector<Eigen::Vector2d>& bases,
                                       const std::vector<double>& dist, double length,
                                       int from_body, int to_body) const {
  std::vector<double> raw(bases.size());
  for (size_t k = 0; k < bases.size(); ++k) {
    const double c =
        grid_.HandClearance(bases[k], dist[k] < walk_.tuck_free_ends_m ? from_body : -1,
                            dist[k] > length - walk_.tuck_free_ends_m ? to_body : -1);
    raw[k] = 1.0 - MinimumJerk(
                       std::clamp((c - walk_.tuck_full_m) / (walk_.tuck_none_m - walk_.tuck_full_m),
                                  0.0, 1.0))
                       .s;
  }
  const int lead = static_cast<int>(std::lround(walk_.tuck_lead_sec * kFps));
  // Ramp in and out over the lead: full at the frame itself, none `lead` + 1 frames away.
  std::vector<double> weight(lead + 1);
  for (int d = 0; d <= lead; ++d) weight[d] = 1.0 - MinimumJerk(d / (lead + 1.0)).s;
  std::vector<double> out(bases.size(), 0.0);
  for (size_t j = 0; j < bases.size(); ++j) {
    if (raw[j] == 0.0) continue;  // tucks nothing anywhere
    const size_t lo = j >= static_cast<size_t>(lead) ? j - lead : 0;
    const size_t hi = std::min(bases.size(), j + lead + 1);
    for (size_t k = lo; k < hi; ++k) {
      out[k] = std::max(out[k], raw[j] * weight[k > j ? k - j : j - k]);
    }
  }
  return out;
}

int BodyMoves::Walk(const std::vector<Eigen::Vector2d>& path, double speed, int from_body,
                    int to_body, int turn_overlap, std::optional<double> final_yaw,
                    int arrival_rewrite) {
  Polyline line(path);
  if (line.length() < 0.02) {
    base_ = path.back();
    return 0;
  }
  // People set off while still turning: the turn on the spot leaves the last
  // WalkParams::set_off_turn_deg to the heading filter of the first steps.
  const int overlapped = Turn(YawFacing(line.Tangent(0.0)), walk_.set_off_turn_deg, turn_overlap);
  WalkProfile profile(line.length(), speed, m_.walk_ramp_sec);
  const int n = std::max(2, static_cast<int>(std::ceil(profile.duration_sec() * kFps)));
  const double alpha = 1.0 - std::exp(-kDt / walk_.heading_time_constant_sec);
  std::vector<Eigen::Vector2d> bases(n);
  std::vector<double> dist(n);
  for (int k = 1; k <= n; ++k) {
    dist[k - 1] = profile.Distance(k * kDt);
    bases[k - 1] = line.At(dist[k - 1]);
  }
  const std::vector<double> tuck = ArmTuck(bases, dist, line.length(), from_body, to_body);
  // Close to the furniture and chairs at either end of the walk the steps get shorter when
  // the full stride would put a foot into a chair (variants 1, 2), or all along the walk
  // (variants 3, 4: passing a chair or a table leg on the way; taken only when they clear
  // everything, not as the least bad, so a contact they cannot fix keeps the full steps);
  // last, shuffling steps near the ends (variant 5, a twentieth of the stride, as a turn's
  // smallest steps; also only when it clears everything).
  Guarded(
      kNumNearEndStepVariants,
      [&](int variant) {
        const bool all_along = variant == 3 || variant == 4;
        double last_tuck = frames.empty() ? 0.0 : frames.back().cmd.arm_tuck;
        const double tuck_step = walk_.tuck_rate_per_sec * kDt;
        walking_ = true;
        for (int k = 1; k <= n; ++k) {
          const double t = k * kDt;
          const double d = profile.Distance(t);
          const double v = profile.Speed(t);
          base_ = bases[k - 1];
          // The arms draw in and out at most at WalkParams::tuck_rate_per_sec, from the tuck
          // before the walk, and are out again at its end.
          tuck_ = std::clamp(tuck[k - 1], last_tuck - tuck_step, last_tuck + tuck_step);
          tuck_ = std::min(tuck_, (n - k) * tuck_step);
          last_tuck = tuck_;
          double heading =
              YawFacing(line.Tangent(std::min(d + walk_.heading_lookahead_m, line.length())));
          double follow = alpha;
          if (final_yaw) {
            // The heading filter stiffens as well, so that the walk ends facing final_yaw.
            const double w = MinimumJerk(1.0 - (line.length() - d) / walk_.face_turn_m).s;
            heading += w * WrapAngle(*final_yaw - heading);
            follow += (1.0 - alpha) * std::pow(w, 4);
          }
          // The heading turns no faster than walk_turn_rate_deg_per_sec (setting off with the
          // rest of the turn on the spot), final_turn_rate_deg_per_sec where the stiffened
          // filter would pass a corner of the path straight on.
          const double max_turn = (follow > alpha ? walk_.final_turn_rate_deg_per_sec
                                                  : walk_.walk_turn_rate_deg_per_sec) *
                                  kDegToRad * kDt;
          const double turn = std::clamp(follow * WrapAngle(heading - yaw_), -max_turn, max_turn);
          yaw_ = WrapAngle(yaw_ + turn);
          phase_ += 2.0 * kPi * v / (m_.stride_length * p_.height_scale) * kDt;
          // Near the ends: within near_end_start_m of the start and near_end_stop_m of the end,
          // easing to full steps over near_end_blend_m beyond.
          const double outside =
              std::min(d - walk_.near_end_start_m, line.length() - walk_.near_end_stop_m - d) /
              walk_.near_end_blend_m;
          const double near_end =
              all_along ? 1.0 : 1.0 - MinimumJerk(std::clamp(outside, 0.0, 1.0)).s;
          EmitStep(std::clamp(v / (0.6 * m_.walk_speed), 0.0, 1.0) *
                       (1.0 - near_end * (1.0 - kNearEndStepVariants[variant])),
                   std::clamp(v / m_.walk_speed, 0.0, 1.0));
        }
        walking_ = false;
        tuck_ = 0.0;
      },
      0, 3, static_cast<size_t>(std::clamp(arrival_rewrite, 0, n)));
  base_ = path.back();
  return overlapped;
}

int BodyMoves::MoveHand(const Eigen::Isometry3d& pre, const Eigen::Isometry3d& target,
                        double duration, double lean, double crouch, bool flight,
                        const Eigen::Vector2d& base_shift, double trunk_start,
                        const Eigen::Vector3d& elbow_mid_B, const Eigen::Vector3d& elbow_end_B,
                        int overlap, double lean_lag, int max_overlap) {
  // The overlap is bounded by the sampled duration; distance may lengthen the movement, and
  // the extra time is taken before the arrival where `max_overlap` allows (the hand sets off
  // earlier while the person walks in and arrives when it would have), otherwise after it.
  const int sampled = std::max(2, static_cast<int>(std::lround(duration * kFps)));
  overlap = std::clamp(overlap, 0, std::min(sampled - 1, frame()));
  // The start pose relative to the body at the onset.
  Eigen::Isometry3d start_rel = hand_rel_;
  double lean0 = lean_, crouch0 = crouch_;
  const auto start_at = [&](int frames_back) {
    start_rel = hand_rel_;
    lean0 = lean_;
    crouch0 = crouch_;
    if (frames_back == 0) return;
    const BodyCommand& c = frames[frames.size() - frames_back].cmd;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = c.right_hand.R_WHand;
    X.translation() = c.right_hand.p_WHand;
    start_rel = BaseFrame(c.p_W_base, c.yaw).inverse() * X;
    lean0 = c.lean;
    crouch0 = c.crouch;
  };
  start_at(overlap);
  const Eigen::Vector3d elbow0_B = elbow_B_;
  const Eigen::Vector2d base0 = base_;
  const bool stepping = base_shift.norm() > 1e-9;
  // Once the person stands, the start pose stays where it is in the world (also while
  // stepping: the hand is drawn out of the shelf first).
  const Eigen::Isometry3d X_WB0 = BaseFrame(base0, yaw_);
  const double first_share = flight ? hands_.reach_first_share : hands_.retract_first_share;
  const int n = std::max(
      sampled, static_cast<int>(
                   std::lround(PacedDuration((X_WB0 * start_rel).translation(), pre.translation(),
                                             target.translation(), duration, first_share) *
                               kFps)));
  const int earlier =
      std::min({overlap + (n - sampled), std::max(overlap, max_overlap), frame(), n - 1});
  if (earlier > overlap) {
    overlap = earlier;
    start_at(overlap);
  }
  const size_t onset = frames.size() - overlap;
  const Eigen::Quaterniond q0(start_rel.linear()),
      q1_B(X_WB0.linear().transpose() * target.linear());
  for (int k = 1; k <= n; ++k) {
    const double tau = static_cast<double>(k) / n;
    ScriptFrame* rewrite = k <= overlap ? &frames[onset + k - 1] : nullptr;
    const Eigen::Isometry3d X_WB =
        rewrite != nullptr ? BaseFrame(rewrite->cmd.p_W_base, rewrite->cmd.yaw) : X_WB0;
    const Eigen::Isometry3d start = X_WB * start_rel;
    // Reaches overlap the two sub-movements; retracts finish drawing the hand out first.
    const double s1 = MinimumJerk(tau / first_share).s;
    const double s2 =
        MinimumJerk((tau - hands_.second_start_share) / (1.0 - hands_.second_start_share)).s;
    // Trunk and feet move in [trunk_start, 1] (retracts: only once the hand is out).
    const double st = MinimumJerk((tau - trunk_start) / (1.0 - trunk_start)).s;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = start.translation() + (pre.translation() - start.translation()) * s1 +
                      (target.translation() - pre.translation()) * s2;
    // The orientation turns from the start's (relative to the body) to the target's
    // (relative to the body where it stands once there): with the body still turning in an
    // overlap, a slerp between the moving start and the fixed target could flip to the
    // other way round as their angle passes 180 degrees.
    // Reaches turn it with the transport over hand_turn_share of the movement.
    const double so = flight ? MinimumJerk(tau / m_.hand_turn_share).s : s2;
    X.linear() = X_WB.linear() * q0.slerp(so, q1_B).toRotationMatrix();
    // With a `lean_lag` the lean begins that share of the movement after the crouch (the
    // head goes down before it goes forward, under a board above).
    const double sl =
        lean_lag > 0.0
            ? MinimumJerk((tau - trunk_start - lean_lag) / (1.0 - trunk_start - lean_lag)).s
            : st;
    lean_ = lean0 + (lean - lean0) * sl;
    crouch_ = crouch0 + (crouch - crouch0) * st;
    // The elbow posture follows the hand: toward elbow_mid_B with the first sub-movement,
    // then to elbow_end_B.
    elbow_B_ = elbow0_B + (elbow_mid_B - elbow0_B) * s1 + (elbow_end_B - elbow_mid_B) * s2;
    if (rewrite != nullptr) {
      BodyCommand& c = rewrite->cmd;
      c.right_hand.R_WHand = X.linear();
      c.right_hand.p_WHand = X.translation();
      c.right_hand.elbow_hint_W = X_WB.linear() * elbow_B_;
      c.lean = lean_;
      c.crouch = crouch_;
      rewrite->hand_flight = flight;
      rewrite->hand_swings = false;
      continue;
    }
    // The feet step only while the base moves (not while the hand is drawn out first); the
    // step amplitude rises over the first two fifths of the base's movement, so the foot
    // that swings forward in a step back does so once the body is on its way back.
    const bool feet = stepping && tau > trunk_start;
    const double step =
        feet ? 0.25 * MinimumJerk((tau - trunk_start) / (0.4 * (1.0 - trunk_start))).s : 0.0;
    if (feet) {
      base_ = base0 + base_shift * st;
      phase_ += 2.0 * kPi * walk_.step_hz * kDt;
    }
    Emit(X, step, flight, feet ? 0.2 : 0.0);
    frames.back().feet_still = trunk_start > 0.0 && tau <= trunk_start;
  }
  // The hand now rests at `target`; keep it relative to the (still) base.
  hand_rel_ = BaseFrame(base_, yaw_).inverse() * target;
  return overlap;
}

double BodyMoves::PacedDuration(const Eigen::Vector3d& from, const Eigen::Vector3d& via,
                                const Eigen::Vector3d& to, double duration,
                                double first_share) const {
  // A minimum-jerk movement of length D over T peaks at kMinimumJerkPeak D / T.
  constexpr double kMinimumJerkPeak = 1.875;
  const double v = hands_.peak_speed_m_per_sec;
  const double first = kMinimumJerkPeak * (via - from).norm() / (v * first_share);
  const double second =
      kMinimumJerkPeak * (to - via).norm() / (v * (1.0 - hands_.second_start_share));
  return std::max({duration, first, second});
}

int BodyMoves::HandToSite(const Site& site, const Eigen::Isometry3d& pre, double duration,
                          int overlap, int max_overlap) {
  constexpr int kPostures = 3 * kNumElbowVariants;
  // The variants after the postures (each with the site's own elbow posture).
  // The last two: the hand first rises in front of the right shoulder to the height of the
  // highest pre-grasp point, then goes in and down (over a table edge at the height of the
  // hanging hand, which the straight way to the pre-grasp point meets), with the whole and with
  // no overlap.
  constexpr int kShortSteps = kPostures, kDuck = kPostures + 1, kHalfOverlap = kPostures + 2,
                kNoOverlap = kPostures + 3, kRiseFirst = kPostures + 4,
                kRiseFirstNoOverlap = kPostures + 5;
  int used = overlap;
  Guarded(
      kRiseFirstNoOverlap + 1,
      [&](int v) {
        const int posture = v < kPostures ? v : 0;
        const int share = v == kHalfOverlap                             ? 2
                          : v == kNoOverlap || v == kRiseFirstNoOverlap ? 0
                                                                        : 1;
        const int asked = share == 0 ? 0 : overlap / share;
        const Eigen::Vector3d& elbow = kElbowVariants_B[(site.elbow + posture) % kNumElbowVariants];
        Eigen::Isometry3d p = pre;
        p.translation().z() += (posture / kNumElbowVariants) * hands_.pre_lift_step_m;
        if (v >= kRiseFirst) {
          const Eigen::Vector2d facing = -site.outward;
          p.translation().head<2>() = site.base + hands_.rise_front_m * facing -
                                      kShoulderOffset * p_.height_scale * LeftOf(facing);
          p.translation().z() = pre.translation().z() + 2 * hands_.pre_lift_step_m;
        }
        const size_t before = frames.size();
        used =
            MoveHand(p, site.X_WHand, duration, site.lean, site.crouch, true,
                     Eigen::Vector2d::Zero(), 0.0, elbow, elbow, asked,
                     v == kDuck ? hands_.duck_lean_lag : 0.0, share == 0 ? 0 : max_overlap / share);
        const size_t onset = before - static_cast<size_t>(used);
        // kShortSteps: the last steps of the arrival get short while the trunk bends (the
        // crouch moves the thighs forward, into a table edge next to the stand point).
        if (v == kShortSteps)
          ShortenSteps(onset, static_cast<size_t>(used), hands_.short_arrival_step);
      },
      static_cast<size_t>(std::max(overlap, max_overlap)));
  return used;
}

void BodyMoves::ShortenSteps(size_t first, size_t count, double scale) {
  for (size_t k = 0; k < count && first + k < frames.size(); ++k) {
    const double w = MinimumJerk(2.0 * static_cast<double>(k + 1) / count).s;
    frames[first + k].cmd.gait_amplitude *= 1.0 - (1.0 - scale) * w;
  }
  for (size_t k = first + count; k > 0 && k < frames.size(); ++k) {
    double& amp = frames[k].cmd.gait_amplitude;
    if (amp <= frames[k - 1].cmd.gait_amplitude) break;
    amp = frames[k - 1].cmd.gait_amplitude;
  }
}

void BodyMoves::Retract(const Eigen::Isometry3d& out, const Eigen::Isometry3d& to,
                        const Eigen::Vector2d& step) {
  Eigen::Vector2d draw = out.translation().head<2>() - HandWorld().translation().head<2>();
  if (draw.norm() > 1e-6) draw.normalize();
  Guarded(3 * kNumElbowVariants, [&](int v) {
    const int lift = v / kNumElbowVariants;
    Eigen::Isometry3d higher = out;
    higher.translation().z() +=
        lift == 0 ? 0.0 : (lift == 1 ? hands_.retract_lift_m : hands_.far_draw_up_m);
    if (lift == 2) higher.translation().head<2>() += hands_.far_draw_back_m * draw;
    MoveHand(higher, to, RetractSec(), 0.0, 0.0, false, step, hands_.retract_trunk_start,
             v % kNumElbowVariants == 0 ? elbow_B_ : kElbowVariants_B[v % kNumElbowVariants]);
  });
}

double BodyMoves::RetractSec() const { return m_.retract_sec * hands_.retract_factor; }

int BodyMoves::RetractTail() const {
  return static_cast<int>(std::lround(RetractSec() * 0.5 * kFps));
}

}  // namespace intentsim::sim::scripted
