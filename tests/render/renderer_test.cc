#include "intentsim/render/renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace intentsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = 3.14159265358979323846;

const sim::SceneModel& Scene() { return sim::SceneModel::Default(); }

int GoalIndex(const std::string& name) { return *Scene().goal_set().Find(name); }

// World centre of goal g at the scene pose (the middle of its shapes' bounding box).
Eigen::Vector3d GoalCentre(int g) {
  const sim::SceneBody& body = Scene().body(Scene().goal_bodies()[g]);
  Eigen::AlignedBox3d box;
  for (const auto& shape : body.shapes) {
    const Eigen::Isometry3d X_WS = body.X_WB * shape.X_BS;
    const double r =
        shape.type == sim::SceneShape::Type::kBox ? 0.5 * shape.size.x() : shape.size.x();
    const double hz =
        shape.type == sim::SceneShape::Type::kBox ? 0.5 * shape.size.z() : 0.5 * shape.size.y();
    box.extend(X_WS * Eigen::Vector3d(0, 0, hz));
    box.extend(X_WS * Eigen::Vector3d(0, 0, -hz));
    box.extend(X_WS * Eigen::Vector3d(r, 0, 0));
    box.extend(X_WS * Eigen::Vector3d(-r, 0, 0));
  }
  return box.center();
}

Eigen::Vector3i Rgb255(const Eigen::Vector4d& rgba) {
  return (rgba.head<3>() * 255.0).array().round().cast<int>();
}

// A camera in front of the open side of the LAIVA shelf, where every goal starts.
Camera ShelfCamera() {
  const sim::SceneBody& shelf = Scene().body(*Scene().FindBody("laiva_shelf"));
  const Eigen::Vector3d open_W = shelf.X_WB.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d p_WS = shelf.X_WB.translation();
  // High enough to see onto the top board, far enough to see into the lower ones.
  return LookAtCamera(Eigen::Vector3d(p_WS.x(), p_WS.y(), 1.9) + 2.6 * open_W,
                      Eigen::Vector3d(p_WS.x(), p_WS.y(), 0.9), 50.0);
}

Snapshot ShelfSnapshot(int w = 160, int h = 120) {
  Snapshot s;
  s.scene = &Scene();
  s.camera = ShelfCamera();
  s.width_px = w;
  s.height_px = h;
  return s;
}

RenderOptions Unlit() {
  RenderOptions o;
  o.lighting = false;
  o.draw_labels = false;
  return o;
}

bool Near(const Eigen::Vector3i& a, const Eigen::Vector3i& b, int tolerance) {
  return (a - b).cwiseAbs().maxCoeff() <= tolerance;
}

TEST(RendererTest, ReportsTheSoftwareRenderer) {
  Renderer renderer;
  EXPECT_THAT(renderer.gl_renderer(), HasSubstr("pipe"));  // llvmpipe or softpipe: no GPU
  EXPECT_THAT(renderer.gl_version(), HasSubstr("Mesa"));
}

TEST(RendererTest, GoalOfKnownColourAtTheProjectedPixelOfItsCentre) {
  Renderer renderer(Unlit());
  const Snapshot s = ShelfSnapshot(320, 240);
  const Image image = renderer.Render(s);
  ASSERT_EQ(image.width_px, 320);
  ASSERT_EQ(image.height_px, 240);
  int checked = 0;
  for (int g = 0; g < Scene().num_goals(); ++g) {
    const auto p = s.camera.Project(GoalCentre(g), s.width_px, s.height_px);
    ASSERT_TRUE(p) << Scene().goal_set().names[g];
    const Eigen::Vector3i expected = Rgb255(Scene().body(Scene().goal_bodies()[g]).shapes[0].rgba);
    const Eigen::Vector3i got = image.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y()));
    EXPECT_TRUE(Near(got, expected, 2))
        << Scene().goal_set().names[g] << " at pixel " << p->transpose() << ": got "
        << got.transpose() << ", expected " << expected.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 10);
}

