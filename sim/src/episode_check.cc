#include "intentsim/sim/episode_check.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "intentsim/predictor/ensemble.h"
#include "intentsim/predictor/evaluation.h"
#include "intentsim/predictor/features.h"
#include "intentsim/predictor/file_rules.h"
#include "intentsim/predictor/model.h"
#include "intentsim/sim/playback.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Windows start at most this long before the grasp (approaches last seconds; far larger values
// would overflow the frame arithmetic).
constexpr double kMaxWindowSec = 600.0;

[[noreturn]] void Fail(const std::string& where, const std::string& field,
                       const std::string& reason) {
  throw std::invalid_argument("episode " + where + ": " + field + ": " + reason);
}

void CheckKeys(const json& j, const std::string& where, const std::string& field,
               const std::set<std::string>& allowed) {
  if (!j.is_object()) Fail(where, field, "expected an object");
  for (const auto& [key, value] : j.items()) {
    if (!allowed.count(key)) {
      std::string known;
      for (const auto& a : allowed) known += (known.empty() ? "" : ", ") + a;
      Fail(where, field.empty() ? key : field + "." + key, "unknown field; known: " + known);
    }
  }
}

template <typename T>
T Get(const json& j, const std::string& key, const std::string& where, const std::string& field,
      const char* type) {
  if (!j.contains(key)) Fail(where, field + key, std::string("missing (expected ") + type + ")");
  const json& v = j.at(key);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // The JSON library converts a float or an integer out of range with a plain cast (undefined
    // behaviour, or a silent wrap), so whole numbers are checked here.
    if (v.is_number_unsigned() && std::in_range<T>(v.get<std::uint64_t>())) {
      return static_cast<T>(v.get<std::uint64_t>());
    }
    if (v.is_number_integer() && !v.is_number_unsigned() &&
        std::in_range<T>(v.get<std::int64_t>())) {
      return static_cast<T>(v.get<std::int64_t>());
    }
    Fail(where, field + key,
         std::string("expected ") + type + " from " +
             std::to_string(std::numeric_limits<T>::min()) + " to " +
             std::to_string(std::numeric_limits<T>::max()));
  } else {
    try {
      return v.get<T>();
    } catch (const json::exception&) {
      Fail(where, field + key, std::string("expected ") + type);
    }
  }
}

std::string Seconds(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << s << " s";
  return o.str();
}

std::string Window(const EpisodeExpectation& e) {
  const double frame = 1.0 / predictor::kMoGazeFps;
  if (std::abs(e.to_sec - e.from_sec - frame) < 1e-9) return "at " + Seconds(e.from_sec);
  return "from " + Seconds(e.from_sec) + " to " + Seconds(e.to_sec);
}

std::string Describe(const EpisodeExpectation& e) {
  const std::string act = "action " + std::to_string(e.action);
  switch (e.kind) {
    case EpisodeExpectation::Kind::kPredicts:
      return e.predictor + (e.negate ? " does not predict " : " predicts ") + e.target + " " +
             Window(e) + " before the grasp (" + act + ")";
    case EpisodeExpectation::Kind::kMacro:
      return e.predictor + (e.negate ? "'s location is not " : "'s location is ") + e.target + " " +
             Window(e) + " before the grasp (" + act + ")";
    case EpisodeExpectation::Kind::kGazeHits:
      return std::string("the gaze ray ") + (e.negate ? "never hits " : "hits ") + e.target +
             " during the approach (" + act + ")";
    case EpisodeExpectation::Kind::kVisible:
      return e.target + (e.negate ? " is occluded from the eye " : " is visible from the eye ") +
             Window(e) + " before the grasp (" + act + ")";
  }
  return "";
}

