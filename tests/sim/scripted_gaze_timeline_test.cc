// The scripted human's gaze timeline from a hand-written action: the lead, the object during the
// reach, the placement at release, scripted distractors, and the errors of scripts that do not
// fit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "angles.h"
#include "scripted/gaze_timeline.h"
#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

double T(int frame) { return frame * kDt; }

// One scripted action (index 3 of its script): cup_a from the left to the middle, the eyes on
// the cup 0.5 s before the reach onset at frame 300 (2.5 s).
BodyScript OneAction(const SceneModel& scene) {
  BodyScript script;
  script.frames.resize(900);
  for (ScriptFrame& f : script.frames) f.cmd.p_W_base = Eigen::Vector2d(0, -1.0);  // facing +y
  for (ScriptFrame& f : script.frames) f.cmd.yaw = kPi;
  ActionEvents e;
  e.body = *scene.FindBody("cup_a");
  e.goal = 0;
  e.from = *scene.FindPlacement("left");
  e.to = *scene.FindPlacement("middle");
  e.choices.scripted = true;
  e.choices.index = 3;
  e.choices.gaze_lead_sec = 0.5;
  e.idle_start = 0;
  e.walk_pick_start = 120;
  e.walk_pick_end = 360;
  e.reach_onset = 300;
  e.contact = 372;
  e.lift = 376;
  e.walk_place_start = 420;
  e.walk_place_end = 700;
  e.place_onset = 640;
  e.release = 740;
  e.done = 800;
  e.pick_destination = Eigen::Vector3d(-0.1, 0, 0.77);
  e.place_destination = Eigen::Vector3d(0, 0.1, 0.77);
  e.place_spot = Eigen::Vector3d(0, 0.2, 0.725);
  e.look_away = Eigen::Vector3d(-0.6, 0, 0.77);
  script.events.push_back(e);
  return script;
}

// The fixation active at time t.
const Fixation& ActiveAt(const std::vector<Fixation>& fixations, double t) {
  size_t i = 0;
  while (i + 1 < fixations.size() && fixations[i + 1].t <= t) ++i;
  return fixations[i];
}

bool OnCupA(const Fixation& f) {
  return f.target.kind == GazeTarget::Kind::kGoal && f.target.goal == 0;
}

class GazeTimelineTest : public ::testing::Test {
 protected:
  GazeTimelineTest() : scene_(TableWithCupsAndPlate()) {}
  std::vector<Fixation> Build(const BodyScript& script, std::uint64_t seed = 11) const {
    std::mt19937_64 rng(seed);
    return BuildGazeTimeline(scene_, GazeParams{}, script, &rng);
  }
  SceneModel scene_;
};

TEST_F(GazeTimelineTest, ScriptedLeadPutsTheEyesOnTheObjectUntilContact) {
  const std::vector<Fixation> fixations = Build(OneAction(scene_));
  ASSERT_FALSE(fixations.empty());
  for (size_t i = 1; i < fixations.size(); ++i) {
    ASSERT_GE(fixations[i].t, fixations[i - 1].t) << i;
  }
  // The lead's fixation must arrive at reach onset - 0.5 s, on the cup's centre.
  const double t_obj = T(300) - 0.5;
  const auto lead =
      std::find_if(fixations.begin(), fixations.end(), [](const Fixation& f) { return f.arrive; });
  ASSERT_NE(lead, fixations.end());
  EXPECT_DOUBLE_EQ(lead->t, t_obj);
  EXPECT_TRUE(OnCupA(*lead));
  EXPECT_EQ(lead->target.offset, Eigen::Vector3d::Zero());
  for (const Fixation& f : fixations) {
    // Before the lead the eyes stay off the cup; from it until contact they stay on it.
    if (f.t < t_obj) {
      EXPECT_FALSE(OnCupA(f)) << f.t;
    } else if (f.t < T(372)) {
      EXPECT_TRUE(OnCupA(f)) << f.t;
    }
  }
  // At release the placement is fixated (re-fixations jitter 1.5 cm about it).
  const Fixation& at_release = ActiveAt(fixations, T(740));
  EXPECT_EQ(at_release.target.kind, GazeTarget::Kind::kPoint);
  EXPECT_LT(
      (at_release.target.point + at_release.target.offset - Eigen::Vector3d(0, 0.2, 0.725)).norm(),
      0.1);
}

TEST_F(GazeTimelineTest, SameStreamSameTimeline) {
  const std::vector<Fixation> a = Build(OneAction(scene_), 4), b = Build(OneAction(scene_), 4);
  const std::vector<Fixation> c = Build(OneAction(scene_), 5);
  auto same = [](const std::vector<Fixation>& x, const std::vector<Fixation>& y) {
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i) {
      if (x[i].t != y[i].t || x[i].target.point != y[i].target.point ||
          x[i].target.offset != y[i].target.offset) {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
}

TEST_F(GazeTimelineTest, DistractorIsGlancedAtDuringTheApproach) {
  BodyScript script = OneAction(scene_);
  const int table = *scene_.FindBody("table");
  script.events[0].choices.distractors = {table};
  const std::vector<Fixation> fixations = Build(script);
  const Eigen::Vector3d p_table = scene_.body(table).X_WB.translation();
  const auto glance = std::find_if(fixations.begin(), fixations.end(), [&](const Fixation& f) {
    return f.target.kind == GazeTarget::Kind::kPoint && f.target.point == p_table && f.arrive;
  });
  ASSERT_NE(glance, fixations.end());
  // Within the approach: from the walk's start to 0.05 s before the lead.
  EXPECT_GE(glance->t, T(120));
  EXPECT_LE(glance->t, T(300) - 0.5 - 0.05);
}

TEST_F(GazeTimelineTest, LeadThatDoesNotFitIsRejectedNamingTheAction) {
  BodyScript script = OneAction(scene_);
  script.events[0].choices.gaze_lead_sec = 5.0;
  EXPECT_THAT([&] { Build(script); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "EpisodeSpec::script[3].gaze_lead_sec = 5.000000 s does not fit: only "
                  "2.500000 s between the previous action's release and the reach onset")));
}

TEST_F(GazeTimelineTest, TooManyDistractorsAreRejectedNamingTheAction) {
  BodyScript script = OneAction(scene_);
  script.events[0].choices.distractors.assign(30, *scene_.FindBody("table"));
  EXPECT_THAT([&] { Build(script); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("EpisodeSpec::script[3].distractors: 30 glances do not fit in the "
                            "0.950000 s approach")));
}

}  // namespace
}  // namespace intentsim::sim::scripted
