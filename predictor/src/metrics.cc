#include "intentsim/predictor/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace intentsim::predictor {
namespace {

std::string Text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

bool IsProbability(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }

}  // namespace

std::string ConfidenceKindName(ConfidenceKind kind) {
  switch (kind) {
    case ConfidenceKind::kNone:
      return "none";
    case ConfidenceKind::kAnswer:
      return "answer";
    case ConfidenceKind::kPerClass:
      return "per_class";
  }
  return "unknown";
}

void SegmentMetricsOptions::Validate() const {
  for (size_t k = 0; k < thresholds.size(); ++k) {
    if (!IsProbability(thresholds[k]) || (k > 0 && !(thresholds[k] > thresholds[k - 1]))) {
      throw std::invalid_argument("SegmentMetricsOptions::thresholds[" + std::to_string(k) +
                                  "] = " + Text(thresholds[k]) +
                                  "; violated constraint: strictly increasing, in [0, 1]");
    }
  }
  if (calibration_bins < 1 || calibration_bins > 1000) {
    throw std::invalid_argument(
        "SegmentMetricsOptions::calibration_bins = " + std::to_string(calibration_bins) +
        "; violated constraint: 1 <= calibration_bins <= 1000");
  }
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw std::invalid_argument("SegmentMetricsOptions::fps = " + Text(fps) +
                                "; violated constraint: fps > 0");
  }
}

std::optional<Quartiles> ComputeQuartiles(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  // Type 7: the value at rank p (n - 1), interpolated between its neighbours.
  auto at = [&](double p) {
    const double rank = p * static_cast<double>(values.size() - 1);
    const size_t below = static_cast<size_t>(std::floor(rank));
    const size_t above = std::min(below + 1, values.size() - 1);
    return values[below] + (rank - below) * (values[above] - values[below]);
  };
  return Quartiles{at(0.25), at(0.5), at(0.75)};
}

SegmentMetricsAccumulator::SegmentMetricsAccumulator(ConfidenceKind kind,
                                                     SegmentMetricsOptions options)
    : kind_(kind), options_(std::move(options)) {
  options_.Validate();
  if (kind_ != ConfidenceKind::kNone) {
    answered_.assign(options_.thresholds.size(), 0);
    answered_correct_.assign(options_.thresholds.size(), 0);
  }
  if (kind_ == ConfidenceKind::kPerClass) {
    bin_ticks_.assign(options_.calibration_bins, 0);
    bin_correct_.assign(options_.calibration_bins, 0);
    bin_confidence_.assign(options_.calibration_bins, 0.0);
  }
}

void SegmentMetricsAccumulator::BeginSegment(int truth) {
  if (open_) {
    throw std::logic_error("SegmentMetricsAccumulator::BeginSegment: segment " +
                           std::to_string(segments_) + " is still open; hint: call EndSegment");
  }
  if (truth < 0) {
    throw std::invalid_argument("SegmentMetricsAccumulator::BeginSegment: truth = " +
                                std::to_string(truth) + "; violated constraint: truth >= 0");
  }
  open_ = true;
  truth_ = truth;
  segment_ticks_ = 0;
  last_frames_before_grasp_ = 0;
  right_once_ = false;
  last_right_ = false;
  streak_start_frames_ = 0;
}

