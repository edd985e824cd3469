#include "intentsim/sim/motion_stats.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "angles.h"
#include "intentsim/predictor/stream.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/recording_source.h"

namespace intentsim::sim {
namespace {

constexpr double kRadToDeg = 180.0 / kPi;
constexpr int kJ = kNumHumanJoints;

int J(HumanJoint j) { return static_cast<int>(j); }

// Seconds to a whole number of frames at the recording's rate.
int Frames(double seconds) {
  return static_cast<int>(std::lround(predictor::SecondsToFrames(seconds)));
}

// Angle between two vectors, degrees (0 when either is zero).
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double n = a.norm() * b.norm();
  if (!(n > 0)) return 0.0;
  // atan2 of the cross and dot products: accurate for small angles, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

double ElevationDeg(const Eigen::Vector3d& unit) {
  return std::asin(std::clamp(unit.z(), -1.0, 1.0)) * kRadToDeg;
}

std::string Fail(const std::string& field, double value, const std::string& constraint) {
  std::ostringstream s;
  s << "StatsParams::" << field << " = " << value << ". Violated constraint: " << constraint;
  return s.str();
}

// The gaze of a recording, frame by frame: the world direction and whether the sample is good.
struct GazeTrack {
  std::vector<Eigen::Vector3d> direction_W;  // unit; zero where not computable
  std::vector<char> good;
  const RecordedBody* goggles = nullptr;
};

const RecordedBody* FindTracker(const Recording& recording) {
  for (const RecordedBody& b : recording.bodies) {
    if (b.kind == BodyKind::kTracker) return &b;
  }
  return nullptr;
}

GazeTrack TrackGaze(const Recording& recording, const StatsParams& params) {
  const int n = recording.num_frames();
  GazeTrack track;
  track.direction_W.assign(n, Eigen::Vector3d::Zero());
  track.good.assign(n, 0);
  track.goggles = FindTracker(recording);
  if (!recording.gaze || !track.goggles) return track;
  const GazeSamples& samples = recording.gaze->samples;
  for (int i = 0; i < n; ++i) {
    const auto d =
        GazeDirection(*recording.gaze, track.goggles->poses, i, params.humoro_gaze_direction);
    if (!d) continue;
    track.direction_W[i] = *d;
    const double conf = samples(i, samples.cols() - 1);
    track.good[i] = std::isfinite(conf) && conf >= params.min_gaze_confidence;
  }
  return track;
}

std::vector<ActionWindow> SelectWindows(const Recording& recording, const GazeTrack& gaze,
                                        const StatsParams& params) {
  std::vector<ActionWindow> windows;
  if (!recording.gaze || !gaze.goggles) return windows;
  const auto& segments = recording.segments;
  for (int s = 0; s + 1 < static_cast<int>(segments.size()); ++s) {
    int start = segments[s].start, end = segments[s].end;
    while (start <= end && !gaze.good[start]) ++start;
    while (end > start && !gaze.good[end]) --end;
    if (start > end) continue;  // no good sample at all
    int good = 0;
    for (int f = start; f <= end; ++f) good += gaze.good[f];
    if (static_cast<double>(good) / (end - start + 1) < params.min_good_share) continue;
    windows.push_back({s, start, end});
  }
  return windows;
}

// World positions of the 21 joints and the forward axes of head and neck, one frame per row.
struct Kinematics {
  Eigen::Matrix<double, Eigen::Dynamic, 3 * kJ, Eigen::RowMajor> p_WJ;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> head_forward_W, neck_forward_W;

