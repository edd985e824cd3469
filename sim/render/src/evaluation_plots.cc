#include "intentsim/render/evaluation_plots.h"

#include <algorithm>
#include <stdexcept>

#include "intentsim/predictor/features.h"

namespace intentsim::render {
namespace {

using predictor::PredictorCurves;

AccuracyCurve ToCurve(const std::string& name, const predictor::AccuracyCurve& c) {
  const Eigen::VectorXd acc = c.Accuracy();
  return {name, c.Auc(), std::vector<double>(acc.begin(), acc.end())};
}

AccuracyFigure Figure(const std::string& title, const predictor::EvaluationResult& r) {
  AccuracyFigure f;
  f.title = title;
  f.start_sec = -static_cast<double>(r.segments_per_offset.size()) / predictor::kMoGazeFps;
  return f;
}

bool IsBaseline(const std::string& name) {
  const auto& names = predictor::FeatureNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The `n` baselines with the highest object AUC among those `keep` accepts, best first.
std::vector<const PredictorCurves*> BestBaselines(const predictor::EvaluationResult& r, size_t n,
                                                  bool (*keep)(const std::string&)) {
  std::vector<const PredictorCurves*> b;
  for (const auto& p : r.predictors) {
    if (IsBaseline(p.name) && keep(p.name)) b.push_back(&p);
  }
  std::stable_sort(b.begin(), b.end(), [](const PredictorCurves* x, const PredictorCurves* y) {
    return x->objects.Auc() > y->objects.Auc();
  });
  if (b.size() > n) b.resize(n);
  return b;
}

// The reliability curve of a predictor's object probabilities (its metrics have calibration).
ReliabilityCurve ToReliability(const std::string& name, const predictor::Calibration& c) {
  ReliabilityCurve curve;
  curve.name = name;
  curve.ece = c.ece;
  for (const predictor::ReliabilityBin& b : c.bins) {
    curve.ticks.push_back(b.ticks);
    curve.mean_confidence.push_back(b.mean_confidence.value_or(0.0));
    curve.accuracy.push_back(b.accuracy.value_or(0.0));
  }
  return curve;
}

bool Any(const std::string&) { return true; }
bool WithoutGaze(const std::string& name) { return name.find("gaze") == std::string::npos; }

}  // namespace

PaperPlots EvaluationPlots(const predictor::EvaluationResult& r, const std::string& split) {
  PaperPlots plots;
  AccuracyFigure baselines = Figure("Single-cue baselines, objects (" + split + ")", r);
  AccuracyFigure objects = Figure("Object prediction (" + split + ")", r);
  AccuracyFigure macro = Figure("Macro-location prediction (" + split + ")", r);
  AccuracyFigure nogaze = Figure("Without gaze, objects (" + split + ")", r);
  for (const auto* p : BestBaselines(r, 3, Any))
    objects.curves.push_back(ToCurve(p->name, p->objects));
  for (const auto* p : BestBaselines(r, 2, WithoutGaze)) {
    nogaze.curves.push_back(ToCurve(p->name, p->objects));
  }
  bool has_nogaze_model = false;
  for (const auto& p : r.predictors) {
    if (IsBaseline(p.name)) {
      baselines.curves.push_back(ToCurve(p.name, p.objects));
      if (p.name == "gaze") macro.curves.push_back(ToCurve(p.name, p.macro));
      continue;
    }
    objects.curves.push_back(ToCurve(p.name, p.objects));
    macro.curves.push_back(ToCurve(p.name, p.macro));
    if (p.name.find("nogaze") != std::string::npos) {
      nogaze.curves.push_back(ToCurve(p.name, p.objects));
      has_nogaze_model = true;
    }
  }
  if (!baselines.curves.empty()) plots.accuracy.emplace_back("baselines", baselines);
  if (!objects.curves.empty()) plots.accuracy.emplace_back("objects", objects);
  if (!macro.curves.empty()) plots.accuracy.emplace_back("macro", macro);
  if (has_nogaze_model) plots.accuracy.emplace_back("nogaze", nogaze);
  ReliabilityFigure reliability;
  reliability.title = "Calibration, objects (" + split + ")";
  for (const auto& p : r.predictors) {
    const auto& calibration = p.objects_metrics.calibration;
    if (!calibration) continue;
    if (reliability.bin_edges.empty()) {
      for (const predictor::ReliabilityBin& b : calibration->bins) {
        reliability.bin_edges.push_back(b.lower);
      }
      if (!calibration->bins.empty())
        reliability.bin_edges.push_back(calibration->bins.back().upper);
    }
    reliability.curves.push_back(ToReliability(p.name, *calibration));
  }
  if (!reliability.curves.empty()) plots.reliability.emplace_back("reliability", reliability);
  if (r.correlation.size() > 0) {
    CorrelationFigure c;
    c.title = "Feature correlation (" + split + ")";
    c.names = predictor::AllFeatureNames();
    c.correlation = r.correlation;
    plots.correlation.emplace_back("feature_correlation", c);
  }
  return plots;
}

SegmentFigure SegmentPlot(const predictor::SegmentPrediction& prediction,
                          const predictor::GoalSet& goals, const predictor::LstmModel& model,
                          const std::string& feature, const std::string& title, double fps) {
  const auto it = std::find(model.feature_names.begin(), model.feature_names.end(), feature);
  if (it == model.feature_names.end()) {
    throw std::invalid_argument("SegmentPlot: the model has no input '" + feature +
                                "'; hint: pick one of its features");
  }
  if (prediction.ticks.empty()) {
    throw std::invalid_argument("SegmentPlot: segment ending at frame " +
                                std::to_string(prediction.pick.grasp) + " has no model tick");
  }
  const int row = static_cast<int>(it - model.feature_names.begin());
  SegmentFigure f;
  f.title = title;
  f.feature_name = feature + " (normalised)";
  f.score_name = "score";
  for (const auto& t : prediction.ticks) {
    f.times_sec.push_back((t.frame - prediction.pick.grasp) / fps);
  }
  for (int g = 0; g < goals.size(); ++g) {
    GoalSeries s;
    s.name = goals.names[g];
    s.grasped = g == prediction.pick.goal;
    for (const auto& t : prediction.ticks) {
      s.feature.push_back(t.inputs(row, g));
      s.score.push_back(t.scores[g]);
    }
    f.goals.push_back(std::move(s));
  }
  return f;
}

}  // namespace intentsim::render
