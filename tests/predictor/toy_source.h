#pragma once
// A small synthetic FrameSource for predictor tests: ten goals on three macro locations, a human
// who walks towards each goal in turn, turns the head to it and looks at it more often as the
// grasp nears, and reaches with the right hand at the end. Deterministic from (participant, seed).

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "intentsim/predictor/stream.h"

namespace intentsim::predictor::testing {

class ToySource : public FrameSource {
 public:
  struct Options {
    int participant = 1;
    int picks = 6;
    int min_approach_frames = 150;
    int max_approach_frames = 450;
    int carry_frames = 40;
    bool has_gaze = true;
    std::uint64_t seed = 7;
  };

  explicit ToySource(Options options) : options_(options) {
    goals_.locations = {"table", "laiva_shelf", "vesken_shelf"};
    const Eigen::Vector3d base[3] = {{0.0, 0.0, 0.75}, {3.0, 0.0, 1.2}, {0.0, 3.0, 1.0}};
    for (int g = 0; g < 10; ++g) {
      goals_.names.push_back("object_" + std::to_string(g));
      const int loc = g % 3;
      location_.push_back(loc);
      p_WG_.push_back(base[loc] + Eigen::Vector3d(0.3 * (g / 3) - 0.3, 0.0, 0.0));
    }
    std::mt19937_64 rng(options.seed * 1000 + options.participant);
    auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    Eigen::Vector3d pos(1.5, 1.5, 0.0);
    int frame = 0;
    for (int p = 0; p < options.picks; ++p) {
      const int goal = static_cast<int>(rng() % 10);
      const int length =
          options.min_approach_frames +
          static_cast<int>(rng() % (options.max_approach_frames - options.min_approach_frames + 1));
      const Eigen::Vector3d goal_floor(p_WG_[goal].x(), p_WG_[goal].y(), 0.0);
      const Eigen::Vector3d stand = goal_floor + 0.5 * (pos - goal_floor).normalized();
      segments_.push_back({frame, frame + length - 1, "null"});
      int distractor = static_cast<int>(rng() % 10);
      for (int t = 0; t < length; ++t) {
        const double u = static_cast<double>(t) / length;
        State s;
        s.pelvis = pos + (stand - pos) * std::min(1.0, 1.3 * u);
        s.goal = goal;
        if (t % 30 == 0) distractor = static_cast<int>(rng() % 10);
        s.gaze_goal = uniform() < 0.25 + 0.7 * u ? goal : distractor;
        s.gaze_noise = Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5) * 0.08;
        s.reach = std::max(0.0, (u - 0.75) / 0.25);
        s.gaze_valid = uniform() > 0.05;
        states_.push_back(s);
      }
      frame += length;
      segments_.push_back({frame, frame + options.carry_frames - 1, goals_.names[goal]});
      for (int t = 0; t < options.carry_frames; ++t) {
        State s = states_.back();
        s.reach = 1.0;
        states_.push_back(s);
      }
      frame += options.carry_frames;
      pos = stand;
    }
  }

  std::string name() const override { return "p" + std::to_string(options_.participant) + "_1"; }
  int participant() const override { return options_.participant; }
  int num_frames() const override { return static_cast<int>(states_.size()); }
  bool has_gaze() const override { return options_.has_gaze; }
  const GoalSet& goals() const override { return goals_; }
  const std::vector<Segment>& segments() const override { return segments_; }

  void ReadFrame(int index, Frame* frame) const override {
    if (index < 0 || index >= num_frames()) throw std::out_of_range("ToySource::ReadFrame");
    const State& s = states_[index];
    frame->index = index;
    frame->time_sec = index / kMoGazeFps;
    for (int g = 0; g < 10; ++g) {
      frame->p_WG.row(g) = p_WG_[g].transpose();
      frame->goal_location(g) = location_[g];
    }
    const Eigen::Vector3d target = p_WG_[s.goal];
    const Eigen::Vector3d heights[kNumTrackedJoints] = {
        {0, 0, 1.65},   {0, 0, 1.3},    {0, 0, 1.0},    {0.2, 0, 1.0},
        {-0.2, 0, 1.0}, {0.2, 0, 1.45}, {-0.2, 0, 1.45}};
    for (int j = 0; j < kNumTrackedJoints; ++j) {
      Eigen::Vector3d p = s.pelvis + heights[j];
      if (j == static_cast<int>(TrackedJoint::kRightHand)) p += s.reach * (target - p);
      Eigen::Vector3d forward = target - p;
      if (j != static_cast<int>(TrackedJoint::kHead)) forward.z() = 0.0;
      if (forward.norm() < 1e-6) forward = Eigen::Vector3d::UnitX();
      frame->X_WJ[j] = Pose(p, forward.normalized());
    }
    const Eigen::Vector3d eye = s.pelvis + heights[0];
    frame->gaze.origin_W = eye;
    frame->gaze.direction_W = (p_WG_[s.gaze_goal] + s.gaze_noise - eye).normalized();
    frame->gaze.valid = options_.has_gaze && s.gaze_valid;
  }

  /// Body frame at p with -Y along `forward` and Z as close to up as possible.
  static Eigen::Isometry3d Pose(const Eigen::Vector3d& p, const Eigen::Vector3d& forward) {
    const Eigen::Vector3d y = -forward;
    Eigen::Vector3d x = y.cross(Eigen::Vector3d::UnitZ());
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
    x.normalize();
    const Eigen::Vector3d z = x.cross(y);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear().col(0) = x;
    X.linear().col(1) = y;
    X.linear().col(2) = z;
    X.translation() = p;
    return X;
  }

 private:
  struct State {
    Eigen::Vector3d pelvis;
    int goal = 0;
    int gaze_goal = 0;
    Eigen::Vector3d gaze_noise = Eigen::Vector3d::Zero();
    double reach = 0.0;
    bool gaze_valid = true;
  };
  Options options_;
  GoalSet goals_;
  std::vector<Eigen::Vector3d> p_WG_;
  std::vector<int> location_;
  std::vector<Segment> segments_;
  std::vector<State> states_;
};

// A split of ToySources opened one at a time (a new source per Open, as files are read), which
// counts how many are alive at once: the seam to check that evaluation and training hold at
// most one recording per thread.
class CountingToySet : public FrameSourceSet {
 public:
  explicit CountingToySet(std::vector<ToySource::Options> recordings)
      : recordings_(std::move(recordings)) {}
  int size() const override { return static_cast<int>(recordings_.size()); }
  std::shared_ptr<const FrameSource> Open(int k) const override {
    const int now = ++alive_;
    int seen = max_alive_.load();
    while (now > seen && !max_alive_.compare_exchange_weak(seen, now)) {
    }
    ++opened_;
    return std::shared_ptr<const FrameSource>(new ToySource(recordings_.at(k)),
                                              [this](const FrameSource* s) {
                                                delete s;
                                                --alive_;
                                              });
  }
  int max_alive() const { return max_alive_.load(); }
  int alive() const { return alive_.load(); }
  int opened() const { return opened_.load(); }

 private:
  std::vector<ToySource::Options> recordings_;
  mutable std::atomic<int> alive_{0}, max_alive_{0}, opened_{0};
};

}  // namespace intentsim::predictor::testing
