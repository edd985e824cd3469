// Scripted actions with fixed choices: labels, placements, gaze leads, no-look actions,
// distractor glances, start placements and the errors of bad scripts.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>

#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim {
namespace {

constexpr double kFps = 120.0;

// Distance from point p to the gaze ray (infinite where p is behind the origin).
double RayDistance(const predictor::GazeRay& ray, const Eigen::Vector3d& p) {
  const Eigen::Vector3d v = p - ray.origin_W;
  const double along = v.dot(ray.direction_W);
  if (along <= 0.0) return std::numeric_limits<double>::infinity();
  return (v - along * ray.direction_W).norm();
}

struct Scripted {
  Recording rec;
  EpisodeStats stats;
};

// Three actions: a cup to the table with a scripted 1.2 s gaze lead, a plate picked without
// looking at it, a cup whose approach glances at the jug and then the vesken shelf.
const Scripted& ThreeActions() {
  static const Scripted out = [] {
    EpisodeSpec spec;
    spec.participant = 2;
    spec.seed = 11;
    spec.start_placements = {{"cup_pink", "vesken_shelf_level2_a"},
                             {"cup_blue", "vesken_shelf_level1_b"}};
    ScriptedAction a;
    a.object = "cup_red";
    a.placement = "table_cup1";
    a.gaze_lead_sec = 1.2;
    a.idle_sec = 1.3;
    ScriptedAction b;
    b.object = "plate_red";
    b.placement = "table_plate2";
    b.look_at_object = false;
    ScriptedAction c;
    c.object = "cup_pink";
    c.placement = "table_cup3";
    c.distractors = {"cup_blue", "table"};
    spec.script = {a, b, c};
    Scripted s;
    s.rec = SimulateEpisode(SceneModel::Default(), ParticipantParams::Default(2), spec, &s.stats);
    return s;
  }();
  return out;
}

TEST(ScriptedActionTest, LabelsAndPlacementsAreHonoured) {
  const Scripted& s = ThreeActions();
  const SceneModel& scene = SceneModel::Default();
  ASSERT_EQ(s.stats.action_frames.size(), 3u);
  std::vector<std::string> labels;
  for (const predictor::Segment& seg : s.rec.segments) {
    if (!seg.is_null()) labels.push_back(seg.label);
  }
  EXPECT_EQ(labels, (std::vector<std::string>{"cup_red", "plate_red", "cup_pink"}));
  const int last = s.rec.num_frames() - 1;
  for (const auto& [object, placement] :
       {std::pair<std::string, std::string>{"cup_red", "table_cup1"},
        {"plate_red", "table_plate2"},
        {"cup_pink", "table_cup3"}}) {
    const int body = *scene.FindBody(object);
    const Eigen::Vector3d rest =
        scene.PoseAtPlacement(body, *scene.FindPlacement(placement)).translation();
    for (const RecordedBody& b : s.rec.bodies) {
      if (b.name != object) continue;
      EXPECT_LT((b.poses.row(last).head<3>().transpose() - rest).norm(), 0.01) << object;
    }
  }
  // cup_pink started on its override placement: picked there (its first pose).
  const Eigen::Vector3d pink_start =
      scene
          .PoseAtPlacement(*scene.FindBody("cup_pink"),
                           *scene.FindPlacement("vesken_shelf_level2_a"))
          .translation();
  for (const RecordedBody& b : s.rec.bodies) {
    if (b.name == "cup_pink") {
      EXPECT_LT((b.poses.row(0).head<3>().transpose() - pink_start).norm(), 0.01);
    }
  }
}

TEST(ScriptedActionTest, GazeLeadIsHonouredAsTheHeadAllows) {
  const Scripted& s = ThreeActions();
  RecordingSource src(std::make_shared<const Recording>(s.rec));
  predictor::Frame frame = predictor::MakeFrame(src.goals());
  const int goal = *src.goals().Find("cup_red");
  const ActionFrames& a = s.stats.action_frames[0];
  std::optional<int> first;
  for (int f = 0; f <= a.reach_onset && !first; ++f) {
    src.ReadFrame(f, &frame);
    if (frame.gaze.valid && RayDistance(frame.gaze, frame.p_WG.row(goal).transpose()) < 0.1) {
      first = f;
    }
  }
  ASSERT_TRUE(first.has_value());
  // On its time, or as soon as the head's speed limit lets the eyes there (the object lies far
  // to the side of the first frame's facing: the eyes wait at their range for the head).
  EXPECT_GE(*first, a.reach_onset - 1.2 * kFps - 2.0);
  EXPECT_LE(*first, a.reach_onset - 1.2 * kFps + 0.25 * kFps);
}

TEST(ScriptedActionTest, NoLookActionHasNoFixationBeforeTheGrasp) {
  const Scripted& s = ThreeActions();
  RecordingSource src(std::make_shared<const Recording>(s.rec));
  predictor::Frame frame = predictor::MakeFrame(src.goals());
  const int goal = *src.goals().Find("plate_red");
  const ActionFrames& a = s.stats.action_frames[1];
  // A fixation: 100 ms (12 frames) in a row with the ray within 0.1 m of the object.
  int run = 0, longest = 0, valid = 0;
  for (int f = s.stats.action_frames[0].done; f < a.lift; ++f) {
    src.ReadFrame(f, &frame);
    if (!frame.gaze.valid) continue;
    ++valid;
    run = RayDistance(frame.gaze, frame.p_WG.row(goal).transpose()) < 0.1 ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  EXPECT_GT(valid, 100);
  EXPECT_LT(longest, 12);
  // The scripted lead of the first action does put the eyes on its object, from 1.2 s before
  // the reach onset to the lift-off: the ray within 0.1 m of it in at least 90 % of the valid
  // samples (a blink or the eye at its range may take a few).
  const int cup = *src.goals().Find("cup_red");
  const ActionFrames& first = s.stats.action_frames[0];
  int on = 0;
  valid = 0;
  for (int f = first.reach_onset - static_cast<int>(1.2 * kFps) + 2; f < first.lift; ++f) {
    src.ReadFrame(f, &frame);
    if (!frame.gaze.valid) continue;
    ++valid;
    if (RayDistance(frame.gaze, frame.p_WG.row(cup).transpose()) < 0.1) ++on;
  }
  EXPECT_GT(valid, 120);
  EXPECT_GE(on, 0.9 * valid) << on << " of " << valid;
}

TEST(ScriptedActionTest, DistractorsAreGlancedAtDuringTheApproach) {
  const Scripted& s = ThreeActions();
  RecordingSource src(std::make_shared<const Recording>(s.rec));
  predictor::Frame frame = predictor::MakeFrame(src.goals());
  const int blue = *src.goals().Find("cup_blue");
  const ActionFrames& a = s.stats.action_frames[2];
  int on_blue = 0;
  for (int f = s.stats.action_frames[1].done; f < a.reach_onset; ++f) {
    src.ReadFrame(f, &frame);
    if (frame.gaze.valid && RayDistance(frame.gaze, frame.p_WG.row(blue).transpose()) < 0.1) {
      ++on_blue;
    }
  }
  EXPECT_GT(on_blue, 12);
}

// At the table people reach across from where they stand rather than walk round to the edge
// nearest each object: after putting a plate at the far end of the table, the cup between it
// and the corner is picked from the same spot (the nearest edge of each is on another side).
TEST(ScriptedActionTest, TableObjectsAreReachedFromTheSideThePersonIsAt) {
  EpisodeSpec spec;
  spec.participant = 1;
  spec.seed = 5;
  spec.start_placements = {{"cup_red", "table_cup3"}};
  spec.script = {{"plate_red", "table_plate1", std::nullopt, {}, true, std::nullopt},
                 {"cup_red", "vesken_shelf_level2_a", std::nullopt, {}, true, std::nullopt}};
  EpisodeStats stats;
  const Recording rec =
      SimulateEpisode(SceneModel::Default(), ParticipantParams::Default(1), spec, &stats);
  ASSERT_EQ(stats.action_frames.size(), 2u);
  auto base = [&](int f) { return Eigen::Vector2d(rec.joints(f, 0), rec.joints(f, 1)); };
  const Eigen::Vector2d placed_from = base(stats.action_frames[0].release);
  const Eigen::Vector2d picked_from = base(stats.action_frames[1].contact);
  EXPECT_LT((picked_from - placed_from).norm(), 0.2)
      << "plate placed from (" << placed_from.transpose() << "), cup picked from ("
      << picked_from.transpose() << ")";
}

TEST(ScriptedActionTest, BadScriptsNameTheActionAndTheProblem) {
  const SceneModel& scene = SceneModel::Default();
  const ParticipantParams p = ParticipantParams::Default(1);
  auto expect_error = [&](const EpisodeSpec& spec, const std::string& part) {
    try {
      SimulateEpisode(scene, p, spec);
      ADD_FAILURE() << "expected invalid_argument with '" << part << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  EpisodeSpec spec;
  ScriptedAction ok{"cup_red", "table_cup1", std::nullopt, {}, true, std::nullopt};
  spec.script = {ok, {"teapot", "table_cup2", std::nullopt, {}, true, std::nullopt}};
  expect_error(spec, "script[1]: unknown object 'teapot'");
  spec.script = {{"cup_red", "table_nowhere", std::nullopt, {}, true, std::nullopt}};
  expect_error(spec, "script[0]: unknown placement 'table_nowhere'");
  spec.script = {{"jug", "table_cup1", std::nullopt, {}, true, std::nullopt}};
  expect_error(spec, "script[0]: placement 'table_cup1' does not accept 'jug'");
  spec.script = {ok, {"cup_green", "table_cup1", std::nullopt, {}, true, std::nullopt}};
  expect_error(spec, "script[1]: placement 'table_cup1' is occupied by 'cup_red'");
  spec.script = {{"cup_red", "table_cup1", std::nullopt, {"unicorn"}, true, std::nullopt}};
  expect_error(spec, "script[0]: unknown distractor body 'unicorn'");
  spec.script = {ok};
  spec.start_placements = {{"cup_red", "laiva_shelf_level3_b"}};
  expect_error(spec, "'cup_red' and 'cup_green' both start on placement 'laiva_shelf_level3_b'");
  spec.start_placements = {{"plate_red", "vesken_shelf_level1_a"}};
  expect_error(spec, "start_placements[0]: placement 'vesken_shelf_level1_a' does not accept");
}

}  // namespace
}  // namespace intentsim::sim
