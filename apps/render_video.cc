#include "render_video.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/model.h"
#include "intentsim/render/recording_snapshots.h"
#include "intentsim/render/renderer.h"
#include "intentsim/render/video.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"

namespace intentsim::apps {
namespace {

// The clip's recording frames [first, last], from --segment or --from/--to.
std::pair<int, int> ClipRange(const VideoRequest& r, const sim::RecordingSource& source,
                              const std::string& prefix) {
  const int n = source.num_frames();
  if (r.segment) {
    const int count = static_cast<int>(source.segments().size());
    if (*r.segment < 0 || *r.segment >= count) {
      throw std::invalid_argument("--segment " + std::to_string(*r.segment) + " is outside the " +
                                  std::to_string(count) + " segments of " + prefix +
                                  "; hint: `intentsim inspect " + prefix +
                                  "` lists them, counted from 0");
    }
    const predictor::Segment& s = source.segments()[static_cast<size_t>(*r.segment)];
    return {s.start, std::min(s.end, n - 1)};
  }
  if (!r.from || !r.to) {
    throw std::invalid_argument(
        "--video needs --segment N or both --from F and --to G; hint: --segment 0");
  }
  if (*r.from < 0 || *r.to >= n || *r.from > *r.to) {
    throw std::invalid_argument("--from " + std::to_string(*r.from) + " --to " +
                                std::to_string(*r.to) + " is not a range within [0, " +
                                std::to_string(n - 1) + "] of " + prefix);
  }
  return {*r.from, *r.to};
}

// The approach containing `frame`, if any.
std::optional<predictor::PickSegment> PickAt(const std::vector<predictor::PickSegment>& picks,
                                             int frame) {
  for (const predictor::PickSegment& p : picks) {
    if (frame >= p.start && frame < p.grasp) return p;
  }
  return std::nullopt;
}

}  // namespace

int RenderVideo(const VideoRequest& r) {
  // The codecs halve the colour resolution: even sides (the strip's height too).
  const auto even = [](int v) { return v >= 2 && v <= 8192 && v % 2 == 0; };
  if (!even(r.width) || !even(r.height)) {
    throw std::invalid_argument("--size " + std::to_string(r.width) + "x" +
                                std::to_string(r.height) +
                                " is not even on both sides within 2-8192 pixels for a video; "
                                "hint: e.g. --size 640x480");
  }
  if (!even(r.strip_px) || r.strip_px < 40) {
    throw std::invalid_argument("VideoRequest::strip_px = " + std::to_string(r.strip_px) +
                                ". Violated constraint: even, 40-2000");
  }
  render::VideoOptions video;
  video.container = render::VideoContainer(r.out);
  video.fps = r.fps;
  video.Validate();
  CheckOutputFile("--video", r.out, r.force, CommandInputs(r.data, {r.model, r.scene}));
  AcceptInterrupts();
  const sim::SceneModel scene =
      r.scene.empty() ? sim::SceneModel::Default() : sim::SceneModel::Load(r.scene);
  const std::string prefix = (std::filesystem::path(r.data) / r.recording).string();
  std::shared_ptr<const sim::RecordingSource> source = sim::OpenRecording(prefix);
  const auto [first, last] = ClipRange(r, *source, prefix);
  const int step = std::max(1, static_cast<int>(std::lround(predictor::kMoGazeFps / r.fps)));
  std::shared_ptr<const predictor::LstmModel> model;
  if (!r.model.empty()) {
    model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(r.model));
  }
  render::RecordingSnapshots snapshots(source, scene, /*compute_visibility=*/model != nullptr);
  const predictor::GoalSet& goals = source->goals();
  const std::vector<predictor::PickSegment> picks = predictor::FindPicks(*source);

  // First pass: the predictor over every frame of the clip (a model starts at the approach the
  // clip begins in, as `render` does), the annotation of each video frame kept for the strip.
  std::unique_ptr<predictor::LstmEnsemblePredictor> lstm;
  int start = first;
  if (model) {
    lstm = std::make_unique<predictor::LstmEnsemblePredictor>(model);
    lstm->Reset(goals);
    if (const auto p = PickAt(picks, first)) start = p->start;
  }
  std::vector<int> frames;
  std::vector<render::FrameAnnotation> annotations;
  for (int f = start; f <= last; ++f) {
    ThrowIfInterrupted();
    const bool wanted = f >= first && (f - first) % step == 0;
    if (!lstm && !wanted) continue;
    const predictor::Frame& frame = snapshots.Read(f);
    if (lstm) lstm->Update(frame);
    if (!wanted) continue;
    render::FrameAnnotation a = snapshots.GazeBaseline(PickAt(picks, f));
    if (lstm) {
      a.scores = lstm->scores();
      a.predicted_goal = lstm->PredictedGoal();
      a.predictor_name = lstm->name();
    }
    frames.push_back(f);
    annotations.push_back(std::move(a));
  }

  // The strip: scores over the clip, seconds to the grasp of the clip's last approach.
  render::ScoreStrip strip;
  strip.height_px = r.strip_px;
  strip.names = goals.names;
  // Each goal in the colour of its first shape (grey when the scene lacks it).
  for (const std::string& name : goals.names) {
    const std::optional<int> b = scene.FindBody(name);
    strip.colours.push_back(b && !scene.body(*b).shapes.empty()
                                ? Eigen::Vector3d(scene.body(*b).shapes.front().rgba.head<3>())
                                : Eigen::Vector3d(0.5, 0.5, 0.5));
  }
  std::optional<predictor::PickSegment> shown;
  for (const predictor::PickSegment& p : picks) {
    if (p.grasp >= first && p.start <= last) shown = p;
  }
  const int reference = shown ? shown->grasp : last;
  if (shown) strip.true_goal = shown->goal;
  strip.first_sec = predictor::FramesToSeconds(first - reference);
  strip.last_sec = predictor::FramesToSeconds(frames.back() - reference);
  for (const render::FrameAnnotation& a : annotations) {
    strip.scores.push_back(a.scores.size() == goals.size() ? a.scores
                                                           : Eigen::VectorXd::Zero(goals.size()));
  }

  render::RenderOptions render_options;
  render_options.draw_labels = r.labels;
  render::Renderer renderer(render_options);
  if (r.report) {
    std::cerr << "intentsim render: " << renderer.gl_renderer() << ", " << frames.size()
              << " video frames of " << source->name() << " (frames " << first << "-" << last
              << ", every " << step << ")\n";
  }
  std::string codec;
  WriteFileAtomically(r.out, [&](const std::string& tmp) {
    render::VideoWriter writer(tmp, r.width, r.height + r.strip_px, video);
    codec = writer.codec();
    for (size_t i = 0; i < frames.size(); ++i) {
      ThrowIfInterrupted();
      const predictor::Frame& frame = snapshots.Read(frames[i]);
      const render::Snapshot s = snapshots.Make(
          annotations[i], render::ParseCamera(r.camera, scene, frame), r.width, r.height);
      // The writer encodes the previous frame while this one is drawn.
      writer.Add(render::WithScoreStrip(renderer.Render(s), strip, static_cast<int>(i)));
    }
    writer.Finish();
  });
  if (r.report) {
    std::cout << "wrote " << frames.size() << " frames (" << codec << ", " << r.fps << " fps, "
              << r.width << "x" << (r.height + r.strip_px) << ") to " << r.out << "\n";
  }
  return static_cast<int>(frames.size());
}

}  // namespace intentsim::apps
