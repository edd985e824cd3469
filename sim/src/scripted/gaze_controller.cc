#include "scripted/gaze_controller.h"

#include <algorithm>
#include <cmath>

namespace intentsim::sim::scripted {

GazeControlParams::GazeControlParams(const GazeParams& g)
    : gaze(g),
      // A critically damped move covers 90 % of its step at omega t = 3.89.
      head_omega(3.89 / g.head_settle_sec),
      head_max_speed(g.head_max_speed_deg_per_sec * kDegToRad),
      eye_range(g.eye_range_deg * kDegToRad),
      // The eyes rest this far below the head's forward axis (down positive, as the pitch
      // angles).
      eye_rest(g.eye_rest_pitch_deg * kDegToRad),
      eye_residual_max(g.eye_residual_max_deg * kDegToRad) {}

GazeStepResult StepGaze(const GazeControlParams& params, const std::vector<Fixation>& fixations,
                        const GazeTargetFn& target_point, const GazeStepInputs& in,
                        std::mt19937_64* blink_rng, GazeControlState* state) {
  const GazeParams& gp = params.gaze;
  GazeControlState& s = *state;
  const double t = in.t_sec;
  const Eigen::Vector3d& p_eye = in.p_WE;
  GazeStepResult result;

  // Advance the fixation, start a saccade on a switch.
  bool switched = false, early = false;
  while (s.fixation + 1 < fixations.size() && fixations[s.fixation + 1].t <= t) {
    ++s.fixation;
    switched = true;
  }
  if (!switched && s.fixation + 1 < fixations.size() && fixations[s.fixation + 1].arrive) {
    // A fixation that must arrive at its time: start the saccade when the remaining time is
    // what the saccade needs to bring the ray within 0.1 m of the target.
    const Eigen::Vector3d target = target_point(fixations[s.fixation + 1].target);
    const double dist = (target - p_eye).norm();
    const double amp = std::acos(std::clamp(s.last_dir_W.dot((target - p_eye) / dist), -1.0, 1.0));
    const double within = std::atan2(gp.arrive_radius_m, dist);
    const double dur = SaccadeDurationSec(gp, amp / kDegToRad);
    double tau = 0.0;
    if (amp > within) {
      // MinimumJerk(tau).s = 1 - within / amp, by bisection (s is monotonic).
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (MinimumJerk(mid).s < 1.0 - within / amp ? lo : hi) = mid;
      }
      tau = 0.5 * (lo + hi);
    }
    if (t + tau * dur >= fixations[s.fixation + 1].t - 0.5 * kDt) {
      ++s.fixation;
      switched = early = true;
    }
  }
  if (switched) {
    const Fixation& now = fixations[s.fixation];
    s.previous_fixation = s.fixation > 0 ? s.fixation - 1 : 0;
    const Eigen::Vector3d to_new = (target_point(now.target) - p_eye).normalized();
    const double amp_deg = std::acos(std::clamp(s.last_dir_W.dot(to_new), -1.0, 1.0)) / kDegToRad;
    s.saccade_start_sec = early ? t : now.t;
    s.saccade_sec = SaccadeDurationSec(gp, amp_deg);
    // Arriving saccades land on the target (no hypometric primary, no blink).
    s.saccade_gain = amp_deg > gp.hypometric_min_deg && !now.arrive ? gp.hypometric_gain : 1.0;
    s.corrective_sec = SaccadeDurationSec(gp, amp_deg * (1.0 - s.saccade_gain));
    if (!now.arrive && amp_deg > gp.blink_shift_min_deg &&
        std::uniform_real_distribution<double>(0.0, 1.0)(*blink_rng) <
            gp.blink_on_large_shift_probability) {
      result.blink_sec =
          SampleLogNormal(*blink_rng, gp.blink_duration_median_sec, gp.blink_duration_sigma_log,
                          gp.shift_blink_min_sec, gp.shift_blink_max_sec);
    }
  }
  const Eigen::Vector3d d_est = GazeDirection(params, fixations, target_point, s, t, p_eye);

