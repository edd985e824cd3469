#include "intentsim/sim/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/many_goals_scene.h"
#include "intentsim/sim/playback.h"
#include "intentsim/sim/recording.h"
#include "intentsim/sim/recording_source.h"
#include "intentsim/sim/scene_model.h"

namespace intentsim::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kMm = 1e-3;

// One box (yawed 30 degrees) and one vertical cylinder, as static furniture.
const char* const kPrimitives = R"({
  "name": "primitives",
  "bodies": [
    {"name": "box", "kind": "furniture", "xyz": [2.0, 0.3, 1.0], "rpy_deg": [0, 0, 30],
     "shapes": [{"type": "box", "size": [0.6, 0.4, 0.3]}]},
    {"name": "post", "kind": "obstacle", "xyz": [0.0, 2.0, 0.5],
     "shapes": [{"type": "cylinder", "radius": 0.1, "length": 0.6}]}
  ],
  "placements": []
})";

// Entry point of a ray into an oriented box (slab method); nullopt on a miss.
std::optional<Eigen::Vector3d> RayBoxEntry(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                                           const Eigen::Isometry3d& X_WB,
                                           const Eigen::Vector3d& half) {
  const Eigen::Vector3d p = X_WB.inverse() * p_W;
  const Eigen::Vector3d v = X_WB.linear().transpose() * v_W.normalized();
  double t0 = 0, t1 = 1e9;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) < 1e-12) {
      if (std::abs(p[i]) > half[i]) return std::nullopt;
      continue;
    }
    double a = (-half[i] - p[i]) / v[i], b = (half[i] - p[i]) / v[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return std::nullopt;
  return p_W + t0 * v_W.normalized();
}

TEST(WorldTest, RayHitsBoxAtAnalyticPoint) {
  const SceneModel scene = SceneModel::Parse(kPrimitives, "primitives");
  const World world(scene);
  const Eigen::Isometry3d X_WB = scene.body(0).X_WB;
  const Eigen::Vector3d p_W(0.0, 0.0, 1.05);
  int hits = 0;
  // Aim at a grid of points inside the box: faces hit at several angles.
  for (double u : {-0.25, 0.0, 0.2}) {
    for (double w : {-0.12, 0.0, 0.1}) {
      const Eigen::Vector3d target = X_WB * Eigen::Vector3d(u, 0.15, w);
      const Eigen::Vector3d v = target - p_W;
      const std::optional<Eigen::Vector3d> expected =
          RayBoxEntry(p_W, v, X_WB, Eigen::Vector3d(0.3, 0.2, 0.15));
      ASSERT_TRUE(expected);
      const std::optional<RayHit> hit = world.CastRay(p_W, v, 5.0);
      ASSERT_TRUE(hit) << "target " << target.transpose();
      EXPECT_EQ(hit->name, "box");
      EXPECT_EQ(hit->body, 0);
      EXPECT_LT((hit->point_W - *expected).norm(), kMm) << hit->point_W.transpose();
      EXPECT_NEAR(hit->distance, (*expected - p_W).norm(), kMm);
      ++hits;
    }
  }
  EXPECT_EQ(hits, 9);
}

TEST(WorldTest, RayHitsCylinderAtAnalyticPoint) {
  const SceneModel scene = SceneModel::Parse(kPrimitives, "primitives");
  const World world(scene);
  // Side: a horizontal ray 5 cm off the axis enters at y = 2 - sqrt(r^2 - 0.05^2).
  std::optional<RayHit> hit = world.CastRay({0.05, 0.0, 0.5}, {0, 1, 0}, 5.0);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->name, "post");
  EXPECT_LT((hit->point_W - Eigen::Vector3d(0.05, 2.0 - std::sqrt(0.01 - 0.0025), 0.5)).norm(),
            kMm);
  // Top: a vertical ray hits the top disc at z = 0.5 + 0.3.
  hit = world.CastRay({0.03, 2.02, 2.0}, {0, 0, -1}, 5.0);
  ASSERT_TRUE(hit);
  EXPECT_LT((hit->point_W - Eigen::Vector3d(0.03, 2.02, 0.8)).norm(), kMm);
  EXPECT_NEAR(hit->normal_W.z(), 1.0, 1e-3);
  // A ray past the cylinder's rim misses it.
  EXPECT_FALSE(world.CastRay({0.12, 0.0, 0.5}, {0, 1, 0}, 5.0));
  // Too short to reach.
  EXPECT_FALSE(world.CastRay({0.0, 0.0, 0.5}, {0, 1, 0}, 1.5));
}