  Eigen::Vector3d P(int frame, HumanJoint j) const {
    return p_WJ.row(frame).segment<3>(3 * J(j)).transpose();
  }
};

Kinematics RunKinematics(const HumanModel& model, const Recording& recording) {
  const int n = recording.num_frames();
  Kinematics k;
  k.p_WJ.resize(n, 3 * kJ);
  k.head_forward_W.resize(n, 3);
  k.neck_forward_W.resize(n, 3);
  HumanPose pose;
  // The body's forward axis is -Y of its frame (FORMAT: forward -Y, up +Z, left +X).
  for (int i = 0; i < n; ++i) {
    ForwardKinematics(model, recording.offsets, recording.joints.row(i).transpose(), &pose);
    for (int j = 0; j < kJ; ++j) k.p_WJ.row(i).segment<3>(3 * j) = pose.X_WJ[j].translation();
    k.head_forward_W.row(i) = -pose[HumanJoint::kHead].linear().col(1).transpose();
    k.neck_forward_W.row(i) = -pose[HumanJoint::kNeck].linear().col(1).transpose();
  }
  return k;
}

// S1 over one kept window: 40-sample windows at stride one sample; the last observed pose
// repeated; the mean joint distance per horizon summed into `stats`.
void AddForecastErrors(const Kinematics& k, const ActionWindow& w, const StatsParams& params,
                       MotionStats* stats) {
  const int step = params.sample_step_frames;
  const int samples = (w.end - w.start) / step + 1;
  const int length = params.observed_samples + params.predicted_samples;
  if (samples < length) return;
  ++stats->segments_s1;
  for (int first = 0; first + length <= samples; ++first) {
    const int observed = w.start + step * (first + params.observed_samples - 1);
    const auto base = k.p_WJ.row(observed);
    for (int h = 1; h <= params.predicted_samples; ++h) {
      const auto future = k.p_WJ.row(observed + step * h);
      double sum = 0.0;
      for (int j = 0; j < kJ; ++j)
        sum += (future.segment<3>(3 * j) - base.segment<3>(3 * j)).norm();
      stats->forecast_error_sum_m[h - 1] += sum / kJ;
    }
    ++stats->forecast_windows;
  }
}

// S2 over one kept window: its last head_gaze_last_frames frames, every step-th; bad samples
// hold the previous good direction.
void AddHeadGazeAngles(const Kinematics& k, const GazeTrack& gaze, const ActionWindow& w,
                       const StatsParams& params, MotionStats* stats) {
  const int length = w.end - w.start + 1;
  const int first =
      length > params.head_gaze_last_frames ? w.end - params.head_gaze_last_frames : w.start;
  Eigen::Vector3d held = gaze.direction_W[w.start];  // good by the trimming
  for (int f = w.start; f <= w.end; ++f) {
    if (gaze.good[f]) held = gaze.direction_W[f];
    if (f < first || (f - first) % params.sample_step_frames != 0) continue;
    stats->head_gaze_sum_deg += AngleDeg(k.head_forward_W.row(f).transpose(), held);
    ++stats->head_gaze_samples;
  }
}

// Horizontal speed of joint `j` at `frame` over `half` frames either side (fewer at the ends).
double HorizontalSpeed(const Kinematics& k, HumanJoint j, int frame, int half) {
  const int n = static_cast<int>(k.p_WJ.rows());
  const int lo = std::max(0, frame - half), hi = std::min(n - 1, frame + half);
  if (hi <= lo) return 0.0;
  const Eigen::Vector3d d = k.P(hi, j) - k.P(lo, j);
  return d.head<2>().norm() / predictor::FramesToSeconds(hi - lo);
}

double Speed(const Kinematics& k, HumanJoint j, int frame) {
  return (k.P(frame, j) - k.P(frame - 1, j)).norm() / predictor::FramesToSeconds(1);
}

void AddBodyStatistics(const Kinematics& k, const GazeTrack& gaze, const StatsParams& params,
                       MotionStats* s) {
  const int n = static_cast<int>(k.p_WJ.rows());
  const double fps = predictor::kMoGazeFps;
  const int walk_half = std::max(1, Frames(params.walking_half_window_sec));
  const int foot_half = std::max(1, Frames(params.foot_half_window_sec));
  s->frames += n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d head = k.head_forward_W.row(i).transpose();
    s->head_elevation_deg.Add(ElevationDeg(head.normalized()));
    if (gaze.good[i]) s->gaze_elevation_deg.Add(ElevationDeg(gaze.direction_W[i]));
    if (i > 0) {
      const double head_speed = AngleDeg(k.head_forward_W.row(i - 1).transpose(), head) * fps;
      const double neck_speed =
          AngleDeg(k.neck_forward_W.row(i - 1).transpose(), k.neck_forward_W.row(i).transpose()) *
          fps;
      s->head_speed_deg_per_sec.Add(head_speed);
      s->neck_speed_deg_per_sec.Add(neck_speed);
      s->head_frames_over_limit += head_speed > params.head_speed_limit_deg_per_sec;
      s->neck_frames_over_limit += neck_speed > params.head_speed_limit_deg_per_sec;
      s->wrist_speed_m_per_sec.Add(Speed(k, HumanJoint::kLWrist, i));
      s->wrist_speed_m_per_sec.Add(Speed(k, HumanJoint::kRWrist, i));
    }
    for (const auto& [shoulder, elbow, wrist] :
         {std::array{HumanJoint::kLShoulder, HumanJoint::kLElbow, HumanJoint::kLWrist},
          std::array{HumanJoint::kRShoulder, HumanJoint::kRElbow, HumanJoint::kRWrist}}) {
      const Eigen::Vector3d upper = k.P(i, shoulder) - k.P(i, elbow);
      const Eigen::Vector3d fore = k.P(i, wrist) - k.P(i, elbow);
      if (upper.norm() > 0 && fore.norm() > 0) s->elbow_angle_deg.Add(AngleDeg(upper, fore));
    }
    const double walk = HorizontalSpeed(k, HumanJoint::kPelvis, i, walk_half);
    if (walk > params.walking_speed_m_per_sec) {
      ++s->walking_frames;
      s->walking_speed_m_per_sec.Add(walk);
      const HumanJoint lower = k.P(i, HumanJoint::kLToe).z() <= k.P(i, HumanJoint::kRToe).z()
                                   ? HumanJoint::kLToe
                                   : HumanJoint::kRToe;
      s->foot_speed_m_per_sec.Add(HorizontalSpeed(k, lower, i, foot_half));
    }
  }
}

// Grasps (ends of null segments followed by an object segment): the right wrist's peak speed
// before each, and whether the gaze is on the grasped object shortly before.
void AddGraspStatistics(const Recording& recording, const Kinematics& k, const GazeTrack& gaze,
                        const StatsParams& params, MotionStats* s) {
  const auto& segments = recording.segments;
  const int window = Frames(params.pregrasp_window_sec);
  const int lead = Frames(params.gaze_lead_sec);
  std::vector<const RecordedBody*> goals;
  for (const RecordedBody& b : recording.bodies) {
    if (b.kind == BodyKind::kGoal) goals.push_back(&b);
  }
  for (size_t i = 0; i + 1 < segments.size(); ++i) {
    if (!segments[i].is_null() || segments[i + 1].is_null()) continue;
    const int grasp = segments[i].end;
    double peak = 0.0;
    for (int f = std::max(1, grasp - window); f <= grasp; ++f) {
      peak = std::max(peak, Speed(k, HumanJoint::kRWrist, f));
    }
    if (grasp >= 1) s->pregrasp_peak_speed_m_per_sec.push_back(peak);

    const int f = grasp - lead;
    if (f < 0 || !gaze.good[f] || goals.empty()) continue;
    const Eigen::Vector3d origin = gaze.goggles->poses.row(f).head<3>().transpose();
    const RecordedBody* nearest = nullptr;
    double best = 0.0;
    for (const RecordedBody* b : goals) {
      const double d =
          predictor::RayDistanceTo(params.gaze_ray_distance, b->poses.row(f).head<3>().transpose(),
                                   origin, gaze.direction_W[f]);
      if (!nearest || d < best) {
        nearest = b;
        best = d;
      }
    }
    ++s->grasps_with_gaze;
    s->grasps_gaze_on_target += nearest->name == segments[i + 1].label;
  }
}

// Releases (ends of object segments): how far the object moves after it has settled, until it is
// grasped again or the recording ends.
void AddPlacedObjects(const Recording& recording, const StatsParams& params, MotionStats* s) {
  const auto& segments = recording.segments;
  const int settle = Frames(params.settle_sec);
  for (size_t i = 0; i < segments.size(); ++i) {
    if (segments[i].is_null()) continue;
    const RecordedBody* body = recording.FindBody(segments[i].label);
    if (!body) continue;
    int last = recording.num_frames() - 1;
    for (size_t j = i + 1; j < segments.size(); ++j) {
      if (segments[j].label == segments[i].label) {
        last = segments[j].start - 1;
        break;
      }
    }
    const int release = segments[i].end;
    const int settled = release + settle;
    if (settled > last) continue;
    const auto p = [&](int f) { return body->poses.row(f).head<3>().transpose(); };
    ++s->releases;
    s->settling_max_m = std::max(s->settling_max_m, (p(settled) - p(release)).norm());
    double moved = 0.0;
    for (int f = settled + 1; f <= last; ++f) moved = std::max(moved, (p(f) - p(settled)).norm());
    s->placed_max_move_m = std::max(s->placed_max_move_m, moved);
    s->releases_moved += moved > params.placed_move_limit_m;
  }
}

}  // namespace

