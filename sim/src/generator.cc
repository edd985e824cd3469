#include "intentsim/sim/generator.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "intentsim/sim/recording.h"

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

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read scene file '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteTextAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
    out << text;
    if (!out) throw std::runtime_error("write failed: '" + tmp.string() + "'");
  }
  fs::rename(tmp, path);
}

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
            {"look_ahead_probability", g.look_ahead_probability},
            {"path_fixation_share", g.path_fixation_share},
            {"head_dead_zone_deg", g.head_dead_zone_deg},
            {"head_gain", g.head_gain},
            {"eye_range_deg", g.eye_range_deg},
            {"blink_rate_per_min", g.blink_rate_per_min},
            {"dropout_rate_per_min", g.dropout_rate_per_min},
            {"bias_deg", g.bias_deg},
            {"noise_deg", g.noise_deg},
            {"drift_deg_per_10min", g.drift_deg_per_10min}}}};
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
  if (actions_per_recording < 0) {
    fail("GenerateOptions::actions_per_recording = " + std::to_string(actions_per_recording) +
         ". Violated constraint: >= 0 (0 = MoGaze-sized)");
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

GenerateSummary Generate(const GenerateOptions& options, const GenerateProgress& progress) {
  options.Validate();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string scene_text = options.scene_file.empty()
                                     ? std::string(SceneModel::EmbeddedText("mogaze"))
                                     : ReadText(options.scene_file);
  const SceneModel scene = options.scene_file.empty()
                               ? SceneModel::Default()
                               : SceneModel::Parse(scene_text, options.scene_file);
  const std::vector<RecordingSpec> all = PlanRecordings(options);
  const std::vector<RecordingSpec> mine = ShardRecordings(options);
  fs::create_directories(options.out_dir);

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
  WriteTextAtomically(fs::path(options.out_dir) / "manifest.json", manifest.dump(2) + "\n");

  GenerateSummary summary;
  summary.recordings = static_cast<int>(mine.size());
  std::vector<RecordingSpec> todo;
  for (const RecordingSpec& r : mine) {
    const fs::path human = fs::path(options.out_dir) / (r.name() + "_human_data.hdf5");
    if (fs::exists(human)) {
      ++summary.skipped;
    } else {
      todo.push_back(r);
    }
  }

  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  int done = summary.skipped;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (error) return;
      }
      try {
        const RecordingSpec& r = todo[i];
        EpisodeSpec spec;
        spec.participant = r.participant;
        spec.session = r.session;
        spec.actions = r.actions;
        spec.seed = options.seed;
        EpisodeStats stats;
        const Recording rec =
            SimulateEpisode(scene, ParticipantParams::Default(r.participant), spec, &stats);
        WriteRecording((fs::path(options.out_dir) / r.name()).string(), rec);
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.written;
        ++done;
        summary.actions += stats.actions;
        summary.frames += stats.frames;
        summary.seconds += stats.seconds;
        summary.unreachable_frames += stats.unreachable_frames;
        summary.low_confidence_frames += stats.low_confidence_frames;
        if (progress) progress(done, summary.recordings, r.name(), stats);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  const int n_threads = std::max(1, std::min<int>(options.threads, static_cast<int>(todo.size())));
  std::vector<std::thread> pool;
  for (int k = 1; k < n_threads; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  summary.wall_sec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace intentsim::sim
