#include "intentsim/predictor/features.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "toy_source.h"

namespace intentsim::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::ToySource;

// Two goals; every joint at the origin facing +X (so -Y of the body frame is +X).
Frame TwoGoalFrame() {
  GoalSet goals;
  goals.names = {"a", "b"};
  goals.locations = {"table"};
  Frame f = MakeFrame(goals);
  for (auto& X : f.X_WJ) X = ToySource::Pose(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  f.p_WG.row(0) << 3.0, 4.0, 0.0;   // 5 m away, 4 m off the +X ray
  f.p_WG.row(1) << -2.0, 0.0, 0.0;  // behind every ray
  f.gaze.origin_W = Eigen::Vector3d(0.0, 0.0, 0.0);
  f.gaze.direction_W = Eigen::Vector3d(0.6, 0.8, 0.0);  // points exactly at goal a
  f.gaze.valid = true;
  return f;
}

TEST(FeatureNamesTest, LayoutAndLookup) {
  EXPECT_EQ(FeatureNames()[EuclideanFeature(TrackedJoint::kRightHand)], "rhand_euc");
  EXPECT_EQ(FeatureNames()[OrientationFeature(TrackedJoint::kHead)], "head_ori");
  EXPECT_EQ(FeatureNames()[kGazeFeature], "gaze");
  EXPECT_EQ(FeatureNames()[kCumulativeGazeFeature], "cum_gaze");
  EXPECT_EQ(FeatureIndex("torso_ori"), OrientationFeature(TrackedJoint::kTorso));
  EXPECT_THAT([] { FeatureIndex("knee_euc"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("unknown feature 'knee_euc'")));
  EXPECT_THAT(
      [] {
        FeatureIndices({"gaze", "gaze"});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("listed twice")));
  EXPECT_EQ(FeatureIndices(SelectedFeatureNames()).size(), 5u);
}

TEST(PointToRayDistanceTest, HalfLineAndLineDifferOnlyBehindTheOrigin) {
  const Eigen::Vector3d o(1.0, 1.0, 1.0);
  const Eigen::Vector3d d(0.0, 0.0, 1.0);
  for (const auto& distance : {PointToRayDistance, PointToLineDistance}) {
    EXPECT_DOUBLE_EQ(distance({1.0, 1.0, 5.0}, o, d), 0.0);
    EXPECT_DOUBLE_EQ(distance({4.0, 5.0, 3.0}, o, d), 5.0);
  }
  // Behind the origin: the half-line's distance is to the origin, the line's to the line.
  EXPECT_DOUBLE_EQ(PointToRayDistance({1.0, 4.0, -3.0}, o, d), 5.0);
  EXPECT_DOUBLE_EQ(PointToLineDistance({1.0, 4.0, -3.0}, o, d), 3.0);
  EXPECT_DOUBLE_EQ(PointToLineDistance({1.0, 1.0, -7.0}, o, d), 0.0);
}

TEST(RayDistanceTest, NamesRoundTripAndUnknownNamesAreListed) {
  for (const RayDistance rule : {RayDistance::kLine, RayDistance::kHalfLine}) {
    EXPECT_EQ(ParseRayDistance(RayDistanceName(rule)), rule);
  }
  EXPECT_EQ(RayDistanceName(FeatureOptions{}.ray_distance), "line");
  EXPECT_THAT([] { ParseRayDistance("ray"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("known: line, half-line")));
}

TEST(FeatureExtractorTest, KnownAnswersOnHandBuiltFrame) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  ASSERT_TRUE(ex.Update(f));
  const FeatureMatrix& x = ex.features();
  for (int j = 0; j < kNumTrackedJoints; ++j) {
    EXPECT_NEAR(x(0, j), 5.0, 1e-12);
    EXPECT_NEAR(x(1, j), 2.0, 1e-12);
    EXPECT_NEAR(x(0, kNumTrackedJoints + j), 4.0, 1e-12);  // |(3,4) - 3 * (1,0)|
    EXPECT_NEAR(x(1, kNumTrackedJoints + j), 0.0, 1e-12);  // behind, on the ray's line
  }
  EXPECT_NEAR(x(0, kGazeFeature), 0.0, 1e-12);
  EXPECT_NEAR(x(1, kGazeFeature), 1.6, 1e-12);  // behind: |(-2, 0) + 1.2 * (0.6, 0.8)|
  EXPECT_EQ(x(0, kCumulativeGazeFeature), 1.0);
  EXPECT_EQ(x(1, kCumulativeGazeFeature), 0.0);
}

TEST(FeatureExtractorTest, HalfLineKeepsAGoalBehindAtItsDistanceToTheOrigin) {
  FeatureOptions options;
  options.ray_distance = RayDistance::kHalfLine;
  FeatureExtractor ex(options);
  ex.Reset(2);
  ASSERT_TRUE(ex.Update(TwoGoalFrame()));
  for (int j = 0; j < kNumTrackedJoints; ++j) {
    EXPECT_NEAR(ex.features()(0, kNumTrackedJoints + j), 4.0, 1e-12);
    EXPECT_NEAR(ex.features()(1, kNumTrackedJoints + j), 2.0, 1e-12);  // behind: to the origin
  }
  EXPECT_NEAR(ex.features()(1, kGazeFeature), 2.0, 1e-12);
}

TEST(FeatureExtractorTest, OrientationUsesMinusYOfEachJoint) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  // Right hand at (1, 0, 0) facing +Y: goal a (3, 4, 0) is 2 m off that ray.
  f.X_WJ[static_cast<int>(TrackedJoint::kRightHand)] =
      ToySource::Pose(Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::UnitY());
  ASSERT_TRUE(ex.Update(f));
  EXPECT_NEAR(ex.features()(0, OrientationFeature(TrackedJoint::kRightHand)), 2.0, 1e-12);
  EXPECT_NEAR(ex.features()(0, EuclideanFeature(TrackedJoint::kRightHand)), std::sqrt(20.0), 1e-12);
  EXPECT_NEAR(ex.features()(0, OrientationFeature(TrackedJoint::kHead)), 4.0, 1e-12);
}

TEST(FeatureExtractorTest, CumulativeGazeCountsFramesUnderThresholdSinceReset) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  for (int k = 0; k < 3; ++k) ex.Update(f);
  // 0.09 m off goal a: still counted; then 0.11 m off: not counted.
  f.gaze.direction_W = (Eigen::Vector3d(3.0, 4.0, 0.09)).normalized();
  ex.Update(f);
  f.gaze.direction_W =
      (Eigen::Vector3d(3.0, 4.0, 0.0) + Eigen::Vector3d(0.0, 0.0, 0.111)).normalized();
  ex.Update(f);
  EXPECT_EQ(ex.features()(0, kCumulativeGazeFeature), 4.0);
  ex.Reset(2);
  EXPECT_EQ(ex.features()(0, kCumulativeGazeFeature), 0.0);
}

