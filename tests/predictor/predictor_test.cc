#include "intentsim/predictor/predictor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

#include "toy_source.h"

namespace intentsim::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::ToySource;

// Three goals on a line; the right hand walks from goal 0 past goal 1 to goal 2 while the gaze
// rests on goal 2 for the first two frames and then on goal 1.
struct Episode {
  GoalSet goals;
  std::vector<Frame> frames;
};

Episode HandBuiltEpisode() {
  Episode e;
  e.goals.names = {"g0", "g1", "g2"};
  e.goals.locations = {"table"};
  const double hand_x[4] = {0.1, 0.9, 1.2, 1.9};
  const int gazed[4] = {2, 2, 1, 1};
  for (int t = 0; t < 4; ++t) {
    Frame f = MakeFrame(e.goals);
    f.index = t;
    for (int g = 0; g < 3; ++g) f.p_WG.row(g) << g, 0.0, 0.0;
    for (auto& X : f.X_WJ) X = ToySource::Pose({0.0, -5.0, 0.0}, Eigen::Vector3d::UnitX());
    f.X_WJ[static_cast<int>(TrackedJoint::kRightHand)] =
        ToySource::Pose({hand_x[t], 0.0, 0.0}, Eigen::Vector3d::UnitY());
    f.gaze.origin_W = Eigen::Vector3d(gazed[t], -5.0, 0.0);
    f.gaze.direction_W = Eigen::Vector3d::UnitY();
    f.gaze.valid = true;
    e.frames.push_back(f);
  }
  return e;
}

TEST(SingleCuePredictorTest, HandBaselineFollowsTheNearestGoal) {
  const Episode e = HandBuiltEpisode();
  SingleCuePredictor hand(EuclideanFeature(TrackedJoint::kRightHand));
  EXPECT_EQ(hand.name(), "rhand_euc");
  hand.Reset(e.goals);
  const int expected[4] = {0, 1, 1, 2};
  for (int t = 0; t < 4; ++t) {
    hand.Update(e.frames[t]);
    EXPECT_EQ(hand.PredictedGoal(), expected[t]) << "frame " << t;
  }
  EXPECT_NEAR(hand.scores()(2), -0.1, 1e-12);
}

TEST(SingleCuePredictorTest, GazeAndCumulativeGazeBaselines) {
  const Episode e = HandBuiltEpisode();
  SingleCuePredictor gaze(kGazeFeature);
  SingleCuePredictor cumulative(kCumulativeGazeFeature);
  gaze.Reset(e.goals);
  cumulative.Reset(e.goals);
  const int gaze_expected[4] = {2, 2, 1, 1};
  // Cumulative counts: after frame 2 goals 1 and 2 tie at 1 and 2 -> 2; after frame 3 tie 2:2 -> 1
  // (ties go to the lowest index).
  const int cumulative_expected[4] = {2, 2, 2, 1};
  for (int t = 0; t < 4; ++t) {
    gaze.Update(e.frames[t]);
    cumulative.Update(e.frames[t]);
    EXPECT_EQ(gaze.PredictedGoal(), gaze_expected[t]) << "frame " << t;
    EXPECT_EQ(cumulative.PredictedGoal(), cumulative_expected[t]) << "frame " << t;
  }
  EXPECT_EQ(cumulative.scores()(1), 2.0);
}

TEST(SingleCuePredictorTest, RejectsBadInput) {
  EXPECT_THROW(SingleCuePredictor{kNumFeatures}, std::invalid_argument);
  SingleCuePredictor p(kGazeFeature);
  p.ResetGoals(2);
  FeatureMatrix raw = FeatureMatrix::Zero(3, kNumFeatures);
  EXPECT_THAT([&] { p.Observe(raw); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("3 goals, expected 2")));
  raw = FeatureMatrix::Zero(2, kNumFeatures);
  raw(1, kGazeFeature) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { p.Observe(raw); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("not finite")));
}

TEST(ArgMaxTest, TiesGoToLowestIndex) {
  Eigen::VectorXd v(4);
  v << 1.0, 3.0, 3.0, 2.0;
  EXPECT_EQ(ArgMax(v), 1);
  EXPECT_THROW(ArgMax(Eigen::VectorXd()), std::invalid_argument);
}

}  // namespace
}  // namespace intentsim::predictor
