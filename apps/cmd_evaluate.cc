// `intentsim evaluate --data DIR --participants 6,7 [--models A.h5 ...] --json OUT`: every
// single-cue baseline and the given models on the test participants' pick segments: accuracy
// curves and AUC for objects and macro locations, the feature correlations, a table on stdout.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/render/evaluation_plots.h"
#include "intentsim/sim/recording.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

struct EvaluateOptions {
  std::string data;
  std::string participants = "6,7";
  std::vector<std::string> models;
  std::string json_out;
  std::string plots_dir;
};

json Curve(const predictor::AccuracyCurve& c) {
  const Eigen::VectorXd acc = c.Accuracy();
  return {{"auc", c.Auc()}, {"accuracy", std::vector<double>(acc.begin(), acc.end())}};
}

json ResultJson(const predictor::EvaluationResult& r) {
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

int RunEvaluate(const EvaluateOptions& o) {
  std::vector<predictor::NamedModel> models;
  for (const std::string& path : o.models) {
    auto model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(path));
    models.push_back({std::filesystem::path(path).stem().string(), model});
  }
  const auto sources = sim::OpenParticipants(o.data, predictor::ParseParticipants(o.participants));
  std::vector<const predictor::FrameSource*> split;
  for (const auto& s : sources) split.push_back(s.get());

  int last_percent = -1;
  auto progress = [&](int done, int total) {
    const int percent = 100 * done / total;
    if (percent == last_percent) return;
    last_percent = percent;
    std::cerr << "\rintentsim evaluate: " << done << "/" << total << " pick segments (" << percent
              << "%)" << (done == total ? "\n" : "") << std::flush;
  };
  const predictor::EvaluationResult result = predictor::Evaluate(split, models, {}, progress);

  std::ofstream out(o.json_out);
  if (!out) {
    throw std::runtime_error("cannot write " + o.json_out +
                             "; hint: check that the directory exists and is writable");
  }
  out << ResultJson(result).dump(2) << "\n";
  if (!out) throw std::runtime_error("writing " + o.json_out + " failed");
  std::cout << predictor::FormatAucTable(result);
  std::cout << "wrote " << o.json_out << "\n";
  if (!o.plots_dir.empty()) {
    const auto written = render::WritePaperPlots(
        render::EvaluationPlots(result, "participants " + o.participants), o.plots_dir);
    std::cout << "wrote " << written.size() << " plot files (PNG + CSV) into " << o.plots_dir
              << "\n";
  }
  return 0;
}

const CommandRegistration kEvaluate(
    40, "evaluate",
    "Baselines and models on the test participants: accuracy curves and AUC (objects, macro)",
    [](CLI::App* sub) {
      auto o = std::make_shared<EvaluateOptions>();
      sub->add_option("--data", o->data, "directory of recordings (pP_S_*.hdf5)")->required();
      sub->add_option("--participants", o->participants, "test participants, e.g. 6,7")
          ->capture_default_str();
      sub->add_option("--models", o->models,
                      "model files from `intentsim train` (reported by file name)");
      sub->add_option("--json", o->json_out, "results file to write (JSON)")->required();
      sub->add_option("--plots", o->plots_dir,
                      "also write the paper's figures (PNG + CSV) into this directory");
      return [o] { return RunEvaluate(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
