// generate(), simulate_episode() and write_recording(): the synthetic MoGaze data from Python.
// Python code (progress callbacks, Ctrl-C) runs on the calling thread only: the generator's
// threads queue their progress, and the calling thread delivers it when the generator asks
// whether to stop (every 20 ms).
#include <pybind11/stl.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "bindings.h"
#include "intentsim/sim/generator.h"
#include "intentsim/sim/recording_io.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::python {
namespace {

// Between Generate's threads and Python: queued progress, Python errors, the stop flag.
class GenerateBridge {
 public:
  explicit GenerateBridge(py::object callback) : callback_(std::move(callback)) {}

  // Any thread.
  void Queue(int done, int total, const std::string& name, const sim::EpisodeStats& stats) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back({done, total, name, stats.frames});
  }

  // Any thread; the calling thread also delivers the progress and checks for Ctrl-C.
  bool Stop() {
    if (std::this_thread::get_id() == caller_ && !stop_) Deliver(/*check_signals=*/true);
    return stop_;
  }

  // After Generate: the rest of the progress, then the first Python error, if any.
  void Finish() {
    Deliver(/*check_signals=*/false);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  struct Event {
    int done, total;
    std::string name;
    int frames;
  };

  void Deliver(bool check_signals) {
    std::vector<Event> events;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      events.swap(pending_);
    }
    if (events.empty() && !check_signals) return;
    py::gil_scoped_acquire gil;
    try {
      if (check_signals && PyErr_CheckSignals() != 0) throw py::error_already_set();
      for (const Event& e : events) {
        if (!error_ && !callback_.is_none()) callback_(e.done, e.total, e.name, e.frames);
      }
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      stop_ = true;
    }
  }

  py::object callback_;
  std::thread::id caller_ = std::this_thread::get_id();
  std::mutex mutex_;
  std::vector<Event> pending_;
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
};

py::dict SummaryDict(const sim::GenerateSummary& s) {
  py::dict d;
  d["recordings"] = s.recordings;
  d["written"] = s.written;
  d["skipped"] = s.skipped;
  d["actions"] = s.actions;
  d["frames"] = s.frames;
  d["seconds"] = s.seconds;
  d["wall_sec"] = s.wall_sec;
  d["unreachable_frames"] = s.unreachable_frames;
  d["low_confidence_frames"] = s.low_confidence_frames;
  d["stopped"] = s.stopped;
  return d;
}

}  // namespace

void BindSim(py::module_& m) {
  m.def(
      "generate",
      [](const py::object& out, std::optional<std::string> scene, const py::object& participants,
         std::uint64_t seed, int threads, int actions, bool mogaze_sessions,
         std::pair<int, int> shard, py::object progress) {
        sim::GenerateOptions o;
        o.out_dir = PathFrom(out);
        if (scene) o.scene_file = *scene;
        o.participants = ParticipantsFrom(participants);
        o.seed = seed;
        o.threads = threads;
        o.actions_per_recording = actions;
        o.mogaze_sessions = mogaze_sessions;
        std::tie(o.shard_index, o.shard_count) = shard;
        GenerateBridge bridge(std::move(progress));
        o.stop = [&bridge] { return bridge.Stop(); };
        sim::GenerateSummary summary;
        {
          py::gil_scoped_release release;
          summary = sim::Generate(o, [&bridge](int done, int total, const std::string& name,
                                               const sim::EpisodeStats& stats) {
            bridge.Queue(done, total, name, stats);
          });
        }
        bridge.Finish();
        return SummaryDict(summary);
      },
      py::arg("out"), py::arg("scene") = py::none(), py::arg("participants") = "1-7",
      py::arg("seed") = 1, py::arg("threads") = 1, py::arg("actions") = 0,
      py::arg("mogaze_sessions") = true, py::arg("shard") = std::make_pair(1, 1),
      py::arg("progress") = py::none(),
      "generate(out, scene=None, participants='1-7', seed=1, threads=1, actions=0,\n"
      "         mogaze_sessions=True, shard=(1, 1), progress=None) -> dict\n\n"
      "As `intentsim generate`: simulates the recordings and writes them into `out` in the\n"
      "MoGaze layout with scene.xml and manifest.json; the same bytes for the same scene, seed\n"
      "and parameters whatever the thread count. `scene`: a scene JSON file (None: the\n"
      "embedded MoGaze room); `participants`: '1-7', a list or an int; `actions`: per\n"
      "recording (0: MoGaze-sized); `mogaze_sessions`: MoGaze's sessions (p1: 2, p6: 2, p7: 3)\n"
      "or one per participant; `shard`: (K, N). `progress(done, total, name, frames)` is\n"
      "called on this thread after each recording; an exception it raises (or Ctrl-C) stops\n"
      "the run with the complete recordings kept, then propagates. Returns the summary.");

  m.def(
      "simulate_episode",
      [](int participant, int session, int actions, std::uint64_t seed,
         std::optional<std::string> scene_file) {
        const std::shared_ptr<const sim::SceneModel> scene = SceneFrom(scene_file);
        sim::EpisodeSpec spec;
        spec.participant = participant;
        spec.session = session;
        spec.actions = actions;
        spec.seed = seed;
        // Ctrl-C cancels the simulation (asked between actions and every 10 s of frames).
        spec.cancel = [] {
          py::gil_scoped_acquire gil;
          return PyErr_CheckSignals() != 0;
        };
        try {
          py::gil_scoped_release release;
          return MakeHandle(
              sim::SimulateEpisode(*scene, sim::ParticipantParams::Default(participant), spec));
        } catch (const sim::EpisodeCancelled&) {
          throw py::error_already_set();
        }
      },
      py::arg("participant") = 1, py::arg("session") = 1, py::arg("actions") = 10,
      py::arg("seed") = 1, py::arg("scene") = py::none(),
      "simulate_episode(participant=1, session=1, actions=10, seed=1, scene=None) -> Recording\n\n"
      "Simulates one scripted episode in memory, without touching the disk: the recording\n"
      "that generate(..., seed=seed, actions=actions) writes as p<participant>_<session> and\n"
      "read_recording reads back (the same values). Raises ValueError on invalid parameters.");

  m.def(
      "write_recording",
      [](const py::object& prefix, const RecordingHandle& recording) {
        const std::string p = PathFrom(prefix);
        py::gil_scoped_release release;
        sim::WriteRecording(p, *recording.recording);
      },
      py::arg("prefix"), py::arg("recording"),
      "write_recording(prefix, recording): writes `recording` at `prefix` ('<dir>/p1_1') in the\n"
      "MoGaze layout, with <dir>/scene.xml. Raises RuntimeError naming the file on I/O failure.");
}

}  // namespace intentsim::python
