// features(), Model (load_model, predict, save) and evaluate(): the predictor library on
// recordings, with the values and structures of `intentsim predict` and `intentsim evaluate`.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "bindings.h"
#include "evaluation_json.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/features.h"
#include "intentsim/predictor/model.h"

namespace intentsim::python {
namespace {

using ModelPtr = std::shared_ptr<predictor::LstmModel>;

// One pick segment's values per tick, filled without the GIL and handed to Python after.
struct PickValues {
  predictor::PickSegment pick;
  std::vector<int> frames;
  std::vector<double> values;  // ticks x goals x columns, row-major
};

py::array_t<int> IntArray(const std::vector<int>& v) {
  py::array_t<int> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> Array3(const std::vector<double>& v, py::ssize_t a, py::ssize_t b,
                           py::ssize_t c) {
  py::array_t<double> out({a, b, c});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

std::vector<PickValues> RawFeatures(const predictor::FrameSource& source,
                                    const predictor::FeatureOptions& options, int step) {
  const int goals = source.goals().size();
  predictor::FeatureExtractor extractor(options);
  predictor::Frame frame = predictor::MakeFrame(source.goals());
  std::vector<PickValues> out;
  for (const predictor::PickSegment& pick : predictor::FindPicks(source)) {
    PickValues p{pick, {}, {}};
    extractor.Reset(goals);
    for (int f = pick.start; f < pick.grasp; ++f) {
      source.ReadFrame(f, &frame);
      extractor.Update(frame);
      if ((f - pick.start) % step != 0) continue;
      p.frames.push_back(f);
      const predictor::FeatureMatrix& raw = extractor.features();  // row-major goals x features
      p.values.insert(p.values.end(), raw.data(), raw.data() + raw.size());
    }
    out.push_back(std::move(p));
  }
  return out;
}

py::list Predict(const ModelPtr& model, const py::object& recording) {
  auto h = HandleFrom(recording);
  std::vector<predictor::SegmentPrediction> segments;
  {
    py::gil_scoped_release release;
    segments = predictor::PredictSegments(*h->source, model);
  }
  const int goals = h->source->goals().size();
  const int inputs = model->input_size();
  py::list out;
  for (const auto& seg : segments) {
    const auto ticks = static_cast<py::ssize_t>(seg.ticks.size());
    std::vector<int> frames, predicted;
    std::vector<double> scores, x;
    for (const auto& t : seg.ticks) {
      frames.push_back(t.frame);
      predicted.push_back(t.predicted_goal);
      scores.insert(scores.end(), t.scores.data(), t.scores.data() + goals);
      const Eigen::MatrixXd goal_rows = t.inputs.transpose();  // goals x inputs
      for (int g = 0; g < goals; ++g) {
        for (int k = 0; k < inputs; ++k) x.push_back(goal_rows(g, k));
      }
    }
    py::dict d = PickDict(seg.pick, h->source->goals());
    d["frames"] = IntArray(frames);
    py::array_t<double> s({ticks, static_cast<py::ssize_t>(goals)});
    std::copy(scores.begin(), scores.end(), s.mutable_data());
    d["scores"] = s;
    d["predicted"] = IntArray(predicted);
    d["inputs"] = Array3(x, ticks, goals, inputs);
    out.append(d);
  }
  return out;
}

// Models of evaluate(): paths (named by file stem, as the command names them), Model objects
// (named by variant) or (name, model or path) pairs.
std::vector<predictor::NamedModel> NamedModels(const py::iterable& models) {
  std::vector<predictor::NamedModel> out;
  for (const py::handle item : models) {
    const py::object o = py::reinterpret_borrow<py::object>(item);
    if (py::isinstance<py::tuple>(o)) {
      const py::tuple pair = o.cast<py::tuple>();
      if (pair.size() != 2) throw std::invalid_argument("evaluate: a model pair is (name, model)");
      out.push_back({pair[0].cast<std::string>(), ModelFrom(pair[1])});
    } else if (py::isinstance<predictor::LstmModel>(o)) {
      const ModelPtr m = ModelFrom(o);
      out.push_back({predictor::VariantName(m->variant), m});
    } else {
      out.push_back({std::filesystem::path(PathFrom(o)).stem().string(), ModelFrom(o)});
    }
  }
  return out;
}

py::object Evaluate(const py::object& data, const py::object& participants,
                    const py::iterable& models, const std::string& ray_distance, bool baselines,
                    int horizon_frames, py::object progress_callback, int threads) {
  predictor::EvaluationOptions options;
  options.threads = threads;
  options.features.ray_distance = predictor::ParseRayDistance(ray_distance);
  options.baselines = baselines;
  options.horizon_frames = horizon_frames;
  const std::vector<predictor::NamedModel> named = NamedModels(models);
  // The test split: a folder (with participants) or recordings.
  std::vector<std::shared_ptr<RecordingHandle>> handles;
  std::unique_ptr<sim::RecordingFiles> files;  // a folder: read one recording at a time
  std::vector<const predictor::FrameSource*> split;
  if (py::isinstance<py::str>(data) || py::hasattr(data, "__fspath__")) {
    const std::string dir = PathFrom(data);
    const std::vector<int> wanted = ParticipantsFrom(participants);
    py::gil_scoped_release release;
    files = std::make_unique<sim::RecordingFiles>(dir, wanted);
  } else {
    for (const py::handle r : data.cast<py::iterable>()) {
      handles.push_back(HandleFrom(py::reinterpret_borrow<py::object>(r)));
      split.push_back(handles.back()->source.get());
    }
  }
  const Progress progress(std::move(progress_callback));
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    predictor::EvaluationProgress report;
    if (progress.active()) report = [&](int done, int total) { progress(done, total); };
    const predictor::EvaluationResult result =
        files ? predictor::Evaluate(*files, named, options, report)
              : predictor::Evaluate(split, named, options, report);
    j = apps::EvaluationJson(result);
    j["ray_distance"] = predictor::RayDistanceName(options.features.ray_distance);
  }
  return py::module_::import("json").attr("loads")(j.dump());
}

py::dict Weights(const predictor::LstmWeights& w) {
  py::dict d;
  d["weight_ih_l0"] = w.weight_ih;
  d["weight_hh_l0"] = w.weight_hh;
  d["bias_ih_l0"] = w.bias_ih;
  d["bias_hh_l0"] = w.bias_hh;
  d["fc_weight"] = w.fc_weight;
  d["fc_bias"] = w.fc_bias;
  return d;
}

constexpr const char* kFeaturesDoc =
    R"doc(features(recording, step=10, ray_distance='line', cumulative_gaze_threshold=0.1, missing_gaze_distance=2.0) -> list of dict

The raw per-goal features the C++ predictor computes (predictor::FeatureExtractor), for each
pick segment of `recording` (a Recording or a recording prefix): the extractor is reset at the
segment start and updated with every frame of the approach [start, grasp); the values are kept
at frames start, start + step, ... (step=10: the ticks at which the models take their inputs;
step=1: every frame).

Each dict holds the pick (start, grasp, goal, goal_name, location, location_name), `frames`
(ticks,) and `features` (ticks x goals x 16) in FEATURE_NAMES order, metres or frames (cum_gaze),
not normalised: a model's inputs are features[..., columns] / model.feature_mean.

Raises ValueError on an unknown ray_distance ('line', 'half-line') or a bad threshold.)doc";

}  // namespace

std::shared_ptr<predictor::LstmModel> ModelFrom(const py::object& model_or_path) {
  if (py::isinstance<predictor::LstmModel>(model_or_path)) return model_or_path.cast<ModelPtr>();
  const std::string path = PathFrom(model_or_path);
  py::gil_scoped_release release;
  return std::make_shared<predictor::LstmModel>(predictor::LoadModel(path));
}

void BindPredictor(py::module_& m) {
  m.def(
      "features",
      [](const py::object& recording, int step, const std::string& ray_distance,
         double cumulative_gaze_threshold, double missing_gaze_distance) {
        if (step < 1)
          throw std::invalid_argument("features: step " + std::to_string(step) + " < 1");
        predictor::FeatureOptions options;
        options.ray_distance = predictor::ParseRayDistance(ray_distance);
        options.cumulative_gaze_threshold_m = cumulative_gaze_threshold;
        options.missing_gaze_distance_m = missing_gaze_distance;
        options.Validate();
        auto h = HandleFrom(recording);
        std::vector<PickValues> picks;
        {
          py::gil_scoped_release release;
          picks = RawFeatures(*h->source, options, step);
        }
        py::list out;
        const int goals = h->source->goals().size();
        for (const PickValues& p : picks) {
          py::dict d = PickDict(p.pick, h->source->goals());
          d["frames"] = IntArray(p.frames);
          d["features"] = Array3(p.values, static_cast<py::ssize_t>(p.frames.size()), goals,
                                 predictor::kNumFeatures);
          out.append(d);
        }
        return out;
      },
      py::arg("recording"), py::arg("step") = 10, py::arg("ray_distance") = "line",
      py::arg("cumulative_gaze_threshold") = 0.1, py::arg("missing_gaze_distance") = 2.0,
      kFeaturesDoc);

  py::class_<predictor::LstmModel, ModelPtr>(
      m, "Model",
      "A trained LSTM-ensemble model (load_model): the network in PyTorch's nn.LSTM/nn.Linear\n"
      "layout, its input features and their training-set means, variant and settings.")
      .def_property_readonly(
          "variant",
          [](const predictor::LstmModel& x) { return predictor::VariantName(x.variant); })
      .def_readonly("feature_names", &predictor::LstmModel::feature_names,
                    "input feature names, in input order")
      .def_property_readonly(
          "feature_columns",
          [](const predictor::LstmModel& x) { return predictor::FeatureIndices(x.feature_names); },
          "the inputs' columns in features()'s last axis")
      .def_property_readonly(
          "feature_mean", [](const predictor::LstmModel& x) { return x.feature_mean; },
          "training-set mean of each raw input (inputs are divided by it)")
      .def_property_readonly("hidden_size",
                             [](const predictor::LstmModel& x) { return x.weights.hidden_size(); })
      .def_readonly("window", &predictor::LstmModel::window_samples,
                    "samples the network re-runs over at each tick; 0 = whole history")
      .def_readonly("sample_step", &predictor::LstmModel::sample_step_frames,
                    "frames between ticks")
      .def_property_readonly(
          "ray_distance",
          [](const predictor::LstmModel& x) { return predictor::RayDistanceName(x.ray_distance); })
      .def_property_readonly(
          "thresholds",
          [](const predictor::LstmModel& x) -> py::object {
            if (!x.thresholds) return py::none();
            py::dict d;
            d["score_threshold"] = x.thresholds->score_threshold;
            d["gaze_threshold"] = x.thresholds->gaze_threshold_m;
            return d;
          },
          "the enhanced rules' thresholds (dict), None for other variants")
      .def_property_readonly(
          "weights", [](const predictor::LstmModel& x) { return Weights(x.weights); },
          "the parameters by their PyTorch names (copies), gate order (i, f, g, o)")
      .def("predict", &Predict, py::arg("recording"),
           "predict(recording) -> list of dict\n\n"
           "The model over every pick segment of `recording` (Recording or prefix), as\n"
           "`intentsim predict`: per tick `frames` (ticks,), `scores` (ticks x goals, goal\n"
           "probabilities), `predicted` (ticks,) and the normalised network `inputs`\n"
           "(ticks x goals x inputs), with the pick's start, grasp, goal and location.")
      .def(
          "save",
          [](const predictor::LstmModel& x, const py::object& path) {
            const std::string p = PathFrom(path);
            py::gil_scoped_release release;
            predictor::SaveModel(x, p);
          },
          py::arg("path"), "save(path): writes the model file (HDF5, overwritten).")
      .def("__repr__", [](const predictor::LstmModel& x) {
        return "Model(variant='" + predictor::VariantName(x.variant) +
               "', inputs=" + std::to_string(x.input_size()) +
               ", hidden=" + std::to_string(x.weights.hidden_size()) + ")";
      });

  m.def(
      "load_model",
      [](const py::object& path, std::optional<std::string> variant) {
        const std::string p = PathFrom(path);
        py::gil_scoped_release release;
        return std::make_shared<predictor::LstmModel>(
            variant ? predictor::LoadModel(p, predictor::ParseVariant(*variant))
                    : predictor::LoadModel(p));
      },
      py::arg("path"), py::arg("variant") = py::none(),
      "load_model(path, variant=None) -> Model\n\n"
      "Reads a model file of `intentsim train` (or one written in its layout from PyTorch,\n"
      "docs/predictor.md). With `variant`, checks it. Raises RuntimeError naming the file and\n"
      "the dataset or attribute on a malformed file, ValueError on inconsistent contents or\n"
      "another variant.");

  m.def("evaluate", &Evaluate, py::arg("data"), py::arg("participants") = "6,7",
        py::arg("models") = py::list(), py::arg("ray_distance") = "line",
        py::arg("baselines") = true, py::arg("horizon_frames") = predictor::kDefaultHorizonFrames,
        py::arg("progress") = py::none(), py::arg("threads") = 1,
        "evaluate(data, participants='6,7', models=(), ray_distance='line', baselines=True,\n"
        "         horizon_frames=360, progress=None, threads=1) -> dict\n\n"
        "Every single-cue baseline and the given models on the pick segments of the test split,\n"
        "as `intentsim evaluate`: returns the structure of its JSON ({'objects': {name: {'auc',\n"
        "'accuracy'}}, 'macro': ..., 'segments': ..., 'feature_correlation': ..., ...}).\n"
        "`data` is a folder of recordings (with `participants`: '6,7', '1-3', a list or an int)\n"
        "or a list of Recordings. `models`: model file paths (named by file stem), Model\n"
        "objects (named by variant) or (name, model) pairs. A folder's recordings are read\n"
        "`threads` at a time (the result is the same for every value). `progress(done, total)`\n"
        "is called as recordings finish (done of total recordings); an exception it raises\n"
        "stops the evaluation.");
}

}  // namespace intentsim::python
