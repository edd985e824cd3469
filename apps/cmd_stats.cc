// `intentsim stats DATA_DIR [--participants LIST] [--json OUT] [--contacts]`: how far a folder of
// recordings (real MoGaze or synthetic) is from the real MoGaze: S1 (zero-velocity forecast
// error) and S2 (mean head-gaze angle) by their published protocols beside the real figures, and
// plausibility statistics of the motion beside their limits (docs/stats.md).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "command.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/sim/motion_stats.h"
#include "intentsim/sim/scene_model.h"
#include "output.h"
#include "progress.h"

namespace intentsim::apps {
namespace {

using nlohmann::json;

struct StatsOptions {
  std::string data;
  std::string participants;  // empty: every participant of the folder
  std::string skip = "p3_1,p7_2";
  std::string json_out;
  bool force = false;
  int threads = 1;
  std::string gaze_direction = "humoro";
  bool contacts = false;
  int contact_step = 1;
  std::string scene;
};

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json Share(std::int64_t part, std::int64_t whole) {
  return whole ? json(static_cast<double>(part) / static_cast<double>(whole)) : json(nullptr);
}

std::string HorizonKey(int k) { return std::to_string(k * 1000 / 30) + "ms"; }

json ContactsJson(const sim::ContactSurvey& c) {
  json j = {{"step", c.step},
            {"frames_checked", c.frames_checked},
            {"frames_over_1cm", c.frames_over_1cm},
            {"frames_over_2cm", c.frames_over_2cm},
            {"deepest", nullptr}};
  if (c.deepest) {
    j["deepest"] = {{"depth_m", c.deepest->depth_m},
                    {"recording", c.deepest->recording},
                    {"frame", c.deepest->frame},
                    {"link", c.deepest->link},
                    {"body", c.deepest->body}};
  }
  return j;
}

json StatsJson(const sim::MotionStats& s, const sim::StatsParams& params) {
  json s1 = {{"windows", s.forecast_windows}, {"error_mm", json::object()}};
  bool s1_in_band = s.forecast_windows > 0;
  for (size_t c = 0; c < sim::kForecastHorizons.size(); ++c) {
    const int k = sim::kForecastHorizons[c];
    const auto v = s.ForecastErrorMm(k);
    s1["error_mm"][HorizonKey(k)] = Optional(v);
    const auto [lo, hi] = sim::RealForecastRangeMm(static_cast<int>(c));
    if (v) s1_in_band = s1_in_band && sim::InRealBand(*v, lo, hi);
  }
  s1["mean_mm"] = Optional(s.MeanForecastErrorMm());
  json per_horizon = json::array();
  for (int k = 1; k <= params.predicted_samples; ++k)
    per_horizon.push_back(Optional(s.ForecastErrorMm(k)));
  s1["per_horizon_mm"] = per_horizon;
  if (const auto m = s.MeanForecastErrorMm()) {
    const auto [lo, hi] = sim::RealForecastRangeMm(6);
    s1_in_band = s1_in_band && sim::InRealBand(*m, lo, hi);
  }
  s1["in_band"] = s1_in_band;

  const auto angle = s.HeadGazeAngleDeg();
  const auto [s2_lo, s2_hi] = sim::RealHeadGazeRangeDeg();
  json j;
  j["selection"] = {{"segments", s.segments},
                    {"segments_kept", s.segments_kept},
                    {"segments_s1", s.segments_s1},
                    {"frames", s.frames}};
  j["s1"] = s1;
  j["s2"] = {{"samples", s.head_gaze_samples},
             {"angle_deg", Optional(angle)},
             {"in_band", angle && sim::InRealBand(*angle, s2_lo, s2_hi)}};
  auto rotation = [](const sim::Histogram& h, std::int64_t over) {
    return json{{"speed_max_deg_per_sec", Optional(h.max())},
                {"speed_p999_deg_per_sec", Optional(h.Quantile(0.999))},
                {"frames_over_limit", over}};
  };
  j["head"] = rotation(s.head_speed_deg_per_sec, s.head_frames_over_limit);
  j["head"]["elevation_median_deg"] = Optional(s.head_elevation_deg.Quantile(0.5));
  j["neck"] = rotation(s.neck_speed_deg_per_sec, s.neck_frames_over_limit);
  j["gaze"] = {{"elevation_median_deg", Optional(s.gaze_elevation_deg.Quantile(0.5))}};
  j["wrist"] = {{"speed_max_m_per_sec", Optional(s.wrist_speed_m_per_sec.max())},
                {"speed_p999_m_per_sec", Optional(s.wrist_speed_m_per_sec.Quantile(0.999))},
                {"grasps", s.pregrasp_peak_speed_m_per_sec.size()},
                {"pregrasp_peak_median_m_per_sec", Optional(s.MedianPregraspPeak())}};
  j["walking"] = {{"frames", s.walking_frames},
                  {"share", Share(s.walking_frames, s.frames)},
                  {"speed_median_m_per_sec", Optional(s.walking_speed_m_per_sec.Quantile(0.5))},
                  {"foot_speed_median_m_per_sec", Optional(s.foot_speed_m_per_sec.Quantile(0.5))}};
  j["elbow"] = {{"angle_min_deg", Optional(s.elbow_angle_deg.min())},
                {"angle_p001_deg", Optional(s.elbow_angle_deg.Quantile(0.001))}};
  j["placed_objects"] = {{"releases", s.releases},
                         {"max_move_m", s.releases ? json(s.placed_max_move_m) : json(nullptr)},
                         {"moved_over_limit", s.releases_moved},
                         {"max_settling_m", s.releases ? json(s.settling_max_m) : json(nullptr)}};
  j["gaze_on_target"] = {{"grasps", s.grasps_with_gaze},
                         {"on_target", s.grasps_gaze_on_target},
                         {"share", Share(s.grasps_gaze_on_target, s.grasps_with_gaze)}};
  j["contacts"] = s.contacts ? ContactsJson(*s.contacts) : json(nullptr);
  return j;
}

json SummaryJson(const sim::StatsSummary& summary, const sim::StatsParams& params) {
  json j;
  j["folder"] = summary.folder;
  j["skipped"] = summary.skipped;
  j["params"] = {{"skip_recordings", params.skip_recordings},
                 {"min_gaze_confidence", params.min_gaze_confidence},
                 {"min_good_share", params.min_good_share},
                 {"sample_step_frames", params.sample_step_frames},
                 {"observed_samples", params.observed_samples},
                 {"predicted_samples", params.predicted_samples},
                 {"head_gaze_last_frames", params.head_gaze_last_frames},
                 {"humoro_gaze_direction", params.humoro_gaze_direction},
                 {"head_speed_limit_deg_per_sec", params.head_speed_limit_deg_per_sec},
                 {"pregrasp_window_sec", params.pregrasp_window_sec},
                 {"walking_speed_m_per_sec", params.walking_speed_m_per_sec},
                 {"walking_half_window_sec", params.walking_half_window_sec},
                 {"foot_half_window_sec", params.foot_half_window_sec},
                 {"settle_sec", params.settle_sec},
                 {"placed_move_limit_m", params.placed_move_limit_m},
                 {"gaze_lead_sec", params.gaze_lead_sec},
                 {"contacts", params.contacts},
                 {"contact_step", params.contact_step}};
  json s1 = json::array();
  for (const auto& r : sim::kRealZeroVelocityErrorMm) {
    json e = json::object();
    for (size_t c = 0; c < sim::kForecastHorizons.size(); ++c) {
      e[HorizonKey(sim::kForecastHorizons[c])] = r.error_mm[c];
    }
    s1.push_back({{"participant", r.participant}, {"error_mm", e}, {"mean_mm", r.error_mm[6]}});
  }
  json s2 = json::array();
  for (const auto& r : sim::kRealHeadGazeAngleDeg) {
    s2.push_back(
        {{"participant", r.participant}, {"test_deg", r.test_deg}, {"others_deg", r.other_deg}});
  }
  j["real"] = {{"s1", s1}, {"s2", s2}, {"band_margin", sim::kRealBandMargin}};
  j["recordings"] = json::array();
  for (const auto& r : summary.recordings) {
    json e = StatsJson(r.stats, params);
    e["recording"] = r.name;
    e["participant"] = r.participant;
    j["recordings"].push_back(e);
  }
  j["participants"] = json::array();
  for (const auto& [p, stats] : summary.participants) {
    json e = StatsJson(stats, params);
    e["participant"] = p;
    j["participants"].push_back(e);
  }
  j["overall"] = StatsJson(summary.overall, params);
  return j;
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ",") {
    if (c == ',' || c == ' ') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  return out;
}

int RunStats(const StatsOptions& o) {
  if (!o.json_out.empty())
    CheckOutputFile("--json", o.json_out, o.force, CommandInputs(o.data, {o.scene}));
  AcceptInterrupts();
  sim::StatsParams params;
  params.skip_recordings = o.skip == "none" ? std::vector<std::string>{} : SplitList(o.skip);
  params.humoro_gaze_direction = o.gaze_direction == "humoro";
  params.contacts = o.contacts;
  params.contact_step = o.contact_step;
  const std::vector<int> participants =
      o.participants.empty() ? std::vector<int>{} : predictor::ParseParticipants(o.participants);
  std::optional<sim::SceneModel> scene;
  if (o.contacts) {
    scene = o.scene.empty() ? sim::SceneModel::Default() : sim::SceneModel::Load(o.scene);
  }

  ProgressLine line;
  auto progress = [&](int done, int total) {
    ThrowIfInterrupted();
    const int percent = 100 * done / total;
    line.Update(percent, "intentsim stats: " + std::to_string(done) + "/" + std::to_string(total) +
                             " recordings (" + std::to_string(percent) + "%)");
  };
  const sim::StatsSummary summary = sim::ComputeFolderStats(o.data, participants, params, o.threads,
                                                            progress, scene ? &*scene : nullptr);
  ThrowIfInterrupted();
  if (!o.json_out.empty()) WriteTextFile(o.json_out, SummaryJson(summary, params).dump(2) + "\n");
  std::cout << sim::FormatStatsTable(summary, params);
  if (!o.json_out.empty()) std::cout << "wrote " << o.json_out << "\n";
  return 0;
}

const CommandRegistration kStats(
    45, "stats",
    "How far a folder of recordings is from the real MoGaze: S1, S2 and plausibility statistics",
    [](CLI::App* sub) {
      auto o = std::make_shared<StatsOptions>();
      sub->add_option("data", o->data, "folder of recordings (pP_S_*.hdf5), real or synthetic")
          ->required();
      sub->add_option("--participants", o->participants,
                      "participants, e.g. 1,2,6,7 or 1-7 (default: every one in the folder)");
      sub->add_option("--skip", o->skip,
                      "recordings left out, comma-separated, or 'none' (the published protocols "
                      "leave out p3_1, without gaze, and p7_2, poor gaze)")
          ->capture_default_str();
      sub->add_option("--json", o->json_out, "also write the statistics to this file (JSON)");
      sub->add_flag("--force", o->force, "overwrite --json when it exists");
      o->threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      sub->add_option("--threads", o->threads, "recordings measured in parallel")
          ->capture_default_str()
          ->check(AtLeast(1));
      sub->add_option("--gaze-direction", o->gaze_direction,
                      "world gaze direction: humoro's normalize(R g - p), as the published "
                      "protocols, or the exact normalize(R g)")
          ->check(CLI::IsMember({"humoro", "exact"}))
          ->capture_default_str();
      sub->add_flag("--contacts", o->contacts,
                    "also measure how deep the body goes into the furniture (as inspect "
                    "--contacts; about a second per 75,000 frames)");
      sub->add_option("--contact-step", o->contact_step, "check every N-th frame for --contacts")
          ->capture_default_str()
          ->check(AtLeast(1));
      sub->add_option("--scene", o->scene,
                      "scene file for --contacts (default: the embedded MoGaze room)");
      return [o] { return RunStats(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
