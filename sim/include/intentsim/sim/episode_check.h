#pragma once
// Scripted regression episodes: a scene, a scripted sequence of pick-and-place actions with fixed
// choices, and expectations on predictors ("the gaze baseline predicts cup_red from 1.5 s before
// the grasp"). `intentsim check` runs them; a predictor that regresses makes an expectation fail.
// The episode file schema is documented in docs/episodes.md.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "intentsim/predictor/predictor.h"
#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim {

/// One expectation of an episode, about one scripted action's approach (its pick segment).
struct EpisodeExpectation {
  enum class Kind {
    kPredicts,  ///< the predictor's goal is `target` at every frame of the window
    kMacro,     ///< the macro location of the predictor's goal is `target` in the window
    kGazeHits,  ///< the gaze ray's first hits during the approach include body `target`
    kVisible,   ///< goal `target` is visible from the eye at every frame of the window
  };
  Kind kind = Kind::kPredicts;
  bool negate = false;     ///< "not_predicts" / "not_macro" / "no_gaze_hit" / "occluded"
  std::string predictor;   ///< baseline feature name (e.g. "gaze") or a model alias
  int action = 0;          ///< index into the episode's actions
  std::string target;      ///< goal, location or body name
  double from_sec = -3.0;  ///< window start, seconds relative to the grasp (negative before)
  double to_sec = 0.0;     ///< window end (exclusive), seconds relative to the grasp
  std::string text;        ///< the expectation as a sentence, for reports
};

/// A parsed episode file.
struct Episode {
  std::string name;
  std::string description;
  std::string file;  ///< where it was read from (for messages)
  SceneModel scene;
  ParticipantParams participant;
  EpisodeSpec spec;  ///< with `script` filled from the file's actions
  /// Model aliases usable as predictors: alias -> model file path (resolved against the file).
  std::map<std::string, std::string> models;
  std::vector<EpisodeExpectation> expectations;

  /// Parses an episode. Relative paths (scene, models) resolve against `base_dir`. Throws
  /// std::invalid_argument naming `where`, the field and the reason.
  static Episode Parse(std::string_view json_text, const std::string& where,
                       const std::string& base_dir);
  /// Reads and parses an episode file. Throws std::runtime_error when unreadable.
  static Episode Load(const std::string& path);
};

/// What one expectation observed.
struct ExpectationResult {
  EpisodeExpectation expectation;
  bool passed = false;
  std::string observed;  ///< what was seen, e.g. "cup_red at 100% of 180 frames"
};

/// What one episode did.
struct EpisodeResult {
  std::string name;
  std::vector<ExpectationResult> results;
  int frames = 0;
  bool passed() const;
};

/// Makes the predictor called `name` (a baseline feature name or a model alias of the episode).
using PredictorFactory =
    std::function<std::unique_ptr<predictor::Predictor>(const std::string& name)>;

/// Baselines by feature name ("gaze", "cum_gaze", "rhand_euc", …) and the episode's models by
/// alias (loaded once). Throws std::invalid_argument naming an unknown predictor when asked.
PredictorFactory DefaultPredictors(const Episode& episode);

/// Simulates the episode and checks every expectation. Throws std::invalid_argument when the
/// simulation does not produce a pick segment for an action an expectation names.
EpisodeResult RunEpisode(const Episode& episode, const PredictorFactory& predictors);

/// Checks every expectation against `recording`, the simulation of `episode` (what RunEpisode
/// does after SimulateEpisode; apart so that the judging can be fuzzed on a recording simulated
/// once). Throws std::invalid_argument when the recording has no pick segment for an action an
/// expectation names, or its pick grasped another object than the script's.
EpisodeResult JudgeEpisode(const Episode& episode, std::shared_ptr<const Recording> recording,
                           const PredictorFactory& predictors);

/// The report lines of a result: one per expectation, "PASS"/"FAIL", the sentence, the observed.
std::string FormatEpisodeResult(const EpisodeResult& result);

}  // namespace intentsim::sim