  // Head: its share of each shift beyond the dead zone; the eyes keep the rest of the shift as
  // their offset from the head while the fixation lasts (the head follows a target that moves
  // about the body). Toward the hand goal in reaches.
  auto angles = [&](const Eigen::Vector3d& v_W) {
    const Eigen::Vector3d v = in.R_WB.transpose() * v_W;
    return Eigen::Vector2d(std::atan2(v.x(), -v.y()), std::atan2(-v.z(), v.head<2>().norm()));
  };
  const Eigen::Vector2d g_ang = angles(d_est);
  const Eigen::Vector2d head(s.head_yaw, s.head_pitch);
  // Where the eyes go: the active fixation's target (the head moves with the saccade to it).
  const Eigen::Vector2d t_ang =
      angles((target_point(fixations[s.fixation].target) - p_eye).normalized());
  if (switched || !s.residual_set) {
    // The shift, from where the head points now to where the eyes go (about their rest).
    const Eigen::Vector2d shift(WrapAngle(t_ang.x() - head.x()),
                                t_ang.y() - params.eye_rest - head.y());
    const double amp = shift.norm();
    const double head_part = amp > 0.0 ? HeadShiftDeg(gp, amp / kDegToRad) * kDegToRad / amp : 0.0;
    s.eye_residual =
        shift - head_part * Eigen::Vector2d(shift.x(), gp.head_pitch_share * shift.y());
    if (s.eye_residual.norm() > params.eye_residual_max) {
      s.eye_residual *= params.eye_residual_max / s.eye_residual.norm();
    }
    s.residual_set = true;
  }
  Eigen::Vector2d goal(t_ang.x() - s.eye_residual.x(),
                       t_ang.y() - params.eye_rest - s.eye_residual.y());
  goal += s.clearance_offset;
  s.clearance_offset *= std::exp(-kDt / kClearanceMemorySec);
  if (in.p_WHandGoal) {
    const Eigen::Vector2d h_ang = angles((*in.p_WHandGoal - p_eye).normalized());
    goal = (1.0 - gp.head_hand_weight) * goal +
           gp.head_hand_weight * Eigen::Vector2d(h_ang.x(), h_ang.y() - params.eye_rest);
  }
  goal.x() =
      std::clamp(goal.x(), -gp.head_yaw_max_deg * kDegToRad, gp.head_yaw_max_deg * kDegToRad);
  goal.y() = std::clamp(goal.y(), -gp.head_pitch_up_max_deg * kDegToRad,
                        gp.head_pitch_down_max_deg * kDegToRad);
  // Critically damped toward the goal (semi-implicit Euler), the speed held to its limit.
  const double w = params.head_omega;
  const Eigen::Vector2d error(WrapAngle(goal.x() - head.x()), goal.y() - head.y());
  s.head_rate += kDt * (w * w * error - 2.0 * w * s.head_rate);
  // The limit holds for the head in the world: the body's turn counts.
  const double base_yaw = std::atan2(in.R_WB(1, 0), in.R_WB(0, 0));
  const Eigen::Vector2d base_rate(s.base_yaw ? WrapAngle(base_yaw - *s.base_yaw) / kDt : 0.0, 0.0);
  s.base_yaw = base_yaw;
  const Eigen::Vector2d world_rate = s.head_rate + base_rate;
  if (world_rate.norm() > params.head_max_speed) {
    s.head_rate = world_rate * (params.head_max_speed / world_rate.norm()) - base_rate;
  }
  s.head_yaw = std::clamp(head.x() + kDt * s.head_rate.x(), -gp.head_yaw_max_deg * kDegToRad,
                          gp.head_yaw_max_deg * kDegToRad);
  s.head_pitch = std::clamp(head.y() + kDt * s.head_rate.y(), -gp.head_pitch_up_max_deg * kDegToRad,
                            gp.head_pitch_down_max_deg * kDegToRad);
  result.gaze_angles = g_ang;
  return result;
}

Eigen::Vector3d GazeDirection(const GazeControlParams& params,
                              const std::vector<Fixation>& fixations,
                              const GazeTargetFn& target_point, const GazeControlState& s, double t,
                              const Eigen::Vector3d& eye) {
  const GazeParams& gp = params.gaze;
  const Eigen::Vector3d d_new = (target_point(fixations[s.fixation].target) - eye).normalized();
  if (s.fixation == 0 || !std::isfinite(s.saccade_sec)) return d_new;
  const double since = t - s.saccade_start_sec;
  double frac = 1.0;
  if (since < s.saccade_sec) {
    frac = s.saccade_gain * MinimumJerk(since / s.saccade_sec).s;
  } else if (since < s.saccade_sec + gp.corrective_delay_sec) {
    frac = s.saccade_gain;
  } else if (since < s.saccade_sec + gp.corrective_delay_sec + s.corrective_sec) {
    frac = s.saccade_gain +
           (1.0 - s.saccade_gain) *
               MinimumJerk((since - s.saccade_sec - gp.corrective_delay_sec) / s.corrective_sec).s;
  }
  if (frac >= 1.0) return d_new;
  const Eigen::Vector3d d_old =
      (target_point(fixations[s.previous_fixation].target) - eye).normalized();
  return Slerp(d_old, d_new, frac);
}

Eigen::Vector3d LimitToEyeRange(const GazeControlParams& params, const Eigen::Matrix3d& R_WG,
                                const Eigen::Vector3d& d_W) {
  // The eye saturates at its range: beyond it the gaze waits for the head and body. The
  // range reaches eye_rest further down (the share of the offset that points down).
  const Eigen::Vector3d h_W = R_WG * Eigen::Vector3d(0, -1, 0);
  const double off = std::acos(std::clamp(h_W.dot(d_W), -1.0, 1.0));
  const Eigen::Vector3d side_W = d_W - h_W.dot(d_W) * h_W;
  const double side = side_W.norm();
  const double down_share = side > 1e-12 ? std::max(0.0, -R_WG.col(2).dot(side_W) / side) : 0.0;
  const double range = params.eye_range + params.eye_rest * down_share;
  if (off > range) return Slerp(h_W, d_W, range / off).normalized();
  return d_W;
}

void AdoptHeadChange(const GazeControlParams& params, double yaw0, double pitch0,
                     GazeControlState* state) {
  GazeControlState& s = *state;
  // The angles before the step: where the head was in the last frame.
  const Eigen::Vector2d before = Eigen::Vector2d(yaw0, pitch0) - kDt * s.head_rate;
  s.clearance_offset += Eigen::Vector2d(s.head_yaw - yaw0, s.head_pitch - pitch0);
  Eigen::Vector2d change = Eigen::Vector2d(s.head_yaw, s.head_pitch) - before;
  const double max_step = params.head_max_speed * kDt;
  if (change.norm() > max_step) change *= max_step / change.norm();
  s.head_yaw = before.x() + change.x();
  s.head_pitch = before.y() + change.y();
  s.head_rate = change / kDt;
}

void CommandHead(const GazeParams& params, const GazeControlState& state, BodyCommand* cmd) {
  cmd->head_yaw =
      state.head_yaw + params.stride_head_yaw_rad * cmd->gait_amplitude * std::sin(cmd->gait_phase);
  cmd->head_pitch = state.head_pitch;
}

}  // namespace intentsim::sim::scripted
