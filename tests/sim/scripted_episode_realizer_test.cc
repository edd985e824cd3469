// Pass 3's objects: one cup attached at lift-off, carried by the hand, put down at release and
// settled by Bullet.
#include <gtest/gtest.h>

#include "scripted/episode_realizer.h"
#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {
namespace {

// The hand of frame f: rising over the table and moving right, turning about the vertical.
Eigen::Isometry3d HandAt(int f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.05 * f, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(-0.25 + 0.02 * f, -0.05, 0.80 + 0.01 * f);
  return X;
}

// Within `tol` metres and `tol` of each rotation entry (Bullet stores poses in single precision).
bool Near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.translation() - b.translation()).norm() < tol &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() < tol;
}

// Settled after 0.2 s at rest.
const int kRest = ClearanceParams{}.settle_rest_frames;

TEST(EpisodeRealizerTest, CupIsCarriedFromLiftOffAndSettlesOnItsPlacementAfterRelease) {
  const SceneModel scene = TableWithCupsAndPlate();
  World world(scene);
  const int cup = *scene.FindBody("cup_a");
  const Eigen::Isometry3d X_WStart = world.BodyPose(cup);
  ActionEvents ev;
  ev.body = cup;
  ev.lift = 2;
  ev.release = 6;
  // The grip: the cup where it stands, relative to the hand at lift-off.
  ev.X_HandObj = HandAt(ev.lift).inverse() * X_WStart;
  ev.X_WObj_place = scene.PoseAtPlacement(cup, *scene.FindPlacement("middle"));
  ObjectState state(scene);

  // Before lift-off the cup stays where it starts.
  for (int f = 0; f < ev.lift; ++f) {
    EXPECT_EQ(StepObjects(&ev, f, HandAt(f), kRest, &world, &state), 0);
    EXPECT_TRUE(world.BodyPose(cup).isApprox(X_WStart, 1e-12)) << f;
  }
  // From lift-off to the frame before release it follows the hand with its grip.
  for (int f = ev.lift; f < ev.release; ++f) {
    EXPECT_EQ(StepObjects(&ev, f, HandAt(f), kRest, &world, &state), 0);
    EXPECT_EQ(state.held, cup);
    EXPECT_TRUE(Near(world.BodyPose(cup), HandAt(f) * ev.X_HandObj, 1e-6)) << f;
  }
  EXPECT_GT((world.BodyPose(cup).translation() - X_WStart.translation()).norm(), 0.05);
  // At release it is put on its placement and settles there; the hand no longer moves it.
  int steps = StepObjects(&ev, ev.release, HandAt(ev.release), kRest, &world, &state);
  EXPECT_EQ(steps, 2);
  EXPECT_EQ(state.held, -1);
  ASSERT_EQ(state.settling.size(), 1u);
  int f = ev.release + 1;
  for (; f < ev.release + 120 && !state.settling.empty(); ++f) {
    steps += StepObjects(nullptr, f, HandAt(f), kRest, &world, &state);
  }
  EXPECT_TRUE(state.settling.empty()) << "still settling 1 s after release";
  EXPECT_EQ(steps, 2 * (f - ev.release));
  EXPECT_LT((world.BodyPose(cup).translation() - ev.X_WObj_place.translation()).norm(), 0.005);
  EXPECT_GT(world.BodyPose(cup).linear().col(2).z(), 0.999);  // upright
  // Settled, it costs no more steps.
  EXPECT_EQ(StepObjects(nullptr, f, HandAt(f), kRest, &world, &state), 0);
}

}  // namespace
}  // namespace intentsim::sim::scripted