TEST(RendererTest, LitGoalKeepsItsHue) {
  RenderOptions lit;
  lit.draw_labels = false;
  Renderer renderer(lit);
  const Snapshot s = ShelfSnapshot(320, 240);
  const Image image = renderer.Render(s);
  const int g = GoalIndex("cup_red");
  const auto p = s.camera.Project(GoalCentre(g), s.width_px, s.height_px);
  const Eigen::Vector3i c = image.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y()));
  EXPECT_GT(c.x(), 100);
  EXPECT_LT(c.y(), 40);
  EXPECT_LT(c.z(), 40);
  // Shading: the lit colour is not the flat one.
  EXPECT_NE(c.x(), 230);
}

TEST(RendererTest, GazeLinePixelsLieAlongTheProjectedRay) {
  Renderer renderer(Unlit());
  Snapshot s = ShelfSnapshot(320, 240);
  // From a point in the open room towards the middle board of the shelf.
  const sim::SceneBody& shelf = Scene().body(*Scene().FindBody("laiva_shelf"));
  const Eigen::Vector3d open_W = shelf.X_WB.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d eye =
      shelf.X_WB.translation() + 1.2 * open_W + Eigen::Vector3d(0, 0.5, 0.8);
  const Eigen::Vector3d hit =
      shelf.X_WB.translation() + 0.1 * open_W + Eigen::Vector3d(0, 0.2, 0.02);
  s.gaze = GazeOverlay{eye, hit - eye, hit, 3.0};
  const Image image = renderer.Render(s);
  const Eigen::Vector3i cyan = (kGazeColour * 255.0).array().round().cast<int>();
  for (double t = 0.1; t < 0.95; t += 0.1) {
    const auto p = s.camera.Project(eye + t * (hit - eye), s.width_px, s.height_px);
    ASSERT_TRUE(p);
    const Eigen::Vector3i got = image.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y()));
    EXPECT_TRUE(Near(got, cyan, 2))
        << "t = " << t << " pixel " << p->transpose() << ": " << got.transpose();
  }
  // Beyond the hit there is no line.
  const auto beyond = s.camera.Project(eye + 1.6 * (hit - eye), s.width_px, s.height_px);
  ASSERT_TRUE(beyond);
  EXPECT_FALSE(
      Near(image.Pixel(static_cast<int>(beyond->x()), static_cast<int>(beyond->y())), cyan, 30));
}

TEST(RendererTest, GazeWithoutHitHasTheMissLength) {
  Renderer renderer(Unlit());
  Snapshot s = ShelfSnapshot(320, 240);
  const Eigen::Vector3d eye(0.0, 0.5, 1.6);
  const Eigen::Vector3d dir(-1.0, 0.0, 0.0);  // towards the shelf, stops 0.5 m short of it
  s.gaze = GazeOverlay{eye, dir, std::nullopt, 0.5};
  const Image image = renderer.Render(s);
  const Eigen::Vector3i cyan = (kGazeColour * 255.0).array().round().cast<int>();
  const auto inside = s.camera.Project(eye + 0.3 * dir, s.width_px, s.height_px);
  const auto outside = s.camera.Project(eye + 0.7 * dir, s.width_px, s.height_px);
  ASSERT_TRUE(inside && outside);
  EXPECT_TRUE(
      Near(image.Pixel(static_cast<int>(inside->x()), static_cast<int>(inside->y())), cyan, 2));
  EXPECT_FALSE(
      Near(image.Pixel(static_cast<int>(outside->x()), static_cast<int>(outside->y())), cyan, 30));
}

// Pixels that differ between two images.
std::vector<Eigen::Vector2i> Differences(const Image& a, const Image& b) {
  std::vector<Eigen::Vector2i> out;
  for (int y = 0; y < a.height_px; ++y) {
    for (int x = 0; x < a.width_px; ++x) {
      if (a.Pixel(x, y) != b.Pixel(x, y)) out.emplace_back(x, y);
    }
  }
  return out;
}