TEST(WorldTest, RejectsBadRayAndOptions) {
  const SceneModel scene = SceneModel::Parse(kPrimitives, "primitives");
  const World world(scene);
  EXPECT_THAT(
      [&] {
        world.CastRay({0, 0, 0}, {0, 0, 0}, 1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("non-zero direction")));
  WorldOptions options;
  options.time_step_sec = 0;
  EXPECT_THAT([&] { World bad(scene, HumanModel::MoGaze(), options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("WorldOptions::time_step_sec = 0.000000. Violated constraint: "
                            "time_step_sec > 0")));
}

// A standing person (zero joint angles) with the base at (x, y, z).
HumanPose StandingPose(double x, double y, double z) {
  const HumanModel& model = HumanModel::MoGaze();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(kNumJointColumns);
  values.head<3>() << x, y, z;
  HumanPose pose;
  ForwardKinematics(model, model.default_offsets(), values, &pose);
  return pose;
}

int Goal(const SceneModel& scene, const std::string& name) { return *scene.goal_set().Find(name); }

TEST(WorldTest, GazeRayAtObjectCentreReportsThatObjectNotTheOwnHead) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  // In front of the LAIVA shelf (open side towards +x).
  const HumanPose pose = StandingPose(-0.35, -0.06, 0.9);
  world.SetHumanPose(pose);
  const Eigen::Vector3d p_WE = pose.X_WGoggles.translation();
  for (const char* name :
       {"cup_red", "plate_green", "plate_blue", "cup_green", "cup_pink", "jug"}) {
    const Eigen::Vector3d centre = world.GoalCentre(Goal(scene, name));
    predictor::GazeRay gaze;
    gaze.origin_W = p_WE;
    gaze.direction_W = (centre - p_WE).normalized();
    gaze.valid = true;
    const std::optional<RayHit> hit = world.CastGazeRay(gaze);
    ASSERT_TRUE(hit) << name;
    EXPECT_EQ(hit->name, name);
    EXPECT_EQ(hit->human_joint, -1);
    EXPECT_LT(hit->distance, (centre - p_WE).norm());
  }
  // The eye is inside the head's collision sphere.
  const Eigen::Vector3d head_centre =
      pose[HumanJoint::kHead] * Eigen::Vector3d(0, 0.00075, 0.02589);
  ASSERT_LT((p_WE - head_centre).norm(), 0.13);
  // A ray from behind the person through the head to the cup: with the human included it stops
  // at the back of the head; as a gaze ray (scene only) it reaches the cup.
  const Eigen::Vector3d cup = world.GoalCentre(Goal(scene, "cup_red"));
  const Eigen::Vector3d behind = head_centre + 0.6 * (head_centre - cup).normalized();
  const std::optional<RayHit> with_human =
      world.CastRay(behind, cup - behind, 10.0, RayFilter::kEverything);
  ASSERT_TRUE(with_human);
  EXPECT_EQ(with_human->name, "human/head");
  EXPECT_EQ(with_human->human_joint, static_cast<int>(HumanJoint::kHead));
  EXPECT_EQ(with_human->body, -1);
  EXPECT_NEAR(with_human->distance, 0.6 - 0.13, kMm);
  predictor::GazeRay through_head;
  through_head.origin_W = behind;
  through_head.direction_W = (cup - behind).normalized();
  through_head.valid = true;
  const std::optional<RayHit> scene_only = world.CastGazeRay(through_head);
  ASSERT_TRUE(scene_only);
  EXPECT_EQ(scene_only->name, "cup_red");
  // From the eye, with the human included, nothing closer than the cup may be reported except
  // the person's own links: the gaze query above is what must skip them.
  const std::optional<RayHit> from_eye =
      world.CastRay(p_WE, cup - p_WE, 10.0, RayFilter::kEverything);
  ASSERT_TRUE(from_eye);
  EXPECT_TRUE(from_eye->name == "cup_red" || from_eye->human_joint >= 0) << from_eye->name;
}

TEST(WorldTest, InvalidGazeHitsNothing) {
  World world(SceneModel::Default());
  predictor::GazeRay gaze;
  gaze.origin_W = {0.6, 1.4, 1.5};
  gaze.direction_W = {0, 0, -1};
  gaze.valid = false;
  EXPECT_FALSE(world.CastGazeRay(gaze));
  gaze.valid = true;
  const std::optional<RayHit> floor_less = world.CastGazeRay(gaze);  // no floor in the scene
  EXPECT_FALSE(floor_less);
}

TEST(WorldTest, ObjectBehindShelfBoardIsOccluded) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int cup = Goal(scene, "cup_red");  // on the LAIVA top board (1.535 m)
  const Eigen::Vector3d centre = world.GoalCentre(cup);
  std::vector<bool> visible;
  // From low in front of the shelf the top board hides the cup.
  const Eigen::Vector3d p_low(-0.6, centre.y(), 1.0);
  world.GoalVisibility(p_low, &visible);
  ASSERT_EQ(visible.size(), 10u);
  EXPECT_FALSE(visible[cup]);
  const std::optional<RayHit> hit = world.CastRay(p_low, centre - p_low, 5.0);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->name, "laiva_shelf");
  // From eye height in front, it is in plain view.
  world.GoalVisibility(Eigen::Vector3d(-0.4, centre.y(), 1.65), &visible);
  EXPECT_TRUE(visible[cup]);
  // Seen from behind the shelf, the back panel hides every object on it.
  world.GoalVisibility(Eigen::Vector3d(-1.8, -0.06, 1.0), &visible);
  for (int g = 0; g < scene.num_goals(); ++g) EXPECT_FALSE(visible[g]) << scene.goal_set().names[g];
}

