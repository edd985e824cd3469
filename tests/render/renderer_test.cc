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

}  // namespace
}  // namespace intentsim::render