TEST(RendererTest, ChangingThePredictedGoalChangesOnlyTheGoalsConcerned) {
  Renderer renderer(Unlit());
  Snapshot s = ShelfSnapshot(320, 240);
  s.goal_scores = Eigen::VectorXd::LinSpaced(Scene().num_goals(), 0.05, 0.95);
  const int a = GoalIndex("cup_blue");
  const int b = GoalIndex("jug");
  s.predicted_goal = a;
  const Image with_a = renderer.Render(s);
  s.predicted_goal = b;
  const Image with_b = renderer.Render(s);
  const std::vector<Eigen::Vector2i> diff = Differences(with_a, with_b);
  ASSERT_FALSE(diff.empty());
  const Eigen::Vector2d pa = *s.camera.Project(GoalCentre(a), s.width_px, s.height_px);
  const Eigen::Vector2d pb = *s.camera.Project(GoalCentre(b), s.width_px, s.height_px);
  int near_a = 0, near_b = 0;
  for (const Eigen::Vector2i& d : diff) {
    const Eigen::Vector2d p = d.cast<double>() + Eigen::Vector2d(0.5, 0.5);
    // The marker sits above the goal's ring: within 50 px of its centre at this size.
    const bool in_a = (p - pa).norm() < 50.0, in_b = (p - pb).norm() < 50.0;
    EXPECT_TRUE(in_a || in_b) << "pixel " << d.transpose() << " changed, far from both goals";
    near_a += in_a;
    near_b += in_b;
  }
  EXPECT_GT(near_a, 20);
  EXPECT_GT(near_b, 20);
}

TEST(RendererTest, ScoreRingTakesTheScoreColour) {
  Renderer renderer(Unlit());
  Snapshot s = ShelfSnapshot(320, 240);
  const int g = GoalIndex("cup_blue");
  s.goal_scores = Eigen::VectorXd::Zero(Scene().num_goals());
  const Image low = renderer.Render(s);
  s.goal_scores[g] = 1.0;
  const Image high = renderer.Render(s);
  const std::vector<Eigen::Vector2i> diff = Differences(low, high);
  ASSERT_FALSE(diff.empty());
  const Eigen::Vector2d pg = *s.camera.Project(GoalCentre(g), s.width_px, s.height_px);
  const Eigen::Vector3i yellow = (ScoreColour(1.0) * 255.0).array().round().cast<int>();
  int yellow_pixels = 0;
  for (const Eigen::Vector2i& d : diff) {
    EXPECT_LT((d.cast<double>() - pg).norm(), 40.0) << d.transpose();
    yellow_pixels += Near(high.Pixel(d.x(), d.y()), yellow, 3);
  }
  EXPECT_GT(yellow_pixels, 20);
}

Snapshot FullSnapshot() {
  Snapshot s;
  s.scene = &Scene();
  s.camera = OverviewCamera(Scene());
  s.width_px = 200;
  s.height_px = 150;
  s.goal_scores = Eigen::VectorXd::LinSpaced(Scene().num_goals(), 0.0, 1.0);
  s.predicted_goal = 2;
  s.true_goal = 4;
  s.predictor_name = "gaze";
  s.time_to_grasp_sec = -1.5;
  s.title = "test";
  s.gaze = GazeOverlay{Eigen::Vector3d(0.5, 0.8, 1.6), Eigen::Vector3d(-1, -0.3, -0.2),
                       std::nullopt, 1.5};
  return s;
}

TEST(RendererTest, SameInputGivesTheSameBytes) {
  Renderer first;
  Renderer second;
  const Snapshot s = FullSnapshot();
  const std::string a = EncodePng(first.Render(s));
  const std::string b = EncodePng(first.Render(s));
  const std::string c = EncodePng(second.Render(s));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  Snapshot other = s;
  other.time_to_grasp_sec = -1.0;
  EXPECT_NE(a, EncodePng(first.Render(other)));
}

TEST(RendererTest, SizeChangesBetweenCallsAreHonoured) {
  Renderer renderer;
  Snapshot s = FullSnapshot();
  const Image small = renderer.Render(s);
  s.width_px = 64;
  s.height_px = 200;
  const Image tall = renderer.Render(s);
  EXPECT_EQ(small.width_px, 200);
  EXPECT_EQ(tall.width_px, 64);
  EXPECT_EQ(tall.height_px, 200);
  EXPECT_EQ(tall.rgb.size(), 64u * 200u * 3u);
}

