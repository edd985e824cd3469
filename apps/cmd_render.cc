// `intentsim render --data DIR --recording pP_S --frame F --out FILE.png`: a headless snapshot of
// one frame of a recording (scene, human, gaze line to its hit, goal scores, predicted and true
// targets); with --every K, every K-th frame of the segment containing F into a folder of
// numbered PNGs or, with --sheet, one contact sheet; with --video OUT.mp4 a clip of a segment or
// a frame range (render_video.h).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "command.h"
#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/model.h"
#include "intentsim/render/recording_snapshots.h"
#include "intentsim/render/renderer.h"
#include "intentsim/sim/body_names.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"
#include "render_video.h"

namespace intentsim::apps {
namespace {

struct RenderCommandOptions {
  std::string data;
  std::string recording;
  std::optional<int> frame;
  std::string video;
  std::optional<int> segment, from, to;
  int fps = 30;
  std::string model;
  std::string scene;
  std::string out;
  std::string camera = "overview";
  std::string size = "640x480";
  int every = 0;
  bool sheet = false;
  int columns = 4;
  int max_tiles = 64;
  bool no_labels = false;
  bool force = false;
};

// Image sides of 1 to kMaxImageSidePx pixels (docs/reliability.md, "Limits"), checked on the
// digits before any conversion or allocation: 8192 x 8192 is 256 MB of RGBA.
constexpr int kMaxImageSidePx = 8192;

std::pair<int, int> ParseSize(const std::string& text) {
  std::smatch m;
  if (!std::regex_match(text, m, std::regex(R"((\d+)x(\d+))"))) {
    throw std::invalid_argument("--size '" + sim::EchoValue(text) +
                                "' is not WxH; hint: e.g. --size 640x480");
  }
  auto side = [&](int k, const char* what) {
    const std::string digits = m[k].str();
    if (digits.size() > 5 || std::stoi(digits) < 1 || std::stoi(digits) > kMaxImageSidePx) {
      throw std::invalid_argument("--size '" + sim::EchoValue(text) + "': the " + what + " " +
                                  sim::EchoValue(digits) + " is outside 1 to " +
                                  std::to_string(kMaxImageSidePx) +
                                  " pixels; hint: e.g. --size 640x480");
    }
    return std::stoi(digits);
  };
  return {side(1, "width"), side(2, "height")};
}

// The frames a request covers: F alone, or every K-th frame of the segment containing F (the
// approach [start, grasp) when F lies in one, else the labelled segment).
struct FramePlan {
  std::vector<int> frames;
  std::optional<predictor::PickSegment> pick;  // the approach containing F, if any
  int first = 0;                               // first frame of the segment containing F
};

FramePlan PlanFrames(const sim::RecordingSource& source, int frame, int every) {
  FramePlan plan;
  for (const predictor::PickSegment& p : predictor::FindPicks(source)) {
    if (frame >= p.start && frame < p.grasp) plan.pick = p;
  }
  int start = frame, end = frame;
  if (plan.pick) {
    start = plan.pick->start;
    end = plan.pick->grasp - 1;
  } else {
    for (const predictor::Segment& s : source.segments()) {
      if (frame >= s.start && frame <= s.end) start = s.start, end = s.end;
    }
  }
  plan.first = start;
  if (every <= 0) {
    plan.frames = {frame};
  } else {
    for (int f = start; f <= end; f += every) plan.frames.push_back(f);
  }
  return plan;
}

int RunVideo(const RenderCommandOptions& o) {
  if (o.frame || !o.out.empty() || o.every > 0 || o.sheet) {
    throw std::invalid_argument(
        "--video takes the clip from --segment or --from/--to, not --frame, --out, --every or "
        "--sheet; hint: render --video clip.mp4 --data D --recording pP_S --segment N");
  }
  VideoRequest r;
  r.data = o.data;
  r.recording = o.recording;
  r.model = o.model;
  r.scene = o.scene;
  r.camera = o.camera;
  r.out = o.video;
  std::tie(r.width, r.height) = ParseSize(o.size);
  r.strip_px = std::clamp(r.height / 4, 40, 240) / 2 * 2;  // even, as the codecs need
  r.fps = o.fps;
  r.segment = o.segment;
  r.from = o.from;
  r.to = o.to;
  r.labels = !o.no_labels;
  r.force = o.force;
  RenderVideo(r);
  return 0;
}

int RunRender(const RenderCommandOptions& o) {
  if (!o.video.empty()) return RunVideo(o);
  if (!o.frame || o.out.empty()) {
    throw std::invalid_argument(
        "render needs --frame F and --out FILE (or --video OUT with --segment N); hint: "
        "render --data D --recording pP_S --frame 100 --out f.png");
  }
  if (o.segment || o.from || o.to) {
    throw std::invalid_argument(
        "--segment, --from and --to go with --video; hint: --video clip.mp4");
  }
  const int frame_index = *o.frame;
  // Plain variables, not a structured binding: the render lambda below captures them, which
  // clang 14 does not allow for structured bindings.
  const std::pair<int, int> size = ParseSize(o.size);
  const int width = size.first, height = size.second;
  if (o.sheet && o.every <= 0) {
    throw std::invalid_argument(
        "--sheet needs --every K; hint: --every 60 --sheet --out sheet.png");
  }
  const bool to_folder = o.every > 0 && !o.sheet;
  if (to_folder) {
    CheckOutputFolder("--out", o.out, o.force);
  } else {
    CheckOutputFile("--out", o.out, o.force, CommandInputs(o.data, {o.model, o.scene}));
  }
  AcceptInterrupts();
  const sim::SceneModel scene =
      o.scene.empty() ? sim::SceneModel::Default() : sim::SceneModel::Load(o.scene);
  const std::string prefix = (std::filesystem::path(o.data) / o.recording).string();
  std::shared_ptr<const sim::RecordingSource> source = sim::OpenRecording(prefix);
  if (frame_index < 0 || frame_index >= source->num_frames()) {
    throw std::invalid_argument("--frame " + std::to_string(frame_index) + " is outside [0, " +
                                std::to_string(source->num_frames()) + ") of " + prefix);
  }
  std::shared_ptr<const predictor::LstmModel> model;
  if (!o.model.empty()) {
    model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(o.model));
  }
  render::RecordingSnapshots snapshots(source, scene, /*compute_visibility=*/model != nullptr);
  const predictor::GoalSet& goals = source->goals();

