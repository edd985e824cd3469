#pragma once
// Shared pieces of the Python bindings: the recording handle every binding passes around, numpy
// views of C++ memory, scene arguments and progress callbacks.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "intentsim/predictor/model.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::python {

namespace py = pybind11;

/// A recording as Python holds it: the immutable data and its FrameSource (forward kinematics,
/// the world gaze ray, goal positions). Arrays handed to Python are read-only views of it.
struct RecordingHandle {
  std::shared_ptr<const sim::Recording> recording;
  std::shared_ptr<const sim::RecordingSource> source;
};

/// Wraps a recording in memory (takes ownership) with a RecordingSource of these options.
std::shared_ptr<RecordingHandle> MakeHandle(sim::Recording recording,
                                            const sim::RecordingSource::Options& options = {});

/// A file path argument (str or os.PathLike) as text.
std::string PathFrom(const py::object& path);

/// A recording argument: a Recording object or a recording prefix ("<dir>/p1_1", read with the
/// default options). Throws as ReadRecording does.
std::shared_ptr<RecordingHandle> HandleFrom(const py::object& recording_or_prefix);

/// A model argument: a Model object or a model file path (read with LoadModel).
std::shared_ptr<predictor::LstmModel> ModelFrom(const py::object& model_or_path);

/// A read-only numpy view of the doubles at `data` with this shape and these byte strides; the
/// array keeps `owner` (the Python object owning the memory) alive.
py::array ReadOnlyView(const double* data, std::vector<py::ssize_t> shape,
                       std::vector<py::ssize_t> strides, const py::object& owner);

/// The pick segments of a source as dicts {start, grasp, goal, goal_name, location,
/// location_name}: the approach is frames [start, grasp).
py::dict PickDict(const predictor::PickSegment& pick, const predictor::GoalSet& goals);

/// The scene of a `scene=` argument: None = the embedded MoGaze room, otherwise a scene JSON
/// file. Throws as SceneModel::Load does.
std::shared_ptr<const sim::SceneModel> SceneFrom(const std::optional<std::string>& scene_file);

/// Participant numbers from an int, a list of ints or a text such as "1-2,4"
/// (predictor::ParseParticipants).
std::vector<int> ParticipantsFrom(const py::object& participants);

/// Calls a Python progress callback (or nothing when it is None) from C++ code that released the
/// GIL: takes the GIL for the call. A Python exception raised by the callback propagates as
/// py::error_already_set. Construct and destroy it with the GIL held.
class Progress {
 public:
  explicit Progress(py::object callback) : callback_(std::move(callback)) {}
  bool active() const { return !callback_.is_none(); }
  template <typename... Args>
  void operator()(Args&&... args) const {
    if (!active()) return;
    py::gil_scoped_acquire gil;
    callback_(std::forward<Args>(args)...);
  }

 private:
  py::object callback_;
};

void BindRecording(py::module_& m);
void BindPredictor(py::module_& m);
void BindSim(py::module_& m);
void BindRender(py::module_& m);

}  // namespace intentsim::python
