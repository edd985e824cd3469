#include "intentsim/sim/recording_source.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace intentsim::sim {

// --- RecordingSource -------------------------------------------------------------------------

RecordingSource::RecordingSource(std::shared_ptr<const Recording> recording,
                                 const HumanModel& model)
    : RecordingSource(std::move(recording), Options{}, model) {}

RecordingSource::RecordingSource(std::shared_ptr<const Recording> recording, Options options,
                                 const HumanModel& model)
    : recording_(std::move(recording)), options_(options), model_(model) {
  const auto& bodies = recording_->bodies;
  for (size_t b = 0; b < bodies.size(); ++b) {
    if (bodies[b].kind == BodyKind::kGoal) {
      goals_.names.push_back(bodies[b].name);
      goal_bodies_.push_back(static_cast<int>(b));
    } else if (bodies[b].kind == BodyKind::kLocation) {
      goals_.locations.push_back(bodies[b].name);
      location_bodies_.push_back(static_cast<int>(b));
    } else if (bodies[b].kind == BodyKind::kTracker) {
      goggles_body_ = static_cast<int>(b);
    }
  }
}

std::string RecordingSource::gaze_problem() const {
  if (!recording_->gaze) return "no gaze file";
  if (goggles_body_ < 0) {
    return "no body of kind tracker (the goggles) in scene.xml, so the gaze has no origin or "
           "orientation";
  }
  return "";
}

void RecordingSource::Pose(int index, HumanPose* pose) const {
  if (index < 0 || index >= num_frames()) {
    throw std::out_of_range("frame " + std::to_string(index) + " outside [0, " +
                            std::to_string(num_frames()) + ") of " + recording_->name);
  }
  ForwardKinematics(model_, recording_->offsets, recording_->joints.row(index).transpose(), pose);
}

int RecordingSource::LocationOf(int goal, int index) const {
  if (location_bodies_.empty()) return 0;
  const auto& gp = recording_->bodies[goal_bodies_[goal]].poses;
  const Eigen::Vector2d p = gp.row(index).head<2>().transpose();
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t l = 0; l < location_bodies_.size(); ++l) {
    const auto& lp = recording_->bodies[location_bodies_[l]].poses;
    const double d = (lp.row(index).head<2>().transpose() - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(l);
    }
  }
  return best;
}

void RecordingSource::ReadFrame(int index, predictor::Frame* frame) const {
  using predictor::TrackedJoint;
  HumanPose pose;
  Pose(index, &pose);
  frame->index = index;
  frame->time_sec = predictor::FramesToSeconds(index, fps());
  auto set = [&](TrackedJoint j, const Eigen::Isometry3d& X) {
    frame->X_WJ[static_cast<int>(j)] = X;
  };
  set(TrackedJoint::kHead, pose[HumanJoint::kHead]);
  set(TrackedJoint::kTorso, pose[HumanJoint::kTorso]);
  set(TrackedJoint::kPelvis, pose[HumanJoint::kPelvis]);
  set(TrackedJoint::kLeftShoulder, pose[HumanJoint::kLShoulder]);
  set(TrackedJoint::kRightShoulder, pose[HumanJoint::kRShoulder]);
  // The hands are the wrist joints: the last joints of MoGaze's arms (docs/predictor.md).
  set(TrackedJoint::kLeftHand, pose[HumanJoint::kLWrist]);
  set(TrackedJoint::kRightHand, pose[HumanJoint::kRWrist]);

  const int num_goals = goals_.size();
  if (frame->p_WG.rows() != num_goals) frame->p_WG.resize(num_goals, 3);
  if (frame->goal_location.size() != num_goals) frame->goal_location.resize(num_goals);
  for (int g = 0; g < num_goals; ++g) {
    frame->p_WG.row(g) = recording_->bodies[goal_bodies_[g]].poses.row(index).head<3>();
    frame->goal_location[g] = LocationOf(g, index);
  }

  // Gaze: origin at the goggles body, direction R(q_goggles) R(q_calibration) g.
  frame->gaze.valid = false;
  frame->gaze_hit.reset();
  if (recording_->gaze && goggles_body_ >= 0) {
    const auto& samples = recording_->gaze->samples;
    const BodyTrajectory& goggles = recording_->bodies[goggles_body_].poses;
    const double conf = samples(index, samples.cols() - 1);
    if (std::isfinite(conf) && conf >= options_.min_gaze_confidence) {
      if (const auto d =
              GazeDirection(*recording_->gaze, goggles, index, options_.humoro_gaze_direction)) {
        frame->gaze.origin_W = goggles.row(index).head<3>().transpose();
        frame->gaze.direction_W = *d;
        frame->gaze.valid = true;
      }
    }
  }
}

