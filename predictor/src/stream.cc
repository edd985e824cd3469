#include "intentsim/predictor/stream.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace intentsim::predictor {

const std::array<std::string, kNumTrackedJoints>& TrackedJointNames() {
  static const std::array<std::string, kNumTrackedJoints> kNames = {
      "head", "torso", "pelvis", "lhand", "rhand", "lshoulder", "rshoulder"};
  return kNames;
}

namespace {
std::optional<int> IndexOf(const std::vector<std::string>& v, const std::string& name) {
  auto it = std::find(v.begin(), v.end(), name);
  if (it == v.end()) return std::nullopt;
  return static_cast<int>(it - v.begin());
}
}  // namespace

std::optional<int> GoalSet::Find(const std::string& name) const { return IndexOf(names, name); }

std::optional<int> GoalSet::FindLocation(const std::string& name) const {
  return IndexOf(locations, name);
}

Frame MakeFrame(const GoalSet& goals) {
  Frame f;
  f.X_WJ.fill(Eigen::Isometry3d::Identity());
  f.p_WG.setZero(goals.size(), 3);
  f.goal_location.setZero(goals.size());
  return f;
}

std::shared_ptr<const FrameSource> FrameSourceList::Open(int k) const {
  if (k < 0 || k >= size()) {
    throw std::out_of_range("FrameSourceList::Open: recording " + std::to_string(k) +
                            " outside [0, " + std::to_string(size()) + ")");
  }
  // Not owned: an empty deleter.
  return std::shared_ptr<const FrameSource>(sources_[k], [](const FrameSource*) {});
}

}  // namespace intentsim::predictor