TEST(RendererTest, EmptyOrWrongSizedRequestsAreRejected) {
  Renderer renderer;
  Snapshot s = FullSnapshot();
  s.width_px = 0;
  s.height_px = 480;
  EXPECT_THAT([&] { renderer.Render(s); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("Snapshot: width_px = 0, height_px = 480. Violated constraint: 1 <= "
                            "width_px, height_px <= 8192")));
  s.width_px = 20000;
  EXPECT_THAT([&] { renderer.Render(s); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("width_px = 20000")));
  Snapshot empty;
  EXPECT_THAT([&] { renderer.Render(empty); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("Snapshot: scene is null")));
  Snapshot scores = FullSnapshot();
  scores.goal_scores = Eigen::VectorXd::Zero(3);
  EXPECT_THAT([&] { renderer.Render(scores); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("goal_scores has 3 values, the scene 'mogaze' has 10 goals")));
  Snapshot poses = FullSnapshot();
  poses.X_WB.resize(2, Eigen::Isometry3d::Identity());
  EXPECT_THAT([&] { renderer.Render(poses); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("X_WB has 2 poses")));
  Snapshot predicted = FullSnapshot();
  predicted.predicted_goal = 10;
  EXPECT_THAT(
      [&] { renderer.Render(predicted); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("predicted_goal = 10 is outside [0, 10)")));
}

TEST(RendererTest, BodyPosesMoveTheBodies) {
  Renderer renderer(Unlit());
  Snapshot s = ShelfSnapshot(320, 240);
  const int g = GoalIndex("cup_blue");
  const int body = Scene().goal_bodies()[g];
  s.X_WB.resize(Scene().num_bodies());
  for (int b = 0; b < Scene().num_bodies(); ++b) s.X_WB[b] = Scene().body(b).X_WB;
  // Lift the cup 0.3 m above the top of the shelf.
  s.X_WB[body].translation() = Scene().body(body).X_WB.translation();
  s.X_WB[body].translation().z() = 1.85;
  const Image image = renderer.Render(s);
  const auto p = s.camera.Project(s.X_WB[body].translation(), s.width_px, s.height_px);
  ASSERT_TRUE(p);
  const Eigen::Vector3i blue = Rgb255(Scene().body(body).shapes[0].rgba);
  EXPECT_TRUE(Near(image.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y())), blue, 2));
  const auto old = s.camera.Project(GoalCentre(g), s.width_px, s.height_px);
  EXPECT_FALSE(Near(image.Pixel(static_cast<int>(old->x()), static_cast<int>(old->y())), blue, 2));
}

TEST(RendererTest, HumanLinksAreDrawnWherePosed) {
  Renderer renderer(Unlit());
  Snapshot s;
  s.scene = &Scene();
  s.width_px = 200;
  s.height_px = 200;
  const sim::HumanModel& model = sim::HumanModel::MoGaze();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(sim::kNumJointColumns);
  values.head<3>() = Eigen::Vector3d(0.0, 1.0, 0.95);  // the base (pelvis height), open floor
  sim::HumanPose pose;
  sim::ForwardKinematics(model, model.default_offsets(), values, &pose);
  const Eigen::Vector3d p_WTorso = pose[sim::HumanJoint::kTorso].translation();
  s.camera = LookAtCamera(p_WTorso + Eigen::Vector3d(0.0, -2.5, 0.0), p_WTorso, 60.0);
  const Image without = renderer.Render(s);
  s.human_pose = pose;
  const Image with = renderer.Render(s);
  EXPECT_EQ(without.Pixel(100, 100), Eigen::Vector3i(214, 222, 232));  // background
  EXPECT_NE(with.Pixel(100, 100), without.Pixel(100, 100));
}

// A person standing on the open floor at (0, 1), facing -y, the arms out (MoGaze's rest pose),
// with head yaw `head_yaw` and the left forearm turned by `wrist_roll` about its axis (radians).
sim::HumanPose StandingPose(double head_yaw = 0.0, double wrist_roll = 0.0) {
  const sim::HumanModel& model = sim::HumanModel::MoGaze();
  Eigen::VectorXd values = Eigen::VectorXd::Zero(sim::kNumJointColumns);
  values.head<3>() = Eigen::Vector3d(0.0, 1.0, 0.95);
  values[5 + 3 * static_cast<int>(sim::HumanJoint::kHead)] = head_yaw;      // headRotZ
  values[3 + 3 * static_cast<int>(sim::HumanJoint::kLWrist)] = wrist_roll;  // lWristRotX
  sim::HumanPose pose;
  sim::ForwardKinematics(model, model.default_offsets(), values, &pose);
  return pose;
}