EpisodeExpectation ParseExpectation(const json& j, const std::string& where,
                                    const std::string& field, int num_actions) {
  CheckKeys(j, where, field,
            {"predictor", "action", "predicts", "not_predicts", "macro", "not_macro", "gaze_hits",
             "no_gaze_hit", "visible", "occluded", "from_sec", "to_sec", "at_sec"});
  EpisodeExpectation e;
  int kinds = 0;
  auto kind = [&](const char* key, EpisodeExpectation::Kind k, bool negate) {
    if (!j.contains(key)) return;
    ++kinds;
    e.kind = k;
    e.negate = negate;
    e.target = Get<std::string>(j, key, where, field + ".", "a name");
  };
  kind("predicts", EpisodeExpectation::Kind::kPredicts, false);
  kind("not_predicts", EpisodeExpectation::Kind::kPredicts, true);
  kind("macro", EpisodeExpectation::Kind::kMacro, false);
  kind("not_macro", EpisodeExpectation::Kind::kMacro, true);
  kind("gaze_hits", EpisodeExpectation::Kind::kGazeHits, false);
  kind("no_gaze_hit", EpisodeExpectation::Kind::kGazeHits, true);
  kind("visible", EpisodeExpectation::Kind::kVisible, false);
  kind("occluded", EpisodeExpectation::Kind::kVisible, true);
  if (kinds != 1) {
    Fail(where, field,
         "needs exactly one of predicts, not_predicts, macro, not_macro, gaze_hits, no_gaze_hit, "
         "visible, occluded");
  }
  e.action = j.contains("action") ? Get<int>(j, "action", where, field + ".", "an integer") : 0;
  if (e.action < 0 || e.action >= num_actions) {
    Fail(where, field + ".action",
         std::to_string(e.action) + " is not an action index (the episode has " +
             std::to_string(num_actions) + ")");
  }
  const bool needs_predictor =
      e.kind == EpisodeExpectation::Kind::kPredicts || e.kind == EpisodeExpectation::Kind::kMacro;
  if (needs_predictor) {
    e.predictor = Get<std::string>(j, "predictor", where, field + ".", "a predictor name");
  } else if (j.contains("predictor")) {
    Fail(where, field + ".predictor", "only predicts and macro expectations name a predictor");
  }
  if (e.kind != EpisodeExpectation::Kind::kGazeHits) {
    if (j.contains("at_sec")) {
      if (j.contains("from_sec") || j.contains("to_sec")) {
        Fail(where, field, "give either at_sec or from_sec/to_sec, not both");
      }
      e.from_sec = Get<double>(j, "at_sec", where, field + ".", "seconds");
      e.to_sec = e.from_sec + 1.0 / predictor::kMoGazeFps;
    } else {
      e.from_sec =
          j.contains("from_sec") ? Get<double>(j, "from_sec", where, field + ".", "seconds") : -3.0;
      e.to_sec =
          j.contains("to_sec") ? Get<double>(j, "to_sec", where, field + ".", "seconds") : 0.0;
    }
    if (!(e.from_sec < e.to_sec) || e.to_sec > 0.0 || e.from_sec < -kMaxWindowSec) {
      std::ostringstream window;
      window << "[" << e.from_sec << ", " << e.to_sec << ")";
      Fail(where, field,
           "window " + window.str() +
               " s must be non-empty, end at or before the grasp (to_sec <= 0) and start at most " +
               std::to_string(static_cast<int>(kMaxWindowSec)) + " s before it");
    }
  } else if (j.contains("at_sec") || j.contains("from_sec") || j.contains("to_sec")) {
    Fail(where, field, "gaze_hits takes no time window (it covers the approach)");
  }
  e.text = Describe(e);
  return e;
}

// Per-frame view of one approach: what the predictor chose, where that goal stood, what the gaze
// ray hit first.
struct Approach {
  predictor::PickSegment pick;
  std::vector<int> frames;
};

}  // namespace

