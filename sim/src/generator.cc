#include "intentsim/sim/generator.h"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "atomic_file.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/predictor/start_thread.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_io.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// MoGaze's sessions per participant (p1_1, p1_2, p2_1, p3_1, ..., p6_2, p7_1..p7_3).
int MoGazeSessions(int participant) {
  switch (participant) {
    case 1:
    case 6:
      return 2;
    case 7:
      return 3;
    default:
      return 1;
  }
}

constexpr int kMoGazeActionsPerRecording = 148;  // 1627 actions / 11 recordings

json ParticipantJson(const ParticipantParams& p) {
  const MotionParams& m = p.motion;
  const GazeParams& g = p.gaze;
  return {{"participant", p.participant},
          {"height_scale", p.height_scale},
          {"arm_scale", p.arm_scale},
          {"has_gaze", p.has_gaze},
          {"motion",
           {{"walk_speed", m.walk_speed},
            {"walk_ramp_sec", m.walk_ramp_sec},
            {"carry_speed_factor", m.carry_speed_factor},
            {"turn_rate_deg_per_sec", m.turn_rate_deg_per_sec},
            {"reach_duration_sec", m.reach_duration_sec},
            {"reach_duration_sd_sec", m.reach_duration_sd_sec},
            {"place_duration_factor", m.place_duration_factor},
            {"hand_turn_share", m.hand_turn_share},
            {"side_grasp_tilt_deg", m.side_grasp_tilt_deg},
            {"grasp_hold_sec", m.grasp_hold_sec},
            {"release_hold_sec", m.release_hold_sec},
            {"retract_sec", m.retract_sec},
            {"idle_median_sec", m.idle_median_sec},
            {"idle_sigma_log", m.idle_sigma_log},
            {"decide_median_sec", m.decide_median_sec},
            {"stride_length", m.stride_length},
            {"stand_off", m.stand_off}}},
          {"gaze",
           {{"lead_median_sec", g.lead_median_sec},
            {"lead_sigma_log", g.lead_sigma_log},
            {"short_lead_probability", g.short_lead_probability},
            {"late_lead_probability", g.late_lead_probability},
            {"neighbour_share", g.neighbour_share},
            {"switch_object_share", g.switch_object_share},
            {"exit_delay_median_sec", g.exit_delay_median_sec},
            {"place_lead_min_sec", g.place_lead_min_sec},
            {"fixation_median_sec", g.fixation_median_sec},
            {"distractor_rate_hz", g.distractor_rate_hz},
            {"idle_distractor_rate_hz", g.idle_distractor_rate_hz},
            {"idle_next_object_share", g.idle_next_object_share},
            {"look_ahead_probability", g.look_ahead_probability},
            {"path_fixation_share", g.path_fixation_share},
            {"head_dead_zone_deg", g.head_dead_zone_deg},
            {"head_gain", g.head_gain},
            {"eye_range_deg", g.eye_range_deg},
            {"eye_rest_pitch_deg", g.eye_rest_pitch_deg},
            {"blink_rate_per_min", g.blink_rate_per_min},
            {"dropout_rate_per_min", g.dropout_rate_per_min},
            {"bias_deg", g.bias_deg},
            {"noise_deg", g.noise_deg},
            {"drift_deg_per_10min", g.drift_deg_per_10min}}}};
}

// The parameters that make two runs' recordings the same, as the manifest and each recording's
// human_data store them (attribute name, value).
using Identity = std::vector<std::pair<std::string, std::string>>;

Identity RunIdentity(const GenerateOptions& o, const std::string& scene_hash) {
  const int actions =
      o.actions_per_recording > 0 ? o.actions_per_recording : kMoGazeActionsPerRecording;
  return {{"generator", kGeneratorVersion},
          {"seed", std::to_string(o.seed)},
          {"actions_per_recording", std::to_string(actions)},
          {"scene_hash_fnv1a64", scene_hash}};
}

// The first difference of `found` (the attributes of a recording or the manifest's fields) from
// `wanted`, as "seed 1 (this run: 2)", or "" when they agree.
std::string IdentityDifference(const std::map<std::string, std::string>& found,
                               const Identity& wanted) {
  for (const auto& [name, value] : wanted) {
    const auto it = found.find(name);
    if (it == found.end()) return name + " missing (this run: " + value + ")";
    if (it->second != value) return name + " " + it->second + " (this run: " + value + ")";
  }
  return "";
}

