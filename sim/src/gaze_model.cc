#include "intentsim/sim/gaze_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "angles.h"
#include "check.h"

namespace intentsim::sim {

void GazeParams::Validate() const {
  const char* t = "GazeParams";
  CheckRange(t, "lead_median_sec", lead_median_sec, 0.0, 5.0);
  CheckRange(t, "lead_sigma_log", lead_sigma_log, 0.0, 2.0);
  CheckRange(t, "lead_min_sec", lead_min_sec, 0.0, 5.0);
  CheckRange(t, "lead_max_sec", lead_max_sec, 0.0, 5.0);
  CheckOrder(t, "lead_min_sec", lead_min_sec, "lead_max_sec", lead_max_sec);
  CheckRange(t, "short_lead_probability", short_lead_probability, 0.0, 1.0);
  CheckRange(t, "short_lead_min_sec", short_lead_min_sec, 0.0, 5.0);
  CheckRange(t, "short_lead_max_sec", short_lead_max_sec, 0.0, 5.0);
  CheckOrder(t, "short_lead_min_sec", short_lead_min_sec, "short_lead_max_sec", short_lead_max_sec);
  CheckRange(t, "late_lead_probability", late_lead_probability, 0.0, 1.0);
  CheckRange(t, "late_lead_min_sec", late_lead_min_sec, -2.0, 5.0);
  CheckRange(t, "late_lead_max_sec", late_lead_max_sec, -2.0, 5.0);
  CheckOrder(t, "late_lead_min_sec", late_lead_min_sec, "late_lead_max_sec", late_lead_max_sec);
  if (short_lead_probability + late_lead_probability > 1.0) {
    ThrowViolated(t, "short_lead_probability + late_lead_probability",
                  short_lead_probability + late_lead_probability, "<= 1");
  }
  CheckRange(t, "exit_at_contact_probability", exit_at_contact_probability, 0.0, 1.0);
  CheckRange(t, "early_exit_probability", early_exit_probability, 0.0, 1.0);
  CheckRange(t, "early_exit_max_sec", early_exit_max_sec, 0.0, 2.0);
  CheckOrder(t, "early_exit_min_sec", early_exit_min_sec, "early_exit_max_sec", early_exit_max_sec);
  CheckRange(t, "exit_delay_median_sec", exit_delay_median_sec, 0.0, 2.0);
  CheckRange(t, "exit_delay_sigma_log", exit_delay_sigma_log, 0.0, 2.0);
  CheckRange(t, "exit_delay_min_sec", exit_delay_min_sec, 0.0, 2.0);
  CheckRange(t, "exit_delay_max_sec", exit_delay_max_sec, 0.0, 2.0);
  CheckOrder(t, "exit_delay_min_sec", exit_delay_min_sec, "exit_delay_max_sec", exit_delay_max_sec);
  CheckRange(t, "place_lead_min_sec", place_lead_min_sec, 0.0, 5.0);
  CheckRange(t, "release_hold_sec", release_hold_sec, 0.0, 2.0);
  CheckRange(t, "fixation_median_sec", fixation_median_sec, 0.01, 5.0);
  CheckRange(t, "fixation_sigma_log", fixation_sigma_log, 0.0, 2.0);
  CheckRange(t, "fixation_min_sec", fixation_min_sec, 0.01, 5.0);
  CheckRange(t, "fixation_max_sec", fixation_max_sec, 0.01, 10.0);
  CheckOrder(t, "fixation_min_sec", fixation_min_sec, "fixation_max_sec", fixation_max_sec);
  CheckRange(t, "refixation_amplitude_deg", refixation_amplitude_deg, 0.0, 10.0);
  CheckRange(t, "refixation_min_sec", refixation_min_sec, 0.0, 5.0);
  CheckRange(t, "saccade_slope_ms_per_deg", saccade_slope_ms_per_deg, 0.0, 10.0);
  CheckRange(t, "saccade_intercept_ms", saccade_intercept_ms, 0.0, 200.0);
  CheckRange(t, "hypometric_gain", hypometric_gain, 0.5, 1.0);
  CheckRange(t, "corrective_delay_sec", corrective_delay_sec, 0.0, 1.0);
  CheckRange(t, "distractor_rate_hz", distractor_rate_hz, 0.0, 10.0);
  CheckRange(t, "idle_distractor_rate_hz", idle_distractor_rate_hz, 0.0, 10.0);
  CheckRange(t, "idle_next_object_share", idle_next_object_share, 0.0, 1.0);
  CheckRange(t, "look_ahead_probability", look_ahead_probability, 0.0, 1.0);
  CheckRange(t, "look_ahead_min_sec", look_ahead_min_sec, 0.0, 30.0);
  CheckRange(t, "look_ahead_max_sec", look_ahead_max_sec, 0.0, 30.0);
  CheckOrder(t, "look_ahead_min_sec", look_ahead_min_sec, "look_ahead_max_sec", look_ahead_max_sec);
  CheckRange(t, "look_ahead_duration_min_sec", look_ahead_duration_min_sec, 0.01, 5.0);
  CheckRange(t, "look_ahead_duration_max_sec", look_ahead_duration_max_sec, 0.01, 5.0);
  CheckOrder(t, "look_ahead_duration_min_sec", look_ahead_duration_min_sec,
             "look_ahead_duration_max_sec", look_ahead_duration_max_sec);
  CheckRange(t, "busy_after_contact_sec", busy_after_contact_sec, 0.0, 5.0);
  CheckRange(t, "scripted_glance_end_sec", scripted_glance_end_sec, 0.0, 2.0);
  CheckRange(t, "scripted_glance_min_slot_sec", scripted_glance_min_slot_sec, 0.01, 5.0);
  CheckRange(t, "scripted_glance_slot_share", scripted_glance_slot_share, 0.01, 1.0);
  CheckRange(t, "scripted_glance_max_sec", scripted_glance_max_sec, 0.01, 5.0);
  CheckRange(t, "scripted_glance_step_sec", scripted_glance_step_sec, 0.001, 1.0);
  CheckRange(t, "scripted_glance_check_sec", scripted_glance_check_sec, 0.001, 1.0);
  CheckRange(t, "distractor_object_share", distractor_object_share, 0.0, 1.0);
  CheckRange(t, "idle_fixation_factor", idle_fixation_factor, 0.1, 10.0);
  CheckRange(t, "walk_fixation_factor", walk_fixation_factor, 0.1, 10.0);
  CheckRange(t, "object_jitter_m", object_jitter_m, 0.0, 1.0);
  CheckRange(t, "spot_jitter_m", spot_jitter_m, 0.0, 1.0);
  CheckRange(t, "approach_jitter_m", approach_jitter_m, 0.0, 1.0);
  CheckRange(t, "destination_jitter_m", destination_jitter_m, 0.0, 1.0);
  CheckRange(t, "furniture_jitter_m", furniture_jitter_m, 0.0, 1.0);
  CheckRange(t, "destination_height_m", destination_height_m, 0.0, 1.0);
  CheckRange(t, "spot_height_m", spot_height_m, 0.0, 0.5);
  CheckRange(t, "look_away_side_m", look_away_side_m, 0.0, 5.0);
  CheckRange(t, "path_fixation_share", path_fixation_share, 0.0, 1.0);
  CheckRange(t, "path_lookahead_m", path_lookahead_m, 0.0, 10.0);
  CheckRange(t, "destination_switch_sec", destination_switch_sec, 0.0, 10.0);
  CheckRange(t, "neighbour_share", neighbour_share, 0.0, 1.0);
  CheckRange(t, "neighbour_radius_m", neighbour_radius_m, 0.0, 10.0);
  CheckRange(t, "switch_object_share", switch_object_share, 0.0, 1.0);
  CheckRange(t, "previous_spot_probability", previous_spot_probability, 0.0, 1.0);
  CheckRange(t, "head_dead_zone_deg", head_dead_zone_deg, 0.0, 90.0);
  CheckRange(t, "head_gain", head_gain, 0.0, 1.0);
  CheckRange(t, "head_pitch_share", head_pitch_share, 0.0, 1.5);
  CheckRange(t, "head_settle_sec", head_settle_sec, 0.01, 5.0);
  CheckRange(t, "head_max_speed_deg_per_sec", head_max_speed_deg_per_sec, 1.0, 2000.0);
  CheckRange(t, "eye_residual_max_deg", eye_residual_max_deg, 0.0, 60.0);
  CheckRange(t, "eye_range_deg", eye_range_deg, 5.0, 60.0);
  CheckRange(t, "eye_rest_pitch_deg", eye_rest_pitch_deg, -30.0, 30.0);
  CheckRange(t, "head_hand_weight", head_hand_weight, 0.0, 1.0);
  CheckRange(t, "head_yaw_max_deg", head_yaw_max_deg, 0.0, 180.0);
  CheckRange(t, "head_pitch_up_max_deg", head_pitch_up_max_deg, 0.0, 90.0);
  CheckRange(t, "head_pitch_down_max_deg", head_pitch_down_max_deg, 0.0, 90.0);
  CheckRange(t, "stride_head_yaw_rad", stride_head_yaw_rad, 0.0, 0.5);
  CheckRange(t, "hypometric_min_deg", hypometric_min_deg, 0.0, 180.0);
  CheckRange(t, "blink_shift_min_deg", blink_shift_min_deg, 0.0, 180.0);
  CheckRange(t, "shift_blink_min_sec", shift_blink_min_sec, 0.0, 2.0);
  CheckRange(t, "shift_blink_max_sec", shift_blink_max_sec, 0.0, 2.0);
  CheckOrder(t, "shift_blink_min_sec", shift_blink_min_sec, "shift_blink_max_sec",
             shift_blink_max_sec);
  CheckRange(t, "arrive_radius_m", arrive_radius_m, 0.001, 1.0);
  CheckRange(t, "path_fixation_end_sec", path_fixation_end_sec, 0.0, 5.0);
  CheckRange(t, "blink_rate_per_min", blink_rate_per_min, 0.0, 120.0);
  CheckRange(t, "blink_duration_median_sec", blink_duration_median_sec, 0.01, 2.0);
  CheckRange(t, "blink_duration_sigma_log", blink_duration_sigma_log, 0.0, 2.0);
  CheckRange(t, "blink_on_large_shift_probability", blink_on_large_shift_probability, 0.0, 1.0);
  CheckRange(t, "dropout_rate_per_min", dropout_rate_per_min, 0.0, 120.0);
  CheckRange(t, "dropout_max_sec", dropout_max_sec, 0.0, 10.0);
  CheckRange(t, "bias_deg", bias_deg, 0.0, 20.0);
  CheckRange(t, "noise_deg", noise_deg, 0.0, 20.0);
  CheckRange(t, "drift_deg_per_10min", drift_deg_per_10min, 0.0, 20.0);
  CheckRange(t, "motion_noise_deg", motion_noise_deg, 0.0, 20.0);
  CheckRange(t, "confidence_mean", confidence_mean, 0.6, 1.0);
}

double SaccadeDurationSec(const GazeParams& params, double amplitude_deg) {
  return 1e-3 *
         (params.saccade_slope_ms_per_deg * std::abs(amplitude_deg) + params.saccade_intercept_ms);
}

double SampleLogNormal(std::mt19937_64& rng, double median, double sigma_log, double lo,
                       double hi) {
  std::normal_distribution<double> n(0.0, 1.0);
  return std::clamp(median * std::exp(sigma_log * n(rng)), lo, hi);
}

double HeadShiftDeg(const GazeParams& params, double amplitude_deg) {
  return params.head_gain * std::max(0.0, std::abs(amplitude_deg) - params.head_dead_zone_deg);
}

Eigen::Quaterniond TrackerCalibration(const Eigen::Vector3d& mount) {
  // Columns: tracker x (right) -> goggles -X, tracker y (down) -> -Z, tracker z (forward) -> -Y.
  Eigen::Matrix3d R_GT;
  R_GT << -1, 0, 0,  //
      0, 0, -1,      //
      0, -1, 0;
  const double angle = mount.norm();
  Eigen::Matrix3d R_mount = Eigen::Matrix3d::Identity();
  if (angle > 0.0) R_mount = Eigen::AngleAxisd(angle, mount / angle).toRotationMatrix();
  return Eigen::Quaterniond(R_mount * R_GT).normalized();
}

TrackerErrorModel::TrackerErrorModel(const GazeParams& params, int num_frames, double fps,
                                     std::uint64_t seed)
    : params_(params), fps_(fps), rng_(seed) {
  params_.Validate();
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double angle = uni(rng_) * 2.0 * kPi;
  const double magnitude = params_.bias_deg * (0.5 + uni(rng_)) * kDegToRad;
  bias_rad_ = magnitude * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  loss_.assign(static_cast<size_t>(std::max(0, num_frames)), 0.0f);
  drift_.assign(loss_.size(), Eigen::Vector2f::Zero());
  // Drift: a random walk whose standard deviation grows to drift_deg_per_10min over 600 s.
  const double step_sd = params_.drift_deg_per_10min * kDegToRad / std::sqrt(600.0 * fps_);
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < drift_.size(); ++i) {
    drift += step_sd * Eigen::Vector2d(normal_(rng_), normal_(rng_));
    drift_[i] = drift.cast<float>();
  }
  // Spontaneous blinks and dropouts as Poisson processes.
  const double duration_sec = num_frames / fps_;
  auto poisson_events = [&](double rate_per_min, auto&& add) {
    if (rate_per_min <= 0.0) return;
    std::exponential_distribution<double> gap(rate_per_min / 60.0);
    for (double t = gap(rng_); t < duration_sec; t += gap(rng_)) add(t);
  };
  poisson_events(params_.blink_rate_per_min, [&](double t) {
    AddBlink(static_cast<int>(t * fps_),
             SampleLogNormal(rng_, params_.blink_duration_median_sec,
                             params_.blink_duration_sigma_log, 0.08, 0.6));
  });
  poisson_events(params_.dropout_rate_per_min, [&](double t) {
    const double d = 0.03 + uni(rng_) * std::max(0.0, params_.dropout_max_sec - 0.03);
    const int start = static_cast<int>(t * fps_);
    const int end =
        std::min<int>(static_cast<int>(loss_.size()), start + static_cast<int>(d * fps_) + 1);
    for (int i = std::max(0, start); i < end; ++i) loss_[i] = 1.0f;
  });
}