double Bottom(const World& world, const SceneModel& scene, int body) {
  const SceneShape& s = scene.body(body).shapes[0];
  const Eigen::Isometry3d X_WS = world.BodyPose(body) * s.X_BS;
  return X_WS.translation().z() - 0.5 * s.size.y() * std::abs(X_WS.linear()(2, 2));
}

// Lets goal `body` go upright at p_W (its origin), from rest.
void ReleaseAt(World* world, int body, const Eigen::Vector3d& p_W) {
  world->SetBodyPose(body, Eigen::Isometry3d(Eigen::Translation3d(p_W)));
  world->Release(body);
}

TEST(WorldTest, ReleasedCupComesToRestUprightOnItsBoard) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int cup = *scene.FindBody("cup_red");
  Eigen::Isometry3d X = scene.body(cup).X_WB;
  X.translation().z() += 0.03;
  world.SetBodyPose(cup, X);
  EXPECT_TRUE(world.IsHeld(cup));
  world.Release(cup);
  EXPECT_FALSE(world.IsHeld(cup));
  double rest_time = -1;
  while (world.time_sec() < 1.0 - 1e-9) {
    world.Step();
    const bool low = Bottom(world, scene, cup) < 1.535 + 0.002;
    if (rest_time < 0 && low && world.IsAtRest(cup)) rest_time = world.time_sec();
  }
  EXPECT_EQ(world.step_count(), 240);
  ASSERT_GE(rest_time, 0.0) << "not at rest after 1 s";
  EXPECT_LT(rest_time, 1.0);
  EXPECT_TRUE(world.IsAtRest(cup));
  EXPECT_NEAR(Bottom(world, scene, cup), 1.535, 0.002);
  const Eigen::Isometry3d X_end = world.BodyPose(cup);
  EXPECT_GT(X_end.linear().col(2).z(), std::cos(2.0 * M_PI / 180.0)) << "not upright";
  EXPECT_LT((X_end.translation() - X.translation()).head<2>().norm(), 0.005);
}

