#include "evaluation_json.h"

#include "intentsim/predictor/features.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

json Curve(const predictor::AccuracyCurve& c) {
  const Eigen::VectorXd acc = c.Accuracy();
  return {{"auc", c.Auc()}, {"accuracy", std::vector<double>(acc.begin(), acc.end())}};
}

}  // namespace

json EvaluationJson(const predictor::EvaluationResult& r) {
  json j;
  j["objects"] = json::object();
  j["macro"] = json::object();
  for (const auto& p : r.predictors) {
    j["objects"][p.name] = Curve(p.objects);
    j["macro"][p.name] = Curve(p.macro);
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
