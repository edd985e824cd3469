#include "intentsim/render/renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace intentsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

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

}  // namespace
}  // namespace intentsim::render