TEST(WorldTest, CupDroppedOverTheTableLandsOnTheTop) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int cup = *scene.FindBody("cup_blue");
  ReleaseAt(&world, cup, Eigen::Vector3d(0.6, 2.2, 1.0));
  world.Advance(1.0);
  EXPECT_TRUE(world.IsAtRest(cup));
  EXPECT_NEAR(Bottom(world, scene, cup), 0.712, 0.002);
  EXPECT_GT(world.BodyPose(cup).linear().col(2).z(), std::cos(2.0 * M_PI / 180.0));
}

TEST(WorldTest, RestingObjectFallsAsleepAndStaysExactlyWhereItLies) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int cup = *scene.FindBody("cup_blue");
  const Eigen::Vector3d above_table(0.6, 2.2, 0.8);
  ReleaseAt(&world, cup, above_table);
  EXPECT_FALSE(world.IsAsleep(cup));
  double asleep_at = -1;
  while (world.time_sec() < 1.0 - 1e-9) {
    world.Step();
    if (asleep_at < 0 && world.IsAsleep(cup)) asleep_at = world.time_sec();
  }
  ASSERT_GT(asleep_at, world.options().sleep_after_rest_sec) << "never fell asleep";
  EXPECT_TRUE(world.IsAtRest(cup));
  EXPECT_NEAR(Bottom(world, scene, cup), 0.712, 0.002);
  // Asleep, it does not drift by a single bit however long the world runs.
  const Eigen::Matrix4d still = world.BodyPose(cup).matrix();
  world.Advance(2.0);
  EXPECT_EQ(world.BodyPose(cup).matrix(), still);

  // Never asleep with sleep_after_rest_sec = 0 (before Bullet's own 2 s rule).
  WorldOptions awake;
  awake.sleep_after_rest_sec = 0.0;
  World other(scene, HumanModel::MoGaze(), awake);
  ReleaseAt(&other, cup, above_table);
  other.Advance(1.0);
  EXPECT_TRUE(other.IsAtRest(cup));
  EXPECT_FALSE(other.IsAsleep(cup));
  awake.sleep_after_rest_sec = -1.0;
  EXPECT_THAT([&] { awake.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("sleep_after_rest_sec >= 0")));
}

TEST(WorldTest, ObjectDroppedOntoASleepingOneWakesIt) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  const int plate = *scene.FindBody("plate_blue");
  const int cup = *scene.FindBody("cup_blue");
  ReleaseAt(&world, plate, Eigen::Vector3d(0.6, 2.2, 0.75));
  world.Advance(0.5);
  ASSERT_TRUE(world.IsAsleep(plate));
  const double plate_top = world.BodyPose(plate).translation().z();
  ReleaseAt(&world, cup, Eigen::Vector3d(0.6, 2.2, plate_top + 0.15));
  bool woke = false;
  for (int i = 0; i < 240; ++i) {
    world.Step();
    woke = woke || !world.IsAsleep(plate);
  }
  EXPECT_TRUE(woke) << "the landing cup did not wake the plate";
  // The cup rests on the plate, not inside it.
  EXPECT_GT(world.BodyPose(cup).translation().z(), plate_top + 0.005);
  EXPECT_TRUE(world.IsAtRest(cup));
}