Episode Episode::Parse(std::string_view json_text, const std::string& where,
                       const std::string& base_dir) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers beyond double
    Fail(where, "(file)", std::string("not valid JSON: ") + e.what());
  }
  CheckKeys(doc, where, "",
            {"name", "description", "scene", "participant", "gaze", "seed", "start_placements",
             "actions", "models", "expect"});
  Episode ep;
  ep.file = where;
  ep.name = Get<std::string>(doc, "name", where, "", "a string");
  if (doc.contains("description")) {
    ep.description = Get<std::string>(doc, "description", where, "", "a string");
  }
  const std::string scene = doc.contains("scene")
                                ? Get<std::string>(doc, "scene", where, "", "a scene name or file")
                                : "mogaze";
  const auto embedded = SceneModel::EmbeddedNames();
  if (std::find(embedded.begin(), embedded.end(), scene) != embedded.end()) {
    ep.scene = SceneModel::Embedded(scene);
  } else {
    const fs::path path = fs::path(base_dir) / scene;
    if (!fs::exists(path)) {
      Fail(where, "scene",
           "'" + scene + "' is neither an embedded scene (mogaze, two_tables) nor a file");
    }
    ep.scene = SceneModel::Load(path.string());
  }
  const int participant =
      doc.contains("participant") ? Get<int>(doc, "participant", where, "", "an integer") : 1;
  if (participant < 1) Fail(where, "participant", "must be >= 1");
  ep.participant = ParticipantParams::Default(participant);
  if (doc.contains("gaze"))
    ep.participant.has_gaze = Get<bool>(doc, "gaze", where, "", "true/false");
  ep.spec.participant = participant;
  ep.spec.seed =
      doc.contains("seed") ? Get<std::uint64_t>(doc, "seed", where, "", "an integer") : 1;
  if (doc.contains("start_placements")) {
    const json& sp = doc["start_placements"];
    if (!sp.is_object()) Fail(where, "start_placements", "expected {object: placement}");
    for (const auto& [object, placement] : sp.items()) {
      if (!ep.scene.FindBody(object)) {
        Fail(where, "start_placements." + object, "no such body in scene " + ep.scene.name());
      }
      if (!placement.is_string() || !ep.scene.FindPlacement(placement.get<std::string>())) {
        Fail(where, "start_placements." + object, "expected a placement name of the scene");
      }
      ep.spec.start_placements.emplace_back(object, placement.get<std::string>());
    }
  }
  if (!doc.contains("actions") || !doc["actions"].is_array() || doc["actions"].empty()) {
    Fail(where, "actions", "expected a non-empty array of actions");
  }
  for (size_t i = 0; i < doc["actions"].size(); ++i) {
    const json& a = doc["actions"][i];
    const std::string field = "actions[" + std::to_string(i) + "]";
    CheckKeys(
        a, where, field,
        {"object", "placement", "gaze_lead_sec", "distractors", "look_at_object", "idle_sec"});
    ScriptedAction action;
    action.object = Get<std::string>(a, "object", where, field + ".", "a goal name");
    if (!ep.scene.goal_set().Find(action.object)) {
      Fail(where, field + ".object",
           "'" + action.object + "' is not a goal of scene " + ep.scene.name());
    }
    action.placement = Get<std::string>(a, "placement", where, field + ".", "a placement name");
    if (!ep.scene.FindPlacement(action.placement)) {
      Fail(where, field + ".placement",
           "'" + action.placement + "' is not a placement of scene " + ep.scene.name());
    }
    // Times are bounded before anything is simulated: "idle_sec": 1e7 made `check` grow without
    // limit, and 1e300 overflowed the frame arithmetic.
    auto seconds = [&](const char* key, double max) {
      const double v = Get<double>(a, key, where, field + ".", "seconds");
      if (!(v >= 0.0 && v <= max)) {
        std::ostringstream text;
        text << v << " s is outside 0 to " << max << " s; hint: docs/reliability.md, \"Limits\"";
        Fail(where, field + "." + key, text.str());
      }
      return v;
    };
    if (a.contains("gaze_lead_sec"))
      action.gaze_lead_sec = seconds("gaze_lead_sec", kMaxGazeLeadSec);
    if (a.contains("distractors")) {
      action.distractors =
          Get<std::vector<std::string>>(a, "distractors", where, field + ".", "a list of names");
      for (const auto& d : action.distractors) {
        if (!ep.scene.FindBody(d)) {
          Fail(where, field + ".distractors", "'" + d + "' is not a body of the scene");
        }
      }
    }
    if (a.contains("look_at_object")) {
      action.look_at_object = Get<bool>(a, "look_at_object", where, field + ".", "true/false");
    }
    if (a.contains("idle_sec")) {
      action.idle_sec = seconds("idle_sec", kMaxIdleSec);
    }
    ep.spec.script.push_back(std::move(action));
  }
  ep.spec.actions = static_cast<int>(ep.spec.script.size());
  if (doc.contains("models")) {
    const json& m = doc["models"];
    if (!m.is_object()) Fail(where, "models", "expected {alias: model file}");
    for (const auto& [alias, path] : m.items()) {
      if (!path.is_string()) Fail(where, "models." + alias, "expected a file path");
      ep.models[alias] = (fs::path(base_dir) / path.get<std::string>()).string();
    }
  }
  if (!doc.contains("expect") || !doc["expect"].is_array() || doc["expect"].empty()) {
    Fail(where, "expect", "expected a non-empty array of expectations");
  }
  const auto& features = predictor::FeatureNames();
  for (size_t i = 0; i < doc["expect"].size(); ++i) {
    const std::string field = "expect[" + std::to_string(i) + "]";
    EpisodeExpectation e =
        ParseExpectation(doc["expect"][i], where, field, static_cast<int>(ep.spec.script.size()));
    if (!e.predictor.empty() && !ep.models.count(e.predictor) &&
        std::find(features.begin(), features.end(), e.predictor) == features.end()) {
      Fail(where, field + ".predictor",
           "'" + e.predictor + "' is neither a baseline (gaze, cum_gaze, rhand_euc, ...) nor a " +
               "model alias of \"models\"");
    }
    const bool names_goal = e.kind == EpisodeExpectation::Kind::kPredicts ||
                            e.kind == EpisodeExpectation::Kind::kVisible;
    if (names_goal && !ep.scene.goal_set().Find(e.target)) {
      Fail(where, field, "'" + e.target + "' is not a goal of the scene");
    }
    if (e.kind == EpisodeExpectation::Kind::kMacro && !ep.scene.goal_set().FindLocation(e.target)) {
      Fail(where, field, "'" + e.target + "' is not a macro location of the scene");
    }
    if (e.kind == EpisodeExpectation::Kind::kGazeHits && !ep.scene.FindBody(e.target)) {
      Fail(where, field, "'" + e.target + "' is not a body of the scene");
    }
    ep.expectations.push_back(std::move(e));
  }
  return ep;
}

