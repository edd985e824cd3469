#include "intentsim/render/evaluation_plots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "intentsim/predictor/features.h"

namespace intentsim::render {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A curve whose accuracy is `correct` at every one of `horizon` offsets (one segment each).
predictor::PredictorCurves Curves(const std::string& name, double object_rate, int horizon = 12) {
  predictor::PredictorCurves c{
      name, predictor::AccuracyCurve(horizon), predictor::AccuracyCurve(horizon), {}, {}};
  for (int i = 0; i < horizon; ++i) {
    c.objects.Add(i, i < object_rate * horizon);
    c.macro.Add(i, true);
  }
  return c;
}

predictor::EvaluationResult Result() {
  predictor::EvaluationResult r;
  for (const auto& name : predictor::FeatureNames()) r.predictors.push_back(Curves(name, 0.1));
  for (auto& p : r.predictors) {
    if (p.name == "gaze") p = Curves("gaze", 0.75);
    if (p.name == "cum_gaze") p = Curves("cum_gaze", 0.5);
    if (p.name == "rhand_euc") p = Curves("rhand_euc", 0.25);
    if (p.name == "head_ori") p = Curves("head_ori", 0.2);
  }
  r.predictors.push_back(Curves("lstm-buff", 0.8));
  r.predictors.push_back(Curves("lstm-nogaze", 0.4));
  r.segments_per_offset = Eigen::VectorXi::Ones(12);
  r.correlation = Eigen::MatrixXd::Identity(predictor::kNumFeatures, predictor::kNumFeatures);
  return r;
}

std::vector<std::string> Names(const AccuracyFigure& f) {
  std::vector<std::string> n;
  for (const auto& c : f.curves) n.push_back(c.name);
  return n;
}

TEST(EvaluationPlotsTest, FiguresFollowThePaper) {
  const PaperPlots plots = EvaluationPlots(Result(), "participants 6,7");
  ASSERT_EQ(plots.accuracy.size(), 4u);
  EXPECT_EQ(plots.accuracy[0].first, "baselines");
  EXPECT_EQ(plots.accuracy[0].second.curves.size(), static_cast<size_t>(predictor::kNumFeatures));
  EXPECT_EQ(plots.accuracy[1].first, "objects");
  // The three best baselines by object AUC, then the models.
  EXPECT_THAT(Names(plots.accuracy[1].second),
              ElementsAre("gaze", "cum_gaze", "rhand_euc", "lstm-buff", "lstm-nogaze"));
  EXPECT_EQ(plots.accuracy[2].first, "macro");
  EXPECT_THAT(Names(plots.accuracy[2].second), ElementsAre("gaze", "lstm-buff", "lstm-nogaze"));
  EXPECT_EQ(plots.accuracy[3].first, "nogaze");
  EXPECT_THAT(Names(plots.accuracy[3].second), ElementsAre("rhand_euc", "head_ori", "lstm-nogaze"));
  EXPECT_DOUBLE_EQ(plots.accuracy[1].second.curves[0].auc, 9.0);
  EXPECT_DOUBLE_EQ(plots.accuracy[1].second.start_sec, -0.1);  // 12 frames at 120 Hz
  ASSERT_EQ(plots.correlation.size(), 1u);
  EXPECT_EQ(plots.correlation[0].second.names.size(), static_cast<size_t>(predictor::kNumFeatures));
  for (const auto& [stem, fig] : plots.accuracy) EXPECT_NO_THROW(fig.Validate()) << stem;
}

// Only predictors with probabilities (calibration of their object metrics) get a reliability
// curve; without any there is no reliability figure.
TEST(EvaluationPlotsTest, ReliabilityDiagramOfTheModelsWithProbabilities) {
  predictor::EvaluationResult r = Result();
  EXPECT_TRUE(EvaluationPlots(r, "test").reliability.empty());
  predictor::SegmentMetrics m;
  m.kind = predictor::ConfidenceKind::kPerClass;
  m.calibration.emplace();
  m.calibration->ece = 0.125;
  for (int b = 0; b < 4; ++b) {
    predictor::ReliabilityBin bin;
    bin.lower = b / 4.0;
    bin.upper = (b + 1) / 4.0;
    bin.ticks = b == 0 ? 0 : 10;
    if (b > 0) {
      bin.mean_confidence = bin.lower + 0.1;
      bin.accuracy = 0.5;
    }
    m.calibration->bins.push_back(bin);
  }
  r.predictors[r.predictors.size() - 2].objects_metrics = m;  // lstm-buff
  const PaperPlots plots = EvaluationPlots(r, "participants 6,7");
  ASSERT_EQ(plots.reliability.size(), 1u);
  EXPECT_EQ(plots.reliability[0].first, "reliability");
  const ReliabilityFigure& fig = plots.reliability[0].second;
  EXPECT_THAT(fig.bin_edges, ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0));
  ASSERT_EQ(fig.curves.size(), 1u);
  EXPECT_EQ(fig.curves[0].name, "lstm-buff");
  EXPECT_DOUBLE_EQ(fig.curves[0].ece, 0.125);
  EXPECT_THAT(fig.curves[0].ticks, ElementsAre(0, 10, 10, 10));
  EXPECT_DOUBLE_EQ(fig.curves[0].mean_confidence[2], 0.6);
  EXPECT_NO_THROW(fig.Validate());
}

TEST(EvaluationPlotsTest, NoNogazeFigureWithoutSuchAModel) {
  predictor::EvaluationResult r = Result();
  r.predictors.pop_back();
  const PaperPlots plots = EvaluationPlots(r, "test");
  ASSERT_EQ(plots.accuracy.size(), 3u);
  EXPECT_EQ(plots.accuracy.back().first, "macro");
}

TEST(EvaluationPlotsTest, SegmentPlotTakesTheModelInputAndScores) {
  predictor::LstmModel model;
  model.feature_names = {"gaze", "cum_gaze"};
  predictor::SegmentPrediction p;
  p.pick.start = 0;
  p.pick.grasp = 240;
  p.pick.goal = 1;
  for (int k = 0; k < 3; ++k) {
    predictor::PredictionTick t;
    t.frame = 10 * k;
    t.scores = Eigen::Vector2d(0.1 * k, 0.2 * k);
    t.inputs = Eigen::MatrixXd::Constant(2, 2, k);
    t.inputs(1, 1) = 7.0 + k;  // cum_gaze of goal 1
    p.ticks.push_back(t);
  }
  const predictor::GoalSet goals{{"cup_red", "jug"}, {"table"}};
  const SegmentFigure f = SegmentPlot(p, goals, model, "cum_gaze", "t");
  EXPECT_THAT(f.times_sec, ElementsAre(-2.0, -230.0 / 120, -220.0 / 120));
  ASSERT_EQ(f.goals.size(), 2u);
  EXPECT_FALSE(f.goals[0].grasped);
  EXPECT_TRUE(f.goals[1].grasped);
  EXPECT_THAT(f.goals[1].feature, ElementsAre(7.0, 8.0, 9.0));
  EXPECT_THAT(f.goals[1].score, ElementsAre(0.0, 0.2, 0.4));
  EXPECT_THAT([&] { SegmentPlot(p, goals, model, "head_ori", "t"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the model has no input 'head_ori'")));
}

}  // namespace
}  // namespace intentsim::render