TEST(WorldTest, SettlingIsDeterministicAndResetRestoresTheStart) {
  const SceneModel& scene = SceneModel::Default();
  const int jug = *scene.FindBody("jug");
  auto run = [&](World& world) {
    Eigen::Isometry3d X = scene.body(jug).X_WB;
    X.translation() += Eigen::Vector3d(0.01, 0.0, 0.05);
    X.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
    world.SetBodyPose(jug, X);
    world.Release(jug);
    world.Advance(0.75);
    return world.BodyPose(jug);
  };
  World a(scene), b(scene);
  const Eigen::Isometry3d first = run(a);
  EXPECT_EQ(first.matrix(), run(b).matrix());
  a.Reset();
  EXPECT_EQ(a.step_count(), 0);
  EXPECT_TRUE(a.BodyPose(jug).isApprox(scene.body(jug).X_WB, 1e-6));
  EXPECT_EQ(run(a).matrix(), first.matrix());
}

TEST(WorldTest, ReportsHandObjectAndHumanFurnitureContacts) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  std::vector<Contact> contacts;
  world.HandObjectContacts(&contacts);
  EXPECT_TRUE(contacts.empty());  // no human yet

  HumanPose pose = StandingPose(-0.35, -0.06, 0.9);
  world.SetHumanPose(pose);
  world.HandObjectContacts(&contacts);
  EXPECT_TRUE(contacts.empty());
  world.HumanFurnitureContacts(&contacts);
  EXPECT_TRUE(contacts.empty());

  // Move the cup onto the right hand centre: the hand box is inside the cup.
  const int cup = *scene.FindBody("cup_pink");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = pose.p_WRHand;
  world.SetBodyPose(cup, X);
  world.HandObjectContacts(&contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].body, cup);
  EXPECT_EQ(contacts[0].human_joint, static_cast<int>(HumanJoint::kRWrist));
  EXPECT_GT(contacts[0].penetration, 0.01);

  // Standing in the table: the legs and pelvis cut through the top.
  world.SetHumanPose(StandingPose(0.598, 2.198, 1.0));
  world.HumanFurnitureContacts(&contacts);
  bool table = false;
  for (const Contact& c : contacts) {
    EXPECT_GE(c.penetration, 0.0);
    if (scene.body(c.body).name == "table") table = table || c.penetration > 0.01;
  }
  EXPECT_TRUE(table);
}

// The furniture contacts a link had are kept until the link moves; moving furniture must drop
// them, and asking for some joints gives exactly their share of the full answer.
TEST(WorldTest, FurnitureContactsFollowMovedFurnitureSelectedJointsAndBounds) {
  const SceneModel& scene = SceneModel::Default();
  World world(scene);
  std::vector<Contact> contacts;
  const HumanPose pose = StandingPose(-0.35, -0.06, 0.9);
  world.SetHumanPose(pose);
  world.HumanFurnitureContacts(&contacts);
  ASSERT_TRUE(contacts.empty());

  // The table moved onto the person (same pose): now it cuts through the legs.
  const int table = *scene.FindBody("table");
  const Eigen::Isometry3d X_table = scene.body(table).X_WB;
  Eigen::Isometry3d onto = X_table;
  onto.translation().head<2>() =
      pose.X_WJ[static_cast<int>(HumanJoint::kPelvis)].translation().head<2>();
  world.SetBodyPose(table, onto);
  world.HumanFurnitureContacts(&contacts);
  ASSERT_FALSE(contacts.empty());
  std::vector<Contact> all = contacts;
  for (const Contact& c : all) EXPECT_EQ(c.body, table);

  // Asked again unchanged, and for two joints only.
  world.HumanFurnitureContacts(&contacts);
  ASSERT_EQ(contacts.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(contacts[i].human_joint, all[i].human_joint);
    EXPECT_EQ(contacts[i].penetration, all[i].penetration);
  }
  const int some[] = {all.front().human_joint, static_cast<int>(HumanJoint::kHead)};
  world.HumanFurnitureContacts(&contacts, some);
  size_t expected = 0;
  for (const Contact& c : all) expected += c.human_joint == some[0] || c.human_joint == some[1];
  ASSERT_GT(expected, 0u);
  ASSERT_LT(expected, all.size());  // other joints touch the table too: the selection shows
  EXPECT_EQ(contacts.size(), expected);
  for (const Contact& c : contacts)
    EXPECT_TRUE(c.human_joint == some[0] || c.human_joint == some[1]);
  double deepest_of_some = 0.0;
  for (const Contact& c : contacts) deepest_of_some = std::max(deepest_of_some, c.penetration);
  EXPECT_EQ(world.HumanFurniturePenetration(std::numeric_limits<double>::infinity(), some),
            deepest_of_some);

  // The deepest penetration, and a bounded query that may stop early.
  double deepest = 0.0;
  for (const Contact& c : all) deepest = std::max(deepest, c.penetration);
  EXPECT_EQ(world.HumanFurniturePenetration(), deepest);
  EXPECT_EQ(world.HumanFurniturePenetration(2.0 * deepest), deepest);
  const double bounded = world.HumanFurniturePenetration(0.5 * deepest);
  EXPECT_GE(bounded, 0.5 * deepest);
  EXPECT_LE(bounded, deepest);

  // The table back in its place: the contacts are gone again.
  world.SetBodyPose(table, X_table);
  world.HumanFurnitureContacts(&contacts);
  EXPECT_TRUE(contacts.empty());
  EXPECT_EQ(world.HumanFurniturePenetration(), 0.0);
}