  const FramePlan plan = PlanFrames(*source, frame_index, o.every);
  if (o.sheet && static_cast<int>(plan.frames.size()) > o.max_tiles) {
    throw std::invalid_argument("--every " + std::to_string(o.every) + " gives " +
                                std::to_string(plan.frames.size()) +
                                " frames, more than --max-tiles " + std::to_string(o.max_tiles) +
                                " for one sheet; hint: choose a larger --every");
  }
  std::unique_ptr<predictor::LstmEnsemblePredictor> lstm;
  if (model) {
    lstm = std::make_unique<predictor::LstmEnsemblePredictor>(model);
    lstm->Reset(goals);
  }
  render::RenderOptions render_options;
  render_options.draw_labels = !o.no_labels;
  render::Renderer renderer(render_options);
  std::cerr << "intentsim render: " << renderer.gl_renderer() << ", " << plan.frames.size()
            << " frame(s) of " << source->name() << "\n";

  std::vector<render::Image> tiles;
  std::vector<std::string> captions;
  std::optional<render::Image> single;
  std::set<int> wanted(plan.frames.begin(), plan.frames.end());
  // With a model, the predictor runs over every frame from the segment start; without, only the
  // frames drawn are read. Snapshots for a folder go into `folder` (a temporary one, moved into
  // place at the end); a single snapshot or a sheet is kept and written at the end.
  const int first = lstm ? plan.first : plan.frames.front();
  auto draw = [&](const std::string& folder) {
    for (int f = first; f <= plan.frames.back(); ++f) {
      ThrowIfInterrupted();
      if (!lstm && !wanted.count(f)) continue;
      const predictor::Frame& frame = snapshots.Read(f);
      if (lstm) lstm->Update(frame);
      if (!wanted.count(f)) continue;

      render::FrameAnnotation annotation = snapshots.GazeBaseline(plan.pick);
      if (lstm) {
        annotation.scores = lstm->scores();
        annotation.predicted_goal = lstm->PredictedGoal();
        annotation.predictor_name = lstm->name();
      }
      const render::Snapshot s =
          snapshots.Make(annotation, render::ParseCamera(o.camera, scene, frame), width, height);
      render::Image image = renderer.Render(s);
      if (o.sheet) {
        tiles.push_back(std::move(image));
        std::string caption = "frame " + std::to_string(f);
        if (s.time_to_grasp_sec) {
          std::ostringstream t;
          t.precision(2);
          t << std::fixed << *s.time_to_grasp_sec;
          caption += ", " + t.str() + " s";
        }
        captions.push_back(caption);
      } else if (o.every > 0) {
        char name[64];
        std::snprintf(name, sizeof(name), "%s_%06d.png", source->name().c_str(), f);
        render::WritePng(image, (std::filesystem::path(folder) / name).string());
      } else {
        single = std::move(image);
      }
    }
  };
  if (to_folder) {
    WriteFolderAtomically(o.out, draw);
  } else {
    draw("");
    ThrowIfInterrupted();
    if (o.sheet) {
      render::ContactSheetOptions sheet;
      sheet.columns = o.columns;
      const render::Image image = render::ContactSheet(tiles, captions, sheet);
      WriteBinaryFile(o.out, render::EncodePng(image));
    } else {
      WriteBinaryFile(o.out, render::EncodePng(*single));
    }
  }
  std::cout << "wrote "
            << (o.every > 0 && !o.sheet
                    ? std::to_string(plan.frames.size()) + " snapshots to " + o.out
                    : o.out)
            << "\n";
  return 0;
}

const CommandRegistration kRender(
    60, "render",
    "Headless snapshot of a recording frame: scene, human, gaze line and hit, predicted and true "
    "targets (OSMesa, no display needed)",
    [](CLI::App* sub) {
      auto o = std::make_shared<RenderCommandOptions>();
      sub->add_option("--data", o->data, "folder of the recordings")->required();
      sub->add_option("--recording", o->recording, "recording name, e.g. p1_1")->required();
      sub->add_option("--frame", o->frame, "frame to draw (with --every: a frame of the segment)");
      sub->add_option("--out", o->out,
                      "PNG file; with --every (and no --sheet) a folder of numbered PNGs");
      sub->add_option("--video", o->video,
                      "instead of --frame/--out: a clip of --segment N or --from F --to G into "
                      "this .mp4 (H.264) or .webm (VP9) file, the goals' scores charted under it");
      sub->add_option("--segment", o->segment,
                      "with --video: the segment of the segmentation file, counted from 0")
          ->check(AtLeast(0));
      sub->add_option("--from", o->from, "with --video: first frame of the clip")
          ->check(AtLeast(0));
      sub->add_option("--to", o->to, "with --video: last frame of the clip")->check(AtLeast(0));
      sub->add_option("--fps", o->fps,
                      "with --video: frames per second (every 120/fps-th recording frame)")
          ->capture_default_str()
          ->check(CLI::Range(1, 120));
      sub->add_option("--model", o->model,
                      "model file from `intentsim train` (default: the gaze baseline's scores)");
      sub->add_option("--scene", o->scene, "scene file (default: the embedded MoGaze room)");
      sub->add_option("--camera", o->camera, "overview, eye, top, or x,y,z:tx,ty,tz (metres)")
          ->capture_default_str();
      sub->add_option("--size", o->size, "image size WxH in pixels")->capture_default_str();
      sub->add_option("--every", o->every,
                      "draw every K-th frame of the segment containing --frame")
          ->check(AtLeast(1));
      sub->add_flag("--sheet", o->sheet, "with --every: one contact sheet instead of a folder");
      sub->add_option("--columns", o->columns, "tiles per row of the contact sheet")
          ->capture_default_str()
          ->check(CLI::Range(1, 64));
      sub->add_option("--max-tiles", o->max_tiles, "largest number of tiles on one sheet")
          ->capture_default_str()
          ->check(CLI::Range(1, 1024));
      sub->add_flag("--no-labels", o->no_labels, "no goal labels, title or legend");
      sub->add_flag("--force", o->force,
                    "overwrite --out when it exists (with --every: the snapshots in the folder)");
      return [o] { return RunRender(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
