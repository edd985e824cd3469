// `intentsim demo [--out DIR]`: the whole pipeline on the embedded MoGaze room. Generates a small
// synthetic MoGaze (7 participants), trains every predictor variant on participants 1, 2, 4, 5,
// evaluates them with every single-cue baseline on 6, 7, prints the paper-style table, writes the
// plots, three snapshots (an early correct prediction, a late one, a miss) and a clip of each
// (the last 3 s of its approach) into DIR.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "command.h"
#include "evaluation_json.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/model.h"
#include "intentsim/predictor/start_thread.h"
#include "intentsim/predictor/training.h"
#include "intentsim/render/evaluation_plots.h"
#include "intentsim/render/recording_snapshots.h"
#include "intentsim/render/renderer.h"
#include "intentsim/sim/generator.h"
#include "intentsim/sim/recording_source.h"
#include "output.h"
#include "render_video.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string out = "out/demo";
  std::uint64_t seed = 1;
  int threads = 2;
  int actions = 24;  // pick-and-place actions per recording
  bool force = false;
};

const std::vector<int> kTrainParticipants = {1, 2, 4, 5};
const std::vector<int> kTestParticipants = {6, 7};
const std::vector<predictor::Variant> kVariants = {
    predictor::Variant::kLstm, predictor::Variant::kLstmSelect, predictor::Variant::kLstmBuff,
    predictor::Variant::kEnhanced, predictor::Variant::kLstmNoGaze};

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<const predictor::FrameSource*> Views(
    const std::vector<std::unique_ptr<sim::RecordingSource>>& sources) {
  std::vector<const predictor::FrameSource*> v;
  for (const auto& s : sources) v.push_back(s.get());
  return v;
}