// A small recording: a person in front of the table, swaying, looking at the table top; the table,
// cup_red (lifted a little more each frame) and the goggles as tracked bodies.
struct TestRecording {
  std::shared_ptr<const RecordingSource> source;
  std::vector<Eigen::Vector3d> targets;  // gaze target per frame, on the table top
};

TestRecording MakeRecording(int frames) {
  const HumanModel& model = HumanModel::MoGaze();
  const SceneModel& scene = SceneModel::Default();
  auto rec = std::make_shared<Recording>();
  rec->name = "p1_1";
  rec->participant = 1;
  rec->session = 1;
  rec->offsets = model.default_offsets();
  rec->joints = JointTrajectory::Zero(frames, kNumJointColumns);
  RecordedGaze gaze;
  gaze.samples = GazeSamples::Zero(frames, 6);
  auto body = [frames](const char* name, int id, BodyKind kind) {
    RecordedBody b;
    b.name = name;
    b.id = id;
    b.kind = kind;
    b.poses = BodyTrajectory(frames, 7);
    return b;
  };
  RecordedBody table = body("table", 1, BodyKind::kLocation);
  RecordedBody cup = body("cup_red", 10, BodyKind::kGoal);
  RecordedBody goggles = body("goggles", 15, BodyKind::kTracker);
  TestRecording out;
  for (int i = 0; i < frames; ++i) {
    const double s = std::sin(0.1 * i);
    rec->joints.row(i).head<3>() << 0.6 + 0.05 * s, 1.3, 0.9;
    for (int c = 3; c < kNumJointColumns; ++c) rec->joints(i, c) = 0.05 * std::sin(0.07 * i + c);
    HumanPose pose;
    ForwardKinematics(model, rec->offsets, rec->joints.row(i).transpose(), &pose);
    const Eigen::Vector3d p_WG = pose.X_WGoggles.translation();
    const Eigen::Vector3d target(0.6 + 0.1 * s, 2.1, 0.712);
    out.targets.push_back(target);
    // Goggles orientation takes the tracker's +z to the gaze direction (identity calibration).
    const Eigen::Quaterniond q =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), target - p_WG);
    goggles.poses.row(i) << p_WG.x(), p_WG.y(), p_WG.z(), q.x(), q.y(), q.z(), q.w();
    gaze.samples.row(i) << i, i, 0.0, 0.0, 1000.0, 1.0;
    const Eigen::Isometry3d X_T = scene.body(*scene.FindBody("table")).X_WB;
    const Eigen::Quaterniond q_T(X_T.linear());
    table.poses.row(i) << X_T.translation().transpose(), q_T.x(), q_T.y(), q_T.z(), q_T.w();
    const Eigen::Vector3d p_C = scene.body(*scene.FindBody("cup_red")).X_WB.translation() +
                                Eigen::Vector3d(0.3, 0.0, 0.001 * i);
    cup.poses.row(i) << p_C.transpose(), 0.0, 0.0, 0.0, 1.0;
  }
  rec->gaze = gaze;
  rec->bodies = {table, cup, goggles};
  rec->segments = {predictor::Segment{0, frames - 1, "null"}};
  out.source = std::make_shared<RecordingSource>(rec);
  return out;
}

