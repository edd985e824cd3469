#include "intentsim/predictor/training.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/evaluation.h"
#include "parallel_recordings.h"

namespace intentsim::predictor {

void LstmTrainOptions::Validate() const {
  if (epochs < 1) {
    throw std::invalid_argument("LstmTrainOptions::epochs = " + std::to_string(epochs) +
                                "; violated constraint: >= 1");
  }
  if (batch_size < 1) {
    throw std::invalid_argument("LstmTrainOptions::batch_size = " + std::to_string(batch_size) +
                                "; violated constraint: >= 1");
  }
  if (!(clip_norm >= 0.0) || !std::isfinite(clip_norm)) {
    throw std::invalid_argument("LstmTrainOptions::clip_norm = " + std::to_string(clip_norm) +
                                "; violated constraint: >= 0 (0 = off)");
  }
  adam.Validate();
}

namespace {

// Seed of one component, so that adding a component does not shift the others' streams.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t component, std::uint64_t index) {
  std::uint64_t z = seed ^ (component * 0x9E3779B97F4A7C15ull) ^ (index * 0xBF58476D1CE4E5B9ull);
  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Fisher-Yates with the raw generator output (portable, unlike std::shuffle's distribution).
void Shuffle(std::vector<int>& v, std::mt19937_64& rng) {
  for (size_t i = v.size(); i > 1; --i) {
    const size_t j = static_cast<size_t>(rng() % i);
    std::swap(v[i - 1], v[j]);
  }
}

}  // namespace

LstmWeights TrainLstm(const std::vector<TrainingSequence>& sequences, int hidden_size,
                      const LstmTrainOptions& options, LstmTrainSummary* summary,
                      const TrainProgressFn& progress) {
  options.Validate();
  if (sequences.empty()) {
    throw std::invalid_argument(
        "TrainLstm: no training sequence; hint: the training split is "
        "empty or has no pick segment");
  }
  const int inputs = static_cast<int>(sequences[0].x.rows());
  long long positives = 0;
  long long samples = 0;
  for (size_t k = 0; k < sequences.size(); ++k) {
    const TrainingSequence& s = sequences[k];
    if (s.x.rows() != inputs || s.x.cols() < 1 || s.loss_weight.size() != s.x.cols()) {
      throw std::invalid_argument("TrainLstm: sequence " + std::to_string(k) + " has inputs " +
                                  std::to_string(s.x.rows()) + "x" + std::to_string(s.x.cols()) +
                                  " and " + std::to_string(s.loss_weight.size()) +
                                  " loss weights; expected " + std::to_string(inputs) +
                                  " rows, >= 1 column and one weight per column");
    }
    if (s.label != 0 && s.label != 1) {
      throw std::invalid_argument("TrainLstm: sequence " + std::to_string(k) + " has label " +
                                  std::to_string(s.label) + "; expected 0 or 1");
    }
    if (!(s.loss_weight.sum() > 0.0) || (s.loss_weight.array() < 0.0).any()) {
      throw std::invalid_argument("TrainLstm: sequence " + std::to_string(k) +
                                  " has no positive loss weight");
    }
    if (!s.x.allFinite()) {
      throw std::invalid_argument("TrainLstm: sequence " + std::to_string(k) +
                                  " holds a non-finite input");
    }
    positives += s.label;
    samples += s.x.cols();
  }
  const double n = static_cast<double>(sequences.size());
  double class_weight[2] = {1.0, 1.0};
  if (options.balance_classes && positives > 0 && positives < static_cast<long long>(n)) {
    class_weight[1] = n / (2.0 * static_cast<double>(positives));
    class_weight[0] = n / (2.0 * (n - static_cast<double>(positives)));
  }

  LstmWeights w = InitLstmWeights(inputs, hidden_size, DeriveSeed(options.seed, 1, 0));
  Eigen::VectorXd params = w.Flatten();
  Adam adam(w.num_parameters(), options.adam);
  LstmWeights grad = LstmWeights::Zero(inputs, hidden_size);
  LstmWorkspace workspace;
  LstmBatch batch;
  std::vector<int> order(sequences.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  const int batches =
      static_cast<int>((order.size() + options.batch_size - 1) / options.batch_size);
  if (summary) *summary = LstmTrainSummary{};

  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    std::mt19937_64 rng(DeriveSeed(options.seed, 2, static_cast<std::uint64_t>(epoch)));
    Shuffle(order, rng);
    double loss_sum = 0.0;
    for (int b = 0; b < batches; ++b) {
      const size_t first = static_cast<size_t>(b) * options.batch_size;
      const size_t last = std::min(order.size(), first + options.batch_size);
      const int cols = static_cast<int>(last - first);
      int steps = 0;
      for (size_t k = first; k < last; ++k) {
        steps = std::max(steps, static_cast<int>(sequences[order[k]].x.cols()));
      }
      batch.x.resize(steps);
      for (auto& m : batch.x) m.setZero(inputs, cols);
      batch.loss_weight.setZero(steps, cols);
      batch.label.resize(cols);
      for (int c = 0; c < cols; ++c) {
        const TrainingSequence& s = sequences[order[first + c]];
        for (Eigen::Index t = 0; t < s.x.cols(); ++t) batch.x[t].col(c) = s.x.col(t);
        const double scale = class_weight[s.label] / (s.loss_weight.sum() * cols);
        batch.loss_weight.col(c).head(s.x.cols()) = s.loss_weight * scale;
        batch.label(c) = s.label;
      }
      const double loss = LstmLossAndGradient(w, batch, &workspace, &grad);
      Eigen::VectorXd g = grad.Flatten();
      if (options.clip_norm > 0.0) {
        const double norm = g.norm();
        if (norm > options.clip_norm) g *= options.clip_norm / norm;
      }
      adam.Step(params, g);
      w.Unflatten(params);
      loss_sum += loss;
      if (progress) progress({epoch + 1, options.epochs, b + 1, batches, loss_sum / (b + 1)});
    }
    if (summary) summary->epoch_loss.push_back(loss_sum / batches);
  }
  if (!params.allFinite()) {
    throw std::runtime_error(
        "TrainLstm: training diverged (non-finite weights); hint: lower the "
        "learning rate or set clip_norm");
  }
  if (summary) {
    summary->adam_steps = adam.steps();
    summary->sequences = static_cast<int>(sequences.size());
    summary->samples = samples;
  }
  return w;
}

std::vector<TrainingSequence> MakeTrainingSequences(const Eigen::MatrixXd& x, int label, int window,
                                                    int stride, LossMode loss) {
  const int steps = static_cast<int>(x.cols());
  if (steps < 1) throw std::invalid_argument("MakeTrainingSequences: no sample");
  if (window < 0) {
    throw std::invalid_argument("MakeTrainingSequences: window = " + std::to_string(window));
  }
  std::vector<TrainingSequence> out;
  if (window == 0) {
    TrainingSequence s;
    s.x = x;
    s.label = label;
    if (loss == LossMode::kEveryStep) {
      s.loss_weight.setOnes(steps);
    } else {
      s.loss_weight.setZero(steps);
      s.loss_weight(steps - 1) = 1.0;
    }
    out.push_back(std::move(s));
    return out;
  }
  if (stride < 1 || stride > window) {
    throw std::invalid_argument("MakeTrainingSequences: stride = " + std::to_string(stride) +
                                "; violated constraint: 1 <= stride <= window (" +
                                std::to_string(window) + ")");
  }
  for (int end = steps - 1; end >= 0; end -= stride) {
    const int begin = std::max(0, end - window + 1);
    TrainingSequence s;
    s.x = x.middleCols(begin, end - begin + 1);
    s.label = label;
    s.loss_weight.setZero(s.x.cols());
    if (loss == LossMode::kEveryStep) {
      const int first_scored = std::max(begin, end - stride + 1);
      for (int t = first_scored; t <= end; ++t) s.loss_weight(t - begin) = 1.0;
      // The earliest window also scores the samples before it that no later window covers.
      if (end - stride < 0) s.loss_weight.setOnes();
    } else {
      s.loss_weight(end - begin) = 1.0;
    }
    out.push_back(std::move(s));
  }
  std::reverse(out.begin(), out.end());
  return out;
}

ThresholdGrid ThresholdGrid::Default() {
  ThresholdGrid g;
  for (int k = 0; k <= 100; ++k) g.score_thresholds.push_back(k / 100.0);
  for (int k = 0; k <= 20; ++k) g.gaze_thresholds_m.push_back(k * 0.05);
  return g;
}

void ThresholdGrid::Validate() const {
  if (score_thresholds.empty() || gaze_thresholds_m.empty()) {
    throw std::invalid_argument("ThresholdGrid: " + std::to_string(score_thresholds.size()) +
                                " score and " + std::to_string(gaze_thresholds_m.size()) +
                                " gaze thresholds; violated constraint: both non-empty");
  }
  for (double v : score_thresholds) {
    if (!std::isfinite(v)) throw std::invalid_argument("ThresholdGrid: non-finite score threshold");
  }
  for (double v : gaze_thresholds_m) {
    if (!std::isfinite(v)) throw std::invalid_argument("ThresholdGrid: non-finite gaze threshold");
  }
}

ThresholdSearch GridSearchThresholds(const std::vector<EnhancedSample>& samples, int horizon,
                                     const ThresholdGrid& grid) {
  grid.Validate();
  if (samples.empty()) {
    throw std::invalid_argument(
        "GridSearchThresholds: no sample; hint: the training split has no "
        "pick segment");
  }
  if (horizon < 1) throw std::invalid_argument("GridSearchThresholds: horizon < 1");
  Eigen::VectorXd counts = Eigen::VectorXd::Zero(horizon);
  for (const EnhancedSample& s : samples) {
    if (s.index < 0 || s.index >= horizon) {
      throw std::invalid_argument("GridSearchThresholds: sample index " + std::to_string(s.index) +
                                  " outside [0, " + std::to_string(horizon) + ")");
    }
    counts(s.index) += 1.0;
  }
  // Each sample contributes 1 / count(index) to the AUC when correct.
  Eigen::VectorXd share = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(samples.size()));
  for (size_t k = 0; k < samples.size(); ++k) share(k) = 1.0 / counts(samples[k].index);