// --- StatsParams -------------------------------------------------------------------------------

void StatsParams::Validate() const {
  auto check = [](bool ok, const std::string& field, double value, const std::string& what) {
    if (!ok) throw std::invalid_argument(Fail(field, value, what));
  };
  check(min_gaze_confidence >= 0 && min_gaze_confidence <= 1, "min_gaze_confidence",
        min_gaze_confidence, "0 <= min_gaze_confidence <= 1");
  check(min_good_share >= 0 && min_good_share <= 1, "min_good_share", min_good_share,
        "0 <= min_good_share <= 1");
  check(sample_step_frames >= 1, "sample_step_frames", sample_step_frames,
        "sample_step_frames >= 1");
  check(observed_samples >= 1, "observed_samples", observed_samples, "observed_samples >= 1");
  check(predicted_samples >= 1, "predicted_samples", predicted_samples, "predicted_samples >= 1");
  check(predicted_samples >= kForecastHorizons.back(), "predicted_samples", predicted_samples,
        "predicted_samples >= 30 (the last reported horizon)");
  check(head_gaze_last_frames >= 1, "head_gaze_last_frames", head_gaze_last_frames,
        "head_gaze_last_frames >= 1");
  check(head_speed_limit_deg_per_sec > 0, "head_speed_limit_deg_per_sec",
        head_speed_limit_deg_per_sec, "head_speed_limit_deg_per_sec > 0");
  check(pregrasp_window_sec >= 0, "pregrasp_window_sec", pregrasp_window_sec,
        "pregrasp_window_sec >= 0");
  check(walking_speed_m_per_sec >= 0, "walking_speed_m_per_sec", walking_speed_m_per_sec,
        "walking_speed_m_per_sec >= 0");
  check(walking_half_window_sec > 0, "walking_half_window_sec", walking_half_window_sec,
        "walking_half_window_sec > 0");
  check(foot_half_window_sec > 0, "foot_half_window_sec", foot_half_window_sec,
        "foot_half_window_sec > 0");
  check(settle_sec >= 0, "settle_sec", settle_sec, "settle_sec >= 0");
  check(placed_move_limit_m >= 0, "placed_move_limit_m", placed_move_limit_m,
        "placed_move_limit_m >= 0");
  check(gaze_lead_sec >= 0, "gaze_lead_sec", gaze_lead_sec, "gaze_lead_sec >= 0");
  check(contact_step >= 1, "contact_step", contact_step, "contact_step >= 1");
}

