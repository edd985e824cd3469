#include "intentsim/predictor/ensemble.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "lstm_naive.h"

namespace intentsim::predictor {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::shared_ptr<LstmModel> RandomModel(Variant variant, std::uint64_t seed) {
  const VariantSpec spec = DefaultVariantSpec(variant);
  auto model = std::make_shared<LstmModel>();
  model->variant = variant;
  model->feature_names = spec.features;
  model->feature_mean = Eigen::VectorXd::LinSpaced(model->input_size(), 0.5, 2.0);
  model->weights = InitLstmWeights(model->input_size(), spec.hidden_size, seed);
  // Larger weights than the init so the scores differ clearly between goals and ticks.
  model->weights.weight_ih *= 3.0;
  model->window_samples = spec.window_samples;
  model->sample_step_frames = spec.sample_step_frames;
  if (spec.enhanced) model->thresholds = EnhancedThresholds{};
  return model;
}

// Raw features of `goals` goals over `frames` frames, deterministic.
std::vector<FeatureMatrix> RandomRaw(int frames, int goals, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<FeatureMatrix> out;
  for (int f = 0; f < frames; ++f) {
    FeatureMatrix m(goals, kNumFeatures);
    for (int k = 0; k < m.size(); ++k) {
      m.data()[k] = static_cast<double>(rng() >> 11) * 0x1.0p-53 * 3.0;
    }
    out.push_back(m);
  }
  return out;
}

// Normalised inputs of goal g at the sample frames up to and including `frame`.
Eigen::MatrixXd History(const LstmModel& model, const std::vector<FeatureMatrix>& raw, int g,
                        int frame) {
  const std::vector<int> cols = FeatureIndices(model.feature_names);
  const int samples = frame / model.sample_step_frames + 1;
  Eigen::MatrixXd x(model.input_size(), samples);
  for (int s = 0; s < samples; ++s) {
    for (int k = 0; k < model.input_size(); ++k) {
      x(k, s) = raw[s * model.sample_step_frames](g, cols[k]) / model.feature_mean(k);
    }
  }
  return x;
}

class StreamingTest : public ::testing::TestWithParam<Variant> {};

TEST_P(StreamingTest, StreamingEqualsBatchForwardPass) {
  const auto model = RandomModel(GetParam(), 21);
  const int goals = 10, frames = 305;  // 31 samples: beyond the 20-sample window
  const auto raw = RandomRaw(frames, goals, 4);
  LstmEnsemblePredictor predictor(model);
  predictor.ResetGoals(goals);
  int ticks = 0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::VectorXd before = predictor.scores();
    predictor.Observe(raw[f]);
    ASSERT_EQ(predictor.sampled(), f % 10 == 0);
    if (!predictor.sampled()) {
      EXPECT_EQ(predictor.scores(), before) << "scores must hold between samples";
      continue;
    }
    ++ticks;
    for (int g = 0; g < goals; ++g) {
      Eigen::MatrixXd x = History(*model, raw, g, f);
      if (model->window_samples > 0 && x.cols() > model->window_samples) {
        x = x.rightCols(model->window_samples).eval();
      }
      EXPECT_NEAR(predictor.scores()(g), testing::NaiveGoalProbability(model->weights, x), 1e-12)
          << "frame " << f << " goal " << g;
    }
  }
  EXPECT_EQ(ticks, 31);
  EXPECT_GT(predictor.scores().maxCoeff() - predictor.scores().minCoeff(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Variants, StreamingTest,
                         ::testing::Values(Variant::kLstm, Variant::kLstmSelect, Variant::kLstmBuff,
                                           Variant::kLstmNoGaze),
                         [](const auto& info) {
                           std::string n = VariantName(info.param);
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

TEST(EnsembleTest, ResetStartsAFreshSegment) {
  const auto model = RandomModel(Variant::kLstmSelect, 3);
  const auto raw = RandomRaw(25, 4, 8);
  LstmEnsemblePredictor p(model);
  p.ResetGoals(4);
  for (const auto& r : raw) p.Observe(r);
  p.ResetGoals(4);
  EXPECT_EQ(p.scores(), Eigen::VectorXd::Constant(4, 0.5));
  p.Observe(raw[0]);
  LstmEnsemblePredictor fresh(model);
  fresh.ResetGoals(4);
  fresh.Observe(raw[0]);
  EXPECT_EQ(p.scores(), fresh.scores());
}

TEST(EnsembleTest, EnhancedRules) {
  Eigen::VectorXd scores(3), gaze(3);
  const EnhancedThresholds t{0.49, 0.2};
  scores << 0.2, 0.6, 0.1;
  gaze << 0.05, 1.0, 1.0;
  EXPECT_EQ(EnhancedDecision(scores, gaze, t), 1);  // confident network wins
  scores << 0.2, 0.4, 0.1;
  EXPECT_EQ(EnhancedDecision(scores, gaze, t), 0);  // else the gazed goal
  gaze << 0.3, 1.0, 1.0;
  EXPECT_EQ(EnhancedDecision(scores, gaze, t), 1);  // else the network
}

TEST(EnsembleTest, RejectsNonFiniteAndMismatchedInput) {
  LstmEnsemblePredictor p(RandomModel(Variant::kLstmBuff, 1));
  p.ResetGoals(3);
  FeatureMatrix raw = FeatureMatrix::Ones(3, kNumFeatures);
  raw(2, kGazeFeature) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { p.Observe(raw); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("non-finite input")));
  EXPECT_THAT([&] { p.Observe(FeatureMatrix::Ones(2, kNumFeatures)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("2 goals, expected 3")));
  auto bad = RandomModel(Variant::kLstmBuff, 1);
  bad->feature_names.pop_back();  // 4 names, 5 means and weight columns
  EXPECT_THAT([&] { LstmEnsemblePredictor q(bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("4 feature names but 5")));
}

}  // namespace
}  // namespace intentsim::predictor
