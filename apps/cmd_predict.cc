// `intentsim predict --model MODEL.h5 --data DIR --recording pP_S --json OUT`: the model's
// per-tick scores per goal for each pick segment of one recording, with the inputs it used.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

struct PredictOptions {
  std::string model;
  std::string data;
  std::string recording;
  std::string json_out;
  bool force = false;
};

int RunPredict(const PredictOptions& o) {
  CheckOutputFile("--json", o.json_out, o.force, CommandInputs(o.data, {o.model}));
  auto model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(o.model));
  const std::string prefix = (std::filesystem::path(o.data) / o.recording).string();
  // A window of frames in memory at a time, not the whole recording.
  auto source = std::make_unique<sim::StreamedRecordingSource>(prefix);
  const auto segments = predictor::PredictSegments(*source, model);

  json j;
  j["recording"] = source->name();
  j["model"] = {{"file", o.model},
                {"variant", predictor::VariantName(model->variant)},
                {"features", model->feature_names},
                {"window", model->window_samples},
                {"sample_step", model->sample_step_frames},
                {"ray_distance", predictor::RayDistanceName(model->ray_distance)}};
  j["goals"] = source->goals().names;
  j["locations"] = source->goals().locations;
  j["segments"] = json::array();
  for (const auto& seg : segments) {
    json s = {{"start", seg.pick.start},
              {"grasp", seg.pick.grasp},
              {"goal", seg.pick.goal},
              {"location", seg.pick.location}};
    s["ticks"] = json::array();
    for (const auto& t : seg.ticks) {
      json inputs = json::object();
      for (int k = 0; k < t.inputs.rows(); ++k) {
        std::vector<double> row(t.inputs.cols());
        for (int g = 0; g < t.inputs.cols(); ++g) row[g] = t.inputs(k, g);
        inputs[model->feature_names[k]] = row;
      }
      s["ticks"].push_back({{"frame", t.frame},
                            {"scores", std::vector<double>(t.scores.begin(), t.scores.end())},
                            {"predicted", t.predicted_goal},
                            {"inputs", inputs}});
    }
    j["segments"].push_back(s);
  }
  WriteTextFile(o.json_out, j.dump(2) + "\n");
  std::cout << source->name() << ": " << segments.size() << " pick segments, wrote " << o.json_out
            << "\n";
  return 0;
}

const CommandRegistration kPredict(
    50, "predict", "Per-tick goal scores of a model over each pick segment of one recording",
    [](CLI::App* sub) {
      auto o = std::make_shared<PredictOptions>();
      sub->add_option("--model", o->model, "model file from `intentsim train`")->required();
      sub->add_option("--data", o->data, "directory of recordings")->required();
      sub->add_option("--recording", o->recording, "recording name, e.g. p6_1")->required();
      sub->add_option("--json", o->json_out, "output file (JSON)")->required();
      sub->add_flag("--force", o->force, "overwrite --json when it exists");
      return [o] { return RunPredict(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