Snapshot HumanSnapshot(const sim::HumanPose& pose, const Camera& camera, int size_px) {
  Snapshot s;
  s.scene = &Scene();
  s.human_pose = pose;
  s.camera = camera;
  s.width_px = size_px;
  s.height_px = size_px;
  return s;
}

// The pixel rectangle [x0, x1) x [y0, y1) covering the projection of a cube of half side `r`
// about p_W, clipped to the image.
Eigen::Vector4i ProjectedBox(const Snapshot& s, const Eigen::Vector3d& p_W, double r) {
  Eigen::AlignedBox2d box;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d d((corner & 1) ? r : -r, (corner & 2) ? r : -r, (corner & 4) ? r : -r);
    const auto p = s.camera.Project(p_W + d, s.width_px, s.height_px);
    EXPECT_TRUE(p);
    if (p) box.extend(*p);
  }
  return Eigen::Vector4i(std::max(0, static_cast<int>(std::floor(box.min().x()))),
                         std::max(0, static_cast<int>(std::floor(box.min().y()))),
                         std::min(s.width_px, static_cast<int>(std::ceil(box.max().x())) + 1),
                         std::min(s.height_px, static_cast<int>(std::ceil(box.max().y())) + 1));
}

struct PixelChanges {
  int inside = 0;   // pixels that differ inside the rectangle
  int outside = 0;  // and outside it
};

PixelChanges CountChanges(const Image& a, const Image& b, const Eigen::Vector4i& rect) {
  PixelChanges c;
  for (int y = 0; y < a.height_px; ++y) {
    for (int x = 0; x < a.width_px; ++x) {
      if (a.Pixel(x, y) == b.Pixel(x, y)) continue;
      const bool in = x >= rect[0] && x < rect[2] && y >= rect[1] && y < rect[3];
      ++(in ? c.inside : c.outside);
    }
  }
  return c;
}

// The camera 1 m in front of the face at its height, looking at it.
Camera FaceCamera(const sim::HumanPose& pose) {
  const Eigen::Vector3d p_WH = pose[sim::HumanJoint::kHead].translation();
  return LookAtCamera(p_WH + Eigen::Vector3d(0.0, -1.0, 0.03), p_WH + Eigen::Vector3d(0, 0, 0.03),
                      30.0);
}

const Eigen::Vector3i kVisor255 = (kVisorColour * 255.0).array().round().cast<int>();
const Eigen::Vector3i kSkin255(224, 184, 153);  // the renderer's skin colour, unlit

TEST(RendererTest, HeadTurnChangesTheHeadAndNothingElse) {
  Renderer renderer(Unlit());
  const sim::HumanPose ahead = StandingPose(0.0), turned = StandingPose(0.5 * kPi);
  const Snapshot s = HumanSnapshot(ahead, FaceCamera(ahead), 320);
  Snapshot t = s;
  t.human_pose = turned;
  const Image a = renderer.Render(s), b = renderer.Render(t);
  const Eigen::Vector4i head = ProjectedBox(s, ahead[sim::HumanJoint::kHead].translation(), 0.2);
  const PixelChanges c = CountChanges(a, b, head);
  EXPECT_EQ(c.outside, 0);
  // The visor (about 90 x 27 px seen from the front) moves to the side: most of it changes.
  EXPECT_GT(c.inside, 1500) << "head region " << head.transpose();
}

TEST(RendererTest, VisorIsOnTheSideTheHeadFaces) {
  Renderer renderer(Unlit());
  const sim::HumanPose ahead = StandingPose(0.0);
  const Camera camera = FaceCamera(ahead);
  // A point inside the visor, 4.5 cm ahead of the goggles: in front of the face when the head
  // faces the camera, behind the head when it faces away.
  const Eigen::Vector3d p_GFront(0.0, -0.045, 0.0);
  for (const double yaw : {0.0, kPi}) {
    const sim::HumanPose pose = StandingPose(yaw);
    const Snapshot s = HumanSnapshot(pose, camera, 320);
    const Image image = renderer.Render(s);
    const auto p = camera.Project(pose.X_WGoggles * p_GFront, 320, 320);
    ASSERT_TRUE(p);
    const Eigen::Vector3i pixel = image.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y()));
    EXPECT_TRUE(Near(pixel, yaw == 0.0 ? kVisor255 : kSkin255, 2))
        << "yaw " << yaw << ": " << pixel;
  }
}

