#include "intentsim/predictor/metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace intentsim::predictor {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A segment of ticks (frames_before_grasp, predicted) without confidences.
MetricSegment Segment(int truth, std::vector<std::pair<int, int>> ticks) {
  MetricSegment s;
  s.truth = truth;
  for (const auto& [frames, predicted] : ticks) s.ticks.push_back({frames, predicted, 0.0, {}});
  return s;
}

// A tick with the probability of its answer.
MetricTick Confident(int frames, int predicted, double confidence) {
  return {frames, predicted, confidence, {}};
}

// A tick with one probability per class.
MetricTick WithProbabilities(int frames, int predicted, std::vector<double> p) {
  return {frames, predicted, 0.0, Eigen::Map<const Eigen::VectorXd>(p.data(), p.size())};
}

TEST(SegmentMetricsTest, TimingAndHitsOnHandBuiltSegments) {
  // (frames before the grasp, answer) per tick; at 10 fps one frame is 0.1 s.
  const std::vector<MetricSegment> segments = {
      Segment(2, {{4, 2}, {3, 0}, {2, 2}, {1, 2}}),  // right from 2 frames on: 0.2 s
      Segment(1, {{3, 1}, {2, 1}, {1, 1}}),          // right throughout: 0.3 s
      Segment(0, {{2, 0}, {1, 1}}),                  // right once, wrong at the end: none
      Segment(0, {{3, 1}, {2, 1}, {1, 1}}),          // never right
      Segment(3, {{1, 3}}),                          // one tick, right: 0.1 s
  };
  SegmentMetricsOptions options;
  options.fps = 10.0;
  const SegmentMetrics m = ComputeSegmentMetrics(segments, ConfidenceKind::kNone, options);
  EXPECT_EQ(m.kind, ConfidenceKind::kNone);
  EXPECT_EQ(m.segments, 5);
  EXPECT_EQ(m.ticks, 13);  // 4 + 3 + 2 + 3 + 1
  EXPECT_EQ(m.right_at_least_once, 4);
  EXPECT_EQ(m.right_at_last_tick, 3);
  EXPECT_THAT(m.stays_right_sec, ElementsAre(0.2, 0.3, 0.1));
  // Sorted 0.1, 0.2, 0.3: ranks 0.5, 1 and 1.5 of (n - 1) = 2.
  ASSERT_TRUE(m.stays_right.has_value());
  EXPECT_DOUBLE_EQ(m.stays_right->q1, 0.15);
  EXPECT_DOUBLE_EQ(m.stays_right->median, 0.2);
  EXPECT_DOUBLE_EQ(m.stays_right->q3, 0.25);
  // Without confidences: neither the act-or-hold curve nor the calibration.
  EXPECT_TRUE(m.threshold_curve.empty());
  EXPECT_FALSE(m.calibration.has_value());
}

TEST(SegmentMetricsTest, RightOnlyInTheMiddleHasNoStaysRightTime) {
  // Wrong, right, right, wrong: right at least once, not at the end; a run of right answers
  // that breaks before the grasp does not count.
  const SegmentMetrics m =
      ComputeSegmentMetrics({Segment(5, {{4, 1}, {3, 5}, {2, 5}, {1, 1}})}, ConfidenceKind::kNone);
  EXPECT_EQ(m.right_at_least_once, 1);
  EXPECT_EQ(m.right_at_last_tick, 0);
  EXPECT_TRUE(m.stays_right_sec.empty());
  EXPECT_FALSE(m.stays_right.has_value());
  // Right again at the end after a break: the time is that of the last run (120 Hz default).
  const SegmentMetrics again = ComputeSegmentMetrics(
      {Segment(5, {{40, 5}, {30, 1}, {20, 5}, {10, 5}})}, ConfidenceKind::kNone);
  EXPECT_THAT(again.stays_right_sec, ElementsAre(20.0 / 120.0));
}