void TrackerErrorModel::AddBlink(int start, double duration_sec) {
  // Confidence ramps down and up over ~50 ms (6 frames) around the occlusion.
  const int ramp = 6;
  const int occluded = std::max(1, static_cast<int>(duration_sec * fps_) - 2 * ramp);
  const int n = static_cast<int>(loss_.size());
  for (int k = 0; k < 2 * ramp + occluded; ++k) {
    const int i = start + k;
    if (i < 0 || i >= n) continue;
    float v = 1.0f;
    if (k < ramp) v = static_cast<float>(k + 1) / (ramp + 1);
    if (k >= ramp + occluded) v = static_cast<float>(2 * ramp + occluded - k) / (ramp + 1);
    loss_[i] = std::max(loss_[i], v);
  }
}

void TrackerErrorModel::Apply(int index, double motion, const Eigen::Vector3d& true_T,
                              Eigen::Vector3d* measured_T, double* confidence) {
  const double loss = index >= 0 && index < static_cast<int>(loss_.size()) ? loss_[index] : 0.0;
  Eigen::Vector2d drift = Eigen::Vector2d::Zero();
  if (index >= 0 && index < static_cast<int>(drift_.size())) drift = drift_[index].cast<double>();
  const double sd = (params_.noise_deg + params_.motion_noise_deg * std::clamp(motion, 0.0, 1.0)) *
                    kDegToRad * (1.0 + 20.0 * loss);
  // Small-angle error in the tracker's x (right) and y (down) directions.
  const Eigen::Vector2d err =
      bias_rad_ + drift + sd * Eigen::Vector2d(normal_(rng_), normal_(rng_));
  Eigen::Vector3d v = true_T;
  v.x() += err.x() * v.z();
  v.y() += err.y() * v.z();
  *measured_T = v.normalized();
  const double good = std::clamp(params_.confidence_mean + 0.03 * normal_(rng_), 0.6, 1.0);
  *confidence = std::clamp(good * (1.0 - loss) + 0.05 * loss, 0.0, 1.0);
  if (*confidence < 0.6) ++low_confidence_frames_;
}

}  // namespace intentsim::sim