Episode Episode::Load(const std::string& path) {
  return Parse(predictor::ReadTextFile("episode", path), path,
               fs::path(path).parent_path().string());
}

bool EpisodeResult::passed() const {
  return std::all_of(results.begin(), results.end(),
                     [](const ExpectationResult& r) { return r.passed; });
}

PredictorFactory DefaultPredictors(const Episode& episode) {
  auto cache =
      std::make_shared<std::map<std::string, std::shared_ptr<const predictor::LstmModel>>>();
  const auto models = episode.models;
  return [cache, models](const std::string& name) -> std::unique_ptr<predictor::Predictor> {
    if (auto it = models.find(name); it != models.end()) {
      auto& model = (*cache)[name];
      if (!model) {
        model = std::make_shared<predictor::LstmModel>(predictor::LoadModel(it->second));
      }
      return std::make_unique<predictor::LstmEnsemblePredictor>(model, name);
    }
    return std::make_unique<predictor::SingleCuePredictor>(predictor::FeatureIndex(name));
  };
}

EpisodeResult RunEpisode(const Episode& episode, const PredictorFactory& predictors) {
  return JudgeEpisode(episode,
                      std::make_shared<const Recording>(
                          SimulateEpisode(episode.scene, episode.participant, episode.spec)),
                      predictors);
}

