#include "intentsim/predictor/features.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace intentsim::predictor {

const std::array<std::string, kNumFeatures>& FeatureNames() {
  static const std::array<std::string, kNumFeatures> kNames = [] {
    std::array<std::string, kNumFeatures> names;
    const auto& joints = TrackedJointNames();
    for (int j = 0; j < kNumTrackedJoints; ++j) {
      names[j] = joints[j] + "_euc";
      names[kNumTrackedJoints + j] = joints[j] + "_ori";
    }
    names[kGazeFeature] = "gaze";
    names[kCumulativeGazeFeature] = "cum_gaze";
    return names;
  }();
  return kNames;
}

int FeatureIndex(const std::string& name) {
  const auto& names = FeatureNames();
  for (int i = 0; i < kNumFeatures; ++i) {
    if (names[i] == name) return i;
  }
  std::ostringstream msg;
  msg << "unknown feature '" << name << "'; hint: known features are";
  for (const auto& n : names) msg << " " << n;
  throw std::invalid_argument(msg.str());
}

std::vector<int> FeatureIndices(const std::vector<std::string>& names) {
  std::vector<int> out;
  out.reserve(names.size());
  for (const std::string& n : names) {
    int index = FeatureIndex(n);
    for (int seen : out) {
      if (seen == index) {
        throw std::invalid_argument("feature '" + n +
                                    "' listed twice; hint: give each feature once");
      }
    }
    out.push_back(index);
  }
  return out;
}

bool FeatureHigherIsBetter(int feature) { return feature == kCumulativeGazeFeature; }

const std::vector<std::string>& SelectedFeatureNames() {
  static const std::vector<std::string> kNames = {"gaze", "cum_gaze", "head_ori", "rhand_euc",
                                                  "rhand_ori"};
  return kNames;
}

const std::vector<std::string>& NoGazeFeatureNames() {
  static const std::vector<std::string> kNames = {"head_euc", "head_ori", "rhand_euc", "rhand_ori"};
  return kNames;
}

std::vector<std::string> AllFeatureNames() {
  const auto& names = FeatureNames();
  return std::vector<std::string>(names.begin(), names.end());
}

double PointToRayDistance(const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                          const Eigen::Vector3d& direction_W) {
  const Eigen::Vector3d v = p_W - origin_W;
  const double along = v.dot(direction_W);
  if (along <= 0.0) return v.norm();
  return (v - along * direction_W).norm();
}

double PointToLineDistance(const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                           const Eigen::Vector3d& direction_W) {
  const Eigen::Vector3d v = p_W - origin_W;
  return (v - v.dot(direction_W) * direction_W).norm();
}

const std::string& RayDistanceName(RayDistance rule) {
  static const std::string kLine = "line", kHalfLine = "half-line";
  return rule == RayDistance::kLine ? kLine : kHalfLine;
}

RayDistance ParseRayDistance(const std::string& name) {
  for (const RayDistance rule : {RayDistance::kLine, RayDistance::kHalfLine}) {
    if (name == RayDistanceName(rule)) return rule;
  }
  throw std::invalid_argument("unknown ray distance '" + name + "'; known: line, half-line");
}

double RayDistanceTo(RayDistance rule, const Eigen::Vector3d& p_W, const Eigen::Vector3d& origin_W,
                     const Eigen::Vector3d& direction_W) {
  return rule == RayDistance::kLine ? PointToLineDistance(p_W, origin_W, direction_W)
                                    : PointToRayDistance(p_W, origin_W, direction_W);
}

void FeatureOptions::Validate() const {
  if (!(std::isfinite(cumulative_gaze_threshold_m) && cumulative_gaze_threshold_m > 0.0)) {
    throw std::invalid_argument("FeatureOptions::cumulative_gaze_threshold_m = " +
                                std::to_string(cumulative_gaze_threshold_m) +
                                "; violated constraint: finite and > 0");
  }
  if (!(std::isfinite(missing_gaze_distance_m) && missing_gaze_distance_m > 0.0)) {
    throw std::invalid_argument(
        "FeatureOptions::missing_gaze_distance_m = " + std::to_string(missing_gaze_distance_m) +
        "; violated constraint: finite and > 0");
  }
}

FeatureExtractor::FeatureExtractor(FeatureOptions options) : options_(options) {
  options_.Validate();
}

void FeatureExtractor::Reset(int num_goals) {
  if (num_goals < 1) {
    throw std::invalid_argument("FeatureExtractor::Reset: num_goals = " +
                                std::to_string(num_goals) + "; hint: a goal set needs a goal");
  }
  if (features_.rows() != num_goals) {
    features_.resize(num_goals, kNumFeatures);
    previous_.resize(num_goals, kNumFeatures);
  }
  features_.setZero();
  have_gaze_ = false;
}