// --- Histogram ---------------------------------------------------------------------------------

Histogram::Histogram(double lo, double hi, double bin) : lo_(lo), bin_(bin) {
  if (!(lo < hi) || !(bin > 0)) {
    throw std::invalid_argument(
        "Histogram: need lo < hi and bin > 0, got lo = " + std::to_string(lo) +
        ", hi = " + std::to_string(hi) + ", bin = " + std::to_string(bin));
  }
  counts_.assign(static_cast<size_t>(std::ceil((hi - lo) / bin)), 0);
}

void Histogram::Add(double value) {
  if (std::isnan(value)) return;
  const double x = (value - lo_) / bin_;
  const auto last = static_cast<std::int64_t>(counts_.size()) - 1;
  const std::int64_t b = x <= 0 ? 0 : std::min(last, static_cast<std::int64_t>(x));
  ++counts_[b];
  min_ = count_ == 0 ? value : std::min(min_, value);
  max_ = count_ == 0 ? value : std::max(max_, value);
  ++count_;
}

void Histogram::Merge(const Histogram& other) {
  if (other.counts_.size() != counts_.size() || other.lo_ != lo_ || other.bin_ != bin_) {
    throw std::invalid_argument("Histogram::Merge: the histograms have different bins");
  }
  if (other.count_ == 0) return;
  for (size_t b = 0; b < counts_.size(); ++b) counts_[b] += other.counts_[b];
  min_ = count_ == 0 ? other.min_ : std::min(min_, other.min_);
  max_ = count_ == 0 ? other.max_ : std::max(max_, other.max_);
  count_ += other.count_;
}