TEST(FeatureExtractorTest, InvalidGazeHoldsLastDistanceAndIsCounted) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  f.gaze.valid = false;
  ex.Update(f);
  EXPECT_EQ(ex.features()(0, kGazeFeature), FeatureOptions{}.missing_gaze_distance_m);
  EXPECT_EQ(ex.features()(0, kCumulativeGazeFeature), 0.0);
  f.gaze.valid = true;
  ex.Update(f);
  f.gaze.valid = false;
  f.gaze.direction_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  ex.Update(f);
  EXPECT_NEAR(ex.features()(0, kGazeFeature), 0.0, 1e-12);
  EXPECT_EQ(ex.features()(0, kCumulativeGazeFeature), 1.0);
  EXPECT_EQ(ex.invalid_gaze_frames(), 2);
}

TEST(FeatureExtractorTest, NonFiniteFrameIsSkippedAndCounted) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  ex.Update(f);
  const FeatureMatrix before = ex.features();
  f.X_WJ[2].translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ex.Update(f));
  EXPECT_EQ(ex.skipped_frames(), 1);
  EXPECT_TRUE(ex.features().isApprox(before));
  EXPECT_TRUE(ex.features().allFinite());
}

// A finite pose 1e300 m out makes every distance to it overflow to infinity: evaluate failed with
// "SingleCuePredictor 'head_euc': feature of goal 0 is not finite" on such a recording. Such a
// frame is skipped like a NaN one; a gaze origin that far out is an invalid gaze sample.
TEST(FeatureExtractorTest, FramesWhoseDistancesOverflowAreSkippedLikeNonFiniteOnes) {
  FeatureExtractor ex;
  ex.Reset(2);
  Frame f = TwoGoalFrame();
  ex.Update(f);
  const FeatureMatrix before = ex.features();
  Frame far = f;
  far.X_WJ[0].translation().x() = 1e300;
  EXPECT_FALSE(ex.Update(far));
  EXPECT_EQ(ex.skipped_frames(), 1);
  EXPECT_EQ(ex.features(), before);
  Frame far_goal = f;
  far_goal.p_WG(1, 2) = -1e300;
  EXPECT_FALSE(ex.Update(far_goal));
  EXPECT_EQ(ex.skipped_frames(), 2);
  EXPECT_EQ(ex.features(), before);
  Frame far_eye = f;
  far_eye.gaze.origin_W.y() = 1e300;
  EXPECT_TRUE(ex.Update(far_eye));
  EXPECT_EQ(ex.invalid_gaze_frames(), 1);
  EXPECT_EQ(ex.features()(0, kGazeFeature), before(0, kGazeFeature));
  EXPECT_EQ(ex.features()(0, kCumulativeGazeFeature), before(0, kCumulativeGazeFeature));
  EXPECT_TRUE(ex.features().allFinite());
}