// The identity fields of manifest.json in `dir` (empty when there is none).
std::map<std::string, std::string> ManifestIdentity(const fs::path& manifest_file) {
  std::map<std::string, std::string> out;
  if (!fs::exists(manifest_file)) return out;
  json m;
  try {
    std::ifstream in(manifest_file);
    m = json::parse(in);
    out["generator"] = m.at("generator").get<std::string>();
    out["seed"] = std::to_string(m.at("seed").get<std::uint64_t>());
    out["actions_per_recording"] = std::to_string(m.at("actions_per_recording").get<int>());
    out["scene_hash_fnv1a64"] = m.at("scene").at("hash_fnv1a64").get<std::string>();
  } catch (const json::exception& e) {
    out["generator"] = "unreadable manifest";
  }
  return out;
}

// What Generate and its workers share.
struct Run {
  Run(const GenerateOptions& o, const GenerateProgress& p, const SceneModel& s, Identity id)
      : options(o), progress(p), scene(s), identity(std::move(id)) {}
  const GenerateOptions options;
  const GenerateProgress progress;
  const SceneModel scene;
  const Identity identity;  // stored in every recording
  std::vector<RecordingSpec> todo;
  std::mutex mutex;  // guards everything below
  std::condition_variable changed;
  size_t next = 0;  // index of the next recording of `todo` to simulate
  int running = 0;  // workers that have not returned
  bool stopped = false;
  std::exception_ptr error;
  GenerateSummary summary;
  int done = 0;  // recordings complete on disk (skipped + written)

  // Under `mutex`: whether the workers are to stop taking or writing recordings.
  bool Over() {
    if (!stopped && options.stop && options.stop()) stopped = true;
    return stopped || error != nullptr;
  }
};

