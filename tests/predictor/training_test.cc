#include "intentsim/predictor/training.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "intentsim/predictor/evaluation.h"
#include "toy_source.h"

namespace intentsim::predictor {
namespace {

using testing::CountingToySet;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing::ToySource;

TEST(GridSearchThresholdsTest, FindsTheBestPairOnAToy) {
  // Horizon 2. The network is confidently right when its score is >= 0.8 and wrong below; the
  // gaze is right when its distance is <= 0.3 and wrong beyond. Best: trust the network above
  // 0.75 and the gaze below 0.35 (0.8 ties with 0.35; the first in grid order wins).
  std::vector<EnhancedSample> samples;
  auto add = [&](int index, double score, bool net_right, double gaze, bool gaze_right) {
    EnhancedSample s;
    s.index = index;
    s.true_goal = 1;
    s.best_goal = net_right ? 1 : 2;
    s.best_score = score;
    s.gazed_goal = gaze_right ? 1 : 3;
    s.min_gaze_m = gaze;
    samples.push_back(s);
  };
  add(0, 0.9, true, 0.6, false);
  add(0, 0.5, false, 0.2, true);
  add(1, 0.85, true, 0.1, false);
  add(1, 0.6, false, 0.3, true);
  add(1, 0.4, false, 0.7, false);
  ThresholdGrid grid;
  grid.score_thresholds = {0.3, 0.5, 0.75, 0.88, 0.95};
  grid.gaze_thresholds_m = {0.05, 0.25, 0.35, 0.8};
  const ThresholdSearch r = GridSearchThresholds(samples, 2, grid);
  EXPECT_DOUBLE_EQ(r.best.score_threshold, 0.75);
  EXPECT_DOUBLE_EQ(r.best.gaze_threshold_m, 0.35);
  EXPECT_DOUBLE_EQ(r.best_auc, 1.0 + 2.0 / 3.0);  // index 0 all right, index 1 two of three
  EXPECT_EQ(r.auc.rows(), 5);
  EXPECT_EQ(r.auc.cols(), 4);
  EXPECT_LT(r.auc(4, 3), r.best_auc);
  EXPECT_THROW(GridSearchThresholds({}, 2, grid), std::invalid_argument);
}

TEST(MakeTrainingSequencesTest, WindowsScoreEverySampleOnce) {
  Eigen::MatrixXd x(2, 47);
  for (int t = 0; t < 47; ++t) x.col(t) << t, -t;
  const auto windows = MakeTrainingSequences(x, 1, 20, 10, LossMode::kEveryStep);
  Eigen::VectorXi scored = Eigen::VectorXi::Zero(47);
  for (const auto& w : windows) {
    EXPECT_LE(w.x.cols(), 20);
    EXPECT_EQ(w.label, 1);
    const int begin = static_cast<int>(w.x(0, 0));
    for (int k = 0; k < w.x.cols(); ++k) {
      if (w.loss_weight(k) > 0) {
        ++scored(begin + k);
        // Every scored sample sees at least window - stride + 1 samples, or all before it.
        EXPECT_GE(k + 1, std::min(11, begin + k + 1));
      }
    }
  }
  EXPECT_EQ(scored, Eigen::VectorXi::Ones(47));
  const auto whole = MakeTrainingSequences(x, 0, 0, 10, LossMode::kLastStep);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].loss_weight.sum(), 1.0);
  EXPECT_EQ(whole[0].loss_weight(46), 1.0);
  EXPECT_THROW(MakeTrainingSequences(x, 0, 20, 21, LossMode::kEveryStep), std::invalid_argument);
}

// Sequences whose first input tells the label: training must learn it, deterministically.
std::vector<TrainingSequence> SeparableSequences(int n) {
  std::mt19937_64 rng(3);
  std::vector<TrainingSequence> seqs;
  for (int k = 0; k < n; ++k) {
    TrainingSequence s;
    s.label = k % 4 == 0 ? 1 : 0;
    const int len = 3 + static_cast<int>(rng() % 6);
    s.x.resize(2, len);
    for (int t = 0; t < len; ++t) {
      const double noise = static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5;
      s.x.col(t) << (s.label ? 0.3 : 1.5) + 0.2 * noise, noise;
    }
    s.loss_weight.setOnes(len);
    seqs.push_back(s);
  }
  return seqs;
}