TEST(RendererTest, VisorFollowsTheGivenGogglesPose) {
  Renderer renderer(Unlit());
  const sim::HumanPose pose = StandingPose(0.0);
  const Snapshot s = HumanSnapshot(pose, FaceCamera(pose), 320);
  // The goggles turned 90 degrees to the person's left (+x) about the head's vertical axis, the
  // head itself unchanged.
  const Eigen::Vector3d p_WH = pose[sim::HumanJoint::kHead].translation();
  Snapshot t = s;
  t.X_WGoggles = Eigen::Translation3d(p_WH) *
                 Eigen::AngleAxisd(0.5 * kPi, Eigen::Vector3d::UnitZ()) *
                 Eigen::Translation3d(-p_WH) * pose.X_WGoggles;
  const Image a = renderer.Render(s), b = renderer.Render(t);
  const Eigen::Vector4i head = ProjectedBox(s, pose[sim::HumanJoint::kHead].translation(), 0.2);
  const PixelChanges c = CountChanges(a, b, head);
  EXPECT_EQ(c.outside, 0);
  EXPECT_GT(c.inside, 1500);
  // Seen from the front, the visor now stands out of the head's left (image right) side.
  const Eigen::Vector3d p_W = *t.X_WGoggles * Eigen::Vector3d(0.0, -0.045, 0.0);
  const auto p = t.camera.Project(p_W, 320, 320);
  ASSERT_TRUE(p);
  EXPECT_GT(p->x(), 160.0 + 40.0);
  const Eigen::Vector3i pixel = b.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y()));
  EXPECT_TRUE(Near(pixel, kVisor255, 2)) << pixel;
  EXPECT_FALSE(Near(a.Pixel(static_cast<int>(p->x()), static_cast<int>(p->y())), kVisor255, 2));
  // A goggles pose that is not a rigid transform is refused.
  t.X_WGoggles->linear() *= 2.0;
  EXPECT_THAT([&] { renderer.Render(t); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("X_WGoggles must be finite")));
}

TEST(RendererTest, HandTurnChangesTheHandAndNothingElse) {
  Renderer renderer(Unlit());
  const sim::HumanModel& model = sim::HumanModel::MoGaze();
  const sim::HumanPose rest = StandingPose(0.0, 0.0);
  const Eigen::Isometry3d& X_WJ = rest[sim::HumanJoint::kLWrist];
  const Eigen::Vector3d p_WHand = rest.p_WLHand;
  // From above and a little in front of the left hand.
  const Camera camera = LookAtCamera(p_WHand + Eigen::Vector3d(0.0, -0.3, 0.7), p_WHand, 30.0);
  const Snapshot s = HumanSnapshot(rest, camera, 240);
  const Image a = renderer.Render(s);
  // The thumb points forward (-y) from the hand plate in the rest pose: a point on it is skin.
  const Eigen::Vector3d p_JThumb = model.left_hand().p_JP + Eigen::Vector3d(-0.005, -0.05, 0.0);
  const auto thumb = camera.Project(X_WJ * p_JThumb, 240, 240);
  ASSERT_TRUE(thumb);
  const int tx = static_cast<int>(thumb->x()), ty = static_cast<int>(thumb->y());
  EXPECT_TRUE(Near(a.Pixel(tx, ty), kSkin255, 2)) << a.Pixel(tx, ty);
  for (const double roll : {0.5 * kPi, kPi}) {
    Snapshot t = s;
    t.human_pose = StandingPose(0.0, roll);
    const Image b = renderer.Render(t);
    const PixelChanges c = CountChanges(a, b, ProjectedBox(s, p_WHand, 0.12));
    EXPECT_EQ(c.outside, 0) << "roll " << roll;
    EXPECT_GT(c.inside, 150) << "roll " << roll;
    // Turned by half a turn the thumb points backwards: its old place shows the floor.
    if (roll == kPi) {
      EXPECT_FALSE(Near(b.Pixel(tx, ty), kSkin255, 2)) << b.Pixel(tx, ty);
    }
  }
}

}  // namespace
}  // namespace intentsim::render