bool FeatureExtractor::Update(const Frame& frame) {
  const int n = num_goals();
  if (frame.p_WG.rows() != n) {
    throw std::invalid_argument("FeatureExtractor::Update: frame " + std::to_string(frame.index) +
                                " has " + std::to_string(frame.p_WG.rows()) + " goals, expected " +
                                std::to_string(n) +
                                "; hint: call Reset with the stream's goal count");
  }
  bool finite = frame.p_WG.allFinite();
  for (int j = 0; finite && j < kNumTrackedJoints; ++j) {
    finite = frame.X_WJ[j].matrix().allFinite();
  }
  if (!finite) {
    ++skipped_frames_;
    return false;
  }

  previous_ = features_;  // same size: no allocation
  for (int j = 0; j < kNumTrackedJoints; ++j) {
    const Eigen::Vector3d p_WJ = frame.X_WJ[j].translation();
    // Forward of the MoGaze body frames is -Y.
    const Eigen::Vector3d forward_W = -frame.X_WJ[j].linear().col(1).normalized();
    for (int g = 0; g < n; ++g) {
      const Eigen::Vector3d p_WG = frame.p_WG.row(g).transpose();
      features_(g, j) = (p_WG - p_WJ).norm();
      features_(g, kNumTrackedJoints + j) =
          RayDistanceTo(options_.ray_distance, p_WG, p_WJ, forward_W);
    }
  }

  // Finite poses or goals so far out (1e300 m) that a distance overflows: skipped as well.
  if (!features_.leftCols(kGazeFeature).allFinite()) {
    features_ = previous_;
    ++skipped_frames_;
    return false;
  }

  const GazeRay& gaze = frame.gaze;
  bool gaze_ok = gaze.valid && gaze.origin_W.allFinite() && gaze.direction_W.allFinite() &&
                 gaze.direction_W.squaredNorm() > 0.0;
  if (gaze_ok) {
    const Eigen::Vector3d d_W = gaze.direction_W.normalized();
    for (int g = 0; g < n; ++g) {
      features_(g, kGazeFeature) =
          RayDistanceTo(options_.ray_distance, frame.p_WG.row(g).transpose(), gaze.origin_W, d_W);
    }
    // A distance that overflows (an eye 1e300 m out): an invalid sample, the last one held.
    gaze_ok = features_.col(kGazeFeature).allFinite();
    if (!gaze_ok) features_.col(kGazeFeature) = previous_.col(kGazeFeature);
  }
  if (gaze_ok) {
    for (int g = 0; g < n; ++g) {
      if (features_(g, kGazeFeature) < options_.cumulative_gaze_threshold_m) {
        features_(g, kCumulativeGazeFeature) += 1.0;
      }
    }
    have_gaze_ = true;
  } else {
    ++invalid_gaze_frames_;
    if (!have_gaze_) features_.col(kGazeFeature).setConstant(options_.missing_gaze_distance_m);
  }
  return true;
}

FeatureMeanAccumulator::FeatureMeanAccumulator() { sum_.setZero(); }

void FeatureMeanAccumulator::Add(const FeatureMatrix& features) {
  sum_ += features.colwise().sum().transpose();
  count_ += features.rows();
}

void FeatureMeanAccumulator::Merge(const FeatureMeanAccumulator& other) {
  sum_ += other.sum_;
  count_ += other.count_;
}

Eigen::VectorXd FeatureMeanAccumulator::Mean() const {
  if (count_ == 0) {
    throw std::invalid_argument(
        "feature mean of an empty training set; hint: the training split has no pick segments");
  }
  Eigen::VectorXd mean = sum_ / static_cast<double>(count_);
  for (int i = 0; i < kNumFeatures; ++i) {
    if (!(mean(i) > 0.0) || !std::isfinite(mean(i))) mean(i) = 1.0;
  }
  return mean;
}

FeatureCorrelationAccumulator::FeatureCorrelationAccumulator() {
  sum_.setZero();
  sum_outer_.setZero();
}

void FeatureCorrelationAccumulator::Add(const FeatureMatrix& features) {
  for (int r = 0; r < features.rows(); ++r) {
    const Eigen::Matrix<double, kNumFeatures, 1> x = features.row(r).transpose();
    sum_ += x;
    sum_outer_.noalias() += x * x.transpose();
  }
  count_ += features.rows();
}

void FeatureCorrelationAccumulator::Merge(const FeatureCorrelationAccumulator& other) {
  sum_ += other.sum_;
  sum_outer_ += other.sum_outer_;
  count_ += other.count_;
}

Eigen::MatrixXd FeatureCorrelationAccumulator::Correlation() const {
  if (count_ < 2) {
    throw std::invalid_argument("feature correlation needs at least two rows, got " +
                                std::to_string(count_));
  }
  const double n = static_cast<double>(count_);
  const Eigen::Matrix<double, kNumFeatures, 1> mean = sum_ / n;
  Eigen::MatrixXd cov = sum_outer_ / n - mean * mean.transpose();
  Eigen::MatrixXd corr = Eigen::MatrixXd::Identity(kNumFeatures, kNumFeatures);
  for (int a = 0; a < kNumFeatures; ++a) {
    for (int b = 0; b < kNumFeatures; ++b) {
      if (a == b) continue;
      const double denom = std::sqrt(std::max(cov(a, a), 0.0) * std::max(cov(b, b), 0.0));
      corr(a, b) = denom > 1e-12 ? std::clamp(cov(a, b) / denom, -1.0, 1.0) : 0.0;
    }
  }
  return corr;
}

}  // namespace intentsim::predictor