EpisodeResult JudgeEpisode(const Episode& episode, std::shared_ptr<const Recording> recording,
                           const PredictorFactory& predictors) {
  EpisodeResult result;
  result.name = episode.name;
  auto source = std::make_shared<const RecordingSource>(recording);
  result.frames = source->num_frames();
  PlaybackOptions playback_options;
  playback_options.compute_visibility = std::any_of(
      episode.expectations.begin(), episode.expectations.end(),
      [](const EpisodeExpectation& e) { return e.kind == EpisodeExpectation::Kind::kVisible; });
  WorldPlayback playback(source, episode.scene, playback_options);
  const std::vector<predictor::PickSegment> picks = predictor::FindPicks(*source);
  const predictor::GoalSet& goals = source->goals();
  const double fps = source->fps();

  predictor::Frame frame = predictor::MakeFrame(goals);
  for (const EpisodeExpectation& e : episode.expectations) {
    ExpectationResult r;
    r.expectation = e;
    if (e.action >= static_cast<int>(picks.size())) {
      throw std::invalid_argument("episode " + episode.file + ": action " +
                                  std::to_string(e.action) + " produced no pick segment (" +
                                  std::to_string(picks.size()) + " picks simulated)");
    }
    const predictor::PickSegment& pick = picks[e.action];
    if (goals.names[pick.goal] != episode.spec.script[e.action].object) {
      throw std::invalid_argument("episode " + episode.file + ": pick " + std::to_string(e.action) +
                                  " grasped " + goals.names[pick.goal] + ", not the scripted " +
                                  episode.spec.script[e.action].object);
    }
    if (e.kind == EpisodeExpectation::Kind::kGazeHits) {
      std::vector<std::string> hits;
      for (int f = pick.start; f < pick.grasp; ++f) {
        playback.ReadFrame(f, &frame);
        if (frame.gaze_hit && (hits.empty() || hits.back() != frame.gaze_hit->body)) {
          hits.push_back(frame.gaze_hit->body);
        }
      }
      const bool hit = std::find(hits.begin(), hits.end(), e.target) != hits.end();
      r.passed = hit != e.negate;
      std::string seq;
      for (const auto& h : hits) seq += (seq.empty() ? "" : ", ") + h;
      r.observed = "hits: " + (seq.empty() ? std::string("(none)") : seq);
      result.results.push_back(std::move(r));
      continue;
    }
    // Run the predictor over the approach (or read visibility); judge the window's frames.
    const bool visibility = e.kind == EpisodeExpectation::Kind::kVisible;
    std::unique_ptr<predictor::Predictor> p;
    if (!visibility) {
      p = predictors(e.predictor);
      p->Reset(goals);
    }
    const int target = visibility ? *goals.Find(e.target) : 0;
    const int first = pick.grasp + static_cast<int>(std::floor(e.from_sec * fps + 1e-9));
    const int last = pick.grasp + static_cast<int>(std::ceil(e.to_sec * fps - 1e-9));  // excl.
    int judged = 0, matching = 0;
    std::optional<std::pair<int, std::string>> first_miss;
    for (int f = visibility ? std::max(pick.start, first) : pick.start; f < pick.grasp && f < last;
         ++f) {
      if (visibility) {
        playback.ReadFrame(f, &frame);
      } else {
        source->ReadFrame(f, &frame);
        p->Update(frame);
      }
      if (f < first) continue;
      std::string seen;
      if (visibility) {
        seen = frame.goal_visible.at(target) ? e.target : "occluded";
      } else {
        const int goal = p->PredictedGoal();
        seen = e.kind == EpisodeExpectation::Kind::kPredicts
                   ? goals.names[goal]
                   : goals.locations[frame.goal_location[goal]];
      }
      ++judged;
      if ((seen == e.target) != e.negate) {
        ++matching;
      } else if (!first_miss) {
        first_miss.emplace(f, seen);
      }
    }
    if (judged == 0) {
      r.passed = false;
      r.observed =
          "the approach lasts only " + Seconds(pick.frames() / fps) + ", no frame in the window";
    } else {
      r.passed = matching == judged;
      std::ostringstream o;
      o << matching << " of " << judged << " frames";
      if (first_miss) {
        o << "; first miss at " << Seconds((first_miss->first - pick.grasp) / fps) << ": "
          << first_miss->second;
      }
      r.observed = o.str();
    }
    result.results.push_back(std::move(r));
  }
  return result;
}

std::string FormatEpisodeResult(const EpisodeResult& result) {
  std::ostringstream o;
  o << (result.passed() ? "PASS " : "FAIL ") << result.name << "\n";
  for (const auto& r : result.results) {
    o << "  " << (r.passed ? "pass" : "FAIL") << "  " << r.expectation.text << "\n"
      << "        observed: " << r.observed << "\n";
  }
  return o.str();
}

}  // namespace intentsim::sim