std::optional<double> Histogram::min() const {
  return count_ ? std::optional<double>(min_) : std::nullopt;
}
std::optional<double> Histogram::max() const {
  return count_ ? std::optional<double>(max_) : std::nullopt;
}

double Histogram::OrderStatistic(std::int64_t r) const {
  // The first and the last are known exactly; the others sit in their bin at the middle of an
  // equal share of it.
  if (r <= 0) return min_;
  if (r >= count_ - 1) return max_;
  std::int64_t before = 0;
  for (size_t b = 0; b < counts_.size(); ++b) {
    if (r < before + counts_[b]) {
      const double inside = (static_cast<double>(r - before) + 0.5) / counts_[b];
      return std::clamp(lo_ + bin_ * (static_cast<double>(b) + inside), min_, max_);
    }
    before += counts_[b];
  }
  return max_;
}

std::optional<double> Histogram::Quantile(double q) const {
  if (count_ == 0) return std::nullopt;
  // numpy's linear rule: between the order statistics either side of q (n - 1).
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_ - 1);
  const auto below = static_cast<std::int64_t>(std::floor(rank));
  const double low = OrderStatistic(below);
  const double frac = rank - static_cast<double>(below);
  if (frac == 0.0) return low;
  return low + frac * (OrderStatistic(below + 1) - low);
}

// --- MotionStats -------------------------------------------------------------------------------

void MotionStats::Merge(const MotionStats& o) {
  segments += o.segments;
  segments_kept += o.segments_kept;
  segments_s1 += o.segments_s1;
  frames += o.frames;
  if (forecast_error_sum_m.size() < o.forecast_error_sum_m.size()) {
    forecast_error_sum_m.resize(o.forecast_error_sum_m.size(), 0.0);
  }
  for (size_t k = 0; k < o.forecast_error_sum_m.size(); ++k) {
    forecast_error_sum_m[k] += o.forecast_error_sum_m[k];
  }
  forecast_windows += o.forecast_windows;
  head_gaze_sum_deg += o.head_gaze_sum_deg;
  head_gaze_samples += o.head_gaze_samples;
  head_speed_deg_per_sec.Merge(o.head_speed_deg_per_sec);
  neck_speed_deg_per_sec.Merge(o.neck_speed_deg_per_sec);
  head_frames_over_limit += o.head_frames_over_limit;
  neck_frames_over_limit += o.neck_frames_over_limit;
  head_elevation_deg.Merge(o.head_elevation_deg);
  gaze_elevation_deg.Merge(o.gaze_elevation_deg);
  wrist_speed_m_per_sec.Merge(o.wrist_speed_m_per_sec);
  pregrasp_peak_speed_m_per_sec.insert(pregrasp_peak_speed_m_per_sec.end(),
                                       o.pregrasp_peak_speed_m_per_sec.begin(),
                                       o.pregrasp_peak_speed_m_per_sec.end());
  walking_frames += o.walking_frames;
  walking_speed_m_per_sec.Merge(o.walking_speed_m_per_sec);
  foot_speed_m_per_sec.Merge(o.foot_speed_m_per_sec);
  elbow_angle_deg.Merge(o.elbow_angle_deg);
  releases += o.releases;
  placed_max_move_m = std::max(placed_max_move_m, o.placed_max_move_m);
  releases_moved += o.releases_moved;
  settling_max_m = std::max(settling_max_m, o.settling_max_m);
  grasps_with_gaze += o.grasps_with_gaze;
  grasps_gaze_on_target += o.grasps_gaze_on_target;
  if (o.contacts) {
    if (!contacts) {
      contacts = o.contacts;
    } else {
      contacts->Merge(*o.contacts);
    }
  }
}