bool GazeVectorUsable(const Eigen::Vector3d& g) {
  const double norm = g.norm();
  return norm > 0 && std::isfinite(norm);
}

std::optional<Eigen::Vector3d> GazeDirection(const RecordedGaze& gaze,
                                             const BodyTrajectory& goggles, int index,
                                             bool humoro_direction) {
  Eigen::Vector3d g = gaze.samples.row(index).segment<3>(2).transpose();
  const Eigen::Quaterniond q_WG = QuaternionFromRow(goggles, index);
  // A norm that overflows (|g| = 1e300) would normalize to (0, 0, 0): such a sample is invalid.
  if (!GazeVectorUsable(g) || !(q_WG.coeffs().norm() > 0)) return std::nullopt;
  if (g.z() < 0) g = -g;  // humoro mirrors gaze points behind the tracker
  const Eigen::Vector3d v = q_WG.normalized() * (gaze.calibration * g);
  const Eigen::Vector3d d =
      humoro_direction ? Eigen::Vector3d(v - goggles.row(index).head<3>().transpose()) : v;
  const double d_norm = d.norm();
  if (!(d_norm > 0) || !std::isfinite(d_norm)) return std::nullopt;
  return d / d_norm;
}

std::unique_ptr<RecordingSource> OpenRecording(const std::string& prefix,
                                               const ReadOptions& options) {
  auto rec = std::make_shared<const Recording>(ReadRecording(prefix, options));
  RecordingSource::Options source_options;
  source_options.min_gaze_confidence = options.min_gaze_confidence;
  return std::make_unique<RecordingSource>(std::move(rec), source_options);
}

std::vector<std::unique_ptr<RecordingSource>> OpenParticipants(const std::string& dir,
                                                               const std::vector<int>& participants,
                                                               const ReadOptions& options) {
  const std::vector<std::string> prefixes = FindRecordings(dir);
  std::vector<std::unique_ptr<RecordingSource>> sources;
  for (int p : participants) {
    bool found = false;
    for (const std::string& prefix : prefixes) {
      if (ParseRecordingName(prefix).first != p) continue;
      sources.push_back(OpenRecording(prefix, options));
      found = true;
    }
    if (!found) {
      throw std::invalid_argument("participant " + std::to_string(p) + " has no recording in " +
                                  dir + " (" + std::to_string(prefixes.size()) +
                                  " recordings there); hint: check --data and --participants");
    }
  }
  std::sort(sources.begin(), sources.end(),
            [](const auto& a, const auto& b) { return a->name() < b->name(); });
  return sources;
}

