// Fuzzes the judging half of `intentsim check` (sim::JudgeEpisode after sim::Episode::Parse):
// episode text that parses is simulated and every expectation judged against the recording, with
// the predictors it names (baselines; a model alias stands in as the gaze baseline) and the report
// formatted. episode_fuzz covers the parser and its validation; this target the checks.
// Simulating is the slow part (about a second per action under the sanitizers), so episodes are
// bounded: at most two actions, idle and gaze lead times of at most 2 s (longer ones are skipped,
// not failed), and the last recording is kept for the next input whose episode differs only in
// its name, description, models or expectations, which is what most mutations change. Scene
// files resolve against a scratch folder holding `room.json`. Rejections are
// std::invalid_argument (a script the simulator refuses, an action without a pick) or
// std::runtime_error (a scene file that cannot be read); anything else is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "intentsim/predictor/features.h"
#include "intentsim/predictor/predictor.h"
#include "intentsim/sim/episode_check.h"

namespace {

namespace fs = std::filesystem;
using namespace intentsim;

constexpr std::size_t kMaxActions = 2;
constexpr double kMaxSec = 2.0;

fs::path g_scratch;  // the folder scene file names resolve against, with `room.json` in it
// The last simulation and what it was made from: the input's JSON without the fields that do
// not change what is simulated.
std::string g_cached_key;
std::shared_ptr<const sim::Recording> g_cached;

void RemoveCheckScratch() {
  std::error_code ec;
  fs::remove_all(g_scratch, ec);
}

void Require(bool condition) {
  if (!condition) __builtin_trap();
}

bool Bounded(const sim::Episode& ep) {
  if (ep.spec.script.size() > kMaxActions) return false;
  for (const sim::ScriptedAction& a : ep.spec.script) {
    if (a.idle_sec.value_or(0.0) > kMaxSec || a.gaze_lead_sec.value_or(0.0) > kMaxSec) {
      return false;
    }
  }
  return true;
}

std::string SimulationKey(std::string_view text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return {};
  for (const char* field : {"name", "description", "models", "expect"}) j.erase(field);
  return j.dump();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_scratch = fs::temp_directory_path() / ("episode_check_fuzz-" + std::to_string(::getpid()));
  fs::create_directories(g_scratch);
  std::ofstream(g_scratch / "room.json") << sim::SceneModel::EmbeddedText("mogaze");
  std::atexit(RemoveCheckScratch);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<sim::Episode> parsed;
  try {
    parsed = sim::Episode::Parse(text, "fuzz.json", g_scratch.string());
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::runtime_error&) {
    return 0;
  }
  const sim::Episode& ep = *parsed;
  if (!Bounded(ep)) return 0;
  const sim::PredictorFactory predictors = [&ep](const std::string& name) {
    const bool model = ep.models.count(name) > 0;
    return std::unique_ptr<predictor::Predictor>(std::make_unique<predictor::SingleCuePredictor>(
        predictor::FeatureIndex(model ? "gaze" : name)));
  };
  const std::string key = SimulationKey(text);
  try {
    if (key.empty() || key != g_cached_key || g_cached == nullptr) {
      g_cached.reset();
      g_cached_key = key;
      g_cached = std::make_shared<const sim::Recording>(
          sim::SimulateEpisode(ep.scene, ep.participant, ep.spec));
    }
    const sim::EpisodeResult result = sim::JudgeEpisode(ep, g_cached, predictors);
    Require(result.results.size() == ep.expectations.size());
    Require(result.frames > 0);
    for (const sim::ExpectationResult& r : result.results) Require(!r.observed.empty());
    Require(!sim::FormatEpisodeResult(result).empty());
  } catch (const std::invalid_argument&) {
    return 0;  // a script the simulator refuses, an action that made no pick
  }
  return 0;
}
