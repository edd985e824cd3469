// Fuzzes the episode parser of `intentsim check` (sim::Episode::Parse, scenes/episodes/*.json)
// with arbitrary text; the corpus starts from the shipped episodes and the dictionary holds the
// schema's field names. Scene files resolve against a scratch folder holding `room.json` (the
// MoGaze room). An episode that parses must be usable as `check` uses it: its participant and
// spec validate, every expectation names an action of the script, a target of the scene and a
// window before the grasp, its predictors are made for the scene's goals and the report formats.
// It is not simulated: one action takes seconds under the sanitizers. Rejections are
// std::invalid_argument (std::runtime_error for a scene file that cannot be read) with a message;
// anything else (a crash, a sanitizer report, a hang) is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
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

// The folder scene file names resolve against, with `room.json` in it.
fs::path g_scratch;

void RemoveScratch() {
  std::error_code ec;
  fs::remove_all(g_scratch, ec);
}

void Require(bool condition) {
  if (!condition) __builtin_trap();
}

// What Parse promises of every episode it returns.
void CheckParsed(const sim::Episode& ep) {
  ep.participant.Validate();
  ep.spec.Validate();
  const predictor::GoalSet& goals = ep.scene.goal_set();
  Require(!ep.spec.script.empty() && ep.spec.actions == static_cast<int>(ep.spec.script.size()));
  for (const sim::ScriptedAction& a : ep.spec.script) {
    Require(goals.Find(a.object).has_value() && ep.scene.FindPlacement(a.placement).has_value());
  }
  Require(!ep.expectations.empty());
  for (const sim::EpisodeExpectation& e : ep.expectations) {
    Require(e.action >= 0 && e.action < ep.spec.actions && !e.text.empty());
    using Kind = sim::EpisodeExpectation::Kind;
    switch (e.kind) {
      case Kind::kPredicts:
      case Kind::kVisible:
        Require(goals.Find(e.target).has_value());
        break;
      case Kind::kMacro:
        Require(goals.FindLocation(e.target).has_value());
        break;
      case Kind::kGazeHits:
        Require(ep.scene.FindBody(e.target).has_value());
        break;
    }
    if (e.kind != Kind::kGazeHits) {
      Require(e.from_sec < e.to_sec && e.to_sec <= 0.0 && e.from_sec >= -600.0);
    }
  }
}

// Baselines by feature name; a model alias stands in as the gaze baseline.
sim::PredictorFactory Baselines(const sim::Episode& ep) {
  return [&ep](const std::string& name) -> std::unique_ptr<predictor::Predictor> {
    const bool model = ep.models.count(name) > 0;
    return std::make_unique<predictor::SingleCuePredictor>(
        predictor::FeatureIndex(model ? "gaze" : name));
  };
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_scratch = fs::temp_directory_path() / ("episode_fuzz-" + std::to_string(::getpid()));
  fs::create_directories(g_scratch);
  std::ofstream(g_scratch / "room.json") << sim::SceneModel::EmbeddedText("mogaze");
  std::atexit(RemoveScratch);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::optional<sim::Episode> parsed;
  try {
    parsed = sim::Episode::Parse(std::string_view(reinterpret_cast<const char*>(data), size),
                                 "fuzz.json", g_scratch.string());
  } catch (const std::invalid_argument&) {
    return 0;  // a rejection with a message: what the parser must do with bad input
  } catch (const std::runtime_error&) {
    return 0;  // a scene file that cannot be read
  }
  const sim::Episode& ep = *parsed;
  try {
    CheckParsed(ep);
  } catch (const std::invalid_argument&) {
    return 0;  // parameters the simulator refuses with a message (a derived participant)
  }
  const sim::PredictorFactory predictors = Baselines(ep);
  sim::EpisodeResult report;
  report.name = ep.name;
  for (const sim::EpisodeExpectation& e : ep.expectations) {
    if (!e.predictor.empty()) predictors(e.predictor)->Reset(ep.scene.goal_set());
    report.results.push_back({e, false, "not run"});
  }
  Require(!sim::FormatEpisodeResult(report).empty());
  return 0;
}