// Trains every variant, `threads` at a time. Each model depends only on its own options.
std::vector<predictor::NamedModel> TrainVariants(
    const std::vector<const predictor::FrameSource*>& train, int threads, std::uint64_t seed,
    const fs::path& dir) {
  std::vector<predictor::NamedModel> models(kVariants.size());
  std::atomic<size_t> next{0};
  std::mutex io;
  std::exception_ptr error;
  auto work = [&] {
    for (size_t i = next++; i < kVariants.size(); i = next++) {
      try {
        predictor::TrainOptions options;
        options.variant = kVariants[i];
        options.lstm.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        predictor::TrainSummary summary;
        auto model =
            std::make_shared<predictor::LstmModel>(predictor::TrainModel(train, options, &summary));
        const std::string name = predictor::VariantName(kVariants[i]);
        predictor::SaveModel(*model, (dir / (name + ".h5")).string());
        models[i] = {name, model};
        std::lock_guard<std::mutex> lock(io);
        std::cerr << "intentsim demo: trained " << name << " on " << summary.segments
                  << " pick segments in " << Since(t0) << " s\n";
      } catch (...) {
        std::lock_guard<std::mutex> lock(io);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) {
    pool.push_back(predictor::StartThread("training thread " + std::to_string(t + 1), work));
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return models;
}

// A snapshot worth showing: which recording, which segment, which tick.
struct Showcase {
  std::string kind;
  const sim::RecordingSource* source = nullptr;
  predictor::SegmentPrediction prediction;
  size_t tick = 0;
};

// Early: right from 2 s before the grasp on. Late: wrong until the last second, right at the
// end. Miss: wrong at the last tick. The first segment of each kind in test order.
std::vector<Showcase> FindShowcases(const std::vector<std::unique_ptr<sim::RecordingSource>>& test,
                                    const std::shared_ptr<const predictor::LstmModel>& model) {
  std::vector<Showcase> found;
  auto have = [&](const std::string& kind) {
    return std::any_of(found.begin(), found.end(),
                       [&](const Showcase& s) { return s.kind == kind; });
  };
  for (const auto& source : test) {
    if (!source->has_gaze()) continue;
    for (auto& p : predictor::PredictSegments(*source, model)) {
      if (p.ticks.empty()) continue;
      const int grasp = p.pick.grasp;
      const double fps = source->fps();
      auto correct = [&](const predictor::PredictionTick& t) {
        return t.predicted_goal == p.pick.goal;
      };
      const auto& last = p.ticks.back();
      if (!correct(last)) {
        if (!have("miss")) found.push_back({"miss", source.get(), p, p.ticks.size() - 1});
        continue;
      }
      // First tick from which every later tick is correct.
      size_t from = p.ticks.size() - 1;
      while (from > 0 && correct(p.ticks[from - 1])) --from;
      const double lead_sec = (grasp - p.ticks[from].frame) / fps;
      if (lead_sec >= 2.0 && p.pick.frames() >= 2.5 * fps && !have("early")) {
        size_t at = from;
        while (at + 1 < p.ticks.size() && (grasp - p.ticks[at + 1].frame) / fps >= 2.0) ++at;
        found.push_back({"early", source.get(), p, at});
      } else if (lead_sec <= 1.0 && p.pick.frames() >= 1.5 * fps && !have("late")) {
        found.push_back({"late", source.get(), p, from});
      }
    }
  }
  const std::vector<std::string> order = {"early", "late", "miss"};
  std::sort(found.begin(), found.end(), [&](const Showcase& a, const Showcase& b) {
    return std::find(order.begin(), order.end(), a.kind) <
           std::find(order.begin(), order.end(), b.kind);
  });
  return found;
}

std::vector<std::string> RenderShowcases(const std::vector<Showcase>& showcases,
                                         const std::string& model_name, const fs::path& dir) {
  const sim::SceneModel& scene = sim::SceneModel::Default();
  render::Renderer renderer;
  std::vector<std::string> written;
  std::vector<render::Image> tiles;
  std::vector<std::string> captions;
  for (const Showcase& s : showcases) {
    // The snapshot helper keeps the source alive through a shared_ptr; the demo owns the sources
    // for longer, so a non-owning alias is enough.
    std::shared_ptr<const sim::RecordingSource> source(std::shared_ptr<void>(), s.source);
    render::RecordingSnapshots snapshots(source, scene);
    const predictor::PredictionTick& tick = s.prediction.ticks[s.tick];
    const predictor::Frame& frame = snapshots.Read(tick.frame);
    render::FrameAnnotation a;
    a.scores = tick.scores;
    a.predicted_goal = tick.predicted_goal;
    a.pick = s.prediction.pick;
    a.predictor_name = model_name + " (" + s.kind + ")";
    for (const char* camera : {"overview", "eye"}) {
      render::Image image =
          renderer.Render(snapshots.Make(a, render::ParseCamera(camera, scene, frame), 640, 480));
      const fs::path path = dir / (s.kind + "_" + camera + ".png");
      render::WritePng(image, path.string());
      written.push_back(path.string());
      tiles.push_back(std::move(image));
      captions.push_back(s.kind + ": " + s.source->name() + " frame " + std::to_string(tick.frame));
    }
  }
  if (!tiles.empty()) {
    render::ContactSheetOptions sheet;
    sheet.columns = 2;
    const fs::path path = dir / "contact_sheet.png";
    render::WritePng(render::ContactSheet(tiles, captions, sheet), path.string());
    written.push_back(path.string());
  }
  return written;
}

int RunDemo(const DemoOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out(o.out);
  // A rerun reuses the generated recordings (complete ones are skipped) and replaces the rest.
  CheckOutputFolder("--out", o.out, o.force);
  AcceptInterrupts();
  const fs::path data = out / "data", models_dir = out / "models", plots = out / "plots",
                 snaps = out / "snapshots", clips = out / "clips";
  for (const auto& d : {data, models_dir, plots, snaps, clips}) fs::create_directories(d);

  // 1. A synthetic MoGaze.
  sim::GenerateOptions g;
  g.out_dir = data.string();
  g.seed = o.seed;
  g.threads = o.threads;
  g.actions_per_recording = o.actions;
  g.stop = InterruptRequested;
  g.replace = o.force;  // recordings of another seed or size are replaced, not reused
  std::cerr << "intentsim demo: [1/5] generating a synthetic MoGaze into " << data.string() << "\n";
  const sim::GenerateSummary gs = sim::Generate(
      g, [](int done, int total, const std::string& name, const sim::EpisodeStats& stats) {
        std::cerr << "intentsim demo:   " << done << "/" << total << " " << name << ": "
                  << stats.actions << " actions, " << stats.seconds << " s\n";
      });
  std::cerr << "intentsim demo:   " << gs.recordings << " recordings (" << gs.skipped
            << " already there), " << gs.actions << " actions generated, " << gs.seconds
            << " s simulated\n";
  if (gs.stopped) throw Interrupted();

  // 2. Train every variant on participants 1, 2, 4, 5.
  const auto train = sim::OpenParticipants(data.string(), kTrainParticipants);
  const auto test = sim::OpenParticipants(data.string(), kTestParticipants);
  std::cerr << "intentsim demo: [2/5] training " << kVariants.size() << " variants on "
            << train.size() << " recordings of participants 1, 2, 4, 5\n";
  const std::vector<predictor::NamedModel> models =
      TrainVariants(Views(train), o.threads, o.seed, models_dir);

  // 3. Evaluate on participants 6, 7.
  std::cerr << "intentsim demo: [3/5] evaluating on " << test.size()
            << " recordings of participants 6, 7\n";
  const predictor::EvaluationResult result =
      predictor::Evaluate(Views(test), models, {}, [](int, int) { ThrowIfInterrupted(); });
  WriteTextFile((out / "results.json").string(), EvaluationJson(result).dump(2) + "\n");
  render::PaperPlots figures = render::EvaluationPlots(result, "participants 6, 7");
  const auto buff = std::find_if(models.begin(), models.end(),
                                 [](const auto& m) { return m.name == "lstm-buff"; });
  const auto showcases = FindShowcases(test, buff->model);
  if (!showcases.empty()) {
    const Showcase& s = showcases.front();
    figures.segments.emplace_back(
        "segment_" + s.source->name() + "_" + std::to_string(s.prediction.pick.grasp),
        render::SegmentPlot(s.prediction, s.source->goals(), *buff->model, "gaze",
                            s.source->name() + ", grasp at frame " +
                                std::to_string(s.prediction.pick.grasp) +
                                ": gaze distance and lstm-buff score"));
  }
  const auto plot_files = render::WritePaperPlots(figures, plots.string());

  // 4. Snapshots.
  std::cerr << "intentsim demo: [4/5] rendering snapshots\n";
  const auto snapshot_files = RenderShowcases(showcases, "lstm-buff", snaps);

  // 5. Clips: the last 3 s of each showcase's approach, with lstm-buff's scores.
  std::cerr << "intentsim demo: [5/5] rendering clips\n";
  std::vector<std::string> clip_files;
  for (const Showcase& s : showcases) {
    VideoRequest r;
    r.data = data.string();
    r.recording = s.source->name();
    r.model = (models_dir / "lstm-buff.h5").string();
    r.out = (clips / (s.kind + ".mp4")).string();
    const predictor::PickSegment& pick = s.prediction.pick;
    r.from = std::max(pick.start, pick.grasp - static_cast<int>(3.0 * s.source->fps()));
    r.to = pick.grasp;
    r.force = true;  // the demo's own folder
    r.report = false;
    RenderVideo(r);
    clip_files.push_back(r.out);
  }

  std::cout << "\nintentsim demo: " << gs.recordings << " synthetic recordings, " << result.segments
            << " test pick segments (participants 6, 7)\n\n";
  std::cout << predictor::FormatAucTable(result) << "\n";
  std::cout << "models:    " << models_dir.string() << "/{lstm,lstm-select,lstm-buff,enhanced,"
            << "lstm-nogaze}.h5\n";
  std::cout << "results:   " << (out / "results.json").string() << "\n";
  std::cout << "plots:     " << plots.string() << " (" << plot_files.size() << " files)\n";
  std::cout << "snapshots: " << snaps.string() << " (" << snapshot_files.size() << " files";
  for (const Showcase& s : showcases) std::cout << ", " << s.kind;
  std::cout << ")\n";
  std::cout << "clips:     " << clips.string() << " (";
  for (size_t i = 0; i < clip_files.size(); ++i) {
    std::cout << (i ? ", " : "") << fs::path(clip_files[i]).filename().string();
  }
  std::cout << ")\n";
  std::cout << "data:      " << data.string() << " (MoGaze layout; try `intentsim inspect "
            << (data / "p6_1").string() << " --frame 100 --json`)\n";
  std::cout << "done in " << Since(t0) << " s\n";
  return 0;
}

const CommandRegistration kDemo(
    90, "demo",
    "The whole pipeline on the embedded MoGaze room: generate, train, evaluate, plot, render",
    [](CLI::App* sub) {
      auto o = std::make_shared<DemoOptions>();
      sub->add_option("--out", o->out, "output directory")->capture_default_str();
      sub->add_option("--seed", o->seed, "data set and training seed")
          ->capture_default_str()
          ->check(Seed64());
      sub->add_option("--threads", o->threads, "threads for generation and training")
          ->capture_default_str()
          ->check(AtLeast(1));
      sub->add_option("--actions", o->actions, "pick-and-place actions per recording")
          ->capture_default_str()
          ->check(Between(1, sim::kMaxActionsPerRecording, "actions per recording"));
      sub->add_flag("--force", o->force,
                    "reuse a non-empty --out folder (its recordings are kept, the rest replaced)");
      return [o] { return RunDemo(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