  ThresholdSearch result;
  result.auc.setZero(grid.score_thresholds.size(), grid.gaze_thresholds_m.size());
  bool first = true;
  for (size_t a = 0; a < grid.score_thresholds.size(); ++a) {
    const double st = grid.score_thresholds[a];
    for (size_t b = 0; b < grid.gaze_thresholds_m.size(); ++b) {
      const double gt = grid.gaze_thresholds_m[b];
      double auc = 0.0;
      for (size_t k = 0; k < samples.size(); ++k) {
        const EnhancedSample& s = samples[k];
        const int decided =
            (s.best_score > st || !(s.min_gaze_m < gt)) ? s.best_goal : s.gazed_goal;
        if (decided == s.true_goal) auc += share(k);
      }
      result.auc(a, b) = auc;
      if (first || auc > result.best_auc) {
        result.best_auc = auc;
        result.best = {st, gt};
        first = false;
      }
    }
  }
  return result;
}

void TrainOptions::Validate() const {
  lstm.Validate();
  if (!features.empty()) FeatureIndices(features);
  if (hidden_size < 0 || hidden_size > kMaxHiddenUnits) {
    throw std::invalid_argument("TrainOptions::hidden_size = " + std::to_string(hidden_size) +
                                "; violated constraint: 0 <= hidden_size <= " +
                                std::to_string(kMaxHiddenUnits) + " (0 = the variant's)");
  }
  if (window_stride_samples < 1) {
    throw std::invalid_argument(
        "TrainOptions::window_stride_samples = " + std::to_string(window_stride_samples) +
        "; violated constraint: >= 1");
  }
  if (horizon_frames < 1) {
    throw std::invalid_argument("TrainOptions::horizon_frames = " + std::to_string(horizon_frames) +
                                "; violated constraint: >= 1");
  }
  if (threads < 1) {
    throw std::invalid_argument("TrainOptions::threads = " + std::to_string(threads) +
                                "; violated constraint: >= 1");
  }
  grid.Validate();
  feature_options.Validate();
}

namespace {

// What one recording of the training split gives (pass 1): its raw sampled inputs per (pick, goal)
// at the tick rate, and its feature sums. Merged in recording order.
struct GoalSequence {
  Eigen::MatrixXd x;  // I x T raw
  int label;
};
struct RecordingFeatures {
  bool skipped = false;  // no gaze
  int segments = 0;
  long long frames = 0;
  int skipped_frames = 0;
  int invalid_gaze_frames = 0;
  FeatureMeanAccumulator mean;
  std::vector<GoalSequence> sequences;
};

RecordingFeatures ExtractRecording(const FrameSource& source, const std::vector<int>& columns,
                                   int step, const FeatureOptions& options) {
  RecordingFeatures out;
  if (!source.has_gaze()) {
    out.skipped = true;
    return out;
  }
  const std::vector<PickSegment> picks = FindPicks(source);
  out.segments = static_cast<int>(picks.size());
  const int inputs = static_cast<int>(columns.size());
  FeatureExtractor extractor(options);
  Frame frame = MakeFrame(source.goals());
  const int goals = source.goals().size();
  for (const PickSegment& pick : picks) {
    extractor.Reset(goals);
    const int samples = (pick.frames() + step - 1) / step;
    const size_t base = out.sequences.size();
    for (int g = 0; g < goals; ++g) {
      out.sequences.push_back({Eigen::MatrixXd(inputs, samples), g == pick.goal ? 1 : 0});
    }
    for (int f = pick.start; f < pick.grasp; ++f) {
      source.ReadFrame(f, &frame);
      ++out.frames;
      extractor.Update(frame);
      const FeatureMatrix& raw = extractor.features();
      out.mean.Add(raw);
      if ((f - pick.start) % step != 0) continue;
      const int t = (f - pick.start) / step;
      for (int g = 0; g < goals; ++g) {
        for (int k = 0; k < inputs; ++k) out.sequences[base + g].x(k, t) = raw(g, columns[k]);
      }
    }
  }
  out.skipped_frames = extractor.skipped_frames();
  out.invalid_gaze_frames = extractor.invalid_gaze_frames();
  return out;
}

std::shared_ptr<const FrameSource> OpenTrainingSource(const FrameSourceSet& sources, int k) {
  std::shared_ptr<const FrameSource> source = sources.Open(k);
  if (source == nullptr) throw std::invalid_argument("training: null FrameSource in the split");
  return source;
}

// Runs a (non-enhanced) windowed model over the recordings `used` of the split and records what
// the rules need, in recording order.
std::vector<EnhancedSample> CollectEnhancedSamples(const FrameSourceSet& sources,
                                                   const std::vector<int>& used,
                                                   std::shared_ptr<const LstmModel> model,
                                                   const TrainOptions& options) {
  std::vector<std::vector<EnhancedSample>> per_recording(used.size());
  internal::ForEachRecording(
      static_cast<int>(used.size()), options.threads,
      [&](int u) {
        const std::shared_ptr<const FrameSource> source = OpenTrainingSource(sources, used[u]);
        LstmEnsemblePredictor predictor(model, "", options.feature_options);
        std::vector<EnhancedSample>& samples = per_recording[u];
        Frame frame = MakeFrame(source->goals());
        for (const PickSegment& pick : FindPicks(*source)) {
          predictor.Reset(source->goals());
          const int first_scored = pick.grasp - options.horizon_frames;
          for (int f = pick.start; f < pick.grasp; ++f) {
            source->ReadFrame(f, &frame);
            predictor.Update(frame);
            if (f < first_scored) continue;
            const Eigen::VectorXd& scores = predictor.scores();
            const auto gaze = predictor.extractor().features().col(kGazeFeature);
            EnhancedSample s;
            s.index = f - first_scored;
            s.true_goal = pick.goal;
            s.best_goal = ArgMax(scores);
            s.best_score = scores(s.best_goal);
            for (int g = 1; g < gaze.size(); ++g) {
              if (gaze(g) < gaze(s.gazed_goal)) s.gazed_goal = g;
            }
            s.min_gaze_m = gaze(s.gazed_goal);
            samples.push_back(s);
          }
        }
      },
      {});
  std::vector<EnhancedSample> samples;
  for (const auto& part : per_recording) samples.insert(samples.end(), part.begin(), part.end());
  return samples;
}

}  // namespace

LstmModel TrainModel(const FrameSourceSet& sources, const TrainOptions& options,
                     TrainSummary* summary_out, const TrainProgressFn& progress) {
  options.Validate();
  TrainSummary summary;
  const VariantSpec spec = DefaultVariantSpec(options.variant);
  const std::vector<std::string> names =
      options.features.empty() ? spec.features : options.features;
  const std::vector<int> columns = FeatureIndices(names);
  const int hidden = options.hidden_size > 0 ? options.hidden_size : spec.hidden_size;
  const int inputs = static_cast<int>(columns.size());
  const int step = spec.sample_step_frames;
  if (sources.size() == 0) {
    throw std::invalid_argument(
        "training: the training split is empty; hint: check --data and --participants");
  }

  // Pass 1, options.threads recordings at a time: raw features of every frame (for the mean),
  // sampled inputs of every goal. Only the tick-rate samples outlive a recording; they and the
  // feature sums are merged in recording order, so the model does not depend on the threads.
  const int count = sources.size();
  std::vector<RecordingFeatures> parts(count);
  internal::ForEachRecording(count, options.threads,
                             [&](int k) {
                               parts[k] = ExtractRecording(*OpenTrainingSource(sources, k), columns,
                                                           step, options.feature_options);
                             },
                             {});
  FeatureMeanAccumulator mean_acc;
  std::vector<GoalSequence> raw_sequences;
  std::vector<int> used;  // recordings with pick segments
  for (int k = 0; k < count; ++k) {
    RecordingFeatures& part = parts[k];
    if (part.skipped) ++summary.skipped_recordings;
    if (part.segments == 0) continue;
    used.push_back(k);
    summary.segments += part.segments;
    summary.frames += part.frames;
    summary.skipped_frames += part.skipped_frames;
    summary.invalid_gaze_frames += part.invalid_gaze_frames;
    mean_acc.Merge(part.mean);
    for (GoalSequence& gs : part.sequences) raw_sequences.push_back(std::move(gs));
    part = RecordingFeatures{};
  }
  parts.clear();
  if (summary.segments == 0) {
    throw std::invalid_argument("training: no pick segment in " + std::to_string(count) +
                                " recordings (" + std::to_string(summary.skipped_recordings) +
                                " without gaze); hint: the recordings need segmentations with "
                                "null segments followed by goal objects");
  }
  summary.recordings = static_cast<int>(used.size());

  const Eigen::VectorXd all_mean = mean_acc.Mean();
  Eigen::VectorXd mean(inputs);
  for (int k = 0; k < inputs; ++k) mean(k) = all_mean(columns[k]);

  std::vector<TrainingSequence> sequences;
  const int stride = std::min(options.window_stride_samples, std::max(spec.window_samples, 1));
  for (GoalSequence& gs : raw_sequences) {
    for (int k = 0; k < inputs; ++k) gs.x.row(k) /= mean(k);
    for (TrainingSequence& s :
         MakeTrainingSequences(gs.x, gs.label, spec.window_samples, stride, options.loss)) {
      sequences.push_back(std::move(s));
    }
    gs.x.resize(0, 0);
  }
  raw_sequences.clear();
  summary.sequences = static_cast<int>(sequences.size());

  LstmModel model;
  model.variant = options.variant;
  model.feature_names = names;
  model.feature_mean = mean;
  model.window_samples = spec.window_samples;
  model.sample_step_frames = step;
  model.ray_distance = options.feature_options.ray_distance;
  model.weights = TrainLstm(sequences, hidden, options.lstm, &summary.lstm, progress);
  sequences.clear();

  if (spec.enhanced) {
    // Scores of the network without the rules, then the best rule thresholds on the same split
    // (read a second time, one recording per thread at a time).
    auto plain = std::make_shared<LstmModel>(model);
    plain->variant = Variant::kLstmBuff;
    const std::vector<EnhancedSample> samples =
        CollectEnhancedSamples(sources, used, plain, options);
    const ThresholdSearch search =
        GridSearchThresholds(samples, options.horizon_frames, options.grid);
    model.thresholds = search.best;
    summary.threshold_auc = search.best_auc;
  }
  model.Validate();
  if (summary_out) *summary_out = summary;
  return model;
}

LstmModel TrainModel(const std::vector<const FrameSource*>& sources, const TrainOptions& options,
                     TrainSummary* summary, const TrainProgressFn& progress) {
  return TrainModel(FrameSourceList(sources), options, summary, progress);
}

}  // namespace intentsim::predictor
