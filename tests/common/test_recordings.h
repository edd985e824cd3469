#pragma once
// Small recordings built in memory for the tests, whose poses and gaze can be worked out by hand.

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <string>

#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::test {

inline constexpr double kPi = 3.14159265358979323846;

/// Adds a body `name` (kind from its name) standing still at `p` with orientation `q` in every
/// one of the recording's frames.
inline void AddStillBody(sim::Recording* rec, const std::string& name, const Eigen::Vector3d& p,
                         const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  sim::RecordedBody b;
  b.name = name;
  b.kind = sim::InferBodyKind(name);
  b.poses.resize(rec->num_frames(), 7);
  for (int i = 0; i < rec->num_frames(); ++i) {
    b.poses.row(i) << p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w();
  }
  rec->bodies.push_back(b);
  sim::AssignBodyIds(&rec->bodies);
}

/// A person of the default skeleton standing in the neutral pose at (0, 0.8) facing +X for `n`
/// frames, the goggles at (0.1, 0.8, 1.55) with the tracker's +z turned to world +X (identity
/// calibration), the gaze straight ahead (g = (0, 0, 1000), confidence 0.9) at a cup_red 1.5 m
/// away at eye height, and the table of the MoGaze room. No segments: the caller adds them.
/// In the tracker frame +x is world down (-Z) and +y world left (+Y).
inline sim::Recording StandingLookingAtCup(int n, const std::string& name = "p2_1") {
  sim::Recording rec;
  rec.name = name;
  std::tie(rec.participant, rec.session) = sim::ParseRecordingName(name);
  rec.joints = sim::JointTrajectory::Zero(n, sim::kNumJointColumns);
  for (int i = 0; i < n; ++i) {
    rec.joints(i, 1) = 0.8;
    rec.joints(i, 2) = 0.9;
    rec.joints(i, 5) = kPi / 2;  // baseRotZ: the body's forward (-Y) turned to world +X
  }
  rec.offsets = sim::HumanModel::MoGaze().default_offsets();
  AddStillBody(&rec, "goggles", {0.1, 0.8, 1.55},
               Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY())));
  AddStillBody(&rec, "cup_red", {1.6, 0.8, 1.55});
  AddStillBody(&rec, "table", {0.6, 2.2, 0.69});
  rec.gaze.emplace();
  rec.gaze->samples = sim::GazeSamples::Zero(n, 6);
  rec.gaze->samples.col(4).setConstant(1000.0);
  rec.gaze->samples.col(5).setConstant(0.9);
  return rec;
}

/// Writes `rec` into `dir` (created) as `dir/<rec.name>`; returns the prefix.
inline std::string WriteInto(const std::filesystem::path& dir, const sim::Recording& rec) {
  std::filesystem::create_directories(dir);
  const std::string prefix = (dir / rec.name).string();
  sim::WriteRecording(prefix, rec);
  return prefix;
}

}  // namespace intentsim::test
