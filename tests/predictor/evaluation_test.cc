#include "intentsim/predictor/evaluation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "intentsim/predictor/training.h"
#include "toy_source.h"

namespace intentsim::predictor {
namespace {

using testing::CountingToySet;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::ToySource;

// A model of `variant` on the selected features with untrained weights (20 hidden units, seed
// 1), unit feature means and a window of `window_samples` (0: whole history).
std::shared_ptr<LstmModel> UntrainedModel(Variant variant, int window_samples) {
  auto model = std::make_shared<LstmModel>();
  model->variant = variant;
  model->feature_names = SelectedFeatureNames();
  model->feature_mean = Eigen::VectorXd::Ones(5);
  model->weights = InitLstmWeights(5, 20, 1);
  model->window_samples = window_samples;
  return model;
}

TEST(AccuracyCurveTest, AucOfAToyCurve) {
  // Horizon 4; three segments cover index 3 and 2, one (short) segment misses indices 0 and 1.
  AccuracyCurve curve(4);
  const bool correct[3][4] = {
      {false, true, true, true}, {false, false, true, true}, {false, false, false, true}};
  for (int s = 0; s < 3; ++s) {
    for (int i = (s == 2 ? 2 : 0); i < 4; ++i) curve.Add(i, correct[s][i]);
  }
  EXPECT_THAT(std::vector<int>(curve.counts().begin(), curve.counts().end()),
              ElementsAre(2, 2, 3, 3));
  const Eigen::VectorXd acc = curve.Accuracy();
  EXPECT_DOUBLE_EQ(acc(0), 0.0);
  EXPECT_DOUBLE_EQ(acc(1), 0.5);
  EXPECT_DOUBLE_EQ(acc(2), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(acc(3), 1.0);
  EXPECT_DOUBLE_EQ(curve.Auc(), 0.5 + 2.0 / 3.0 + 1.0);
  EXPECT_THROW(curve.Add(4, true), std::out_of_range);
  // A random guesser over 10 goals on 360 frames scores 36.
  EXPECT_NEAR(AreaUnderCurve(Eigen::VectorXd::Constant(360, 0.1)), 36.0, 1e-9);
}

TEST(FindPicksTest, LabelsAndLocationsFromTheSegmentation) {
  ToySource::Options o;
  o.picks = 3;
  ToySource source(o);
  const auto picks = FindPicks(source);
  ASSERT_EQ(picks.size(), 3u);
  for (size_t k = 0; k < picks.size(); ++k) {
    const Segment& approach = source.segments()[2 * k];
    const Segment& carry = source.segments()[2 * k + 1];
    EXPECT_EQ(picks[k].start, approach.start);
    EXPECT_EQ(picks[k].grasp, carry.start);
    EXPECT_EQ(source.goals().names[picks[k].goal], carry.label);
    EXPECT_EQ(picks[k].location, picks[k].goal % 3);  // ToySource: location = goal mod 3
  }
}

TEST(EvaluateTest, BaselinesOnToyDataCountSegmentsPerOffset) {
  ToySource::Options o;
  o.participant = 6;
  o.picks = 8;
  o.min_approach_frames = 200;  // some shorter than the 360-frame horizon
  ToySource source(o);
  const EvaluationResult r = Evaluate({&source}, {});
  EXPECT_EQ(r.segments, 8);
  EXPECT_EQ(r.predictors.size(), static_cast<size_t>(kNumFeatures));
  int covering_all = 0;
  for (const auto& p : FindPicks(source)) covering_all += p.frames() >= 360 ? 1 : 0;
  EXPECT_EQ(r.segments_per_offset(0), covering_all);
  EXPECT_EQ(r.segments_per_offset(359), 8);
  const PredictorCurves* gaze = r.Find("gaze");
  ASSERT_NE(gaze, nullptr);
  EXPECT_EQ(gaze->objects.counts(), r.segments_per_offset);
  // The toy human looks at the goal more and more: gaze beats chance, macro beats objects.
  EXPECT_GT(gaze->objects.Auc(), 100.0);
  EXPECT_GE(gaze->macro.Auc(), gaze->objects.Auc());
  // The right hand reaches the goal at the end: its baseline is right on the last frame.
  EXPECT_EQ(r.Find("rhand_euc")->objects.Accuracy()(359), 1.0);
  EXPECT_EQ(r.correlation.rows(), kNumFeatures);
  EXPECT_NEAR(r.correlation(0, 0), 1.0, 1e-12);
  EXPECT_THAT(FormatAucTable(r), HasSubstr("cum_gaze"));
}

// The segment metrics count the frames of the accuracy curve: every frame of the horizon is a
// tick, the last tick is index horizon - 1, threshold 0 answers every tick. Baselines have no
// probabilities, so no threshold curve or calibration; a model has both for objects and the
// threshold curve for macro locations.
TEST(EvaluateTest, SegmentMetricsAgreeWithTheCurves) {
  ToySource::Options o;
  o.participant = 6;
  o.picks = 8;
  o.min_approach_frames = 200;
  ToySource source(o);
  const EvaluationResult r = Evaluate({&source}, {{"m", UntrainedModel(Variant::kLstmBuff, 20)}});
  for (const PredictorCurves& p : r.predictors) {
    SCOPED_TRACE(p.name);
    const bool is_model = p.name == "m";
    for (const auto& [curve, metrics] :
         {std::pair{&p.objects, &p.objects_metrics}, std::pair{&p.macro, &p.macro_metrics}}) {
      EXPECT_EQ(metrics->segments, 8);
      EXPECT_EQ(metrics->ticks, curve->counts().sum());
      EXPECT_EQ(metrics->right_at_last_tick, curve->correct()(359));
      EXPECT_EQ(static_cast<int>(metrics->stays_right_sec.size()), metrics->right_at_last_tick);
      EXPECT_GE(metrics->right_at_least_once, metrics->right_at_last_tick);
      for (double t : metrics->stays_right_sec) {
        EXPECT_GT(t, 0.0);
        EXPECT_LE(t, 3.0);  // within the horizon
      }
      EXPECT_EQ(metrics->threshold_curve.empty(), !is_model);
      if (is_model) {
        EXPECT_EQ(metrics->threshold_curve[0].answered, curve->counts().sum());
        EXPECT_EQ(metrics->threshold_curve[0].correct, curve->correct().sum());
      }
    }
    EXPECT_EQ(p.objects_metrics.kind, is_model ? ConfidenceKind::kPerClass : ConfidenceKind::kNone);
    EXPECT_EQ(p.macro_metrics.kind, is_model ? ConfidenceKind::kAnswer : ConfidenceKind::kNone);
    EXPECT_EQ(p.objects_metrics.calibration.has_value(), is_model);
    EXPECT_FALSE(p.macro_metrics.calibration.has_value());
  }
  // The right hand reaches the goal at the end: its baseline is right at every last tick.
  EXPECT_EQ(r.Find("rhand_euc")->objects_metrics.right_at_last_tick, 8);
  const Calibration& c = *r.Find("m")->objects_metrics.calibration;
  long long binned = 0;
  for (const ReliabilityBin& b : c.bins) binned += b.ticks;
  EXPECT_EQ(binned, c.ticks);
  EXPECT_GT(c.brier, 0.0);
  EXPECT_LE(c.brier, 10.0);  // ten goals
  EXPECT_GE(c.ece, 0.0);
  EXPECT_LE(c.ece, 1.0);
  // The table has the metrics' columns; baselines show "-" for Brier and ECE.
  const std::string table = FormatAucTable(r);
  EXPECT_THAT(table, HasSubstr("stays [s]"));
  EXPECT_THAT(table, HasSubstr("ECE"));
  EXPECT_THAT(table,
              ::testing::ContainsRegex("\ngaze +[0-9.]+ +[0-9.]+ +[0-9.-]+ +[0-9]+% +- +-\n"));
}

TEST(EvaluateTest, BadSplitsAreClearErrors) {
  EXPECT_THAT([] { Evaluate({}, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("test split is empty")));
  ToySource::Options o;
  o.has_gaze = false;
  ToySource no_gaze(o);
  EXPECT_THAT([&] { Evaluate({&no_gaze}, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("(1 without gaze)")));
  ToySource::Options p;
  p.participant = 2;
  ToySource two(p);
  EXPECT_THAT(
      [&] {
        SelectParticipants({&two}, {2, 3});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("participant 3 has no recording")));
  EXPECT_EQ(SelectParticipants({&two}, {2}).size(), 1u);
}

TEST(ParseParticipantsTest, ListsAndRanges) {
  EXPECT_THAT(ParseParticipants("1,2,4,5"), ElementsAre(1, 2, 4, 5));
  EXPECT_THAT(ParseParticipants("1-3,7"), ElementsAre(1, 2, 3, 7));
  EXPECT_THAT([] { ParseParticipants("1,x"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'x' is not a number")));
  EXPECT_THROW(ParseParticipants("5-2"), std::invalid_argument);
}

// The whole table of the paper on synthetic data: baselines, every variant, macro locations.
TEST(EvaluateTest, WholeTableOnSyntheticData) {
  std::vector<std::unique_ptr<ToySource>> owned;
  std::vector<const FrameSource*> train, test;
  for (int p : {1, 2, 4, 5, 6, 7}) {
    ToySource::Options o;
    o.participant = p;
    o.picks = 8;
    owned.push_back(std::make_unique<ToySource>(o));
    (p <= 5 ? train : test).push_back(owned.back().get());
  }
  std::vector<NamedModel> models;
  for (Variant v : AllVariants()) {
    TrainOptions options;
    options.variant = v;
    options.lstm.epochs = 2;
    options.lstm.adam.learning_rate = 0.01;
    TrainSummary summary;
    auto model = std::make_shared<LstmModel>(TrainModel(train, options, &summary));
    EXPECT_EQ(summary.segments, 32);
    EXPECT_EQ(model->variant, v);
    EXPECT_EQ(model->thresholds.has_value(), v == Variant::kEnhanced);
    models.push_back({VariantName(v), model});
  }
  const EvaluationResult r = Evaluate(test, models);
  ASSERT_EQ(r.predictors.size(), static_cast<size_t>(kNumFeatures) + AllVariants().size());
  for (Variant v : AllVariants()) {
    const PredictorCurves* c = r.Find(VariantName(v));
    ASSERT_NE(c, nullptr);
    EXPECT_GT(c->objects.Auc(), 36.0) << VariantName(v);  // better than chance
    EXPECT_GE(c->macro.Auc(), c->objects.Auc() - 1e-9) << VariantName(v);
  }
  const std::string table = FormatAucTable(r);
  EXPECT_THAT(table, HasSubstr("lstm-nogaze"));
  EXPECT_THAT(table, HasSubstr("16 pick segments"));
}

std::vector<ToySource::Options> ToySplit(std::initializer_list<int> participants) {
  std::vector<ToySource::Options> out;
  for (int p : participants) {
    ToySource::Options o;
    o.participant = p;
    o.picks = 5;
    out.push_back(o);
  }
  out[1].has_gaze = false;  // skipped, as MoGaze p3
  return out;
}

void ExpectSameCurves(const EvaluationResult& a, const EvaluationResult& b) {
  ASSERT_EQ(a.predictors.size(), b.predictors.size());
  for (size_t k = 0; k < a.predictors.size(); ++k) {
    EXPECT_EQ(a.predictors[k].name, b.predictors[k].name);
    EXPECT_EQ(a.predictors[k].objects.correct(), b.predictors[k].objects.correct()) << k;
    EXPECT_EQ(a.predictors[k].objects.counts(), b.predictors[k].objects.counts()) << k;
    EXPECT_EQ(a.predictors[k].macro.correct(), b.predictors[k].macro.correct()) << k;
  }
  EXPECT_EQ(a.segments_per_offset, b.segments_per_offset);
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(a.recordings, b.recordings);
  EXPECT_EQ(a.skipped_recordings, b.skipped_recordings);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.invalid_gaze_frames, b.invalid_gaze_frames);
  // Bit for bit: the correlation sums are merged in recording order whatever the threads.
  EXPECT_EQ(a.correlation, b.correlation);
  // So are the segment metrics (per-segment times in recording order, probability sums).
  for (size_t k = 0; k < a.predictors.size(); ++k) {
    for (const auto& [x, y] :
         {std::pair{&a.predictors[k].objects_metrics, &b.predictors[k].objects_metrics},
          std::pair{&a.predictors[k].macro_metrics, &b.predictors[k].macro_metrics}}) {
      EXPECT_EQ(x->stays_right_sec, y->stays_right_sec) << k;
      EXPECT_EQ(x->right_at_least_once, y->right_at_least_once) << k;
      ASSERT_EQ(x->threshold_curve.size(), y->threshold_curve.size()) << k;
      for (size_t t = 0; t < x->threshold_curve.size(); ++t) {
        EXPECT_EQ(x->threshold_curve[t].correct, y->threshold_curve[t].correct) << k;
      }
      ASSERT_EQ(x->calibration.has_value(), y->calibration.has_value()) << k;
      if (x->calibration) {
        EXPECT_EQ(x->calibration->brier, y->calibration->brier) << k;
        EXPECT_EQ(x->calibration->ece, y->calibration->ece) << k;
      }
    }
  }
}

// Streaming (one recording opened per thread at a time) against the sources all in memory, and
// one thread against two and three: the same curves and the same correlation bits.
TEST(EvaluateTest, StreamingGivesTheSameResultForEveryThreadCount) {
  const std::vector<ToySource::Options> split = ToySplit({6, 3, 7, 8, 9});
  std::vector<std::unique_ptr<ToySource>> owned;
  std::vector<const FrameSource*> in_memory;
  for (const auto& o : split) {
    owned.push_back(std::make_unique<ToySource>(o));
    in_memory.push_back(owned.back().get());
  }
  TrainOptions train;
  train.variant = Variant::kLstmBuff;
  train.lstm.epochs = 1;
  auto model = std::make_shared<LstmModel>(TrainModel(in_memory, train));
  const std::vector<NamedModel> models = {{"m", model}};
  const EvaluationResult reference = Evaluate(in_memory, models);
  EXPECT_EQ(reference.skipped_recordings, 1);
  EXPECT_EQ(reference.recordings, 4);
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    CountingToySet files(split);
    EvaluationOptions options;
    options.threads = threads;
    std::vector<std::pair<int, int>> calls;
    const EvaluationResult r = Evaluate(files, models, options, [&](int done, int total) {
      calls.push_back({done, total});
    });
    ExpectSameCurves(reference, r);
    EXPECT_EQ(files.opened(), 5);
    EXPECT_LE(files.max_alive(), threads);
    EXPECT_EQ(files.alive(), 0);
    ASSERT_FALSE(calls.empty());
    EXPECT_EQ(calls.back(), std::make_pair(5, 5));
  }
  EvaluationOptions bad;
  bad.threads = 0;
  EXPECT_THAT([&] { Evaluate(in_memory, models, bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("threads = 0")));
}

// An exception of the progress callback (an interrupt) stops the run and reaches the caller, as
// does one of a recording (a file that cannot be read).
TEST(EvaluateTest, ErrorsOfProgressAndOfARecordingReachTheCaller) {
  CountingToySet files(ToySplit({6, 3, 7, 8}));
  EvaluationOptions options;
  options.threads = 2;
  EXPECT_THAT(
      [&] { Evaluate(files, {}, options, [](int, int) { throw std::runtime_error("stop"); }); },
      ThrowsMessage<std::runtime_error>(HasSubstr("stop")));
  EXPECT_EQ(files.alive(), 0);
  class Failing : public FrameSourceSet {
   public:
    int size() const override { return 3; }
    std::shared_ptr<const FrameSource> Open(int k) const override {
      if (k >= 1) throw std::runtime_error("cannot read recording " + std::to_string(k));
      return std::make_shared<ToySource>(ToySource::Options{});
    }
  };
  EXPECT_THAT([&] { Evaluate(Failing(), {}, options); },
              ThrowsMessage<std::runtime_error>(HasSubstr("cannot read recording 1")));
}

// One pick of goal "ahead" (0.3 m beside the gaze ray, in front of the eye) while goal
// "behind" lies on the ray's line behind the eye: the half-line's gaze baseline is right, the
// line's wrong, on every frame.
class BehindTheEyeSource : public FrameSource {
 public:
  BehindTheEyeSource() {
    goals_.names = {"ahead", "behind"};
    goals_.locations = {"table"};
    segments_ = {{0, 399, "null"}, {400, 449, "ahead"}};
  }
  std::string name() const override { return "p6_1"; }
  int participant() const override { return 6; }
  int num_frames() const override { return 450; }
  bool has_gaze() const override { return true; }
  const GoalSet& goals() const override { return goals_; }
  const std::vector<Segment>& segments() const override { return segments_; }
  void ReadFrame(int index, Frame* frame) const override {
    frame->index = index;
    frame->time_sec = index / kMoGazeFps;
    const Eigen::Vector3d eye(0.0, 0.0, 1.6);
    frame->p_WG.row(0) << 1.0, 0.3, 1.6;
    frame->p_WG.row(1) << -2.0, 0.0, 1.6;
    frame->goal_location.setZero();
    for (auto& X : frame->X_WJ) X = ToySource::Pose(eye, Eigen::Vector3d::UnitX());
    frame->gaze.origin_W = eye;
    frame->gaze.direction_W = Eigen::Vector3d::UnitX();
    frame->gaze.valid = true;
  }

 private:
  GoalSet goals_;
  std::vector<Segment> segments_;
};

// A model runs on the features of the ray distance it was trained with, whatever the options
// of the evaluation (they set the baselines' rule). An enhanced model whose rules always take
// the gazed goal is the gaze baseline of its own rule.
TEST(EvaluateTest, AModelRunsWithTheRayDistanceItWasTrainedWith) {
  const BehindTheEyeSource source;
  auto model = std::make_shared<LstmModel>();
  model->variant = Variant::kEnhanced;
  model->feature_names = SelectedFeatureNames();
  model->feature_mean = Eigen::VectorXd::Ones(5);
  model->weights = InitLstmWeights(5, 20, 1);
  model->window_samples = 20;
  model->thresholds = EnhancedThresholds{1.5, 1e9};  // no score wins; always the gazed goal
  for (const RayDistance trained : {RayDistance::kHalfLine, RayDistance::kLine}) {
    model->ray_distance = trained;
    const double expected = trained == RayDistance::kHalfLine ? 1.0 : 0.0;
    for (const RayDistance evaluated : {RayDistance::kHalfLine, RayDistance::kLine}) {
      EvaluationOptions options;
      options.features.ray_distance = evaluated;
      const EvaluationResult r = Evaluate({&source}, {{"m", model}}, options);
      EXPECT_EQ(r.Find("gaze")->objects.Accuracy()(359),
                evaluated == RayDistance::kHalfLine ? 1.0 : 0.0);
      EXPECT_EQ(r.Find("m")->objects.Accuracy()(359), expected)
          << RayDistanceName(trained) << " model, " << RayDistanceName(evaluated) << " baselines";
    }
  }
}

TEST(PredictSegmentsTest, OneTickEverySampleStep) {
  ToySource::Options o;
  o.picks = 2;
  ToySource source(o);
  const auto segments = PredictSegments(source, UntrainedModel(Variant::kLstmSelect, 0));
  ASSERT_EQ(segments.size(), 2u);
  const PickSegment& pick = segments[0].pick;
  ASSERT_EQ(static_cast<int>(segments[0].ticks.size()), (pick.frames() + 9) / 10);
  EXPECT_EQ(segments[0].ticks[1].frame, pick.start + 10);
  EXPECT_EQ(segments[0].ticks[1].inputs.rows(), 5);
  EXPECT_EQ(segments[0].ticks[1].inputs.cols(), 10);
}

}  // namespace
}  // namespace intentsim::predictor