// The stream's tracked joints are the recorded joints' frames; the hands are the wrists, not the
// hand centres beyond them (docs/predictor.md, "The hands").
// The scale of scenes (docs/reliability.md): a world of 10,000 goals is built, works and is torn
// down in about a second (it took minutes and 4 GB when construction and teardown were
// quadratic in the bodies; tests/bench/world_bench.cc measures the growth).
TEST(WorldTest, TenThousandGoalsBuildWorkAndTearDown) {
  const SceneModel scene = SceneModel::Parse(test::ManyGoalsSceneJson(10000), "many_goals");
  ASSERT_EQ(scene.num_goals(), 10000);
  auto world = std::make_unique<World>(scene);
  const std::vector<int>& goals = scene.goal_bodies();
  for (int b : {goals.front(), goals[5000], goals.back()}) {
    EXPECT_TRUE(world->BodyPose(b).isApprox(scene.body(b).X_WB, 1e-6)) << scene.body(b).name;
  }
  // A ray straight down onto the last cup hits it.
  const Eigen::Vector3d top = scene.body(goals.back()).X_WB.translation();
  const std::optional<RayHit> hit =
      world->CastRay(top + Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1), 2.0);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->name, "cup9999");
  // Held and let go where it stood (out of the broadphase and back: every pair of the goal
  // revisited), then a few steps: the cups stay on the table.
  world->SetBodyPose(goals[5000], scene.body(goals[5000]).X_WB);
  EXPECT_TRUE(world->IsHeld(goals[5000]));
  world->Release(goals[5000]);
  for (int i = 0; i < 3; ++i) world->Step();
  for (int b : {goals.front(), goals[5000], goals.back()}) {
    EXPECT_NEAR(world->BodyPose(b).translation().z(), scene.body(b).X_WB.translation().z(), 2 * kMm)
        << scene.body(b).name;
  }
  world->Reset();
  EXPECT_EQ(world->step_count(), 0);
  world.reset();
}

TEST(RecordingSourceTest, TrackedJointsAreTheRecordedJointFramesHandsAtTheWrists) {
  const TestRecording rec = MakeRecording(5);
  using predictor::TrackedJoint;
  const std::pair<TrackedJoint, HumanJoint> tracked[] = {
      {TrackedJoint::kHead, HumanJoint::kHead},
      {TrackedJoint::kTorso, HumanJoint::kTorso},
      {TrackedJoint::kPelvis, HumanJoint::kPelvis},
      {TrackedJoint::kLeftHand, HumanJoint::kLWrist},
      {TrackedJoint::kRightHand, HumanJoint::kRWrist},
      {TrackedJoint::kLeftShoulder, HumanJoint::kLShoulder},
      {TrackedJoint::kRightShoulder, HumanJoint::kRShoulder}};
  predictor::Frame frame = predictor::MakeFrame(rec.source->goals());
  HumanPose pose;
  for (int i = 0; i < rec.source->num_frames(); ++i) {
    rec.source->ReadFrame(i, &frame);
    rec.source->Pose(i, &pose);
    for (const auto& [t, j] : tracked) {
      EXPECT_TRUE(frame.X_WJ[static_cast<int>(t)].isApprox(pose[j], 1e-12))
          << predictor::TrackedJointNames()[static_cast<int>(t)] << ", frame " << i;
    }
    EXPECT_GT((frame.X_WJ[static_cast<int>(TrackedJoint::kRightHand)].translation() - pose.p_WRHand)
                  .norm(),
              0.08);
  }
}

