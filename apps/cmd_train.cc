// `intentsim train --data DIR --participants 1,2,4,5 --variant NAME --out MODEL.h5`: trains one
// predictor variant on the pick segments of the training participants and saves it as HDF5.
#include <algorithm>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/training.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"
#include "progress.h"

namespace intentsim::apps {
namespace {

struct TrainCommandOptions {
  std::string data;
  std::string participants = "1,2,4,5";
  std::string variant = "lstm-buff";
  std::string out;
  bool force = false;
  std::string features;  // comma-separated; empty = the variant's
  std::string ray_distance = "line";
  int hidden = 0;
  int epochs = 5;
  int batch_size = 5;
  double learning_rate = 1e-3;
  std::uint64_t seed = 1;
  int threads = 1;
};

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int RunTrain(const TrainCommandOptions& o) {
  predictor::TrainOptions options;
  options.variant = predictor::ParseVariant(o.variant);
  options.features = SplitComma(o.features);
  options.feature_options.ray_distance = predictor::ParseRayDistance(o.ray_distance);
  options.hidden_size = o.hidden;
  options.lstm.epochs = o.epochs;
  options.lstm.batch_size = o.batch_size;
  options.lstm.adam.learning_rate = o.learning_rate;
  options.lstm.seed = o.seed;
  options.threads = o.threads;
  options.Validate();
  // Before the work: an existing model or an unwritable folder would otherwise fail at the end.
  CheckOutputFile("--out", o.out, o.force, CommandInputs(o.data));
  AcceptInterrupts();

  // Recordings are read one per thread when their turn comes; only their samples stay.
  const sim::RecordingFiles split(o.data, predictor::ParseParticipants(o.participants));
  std::cerr << "intentsim train: " << o.variant << " on " << split.size()
            << " recordings of participants " << o.participants << "\n";

  ProgressLine line;
  auto progress = [&](const predictor::TrainProgress& p) {
    ThrowIfInterrupted();
    const int percent =
        static_cast<int>(100.0 * ((p.epoch - 1) * static_cast<double>(p.batches) + p.batch) /
                         (static_cast<double>(p.epochs) * p.batches));
    std::ostringstream text;
    text << "intentsim train: epoch " << p.epoch << "/" << p.epochs << " batch " << p.batch << "/"
         << p.batches << " loss " << p.mean_loss << " (" << percent << "%)";
    // Each epoch's last batch stays as a line of its own: the loss per epoch.
    if (p.batch == p.batches) {
      line.Milestone(text.str());
    } else {
      line.Update(percent, text.str());
    }
  };
  predictor::TrainSummary summary;
  const predictor::LstmModel model = predictor::TrainModel(split, options, &summary, progress);
  ThrowIfInterrupted();
  WriteFileAtomically(o.out, [&](const std::string& tmp) { predictor::SaveModel(model, tmp); });

  std::cout << "trained " << predictor::VariantName(model.variant) << " (" << model.input_size()
            << " features, " << model.weights.hidden_size() << " hidden units, window "
            << model.window_samples << ") on " << summary.segments << " pick segments from "
            << summary.recordings << " recordings (" << summary.skipped_recordings
            << " without gaze skipped), " << summary.sequences << " sequences, "
            << summary.skipped_frames << " non-finite frames held, " << summary.invalid_gaze_frames
            << " invalid gaze frames\n";
  std::cout << "epoch loss:";
  for (double l : summary.lstm.epoch_loss) std::cout << " " << l;
  std::cout << "\n";
  if (model.thresholds) {
    std::cout << "thresholds: score " << model.thresholds->score_threshold << ", gaze "
              << model.thresholds->gaze_threshold_m << " m (training AUC " << summary.threshold_auc
              << ")\n";
  }
  std::cout << "wrote " << o.out << "\n";
  return 0;
}

const CommandRegistration kTrain(
    30, "train", "Train one predictor variant on the training participants' pick segments",
    [](CLI::App* sub) {
      auto o = std::make_shared<TrainCommandOptions>();
      sub->add_option("--data", o->data, "directory of recordings (pP_S_*.hdf5)")->required();
      sub->add_option("--participants", o->participants, "training participants, e.g. 1,2,4,5")
          ->capture_default_str();
      sub->add_option("--variant", o->variant,
                      "lstm, lstm-select, lstm-buff, lstm-nogaze or enhanced")
          ->capture_default_str();
      sub->add_option("--out", o->out, "model file to write (HDF5)")->required();
      sub->add_flag("--force", o->force, "overwrite --out when it exists");
      sub->add_option("--features", o->features,
                      "comma-separated input features (default: the variant's)");
      AddRayDistanceOption(sub, &o->ray_distance, "(stored in the model)");
      sub->add_option("--hidden", o->hidden, "hidden units (0 = the variant's)")
          ->capture_default_str()
          ->check(Between(0, predictor::kMaxHiddenUnits, "hidden units"));
      sub->add_option("--epochs", o->epochs, "training epochs")->capture_default_str();
      sub->add_option("--batch-size", o->batch_size, "sequences per Adam step")
          ->capture_default_str();
      sub->add_option("--learning-rate", o->learning_rate, "Adam learning rate")
          ->capture_default_str();
      sub->add_option("--seed", o->seed, "seed of initialisation and shuffling")
          ->capture_default_str()
          ->check(Seed64());
      sub->add_option("--threads", o->threads,
                      "recordings whose features are extracted in parallel (the model is the "
                      "same for every value)")
          ->capture_default_str()
          ->check(AtLeast(1));
      return [o] { return RunTrain(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
