// render(): a headless snapshot of a recording's frame as a numpy image, drawn as `intentsim
// render` draws it (the same pixels as the command's PNG).
#include <pybind11/stl.h>

#include "bindings.h"
#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/render/recording_snapshots.h"
#include "intentsim/render/renderer.h"

namespace intentsim::python {
namespace {

// The approach containing `frame`, and the first frame a model runs from to reach it: the
// approach's start, else the start of the labelled segment containing it, else the frame.
struct FrameContext {
  std::optional<predictor::PickSegment> pick;
  int first = 0;
};

FrameContext ContextOf(const predictor::FrameSource& source, int frame) {
  FrameContext c{std::nullopt, frame};
  for (const predictor::PickSegment& p : predictor::FindPicks(source)) {
    if (frame >= p.start && frame < p.grasp) c.pick = p;
  }
  if (c.pick) {
    c.first = c.pick->start;
  } else {
    for (const predictor::Segment& s : source.segments()) {
      if (frame >= s.start && frame <= s.end) c.first = s.start;
    }
  }
  return c;
}

render::Image Render(const RecordingHandle& h, int index, int width, int height,
                     const std::shared_ptr<const predictor::LstmModel>& model,
                     const std::string& camera, const sim::SceneModel& scene, bool labels) {
  if (index < 0 || index >= h.source->num_frames()) {
    throw std::out_of_range("render: frame " + std::to_string(index) + " is outside [0, " +
                            std::to_string(h.source->num_frames()) + ") of " + h.source->name());
  }
  render::RecordingSnapshots snapshots(h.source, scene, /*compute_visibility=*/model != nullptr);
  const FrameContext context = ContextOf(*h.source, index);
  std::unique_ptr<predictor::LstmEnsemblePredictor> lstm;
  if (model) {
    lstm = std::make_unique<predictor::LstmEnsemblePredictor>(model);
    lstm->Reset(h.source->goals());
  }
  // A model sees every frame of the segment up to the drawn one.
  for (int f = lstm ? context.first : index; f <= index; ++f) {
    const predictor::Frame& frame = snapshots.Read(f);
    if (lstm) lstm->Update(frame);
  }
  render::FrameAnnotation annotation = snapshots.GazeBaseline(context.pick);
  if (lstm) {
    annotation.scores = lstm->scores();
    annotation.predicted_goal = lstm->PredictedGoal();
    annotation.predictor_name = lstm->name();
  }
  const render::Snapshot s = snapshots.Make(
      annotation, render::ParseCamera(camera, scene, snapshots.frame()), width, height);
  render::RenderOptions options;
  options.draw_labels = labels;
  render::Renderer renderer(options);
  return renderer.Render(s);
}

}  // namespace

void BindRender(py::module_& m) {
  m.def(
      "render",
      [](const py::object& recording, int frame, std::pair<int, int> size, py::object model,
         const std::string& camera, std::optional<std::string> scene_file, bool labels) {
        auto h = HandleFrom(recording);
        std::shared_ptr<const predictor::LstmModel> lstm_model;
        if (!model.is_none()) lstm_model = ModelFrom(model);
        const std::shared_ptr<const sim::SceneModel> scene = SceneFrom(scene_file);
        render::Image image;
        {
          py::gil_scoped_release release;
          image = Render(*h, frame, size.first, size.second, lstm_model, camera, *scene, labels);
        }
        py::array_t<std::uint8_t> out({image.height_px, image.width_px, 3});
        std::copy(image.rgb.begin(), image.rgb.end(), out.mutable_data());
        return out;
      },
      py::arg("recording"), py::arg("frame"), py::arg("size") = std::make_pair(640, 480),
      py::arg("model") = py::none(), py::arg("camera") = "overview", py::arg("scene") = py::none(),
      py::arg("labels") = true,
      "render(recording, frame, size=(640, 480), model=None, camera='overview', scene=None,\n"
      "       labels=True) -> numpy.ndarray (height x width x 3, uint8, rows top to bottom)\n\n"
      "A headless OSMesa snapshot of frame `frame` of `recording` (Recording or prefix), as\n"
      "`intentsim render` draws it: the scene posed from the recording, the human, the gaze\n"
      "line to its hit, goal score rings, predicted and true targets. Without `model` the\n"
      "scores are the gaze baseline's; with one (a Model or a model file) the model runs over\n"
      "the segment up to the frame. `camera`: 'overview', 'top', 'eye' or 'x,y,z:tx,ty,tz'\n"
      "(metres); `scene`: a scene JSON file (None: the embedded MoGaze room). Raises\n"
      "IndexError on a frame outside the recording, ValueError on a bad camera or size.");
}

}  // namespace intentsim::python