void SegmentMetricsAccumulator::AddTick(const MetricTick& tick) {
  if (!open_) {
    throw std::logic_error(
        "SegmentMetricsAccumulator::AddTick outside a segment; hint: call "
        "BeginSegment first");
  }
  const std::string where = "SegmentMetricsAccumulator::AddTick (segment " +
                            std::to_string(segments_) + ", tick " + std::to_string(segment_ticks_) +
                            "): ";
  if (tick.frames_before_grasp < 1 ||
      (segment_ticks_ > 0 && tick.frames_before_grasp >= last_frames_before_grasp_)) {
    throw std::invalid_argument(
        where + "frames_before_grasp = " + std::to_string(tick.frames_before_grasp) +
        (segment_ticks_ > 0 ? " after " + std::to_string(last_frames_before_grasp_) : "") +
        "; violated constraint: >= 1 and strictly decreasing; hint: add the ticks in time order");
  }
  if (tick.predicted < 0) {
    throw std::invalid_argument(where + "predicted = " + std::to_string(tick.predicted) +
                                "; violated constraint: predicted >= 0");
  }
  double confidence = 0.0;
  if (kind_ == ConfidenceKind::kAnswer) {
    if (!IsProbability(tick.confidence)) {
      throw std::invalid_argument(where + "confidence = " + Text(tick.confidence) +
                                  "; violated constraint: in [0, 1]");
    }
    confidence = tick.confidence;
  } else if (kind_ == ConfidenceKind::kPerClass) {
    const Eigen::Index classes = tick.probabilities.size();
    if (tick.predicted >= classes || truth_ >= classes) {
      throw std::invalid_argument(where + std::to_string(classes) + " probabilities for answer " +
                                  std::to_string(tick.predicted) + " and truth " +
                                  std::to_string(truth_) +
                                  "; hint: give one probability per class");
    }
    for (Eigen::Index c = 0; c < classes; ++c) {
      if (!IsProbability(tick.probabilities(c))) {
        throw std::invalid_argument(where + "probabilities(" + std::to_string(c) +
                                    ") = " + Text(tick.probabilities(c)) +
                                    "; violated constraint: in [0, 1]");
      }
    }
    confidence = tick.probabilities(tick.predicted);
  }

  const bool right = tick.predicted == truth_;
  if (right && !last_right_) streak_start_frames_ = tick.frames_before_grasp;
  right_once_ = right_once_ || right;
  last_right_ = right;
  last_frames_before_grasp_ = tick.frames_before_grasp;
  ++segment_ticks_;
  ++ticks_;

  for (size_t k = 0; k < answered_.size(); ++k) {
    if (confidence < options_.thresholds[k]) break;  // thresholds increase
    ++answered_[k];
    if (right) ++answered_correct_[k];
  }
  if (kind_ == ConfidenceKind::kPerClass) {
    const int bins = options_.calibration_bins;
    const int bin = std::min(bins - 1, static_cast<int>(std::floor(confidence * bins)));
    ++bin_ticks_[bin];
    bin_confidence_[bin] += confidence;
    if (right) ++bin_correct_[bin];
    double brier = 0.0;
    for (Eigen::Index c = 0; c < tick.probabilities.size(); ++c) {
      const double e = tick.probabilities(c) - (c == truth_ ? 1.0 : 0.0);
      brier += e * e;
    }
    brier_sum_ += brier;
  }
}

void SegmentMetricsAccumulator::EndSegment() {
  if (!open_) {
    throw std::logic_error("SegmentMetricsAccumulator::EndSegment outside a segment");
  }
  if (segment_ticks_ == 0) {
    throw std::invalid_argument("SegmentMetricsAccumulator::EndSegment: segment " +
                                std::to_string(segments_) +
                                " has no tick; hint: a segment needs at least one prediction");
  }
  open_ = false;
  ++segments_;
  if (right_once_) ++right_at_least_once_;
  if (last_right_) {
    ++right_at_last_tick_;
    stays_right_frames_.push_back(streak_start_frames_);
  }
}

