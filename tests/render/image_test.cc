#include "intentsim/render/image.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "intentsim/render/camera.h"
#include "intentsim/render/snapshot.h"

namespace intentsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(ImageTest, PngRoundTripKeepsEveryPixel) {
  Image image = Image::Filled(7, 5, Eigen::Vector3i(10, 20, 30));
  image.rgb[3 * (2 * 7 + 3) + 1] = 250;  // pixel (3, 2), green
  const std::string path = std::string(INTENTSIM_TEST_TMPDIR) + "/render_roundtrip.png";
  WritePng(image, path);
  const Image back = ReadPng(path);
  EXPECT_EQ(back.width_px, 7);
  EXPECT_EQ(back.height_px, 5);
  EXPECT_EQ(back.rgb, image.rgb);
  EXPECT_EQ(back.Pixel(3, 2), Eigen::Vector3i(10, 250, 30));
  EXPECT_THAT([&] { back.Pixel(7, 0); },
              ThrowsMessage<std::out_of_range>(HasSubstr("outside the 7x5 image")));
  EXPECT_THAT([] { EncodePng(Image{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the image is empty")));
  EXPECT_THAT([] { ReadPng("/nonexistent/x.png"); },
              ThrowsMessage<std::runtime_error>(HasSubstr("/nonexistent/x.png")));
}

TEST(ImageTest, ContactSheetPlacesTilesInRows) {
  std::vector<Image> tiles;
  for (int i = 0; i < 5; ++i) tiles.push_back(Image::Filled(10, 8, Eigen::Vector3i(i * 40, 0, 0)));
  ContactSheetOptions options;
  options.columns = 3;
  options.gap_px = 2;
  options.caption_px = 0;
  const Image sheet = ContactSheet(tiles, {}, options);
  EXPECT_EQ(sheet.width_px, 3 * 12 + 2);
  EXPECT_EQ(sheet.height_px, 2 * 10 + 2);
  EXPECT_EQ(sheet.Pixel(2, 2), Eigen::Vector3i(0, 0, 0));            // tile 0
  EXPECT_EQ(sheet.Pixel(14 + 9, 2 + 7), Eigen::Vector3i(40, 0, 0));  // tile 1, last pixel
  EXPECT_EQ(sheet.Pixel(14, 12), Eigen::Vector3i(160, 0, 0));        // tile 4, second row
  EXPECT_EQ(sheet.Pixel(26, 12), Eigen::Vector3i(255, 255, 255));    // no sixth tile
  EXPECT_EQ(sheet.Pixel(0, 0), Eigen::Vector3i(255, 255, 255));      // gap
}

TEST(ImageTest, ContactSheetRejectsMixedSizes) {
  std::vector<Image> tiles = {Image::Filled(10, 8, Eigen::Vector3i::Zero()),
                              Image::Filled(10, 9, Eigen::Vector3i::Zero())};
  EXPECT_THAT([&] { ContactSheet(tiles, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("tile 1 is 10x9, tile 0 is 10x8")));
  EXPECT_THAT([] { ContactSheet({}, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no tiles")));
}

TEST(CameraTest, TargetProjectsToTheImageCentre) {
  const Camera camera = LookAtCamera(Eigen::Vector3d(2, -1, 1.5), Eigen::Vector3d(0, 0.5, 0.8));
  const auto p = camera.Project(camera.p_WT, 640, 480);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 320.0, 1e-9);
  EXPECT_NEAR(p->y(), 240.0, 1e-9);
  // A point above the target appears higher in the image (smaller y).
  EXPECT_LT(camera.Project(camera.p_WT + Eigen::Vector3d(0, 0, 0.1), 640, 480)->y(), 240.0);
  // Behind the camera: nothing.
  EXPECT_FALSE(camera.Project(2.0 * camera.p_WC - camera.p_WT, 640, 480));
}

TEST(CameraTest, TopCameraLooksStraightDownWithYUp) {
  const Camera top = TopCamera(sim::SceneModel::Default());
  top.Validate();
  const Eigen::Vector3d centre = top.p_WT;
  const Eigen::Vector2d c = *top.Project(centre, 400, 400);
  const Eigen::Vector2d north = *top.Project(centre + Eigen::Vector3d(0, 0.5, 0), 400, 400);
  const Eigen::Vector2d east = *top.Project(centre + Eigen::Vector3d(0.5, 0, 0), 400, 400);
  EXPECT_LT(north.y(), c.y());
  EXPECT_NEAR(north.x(), c.x(), 1e-6);
  EXPECT_GT(east.x(), c.x());
  // The whole room is in view.
  const Eigen::AlignedBox3d box = SceneBounds(sim::SceneModel::Default());
  for (const Eigen::Vector3d& corner : {box.min(), box.max()}) {
    const Eigen::Vector2d p = *top.Project(corner, 400, 400);
    EXPECT_GT(p.x(), 0.0);
    EXPECT_LT(p.x(), 400.0);
    EXPECT_GT(p.y(), 0.0);
    EXPECT_LT(p.y(), 400.0);
  }
}

TEST(CameraTest, InvalidCamerasAreRejected) {
  Camera camera;
  camera.fov_y_deg = 0.0;
  EXPECT_THAT([&] { camera.Validate(); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("Camera::fov_y_deg = 0. Violated constraint: 0 < fov_y_deg < 170")));
  camera = Camera{};
  camera.p_WT = camera.p_WC;
  EXPECT_THAT([&] { camera.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("are the same point")));
  camera = Camera{};
  camera.p_WT = camera.p_WC - Eigen::Vector3d(0, 0, 1);
  EXPECT_THAT([&] { camera.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("parallel to the view direction")));
  EXPECT_NO_THROW(LookAtCamera(camera.p_WC, camera.p_WT).Validate());
}

TEST(GazeScoresTest, DistanceToTheRayAndBaselineScores) {
  const Eigen::Vector3d o(0, 0, 1), v(2, 0, 0);
  predictor::GazeRay gaze{o, v, true};  // the scores take the direction's length out
  Eigen::Matrix<double, Eigen::Dynamic, 3> p_WG(4, 3);
  p_WG << 2, 0, 1, 2, 0.15, 1, 2, 0.3, 1, -3, 0.3, 1;
  const Eigen::VectorXd s = GazeBaselineScores(gaze, p_WG, 0.15);
  EXPECT_NEAR(s[0], 1.0, 1e-12);
  EXPECT_NEAR(s[1], std::exp(-1.0), 1e-12);
  EXPECT_NEAR(s[2], std::exp(-2.0), 1e-12);
  // Behind the eye: 0.3 m from the line (the default), 3.01 m from the half-line's origin.
  EXPECT_NEAR(s[3], std::exp(-2.0), 1e-12);
  EXPECT_NEAR(GazeBaselineScores(gaze, p_WG, 0.15, predictor::RayDistance::kHalfLine)[3],
              std::exp(-std::hypot(3.0, 0.3) / 0.15), 1e-12);
  gaze.valid = false;
  EXPECT_EQ(GazeBaselineScores(gaze, p_WG).sum(), 0.0);
}

TEST(GazeScoresTest, ScoreColourRunsFromDarkBlueToYellow) {
  const Eigen::Vector3d lo = ScoreColour(0.0), hi = ScoreColour(1.0);
  EXPECT_GT(lo.z(), lo.x());
  EXPECT_GT(hi.x(), 0.9);
  EXPECT_GT(hi.y(), 0.85);
  EXPECT_LT(hi.z(), 0.2);
  EXPECT_EQ(ScoreColour(-3.0), lo);
  EXPECT_EQ(ScoreColour(7.0), hi);
  // Lightness increases along the scale.
  double previous = -1.0;
  for (double t = 0.0; t <= 1.0; t += 0.05) {
    const Eigen::Vector3d c = ScoreColour(t);
    const double lightness = 0.3 * c.x() + 0.59 * c.y() + 0.11 * c.z();
    EXPECT_GT(lightness, previous) << t;
    previous = lightness;
  }
}

}  // namespace
}  // namespace intentsim::render