RecordingFiles::RecordingFiles(const std::string& dir, const std::vector<int>& participants,
                               const ReadOptions& options, int window_frames)
    : options_(options), window_frames_(window_frames) {
  if (window_frames < 1) {
    throw std::invalid_argument("RecordingFiles: window_frames = " + std::to_string(window_frames) +
                                "; violated constraint: >= 1");
  }
  const std::vector<std::string> prefixes = FindRecordings(dir);
  for (int p : participants) {
    bool found = false;
    for (const std::string& prefix : prefixes) {
      if (ParseRecordingName(prefix).first != p) continue;
      prefixes_.push_back(prefix);
      found = true;
    }
    if (!found) {
      throw std::invalid_argument("participant " + std::to_string(p) + " has no recording in " +
                                  dir + " (" + std::to_string(prefixes.size()) +
                                  " recordings there); hint: check --data and --participants");
    }
  }
  // The order of OpenParticipants: by recording name (the file name of the prefix).
  std::stable_sort(prefixes_.begin(), prefixes_.end(), [](const auto& a, const auto& b) {
    return std::filesystem::path(a).filename().string() <
           std::filesystem::path(b).filename().string();
  });
  prefixes_.erase(std::unique(prefixes_.begin(), prefixes_.end()), prefixes_.end());
}

std::shared_ptr<const predictor::FrameSource> RecordingFiles::Open(int k) const {
  if (k < 0 || k >= size()) {
    throw std::out_of_range("RecordingFiles::Open: recording " + std::to_string(k) +
                            " outside [0, " + std::to_string(size()) + ")");
  }
  return std::make_shared<StreamedRecordingSource>(prefixes_[k], options_, window_frames_);
}

// --- StreamedRecordingSource -----------------------------------------------------------------

namespace {

std::atomic<long long> streamed_frames{0};
std::atomic<long long> peak_streamed_frames{0};

// Adds `delta` frames to those held by the windows, raising the peak.
void CountStreamedFrames(long long delta) {
  const long long now = streamed_frames += delta;
  long long peak = peak_streamed_frames.load();
  while (now > peak && !peak_streamed_frames.compare_exchange_weak(peak, now)) {
  }
}

RecordingSource::Options SourceOptions(const ReadOptions& options) {
  RecordingSource::Options out;
  out.min_gaze_confidence = options.min_gaze_confidence;
  return out;
}

int CheckedWindow(int window_frames) {
  if (window_frames < 1) {
    throw std::invalid_argument("StreamedRecordingSource: window_frames = " +
                                std::to_string(window_frames) + "; violated constraint: >= 1");
  }
  return window_frames;
}

}  // namespace

long long StreamedFramesInMemory() { return streamed_frames.load(); }
long long PeakStreamedFramesInMemory() { return peak_streamed_frames.load(); }
void ResetPeakStreamedFrames() { peak_streamed_frames = streamed_frames.load(); }

StreamedRecordingSource::StreamedRecordingSource(const std::string& prefix,
                                                 const ReadOptions& options, int window_frames)
    : reader_(prefix, options),
      window_frames_(CheckedWindow(window_frames)),
      window_(std::make_shared<Recording>(reader_.header())),
      inner_(window_, SourceOptions(options)) {}

StreamedRecordingSource::~StreamedRecordingSource() { CountStreamedFrames(-window_->num_frames()); }

void StreamedRecordingSource::ReadFrame(int index, predictor::Frame* frame) const {
  const std::lock_guard lock(mutex_);
  if (window_start_ < 0 || index < window_start_ ||
      index >= window_start_ + window_->num_frames()) {
    if (index < 0 || index >= num_frames()) {
      throw std::out_of_range("frame " + std::to_string(index) + " outside [0, " +
                              std::to_string(num_frames()) + ") of " + name());
    }
    const int start = index / window_frames_ * window_frames_;
    const int count = std::min(window_frames_, num_frames() - start);
    const int held = window_->num_frames();
    window_start_ = -1;  // until the window is whole again
    try {
      reader_.ReadFrames(start, count, window_.get());
    } catch (...) {
      CountStreamedFrames(window_->num_frames() - held);
      throw;
    }
    CountStreamedFrames(count - held);
    window_start_ = start;
  }
  inner_.ReadFrame(index - window_start_, frame);
  frame->index = index;
  frame->time_sec = predictor::FramesToSeconds(index, fps());
}

}  // namespace intentsim::sim
