// How the scripted human's hand takes a cup (side grasp) and a plate (top grasp).
#include <gtest/gtest.h>

#include <cmath>

#include "angles.h"
#include "scripted/grasp_geometry.h"
#include "sim/scripted_test_util.h"

namespace intentsim::sim::scripted {
namespace {

class GraspGeometryTest : public ::testing::Test {
 protected:
  GraspGeometryTest() : scene_(TableWithCupsAndPlate()) {}
  SceneModel scene_;
  GraspParams grasp_;
};

TEST_F(GraspGeometryTest, GeometryOfCupAndPlate) {
  const ObjectGeometry cup = GeometryOf(scene_, *scene_.FindBody("cup_a"), grasp_);
  EXPECT_NEAR(cup.radius, 0.041, 1e-9);
  EXPECT_NEAR(cup.height, 0.08, 1e-9);
  EXPECT_FALSE(cup.top_grasp);
  const ObjectGeometry plate = GeometryOf(scene_, *scene_.FindBody("plate"), grasp_);
  EXPECT_NEAR(plate.height, 0.02, 1e-9);
  EXPECT_TRUE(plate.top_grasp);
}

TEST_F(GraspGeometryTest, SideGraspHoldsTheCupFromTheNearSideWithTheThumbTilted) {
  const ObjectGeometry cup = GeometryOf(scene_, *scene_.FindBody("cup_a"), grasp_);
  const Eigen::Vector3d p_floor = FootprintCentre(scene_, *scene_.FindPlacement("left"));
  const Eigen::Vector2d a(0, 1);  // approached along +y
  const double tilt = 20.0 * kDegToRad;
  const Eigen::Isometry3d X = NaturalHand(grasp_, cup, p_floor, a, false, tilt);
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE((X.linear().transpose() * X.linear()).isIdentity(1e-12));
  // Thumb (y) up, leaning back toward the body by the tilt; palm normal (z) horizontal.
  EXPECT_NEAR(X.linear().col(1).z(), std::cos(tilt), 1e-12);
  EXPECT_NEAR(X.linear().col(1).y(), -std::sin(tilt), 1e-12);
  // On the near side of the cup, a finger's width out, at half its height (at least 4.5 cm).
  const Eigen::Vector3d expected = p_floor + Eigen::Vector3d(0, -(0.041 + 0.016), 0.045);
  EXPECT_TRUE(X.translation().isApprox(expected, 1e-12)) << X.translation().transpose();
  // Near a high board the grip goes up to 3 cm higher, at most to 0.9 of the height.
  const Eigen::Isometry3d high = NaturalHand(grasp_, cup, p_floor, a, true, tilt);
  EXPECT_NEAR(high.translation().z() - p_floor.z(), 0.9 * 0.08, 1e-12);
}

TEST_F(GraspGeometryTest, TopGraspHoldsThePlateAtItsNearRimPalmDown) {
  const ObjectGeometry plate = GeometryOf(scene_, *scene_.FindBody("plate"), grasp_);
  const Eigen::Vector3d p_floor = FootprintCentre(scene_, *scene_.FindPlacement("plate_spot"));
  const Eigen::Isometry3d X =
      NaturalHand(grasp_, plate, p_floor, Eigen::Vector2d(1, 0), false, 0.3);
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(X.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));  // palm down
  EXPECT_TRUE(X.linear().col(0).isApprox(-Eigen::Vector3d::UnitX(), 1e-12));  // fingers along
  const Eigen::Vector3d expected = p_floor + Eigen::Vector3d(-(0.12 - 0.035), 0, 0.02 + 0.016);
  EXPECT_TRUE(X.translation().isApprox(expected, 1e-12)) << X.translation().transpose();
}

}  // namespace
}  // namespace intentsim::sim::scripted
