// Pass 1 on one table: one action's events in order, the object held from lift-off to release,
// put where the placement says, and the same script from the same stream.
#include <gtest/gtest.h>

#include <random>

#include "scripted/body_script.h"
#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {
namespace {

class BodyScriptTest : public ::testing::Test {
 protected:
  BodyScriptTest()
      : scene_(TableWithCupsAndPlate()),
        participant_(ParticipantParams::Default(1)),
        composer_(HumanModel::MoGaze(), participant_.Offsets(), participant_.motion.posture) {}

  // cup_a from "left" to "middle", scripted from the motion stream seeded with `seed`.
  BodyScript Script(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    BodyScripter scripter(scene_, HumanModel::MoGaze(), participant_, &composer_, &rng);
    std::vector<Eigen::Isometry3d> start;
    for (int b = 0; b < scene_.num_bodies(); ++b) start.push_back(scene_.body(b).X_WB);
    const PickPlaceAction action{Cup(), *scene_.FindPlacement("left"),
                                 *scene_.FindPlacement("middle"), 0};
    EXPECT_TRUE(scripter.CanPlace(Cup(), action.to));  // a table: no high board
    return scripter.Run({action}, {}, start, {});
  }
  int Cup() const { return *scene_.FindBody("cup_a"); }

  SceneModel scene_;
  ParticipantParams participant_;
  PostureComposer composer_;
};

TEST_F(BodyScriptTest, OneActionsEventsComeInOrderAndTheCupIsHeldBetweenLiftAndRelease) {
  const BodyScript script = Script(3);
  ASSERT_EQ(script.events.size(), 1u);
  const ActionEvents& e = script.events[0];
  EXPECT_EQ(e.body, Cup());
  EXPECT_EQ(e.goal, 0);
  EXPECT_LE(e.idle_start, e.walk_pick_start);
  EXPECT_LT(e.walk_pick_start, e.walk_pick_end);
  EXPECT_LT(e.reach_onset, e.contact);
  EXPECT_LE(e.reach_onset, e.walk_pick_end);  // the reach begins while arriving
  EXPECT_LE(e.contact, e.lift);
  EXPECT_LE(e.lift, e.walk_place_start);
  EXPECT_LT(e.walk_place_start, e.walk_place_end);
  EXPECT_LT(e.place_onset, e.release);
  EXPECT_LT(e.release, e.done);
  EXPECT_LT(e.done, static_cast<int>(script.frames.size()));
  for (int f = 0; f < static_cast<int>(script.frames.size()); ++f) {
    const bool held = f >= e.lift && f <= e.release;
    ASSERT_EQ(script.frames[f].held, held ? Cup() : -1) << f;
  }
  // The hand's flights: toward the cup before contact, toward the placement before release.
  EXPECT_TRUE(script.frames[e.contact - 1].hand_flight);
  EXPECT_TRUE(script.frames[e.release].hand_flight);
  EXPECT_FALSE(script.frames[e.lift].hand_flight);
  // The cup is put where the placement stands it (the grip kept: the same point).
  const Eigen::Isometry3d X_rest = scene_.PoseAtPlacement(Cup(), *scene_.FindPlacement("middle"));
  EXPECT_LT((e.X_WObj_place.translation() - X_rest.translation()).norm(), 1e-9);
}

TEST_F(BodyScriptTest, SameStreamSameScript) {
  const BodyScript a = Script(3), b = Script(3), c = Script(4);
  auto same = [](const BodyScript& x, const BodyScript& y) {
    if (x.frames.size() != y.frames.size()) return false;
    for (size_t i = 0; i < x.frames.size(); ++i) {
      if (x.frames[i].cmd.p_W_base != y.frames[i].cmd.p_W_base ||
          x.frames[i].cmd.right_hand.p_WHand != y.frames[i].cmd.right_hand.p_WHand) {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
}

}  // namespace
}  // namespace intentsim::sim::scripted