TEST(WorldPlaybackTest, PosesEveryLinkWhereForwardKinematicsPutsIt) {
  const TestRecording rec = MakeRecording(40);
  const WorldPlayback playback(rec.source, SceneModel::Default());
  const HumanModel& model = HumanModel::MoGaze();
  HumanPose pose;
  int checked = 0;
  for (int i = 0; i < playback.num_frames(); i += 3) {
    playback.PoseWorld(i);
    rec.source->Pose(i, &pose);
    for (int j = 0; j < model.num_joints(); ++j) {
      if (model.joint(j).shapes.empty()) continue;
      const Eigen::Isometry3d X = playback.world().HumanLinkPose(j);
      EXPECT_LT((X.translation() - pose.X_WJ[j].translation()).norm(), 1e-5) << "joint " << j;
      EXPECT_LT((X.linear() - pose.X_WJ[j].linear()).norm(), 1e-5) << "joint " << j;
      ++checked;
    }
    // The recorded cup pose, too.
    const int cup = *SceneModel::Default().FindBody("cup_red");
    const auto row = rec.source->recording().bodies[1].poses.row(i);
    EXPECT_LT((playback.world().BodyPose(cup).translation() - row.head<3>().transpose()).norm(),
              1e-5);
  }
  EXPECT_EQ(checked, 14 * 19);
}

TEST(WorldPlaybackTest, GazeHitIsTheTableTopPoint) {
  const TestRecording rec = MakeRecording(20);
  const WorldPlayback playback(rec.source, SceneModel::Default());
  predictor::Frame frame = predictor::MakeFrame(playback.goals());
  for (int i = 0; i < playback.num_frames(); ++i) {
    playback.ReadFrame(i, &frame);
    ASSERT_TRUE(frame.gaze.valid);
    ASSERT_TRUE(frame.gaze_hit) << "frame " << i;
    EXPECT_EQ(frame.gaze_hit->body, "table");
    EXPECT_LT((frame.gaze_hit->point_W - rec.targets[i]).norm(), kMm) << "frame " << i;
    ASSERT_EQ(frame.goal_visible.size(), 1u);  // the recording's goals: cup_red
  }
  const std::optional<predictor::GazeHit> one = GazeHitAtFrame(*rec.source, 7);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->body, "table");
  EXPECT_LT((one->point_W - rec.targets[7]).norm(), kMm);
  EXPECT_THROW(GazeHitAtFrame(*rec.source, 20), std::out_of_range);
}

TEST(WorldPlaybackTest, SamePlaybackTwiceGivesIdenticalFrames) {
  const TestRecording rec = MakeRecording(30);
  const WorldPlayback a(rec.source, SceneModel::Default());
  const WorldPlayback b(rec.source, SceneModel::Default());
  predictor::Frame fa = predictor::MakeFrame(a.goals()), fb = predictor::MakeFrame(b.goals());
  for (int i = 0; i < a.num_frames(); ++i) {
    a.ReadFrame(i, &fa);
    b.ReadFrame(a.num_frames() - 1 - i, &fb);  // other order, then the same frame again
    b.ReadFrame(i, &fb);
    ASSERT_EQ(fa.gaze_hit.has_value(), fb.gaze_hit.has_value());
    if (fa.gaze_hit) {
      EXPECT_EQ(fa.gaze_hit->body, fb.gaze_hit->body);
      EXPECT_EQ(fa.gaze_hit->point_W, fb.gaze_hit->point_W);
      EXPECT_EQ(fa.gaze_hit->distance, fb.gaze_hit->distance);
    }
    EXPECT_EQ(fa.goal_visible, fb.goal_visible);
    for (int j = 0; j < predictor::kNumTrackedJoints; ++j) {
      EXPECT_EQ(fa.X_WJ[j].matrix(), fb.X_WJ[j].matrix());
    }
  }
}

}  // namespace
}  // namespace intentsim::sim