TEST(SegmentMetricsTest, QuartilesInterpolateBetweenOrderStatistics) {
  // Sorted 1, 2, 3, 4: ranks 0.75, 1.5, 2.25.
  const auto four = ComputeQuartiles({4.0, 1.0, 3.0, 2.0});
  ASSERT_TRUE(four.has_value());
  EXPECT_DOUBLE_EQ(four->q1, 1.75);
  EXPECT_DOUBLE_EQ(four->median, 2.5);
  EXPECT_DOUBLE_EQ(four->q3, 3.25);
  // Ties: 2, 2, 2, 7: q3 at rank 2.25 is 2 + 0.25 * (7 - 2).
  const auto ties = ComputeQuartiles({2.0, 7.0, 2.0, 2.0});
  EXPECT_DOUBLE_EQ(ties->q1, 2.0);
  EXPECT_DOUBLE_EQ(ties->median, 2.0);
  EXPECT_DOUBLE_EQ(ties->q3, 3.25);
  const auto one = ComputeQuartiles({5.0});
  EXPECT_DOUBLE_EQ(one->q1, 5.0);
  EXPECT_DOUBLE_EQ(one->q3, 5.0);
  EXPECT_FALSE(ComputeQuartiles({}).has_value());
}

TEST(SegmentMetricsTest, ThresholdCurveCountsAnsweredTicks) {
  // Five ticks (confidence, right?): 0.95 right, 0.55 wrong, 0.3 right | 0.5 right, 0.05 wrong.
  MetricSegment a{0, {Confident(3, 0, 0.95), Confident(2, 1, 0.55), Confident(1, 0, 0.3)}};
  MetricSegment b{1, {Confident(2, 1, 0.5), Confident(1, 2, 0.05)}};
  SegmentMetricsOptions options;
  options.thresholds = {0.0, 0.3, 0.5, 0.6, 0.96};
  const SegmentMetrics m = ComputeSegmentMetrics({a, b}, ConfidenceKind::kAnswer, options);
  ASSERT_EQ(m.threshold_curve.size(), 5u);
  const auto& c = m.threshold_curve;
  // t = 0: every tick, 3 of 5 right.
  EXPECT_EQ(c[0].answered, 5);
  EXPECT_DOUBLE_EQ(c[0].coverage, 1.0);
  EXPECT_DOUBLE_EQ(*c[0].accuracy, 0.6);
  // t = 0.3 (0.3 itself answers): 0.95, 0.55, 0.3, 0.5; 3 right.
  EXPECT_EQ(c[1].answered, 4);
  EXPECT_EQ(c[1].correct, 3);
  EXPECT_DOUBLE_EQ(c[1].coverage, 0.8);
  EXPECT_DOUBLE_EQ(*c[1].accuracy, 0.75);
  // t = 0.5: 0.95, 0.55, 0.5; 2 right.
  EXPECT_EQ(c[2].answered, 3);
  EXPECT_DOUBLE_EQ(*c[2].accuracy, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(c[2].coverage, 0.6);
  // t = 0.6: only 0.95, right.
  EXPECT_EQ(c[3].answered, 1);
  EXPECT_DOUBLE_EQ(*c[3].accuracy, 1.0);
  // t = 0.96: every confidence below it: nothing answered, no accuracy.
  EXPECT_EQ(c[4].answered, 0);
  EXPECT_DOUBLE_EQ(c[4].coverage, 0.0);
  EXPECT_FALSE(c[4].accuracy.has_value());
  EXPECT_DOUBLE_EQ(c[4].threshold, 0.96);
  // A confidence without per-class probabilities has no calibration.
  EXPECT_FALSE(m.calibration.has_value());
  EXPECT_EQ(m.right_at_last_tick, 1);
}

TEST(SegmentMetricsTest, BrierAndCalibrationErrorOnHandBuiltTicks) {
  // Three classes; the probabilities need not sum to 1.
  //   truth 0: (0.7, 0.2, 0.1) answer 0, conf 0.7 right:  Brier 0.09 + 0.04 + 0.01   = 0.14
  //            (0.3, 0.6, 0.0) answer 1, conf 0.6 wrong:  Brier 0.49 + 0.36 + 0      = 0.85
  //   truth 2: (0.1, 0.1, 0.75) answer 2, conf 0.75 right: 0.01 + 0.01 + 0.0625      = 0.0825
  //            (0.05, 0.05, 0.05) answer 0 (a tie, the predictor's pick), conf 0.05
  //            wrong:                                      0.0025 + 0.0025 + 0.9025   = 0.9075
  // Brier = (0.14 + 0.85 + 0.0825 + 0.9075) / 4 = 0.495.
  // Bins of width 0.1: bin 0 {0.05 wrong}, bin 6 {0.6 wrong}, bin 7 {0.7 right, 0.75 right}.
  // ECE = (1 |0 - 0.05| + 1 |0 - 0.6| + 2 |1 - 0.725|) / 4 = (0.05 + 0.6 + 0.55) / 4 = 0.3.
  const MetricSegment a{
      0, {WithProbabilities(2, 0, {0.7, 0.2, 0.1}), WithProbabilities(1, 1, {0.3, 0.6, 0.0})}};
  const MetricSegment b{
      2, {WithProbabilities(2, 2, {0.1, 0.1, 0.75}), WithProbabilities(1, 0, {0.05, 0.05, 0.05})}};
  const SegmentMetrics m = ComputeSegmentMetrics({a, b}, ConfidenceKind::kPerClass);
  ASSERT_TRUE(m.calibration.has_value());
  const Calibration& c = *m.calibration;
  EXPECT_EQ(c.ticks, 4);
  EXPECT_NEAR(c.brier, 0.495, 1e-12);
  EXPECT_NEAR(c.ece, 0.3, 1e-12);
  ASSERT_EQ(c.bins.size(), 10u);
  EXPECT_DOUBLE_EQ(c.bins[7].lower, 0.7);
  EXPECT_DOUBLE_EQ(c.bins[7].upper, 0.8);
  EXPECT_EQ(c.bins[7].ticks, 2);
  EXPECT_NEAR(*c.bins[7].mean_confidence, 0.725, 1e-12);
  EXPECT_DOUBLE_EQ(*c.bins[7].accuracy, 1.0);
  EXPECT_EQ(c.bins[0].ticks, 1);
  EXPECT_DOUBLE_EQ(*c.bins[6].accuracy, 0.0);
  EXPECT_EQ(c.bins[5].ticks, 0);
  EXPECT_FALSE(c.bins[5].mean_confidence.has_value());
  EXPECT_FALSE(c.bins[5].accuracy.has_value());
  // The confidence of the act-or-hold curve is the probability of the answer.
  ASSERT_EQ(m.threshold_curve.size(), 10u);
  EXPECT_EQ(m.threshold_curve[0].answered, 4);
  EXPECT_EQ(m.threshold_curve[6].answered, 3);  // 0.7, 0.6, 0.75
  EXPECT_EQ(m.threshold_curve[7].answered, 2);
  EXPECT_DOUBLE_EQ(*m.threshold_curve[7].accuracy, 1.0);
  EXPECT_EQ(m.threshold_curve[8].answered, 0);
  // Both segments end wrong.
  EXPECT_EQ(m.right_at_last_tick, 0);
  EXPECT_EQ(m.right_at_least_once, 2);
}

TEST(SegmentMetricsTest, BinEdgesBelongToTheUpperBinAndOneToTheLast) {
  // Confidence 0.2 is in bin 2 = [0.2, 0.3); 1.0 in the last bin; 0 in the first.
  const MetricSegment s{1,
                        {WithProbabilities(3, 1, {0.0, 0.2}), WithProbabilities(2, 1, {0.0, 1.0}),
                         WithProbabilities(1, 0, {0.0, 1.0})}};
  const SegmentMetrics m = ComputeSegmentMetrics({s}, ConfidenceKind::kPerClass);
  const auto& bins = m.calibration->bins;
  EXPECT_EQ(bins[2].ticks, 1);
  EXPECT_EQ(bins[9].ticks, 1);
  EXPECT_EQ(bins[0].ticks, 1);  // answer 0 with probability 0.0
  // Probabilities (0, 1) for truth 1 score 0 whatever the answer: Brier = (0.64 + 0 + 0) / 3;
  // ECE = (|1 - 0.2| + |1 - 1| + |0 - 0|) / 3.
  EXPECT_NEAR(m.calibration->brier, 0.64 / 3.0, 1e-12);
  EXPECT_NEAR(m.calibration->ece, 0.8 / 3.0, 1e-12);
}

TEST(SegmentMetricsTest, NoSegmentsGiveZeroCountsAndNoValues) {
  const SegmentMetrics m = ComputeSegmentMetrics({}, ConfidenceKind::kPerClass);
  EXPECT_EQ(m.segments, 0);
  EXPECT_EQ(m.ticks, 0);
  EXPECT_FALSE(m.stays_right.has_value());
  ASSERT_EQ(m.threshold_curve.size(), 10u);
  EXPECT_EQ(m.threshold_curve[0].answered, 0);
  EXPECT_DOUBLE_EQ(m.threshold_curve[0].coverage, 0.0);
  EXPECT_FALSE(m.threshold_curve[0].accuracy.has_value());
  ASSERT_TRUE(m.calibration.has_value());
  EXPECT_EQ(m.calibration->ticks, 0);
  EXPECT_EQ(m.calibration->ece, 0.0);
}

TEST(SegmentMetricsTest, MergingPartsInOrderEqualsOneRun) {
  std::vector<MetricSegment> all;
  for (int s = 0; s < 6; ++s) {
    MetricSegment seg{s % 3, {}};
    for (int f = 5; f >= 1; --f) {
      const double p = 0.1 * ((s + f) % 10) + 0.013 * s;
      seg.ticks.push_back(WithProbabilities(f, (s + f) % 3, {p, 0.5 * p, 1.0 - p}));
    }
    all.push_back(seg);
  }
  SegmentMetricsAccumulator first(ConfidenceKind::kPerClass), second(ConfidenceKind::kPerClass);
  for (int s = 0; s < 6; ++s) {
    SegmentMetricsAccumulator& part = s < 2 ? first : second;
    part.BeginSegment(all[s].truth);
    for (const MetricTick& t : all[s].ticks) part.AddTick(t);
    part.EndSegment();
  }
  first.Merge(second);
  const SegmentMetrics merged = first.Metrics();
  const SegmentMetrics whole = ComputeSegmentMetrics(all, ConfidenceKind::kPerClass);
  EXPECT_EQ(merged.segments, 6);
  EXPECT_EQ(merged.right_at_last_tick, whole.right_at_last_tick);
  EXPECT_EQ(merged.stays_right_sec, whole.stays_right_sec);
  EXPECT_EQ(merged.threshold_curve[3].answered, whole.threshold_curve[3].answered);
  // The same sums in the same order: the same bits.
  EXPECT_EQ(merged.calibration->brier, whole.calibration->brier);
  EXPECT_EQ(merged.calibration->ece, whole.calibration->ece);
  SegmentMetricsAccumulator none(ConfidenceKind::kNone);
  EXPECT_THAT([&] { first.Merge(none); }, ThrowsMessage<std::invalid_argument>(
                                              HasSubstr("confidence 'none' into 'per_class'")));
}

TEST(SegmentMetricsTest, BadTicksAndOptionsAreClearErrors) {
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({MetricSegment{0, {}}}, ConfidenceKind::kNone);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("segment 0 has no tick")));
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({Segment(0, {{2, 0}}), Segment(0, {{1, 0}, {1, 0}})},
                              ConfidenceKind::kNone);
      },
      ThrowsMessage<std::invalid_argument>(
          HasSubstr("(segment 1, tick 1): frames_before_grasp = 1 after 1")));
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({Segment(0, {{0, 0}})}, ConfidenceKind::kNone);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("frames_before_grasp = 0")));
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({MetricSegment{0, {Confident(1, 0, 1.5)}}}, ConfidenceKind::kAnswer);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("confidence = 1.5")));
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({MetricSegment{2, {WithProbabilities(1, 0, {0.5, 0.5})}}},
                              ConfidenceKind::kPerClass);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("2 probabilities for answer 0 and truth 2")));
  EXPECT_THAT(
      [] {
        ComputeSegmentMetrics({MetricSegment{0, {WithProbabilities(1, 0, {NAN, 0.5})}}},
                              ConfidenceKind::kPerClass);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("probabilities(0) = nan")));
  SegmentMetricsOptions options;
  options.thresholds = {0.0, 0.5, 0.5};
  EXPECT_THAT([&] { SegmentMetricsAccumulator a(ConfidenceKind::kAnswer, options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("thresholds[2] = 0.5")));
  options = {};
  options.calibration_bins = 0;
  EXPECT_THAT([&] { SegmentMetricsAccumulator a(ConfidenceKind::kPerClass, options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("calibration_bins = 0")));
  SegmentMetricsAccumulator open(ConfidenceKind::kNone);
  open.BeginSegment(0);
  EXPECT_THROW(open.Metrics(), std::logic_error);
  EXPECT_THROW(open.BeginSegment(1), std::logic_error);
}

}  // namespace
}  // namespace intentsim::predictor