// Writes a simulated recording and counts it in the summary. It runs on a thread of its own, so
// that its worker simulates the next recording meanwhile: the writes wait for the disk (they go
// around the page cache, h5::MemoryFile::WriteToDisk), not for a core.
void WriteAndCount(Run& r, const RecordingSpec& spec, const Recording& rec,
                   const EpisodeStats& stats) {
  std::exception_ptr error;
  try {
    WriteRecording((fs::path(r.options.out_dir) / spec.name()).string(), rec);
  } catch (...) {
    error = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!error) {
    try {
      GenerateSummary& s = r.summary;
      ++s.written;
      ++r.done;
      s.actions += stats.actions;
      s.frames += stats.frames;
      s.seconds += stats.seconds;
      s.unreachable_frames += stats.unreachable_frames;
      s.low_confidence_frames += stats.low_confidence_frames;
      if (r.progress) r.progress(r.done, s.recordings, spec.name(), stats);
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (error && !r.error) r.error = error;
}

// One worker: simulates the next recording and hands it to a writer thread, until none is left,
// a recording failed or the run is stopped. At most two recordings are held, the one simulated
// and the one written. A stop cancels the recording being simulated (within one action or
// 10 s of frames); the recording being written is completed.
void Work(Run& r) {
  std::thread writer;  // writing the previous recording
  std::exception_ptr error;
  try {
    for (;;) {
      RecordingSpec spec;
      {
        std::lock_guard<std::mutex> lock(r.mutex);
        if (r.Over() || r.next >= r.todo.size()) break;
        spec = r.todo[r.next++];
      }
      EpisodeSpec episode;
      episode.participant = spec.participant;
      episode.session = spec.session;
      episode.actions = spec.actions;
      episode.seed = r.options.seed;
      episode.cancel = [&r] {
        std::lock_guard<std::mutex> lock(r.mutex);
        return r.Over();
      };
      EpisodeStats stats;
      std::unique_ptr<Recording> rec;
      try {
        rec = std::make_unique<Recording>(SimulateEpisode(
            r.scene, ParticipantParams::Default(spec.participant), episode, &stats));
      } catch (const EpisodeCancelled&) {
        break;
      }
      for (const auto& [name, value] : r.identity) rec->attributes[name] = value;
      if (writer.joinable()) writer.join();
      {
        std::lock_guard<std::mutex> lock(r.mutex);
        if (r.Over()) break;
      }
      writer = predictor::StartThread(
          "the thread writing " + spec.name(),
          [&r, spec, stats, rec = std::move(rec)] { WriteAndCount(r, spec, *rec, stats); });
    }
  } catch (...) {
    error = std::current_exception();
  }
  if (writer.joinable()) writer.join();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (error && !r.error) r.error = error;
  --r.running;
  r.changed.notify_all();
}

// Refuses (or, with `replace`, removes) the recordings and manifest in the output folder that
// another run of other parameters wrote: kept, they would pass for this run's.
void RefuseOrReplaceForeignData(const GenerateOptions& o, const Identity& identity) {
  const fs::path manifest = fs::path(o.out_dir) / "manifest.json";
  std::vector<std::pair<std::string, std::string>> foreign;  // (file, difference)
  if (const auto found = ManifestIdentity(manifest); !found.empty()) {
    const std::string diff = IdentityDifference(found, identity);
    if (!diff.empty()) foreign.emplace_back(manifest.string(), diff);
  }
  for (const std::string& prefix : FindRecordings(o.out_dir)) {
    std::map<std::string, std::string> found;
    try {
      found = ReadRecordingAttributes(prefix);
    } catch (const std::runtime_error&) {
      found = {{"generator", "unreadable"}};
    }
    const std::string diff = IdentityDifference(found, identity);
    if (!diff.empty()) foreign.emplace_back(prefix + "_human_data.hdf5", diff);
  }
  if (foreign.empty()) return;
  if (!o.replace) {
    throw std::invalid_argument(
        "--out " + o.out_dir + ": holds data of other parameters: " + foreign.front().first +
        " has " + foreign.front().second +
        (foreign.size() > 1 ? ", and " + std::to_string(foreign.size() - 1) + " more file(s) differ"
                            : std::string()) +
        "; hint: choose another folder, or add --force to replace them");
  }
  for (const auto& [file, diff] : foreign) {
    if (file == manifest.string()) continue;  // rewritten below
    const std::string prefix = file.substr(0, file.size() - std::string("_human_data.hdf5").size());
    for (const char* stream : {"human_data", "gaze_data", "object_data", "segmentations"}) {
      fs::remove(prefix + "_" + stream + ".hdf5");
    }
  }
}

}  // namespace

std::string RecordingSpec::name() const {
  // Appended piecewise: GCC 12 warns (-Wrestrict) on "p" + std::string&& at -O2.
  std::string out = "p";
  out += std::to_string(participant);
  out += '_';
  out += std::to_string(session);
  return out;
}

void GenerateOptions::Validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (out_dir.empty())
    fail("GenerateOptions::out_dir is empty. Violated constraint: an output directory");
  if (participants.empty())
    fail("GenerateOptions::participants is empty. Violated constraint: at least one");
  for (int p : participants) {
    if (p < 1)
      fail("GenerateOptions::participants holds " + std::to_string(p) +
           ". Violated constraint: >= 1");
  }
  if (threads < 1)
    fail("GenerateOptions::threads = " + std::to_string(threads) +
         ". Violated constraint: threads >= 1");
  if (shard_count < 1 || shard_index < 1 || shard_index > shard_count) {
    fail("GenerateOptions::shard = " + std::to_string(shard_index) + "/" +
         std::to_string(shard_count) + ". Violated constraint: 1 <= K <= N");
  }
  if (actions_per_recording < 0 || actions_per_recording > kMaxActionsPerRecording) {
    fail("GenerateOptions::actions_per_recording = " + std::to_string(actions_per_recording) +
         ". Violated constraint: 0 <= actions_per_recording <= " +
         std::to_string(kMaxActionsPerRecording) + " (0 = MoGaze-sized)");
  }
}

std::vector<RecordingSpec> PlanRecordings(const GenerateOptions& options) {
  options.Validate();
  std::vector<int> participants = options.participants;
  std::sort(participants.begin(), participants.end());
  participants.erase(std::unique(participants.begin(), participants.end()), participants.end());
  std::vector<RecordingSpec> out;
  const int actions = options.actions_per_recording > 0 ? options.actions_per_recording
                                                        : kMoGazeActionsPerRecording;
  for (int p : participants) {
    const int sessions = options.mogaze_sessions ? MoGazeSessions(p) : 1;
    for (int s = 1; s <= sessions; ++s) out.push_back({p, s, actions});
  }
  return out;
}

