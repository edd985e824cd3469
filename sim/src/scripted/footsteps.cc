#include "scripted/footsteps.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "angles.h"
#include "scripted/body_moves.h"
#include "scripted/planning_world.h"

namespace intentsim::sim::scripted {
namespace {

constexpr int kNumFeet = 2;  // indexed by Leg: left, right

int Frames(double sec) { return std::max(1, static_cast<int>(std::lround(sec * kFps))); }

// A flat foot on the floor: its ankle's floor point and heading.
struct Plant {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double yaw = 0.0;
};

// One step of one foot.
struct Swing {
  int lift = 0;  // the first frame off the floor
  int land = 0;  // the first frame down again
  Plant to;
  bool walk = false;  // a walking step (heel-toe roll), else a short step while standing
  double amp = 0.0;   // gait amplitude at the lift-off
};

Eigen::Vector2d Rotate(double yaw, const Eigen::Vector2d& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

class FootstepPlanner {
 public:
  FootstepPlanner(const ParticipantParams& participant, const PostureComposer& composer,
                  std::vector<ScriptFrame>* frames, PlanningWorld* planning)
      : p_(participant),
        planning_(planning),
        g_(participant.motion.gait),
        legs_(composer.legs()),
        shoulder_height_(composer.shoulder_height()),
        min_knee_flex_(composer.params().min_knee_flex),
        frames_(*frames),
        n_(static_cast<int>(frames->size())),
        swing_width_(2.0 * kPi * (1.0 - g_.stance_share)),
        phi_off_(-kPi * (1.0 - g_.stance_share)),
        // The swing's horizontal profile over normalised time: minimum-jerk ramps up and down,
        // constant speed between (a foot swings about 3.6 times faster than the walk).
        swing_profile_(1.0, 1.0 / (1.0 - g_.swing_ramp_share), g_.swing_ramp_share) {
    // A walk sets off with the right foot at plant_share of its stance, under its hip, and the
    // left one in its swing (or the other way round, half a stride on).
    phi_start_ = swing_width_ + g_.plant_share * 2.0 * kPi * g_.stance_share - kPi + phi_off_;
  }

  void Run() {
    if (n_ == 0) return;
    FindWalks();
    PlaceFeet();
    PhaseTheRest();
    Pose();
    LowerPelvis();
    if (planning_ != nullptr) ClearFurniture();
  }

 private:
  // The phase of `foot` from the start of its swing window, unwrapped: it swings while this is
  // within [0, swing_width_) modulo 2 pi (the left foot's window is centred on phase 0, as the
  // sinusoidal legs' swing).
  double Local(double phase, int foot) const {
    return phase + (foot == static_cast<int>(Leg::kRight) ? kPi : 0.0) - phi_off_;
  }

  // Step length of a walk at `speed` (m/s), metres.
  double StepLength(double speed) const {
    return p_.height_scale * std::sqrt(g_.walk_ratio_m_s * speed);
  }

  // Where `foot` stands under its hip in frame k.
  Plant Home(int k, int foot) const {
    const BodyCommand& c = frames_[k].cmd;
    return {c.p_W_base + Rotate(c.yaw, legs_.p_BHip[foot].head<2>()), c.yaw};
  }

  bool Walking(int k) const { return frames_[k].walking; }

  // The walks: [first, end) of each.
  void FindWalks() {
    next_still_.assign(n_ + 1, n_);
    for (int k = n_ - 1; k >= 0; --k)
      next_still_[k] = frames_[k].feet_still ? k : next_still_[k + 1];
    old_phase_.resize(n_);
    phase_.assign(n_, 0.0);
    for (int k = 0; k < n_; ++k) old_phase_[k] = frames_[k].cmd.gait_phase;
    runs_.clear();
    for (int k = 0; k < n_; ++k) {
      if (!Walking(k) || (k > 0 && Walking(k - 1))) continue;
      int e = k;
      while (e < n_ && Walking(e)) ++e;
      runs_.emplace_back(k, e);
    }
    start_offset_.assign(runs_.size(), 0.0);
    end_offset_.assign(runs_.size(), 0.0);
  }

  // The gait phase of walk `r`: it sets off with `first` (a foot) in its swing, the other under
  // its hip; with no foot given, at the set-off phase nearest to where the phase would be.
  void PhaseWalk(size_t r, int first) {
    const auto [a, b] = runs_[r];
    const double expected = old_phase_[a] + (r > 0 ? end_offset_[r - 1] : 0.0);
    // phi_start_: the left foot swings first; half a stride on, the right one.
    double start = phi_start_ + std::round((expected - phi_start_) / kPi) * kPi;
    const bool left_first = std::fmod(std::abs(std::round((start - phi_start_) / kPi)), 2.0) < 0.5;
    if (first >= 0 && left_first != (first == static_cast<int>(Leg::kLeft))) {
      start += start < expected ? kPi : -kPi;
    }
    phase_[a] = start;
    for (int k = a + 1; k < b; ++k) {
      const double step = (frames_[k].cmd.p_W_base - frames_[k - 1].cmd.p_W_base).norm();
      // One step is pi of phase.
      phase_[k] = phase_[k - 1] + (step > 1e-12 ? kPi * step / StepLength(step * kFps) : 0.0);
    }
    start_offset_[r] = phase_[a] - old_phase_[a];
    end_offset_[r] = phase_[b - 1] - old_phase_[b - 1];
  }

  // The frames between the walks keep their phase shifted by an offset that moves from one
  // walk's to the next; the right hand's swing goes with the new phase.
  void PhaseTheRest() {
    const std::vector<double>& old = old_phase_;
    const auto& runs = runs_;
    for (int k = 0; k < n_; ++k) {
      if (Walking(k)) continue;
      // The walks before and after frame k.
      const auto next = std::lower_bound(runs.begin(), runs.end(), std::make_pair(k, 0));
      double shift = 0.0;
      if (runs.empty()) {
        shift = 0.0;
      } else if (next == runs.begin()) {
        shift = start_offset_.front();
      } else if (next == runs.end()) {
        shift = end_offset_.back();
      } else {
        const size_t r = static_cast<size_t>(next - runs.begin());
        const int gap_start = runs[r - 1].second, gap_end = runs[r].first;
        const double tau = static_cast<double>(k - gap_start + 1) / (gap_end - gap_start + 1);
        shift = end_offset_[r - 1] + (start_offset_[r] - end_offset_[r - 1]) * MinimumJerk(tau).s;
      }
      phase_[k] = old[k] + shift;
    }
    const PostureParams& posture = p_.motion.posture;
    // The swing goes over to the new phase gradually from a frame whose hand does not swing
    // (a reach that begins during the arrival rewrites the hand from pass 1's swing, a held
    // object) and back to pass 1's before the next one: over hand_fade frames, minimum-jerk.
    auto swings = [&](int k) { return frames_[k].hand_swings && frames_[k].held < 0; };
    const int hand_fade = Frames(g_.hand_swing_fade_sec);
    std::vector<int> to_fixed(n_ + 1, hand_fade);
    for (int k = n_ - 1; k >= 0; --k)
      to_fixed[k] = swings(k) ? std::min(hand_fade, to_fixed[k + 1] + 1) : 0;
    int from_fixed = hand_fade;
    turn_.assign(n_, 0.0);
    for (int k = 0; k < n_; ++k) {
      ScriptFrame& f = frames_[k];
      BodyCommand& c = f.cmd;
      from_fixed = swings(k) ? std::min(hand_fade, from_fixed + 1) : 0;
      if (swings(k)) {
        const double fade =
            MinimumJerk(static_cast<double>(std::min(from_fixed, to_fixed[k])) / hand_fade).s;
        const double turn =
            fade * (RightArmSwing(posture, c.gait_amplitude, c.arm_tuck, phase_[k]) -
                    RightArmSwing(posture, c.gait_amplitude, c.arm_tuck, old[k]));
        turn_[k] = turn;
        SwingHand(turn, &c);
      }
      c.gait_phase = phase_[k];
    }
  }

  // Turns the right-hand target of `c` by `angle` more about the shoulder (the walking hand's
  // swing, SwingAboutShoulder; the drawn-in shift is added after the swing, as BodyMoves'
  // walking hand does).
  void SwingHand(double angle, BodyCommand* c) const {
    if (angle == 0.0) return;
    const Eigen::Isometry3d X_WB = BaseFrame(c->p_W_base, c->yaw);
    Eigen::Isometry3d X_BH = Eigen::Isometry3d::Identity();
    X_BH.linear() = X_WB.linear().transpose() * c->right_hand.R_WHand;
    X_BH.translation() = X_WB.inverse() * c->right_hand.p_WHand;
    const Eigen::Vector3d shift = c->arm_tuck * p_.motion.walking.tucked_hand_shift_B;
    X_BH.translation() -= shift;
    X_BH = SwingAboutShoulder(shoulder_height_, angle) * X_BH;
    X_BH.translation() += shift;
    const Eigen::Isometry3d X_WH = X_WB * X_BH;
    c->right_hand.R_WHand = X_WH.linear();
    c->right_hand.p_WHand = X_WH.translation();
  }

  // The walking step of `foot` lifting at frame k in its swing window `window` (none when the
  // recording ends first).
  std::optional<Swing> WalkStep(int k, int foot, double window) const {
    const double land_at = window * 2.0 * kPi + swing_width_;
    const double under_at = land_at + g_.plant_share * 2.0 * kPi * g_.stance_share;
    const int max_swing = Frames(g_.max_swing_sec);
    Swing s;
    s.lift = k;
    s.walk = true;
    s.amp = std::clamp(frames_[k].cmd.gait_amplitude, 0.0, 1.0);
    int j = k + 1;
    s.land = -1;
    for (; j < n_ && Walking(j) && j - k <= max_swing; ++j) {
      if (Local(phase_[j], foot) >= land_at) {
        s.land = j;
        break;
      }
    }
    // The walk ends first: the foot lands all the same.
    if (s.land < 0) s.land = std::clamp(j, k + Frames(g_.min_swing_sec), k + max_swing);
    s.land = std::min(s.land, n_ - 1);
    // Down and rolled flat before legs that stand still (ScriptFrame::feet_still); a swing
    // that has no time for it is not taken.
    if (next_still_[k] < n_) {
      s.land = std::min(s.land, next_still_[k] - 1 - Frames(g_.loading_max_sec));
      if (s.land - k < Frames(g_.min_swing_sec)) return std::nullopt;
    }
    if (s.land <= k) return std::nullopt;
    // Under the hip as it will be at plant_share of the stance (or where the walk ends).
    int u = s.land;
    const int max_u = s.land + 3 * max_swing;
    while (u + 1 < n_ && u < max_u && Walking(u) && Walking(u + 1) &&
           Local(phase_[u], foot) < under_at) {
      ++u;
    }
    s.to = Home(u, foot);
    LimitLead(&s);
    return s;
  }

  // A short step of `foot` lifting at frame k (none when the recording ends first); `walking`:
  // a walk's catching up (its place may be in the walk), else while standing.
  std::optional<Swing> ShortStep(int k, int foot, bool walking) const {
    Swing s;
    s.lift = k;
    s.land = std::min(k + Frames(g_.shuffle_sec), n_ - 1);
    if (s.land <= k || next_still_[k] <= s.land) return std::nullopt;
    int t = std::min(s.land + Frames(g_.shuffle_lead_sec), n_ - 1);
    for (int j = k + 1; j <= t && !walking; ++j) {
      if (Walking(j)) {
        t = j - 1;
        break;
      }
    }
    s.to = Home(std::max(t, k), foot);
    LimitLead(&s);
    return s;
  }

  // A step's plant turned ahead of the body at the landing by at most 0.8 of the twist limit.
  void LimitLead(Swing* s) const {
    const double body = frames_[s->land].cmd.yaw;
    const double ahead = WrapAngle(s->to.yaw - body);
    const double limit = 0.8 * g_.max_twist_deg * kDegToRad;
    if (std::abs(ahead) > limit) s->to.yaw = body + std::copysign(limit, ahead);
  }

  // Pivots a planted foot on the ball of the foot (the toe joint) so that it is turned at most
  // max_twist_deg from `yaw`.
  void LimitTwist(double yaw, Plant* plant) const {
    const double limit = g_.max_twist_deg * kDegToRad;
    const double twist = WrapAngle(plant->yaw - yaw);
    if (std::abs(twist) <= limit) return;
    const double to = plant->yaw - twist + std::copysign(limit, twist);
    const Eigen::Vector2d toe = plant->p + Rotate(plant->yaw, legs_.p_AToe.head<2>());
    plant->yaw = to;
    plant->p = toe - Rotate(to, legs_.p_AToe.head<2>());
  }

  // The feet's plants and steps, frame by frame.
  void PlaceFeet() {
    struct Foot {
      Plant plant;
      int swing = -1;  // index into swings_ while in the air
      int landed = std::numeric_limits<int>::min() / 2;
      double last_window = -std::numeric_limits<double>::infinity();
    };
    Foot feet[kNumFeet];
    for (int f = 0; f < kNumFeet; ++f) {
      feet[f].plant = Home(0, f);
      swings_[f].clear();
      plants_[f].assign(n_, Plant{});
    }
    const int min_ds = Frames(g_.min_double_support_sec);
    const int lead = Frames(g_.shuffle_lead_sec);
    size_t next_walk = 0;
    // How far `foot` is out of its place under the hip in frame j, in tolerances: the larger
    // of the distance and the turn, or (`sum`) both.
    auto out_of_place = [&](const Foot& foot, int j, int f, bool sum) {
      const Plant home = Home(j, f);
      const double away = (foot.plant.p - home.p).norm() / g_.step_tolerance_m;
      const double turned =
          std::abs(WrapAngle(foot.plant.yaw - home.yaw)) / (g_.step_tolerance_deg * kDegToRad);
      return sum ? away + turned : std::max(away, turned);
    };
    for (int k = 0; k < n_; ++k) {
      for (int f = 0; f < kNumFeet; ++f) {
        Foot& foot = feet[f];
        if (foot.swing >= 0 && k >= swings_[f][foot.swing].land) {
          foot.plant = swings_[f][foot.swing].to;
          foot.swing = -1;
          foot.landed = k;
        }
      }
      if (next_walk < runs_.size() && k == runs_[next_walk].first) {
        // A walk sets off: the foot further out of its place (where the walk's first steps
        // are) swings first, unless both are about as far.
        const int ahead = std::min(runs_[next_walk].second - 1, k + lead);
        const double out_l = out_of_place(feet[0], ahead, 0, true);
        const double out_r = out_of_place(feet[1], ahead, 1, true);
        PhaseWalk(next_walk, std::abs(out_l - out_r) < 0.3 ? -1 : (out_l > out_r ? 0 : 1));
        ++next_walk;
        for (Foot& foot : feet) foot.last_window = -std::numeric_limits<double>::infinity();
      }
      const bool both_down = feet[0].swing < 0 && feet[1].swing < 0;
      if (both_down && Walking(k)) {
        bool lifted = false;
        for (int f = 0; f < kNumFeet; ++f) {
          const double local = Local(phase_[k], f);
          const double window = std::floor(local / (2.0 * kPi));
          if (local - window * 2.0 * kPi < swing_width_ && window != feet[f].last_window &&
              k > feet[f].landed) {
            feet[f].last_window = window;
            if (const auto s = WalkStep(k, f, window)) {
              swings_[f].push_back(*s);
              feet[f].swing = static_cast<int>(swings_[f].size()) - 1;
              lifted = true;
            }
            break;
          }
        }
        // A foot left further behind than a step (the walk set off before it could step, or
        // slows down to a stop) catches up with a short step.
        const double speed =
            k > 0 ? (frames_[k].cmd.p_W_base - frames_[k - 1].cmd.p_W_base).norm() * kFps : 0.0;
        const double behind = std::max(StepLength(speed), 2.0 * g_.step_tolerance_m);
        for (int f = 0; f < kNumFeet && !lifted; ++f) {
          if (k - feet[f].landed < min_ds || k - feet[1 - f].landed < min_ds) continue;
          if ((feet[f].plant.p - Home(k, f).p).norm() <= behind) continue;
          if (const auto s = ShortStep(k, f, true)) {
            swings_[f].push_back(*s);
            feet[f].swing = static_cast<int>(swings_[f].size()) - 1;
            lifted = true;
          }
        }
      } else if (both_down) {
        // The foot furthest out of its place steps.
        int best = -1;
        double worst = 1.0;
        for (int f = 0; f < kNumFeet; ++f) {
          if (k - feet[f].landed < min_ds || k - feet[1 - f].landed < min_ds) continue;
          const double out = out_of_place(feet[f], k, f, false);
          if (out > worst) {
            worst = out;
            best = f;
          }
        }
        if (best >= 0) {
          if (const auto s = ShortStep(k, best, false)) {
            swings_[best].push_back(*s);
            feet[best].swing = static_cast<int>(swings_[best].size()) - 1;
          }
        }
      }
      for (int f = 0; f < kNumFeet; ++f) {
        if (feet[f].swing < 0) LimitTwist(frames_[k].cmd.yaw, &feet[f].plant);
        plants_[f][k] = feet[f].plant;
      }
    }
  }

  // The foot on `plant` rolled by `pitch`: about the heel (< 0) or the toe joint (> 0).
  FootTarget Rolled(const Plant& plant, double pitch) const {
    const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(plant.yaw, Eigen::Vector3d::UnitZ()).matrix();
    const Eigen::Matrix3d R = R_yaw * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).matrix();
    const Eigen::Vector3d flat(plant.p.x(), plant.p.y(), legs_.sole);
    FootTarget t;
    t.yaw = plant.yaw;
    t.pitch = pitch;
    t.p_WAnkle = flat;
    if (pitch < 0.0) {
      t.p_WAnkle = flat + R_yaw * legs_.p_AHeel - R * legs_.p_AHeel;
    } else if (pitch > 0.0) {
      t.p_WAnkle = flat + R_yaw * legs_.p_AToe - R * legs_.p_AToe;
      t.toe = -pitch;
    }
    return t;
  }

  // The feet's targets of every frame: the stances with their heel-toe roll, then the swings.
  void Pose() {
    const int loading_max = Frames(g_.loading_max_sec), rise_max = Frames(g_.heel_rise_max_sec);
    for (int f = 0; f < kNumFeet; ++f) {
      targets_[f].assign(n_, FootTarget{});
      const std::vector<Swing>& sw = swings_[f];
      // Stances: before the first swing, between two, after the last.
      for (size_t i = 0; i <= sw.size(); ++i) {
        const Swing* before = i > 0 ? &sw[i - 1] : nullptr;
        const Swing* after = i < sw.size() ? &sw[i] : nullptr;
        const int start = before ? before->land : 0, end = after ? after->lift : n_;
        const int len = end - start;
        if (len <= 0) continue;
        const double strike =
            before && before->walk ? g_.heel_strike_pitch_deg * kDegToRad * before->amp : 0.0;
        const double toe_off =
            after && after->walk ? g_.toe_off_pitch_deg * kDegToRad * after->amp : 0.0;
        int n_load = strike > 0.0 ? std::min(loading_max,
                                             static_cast<int>(std::lround(g_.loading_share * len)))
                                  : 0;
        int n_rise = toe_off > 0.0
                         ? std::min(rise_max,
                                    static_cast<int>(std::lround((1.0 - g_.heel_rise_share) * len)))
                         : 0;
        n_load = std::max(n_load, strike > 0.0 ? 1 : 0);
        n_rise = std::max(n_rise, toe_off > 0.0 ? 1 : 0);
        for (int k = start; k < end; ++k) {
          double pitch = 0.0;
          if (k - start < n_load) {
            pitch = -strike * (1.0 - MinimumJerk(static_cast<double>(k - start) / n_load).s);
          } else if (k >= end - n_rise) {
            pitch = toe_off * MinimumJerk(static_cast<double>(k - (end - 1 - n_rise)) / n_rise).s;
          }
          targets_[f][k] = Rolled(plants_[f][k], pitch);
        }
      }
      // Swings: from the pose before the lift-off to the heel strike at the landing; the
      // foot's turn relative to the body goes from the one to the other.
      for (const Swing& s : sw) {
        const int before = std::max(0, s.lift - 1);
        const FootTarget a = s.lift > 0 ? targets_[f][before] : Rolled(plants_[f][0], 0.0);
        const FootTarget b = targets_[f][s.land];
        const double lift =
            g_.shuffle_lift_m + (s.walk ? (g_.swing_lift_m - g_.shuffle_lift_m) * s.amp : 0.0);
        const double twist_a = WrapAngle(a.yaw - frames_[before].cmd.yaw);
        const double twist_b = WrapAngle(b.yaw - frames_[s.land].cmd.yaw);
        for (int k = s.lift; k < s.land; ++k) {
          const double tau = static_cast<double>(k - s.lift + 1) / (s.land - s.lift + 1);
          // The foot is over its plant point a tenth of the swing before it touches down
          // (it does not glide in over the floor).
          const double m = swing_profile_.Distance(std::min(1.0, tau / 0.9));
          // The ankle rises early in the swing (the knee flexes, the heel comes up behind)
          // and comes down to the heel strike: tau^2 (1 - tau)^3, highest at 0.4.
          const double bump = 3125.0 / 108.0 * tau * tau * std::pow(1.0 - tau, 3);
          FootTarget& t = targets_[f][k];
          t.p_WAnkle = a.p_WAnkle + (b.p_WAnkle - a.p_WAnkle) * m;
          t.p_WAnkle.z() += lift * bump;
          t.yaw = frames_[k].cmd.yaw + twist_a + (twist_b - twist_a) * m;
          t.pitch = a.pitch + (b.pitch - a.pitch) * m;
          t.toe = -std::max(0.0, t.pitch);
        }
      }
    }
  }

  // The pelvis drop: where an ankle target lies further from its hip than the leg reaches
  // (the knee at min_knee_flex), the base goes down, and never above pass 1's pelvis; smoothed (a
  // running maximum, then two running means, which keep it at least as deep as needed).
  void LowerPelvis() {
    std::vector<double> need(n_, 0.0);
    for (int k = 0; k < n_; ++k) {
      const BodyCommand& c = frames_[k].cmd;
      const double hip_z = legs_.standing_height - std::max(0.0, c.crouch);
      for (int f = 0; f < kNumFeet; ++f) {
        const Eigen::Vector2d hip = c.p_W_base + Rotate(c.yaw, legs_.p_BHip[f].head<2>());
        const Eigen::Vector3d& ankle = targets_[f][k].p_WAnkle;
        const double reach = legs_.Reach(static_cast<Leg>(f), min_knee_flex_) - 1e-6;
        const double d = (ankle.head<2>() - hip).norm();
        const double top = ankle.z() + (d < reach ? std::sqrt(reach * reach - d * d) : 0.0);
        need[k] = std::max(need[k], std::clamp(hip_z - top, 0.0, g_.max_pelvis_drop_m));
      }
      // Never above pass 1's pelvis (its swinging legs' dip, PostureParams::pelvis_bob, at the
      // pass-1 phase): the trunk and head stay as low as pass 1 checked them, under a board.
      const double amp = std::clamp(c.gait_amplitude, 0.0, 1.0);
      need[k] = std::max(need[k], p_.motion.posture.pelvis_bob * amp * 0.5 *
                                      (1.0 + std::cos(2.0 * old_phase_[k])));
    }
    const int w = static_cast<int>(std::lround(g_.pelvis_smooth_sec * kFps));
    auto window = [&](const std::vector<double>& in, int half, bool max) {
      std::vector<double> out(n_);
      for (int k = 0; k < n_; ++k) {
        const int lo = std::max(0, k - half), hi = std::min(n_ - 1, k + half);
        double acc = 0.0;
        for (int j = lo; j <= hi; ++j) acc = max ? std::max(acc, in[j]) : acc + in[j];
        out[k] = max ? acc : acc / (hi - lo + 1);
      }
      return out;
    };
    std::vector<double> drop = need;
    if (w > 0) drop = window(window(window(need, 2 * w, true), w, false), w, false);
    drop_.resize(n_);
    for (int k = 0; k < n_; ++k) {
      FeetCommand feet;
      feet.left = targets_[0][k];
      feet.right = targets_[1][k];
      feet.pelvis_drop = drop_[k] = std::max(drop[k], need[k]);
      frames_[k].cmd.feet = feet;
    }
  }

  // Where a planted leg or the body above the hips goes deeper than plan_clearance_m into the
  // furniture (the plan does not see it; pass 1 checked its movements with the swinging legs,
  // its gait phase, its pelvis height and its right hand's swing), that part goes over to pass
  // 1's: a leg to the swinging leg of the frame's pass-1 gait phase, the body above (the left
  // arm and the trunk swing with the gait phase) to the pass-1 phase and right-hand swing; fully in
  // the frames in contact and blended in and out over GaitParams::furniture_blend_sec
  // (minimum-jerk) around them; the pelvis drop goes over to pass 1's pelvis height with the part
  // that went over the most. The blends are checked again and widened where they are in contact.
  // Frames are checked as in pass 1: every second one, both neighbours of one in contact, and the
  // last.
  void ClearFurniture() {
    constexpr int kParts = PlanningWorld::kNumParts, kUpper = PlanningWorld::kUpperBody;
    const double clear = p_.motion.clearance.plan_clearance_m;
    const double enough = 1.5 * clear;
    const int ramp = Frames(g_.furniture_blend_sec);
    std::vector<char> bad[kParts];
    for (int q = 0; q < kParts; ++q) bad[q].assign(n_, 0);
    double depth[kParts];
    bool any = false;
    auto check = [&](int k) {
      planning_->PartPenetrations(frames_[k].cmd, enough, depth);
      bool touch = false;
      for (int q = 0; q < kParts; ++q) {
        touch = touch || depth[q] > 0.0;
        if (depth[q] > clear) bad[q][k] = 1, any = true;
      }
      return touch;
    };
    for (int k = 0; k < n_; k += 2) {
      if (check(k)) {
        if (k > 0) check(k - 1);
        if (k + 1 < n_) check(k + 1);
      }
    }
    if (n_ > 0) check(n_ - 1);
    if (!any) return;
    std::vector<double> weight[kParts];
    for (int q = 0; q < kParts; ++q) weight[q].assign(n_, 0.0);
    std::vector<double> new_phase(n_), applied(n_, 0.0), phase_back(n_, 0.0);
    double turns = 0.0;  // applied: the hand swing taken back
    for (int k = 0; k < n_; ++k) new_phase[k] = frames_[k].cmd.gait_phase;
    // Pass 1's legs of frame k as foot targets, and its pelvis drop.
    Eigen::VectorXd values = Eigen::VectorXd::Zero(kNumJointColumns);
    HumanPose pose;
    auto pass1 = [&](int k, FootTarget old[kNumFeet], double* old_drop) {
      BodyCommand c = frames_[k].cmd;
      c.feet.reset();
      c.gait_phase = old_phase_[k];
      planning_->composer().ComposeBody(c, values, &pose);
      const HumanJoint ankle[kNumFeet] = {HumanJoint::kLAnkle, HumanJoint::kRAnkle};
      for (int f = 0; f < kNumFeet; ++f) {
        old[f].p_WAnkle = pose[ankle[f]].translation();
        old[f].yaw = c.yaw;
      }
      *old_drop = std::max(0.0, legs_.standing_height - std::max(0.0, c.crouch) - values[2]);
    };
    // The runs of ScriptFrame::feet_still frames, each with the frame before it: [first, end).
    std::vector<std::pair<int, int>> still_runs;
    for (int k = 0; k < n_; ++k) {
      if (!frames_[k].feet_still || (k > 0 && frames_[k - 1].feet_still)) continue;
      int e = k;
      while (e < n_ && frames_[e].feet_still) ++e;
      still_runs.emplace_back(std::max(0, k - 1), e);
    }
    for (int round = 0; round < 4 && any; ++round) {
      any = false;
      // The weights: 1 in the frames in contact, minimum-jerk down to 0 over `ramp` frames on
      // either side; legs that stand still (ScriptFrame::feet_still, from the frame before) go
      // over fully or not at all.
      std::vector<int> changed;
      std::vector<int> dist(n_);
      for (int q = 0; q < kParts; ++q) {
        for (bool again = true; again;) {
          for (int k = 0; k < n_; ++k) {
            dist[k] = bad[q][k] ? 0 : (k > 0 ? dist[k - 1] + 1 : ramp + 1);
          }
          for (int k = n_ - 2; k >= 0; --k) dist[k] = std::min(dist[k], dist[k + 1] + 1);
          again = false;
          for (const auto& [a, b] : still_runs) {
            const bool near =
                std::any_of(dist.begin() + a, dist.begin() + b, [&](int d) { return d <= ramp; });
            if (!near || std::all_of(bad[q].begin() + a, bad[q].begin() + b,
                                     [](char x) { return x != 0; })) {
              continue;
            }
            std::fill(bad[q].begin() + a, bad[q].begin() + b, 1);
            again = true;
          }
        }
        for (int k = 0; k < n_; ++k) {
          if (dist[k] > ramp) continue;
          const double w = 1.0 - MinimumJerk(static_cast<double>(dist[k]) / (ramp + 1)).s;
          if (w > weight[q][k]) {
            weight[q][k] = w;
            changed.push_back(k);
          }
        }
      }
      std::sort(changed.begin(), changed.end());
      changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
      // The phase difference pass 1 - plan, continuous over each run of frames whose upper body
      // goes back (both phases are; wrapping it per frame would jump by 2 pi where it passes
      // pi): the whole turns nearest it at the run's first frame taken off.
      for (int k = 0; k < n_; ++k) {
        const double d = old_phase_[k] - new_phase[k];
        if (weight[kUpper][k] > 0.0 && (k == 0 || weight[kUpper][k - 1] <= 0.0)) {
          turns = 2.0 * kPi * std::round(d / (2.0 * kPi));
        }
        phase_back[k] = d - turns;
      }
      for (const int k : changed) {
        FootTarget old[kNumFeet];
        double old_drop = 0.0;
        pass1(k, old, &old_drop);
        BodyCommand& c = frames_[k].cmd;
        FeetCommand& feet = *c.feet;
        for (int f = 0; f < kNumFeet; ++f) {
          const double w = weight[f][k];
          const FootTarget& a = targets_[f][k];
          FootTarget& t = f == 0 ? feet.left : feet.right;
          t.p_WAnkle = a.p_WAnkle + w * (old[f].p_WAnkle - a.p_WAnkle);
          t.yaw = a.yaw + w * WrapAngle(old[f].yaw - a.yaw);
          t.pitch = (1.0 - w) * a.pitch;
          t.toe = (1.0 - w) * a.toe;
        }
        const double wu = weight[kUpper][k];
        c.gait_phase = new_phase[k] + wu * phase_back[k];
        SwingHand(-(wu - applied[k]) * turn_[k], &c);
        applied[k] = wu;
        const double w = std::max({weight[0][k], weight[1][k], wu});
        feet.pelvis_drop = drop_[k] + w * (old_drop - drop_[k]);
      }
      // The blends in contact widen the parts' going-over.
      for (const int k : changed) {
        planning_->PartPenetrations(frames_[k].cmd, enough, depth);
        for (int q = 0; q < kParts; ++q) {
          if (depth[q] > clear && weight[q][k] < 1.0) bad[q][k] = 1, any = true;
        }
      }
    }
  }

  const ParticipantParams& p_;
  PlanningWorld* planning_;  // for ClearFurniture; none: the plan only
  const GaitParams& g_;
  const LegGeometry& legs_;
  double shoulder_height_, min_knee_flex_;
  std::vector<ScriptFrame>& frames_;
  int n_;
  double swing_width_, phi_off_, phi_start_ = 0.0;
  WalkProfile swing_profile_;
  std::vector<double> phase_, old_phase_;          // per frame: the new gait phase, pass 1's
  std::vector<std::pair<int, int>> runs_;          // the walks' frames [first, end)
  std::vector<double> start_offset_, end_offset_;  // per walk: new minus pass 1's phase
  std::vector<Swing> swings_[kNumFeet];
  std::vector<Plant> plants_[kNumFeet];  // per frame: where the foot is down (the last plant)
  std::vector<FootTarget> targets_[kNumFeet];
  std::vector<double> drop_;     // per frame: the plan's pelvis drop
  std::vector<double> turn_;     // per frame: the right hand's swing added by the plan
  std::vector<int> next_still_;  // per frame: the first ScriptFrame::feet_still one from it
};

}  // namespace

void PlanFootsteps(const ParticipantParams& participant, const PostureComposer& composer,
                   std::vector<ScriptFrame>* frames, PlanningWorld* planning) {
  FootstepPlanner(participant, composer, frames, planning).Run();
}

}  // namespace intentsim::sim::scripted
