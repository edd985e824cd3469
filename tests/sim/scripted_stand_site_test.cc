// Where the scripted human stands at one shelf: the open side, a clear reach, high boards, the
// step back.
#include <gtest/gtest.h>

#include "angles.h"
#include "intentsim/sim/world.h"
#include "scripted/grasp_geometry.h"
#include "scripted/stand_site.h"
#include "scripted/variants.h"

namespace intentsim::sim::scripted {
namespace {

// A shelf yawed 90 degrees (its open side, local +y, faces world -x) with a board at 1.0 m and
// one at 2.3 m, a table 3 m away toward -x (so the room lies in front of the shelf), a chair
// 0.5 m behind the stand point, and a cup.
const char* const kOneShelf = R"({
  "name": "one_shelf",
  "bodies": [
    {"name": "shelf", "kind": "furniture", "type": "shelf", "surface": "shelf", "xyz": [0, 0, 0.5],
     "rpy_deg": [0, 0, 90],
     "shapes": [
       {"type": "box", "size": [0.6, 0.24, 0.018], "xyz": [0, 0, 0.491], "support": true},
       {"type": "box", "size": [0.6, 0.24, 0.018], "xyz": [0, 0, 1.791], "support": true},
       {"type": "box", "size": [0.018, 0.24, 2.4], "xyz": [-0.309, 0, 0.7]},
       {"type": "box", "size": [0.018, 0.24, 2.4], "xyz": [0.309, 0, 0.7]}
     ]},
    {"name": "table", "kind": "furniture", "type": "table", "surface": "table", "xyz": [-3, 0, 0.7],
     "shapes": [{"type": "box", "size": [0.8, 0.8, 0.03], "support": true}]},
    {"name": "chair", "kind": "obstacle", "type": "chair", "xyz": [-0.9, 0, 0.2],
     "shapes": [{"type": "box", "size": [0.2, 0.4, 0.4]}]},
    {"name": "cup", "kind": "goal", "type": "cup", "mass": 0.25, "start": "board",
     "shapes": [{"type": "cylinder", "radius": 0.041, "length": 0.08}]}
  ],
  "placements": [
    {"name": "board", "location": "shelf", "xyz": [0, 0, 0.5], "radius": 0.05,
     "accepts": ["cup"]},
    {"name": "top", "location": "shelf", "xyz": [0, 0, 1.8], "radius": 0.05, "accepts": ["cup"]},
    {"name": "table_spot", "location": "table", "xyz": [0, 0, 0.015], "radius": 0.05,
     "accepts": ["cup"]}
  ]
})";

// The search over one scene, with what it refers to.
class StandSiteRig {
 protected:
  explicit StandSiteRig(const std::string& scene_text)
      : scene_(SceneModel::Parse(scene_text, "one_shelf")),
        participant_(ParticipantParams::Default(1)),
        composer_(HumanModel::MoGaze(), participant_.Offsets(), participant_.motion.posture),
        grid_(WalkingGrid(scene_, participant_.motion.walking, false)),
        planning_(scene_, HumanModel::MoGaze(), &composer_),
        search_(scene_, participant_, grid_, &planning_) {}

  int Placement(const std::string& name) const { return *scene_.FindPlacement(name); }
  int Cup() const { return *scene_.FindBody("cup"); }
  // The cup's natural side grasp on `placement`, approached along `a`.
  Eigen::Isometry3d CupHand(int placement, const Eigen::Vector2d& a) const {
    return NaturalHand(participant_.motion.grasp,
                       GeometryOf(scene_, Cup(), participant_.motion.grasp),
                       FootprintCentre(scene_, placement), a, false,
                       participant_.motion.side_grasp_tilt_deg * kDegToRad);
  }

  SceneModel scene_;
  ParticipantParams participant_;
  PostureComposer composer_;
  FloorGrid grid_;
  PlanningWorld planning_;
  StandSiteSearch search_;
};

class StandSiteTest : public ::testing::Test, protected StandSiteRig {
 protected:
  StandSiteTest() : StandSiteRig(kOneShelf) {}
};

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// One scene's search from outside: the side chosen for a placement, a body of the scene.
struct SideOf : StandSiteRig {
  explicit SideOf(const std::string& text) : StandSiteRig(text) {}
  FurnitureSide operator()(const std::string& placement) const {
    return search_.ChooseSide(Placement(placement));
  }
  const SceneBody& Body(int b) const { return scene_.body(b); }
};

