// The extension module intentsim._core; the package intentsim (python/intentsim/__init__.py)
// re-exports it. C++ exceptions reach Python with their messages unchanged, through pybind11's
// translation: std::invalid_argument -> ValueError, std::out_of_range -> IndexError,
// std::runtime_error (I/O, file formats) -> RuntimeError.
#include <pybind11/stl.h>

#include "bindings.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/features.h"

namespace intentsim::python {

std::shared_ptr<const sim::SceneModel> SceneFrom(const std::optional<std::string>& scene_file) {
  if (!scene_file) {
    // The embedded scene is a static object: shared without ownership.
    return std::shared_ptr<const sim::SceneModel>(&sim::SceneModel::Default(),
                                                  [](const sim::SceneModel*) {});
  }
  return std::make_shared<const sim::SceneModel>(sim::SceneModel::Load(*scene_file));
}

std::vector<int> ParticipantsFrom(const py::object& participants) {
  if (py::isinstance<py::int_>(participants)) return {participants.cast<int>()};
  if (py::isinstance<py::str>(participants)) {
    return predictor::ParseParticipants(participants.cast<std::string>());
  }
  return participants.cast<std::vector<int>>();
}

}  // namespace intentsim::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace intentsim;
  // The docstrings begin with their own signatures, in Python's terms (a recording argument is a
  // Recording or a path, not pybind11's "object").
  py::options options;
  options.disable_function_signatures();
  m.doc() =
      "intentsim: MoGaze recordings, synthetic episodes, the predictor's features and models, "
      "evaluation and headless rendering, from the C++ core (docs/python.md).";
  m.attr("FEATURE_NAMES") = predictor::AllFeatureNames();
  std::vector<std::string> joints(predictor::TrackedJointNames().begin(),
                                  predictor::TrackedJointNames().end());
  m.attr("TRACKED_JOINTS") = joints;
  m.attr("FPS") = predictor::kMoGazeFps;
  python::BindRecording(m);
  python::BindPredictor(m);
  python::BindSim(m);
  python::BindRender(m);
}