std::optional<double> MotionStats::ForecastErrorMm(int k) const {
  if (forecast_windows == 0 || k < 1 || k > static_cast<int>(forecast_error_sum_m.size())) {
    return std::nullopt;
  }
  return 1000.0 * forecast_error_sum_m[k - 1] / static_cast<double>(forecast_windows);
}

std::optional<double> MotionStats::MeanForecastErrorMm() const {
  if (forecast_windows == 0 || forecast_error_sum_m.empty()) return std::nullopt;
  double sum = 0.0;
  for (double e : forecast_error_sum_m) sum += e;
  return 1000.0 * sum / static_cast<double>(forecast_windows) /
         static_cast<double>(forecast_error_sum_m.size());
}

std::optional<double> MotionStats::HeadGazeAngleDeg() const {
  if (head_gaze_samples == 0) return std::nullopt;
  return head_gaze_sum_deg / static_cast<double>(head_gaze_samples);
}

std::optional<double> MotionStats::MedianPregraspPeak() const {
  if (pregrasp_peak_speed_m_per_sec.empty()) return std::nullopt;
  std::vector<double> v = pregrasp_peak_speed_m_per_sec;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return 0.5 * (*std::max_element(v.begin(), v.begin() + mid) + upper);
}

// --- One recording -----------------------------------------------------------------------------

std::vector<ActionWindow> SelectActionWindows(const Recording& recording,
                                              const StatsParams& params) {
  params.Validate();
  return SelectWindows(recording, TrackGaze(recording, params), params);
}

MotionStats ComputeMotionStats(const HumanModel& model, const Recording& recording,
                               const StatsParams& params, const SceneModel* scene) {
  params.Validate();
  if (params.contacts && !scene) {
    throw std::invalid_argument("ComputeMotionStats: StatsParams::contacts needs a scene");
  }
  MotionStats s;
  s.forecast_error_sum_m.assign(params.predicted_samples, 0.0);
  if (recording.num_frames() == 0) return s;
  const GazeTrack gaze = TrackGaze(recording, params);
  const Kinematics k = RunKinematics(model, recording);

  s.segments = std::max(0, static_cast<int>(recording.segments.size()) - 1);
  for (const ActionWindow& w : SelectWindows(recording, gaze, params)) {
    ++s.segments_kept;
    AddForecastErrors(k, w, params, &s);
    AddHeadGazeAngles(k, gaze, w, params, &s);
  }
  AddBodyStatistics(k, gaze, params, &s);
  AddGraspStatistics(recording, k, gaze, params, &s);
  AddPlacedObjects(recording, params, &s);
  if (params.contacts) {
    // The source only borrows the recording.
    const RecordingSource source(std::shared_ptr<const Recording>(&recording, [](auto*) {}), model);
    s.contacts = SurveyFurnitureContacts(source, *scene, params.contact_step);
  }
  return s;
}

// --- A folder ----------------------------------------------------------------------------------

