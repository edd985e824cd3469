// `intentsim evaluate --data DIR --participants 6,7 [--models A.h5 ...] --json OUT`: every
// single-cue baseline and the given models on the test participants' pick segments: accuracy
// curves, AUC and the segment metrics (predictor/metrics.h) for objects and macro locations, the
// feature correlations, a table on stdout.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "evaluation_json.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/render/evaluation_plots.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"
#include "progress.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

struct EvaluateOptions {
  std::string data;
  std::string participants = "6,7";
  std::vector<std::string> models;
  std::string json_out;
  std::string plots_dir;
  std::string ray_distance = "line";
  int threads = 1;
  bool force = false;
};

int RunEvaluate(const EvaluateOptions& o) {
  // Before the work: existing outputs or unwritable folders would otherwise fail at the end.
  CheckOutputFile("--json", o.json_out, o.force, CommandInputs(o.data, o.models));
  if (!o.plots_dir.empty()) CheckOutputFolder("--plots", o.plots_dir, o.force);
  AcceptInterrupts();
  std::vector<predictor::NamedModel> models;
  for (const std::string& path : o.models) {
    auto model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(path));
    models.push_back({std::filesystem::path(path).stem().string(), model});
  }
  // Recordings are read one per thread when their turn comes, not all up front.
  const sim::RecordingFiles split(o.data, predictor::ParseParticipants(o.participants));

  ProgressLine line;
  auto progress = [&](int done, int total) {
    ThrowIfInterrupted();
    const int percent = 100 * done / total;
    line.Update(percent, "intentsim evaluate: " + std::to_string(done) + "/" +
                             std::to_string(total) + " recordings' pick segments (" +
                             std::to_string(percent) + "%)");
  };
  predictor::EvaluationOptions options;
  options.features.ray_distance = predictor::ParseRayDistance(o.ray_distance);
  options.threads = o.threads;
  const predictor::EvaluationResult result = predictor::Evaluate(split, models, options, progress);

  ThrowIfInterrupted();
  json results = EvaluationJson(result);
  results["ray_distance"] = predictor::RayDistanceName(options.features.ray_distance);
  const std::string text = results.dump(2) + "\n";
  if (o.plots_dir.empty()) {
    WriteTextFile(o.json_out, text);
  } else {
    // The plots go to a temporary folder, then the results file, then the plots move into
    // place: a failure in either leaves neither.
    const auto plots = render::EvaluationPlots(result, "participants " + o.participants);
    const auto written = WriteFolderAtomically(o.plots_dir, [&](const std::string& tmp) {
      render::WritePaperPlots(plots, tmp);
      WriteTextFile(o.json_out, text);
    });
    std::cout << "wrote " << written.size() << " plot files (PNG + CSV) into " << o.plots_dir
              << "\n";
  }
  std::cout << predictor::FormatAucTable(result);
  std::cout << "wrote " << o.json_out << "\n";
  return 0;
}

const CommandRegistration kEvaluate(
    40, "evaluate",
    "Baselines and models on the test participants: accuracy curves, AUC and segment metrics "
    "(objects, macro)",
    [](CLI::App* sub) {
      auto o = std::make_shared<EvaluateOptions>();
      sub->add_option("--data", o->data, "directory of recordings (pP_S_*.hdf5)")->required();
      sub->add_option("--participants", o->participants, "test participants, e.g. 6,7")
          ->capture_default_str();
      sub->add_option("--models", o->models,
                      "model files from `intentsim train`, separated by spaces or commas "
                      "(reported by file name)")
          ->delimiter(',');
      sub->add_option("--json", o->json_out, "results file to write (JSON)")->required();
      sub->add_option("--plots", o->plots_dir,
                      "also write the paper's figures and the models' reliability diagram (PNG + "
                      "CSV) into this directory");
      AddRayDistanceOption(sub, &o->ray_distance,
                           "(the baselines; a model keeps the one it was trained with)");
      sub->add_option("--threads", o->threads,
                      "recordings evaluated in parallel (one in memory per thread; the results "
                      "are the same for every value)")
          ->capture_default_str()
          ->check(AtLeast(1));
      sub->add_flag("--force", o->force,
                    "overwrite --json, and the plot files in --plots, when they exist");
      return [o] { return RunEvaluate(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