// The side a person stands at follows the furniture's surface kind, not its name or type.
TEST(StandSiteBySurfaceTest, RenamedFurnitureWithTheSameSurfaceIsApproachedTheSame) {
  const SideOf original(kOneShelf);
  std::string text =
      ReplaceAll(ReplaceAll(kOneShelf, "\"shelf\"", "\"cabinet\""), "\"table\"", "\"desk\"");
  text = ReplaceAll(ReplaceAll(text, R"("surface": "cabinet")", R"("surface": "shelf")"),
                    R"("surface": "desk")", R"("surface": "table")");
  const SideOf renamed(text);
  ASSERT_EQ(renamed.Body(1).name, "desk");
  ASSERT_EQ(renamed.Body(1).surface, SurfaceKind::kTable);
  for (const char* placement : {"board", "table_spot"}) {
    const FurnitureSide a = original(placement);
    const FurnitureSide b = renamed(placement);
    EXPECT_TRUE(b.outward.isApprox(a.outward, 1e-12)) << placement;
    EXPECT_EQ(b.edge, a.edge) << placement;
  }
  // The attribute is what decides: the shelf declared a table is approached as a table is, where
  // the chair before its open side (world -x) rules that side out.
  const SideOf as_table(ReplaceAll(kOneShelf, R"("surface": "shelf")", R"("surface": "table")"));
  EXPECT_FALSE(as_table("board").outward.isApprox(original("board").outward, 1e-6));
}

TEST_F(StandSiteTest, ShelfIsApproachedFromItsOpenSideTowardTheRoom) {
  const FurnitureSide side = search_.ChooseSide(Placement("board"));
  EXPECT_TRUE(side.outward.isApprox(Eigen::Vector2d(-1, 0), 1e-9)) << side.outward.transpose();
  // The board is 0.24 m deep: the placement at its centre is 0.12 m from the front edge.
  EXPECT_NEAR(side.edge, 0.12, 1e-9);
}

TEST_F(StandSiteTest, SiteAtTheBoardReachesTheCupWithTheBodyClear) {
  const int board = Placement("board");
  const FurnitureSide side = search_.ChooseSide(board);
  const Site site = search_.FindAt(
      board, [&](const Eigen::Vector2d& a) { return CupHand(board, a); }, side, 1.0);
  ASSERT_TRUE(site.reachable);
  EXPECT_LT(site.depth, 0.005);
  // In front of the board, facing it: stand_off from the edge, give or take the closer steps.
  const Eigen::Vector3d p_WP = scene_.placements()[board].p_WP;
  const double out = (site.base - p_WP.head<2>()).dot(side.outward);
  EXPECT_GE(out, side.edge + participant_.motion.stand_off - 0.2 - 1e-9);
  EXPECT_LE(out, side.edge + participant_.motion.stand_off + 0.16 + 1e-9);
  EXPECT_TRUE(Forward(site.yaw).isApprox(-side.outward, 1e-9));

  // The posture, composed in full and put in a world of its own, reaches the hand target and
  // stays out of the furniture.
  BodyCommand c;
  c.p_W_base = site.base;
  c.yaw = site.yaw;
  c.lean = site.lean;
  c.crouch = site.crouch;
  c.right_hand.R_WHand = site.X_WHand.linear();
  c.right_hand.p_WHand = site.X_WHand.translation();
  c.right_hand.elbow_hint_W =
      BaseFrame(site.base, site.yaw).linear() * kElbowVariants_B[site.elbow];
  Eigen::VectorXd values(kNumJointColumns);
  HumanPose pose;
  PostureComposer composer(HumanModel::MoGaze(), participant_.Offsets(),
                           participant_.motion.posture);
  const ArmIkSolution ik = composer.Compose(c, values, &pose);
  EXPECT_TRUE(ik.reachable);
  EXPECT_LT((pose.p_WRHand - site.X_WHand.translation()).norm(), 2e-3);
  World world(scene_);
  world.SetHumanPose(pose);
  EXPECT_LT(world.HumanFurniturePenetration(), 0.005);
}

TEST_F(StandSiteTest, CanPlaceAsksTheSearchOnlyAboveHighBoards) {
  EXPECT_TRUE(search_.CanPlace(Cup(), Placement("board")));       // 1.0 m: not a high board
  EXPECT_TRUE(search_.CanPlace(Cup(), Placement("table_spot")));  // 0.7 m
  EXPECT_FALSE(search_.CanPlace(Cup(), Placement("top")));        // 2.3 m: out of reach
  // The answer is kept: asked again, the same.
  EXPECT_FALSE(search_.CanPlace(Cup(), Placement("top")));
}

TEST_F(StandSiteTest, StepBackStopsShortOfTheChairBehind) {
  const Eigen::Vector2d outward(-1, 0);
  // Open floor behind a stand point at the table's far side: the full 0.3 m.
  EXPECT_NEAR(search_.StepBack(Eigen::Vector2d(-2.3, 0), Eigen::Vector2d(1, 0), 1), 0.3, 1e-9);
  // In front of the shelf the chair's hard margin (0.24 m round its 0.2 m footprint, from
  // x = -0.56) is 0.16 m behind a stand point at x = -0.4.
  const double back = search_.StepBack(Eigen::Vector2d(-0.4, 0), outward, 0);
  EXPECT_GE(back, 0.1);
  EXPECT_LE(back, 0.15 + 1e-9);
}

}  // namespace
}  // namespace intentsim::sim::scripted