TEST(TrainLstmTest, LearnsASeparableProblemDeterministically) {
  const auto seqs = SeparableSequences(200);
  LstmTrainOptions options;
  options.epochs = 8;
  options.adam.learning_rate = 0.02;
  LstmTrainSummary summary;
  int calls = 0;
  const LstmWeights w = TrainLstm(seqs, 6, options, &summary, [&](const TrainProgress& p) {
    ++calls;
    EXPECT_LE(p.batch, p.batches);
  });
  EXPECT_EQ(calls, 8 * 40);
  EXPECT_EQ(summary.adam_steps, 320);
  ASSERT_EQ(summary.epoch_loss.size(), 8u);
  EXPECT_LT(summary.epoch_loss.back(), 0.5 * summary.epoch_loss.front());
  int right = 0;
  LstmState state;
  state.Resize(6, 1);
  Eigen::VectorXd p(1);
  for (const auto& s : seqs) {
    state.SetZero();
    for (int t = 0; t < s.x.cols(); ++t) LstmStep(w, s.x.col(t), &state);
    LstmGoalProbability(w, &state, p);
    right += (p(0) > 0.5) == (s.label == 1) ? 1 : 0;
  }
  EXPECT_GE(right, 195);
  EXPECT_EQ(TrainLstm(seqs, 6, options).Flatten(), w.Flatten());  // same seed, same bytes
  options.seed = 2;
  EXPECT_NE(TrainLstm(seqs, 6, options).Flatten(), w.Flatten());
}

TEST(TrainLstmTest, RejectsBadInput) {
  EXPECT_THAT([] { TrainLstm({}, 4, LstmTrainOptions{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no training sequence")));
  auto seqs = SeparableSequences(3);
  seqs[1].x(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { TrainLstm(seqs, 4, LstmTrainOptions{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("sequence 1 holds a non-finite")));
  LstmTrainOptions bad;
  bad.batch_size = 0;
  EXPECT_THAT([&] { bad.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("batch_size")));
}

// Features extracted from one, two or three recordings at a time, streamed or all in memory: the
// same model, bit for bit (weights, means, the enhanced rules' thresholds).
TEST(TrainModelTest, SameModelForEveryThreadCount) {
  std::vector<ToySource::Options> split;
  std::vector<std::unique_ptr<ToySource>> owned;
  std::vector<const FrameSource*> in_memory;
  for (int p : {1, 2, 3, 4}) {
    ToySource::Options o;
    o.participant = p;
    o.picks = 4;
    o.has_gaze = p != 3;
    split.push_back(o);
    owned.push_back(std::make_unique<ToySource>(o));
    in_memory.push_back(owned.back().get());
  }
  for (Variant v : {Variant::kLstm, Variant::kEnhanced}) {
    TrainOptions options;
    options.variant = v;
    options.lstm.epochs = 1;
    TrainSummary reference_summary;
    const LstmModel reference = TrainModel(in_memory, options, &reference_summary);
    EXPECT_EQ(reference_summary.recordings, 3);
    EXPECT_EQ(reference_summary.skipped_recordings, 1);
    for (int threads : {1, 2, 3}) {
      SCOPED_TRACE(VariantName(v) + " threads " + std::to_string(threads));
      options.threads = threads;
      CountingToySet files(split);
      TrainSummary summary;
      const LstmModel model = TrainModel(files, options, &summary);
      EXPECT_EQ(model.weights.Flatten(), reference.weights.Flatten());
      EXPECT_EQ(model.feature_mean, reference.feature_mean);
      ASSERT_EQ(model.thresholds.has_value(), v == Variant::kEnhanced);
      if (model.thresholds) {
        EXPECT_EQ(model.thresholds->score_threshold, reference.thresholds->score_threshold);
        EXPECT_EQ(model.thresholds->gaze_threshold_m, reference.thresholds->gaze_threshold_m);
        EXPECT_EQ(summary.threshold_auc, reference_summary.threshold_auc);
      }
      EXPECT_EQ(summary.frames, reference_summary.frames);
      EXPECT_EQ(summary.sequences, reference_summary.sequences);
      EXPECT_EQ(summary.lstm.epoch_loss, reference_summary.lstm.epoch_loss);
      EXPECT_LE(files.max_alive(), threads);
      EXPECT_EQ(files.alive(), 0);
    }
  }
}

TEST(TrainModelTest, EmptySplitAndNoPicksAreClearErrors) {
  EXPECT_THAT([] { TrainModel({}, TrainOptions{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("training split is empty")));
  testing::ToySource::Options o;
  o.picks = 0;
  testing::ToySource empty(o);
  EXPECT_THAT([&] { TrainModel({&empty}, TrainOptions{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no pick segment")));
}

}  // namespace
}  // namespace intentsim::predictor
