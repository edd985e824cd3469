// Predictor benchmarks: one 12 Hz tick of the 10-goal streaming ensemble, one frame of features,
// and training for 5 epochs on a MoGaze-sized split (853 segments x 10 goals, batch 5) with
// synthetic sequences. Results and the command line: docs/benchmarks.md, section "Predictor".
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/features.h"
#include "intentsim/predictor/training.h"

namespace intentsim::predictor {
namespace {

constexpr int kGoals = 10;

std::shared_ptr<LstmModel> BenchModel(Variant variant) {
  const VariantSpec spec = DefaultVariantSpec(variant);
  auto model = std::make_shared<LstmModel>();
  model->variant = variant;
  model->feature_names = spec.features;
  model->feature_mean = Eigen::VectorXd::Ones(static_cast<int>(spec.features.size()));
  model->weights = InitLstmWeights(model->input_size(), spec.hidden_size, 1);
  model->window_samples = spec.window_samples;
  // Every Observe is a network tick, so one iteration is one 12 Hz tick.
  model->sample_step_frames = 1;
  if (spec.enhanced) model->thresholds = EnhancedThresholds{};
  return model;
}

FeatureMatrix BenchFeatures(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  FeatureMatrix raw(kGoals, kNumFeatures);
  for (int k = 0; k < raw.size(); ++k) raw.data()[k] = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return raw;
}

// One tick of the ensemble over 10 goals: normalise the inputs, step the LSTM, score.
void BM_EnsembleTick(benchmark::State& state) {
  const Variant variant = static_cast<Variant>(state.range(0));
  LstmEnsemblePredictor predictor(BenchModel(variant));
  predictor.ResetGoals(kGoals);
  const FeatureMatrix a = BenchFeatures(1), b = BenchFeatures(2);
  bool flip = false;
  for (auto _ : state) {
    predictor.Observe(flip ? a : b);
    flip = !flip;
    benchmark::DoNotOptimize(predictor.scores().data());
  }
  state.SetLabel(VariantName(variant));
}
BENCHMARK(BM_EnsembleTick)
    ->Arg(static_cast<int>(Variant::kLstmSelect))
    ->Arg(static_cast<int>(Variant::kLstm))
    ->Arg(static_cast<int>(Variant::kLstmBuff))
    ->Arg(static_cast<int>(Variant::kLstmNoGaze));

// The network part of a tick alone, one LSTM step and the goal probabilities of 10 goals, with
// each kernel: range(0) inputs, range(1) 0 = kAuto (AVX2 + FMA when the CPU has it, products
// 512 bits wide with AVX-512F), 1 = kPortable (Eigen, the implementation before the SIMD kernel),
// 2 = kAvx2 (256-bit products). Same run, so the ratios are fair.
void BM_LstmStep(benchmark::State& state) {
  const int inputs = static_cast<int>(state.range(0));
  const auto kernel = static_cast<LstmKernel>(state.range(1));
  const LstmWeights w = InitLstmWeights(inputs, 20, 1);
  LstmState lstm;
  lstm.Resize(20, kGoals);
  lstm.kernel = kernel;
  std::mt19937_64 rng(3);
  Eigen::MatrixXd a(inputs, kGoals), b(inputs, kGoals);
  for (int k = 0; k < a.size(); ++k) a.data()[k] = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  for (int k = 0; k < b.size(); ++k) b.data()[k] = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  Eigen::VectorXd p(kGoals);
  bool flip = false;
  for (auto _ : state) {
    LstmStep(w, flip ? a : b, &lstm);
    LstmGoalProbability(w, &lstm, p);
    flip = !flip;
    benchmark::DoNotOptimize(p.data());
  }
  const char* label = "portable";
  if (kernel != LstmKernel::kPortable && LstmSimdStepAvailable(20)) {
    label = kernel == LstmKernel::kAvx2 ? "avx2+fma" : "auto";
  }
  state.SetLabel(label);
}
BENCHMARK(BM_LstmStep)->ArgsProduct({{5, 16}, {0, 1, 2}});

// Features of one 120 Hz frame for 10 goals.
void BM_FeatureFrame(benchmark::State& state) {
  GoalSet goals;
  for (int g = 0; g < kGoals; ++g) goals.names.push_back("g" + std::to_string(g));
  goals.locations = {"table"};
  Frame frame = MakeFrame(goals);
  for (int g = 0; g < kGoals; ++g) frame.p_WG.row(g) << 0.3 * g, 1.0, 0.8;
  for (int j = 0; j < kNumTrackedJoints; ++j) {
    frame.X_WJ[j] = Eigen::Isometry3d::Identity();
    frame.X_WJ[j].translation() << 0.1 * j, -1.0, 1.0;
  }
  frame.gaze.origin_W << 0.0, -1.0, 1.6;
  frame.gaze.direction_W = Eigen::Vector3d(0.2, 1.0, -0.4).normalized();
  frame.gaze.valid = true;
  FeatureExtractor extractor;
  extractor.Reset(kGoals);
  for (auto _ : state) {
    extractor.Update(frame);
    benchmark::DoNotOptimize(extractor.features().data());
  }
}
BENCHMARK(BM_FeatureFrame);

// 853 segments x 10 goals, 20-70 samples each (1.7-5.8 s approaches at 12 Hz), one positive per
// segment, inputs that separate the classes weakly.
std::vector<TrainingSequence> MoGazeSizedSplit(int inputs) {
  std::mt19937_64 rng(5);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<TrainingSequence> seqs;
  for (int s = 0; s < 853; ++s) {
    const int length = 20 + static_cast<int>(rng() % 51);
    for (int g = 0; g < kGoals; ++g) {
      TrainingSequence seq;
      seq.label = g == 0 ? 1 : 0;
      seq.x.resize(inputs, length);
      for (int t = 0; t < length; ++t) {
        for (int k = 0; k < inputs; ++k) {
          seq.x(k, t) = uniform() * 2.0 - (seq.label ? 0.3 * t / length : 0.0);
        }
      }
      seq.loss_weight.setOnes(length);
      seqs.push_back(std::move(seq));
    }
  }
  return seqs;
}

// Five epochs, batch 5, every-step loss: the whole-history training of the paper's setup.
void BM_Train5Epochs(benchmark::State& state) {
  const int inputs = static_cast<int>(state.range(0));
  const auto seqs = MoGazeSizedSplit(inputs);
  LstmTrainOptions options;  // 5 epochs, batch 5
  for (auto _ : state) {
    LstmTrainSummary summary;
    const LstmWeights w = TrainLstm(seqs, 20, options, &summary);
    benchmark::DoNotOptimize(w.weight_ih.data());
    state.counters["final_loss"] = summary.epoch_loss.back();
    state.counters["samples"] = static_cast<double>(summary.samples);
  }
}
BENCHMARK(BM_Train5Epochs)->Arg(5)->Arg(16)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace intentsim::predictor

BENCHMARK_MAIN();