TEST(FeatureExtractorTest, WrongGoalCountThrows) {
  FeatureExtractor ex;
  ex.Reset(3);
  EXPECT_THAT([&] { ex.Update(TwoGoalFrame()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("has 2 goals, expected 3")));
  EXPECT_THROW(ex.Reset(0), std::invalid_argument);
  FeatureOptions bad;
  bad.cumulative_gaze_threshold_m = -1.0;
  EXPECT_THAT([&] { bad.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cumulative_gaze_threshold_m")));
}

TEST(FeatureMeanAccumulatorTest, MeanOfRowsAndZeroMeanBecomesOne) {
  FeatureMeanAccumulator acc;
  EXPECT_THROW(acc.Mean(), std::invalid_argument);
  FeatureMatrix m = FeatureMatrix::Zero(2, kNumFeatures);
  m.col(0) << 1.0, 3.0;
  acc.Add(m);
  const Eigen::VectorXd mean = acc.Mean();
  EXPECT_DOUBLE_EQ(mean(0), 2.0);
  EXPECT_DOUBLE_EQ(mean(kCumulativeGazeFeature), 1.0);  // all zero -> identity scaling
}

TEST(FeatureCorrelationAccumulatorTest, PearsonOfLinearAndConstantColumns) {
  FeatureCorrelationAccumulator acc;
  FeatureMatrix m = FeatureMatrix::Zero(4, kNumFeatures);
  m.col(0) << 1, 2, 3, 4;
  m.col(1) << 2, 4, 6, 8;    // +1 with column 0
  m.col(2) << 4, 3, 2, 1;    // -1 with column 0
  m.col(3) << 1, -1, -1, 1;  // uncorrelated with column 0
  acc.Add(m);
  const Eigen::MatrixXd c = acc.Correlation();
  EXPECT_NEAR(c(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(c(0, 2), -1.0, 1e-12);
  EXPECT_NEAR(c(0, 3), 0.0, 1e-12);
  EXPECT_EQ(c(0, 5), 0.0);  // constant column
  EXPECT_EQ(c(5, 5), 1.0);
}

}  // namespace
}  // namespace intentsim::predictor