std::vector<RecordingSpec> ShardRecordings(const GenerateOptions& options) {
  const std::vector<RecordingSpec> all = PlanRecordings(options);
  std::vector<RecordingSpec> out;
  for (size_t i = options.shard_index - 1; i < all.size(); i += options.shard_count) {
    out.push_back(all[i]);
  }
  return out;
}

std::string SceneHash(const std::string& scene_text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : scene_text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

namespace {

// The recording names a manifest lists, in its order; nullopt when it lists none readable.
std::optional<std::vector<std::string>> ManifestRecordings(const fs::path& manifest_file) {
  try {
    std::ifstream in(manifest_file);
    const json m = json::parse(in);
    std::vector<std::string> names;
    for (const json& r : m.at("recordings")) names.push_back(r.at("name").get<std::string>());
    return names;
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string Joined(const std::vector<std::string>& names, size_t at_most = 8) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < at_most; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > at_most) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

}  // namespace

VerifySummary VerifyDataSet(const std::vector<std::string>& dirs) {
  if (dirs.empty()) {
    throw std::invalid_argument("VerifyDataSet: no folder; hint: give the shards' output folders");
  }
  VerifySummary out;
  out.folders = static_cast<int>(dirs.size());
  // The first readable manifest is the reference the others and the recordings are held to.
  std::string reference_dir;
  Identity identity;
  std::vector<std::string> listed;
  for (const std::string& dir : dirs) {
    const fs::path manifest = fs::path(dir) / "manifest.json";
    if (!fs::is_directory(dir)) {
      out.problems.push_back(dir + ": not a folder");
      continue;
    }
    if (!fs::exists(manifest)) {
      out.problems.push_back(manifest.string() + ": missing (did this shard run?)");
      continue;
    }
    const std::map<std::string, std::string> found = ManifestIdentity(manifest);
    const auto names = ManifestRecordings(manifest);
    if (found.at("generator") == "unreadable manifest" || !names) {
      out.problems.push_back(manifest.string() + ": unreadable (not the JSON generate writes)");
      continue;
    }
    if (reference_dir.empty()) {
      reference_dir = dir;
      for (const char* key : {"generator", "seed", "actions_per_recording", "scene_hash_fnv1a64"}) {
        identity.emplace_back(key, found.at(key));
      }
      listed = *names;
      continue;
    }
    const std::string diff = IdentityDifference(found, identity);
    if (!diff.empty()) {
      out.problems.push_back(manifest.string() + ": other parameters than " + reference_dir +
                             "/manifest.json: " +
                             // "seed 2 (this run: 1)" reads "seed 2 (the reference: 1)" here
                             std::regex_replace(diff, std::regex("this run"), "the reference"));
    } else if (*names != listed) {
      out.problems.push_back(manifest.string() + ": lists other recordings than " + reference_dir +
                             "/manifest.json (" + std::to_string(names->size()) + " against " +
                             std::to_string(listed.size()) + ")");
    }
  }
  if (reference_dir.empty()) return out;
  out.recordings = static_cast<int>(listed.size());

  // Each listed recording: complete in some folder, with the manifest's parameters.
  for (const std::string& name : listed) {
    std::vector<std::string> why;  // per folder holding part of it
    bool complete = false;
    for (const std::string& dir : dirs) {
      const std::string prefix = (fs::path(dir) / name).string();
      if (!fs::exists(prefix + "_human_data.hdf5")) continue;
      const std::vector<std::string> missing = MissingRecordingFiles(prefix);
      if (!missing.empty()) {
        why.push_back(prefix + " lacks " + Joined(missing));
        continue;
      }
      std::map<std::string, std::string> found;
      try {
        found = ReadRecordingAttributes(prefix);
      } catch (const std::runtime_error& e) {
        why.push_back(e.what());
        continue;
      }
      const std::string diff = IdentityDifference(found, identity);
      if (!diff.empty()) {
        why.push_back(prefix + "_human_data.hdf5 has other parameters: " +
                      std::regex_replace(diff, std::regex("this run"), "the manifest"));
        continue;
      }
      complete = true;
    }
    if (complete) {
      ++out.complete;
    } else if (why.empty()) {
      out.problems.push_back("recording " + name + ": missing (in none of the " +
                             std::to_string(dirs.size()) + " folders)");
    } else {
      out.problems.push_back("recording " + name + ": incomplete: " + Joined(why));
    }
  }
  // Recordings the manifest does not list (another run's, or a foreign file).
  for (const std::string& dir : dirs) {
    if (!fs::is_directory(dir)) continue;
    std::vector<std::string> extra;
    for (const std::string& prefix : FindRecordings(dir)) {
      const std::string name = fs::path(prefix).filename().string();
      if (std::find(listed.begin(), listed.end(), name) == listed.end()) extra.push_back(name);
    }
    if (!extra.empty()) {
      out.problems.push_back(dir +
                             ": holds recordings the manifest does not list: " + Joined(extra));
    }
  }
  return out;
}

GenerateSummary Generate(const GenerateOptions& options, const GenerateProgress& progress) {
  options.Validate();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string scene_text = options.scene_file.empty()
                                     ? std::string(SceneModel::EmbeddedText("mogaze"))
                                     : predictor::ReadTextFile("--scene", options.scene_file);
  Run run(options, progress,
          options.scene_file.empty() ? SceneModel::Default()
                                     : SceneModel::Parse(scene_text, options.scene_file),
          RunIdentity(options, SceneHash(scene_text)));
  const SceneModel& scene = run.scene;
  const std::vector<RecordingSpec> all = PlanRecordings(options);
  const std::vector<RecordingSpec> mine = ShardRecordings(options);
  fs::create_directories(options.out_dir);
  RemoveOrphanedTemporaries(options.out_dir);
  RefuseOrReplaceForeignData(options, run.identity);

  // The manifest describes the whole data set, so every shard writes the same file.
  json manifest;
  manifest["generator"] = kGeneratorVersion;
  manifest["seed"] = options.seed;
  manifest["scene"] = {
      {"name", scene.name()},
      {"file", options.scene_file.empty() ? "embedded:mogaze" : options.scene_file},
      {"hash_fnv1a64", SceneHash(scene_text)}};
  manifest["fps"] = predictor::kMoGazeFps;
  manifest["mogaze_sessions"] = options.mogaze_sessions;
  manifest["actions_per_recording"] = options.actions_per_recording > 0
                                          ? options.actions_per_recording
                                          : kMoGazeActionsPerRecording;
  json recs = json::array();
  json people = json::array();
  std::vector<int> seen;
  for (const RecordingSpec& r : all) {
    recs.push_back({{"name", r.name()},
                    {"participant", r.participant},
                    {"session", r.session},
                    {"actions", r.actions},
                    {"gaze", ParticipantParams::Default(r.participant).has_gaze}});
    if (std::find(seen.begin(), seen.end(), r.participant) == seen.end()) {
      seen.push_back(r.participant);
      people.push_back(ParticipantJson(ParticipantParams::Default(r.participant)));
    }
  }
  manifest["recordings"] = recs;
  manifest["participants"] = people;
  WriteTextFileAtomically((fs::path(options.out_dir) / "manifest.json").string(),
                          manifest.dump(2) + "\n");

  run.summary.recordings = static_cast<int>(mine.size());
  for (const RecordingSpec& r : mine) {
    if (MissingRecordingFiles((fs::path(options.out_dir) / r.name()).string()).empty()) {
      ++run.summary.skipped;
    } else {
      run.todo.push_back(r);
    }
  }
  run.done = run.summary.skipped;

  const int n_threads =
      std::max(1, std::min<int>(options.threads, static_cast<int>(run.todo.size())));
  run.running = n_threads;
  std::vector<std::thread> pool;
  try {
    for (int k = 0; k < n_threads; ++k) {
      pool.push_back(predictor::StartThread(
          "generation thread " + std::to_string(k + 1) + " of " + std::to_string(n_threads), Work,
          std::ref(run)));
    }
    // A stop is noticed here too while every worker is busy simulating.
    std::unique_lock<std::mutex> lock(run.mutex);
    while (run.running > 0 && !run.Over()) {
      run.changed.wait_for(lock, std::chrono::milliseconds(20));
    }
  } catch (...) {
    // No thread for a worker, or `stop` threw: the workers started end within one action.
    std::lock_guard<std::mutex> lock(run.mutex);
    if (!run.error) run.error = std::current_exception();
  }
  for (std::thread& t : pool) t.join();
  if (run.error) std::rethrow_exception(run.error);
  GenerateSummary summary = run.summary;
  summary.stopped = run.stopped;
  summary.wall_sec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace intentsim::sim