void SegmentMetricsAccumulator::Merge(const SegmentMetricsAccumulator& other) {
  if (open_ || other.open_) {
    throw std::logic_error("SegmentMetricsAccumulator::Merge with an open segment");
  }
  if (other.kind_ != kind_ || other.options_.thresholds != options_.thresholds ||
      other.options_.calibration_bins != options_.calibration_bins ||
      other.options_.fps != options_.fps) {
    throw std::invalid_argument("SegmentMetricsAccumulator::Merge: confidence '" +
                                ConfidenceKindName(other.kind_) + "' into '" +
                                ConfidenceKindName(kind_) +
                                "', or other options; hint: merge metrics of one predictor");
  }
  segments_ += other.segments_;
  ticks_ += other.ticks_;
  right_at_least_once_ += other.right_at_least_once_;
  right_at_last_tick_ += other.right_at_last_tick_;
  stays_right_frames_.insert(stays_right_frames_.end(), other.stays_right_frames_.begin(),
                             other.stays_right_frames_.end());
  for (size_t k = 0; k < answered_.size(); ++k) {
    answered_[k] += other.answered_[k];
    answered_correct_[k] += other.answered_correct_[k];
  }
  for (size_t b = 0; b < bin_ticks_.size(); ++b) {
    bin_ticks_[b] += other.bin_ticks_[b];
    bin_correct_[b] += other.bin_correct_[b];
    bin_confidence_[b] += other.bin_confidence_[b];
  }
  brier_sum_ += other.brier_sum_;
}

SegmentMetrics SegmentMetricsAccumulator::Metrics() const {
  if (open_) {
    throw std::logic_error("SegmentMetricsAccumulator::Metrics: segment " +
                           std::to_string(segments_) + " is still open; hint: call EndSegment");
  }
  SegmentMetrics m;
  m.kind = kind_;
  m.segments = segments_;
  m.ticks = ticks_;
  m.right_at_least_once = right_at_least_once_;
  m.right_at_last_tick = right_at_last_tick_;
  for (int frames : stays_right_frames_) {
    m.stays_right_sec.push_back(FramesToSeconds(frames, options_.fps));
  }
  m.stays_right = ComputeQuartiles(m.stays_right_sec);
  for (size_t k = 0; k < answered_.size(); ++k) {
    ThresholdPoint p;
    p.threshold = options_.thresholds[k];
    p.answered = answered_[k];
    p.correct = answered_correct_[k];
    p.coverage = ticks_ > 0 ? static_cast<double>(answered_[k]) / ticks_ : 0.0;
    if (answered_[k] > 0) p.accuracy = static_cast<double>(answered_correct_[k]) / answered_[k];
    m.threshold_curve.push_back(p);
  }
  if (kind_ == ConfidenceKind::kPerClass) {
    Calibration c;
    c.ticks = ticks_;
    c.brier = ticks_ > 0 ? brier_sum_ / ticks_ : 0.0;
    // sum_b n_b / n |acc_b - conf_b| = sum_b |correct_b - confidence sum_b| / n.
    double gap = 0.0;
    const int bins = options_.calibration_bins;
    for (int b = 0; b < bins; ++b) {
      ReliabilityBin bin;
      bin.lower = static_cast<double>(b) / bins;
      bin.upper = static_cast<double>(b + 1) / bins;
      bin.ticks = bin_ticks_[b];
      if (bin.ticks > 0) {
        bin.mean_confidence = bin_confidence_[b] / bin.ticks;
        bin.accuracy = static_cast<double>(bin_correct_[b]) / bin.ticks;
      }
      gap += std::abs(static_cast<double>(bin_correct_[b]) - bin_confidence_[b]);
      c.bins.push_back(bin);
    }
    c.ece = ticks_ > 0 ? gap / ticks_ : 0.0;
    m.calibration = c;
  }
  return m;
}

SegmentMetrics ComputeSegmentMetrics(const std::vector<MetricSegment>& segments,
                                     ConfidenceKind kind, const SegmentMetricsOptions& options) {
  SegmentMetricsAccumulator accumulator(kind, options);
  for (const MetricSegment& segment : segments) {
    accumulator.BeginSegment(segment.truth);
    for (const MetricTick& tick : segment.ticks) accumulator.AddTick(tick);
    accumulator.EndSegment();
  }
  return accumulator.Metrics();
}

}  // namespace intentsim::predictor