StatsSummary ComputeFolderStats(const std::string& dir, const std::vector<int>& participants,
                                const StatsParams& params, int threads,
                                const StatsProgress& progress, const SceneModel* scene,
                                const HumanModel& model) {
  params.Validate();
  if (threads < 1) {
    throw std::invalid_argument("ComputeFolderStats: threads = " + std::to_string(threads) +
                                ". Violated constraint: threads >= 1");
  }
  const std::vector<std::string> prefixes = FindRecordings(dir);
  if (prefixes.empty()) {
    throw std::runtime_error(dir +
                             ": no recordings (pP_S_human_data.hdf5) in this folder; hint: give "
                             "a folder of MoGaze recordings or `intentsim generate` output");
  }
  std::set<int> present;
  for (const std::string& p : prefixes) present.insert(ParseRecordingName(p).first);
  for (int p : participants) {
    if (!present.count(p)) {
      throw std::invalid_argument("participant " + std::to_string(p) + " has no recording in " +
                                  dir + " (" + std::to_string(prefixes.size()) +
                                  " recordings there); hint: check --participants");
    }
  }
  StatsSummary summary;
  summary.folder = dir;
  std::vector<std::string> chosen;
  for (const std::string& prefix : prefixes) {
    const int p = ParseRecordingName(prefix).first;
    if (!participants.empty() &&
        std::find(participants.begin(), participants.end(), p) == participants.end()) {
      continue;
    }
    const std::string base = prefix.substr(prefix.find_last_of('/') + 1);
    if (std::find(params.skip_recordings.begin(), params.skip_recordings.end(), base) !=
        params.skip_recordings.end()) {
      summary.skipped.push_back(base);
      continue;
    }
    chosen.push_back(prefix);
  }
  if (chosen.empty()) {
    throw std::invalid_argument(dir + ": every selected recording is skipped (" +
                                std::to_string(summary.skipped.size()) +
                                "); hint: --skip none keeps them");
  }

  // Each thread reads and measures whole recordings; results go to their recording's slot, so
  // the summary does not depend on the thread count.
  const int total = static_cast<int>(chosen.size());
  std::vector<RecordingStats> results(total);
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  int done = 0;
  std::exception_ptr error;
  int error_index = total;
  auto work = [&] {
    for (int i = next++; i < total && !failed; i = next++) {
      try {
        ReadOptions read;
        read.min_gaze_confidence = params.min_gaze_confidence;
        const Recording recording = ReadRecording(chosen[i], read, model);
        results[i] = {recording.name, recording.participant,
                      ComputeMotionStats(model, recording, params, scene)};
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) progress(done, total);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        // The first recording's error in name order, whichever thread met it first.
        if (i < error_index) {
          error = std::current_exception();
          error_index = i;
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  const int n_threads = std::min(threads, total);
  for (int t = 1; t < n_threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  std::map<int, MotionStats> by_participant;
  for (RecordingStats& r : results) {
    by_participant[r.participant].Merge(r.stats);
    summary.overall.Merge(r.stats);
  }
  for (auto& [p, stats] : by_participant) summary.participants.emplace_back(p, std::move(stats));
  summary.recordings = std::move(results);
  return summary;
}

std::pair<double, double> RealForecastRangeMm(int column) {
  if (column < 0 || column >= static_cast<int>(ForecastReference{}.error_mm.size())) {
    throw std::out_of_range("RealForecastRangeMm: column " + std::to_string(column) +
                            " outside [0, 7)");
  }
  double lo = kRealZeroVelocityErrorMm[0].error_mm[column], hi = lo;
  for (const ForecastReference& r : kRealZeroVelocityErrorMm) {
    lo = std::min(lo, r.error_mm[column]);
    hi = std::max(hi, r.error_mm[column]);
  }
  return {lo, hi};
}

std::pair<double, double> RealHeadGazeRangeDeg() {
  double lo = kRealHeadGazeAngleDeg[0].test_deg, hi = lo;
  for (const HeadGazeReference& r : kRealHeadGazeAngleDeg) {
    lo = std::min(lo, r.test_deg);
    hi = std::max(hi, r.test_deg);
  }
  return {lo, hi};
}

bool InRealBand(double value, double lo, double hi) {
  return value >= lo * (1.0 - kRealBandMargin) && value <= hi * (1.0 + kRealBandMargin);
}

}  // namespace intentsim::sim
