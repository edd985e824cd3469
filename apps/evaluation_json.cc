#include "evaluation_json.h"

#include <optional>

#include "intentsim/predictor/features.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

json Curve(const predictor::AccuracyCurve& c) {
  const Eigen::VectorXd acc = c.Accuracy();
  return {{"auc", c.Auc()}, {"accuracy", std::vector<double>(acc.begin(), acc.end())}};
}

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json Share(int count, int total) {
  return {{"segments", count},
          {"share", total > 0 ? json(static_cast<double>(count) / total) : json(nullptr)}};
}

// The segment metrics of one predictor beside its curve, only the fields its kind has.
void AddMetrics(const predictor::SegmentMetrics& m, json* j) {
  (*j)["confidence"] = predictor::ConfidenceKindName(m.kind);
  (*j)["segments"] = m.segments;
  (*j)["ticks"] = m.ticks;
  (*j)["right_at_least_once"] = Share(m.right_at_least_once, m.segments);
  (*j)["right_at_last_tick"] = Share(m.right_at_last_tick, m.segments);
  json stays = {{"segments", m.stays_right_sec.size()}};
  stays["q1"] = m.stays_right ? json(m.stays_right->q1) : json(nullptr);
  stays["median"] = m.stays_right ? json(m.stays_right->median) : json(nullptr);
  stays["q3"] = m.stays_right ? json(m.stays_right->q3) : json(nullptr);
  (*j)["stays_right_sec"] = stays;
  if (m.kind != predictor::ConfidenceKind::kNone) {
    json curve = json::array();
    for (const predictor::ThresholdPoint& p : m.threshold_curve) {
      curve.push_back({{"threshold", p.threshold},
                       {"answered", p.answered},
                       {"correct", p.correct},
                       {"coverage", p.coverage},
                       {"accuracy", Optional(p.accuracy)}});
    }
    (*j)["threshold_curve"] = curve;
  }
  if (m.calibration) {
    json bins = json::array();
    for (const predictor::ReliabilityBin& b : m.calibration->bins) {
      bins.push_back({{"lower", b.lower},
                      {"upper", b.upper},
                      {"ticks", b.ticks},
                      {"mean_confidence", Optional(b.mean_confidence)},
                      {"accuracy", Optional(b.accuracy)}});
    }
    (*j)["calibration"] = {{"ticks", m.calibration->ticks},
                           {"brier", m.calibration->brier},
                           {"ece", m.calibration->ece},
                           {"bins", bins}};
  }
}

}  // namespace

json EvaluationJson(const predictor::EvaluationResult& r) {
  json j;
  j["objects"] = json::object();
  j["macro"] = json::object();
  for (const auto& p : r.predictors) {
    j["objects"][p.name] = Curve(p.objects);
    AddMetrics(p.objects_metrics, &j["objects"][p.name]);
    j["macro"][p.name] = Curve(p.macro);
    AddMetrics(p.macro_metrics, &j["macro"][p.name]);
  }
  j["segments"] = {
      {"total", r.segments},
      {"per_offset", std::vector<int>(r.segments_per_offset.begin(), r.segments_per_offset.end())}};
  j["horizon_frames"] = r.segments_per_offset.size();
  j["recordings"] = r.recordings;
  j["skipped_recordings_without_gaze"] = r.skipped_recordings;
  j["frames"] = r.frames;
  j["skipped_frames"] = r.skipped_frames;
  j["invalid_gaze_frames"] = r.invalid_gaze_frames;
  json corr = json::array();
  for (int a = 0; a < r.correlation.rows(); ++a) {
    std::vector<double> row(r.correlation.cols());
    for (int b = 0; b < r.correlation.cols(); ++b) row[b] = r.correlation(a, b);
    corr.push_back(row);
  }
  j["feature_correlation"] = {{"features", predictor::AllFeatureNames()}, {"matrix", corr}};
  return j;
}

}  // namespace intentsim::apps
