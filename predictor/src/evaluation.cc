#include "intentsim/predictor/evaluation.h"

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "parallel_recordings.h"

namespace intentsim::predictor {

std::vector<PickSegment> FindPicks(const FrameSource& source) {
  Frame frame = MakeFrame(source.goals());
  return FindPickSegments(source.segments(), source.goals(), [&](int goal, int grasp) {
    source.ReadFrame(std::clamp(grasp - 1, 0, source.num_frames() - 1), &frame);
    return frame.goal_location(goal);
  });
}

double AreaUnderCurve(const Eigen::Ref<const Eigen::VectorXd>& accuracy) { return accuracy.sum(); }

AccuracyCurve::AccuracyCurve(int horizon_frames) {
  if (horizon_frames < 1) {
    throw std::invalid_argument("AccuracyCurve: horizon_frames = " +
                                std::to_string(horizon_frames) + "; violated constraint: >= 1");
  }
  counts_.setZero(horizon_frames);
  correct_.setZero(horizon_frames);
}

void AccuracyCurve::Add(int index, bool correct) {
  if (index < 0 || index >= horizon()) {
    throw std::out_of_range("AccuracyCurve::Add: index " + std::to_string(index) + " outside [0, " +
                            std::to_string(horizon()) + ")");
  }
  ++counts_(index);
  if (correct) ++correct_(index);
}

Eigen::VectorXd AccuracyCurve::Accuracy() const {
  Eigen::VectorXd acc(horizon());
  for (int i = 0; i < horizon(); ++i) {
    acc(i) = counts_(i) > 0 ? static_cast<double>(correct_(i)) / counts_(i) : 0.0;
  }
  return acc;
}

void AccuracyCurve::Merge(const AccuracyCurve& other) {
  if (other.horizon() != horizon()) {
    throw std::invalid_argument("AccuracyCurve::Merge: horizon " + std::to_string(other.horizon()) +
                                " into a curve of horizon " + std::to_string(horizon()));
  }
  counts_ += other.counts_;
  correct_ += other.correct_;
}

double AccuracyCurve::Auc() const { return AreaUnderCurve(Accuracy()); }

void EvaluationOptions::Validate() const {
  if (horizon_frames < 1) {
    throw std::invalid_argument("EvaluationOptions::horizon_frames = " +
                                std::to_string(horizon_frames) + "; violated constraint: >= 1");
  }
  if (threads < 1) {
    throw std::invalid_argument("EvaluationOptions::threads = " + std::to_string(threads) +
                                "; violated constraint: >= 1");
  }
  features.Validate();
  metrics.Validate();
}

const PredictorCurves* EvaluationResult::Find(const std::string& name) const {
  for (const auto& p : predictors) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

namespace {

// The predictors of one evaluation: the baselines, then the models. Each recording gets a set of
// its own (they carry per-goal state).
std::vector<std::unique_ptr<FeaturePredictor>> MakePredictors(const std::vector<NamedModel>& models,
                                                              const EvaluationOptions& options) {
  std::vector<std::unique_ptr<FeaturePredictor>> predictors;
  if (options.baselines) {
    for (int f = 0; f < kNumFeatures; ++f) {
      predictors.push_back(std::make_unique<SingleCuePredictor>(f, options.features));
    }
  }
  for (const NamedModel& m : models) {
    predictors.push_back(
        std::make_unique<LstmEnsemblePredictor>(m.model, m.name, options.features));
  }
  return predictors;
}

// The segment metrics' accumulators of one predictor (see PredictorCurves).
struct MetricsParts {
  SegmentMetricsAccumulator objects;
  SegmentMetricsAccumulator macro;
};

MetricsParts MakeMetricsParts(const Predictor& predictor, const SegmentMetricsOptions& options) {
  const bool p = predictor.scores_are_probabilities();
  return {SegmentMetricsAccumulator(p ? ConfidenceKind::kPerClass : ConfidenceKind::kNone, options),
          SegmentMetricsAccumulator(p ? ConfidenceKind::kAnswer : ConfidenceKind::kNone, options)};
}

// What one recording contributes; merged into the result in recording order.
struct RecordingEvaluation {
  std::vector<PredictorCurves> curves;
  std::vector<MetricsParts> metrics;  // per predictor
  Eigen::VectorXi segments_per_offset;
  FeatureCorrelationAccumulator correlation;
  bool skipped = false;  // no gaze
  int segments = 0;
  long long frames = 0;
  int skipped_frames = 0;
  int invalid_gaze_frames = 0;
};

RecordingEvaluation EvaluateRecording(const FrameSource& source,
                                      const std::vector<NamedModel>& models,
                                      const EvaluationOptions& options) {
  RecordingEvaluation out;
  if (!source.has_gaze()) {
    out.skipped = true;
    return out;
  }
  const std::vector<PickSegment> picks = FindPicks(source);
  if (picks.empty()) return out;
  const std::vector<std::unique_ptr<FeaturePredictor>> predictors = MakePredictors(models, options);
  const int horizon = options.horizon_frames;
  for (const auto& p : predictors) {
    out.curves.push_back({p->name(), AccuracyCurve(horizon), AccuracyCurve(horizon), {}, {}});
    out.metrics.push_back(MakeMetricsParts(*p, options.metrics));
  }
  out.segments_per_offset.setZero(horizon);
  // One scratch tick per predictor and question, sized once (no allocation per frame).
  std::vector<MetricTick> object_ticks(predictors.size()), macro_ticks(predictors.size());

  // The baselines and the correlations use options.features; a model's predictor takes the ray
  // distance it was trained with (LstmEnsemblePredictor), so the models of the other rule get
  // the features of a second extractor.
  FeatureOptions other_options = options.features;
  other_options.ray_distance = options.features.ray_distance == RayDistance::kLine
                                   ? RayDistance::kHalfLine
                                   : RayDistance::kLine;
  FeatureExtractor extractor(options.features), other_extractor(other_options);
  std::vector<char> uses_other(predictors.size());
  for (size_t k = 0; k < predictors.size(); ++k) {
    uses_other[k] =
        predictors[k]->extractor().options().ray_distance != options.features.ray_distance;
  }
  const bool any_other = std::find(uses_other.begin(), uses_other.end(), 1) != uses_other.end();
  Frame frame = MakeFrame(source.goals());
  const int goals = source.goals().size();
  for (const PickSegment& pick : picks) {
    extractor.Reset(goals);
    if (any_other) other_extractor.Reset(goals);
    for (auto& p : predictors) p->ResetGoals(goals);
    for (MetricsParts& m : out.metrics) {
      m.objects.BeginSegment(pick.goal);
      m.macro.BeginSegment(pick.location);
    }
    const int first_scored = pick.grasp - horizon;
    for (int f = pick.start; f < pick.grasp; ++f) {
      source.ReadFrame(f, &frame);
      ++out.frames;
      extractor.Update(frame);
      if (any_other) other_extractor.Update(frame);
      const FeatureMatrix& raw = extractor.features();
      out.correlation.Add(raw);
      for (size_t k = 0; k < predictors.size(); ++k) {
        predictors[k]->Observe(uses_other[k] ? other_extractor.features() : raw);
      }
      if (f < first_scored) continue;
      const int index = f - first_scored;
      ++out.segments_per_offset(index);
      for (size_t k = 0; k < predictors.size(); ++k) {
        const int predicted = predictors[k]->PredictedGoal();
        const int location = frame.goal_location(predicted);
        out.curves[k].objects.Add(index, predicted == pick.goal);
        out.curves[k].macro.Add(index, location == pick.location);
        MetricTick& object_tick = object_ticks[k];
        MetricTick& macro_tick = macro_ticks[k];
        object_tick.frames_before_grasp = macro_tick.frames_before_grasp = pick.grasp - f;
        object_tick.predicted = predicted;
        macro_tick.predicted = location;
        if (predictors[k]->scores_are_probabilities()) {
          object_tick.probabilities = predictors[k]->scores();
          macro_tick.confidence = predictors[k]->scores()(predicted);
        }
        out.metrics[k].objects.AddTick(object_tick);
        out.metrics[k].macro.AddTick(macro_tick);
      }
    }
    for (MetricsParts& m : out.metrics) {
      m.objects.EndSegment();
      m.macro.EndSegment();
    }
    ++out.segments;
  }
  out.skipped_frames = extractor.skipped_frames();
  out.invalid_gaze_frames = extractor.invalid_gaze_frames();
  return out;
}

}  // namespace

EvaluationResult Evaluate(const FrameSourceSet& sources, const std::vector<NamedModel>& models,
                          const EvaluationOptions& options, const EvaluationProgress& progress) {
  options.Validate();
  if (sources.size() == 0) {
    throw std::invalid_argument(
        "evaluation: the test split is empty; hint: check --data and --participants");
  }
  const std::vector<std::unique_ptr<FeaturePredictor>> predictors = MakePredictors(models, options);
  if (predictors.empty()) {
    throw std::invalid_argument("evaluation: no predictor; hint: enable baselines or give models");
  }
  std::set<std::string> names;
  for (const auto& p : predictors) {
    if (!names.insert(p->name()).second) {
      throw std::invalid_argument("evaluation: two predictors named '" + p->name() +
                                  "'; hint: give each model its own name");
    }
  }

  EvaluationResult result;
  const int horizon = options.horizon_frames;
  for (const auto& p : predictors) {
    result.predictors.push_back(
        {p->name(), AccuracyCurve(horizon), AccuracyCurve(horizon), {}, {}});
  }
  result.segments_per_offset.setZero(horizon);

  // One recording per thread at a time. The curves and counters are integer sums (any order);
  // the correlation sums and the segment metrics (sums of probabilities, per-segment times) are
  // kept per recording and merged in recording order.
  const int count = sources.size();
  std::vector<FeatureCorrelationAccumulator> correlations(count);
  std::vector<std::vector<MetricsParts>> metrics(count);
  std::mutex mutex;
  internal::ForEachRecording(
      count, options.threads,
      [&](int k) {
        RecordingEvaluation part;
        {
          const std::shared_ptr<const FrameSource> source = sources.Open(k);
          if (source == nullptr) {
            throw std::invalid_argument("evaluation: null FrameSource in the split");
          }
          part = EvaluateRecording(*source, models, options);
        }
        correlations[k] = part.correlation;
        metrics[k] = std::move(part.metrics);
        const std::lock_guard lock(mutex);
        if (part.skipped) ++result.skipped_recordings;
        if (part.segments == 0) return;
        ++result.recordings;
        result.segments += part.segments;
        result.frames += part.frames;
        result.skipped_frames += part.skipped_frames;
        result.invalid_gaze_frames += part.invalid_gaze_frames;
        result.segments_per_offset += part.segments_per_offset;
        for (size_t p = 0; p < part.curves.size(); ++p) {
          result.predictors[p].objects.Merge(part.curves[p].objects);
          result.predictors[p].macro.Merge(part.curves[p].macro);
        }
      },
      [&](int done) {
        if (progress) progress(done, count);
      });
  if (result.segments == 0) {
    throw std::invalid_argument("evaluation: no pick segment in " + std::to_string(count) +
                                " recordings (" + std::to_string(result.skipped_recordings) +
                                " without gaze); hint: the recordings need segmentations with "
                                "null segments followed by goal objects");
  }
  std::vector<MetricsParts> merged;
  for (const auto& p : predictors) merged.push_back(MakeMetricsParts(*p, options.metrics));
  for (const std::vector<MetricsParts>& part : metrics) {
    for (size_t p = 0; p < part.size(); ++p) {
      merged[p].objects.Merge(part[p].objects);
      merged[p].macro.Merge(part[p].macro);
    }
  }
  for (size_t p = 0; p < merged.size(); ++p) {
    result.predictors[p].objects_metrics = merged[p].objects.Metrics();
    result.predictors[p].macro_metrics = merged[p].macro.Metrics();
  }
  FeatureCorrelationAccumulator correlation;
  for (const FeatureCorrelationAccumulator& c : correlations) correlation.Merge(c);
  result.correlation = correlation.count() >= 2
                           ? correlation.Correlation()
                           : Eigen::MatrixXd::Identity(kNumFeatures, kNumFeatures);
  return result;
}

EvaluationResult Evaluate(const std::vector<const FrameSource*>& sources,
                          const std::vector<NamedModel>& models, const EvaluationOptions& options,
                          const EvaluationProgress& progress) {
  return Evaluate(FrameSourceList(sources), models, options, progress);
}

std::string FormatAucTable(const EvaluationResult& result) {
  size_t width = 9;
  for (const auto& p : result.predictors) width = std::max(width, p.name.size());
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-*s  %10s  %10s  %9s  %6s  %6s  %6s\n",
                static_cast<int>(width), "predictor", "AUC object", "AUC macro", "stays [s]",
                "at end", "Brier", "ECE");
  out << line;
  out << std::string(width + 61, '-') << "\n";
  auto number = [](std::optional<double> v, const char* format) {
    char text[32] = "-";
    if (v) std::snprintf(text, sizeof(text), format, *v);
    return std::string(text);
  };
  for (const auto& p : result.predictors) {
    const SegmentMetrics& m = p.objects_metrics;
    std::optional<double> median, at_end, brier, ece;
    if (m.stays_right) median = m.stays_right->median;
    if (m.segments > 0) at_end = 100.0 * m.right_at_last_tick / m.segments;
    if (m.calibration) {
      brier = m.calibration->brier;
      ece = m.calibration->ece;
    }
    std::snprintf(line, sizeof(line), "%-*s  %10.2f  %10.2f  %9s  %6s  %6s  %6s\n",
                  static_cast<int>(width), p.name.c_str(), p.objects.Auc(), p.macro.Auc(),
                  number(median, "%.2f").c_str(), number(at_end, "%.0f%%").c_str(),
                  number(brier, "%.3f").c_str(), number(ece, "%.3f").c_str());
    out << line;
  }
  const int horizon = static_cast<int>(result.segments_per_offset.size());
  out << result.segments << " pick segments in " << result.recordings << " recordings";
  if (horizon > 0) {
    out << "; " << result.segments_per_offset(0) << " cover the full " << horizon
        << " frames; max AUC " << horizon;
  }
  out << "\n";
  out << "objects: stays = median time before the grasp from which the answer stays right (of\n"
         "  the segments right at the end); at end = share right at the last frame; Brier, ECE =\n"
         "  calibration of the per-goal probabilities (models only)\n";
  return out.str();
}

std::vector<int> ParseParticipants(const std::string& text) {
  constexpr int kMaxParticipant = 9999;  // docs/reliability.md, "Limits"
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  auto bad = [&](const std::string& why) {
    throw std::invalid_argument("participants '" + text + "': " + why +
                                "; hint: write e.g. 1,2,4,5 or 1-7");
  };
  auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) {
      bad("'" + s + "' is not a number");
    }
    // Checked before any conversion or loop: 2147483646-2147483647 looped until bad_alloc.
    const std::string digits = s.substr(std::min(s.find_first_not_of('0'), s.size()));
    if (digits.size() > 4 || (digits.empty() ? 0 : std::stoi(digits)) > kMaxParticipant) {
      bad("participant " + s + " is beyond the limit of " + std::to_string(kMaxParticipant));
    }
    const int v = digits.empty() ? 0 : std::stoi(digits);
    if (v < 1) bad("participant numbers start at 1");
    return v;
  };
  while (std::getline(ss, item, ',')) {
    const size_t dash = item.find('-');
    if (dash == std::string::npos) {
      out.push_back(number(item));
    } else {
      const int a = number(item.substr(0, dash));
      const int b = number(item.substr(dash + 1));
      if (b < a) bad("range " + item + " is reversed");
      for (int v = a; v <= b; ++v) out.push_back(v);
    }
  }
  if (out.empty()) bad("no participant");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<const FrameSource*> SelectParticipants(const std::vector<const FrameSource*>& sources,
                                                   const std::vector<int>& participants) {
  std::vector<const FrameSource*> out;
  for (int p : participants) {
    bool found = false;
    for (const FrameSource* s : sources) {
      if (s != nullptr && s->participant() == p) {
        out.push_back(s);
        found = true;
      }
    }
    if (!found) {
      throw std::invalid_argument("participant " + std::to_string(p) + " has no recording among " +
                                  std::to_string(sources.size()) +
                                  "; hint: check --data and --participants");
    }
  }
  return out;
}

std::vector<SegmentPrediction> PredictSegments(const FrameSource& source,
                                               std::shared_ptr<const LstmModel> model,
                                               const FeatureOptions& options) {
  LstmEnsemblePredictor predictor(std::move(model), "", options);
  std::vector<SegmentPrediction> out;
  Frame frame = MakeFrame(source.goals());
  for (const PickSegment& pick : FindPicks(source)) {
    SegmentPrediction seg;
    seg.pick = pick;
    predictor.Reset(source.goals());
    for (int f = pick.start; f < pick.grasp; ++f) {
      source.ReadFrame(f, &frame);
      predictor.Update(frame);
      if (!predictor.sampled()) continue;
      seg.ticks.push_back({f, predictor.scores(), predictor.PredictedGoal(), predictor.inputs()});
    }
    out.push_back(std::move(seg));
  }
  return out;
}

}  // namespace intentsim::predictor
