#include "intentsim/sim/scripted_human.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>

#include "intentsim/sim/huge_pages.h"
#include "intentsim/sim/world.h"

namespace intentsim::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr double kFps = predictor::kMoGazeFps;
constexpr double kDt = 1.0 / kFps;
constexpr int kCancelPollFrames = 1200;  // EpisodeSpec::cancel is asked every 10 s of frames

// Components of a recording's random streams (DeriveSeed).
enum Component : int { kTaskStream = 1, kMotionStream = 2, kGazeStream = 3, kTrackerStream = 4 };

double WrapAngle(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

// Yaw of the MoGaze base whose forward (-Y_B) points along `dir` (horizontal).
double YawFacing(const Eigen::Vector2d& dir) { return std::atan2(dir.x(), -dir.y()); }
Eigen::Vector2d Forward(double yaw) { return Eigen::Vector2d(std::sin(yaw), -std::cos(yaw)); }
Eigen::Vector2d LeftOf(const Eigen::Vector2d& f) { return Eigen::Vector2d(-f.y(), f.x()); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}
void CheckRange(const char* type, const char* name, double v, double lo, double hi) {
  Require(std::isfinite(v) && v >= lo && v <= hi,
          std::string(type) + "::" + name + " = " + std::to_string(v) + ". Violated constraint: " +
              std::to_string(lo) + " <= " + name + " <= " + std::to_string(hi));
}

// ----------------------------------------------------------------------------------------------
// Floor grid and path planning.

// Occupancy of the floor: cells whose centre is within `inflate` of a furniture or obstacle
// shape's footprint (shapes between ankle and head height). The hard margin, which the base
// centre never enters, depends on how high the shape reaches: below the hanging hands (a chair
// seat, its legs) only the legs pass it; up to the hands (a table top, a chair's backrest) the
// hands hang beside it; above them (shelf sides) the swinging arm would hit it.
class FloorGrid {
 public:
  // Extra A* cost of a step into a cell of the soft margin (a step costs 1 or sqrt 2).
  static constexpr float kSoftCost = 0.5f;
  // Shapes whose top stays below this height (metres) pass under the hanging hands.
  static constexpr double kLegTop = 0.5;
  // Shapes whose top stays below this height reach the hands, not the swinging arms.
  static constexpr double kLowTop = 0.8;
  // The hard margins (metres) of shapes up to kLegTop, up to kLowTop and above it.
  struct Margins {
    double legs = 0.24;
    double low = 0.22;
    double high = 0.32;
  };

  FloorGrid(const SceneModel& scene, const Margins& margins, double soft_extra, double cell)
      : cell_(cell) {
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (int bi = 0; bi < scene.num_bodies(); ++bi) {
      const SceneBody& b = scene.body(bi);
      if (b.kind == SceneBodyKind::kGoal) continue;
      for (const SceneShape& s : b.shapes) {
        const Eigen::Isometry3d X = b.X_WB * s.X_BS;
        Eigen::Vector3d h = s.type == SceneShape::Type::kBox
                                ? Eigen::Vector3d(0.5 * s.size)
                                : Eigen::Vector3d(s.size.x(), s.size.x(), 0.5 * s.size.y());
        const Eigen::Vector3d ext = X.linear().cwiseAbs() * h;
        const Eigen::Vector3d c = X.translation();
        const double top = c.z() + ext.z();
        if (top < 0.05 || c.z() - ext.z() > 1.9) continue;
        const double margin =
            top <= kLegTop ? margins.legs : (top <= kLowTop ? margins.low : margins.high);
        boxes_.push_back(
            {c.head<2>() - ext.head<2>(), c.head<2>() + ext.head<2>(), bi, margin, top});
        lo = lo.cwiseMin(boxes_.back().lo);
        hi = hi.cwiseMax(boxes_.back().hi);
      }
    }
    if (boxes_.empty()) {
      lo = Eigen::Vector2d(-1, -1);
      hi = Eigen::Vector2d(1, 1);
    }
    origin_ = lo - Eigen::Vector2d(2.0, 2.0);
    const Eigen::Vector2d size = hi - lo + Eigen::Vector2d(4.0, 4.0);
    nx_ = static_cast<int>(std::ceil(size.x() / cell_));
    ny_ = static_cast<int>(std::ceil(size.y() / cell_));
    occ_.assign(static_cast<size_t>(nx_) * ny_, 0);
    hard_body_.assign(occ_.size(), -1);
    // Each box marks the cells within its soft reach; a cell's hard body is the first box (in
    // scene order) whose hard margin holds it.
    for (const Box& b : boxes_) {
      const double reach = b.margin + soft_extra;
      const auto [x0, y0] = Cell(b.lo - Eigen::Vector2d(reach, reach));
      const auto [x1, y1] = Cell(b.hi + Eigen::Vector2d(reach, reach));
      for (int iy = std::max(0, y0); iy <= std::min(ny_ - 1, y1); ++iy) {
        for (int ix = std::max(0, x0); ix <= std::min(nx_ - 1, x1); ++ix) {
          const Eigen::Vector2d p = Centre(ix, iy);
          const double d = (p - p.cwiseMax(b.lo).cwiseMin(b.hi)).norm();
          const int i = Index(ix, iy);
          if (d < b.margin && hard_body_[i] < 0) {
            hard_body_[i] = b.body;
            occ_[i] = 2;
          } else if (d < reach && occ_[i] == 0) {
            occ_[i] = 1;
          }
        }
      }
    }
  }

  // Horizontal distance from p to the nearest footprint that reaches above kLegTop (up to the
  // hands), ignoring bodies `skip_a` and `skip_b`.
  double HandClearance(const Eigen::Vector2d& p, int skip_a, int skip_b) const {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Box& b : boxes_) {
      if (b.top <= kLegTop || b.body == skip_a || b.body == skip_b) continue;
      nearest = std::min(nearest, (p - p.cwiseMax(b.lo).cwiseMin(b.hi)).norm());
    }
    return nearest;
  }
  Eigen::Vector2d Centre(int ix, int iy) const {
    return origin_ + cell_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
  }
  bool Inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  // The body whose hard margin holds the point, or -1.
  int HardBodyAt(const Eigen::Vector2d& p) const {
    const auto [ix, iy] = Cell(p);
    return Inside(ix, iy) ? hard_body_[Index(ix, iy)] : -1;
  }
  // Walkable: not within the hard margin of a footprint (the soft margin costs extra).
  bool Free(int ix, int iy) const { return Inside(ix, iy) && occ_[Index(ix, iy)] < 2; }
  bool Clear(int ix, int iy) const { return Inside(ix, iy) && occ_[Index(ix, iy)] == 0; }
  int SoftCells(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * cell_))));
    int soft = 0;
    for (int k = 0; k <= n; ++k) {
      const auto [ix, iy] = Cell(a + (b - a) * (static_cast<double>(k) / n));
      if (!Free(ix, iy)) return 1 << 20;
      soft += occ_[Index(ix, iy)] == 1 ? 1 : 0;
    }
    return soft;
  }
  std::pair<int, int> Cell(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d q = (p - origin_) / cell_;
    return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
  }
  bool FreeAt(const Eigen::Vector2d& p) const {
    const auto [ix, iy] = Cell(p);
    return Free(ix, iy);
  }
  int Index(int ix, int iy) const { return iy * nx_ + ix; }
  // Nearest free cell centre to p (breadth-first over cells).
  std::optional<Eigen::Vector2d> NearestFree(const Eigen::Vector2d& p) const {
    auto [sx, sy] = Cell(p);
    if (Clear(sx, sy)) return p;
    for (int r = 1; r < std::max(nx_, ny_); ++r) {
      double best = 1e18;
      std::optional<Eigen::Vector2d> out;
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max(std::abs(dx), std::abs(dy)) != r || !Clear(sx + dx, sy + dy)) continue;
          const Eigen::Vector2d c = Centre(sx + dx, sy + dy);
          if ((c - p).squaredNorm() < best) {
            best = (c - p).squaredNorm();
            out = c;
          }
        }
      }
      if (out) return out;
    }
    return std::nullopt;
  }

  // A* over 8-connected free cells, then shortcut by line of sight. Empty when no path exists.
  std::vector<Eigen::Vector2d> Plan(const Eigen::Vector2d& start,
                                    const Eigen::Vector2d& goal) const {
    const auto [sx, sy] = Cell(start);
    // Plain ints, not a structured binding: the heuristic lambda captures them (clang < 16
    // cannot capture structured bindings).
    const std::pair<int, int> goal_cell = Cell(goal);
    const int gx = goal_cell.first, gy = goal_cell.second;
    if (!Free(sx, sy) || !Free(gx, gy)) return {};
    const int n = nx_ * ny_;
    std::vector<float> cost(n, std::numeric_limits<float>::infinity());
    std::vector<int> parent(n, -1);
    using Item = std::pair<float, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    auto h = [&](int ix, int iy) { return static_cast<float>(std::hypot(ix - gx, iy - gy)); };
    const int s = Index(sx, sy), g = Index(gx, gy);
    cost[s] = 0;
    open.push({h(sx, sy), s});
    while (!open.empty()) {
      const auto [f, i] = open.top();
      open.pop();
      if (i == g) break;
      const int ix = i % nx_, iy = i / nx_;
      if (f - h(ix, iy) > cost[i] + 1e-4f) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || !Free(ix + dx, iy + dy)) continue;
          const int j = Index(ix + dx, iy + dy);
          const float c = cost[i] + ((dx != 0 && dy != 0) ? 1.41421356f : 1.0f) +
                          (occ_[j] == 1 ? kSoftCost : 0.0f);
          if (c < cost[j]) {
            cost[j] = c;
            parent[j] = i;
            open.push({c + h(ix + dx, iy + dy), j});
          }
        }
      }
    }
    if (parent[g] < 0 && g != s) return {};
    std::vector<Eigen::Vector2d> cells;
    for (int i = g; i >= 0; i = parent[i]) {
      cells.push_back(Centre(i % nx_, i / nx_));
      if (i == s) break;
    }
    std::reverse(cells.begin(), cells.end());
    cells.front() = start;
    cells.back() = goal;
    // Shortcut by line of sight: never through the hard margin, and through the soft margin
    // no more than the cell path it replaces.
    std::vector<int> soft_prefix(cells.size() + 1, 0);
    for (size_t k = 0; k < cells.size(); ++k) {
      const auto [ix, iy] = Cell(cells[k]);
      soft_prefix[k + 1] = soft_prefix[k] + (Inside(ix, iy) && occ_[Index(ix, iy)] == 1 ? 2 : 0);
    }
    std::vector<Eigen::Vector2d> out{cells.front()};
    size_t i = 0;
    while (i + 1 < cells.size()) {
      size_t j = cells.size() - 1;
      while (j > i + 1 && SoftCells(cells[i], cells[j]) > soft_prefix[j + 1] - soft_prefix[i]) --j;
      out.push_back(cells[j]);
      i = j;
    }
    return out;
  }

 private:
  struct Box {
    Eigen::Vector2d lo, hi;
    int body = -1;
    double margin = 0.0;  // hard margin
    double top = 0.0;     // height of the shape's top
  };
  double cell_;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<Box> boxes_;
  std::vector<uint8_t> occ_;
  std::vector<int> hard_body_;  // body whose hard margin holds the cell, or -1
};

// Cuts the corners of a polyline (Chaikin), keeping the end points and the first and last
// segments' outer ends.
std::vector<Eigen::Vector2d> CutCorners(const std::vector<Eigen::Vector2d>& in, int iterations) {
  std::vector<Eigen::Vector2d> p = in;
  for (int it = 0; it < iterations && p.size() > 2; ++it) {
    std::vector<Eigen::Vector2d> q{p.front()};
    for (size_t i = 0; i + 1 < p.size(); ++i) {
      const Eigen::Vector2d a = p[i], b = p[i + 1];
      if (i > 0) q.push_back(0.75 * a + 0.25 * b);
      if (i + 2 < p.size()) q.push_back(0.25 * a + 0.75 * b);
    }
    q.push_back(p.back());
    p = q;
  }
  return p;
}

// A polyline parametrised by arc length.
struct Polyline {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> s;  // cumulative length
  explicit Polyline(std::vector<Eigen::Vector2d> pts) : points(std::move(pts)) {
    s.assign(points.size(), 0.0);
    for (size_t i = 1; i < points.size(); ++i) s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
  }
  double length() const { return s.empty() ? 0.0 : s.back(); }
  size_t Segment(double d) const {
    size_t i = 0;
    while (i + 2 < points.size() && s[i + 1] < d) ++i;
    return i;
  }
  Eigen::Vector2d At(double d) const {
    if (points.size() == 1) return points[0];
    const size_t i = Segment(d);
    const double len = s[i + 1] - s[i];
    const double u = len > 1e-12 ? std::clamp((d - s[i]) / len, 0.0, 1.0) : 1.0;
    return points[i] + u * (points[i + 1] - points[i]);
  }
  Eigen::Vector2d Tangent(double d) const {
    if (points.size() == 1) return Eigen::Vector2d(0, -1);
    size_t i = Segment(d);
    while (i + 1 < points.size() && (points[i + 1] - points[i]).norm() < 1e-9) ++i;
    if (i + 1 >= points.size()) return Eigen::Vector2d(0, -1);
    return (points[i + 1] - points[i]).normalized();
  }
};

// ----------------------------------------------------------------------------------------------
// Grasp geometry.

struct ObjectGeometry {
  double radius = 0.05;  // horizontal footprint radius, metres
  double height = 0.1;   // vertical extent at rest, metres
  bool top_grasp = false;
};

ObjectGeometry GeometryOf(const SceneModel& scene, int body) {
  ObjectGeometry g;
  const SceneBody& b = scene.body(body);
  g.radius = scene.FootprintRadius(body);
  double lo = 1e9, hi = -1e9;
  for (const SceneShape& s : b.shapes) {
    const Eigen::Matrix3d R = b.R_LB_rest * s.X_BS.linear();
    const double cz = (b.R_LB_rest * s.X_BS.translation()).z();
    double ext;
    if (s.type == SceneShape::Type::kBox) {
      ext = 0.5 * (R.row(2).cwiseAbs().dot(s.size));
    } else {
      const double c = std::abs(R(2, 2));
      ext = c * 0.5 * s.size.y() + std::sqrt(std::max(0.0, 1.0 - c * c)) * s.size.x();
    }
    lo = std::min(lo, cz - ext);
    hi = std::max(hi, cz + ext);
  }
  g.height = hi - lo;
  g.top_grasp = g.height < 0.03;  // plates are picked at the rim from above
  return g;
}

// Supports higher than this (world z of the surface, metres) are high boards: an object picked
// from or placed on one is side-grasped near its top, so that the forearm passes over the
// board's front edge instead of through it.
constexpr double kHighBoardZ = 1.40;
// A stand point on a high board is usable when the body stays this clear of the furniture.
constexpr double kCleanDepth = 0.02;

// The natural right-hand pose for an object standing with its footprint centre at p_floor
// (on the support surface), approached along the horizontal direction a. `high_grip`: a side
// grasp takes the object up to 3 cm higher, nearer its top (kHighBoardZ). `tilt_rad`: a side
// grasp's hand plane leans back this much from the vertical (MotionParams::side_grasp_tilt_deg).
Eigen::Isometry3d NaturalHand(const ObjectGeometry& g, const Eigen::Vector3d& p_floor,
                              const Eigen::Vector2d& a2, bool high_grip, double tilt_rad) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a(a2.x(), a2.y(), 0.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (g.top_grasp) {
    // Fingers (-x of the wrist) along the approach, palm (z) down, at the near rim.
    X.linear() << -a, up.cross(a), -up;
    X.translation() = p_floor - a * std::max(0.0, g.radius - 0.035) + up * (g.height + 0.016);
  } else {
    // Side grasp: fingers wrap to the left, palm normal back toward the body, thumb up and
    // leaning back by the tilt (about the finger axis: the hand's centre stays where it is).
    const Eigen::Vector3d right = a.cross(up);
    const Eigen::Vector3d thumb = std::cos(tilt_rad) * up - std::sin(tilt_rad) * a;
    X.linear() << right, thumb, right.cross(thumb);
    const double usual = std::clamp(0.5 * g.height, 0.045, 0.13);
    const double grip = high_grip ? std::max(usual, std::min(0.9 * g.height, usual + 0.03)) : usual;
    X.translation() = p_floor - a * (g.radius + 0.016) + up * grip;
  }
  return X;
}

// Footprint centre of an object pose on its support: the body origin projected down to the
// lowest point (PoseAtPlacement puts the lowest point on p_WP).
Eigen::Vector3d FootprintCentre(const SceneModel& scene, int placement) {
  return scene.placements()[placement].p_WP;
}

// Preferred elbow direction in the base frame: down, a little back and out to the right.
const Eigen::Vector3d kElbowHint_B(-0.25, 0.4, -1.0);
// A walk begins once the turn toward the path is within this angle (degrees).
constexpr double kWalkTurnDeg = 80.0;
// Samples (half a cell apart) in soft margins that a straight final approach to a stand point
// may have: enough for the stand point's own cells, too few for a line along the furniture.
constexpr int kStandSoftSamples = 3;
// How much a table side facing the person is preferred (metres of edge distance, ChooseSide).
constexpr double kTowardSideWeight = 0.45;
// The last steps of a walk, seconds: the eyes do not fixate the floor ahead in them.
constexpr double kLastStepsSec = 0.8;
// Walks turn toward the stand point's facing over this last stretch, metres.
constexpr double kFaceTurnDist = 0.6;
// After a grasp or a release the person steps back this far from the stand point, metres.
constexpr double kStepBack = 0.3;
// After a grasp or a release the hand is first drawn back this far along the approach, metres.
constexpr double kDrawBack = 0.28;
// A retract's last variants draw the hand this much further back and this much higher, metres.
constexpr double kFarDrawBack = 0.15, kFarDrawUp = 0.05;
// A retract lasts retract_sec times this; its trunk and feet move from this share of it on.
constexpr double kRetractFactor = 1.2, kRetractTrunkStart = 0.45;
// Reaches, retracts and turns are replanned when a link would go deeper than this into the
// furniture (checked in the planning world), metres.
constexpr double kClearance = 0.01;
// The gait amplitude changes by at most this much a frame (from full to none in 0.25 s): a
// foot in mid-swing moves with it, by up to ~30 cm from full to none.
constexpr double kGaitAmpRate = 1.0 / 30.0;
// Over a walk's last kFaceTurnDist, where the heading filter stiffens, the body turns at most
// this fast, degrees per second: a corner of the path there turned it at up to ~1,600 deg/s,
// swinging a foot 10 cm a frame. (Turning at most 360 deg/s all along the walk put hips and
// elbows into the shelves during arrivals.) A walk that ends short of its final heading by
// 20 degrees or more turns the rest on the spot (Turn); in the recordings measured (p1_1, p4_1,
// p6_1 and p6_2 of seed 1) none ended more than 1 degree short.
constexpr double kFinalTurnRate = 720.0;
// A walk's shorter steps near its ends: within this far of the start and of the end, easing
// to full steps over kNearEndBlend beyond, metres.
constexpr double kNearEndStart = 0.5, kNearEndStop = 0.8, kNearEndBlend = 0.3;
// Joint sets for the planning checks: every link (empty); the legs and the left arm (what a
// reach or place that overlaps the end of a walk leaves as the walk made them, but for its
// crouch's bend of the legs and its lean's share of the left arm's swing; it checks those).
constexpr std::span<const int> kAllJoints;
constexpr int kWalkTailJoints[] = {
    static_cast<int>(HumanJoint::kLInnerShoulder), static_cast<int>(HumanJoint::kLShoulder),
    static_cast<int>(HumanJoint::kLElbow),         static_cast<int>(HumanJoint::kLWrist),
    static_cast<int>(HumanJoint::kLHip),           static_cast<int>(HumanJoint::kLKnee),
    static_cast<int>(HumanJoint::kLAnkle),         static_cast<int>(HumanJoint::kLToe),
    static_cast<int>(HumanJoint::kRHip),           static_cast<int>(HumanJoint::kRKnee),
    static_cast<int>(HumanJoint::kRAnkle),         static_cast<int>(HumanJoint::kRToe)};
// Arm tuck while walking past obstacles (Scripter::ArmTuck): full within kTuckFull of the base
// centre, none beyond kTuckNone (metres), drawn in kTuckLead seconds ahead, not for the
// furniture at either end within kTuckFreeEnds (metres) of the path's ends; the right hand
// (IK) moves in to the body and up by kTuckedHandShift_B (base frame: +x left, +z up).
constexpr double kTuckFull = 0.30, kTuckNone = 0.42, kTuckLead = 0.4, kTuckFreeEnds = 0.8;
const Eigen::Vector3d kTuckedHandShift_B(0.11, -0.02, 0.10);
// Walking margins while carrying: the object is held in front of the body at chest height,
// where it would sweep through the corners of shelves.
constexpr FloorGrid::Margins kCarryMargins{.high = 0.42};
// Elbow postures tried by the guarded hand movements (base frame: +x left, +y back, +z up):
// the preferred one, closer to the body, further out, lower and back, forward; then two that
// raise the elbow out to the side, as people do for high shelves, and two that raise it
// higher still (up and out, up and back) for the top boards.
const Eigen::Vector3d kElbowVariants_B[] = {kElbowHint_B,
                                            Eigen::Vector3d(0.0, 0.3, -1.0),
                                            Eigen::Vector3d(-0.7, 0.3, -1.0),
                                            Eigen::Vector3d(-0.15, 0.8, -1.0),
                                            Eigen::Vector3d(-0.3, -0.2, -1.0),
                                            Eigen::Vector3d(-1.0, 0.3, -0.3),
                                            Eigen::Vector3d(-1.0, 0.2, 0.2),
                                            Eigen::Vector3d(-0.6, 0.0, 0.8),
                                            Eigen::Vector3d(-0.2, 0.4, 0.9)};
constexpr int kNumElbowVariants = 9;
static_assert(std::size(kElbowVariants_B) == kNumElbowVariants);
// Extra height of the pre-grasp point tried by guarded reaches and places, metres: the hand
// comes in higher over the front edge of a shelf board.
constexpr double kPreLiftVariants[] = {0.0, 0.06, 0.12};
// The right shoulder is this far right of the base centre (MoGaze p1_1 skeleton), metres.
constexpr double kShoulderOffset = 0.17;
// The squat candidates of the stand point search crouch 0.9 × (top − hand height), at most
// 0.45 m, with top = kSquatTop for the first and kSquatStep higher for the second (metres).
constexpr double kSquatTop = 1.05, kSquatStep = 0.2;
// A reach that rises first does so in front of the right shoulder, this far in front of the
// stand point, metres.
constexpr double kRiseFront = 0.10;
// Gait amplitude of the arrival steps that a reach overlaps, in its short-step variant.
constexpr double kShortArrivalStep = 0.3;
// Shortest reach or place, seconds (the sampled durations are clamped to it).
constexpr double kMinReachSec = 0.45;
// Share of a reach or place by which the trunk's lean lags its crouch, in their ducking variant.
constexpr double kDuckLeanLag = 0.6;

// ----------------------------------------------------------------------------------------------
// The script: per-frame body commands and the events of each action.

struct ScriptFrame {
  BodyCommand cmd;
  int held = -1;             // goal body index attached to the hand in this frame
  bool hand_flight = false;  // the hand moves to a grasp or place target
  double motion = 0.0;       // walking intensity in [0, 1]
};

// Fixed choices of a scripted action (ScriptedAction with names resolved to indices).
struct ActionChoices {
  bool scripted = false;
  int index = -1;  // position in EpisodeSpec::script
  std::optional<double> idle_sec, gaze_lead_sec;
  bool look_at_object = true;
  std::vector<int> distractors;  // scene body indices
};

struct ActionEvents {
  int body = 0, goal = 0, from = 0, to = 0;
  ActionChoices choices;
  // A point at the pick furniture well away from the object, for approaches that must not
  // look at the object before the lead (or at all).
  Eigen::Vector3d look_away = Eigen::Vector3d::Zero();
  int idle_start = 0, walk_pick_start = 0, walk_pick_end = 0;
  int reach_onset = 0, contact = 0, lift = 0;
  int walk_place_start = 0, walk_place_end = 0, place_onset = 0, release = 0, done = 0;
  Eigen::Isometry3d X_HandObj = Eigen::Isometry3d::Identity();  // object in the hand frame
  Eigen::Isometry3d X_WObj_place = Eigen::Isometry3d::Identity();
  Eigen::Vector3d pick_destination = Eigen::Vector3d::Zero();  // walk gaze target
  Eigen::Vector3d place_destination = Eigen::Vector3d::Zero();
  Eigen::Vector3d place_spot = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_pick = Eigen::Vector3d::Zero(), hand_place = Eigen::Vector3d::Zero();
  // Other goals near the object when it is picked: (goal index, distance in metres).
  std::vector<std::pair<int, double>> neighbours;
};

// Where the person stands to handle an object at a placement.
struct Site {
  Eigen::Vector2d base = Eigen::Vector2d::Zero();
  Eigen::Vector2d outward = Eigen::Vector2d(0, 1);  // unit, from the furniture into the room
  double yaw = 0.0;
  double lean = 0.0, crouch = 0.0;
  Eigen::Isometry3d X_WHand = Eigen::Isometry3d::Identity();
  int elbow = 0;  // index into kElbowVariants_B of the posture that keeps the arm clear
  bool reachable = true;
  double depth = 0.0;  // deepest penetration into furniture of the grasp posture, metres
};

class Scripter {
 public:
  Scripter(const SceneModel& scene, const HumanModel& model, const ParticipantParams& participant,
           PostureComposer* composer, std::mt19937_64* rng)
      : scene_(scene),
        p_(participant),
        m_(participant.motion),
        composer_(composer),
        rng_(*rng),
        grid_(scene, FloorGrid::Margins{}, 0.10, 0.05),
        carry_grid_(scene, kCarryMargins, 0.10, 0.05),
        plan_world_(scene, model) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int b : scene.location_bodies()) c += scene.body(b).X_WB.translation().head<2>();
    room_centre_ = scene.location_bodies().empty()
                       ? c
                       : Eigen::Vector2d(c / static_cast<double>(scene.location_bodies().size()));
    values_ = Eigen::VectorXd::Zero(kNumJointColumns);
  }

  std::vector<ScriptFrame> frames;
  std::vector<ActionEvents> events;

  // Whether this person can put `body` on `placement` and take it from there with the body
  // clear of the furniture (kCleanDepth): true for supports up to kHighBoardZ; above, the stand
  // point search decides (with the shoulder-aligned lateral offset in place of the random one,
  // so no random numbers are drawn). Task programs put nothing where this is false. The answer
  // depends on the object's geometry and the placement only: searched once for each pair (the
  // four cups, and the four plates, share theirs).
  bool CanPlace(int body, int placement) {
    const Eigen::Vector3d floor = FootprintCentre(scene_, placement);
    if (floor.z() <= kHighBoardZ) return true;
    const ObjectGeometry geo = GeometryOf(scene_, body);
    const auto key = std::make_tuple(geo.radius, geo.height, geo.top_grasp, placement);
    if (const auto it = can_place_.find(key); it != can_place_.end()) return it->second;
    const Site site = MakeSiteAt(
        placement,
        [&](const Eigen::Vector2d& a) { return NaturalHand(geo, floor, a, true, GraspTilt()); },
        ChooseSide(placement), 1.0);
    return can_place_[key] = site.reachable && site.depth <= kCleanDepth;
  }

  // `choices` is empty or has one entry per action; `start_poses` is the pose of every scene
  // body at the start. Throws EpisodeCancelled when `cancel` (if any) returns true before an
  // action.
  void Run(const std::vector<PickPlaceAction>& actions, const std::vector<ActionChoices>& choices,
           const std::vector<Eigen::Isometry3d>& start_poses, const std::function<bool()>& cancel) {
    object_pose_ = start_poses;
    // Start: standing in the middle of the room, facing the first object's furniture.
    const Eigen::Vector2d start = grid_.NearestFree(room_centre_).value_or(room_centre_);
    base_ = start;
    yaw_ = 0.0;
    if (!actions.empty()) {
      const Eigen::Vector3d obj = scene_.placements()[actions[0].from].p_WP;
      const Eigen::Vector2d d = obj.head<2>() - base_;
      if (d.norm() > 1e-6) yaw_ = YawFacing(d.normalized());
    }
    hand_rel_ = composer_->neutral_hand_B();
    // About 9 s per action: one allocation instead of a growing copy for most recordings.
    frames.reserve(frames.size() + actions.size() * 12 * static_cast<size_t>(kFps));
    AdviseHugePages(frames.data(), frames.capacity() * sizeof(ScriptFrame));
    for (size_t i = 0; i < actions.size(); ++i) {
      if (cancel && cancel()) throw EpisodeCancelled();
      RunAction(actions[i], choices.empty() ? ActionChoices{} : choices[i]);
    }
    Stand(0.5 + Uniform(0.0, 0.5));
  }

 private:
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double Normal(double mean, double sd) { return std::normal_distribution<double>(mean, sd)(rng_); }
  int frame() const { return static_cast<int>(frames.size()); }

  Eigen::Isometry3d HandWorld() const { return BaseFrame(base_, yaw_) * hand_rel_; }
  Eigen::Vector3d ElbowHint() const { return BaseFrame(base_, yaw_).linear() * elbow_B_; }

  // The motion state a guarded phase restores between its attempts.
  struct State {
    Eigen::Vector2d base;
    double yaw, phase, lean, crouch;
    Eigen::Isometry3d hand_rel;
    Eigen::Vector3d elbow_B;
    size_t frames;
  };
  State Save() const {
    return {base_, yaw_, phase_, lean_, crouch_, hand_rel_, elbow_B_, frames.size()};
  }
  void Restore(const State& s) {
    base_ = s.base;
    yaw_ = s.yaw;
    phase_ = s.phase;
    lean_ = s.lean;
    crouch_ = s.crouch;
    hand_rel_ = s.hand_rel;
    elbow_B_ = s.elbow_B;
    frames.resize(s.frames);
  }

  // Deepest penetration into furniture over the frames from `first` on (every second frame,
  // both neighbours of a frame in contact, and the last), checked in the planning world; the
  // check stops once it reaches `enough`. A swinging foot moves up to 3 cm a frame: a contact
  // in one frame can be a deep one in the next. Frames from `tail_from` on are checked for
  // kWalkTailJoints only.
  double PhasePenetration(size_t first, double enough = std::numeric_limits<double>::infinity(),
                          size_t tail_from = std::numeric_limits<size_t>::max()) {
    auto at = [&](size_t i) {
      return Penetration(frames[i].cmd, enough, i >= tail_from ? kWalkTailJoints : kAllJoints);
    };
    double worst = 0.0;
    for (size_t i = first; i < frames.size() && worst < enough; i += 2) {
      const double depth = at(i);
      worst = std::max(worst, depth);
      if (depth > 0.0 && worst < enough) {
        if (i > first) worst = std::max(worst, at(i - 1));
        if (i + 1 < frames.size() && worst < enough) worst = std::max(worst, at(i + 1));
      }
    }
    if (frames.size() > first && worst < enough) worst = std::max(worst, at(frames.size() - 1));
    return worst;
  }

  // Runs `phase(variant)` for variant 0, 1, ... until one keeps every link within kClearance
  // of the furniture surfaces; when none does, the variant that penetrates least. The variants
  // use no random numbers, so retrying does not shift the random stream.
  // A phase that rewrites the last `rewrites` frames before it (an overlapping movement) gets
  // them back before each attempt, and they are checked too. With `fallbacks` >= 0 only the
  // first `fallbacks` variants may be taken as the least bad; the others only when clear.
  // The last `tail` frames of the phase are checked for kWalkTailJoints only: the movement
  // that follows rewrites the rest of the body there (and checks it).
  template <typename PhaseFn>
  void Guarded(int variants, PhaseFn phase, size_t rewrites = 0, int fallbacks = -1,
               size_t tail = 0) {
    const State saved = Save();
    const size_t first = saved.frames - std::min(rewrites, saved.frames);
    const std::vector<ScriptFrame> before(frames.begin() + first, frames.end());
    double best = std::numeric_limits<double>::infinity();
    int best_variant = 0;
    auto attempt = [&](int v) {
      Restore(saved);
      std::copy(before.begin(), before.end(), frames.begin() + first);
      phase(v);
    };
    for (int v = 0; v < variants; ++v) {
      attempt(v);
      const bool fallback = fallbacks < 0 || v < fallbacks;
      // A variant no better than the best so far is not taken: its check may stop there.
      const size_t tail_from = frames.size() - std::min(tail, frames.size());
      const double depth = PhasePenetration(first, fallback ? best : kClearance, tail_from);
      if (depth <= kClearance) return;
      if (fallback && depth < best) {
        best = depth;
        best_variant = v;
      }
    }
    attempt(best_variant);
  }

  void Emit(const Eigen::Isometry3d& X_WHand, double gait_amp, bool flight, double motion) {
    ScriptFrame f;
    f.cmd.p_W_base = base_;
    f.cmd.yaw = yaw_;
    f.cmd.gait_phase = phase_;
    f.cmd.gait_amplitude = GaitAmp(gait_amp);
    f.cmd.arm_tuck = tuck_;
    f.cmd.lean = lean_;
    f.cmd.crouch = crouch_;
    f.cmd.right_hand.R_WHand = X_WHand.linear();
    f.cmd.right_hand.p_WHand = X_WHand.translation();
    f.cmd.right_hand.elbow_hint_W = ElbowHint();
    f.held = held_;
    f.hand_flight = flight;
    f.motion = motion;
    frames.push_back(f);
  }

  // `wanted` as the next frame's gait amplitude: within kGaitAmpRate of the last frame's.
  double GaitAmp(double wanted) const {
    const double last = frames.empty() ? 0.0 : frames.back().cmd.gait_amplitude;
    return std::clamp(wanted, last - kGaitAmpRate, last + kGaitAmpRate);
  }

  // A frame of stepping toward gait amplitude `amp` (within GaitAmp's limit), the hand in its
  // walking pose with the swing of the amplitude reached.
  void EmitStep(double amp, double motion) {
    const double a = GaitAmp(amp);
    Emit(WalkingHand(a), a, false, motion);
  }

  // The relative hand pose while walking: neutral with swing, or the carrying pose.
  Eigen::Isometry3d WalkingHand(double amp) const {
    Eigen::Isometry3d X = hand_rel_;
    if (held_ < 0) {
      // The arm swings as a pendulum about the shoulder, against the left arm (whose hand goes
      // back while sin(phase) > 0): the hand's orientation swings with it.
      const double swing =
          -p_.motion.posture.arm_swing * amp * (1.0 - kArmTuckSwingCut * tuck_) * std::sin(phase_);
      const Eigen::Vector3d shoulder_B(0.0, 0.0, composer_->shoulder_height());
      const Eigen::Isometry3d about_shoulder = Eigen::Translation3d(shoulder_B) *
                                               Eigen::AngleAxisd(swing, Eigen::Vector3d::UnitX()) *
                                               Eigen::Translation3d(-shoulder_B);
      X = about_shoulder * X;
      X.translation() += tuck_ * kTuckedHandShift_B;
    }
    return BaseFrame(base_, yaw_) * X;
  }

  void Stand(double duration_sec) {
    const int n = std::max(1, static_cast<int>(std::lround(duration_sec * kFps)));
    // The steps of a turn or walk just before ease out (GaitAmp), the hand's swing with them.
    for (int k = 0; k < n; ++k) EmitStep(0.0, 0.0);
  }

  // Turns on the spot to `target_yaw` with small steps. Near chairs the steps get smaller
  // (variants 1, 2: shorter steps; 3: the feet stay under the body) or the turn goes the
  // other way round (variant 4), whichever keeps the feet out of the furniture.
  // With `leave_deg` > 0 the turn stops that far short of the target (the walk that follows
  // turns the rest while it speeds up).
  // With `overlap` > 0 the turn begins that many frames back, during the movement that brought
  // the hand to its walking pose (a retract while stepping back): those frames keep their base,
  // gait and hand path relative to the body, and the body turns under them. Variants 5-9 are
  // variants 0-4 without the overlap. Returns the number of frames the turn overlapped (0 when
  // there was nothing to turn).
  int Turn(double target_yaw, double leave_deg = 0.0, int overlap = 0) {
    double delta = WrapAngle(target_yaw - yaw_);
    if (std::abs(delta) < std::max(20.0, leave_deg) * kDegToRad) return 0;
    delta -= std::copysign(leave_deg * kDegToRad, delta);
    overlap = std::clamp(overlap, 0, frame());
    int used = 0;
    Guarded(
        overlap > 0 ? 10 : 5,
        [&](int v) {
          static constexpr double kStep[] = {0.25, 0.12, 0.05, 0.0, 0.25};
          const int variant = v % 5;
          const double amp = kStep[variant];
          const double d = variant == 4 ? delta - std::copysign(2.0 * kPi, delta) : delta;
          const double duration = std::abs(d) / (m_.turn_rate_deg_per_sec * kDegToRad) + 0.2;
          const int n = std::max(2, static_cast<int>(std::lround(duration * kFps)));
          const int back = v < 5 ? std::min(overlap, n - 1) : 0;
          used = back;
          const double yaw0 = yaw_;
          const size_t onset = frames.size() - back;
          for (int k = 1; k <= n; ++k) {
            yaw_ = yaw0 + d * MinimumJerk(static_cast<double>(k) / n).s;
            if (k <= back) {
              BodyCommand& c = frames[onset + k - 1].cmd;
              const Eigen::AngleAxisd turn(yaw_ - c.yaw, Eigen::Vector3d::UnitZ());
              const Eigen::Vector3d pivot(c.p_W_base.x(), c.p_W_base.y(), 0.0);
              c.right_hand.p_WHand = pivot + turn * (c.right_hand.p_WHand - pivot);
              c.right_hand.R_WHand = turn * c.right_hand.R_WHand;
              c.right_hand.elbow_hint_W = turn * c.right_hand.elbow_hint_W;
              c.yaw = yaw_;
              continue;
            }
            phase_ += 2.0 * kPi * 0.8 * kDt;
            EmitStep(amp, 0.3 * amp / 0.25);
          }
          yaw_ = WrapAngle(yaw_);
        },
        static_cast<size_t>(overlap));
    return used;
  }

  // How much the arms are drawn in at each of the walk's frames (bases at path distances
  // `dist` of a path `length` long): fully where a footprint that reaches up to the hands is
  // within kTuckFull of the base centre, none beyond kTuckNone; drawn in kTuckLead seconds
  // ahead and let out as long after. The furniture the walk leaves (`from_body`) does not
  // count over the first kTuckFreeEnds metres, the one it goes to over the last.
  std::vector<double> ArmTuck(const std::vector<Eigen::Vector2d>& bases,
                              const std::vector<double>& dist, double length, int from_body,
                              int to_body) const {
    std::vector<double> raw(bases.size());
    for (size_t k = 0; k < bases.size(); ++k) {
      const double c = grid_.HandClearance(bases[k], dist[k] < kTuckFreeEnds ? from_body : -1,
                                           dist[k] > length - kTuckFreeEnds ? to_body : -1);
      raw[k] = 1.0 - MinimumJerk(std::clamp((c - kTuckFull) / (kTuckNone - kTuckFull), 0.0, 1.0)).s;
    }
    const int lead = static_cast<int>(std::lround(kTuckLead * kFps));
    // Ramp in and out over the lead: full at the frame itself, none `lead` + 1 frames away.
    std::vector<double> weight(lead + 1);
    for (int d = 0; d <= lead; ++d) weight[d] = 1.0 - MinimumJerk(d / (lead + 1.0)).s;
    std::vector<double> out(bases.size(), 0.0);
    for (size_t j = 0; j < bases.size(); ++j) {
      if (raw[j] == 0.0) continue;  // tucks nothing anywhere
      const size_t lo = j >= static_cast<size_t>(lead) ? j - lead : 0;
      const size_t hi = std::min(bases.size(), j + lead + 1);
      for (size_t k = lo; k < hi; ++k) {
        out[k] = std::max(out[k], raw[j] * weight[k > j ? k - j : j - k]);
      }
    }
    return out;
  }

  // Walks along `path` (from the current base to its end), from furniture `from_body` to
  // `to_body` (-1: none).
  // `turn_overlap`: frames of the movement before the walk that its first turn overlaps (Turn).
  // With a `final_yaw` the person turns toward it over the last kFaceTurnDist metres (the last
  // steps go sideways where the path arrives along the furniture). `arrival_rewrite`: frames at
  // the end that the next hand movement rewrites but for the legs and the left arm (a reach or
  // place that begins while the person arrives); the walk checks only those there. Returns the
  // number of frames the walk began before it was called (its first turn's overlap).
  int Walk(const std::vector<Eigen::Vector2d>& path, double speed, int from_body = -1,
           int to_body = -1, int turn_overlap = 0, std::optional<double> final_yaw = std::nullopt,
           int arrival_rewrite = 0) {
    Polyline line(path);
    if (line.length() < 0.02) {
      base_ = path.back();
      return 0;
    }
    // People set off while still turning: the turn on the spot leaves the last
    // kWalkTurnDeg to the heading filter of the first steps.
    const int overlapped = Turn(YawFacing(line.Tangent(0.0)), kWalkTurnDeg, turn_overlap);
    WalkProfile profile(line.length(), speed, m_.walk_ramp_sec);
    const int n = std::max(2, static_cast<int>(std::ceil(profile.duration_sec() * kFps)));
    const double alpha = 1.0 - std::exp(-kDt / 0.18);
    std::vector<Eigen::Vector2d> bases(n);
    std::vector<double> dist(n);
    for (int k = 1; k <= n; ++k) {
      dist[k - 1] = profile.Distance(k * kDt);
      bases[k - 1] = line.At(dist[k - 1]);
    }
    const std::vector<double> tuck = ArmTuck(bases, dist, line.length(), from_body, to_body);
    // Close to the furniture and chairs at either end of the walk the steps get shorter when
    // the full stride would put a foot into a chair (variants 1, 2), or all along the walk
    // (variants 3, 4: passing a chair or a table leg on the way; taken only when they clear
    // everything, not as the least bad, so a contact they cannot fix keeps the full steps);
    // last, shuffling steps near the ends (variant 5, a twentieth of the stride, as a turn's
    // smallest steps; also only when it clears everything).
    Guarded(
        6,
        [&](int variant) {
          static constexpr double kNearEndStep[] = {1.0, 0.5, 0.2, 0.5, 0.2, 0.05};
          const bool all_along = variant == 3 || variant == 4;
          for (int k = 1; k <= n; ++k) {
            const double t = k * kDt;
            const double d = profile.Distance(t);
            const double v = profile.Speed(t);
            base_ = bases[k - 1];
            tuck_ = tuck[k - 1];
            double heading = YawFacing(line.Tangent(std::min(d + 0.15, line.length())));
            double follow = alpha;
            if (final_yaw) {
              // The heading filter stiffens as well, so that the walk ends facing final_yaw.
              const double w = MinimumJerk(1.0 - (line.length() - d) / kFaceTurnDist).s;
              heading += w * WrapAngle(*final_yaw - heading);
              follow += (1.0 - alpha) * std::pow(w, 4);
            }
            double turn = follow * WrapAngle(heading - yaw_);
            if (follow > alpha) {
              // The stiffened filter would pass a corner of the path straight on.
              const double max_turn = kFinalTurnRate * kDegToRad * kDt;
              turn = std::clamp(turn, -max_turn, max_turn);
            }
            yaw_ = WrapAngle(yaw_ + turn);
            phase_ += 2.0 * kPi * v / (m_.stride_length * p_.height_scale) * kDt;
            // Near the ends: within kNearEndStart of the start and kNearEndStop of the end,
            // easing to full steps over kNearEndBlend beyond.
            const double outside =
                std::min(d - kNearEndStart, line.length() - kNearEndStop - d) / kNearEndBlend;
            const double near_end =
                all_along ? 1.0 : 1.0 - MinimumJerk(std::clamp(outside, 0.0, 1.0)).s;
            EmitStep(std::clamp(v / (0.6 * m_.walk_speed), 0.0, 1.0) *
                         (1.0 - near_end * (1.0 - kNearEndStep[variant])),
                     std::clamp(v / m_.walk_speed, 0.0, 1.0));
          }
          tuck_ = 0.0;
        },
        0, 3, static_cast<size_t>(std::clamp(arrival_rewrite, 0, n)));
    base_ = path.back();
    return overlapped;
  }

  // Moves the hand from its current world pose via `pre` to `target` in `duration` seconds while
  // the trunk goes to (lean, crouch). Two overlapping minimum-jerk sub-movements.
  // With a non-zero `base_shift` the person steps by that much (world, metres) meanwhile.
  // With `overlap` > 0 the movement begins that many frames back, while the person is still
  // arriving (those frames keep their base and gait and get the hand and trunk); the start
  // pose moves with the body, so the hand leaves the swing without a jump in velocity.
  void MoveHand(const Eigen::Isometry3d& pre, const Eigen::Isometry3d& target, double duration,
                double lean, double crouch, bool flight,
                const Eigen::Vector2d& base_shift = Eigen::Vector2d::Zero(),
                double trunk_start = 0.0, const Eigen::Vector3d& elbow_mid_B = kElbowHint_B,
                const Eigen::Vector3d& elbow_end_B = kElbowHint_B, int overlap = 0,
                double lean_lag = 0.0) {
    const int n = std::max(2, static_cast<int>(std::lround(duration * kFps)));
    overlap = std::clamp(overlap, 0, std::min(n - 1, frame()));
    const size_t onset = frames.size() - overlap;
    // The start pose relative to the body at the onset.
    Eigen::Isometry3d start_rel = hand_rel_;
    double lean0 = lean_, crouch0 = crouch_;
    if (overlap > 0) {
      const BodyCommand& c = frames[onset].cmd;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = c.right_hand.R_WHand;
      X.translation() = c.right_hand.p_WHand;
      start_rel = BaseFrame(c.p_W_base, c.yaw).inverse() * X;
      lean0 = c.lean;
      crouch0 = c.crouch;
    }
    const Eigen::Vector3d elbow0_B = elbow_B_;
    const Eigen::Vector2d base0 = base_;
    const bool stepping = base_shift.norm() > 1e-9;
    // Once the person stands, the start pose stays where it is in the world (also while
    // stepping: the hand is drawn out of the shelf first).
    const Eigen::Isometry3d X_WB0 = BaseFrame(base0, yaw_);
    const Eigen::Quaterniond q0(start_rel.linear()),
        q1_B(X_WB0.linear().transpose() * target.linear());
    for (int k = 1; k <= n; ++k) {
      const double tau = static_cast<double>(k) / n;
      ScriptFrame* rewrite = k <= overlap ? &frames[onset + k - 1] : nullptr;
      const Eigen::Isometry3d X_WB =
          rewrite != nullptr ? BaseFrame(rewrite->cmd.p_W_base, rewrite->cmd.yaw) : X_WB0;
      const Eigen::Isometry3d start = X_WB * start_rel;
      // Reaches overlap the two sub-movements; retracts finish drawing the hand out first.
      const double s1 = MinimumJerk(tau / (flight ? 0.62 : 0.5)).s;
      const double s2 = MinimumJerk((tau - 0.5) / 0.5).s;
      // Trunk and feet move in [trunk_start, 1] (retracts: only once the hand is out).
      const double st = MinimumJerk((tau - trunk_start) / (1.0 - trunk_start)).s;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = start.translation() + (pre.translation() - start.translation()) * s1 +
                        (target.translation() - pre.translation()) * s2;
      // The orientation turns from the start's (relative to the body) to the target's
      // (relative to the body where it stands once there): with the body still turning in an
      // overlap, a slerp between the moving start and the fixed target could flip to the
      // other way round as their angle passes 180 degrees.
      // Reaches turn it with the transport over hand_turn_share of the movement.
      const double so = flight ? MinimumJerk(tau / m_.hand_turn_share).s : s2;
      X.linear() = X_WB.linear() * q0.slerp(so, q1_B).toRotationMatrix();
      // With a `lean_lag` the lean begins that share of the movement after the crouch (the
      // head goes down before it goes forward, under a board above).
      const double sl =
          lean_lag > 0.0
              ? MinimumJerk((tau - trunk_start - lean_lag) / (1.0 - trunk_start - lean_lag)).s
              : st;
      lean_ = lean0 + (lean - lean0) * sl;
      crouch_ = crouch0 + (crouch - crouch0) * st;
      // The elbow posture follows the hand: toward elbow_mid_B with the first sub-movement,
      // then to elbow_end_B.
      elbow_B_ = elbow0_B + (elbow_mid_B - elbow0_B) * s1 + (elbow_end_B - elbow_mid_B) * s2;
      if (rewrite != nullptr) {
        BodyCommand& c = rewrite->cmd;
        c.right_hand.R_WHand = X.linear();
        c.right_hand.p_WHand = X.translation();
        c.right_hand.elbow_hint_W = X_WB.linear() * elbow_B_;
        c.lean = lean_;
        c.crouch = crouch_;
        rewrite->hand_flight = flight;
        continue;
      }
      // The feet step only while the base moves (not while the hand is drawn out first); the
      // step amplitude rises over the first two fifths of the base's movement, so the foot
      // that swings forward in a step back does so once the body is on its way back.
      const bool feet = stepping && tau > trunk_start;
      const double step =
          feet ? 0.25 * MinimumJerk((tau - trunk_start) / (0.4 * (1.0 - trunk_start))).s : 0.0;
      if (feet) {
        base_ = base0 + base_shift * st;
        phase_ += 2.0 * kPi * 0.8 * kDt;
      }
      Emit(X, step, flight, feet ? 0.2 : 0.0);
    }
    // The hand now rests at `target`; keep it relative to the (still) base.
    hand_rel_ = BaseFrame(base_, yaw_).inverse() * target;
  }

  // The guarded hand movement via `pre` to the site's grasp or place pose, beginning `overlap`
  // frames before the arrival: the site's elbow posture first, then the others, then higher
  // pre-grasp points; then with the arrival's last steps shortened, then with the lean lagging
  // the crouch; then with half and no overlap (a reach that would sweep through the furniture
  // the person is still walking round waits until they are there); last, rising first in
  // front of the right shoulder. Returns the overlap used.
  int HandToSite(const Site& site, const Eigen::Isometry3d& pre, double duration, int overlap) {
    constexpr int kPostures = 3 * kNumElbowVariants;
    // The variants after the postures (each with the site's own elbow posture).
    // The last two: the hand first rises in front of the right shoulder to the height of the
    // highest pre-grasp point, then goes in and down (over a table edge at the height of the
    // hanging hand, which the straight way to the pre-grasp point meets), with the whole and with
    // no overlap.
    constexpr int kShortSteps = kPostures, kDuck = kPostures + 1, kHalfOverlap = kPostures + 2,
                  kNoOverlap = kPostures + 3, kRiseFirst = kPostures + 4,
                  kRiseFirstNoOverlap = kPostures + 5;
    int used = overlap;
    Guarded(
        kRiseFirstNoOverlap + 1,
        [&](int v) {
          const int posture = v < kPostures ? v : 0;
          used = v == kHalfOverlap                             ? overlap / 2
                 : v == kNoOverlap || v == kRiseFirstNoOverlap ? 0
                                                               : overlap;
          const Eigen::Vector3d& elbow =
              kElbowVariants_B[(site.elbow + posture) % kNumElbowVariants];
          Eigen::Isometry3d p = pre;
          p.translation().z() += kPreLiftVariants[posture / kNumElbowVariants];
          if (v >= kRiseFirst) {
            const Eigen::Vector2d facing = -site.outward;
            p.translation().head<2>() = site.base + kRiseFront * facing -
                                        kShoulderOffset * p_.height_scale * LeftOf(facing);
            p.translation().z() = pre.translation().z() + kPreLiftVariants[2];
          }
          const size_t onset = frames.size() - std::min<size_t>(used, frames.size());
          MoveHand(p, site.X_WHand, duration, site.lean, site.crouch, true, Eigen::Vector2d::Zero(),
                   0.0, elbow, elbow, used, v == kDuck ? kDuckLeanLag : 0.0);
          // kShortSteps: the last steps of the arrival get short while the trunk bends (the
          // crouch moves the thighs forward, into a table edge next to the stand point).
          if (v == kShortSteps) ShortenSteps(onset, static_cast<size_t>(used), kShortArrivalStep);
        },
        overlap);
    return used;
  }

  // Scales the gait amplitude of frames [first, first + count) down to `scale`, smoothly over
  // the first half of them.
  // The frames after them, whose amplitude eased out from the unscaled one (GaitAmp), keep
  // no more than the last scaled one.
  void ShortenSteps(size_t first, size_t count, double scale) {
    for (size_t k = 0; k < count && first + k < frames.size(); ++k) {
      const double w = MinimumJerk(2.0 * static_cast<double>(k + 1) / count).s;
      frames[first + k].cmd.gait_amplitude *= 1.0 - (1.0 - scale) * w;
    }
    for (size_t k = first + count; k > 0 && k < frames.size(); ++k) {
      double& amp = frames[k].cmd.gait_amplitude;
      if (amp <= frames[k - 1].cmd.gait_amplitude) break;
      amp = frames[k - 1].cmd.gait_amplitude;
    }
  }

  // After a grasp or a release: the hand drawn out to `out` (clear of the furniture) and on to
  // `to` while the person steps by `step`, with the grasp's elbow posture or another one,
  // higher if need be, then drawn out further and higher (a hand that put something down far
  // across a table is still over it after the usual draw-back, and would come down through
  // its edge). The trunk and feet move from kRetractTrunkStart of it on.
  void Retract(const Eigen::Isometry3d& out, const Eigen::Isometry3d& to,
               const Eigen::Vector2d& step) {
    Eigen::Vector2d draw = out.translation().head<2>() - HandWorld().translation().head<2>();
    if (draw.norm() > 1e-6) draw.normalize();
    Guarded(3 * kNumElbowVariants, [&](int v) {
      const int lift = v / kNumElbowVariants;
      Eigen::Isometry3d higher = out;
      higher.translation().z() += lift == 0 ? 0.0 : (lift == 1 ? 0.03 : kFarDrawUp);
      if (lift == 2) higher.translation().head<2>() += kFarDrawBack * draw;
      MoveHand(higher, to, RetractSec(), 0.0, 0.0, false, step, kRetractTrunkStart,
               v % kNumElbowVariants == 0 ? elbow_B_ : kElbowVariants_B[v % kNumElbowVariants]);
    });
  }
  double RetractSec() const { return m_.retract_sec * kRetractFactor; }
  double GraspTilt() const { return m_.side_grasp_tilt_deg * kDegToRad; }

  // Frames of the second half of a retract (the turn or idle that follows overlaps it).
  int RetractTail() const { return static_cast<int>(std::lround(RetractSec() * 0.5 * kFps)); }

  // Frames of the arrival (the walk since `walk_start` and the final turn) that the next hand
  // movement overlaps.
  int ArrivalOverlap(int walk_start) const {
    return std::min(ReachOverlapFrames(), frame() - walk_start);
  }
  // A reach's or place's base duration, sampled and clamped to [kMinReachSec, 1.3] s.
  double SampleReachSec() {
    return std::clamp(Normal(m_.reach_duration_sec, m_.reach_duration_sd_sec), kMinReachSec, 1.3);
  }
  int ReachOverlapFrames() const {
    return static_cast<int>(std::lround(m_.reach_overlap_sec * kFps));
  }
  // Frames at the end of a walk that the reach or place after it rewrites whatever its sampled
  // duration (a movement of n frames rewrites at most n - 1 frames before it).
  int ArrivalRewriteFrames() const {
    return std::min(ReachOverlapFrames(), static_cast<int>(std::lround(kMinReachSec * kFps)) - 1);
  }

  // The side of furniture `body` to stand at for placement `placement` (outward unit normal)
  // and the distance from the placement point to that edge.
  // With `toward` (tables only), sides facing that point score up to kTowardSideWeight (metres
  // of edge distance) more: people reach across from the side they arrive at.
  std::pair<Eigen::Vector2d, double> ChooseSide(
      int placement, std::optional<Eigen::Vector2d> toward = std::nullopt) const {
    const ScenePlacement& pl = scene_.placements()[placement];
    const SceneBody& f = scene_.body(pl.body);
    // The support shape under the placement.
    Eigen::Vector3d half(0.3, 0.3, 0.01);
    Eigen::Vector3d p_S = pl.p_BP;
    double best = 1e9;
    for (const SceneShape& s : f.shapes) {
      if (!s.support) continue;
      const Eigen::Vector3d q = s.X_BS.inverse() * pl.p_BP;
      const double dz = std::abs(q.z() - 0.5 * s.size.z());
      if (dz < best) {
        best = dz;
        half = 0.5 * s.size;
        p_S = q;
      }
    }
    const Eigen::Matrix3d R_WB = f.X_WB.linear();
    const Eigen::Vector2d to_room = room_centre_ - f.X_WB.translation().head<2>();
    struct Side {
      Eigen::Vector2d n;
      double edge, score;
    };
    std::vector<Side> sides;
    const bool table = f.type == "table";
    for (int axis = 0; axis < 2; ++axis) {
      for (int sign : {-1, 1}) {
        Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
        n_B[axis] = sign;
        Eigen::Vector2d n = (R_WB * n_B).head<2>();
        if (n.norm() < 1e-6) continue;
        n.normalize();
        const double edge = half[axis] - sign * p_S[axis];
        double score;
        if (table) {
          // The edge nearest the placement; ties (the centre) go to the room side. Sides where
          // another body (a chair) leaves no room to stand and step back are avoided.
          score = -edge + 0.05 * n.dot(to_room.normalized());
          if (toward) {
            const Eigen::Vector2d to_person = *toward - f.X_WB.translation().head<2>();
            if (to_person.norm() > 1e-6) score += kTowardSideWeight * n.dot(to_person.normalized());
          }
          const Eigen::Vector2d stand =
              pl.p_WP.head<2>() + n * (std::max(0.0, edge) + m_.stand_off);
          for (double d = 0.0; d <= kStepBack + 1e-9; d += 0.1) {
            const int other = grid_.HardBodyAt(stand + n * d);
            if (other >= 0 && other != pl.body) score -= 10.0;
          }
        } else {
          // Shelves open along their local y toward the room.
          score = axis == 1 ? n.dot(to_room) : -1e9;
        }
        sides.push_back({n, edge, score});
      }
    }
    const Side& s = *std::max_element(
        sides.begin(), sides.end(), [](const Side& a, const Side& b) { return a.score < b.score; });
    return {s.n, std::max(0.0, s.edge)};
  }

  // Deepest penetration of the body into furniture in the posture of `c` (a depth >= `enough`
  // once it reaches that).
  double Penetration(const BodyCommand& c, double enough = std::numeric_limits<double>::infinity(),
                     std::span<const int> joints = {}) {
    HumanPose pose;
    composer_->Compose(c, values_, &pose);
    plan_world_.SetHumanPose(pose);
    return plan_world_.HumanFurniturePenetration(enough, joints);
  }

  // Finds the standing pose, grasp direction and trunk posture from which the hand reaches
  // `hand_of(approach)` without the arm or trunk entering the furniture: grasp directions turned
  // by 0, +-40 and +-80 degrees about the vertical, the stand point moved closer in steps, the
  // trunk leaning forward in steps of 5 degrees.
  // At a table the side facing the person comes first; when no stand point there keeps the
  // body within 5 mm of the furniture, the side nearest the placement is tried too (if it is
  // another side) and the better of the two kept: a reachable one first, then the shallower.
  template <typename HandFn>
  Site MakeSite(int placement, HandFn hand_of) {
    if (scene_.body(scene_.placements()[placement].body).type == "table") {
      const double drawn_lateral = DrawLateral();
      const auto toward_side = ChooseSide(placement, base_);
      const auto nearest_side = ChooseSide(placement);
      Site toward = MakeSiteAt(placement, hand_of, toward_side, drawn_lateral);
      if ((toward.reachable && toward.depth < 0.005) ||
          toward_side.first.isApprox(nearest_side.first)) {
        return toward;
      }
      Site nearest = MakeSiteAt(placement, hand_of, nearest_side, drawn_lateral);
      // The better of the two: reachable first, then the shallower.
      if (toward.reachable && (!nearest.reachable || toward.depth < nearest.depth)) return toward;
      return nearest;
    }
    return MakeSiteAt(placement, hand_of, ChooseSide(placement), DrawLateral());
  }

  // The preferred lateral offset of the stand point, as a share of the shoulder-aligned one.
  double DrawLateral() {
    return m_.stand_lateral_sd_m > 0.0
               ? std::clamp(Normal(0.17 * p_.height_scale, m_.stand_lateral_sd_m), -0.25, 0.45) /
                     (0.17 * p_.height_scale)
               : 1.0;
  }

  template <typename HandFn>
  Site MakeSiteAt(int placement, HandFn hand_of, const std::pair<Eigen::Vector2d, double>& side,
                  double drawn) {
    const auto [n, edge] = side;
    const Eigen::Vector3d p_WP = scene_.placements()[placement].p_WP;
    const Eigen::Vector2d facing = -n;
    Site best;
    double best_depth = std::numeric_limits<double>::infinity();
    // The preferred stand point: the right shoulder in line with the object, shifted by a
    // random lateral offset (`drawn`, stand_lateral_sd_m); then the fixed candidates.
    for (const double lateral_share : {drawn, 1.0, 0.5, 0.0, 1.5})
      for (const double grasp_yaw : {0.0, 0.7, -0.7, 1.4, -1.4}) {
        const double lateral = kShoulderOffset * lateral_share * p_.height_scale;
        const Eigen::Vector2d a = Eigen::Rotation2Dd(grasp_yaw) * facing;
        Site site;
        site.outward = n;
        site.yaw = YawFacing(facing);
        // Low targets under a shelf board (MoGaze's lowest laiva level) need a squat: the last
        // candidates crouch deep instead of bending the trunk into the board above (the very
        // last one deeper still: a short person reaching deep into the second board).
        // A squat no deeper than the one before (the lowest boards) is not tried again.
        for (const double crouch_share : {1.0, 0.5, 0.0, -1.0, -2.0}) {
          site.X_WHand = hand_of(a);
          const double h = site.X_WHand.translation().z();
          const double crouch =
              crouch_share >= 0.0
                  ? crouch_share * std::clamp((0.85 - h) * 0.6, 0.0, 0.22)
                  : 0.9 * std::clamp(kSquatTop - kSquatStep * (crouch_share + 1.0) - h, 0.0, 0.5);
          if (crouch_share < -1.0 && crouch <= site.crouch) continue;
          site.crouch = crouch;
          for (int closer = crouch_share < 0.0 ? -4 : -2, found = 0; closer < 6 && !found;
               ++closer) {
            const double dist = edge + m_.stand_off - 0.04 * closer;
            site.base = p_WP.head<2>() + n * dist + LeftOf(facing) * lateral;
            for (double lean_deg = 0.0; lean_deg <= 70.0 && !found; lean_deg += 5.0) {
              BodyCommand c;
              c.p_W_base = site.base;
              c.yaw = site.yaw;
              c.lean = lean_deg * kDegToRad;
              c.crouch = site.crouch;
              c.right_hand.R_WHand = site.X_WHand.linear();
              c.right_hand.p_WHand = site.X_WHand.translation();
              c.right_hand.elbow_hint_W = BaseFrame(site.base, site.yaw).linear() * kElbowHint_B;
              Eigen::Vector3d p_WRHand;
              const ArmIkSolution ik = composer_->Reach(c, values_, &p_WRHand);
              const double err = (p_WRHand - site.X_WHand.translation()).norm();
              if (ik.reachable && err < 2e-3) {
                // A little slack so the arm is not fully stretched.
                site.lean = std::min(70.0, lean_deg + (lean_deg > 0.0 ? 5.0 : 0.0)) * kDegToRad;
                c.lean = site.lean;
                site.reachable = composer_->Reach(c, values_, &p_WRHand).reachable;
                if (!site.reachable) {
                  site.lean = lean_deg * kDegToRad;
                  c.lean = site.lean;
                  site.reachable = true;
                }
                found = 1;
                // The grasp posture and the hand drawn back along the approach (pre-grasp and lift
                // points) must stay clear of the furniture.
                // The elbow posture may change (kElbowVariants_B) when the preferred one
                // touches the furniture.
                const Eigen::Vector3d f3(facing.x(), facing.y(), 0.0);
                for (int elbow = 0; elbow < kNumElbowVariants; ++elbow) {
                  c.right_hand.elbow_hint_W =
                      BaseFrame(site.base, site.yaw).linear() * kElbowVariants_B[elbow];
                  // A depth of best_depth or more only says "not better".
                  double depth = Penetration(c, best_depth);
                  for (const Eigen::Vector3d& d :
                       {Eigen::Vector3d(-f3 * m_.pre_grasp_distance + Eigen::Vector3d(0, 0, 0.05)),
                        Eigen::Vector3d(-f3 * kDrawBack + Eigen::Vector3d(0, 0, 0.03))}) {
                    // No better than the best candidate already: the other postures cannot
                    // make it one (the depth is their maximum).
                    if (depth >= best_depth) break;
                    BodyCommand back = c;
                    back.right_hand.p_WHand += d;
                    depth = std::max(depth, Penetration(back, best_depth));
                  }
                  if (depth < best_depth) {
                    best_depth = depth;
                    best = site;
                    best.elbow = elbow;
                    best.depth = depth;
                  }
                  if (depth < 0.005) break;
                }
              }
            }
          }
          if (best_depth < 0.005) return best;
        }
      }
    if (std::isfinite(best_depth)) return best;
    best.outward = n;
    best.yaw = YawFacing(facing);
    best.base = p_WP.head<2>() + n * (edge + m_.stand_off) + LeftOf(facing) * kShoulderOffset;
    best.X_WHand = hand_of(facing);
    best.lean = 60.0 * kDegToRad;
    best.reachable = false;
    best.depth = std::numeric_limits<double>::infinity();
    return best;
  }

  // How far to step back from a stand point at furniture `body`: up to kStepBack, less where
  // the floor behind is within the hard margin of another body (a chair).
  double StepBack(const Eigen::Vector2d& stand, const Eigen::Vector2d& outward, int body) const {
    double ok = 0.0;
    for (double d = 0.05; d <= kStepBack + 1e-9; d += 0.05) {
      const int other = grid_.HardBodyAt(stand + outward * d);
      if (other >= 0 && other != body) break;
      ok = d;
    }
    return ok;
  }

  // The point in front of a stand point where the free floor begins (at most 0.35 m out).
  Eigen::Vector2d Approach(const FloorGrid& grid, const Eigen::Vector2d& stand,
                           const Eigen::Vector2d& outward) const {
    for (double d = 0.35; d > 0.05; d -= 0.05) {
      const Eigen::Vector2d p = stand + outward * d;
      const auto [ix, iy] = grid.Cell(p);
      if (grid.Free(ix, iy)) return p;
    }
    return stand + outward * 0.05;
  }

  // Path from the current base to `site` (via the approach points in front of the furniture)
  // over the free floor of `grid`.
  std::vector<Eigen::Vector2d> PathTo(const FloorGrid& grid, const Site& site) const {
    const Eigen::Vector2d goal = site.base;
    if ((goal - base_).norm() < 0.6) return {base_, goal};
    const Eigen::Vector2d goal_approach = Approach(grid, goal, site.outward);
    std::vector<Eigen::Vector2d> head{base_};
    const Eigen::Vector2d from = base_;
    const auto a = grid.NearestFree(from);
    const auto b = grid.NearestFree(goal_approach);
    std::vector<Eigen::Vector2d> middle;
    if (a && b) middle = grid.Plan(*a, *b);
    if (middle.empty()) {
      throw std::runtime_error(
          "scripted human: no collision-free path in scene '" + scene_.name() + "' from (" +
          std::to_string(from.x()) + ", " + std::to_string(from.y()) + ") to (" +
          std::to_string(goal_approach.x()) + ", " + std::to_string(goal_approach.y()) + ")");
    }
    std::vector<Eigen::Vector2d> pts = head;
    if ((middle.front() - pts.back()).norm() > 1e-6) pts.push_back(middle.front());
    for (size_t i = 1; i < middle.size(); ++i) pts.push_back(middle[i]);
    if ((*b - pts.back()).norm() > 1e-6) pts.push_back(*b);
    if ((goal_approach - pts.back()).norm() > 1e-6) pts.push_back(goal_approach);
    // Corner cutting on the free middle part only.
    std::vector<Eigen::Vector2d> smooth = CutCorners(pts, 2);
    for (size_t k = 1; k + 1 < smooth.size(); ++k) {
      if (grid.SoftCells(smooth[k], smooth[k + 1]) >= (1 << 20)) {
        smooth = pts;  // the cut corner would enter a footprint's hard margin
        break;
      }
    }
    // Straight to the stand point from the last point that sees it over free floor outside the
    // soft margins (but for the stand point's own cells): a person arriving along the furniture
    // does not walk past the stand point to come back to it.
    while (smooth.size() >= 2 &&
           grid.SoftCells(smooth[smooth.size() - 2], goal) <= kStandSoftSamples) {
      smooth.pop_back();
    }
    smooth.push_back(goal);
    return smooth;
  }

  void RunAction(const PickPlaceAction& action, const ActionChoices& choices) {
    ActionEvents ev;
    ev.choices = choices;
    ev.body = action.body;
    ev.from = action.from;
    ev.to = action.to;
    ev.goal = static_cast<int>(
        std::find(scene_.goal_bodies().begin(), scene_.goal_bodies().end(), action.body) -
        scene_.goal_bodies().begin());
    const ObjectGeometry geo = GeometryOf(scene_, action.body);
    const Eigen::Isometry3d X_WObj_pick = object_pose_[action.body];
    const Eigen::Vector3d floor_pick = FootprintCentre(scene_, action.from);
    const Eigen::Vector3d floor_place = FootprintCentre(scene_, action.to);
    const bool high_grip = std::max(floor_pick.z(), floor_place.z()) > kHighBoardZ;

    // Idle. A sampled idle (the decision time) begins during the second half of the hand's
    // return from the last placement, when the person steps back; the walk sets off (turning
    // away) once it is over, also while the hand is still coming back. A scripted idle begins
    // once the hand is back.
    ev.idle_start = frame();
    int walk_overlap = 0;
    if (choices.idle_sec) {
      if (*choices.idle_sec > 0.0) Stand(*choices.idle_sec);
    } else if (events.empty()) {
      Stand(0.4);
    } else {
      ev.idle_start = frame() - retract_tail_;
      const double idle =
          SampleLogNormal(rng_, m_.idle_median_sec, m_.idle_sigma_log, 0.2, m_.idle_max_sec);
      const int idle_frames = static_cast<int>(std::lround(idle * kFps));
      if (idle_frames > retract_tail_) {
        Stand((idle_frames - retract_tail_) * kDt);
      } else {
        walk_overlap = retract_tail_ - idle_frames;
      }
    }
    retract_tail_ = 0;

    // Walk to the object.
    const Site pick = MakeSite(action.from, [&](const Eigen::Vector2d& a) {
      return NaturalHand(geo, floor_pick, a, high_grip, GraspTilt());
    });
    if (choices.scripted && !pick.reachable) {
      throw std::invalid_argument(
          "EpisodeSpec::script[" + std::to_string(choices.index) + "]: object '" +
          scene_.body(action.body).name + "' on placement '" +
          scene_.placements()[action.from].name +
          "' is not at a pickable position (no stand point reaches it); hint: move it first");
    }
    const bool decides = !choices.scripted && m_.decide_max_sec > 0.0;
    const int walk_call = frame();
    ev.walk_pick_start =
        walk_call - Walk(PathTo(grid_, pick), m_.walk_speed * Uniform(0.92, 1.08), walk_from_,
                         scene_.placements()[action.from].body, walk_overlap, pick.yaw,
                         decides ? 0 : ArrivalRewriteFrames());
    base_ = pick.base;
    Turn(pick.yaw);
    ev.walk_pick_end = frame();
    // The reach begins while the person is still arriving, unless they stand and decide first.
    int reach_overlap = ArrivalOverlap(ev.walk_pick_start);
    // Deciding in front of the object, hand at the side (unscripted actions only).
    if (decides) {
      reach_overlap = 0;
      Stand(
          SampleLogNormal(rng_, m_.decide_median_sec, m_.decide_sigma_log, 0.0, m_.decide_max_sec));
    }
    for (size_t gi = 0; gi < scene_.goal_bodies().size(); ++gi) {
      const int b = scene_.goal_bodies()[gi];
      if (b == action.body) continue;
      const double dist = (object_pose_[b].translation() - X_WObj_pick.translation()).norm();
      if (dist < 1.5) ev.neighbours.emplace_back(static_cast<int>(gi), dist);
    }

    // Reach, grasp, lift.
    const Eigen::Vector3d a3 = (BaseFrame(base_, yaw_).linear() * Eigen::Vector3d(0, -1, 0));
    Eigen::Isometry3d pre = pick.X_WHand;
    pre.translation() -= a3 * m_.pre_grasp_distance;
    // The hand comes in slightly from above (clear of support edges), then descends.
    pre.translation().z() += geo.top_grasp ? 0.06 : 0.05;
    const double reach_sec = SampleReachSec();
    const int reach_start = frame();
    ev.reach_onset = reach_start - HandToSite(pick, pre, reach_sec, reach_overlap);
    ev.contact = frame();
    Stand(m_.grasp_hold_sec);
    ev.lift = frame();
    held_ = action.body;
    ev.X_HandObj = pick.X_WHand.inverse() * X_WObj_pick;
    ev.hand_pick = pick.X_WHand.translation();
    Eigen::Isometry3d lift = pick.X_WHand;
    // Lift a little and draw the object out of the shelf horizontally first.
    lift.translation() += Eigen::Vector3d(0, 0, 0.015) - a3 * kDrawBack;
    // Step back from the furniture while the hand comes to the carrying pose.
    const Eigen::Vector2d step_back =
        pick.outward * StepBack(base_, pick.outward, scene_.placements()[action.from].body);
    // The object is carried upright: at the carrying position the hand has the grasp's
    // orientation for an approach straight ahead (the grasp's turned about the vertical by at
    // most the site's approach angle, so the object only turns about the vertical).
    Eigen::Isometry3d carry_W = BaseFrame(base_ + step_back, yaw_) * composer_->carry_hand_B();
    carry_W.linear() = NaturalHand(geo, floor_pick, a3.head<2>(), high_grip, GraspTilt()).linear();
    hand_rel_ = BaseFrame(base_, yaw_).inverse() * pick.X_WHand;
    Retract(lift, carry_W, step_back);

    // Carry to the placement.
    const Eigen::Isometry3d R_rest_place = scene_.PoseAtPlacement(action.body, action.to);
    Site place = MakeSite(action.to, [&](const Eigen::Vector2d& a) {
      // The hand's natural pose at the placement; the object keeps its grip in the hand.
      Eigen::Isometry3d X_WHand = NaturalHand(geo, floor_place, a, high_grip, GraspTilt());
      // The object keeps its grip; move the hand so that the object's origin lands on the
      // resting pose's origin (same height and footprint).
      X_WHand.translation() += R_rest_place.translation() - (X_WHand * ev.X_HandObj).translation();
      return X_WHand;
    });
    ev.X_WObj_place = place.X_WHand * ev.X_HandObj;
    object_pose_[action.body] = ev.X_WObj_place;
    ev.hand_place = place.X_WHand.translation();
    // The person turns away while the hand comes out and they step back (the second part of
    // the retract, when the trunk and feet move). Open containers (the jug, the bowl) are
    // carried more slowly; cups and plates at walking speed.
    const std::string& type = scene_.body(action.body).type;
    const double carry_factor = type == "jug" || type == "bowl" ? m_.carry_speed_factor : 1.0;
    const int carry_call = frame();
    ev.walk_place_start = carry_call - Walk(PathTo(carry_grid_, place),
                                            m_.walk_speed * carry_factor * Uniform(0.92, 1.08),
                                            scene_.placements()[action.from].body,
                                            scene_.placements()[action.to].body, RetractTail(),
                                            place.yaw, ArrivalRewriteFrames());
    walk_from_ = scene_.placements()[action.to].body;
    base_ = place.base;
    Turn(place.yaw);
    ev.walk_place_end = frame();

    // Place and release.
    const Eigen::Vector3d b3 = (BaseFrame(base_, yaw_).linear() * Eigen::Vector3d(0, -1, 0));
    Eigen::Isometry3d pre_place = place.X_WHand;
    pre_place.translation() += Eigen::Vector3d(0, 0, 0.06) - b3 * m_.pre_grasp_distance;
    const int place_overlap = ArrivalOverlap(ev.walk_place_start);
    const double place_sec = SampleReachSec() * m_.place_duration_factor;
    const int place_start = frame();
    ev.place_onset = place_start - HandToSite(place, pre_place, place_sec, place_overlap);
    ev.release = frame() - 1;
    held_ = -1;
    Stand(m_.release_hold_sec);
    Eigen::Isometry3d back = place.X_WHand;
    back.translation() += Eigen::Vector3d(0, 0, 0.03) - b3 * kDrawBack;
    const Eigen::Vector2d step_back_place =
        place.outward * StepBack(base_, place.outward, scene_.placements()[action.to].body);
    const Eigen::Isometry3d neutral_W =
        BaseFrame(base_ + step_back_place, yaw_) * composer_->neutral_hand_B();
    hand_rel_ = BaseFrame(base_, yaw_).inverse() * place.X_WHand;
    Retract(back, neutral_W, step_back_place);
    ev.done = frame();
    retract_tail_ = RetractTail();

    // Gaze targets of this action.
    const SceneBody& pick_furniture = scene_.body(scene_.placements()[action.from].body);
    const SceneBody& place_furniture = scene_.body(scene_.placements()[action.to].body);
    ev.pick_destination = 0.5 * (pick_furniture.X_WB.translation() + floor_pick);
    ev.pick_destination.z() = floor_pick.z() + 0.05;
    ev.place_destination = 0.5 * (place_furniture.X_WB.translation() + floor_place);
    ev.place_destination.z() = floor_place.z() + 0.05;
    ev.place_spot = floor_place + Eigen::Vector3d(0, 0, 0.01);
    {
      // Along the furniture's front, 0.4 m to the side of the object (the side nearer the
      // furniture centre), at the object's height.
      const Eigen::Vector2d side = LeftOf(pick.outward);
      const Eigen::Vector2d rel =
          pick_furniture.X_WB.translation().head<2>() - floor_pick.head<2>();
      const double sign = rel.dot(side) >= 0.0 ? 1.0 : -1.0;
      ev.look_away = floor_pick + Eigen::Vector3d(0, 0, 0.05);
      ev.look_away.head<2>() += sign * 0.4 * side;
    }
    events.push_back(ev);
  }

  const SceneModel& scene_;
  const ParticipantParams& p_;
  const MotionParams& m_;
  PostureComposer* composer_;
  std::mt19937_64& rng_;
  FloorGrid grid_;        // walking with the hands at the sides
  FloorGrid carry_grid_;  // carrying: the hand and the object held in front
  World plan_world_;      // collision checks of candidate reach postures
  Eigen::Vector2d room_centre_;
  Eigen::VectorXd values_;
  // State.
  Eigen::Vector2d base_ = Eigen::Vector2d::Zero();
  double yaw_ = 0.0, phase_ = 0.0, lean_ = 0.0, crouch_ = 0.0;
  Eigen::Isometry3d hand_rel_ = Eigen::Isometry3d::Identity();
  int walk_from_ = -1;    // furniture the next walk starts at (the last placement's)
  int retract_tail_ = 0;  // frames of the last place's retract that the next idle overlaps
  double tuck_ = 0.0;     // arm tuck of the frames being emitted (BodyCommand::arm_tuck)
  int held_ = -1;
  Eigen::Vector3d elbow_B_ = kElbowHint_B;  // preferred elbow direction, base frame
  // CanPlace's answers by (footprint radius, height, top grasp, placement).
  std::map<std::tuple<double, double, bool, int>, bool> can_place_;
  std::vector<Eigen::Isometry3d> object_pose_;  // where each body stands now (script's view)
};

// ----------------------------------------------------------------------------------------------
// The gaze timeline.

struct GazeTarget {
  enum class Kind { kGoal, kPoint, kPath };
  Kind kind = Kind::kPoint;
  int goal = -1;                                     // kGoal: goal index
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // kPoint
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // re-fixation jitter, world, metres
};

struct Fixation {
  double t = 0.0;
  GazeTarget target;
  // True: the eyes must arrive (the ray within 0.1 m of the target) at t, so the saccade starts
  // early by its duration (scripted gaze leads).
  bool arrive = false;
};

class TimelineBuilder {
 public:
  TimelineBuilder(const SceneModel& scene, const GazeParams& g, std::mt19937_64* rng)
      : scene_(scene), g_(g), rng_(*rng) {}

  // `frames`: the body script (where the person stands and faces, for scripted glances).
  std::vector<Fixation> Build(const std::vector<ActionEvents>& events, int num_frames,
                              const std::vector<ScriptFrame>& frames) {
    out_.clear();
    for (size_t k = 0; k < events.size(); ++k) {
      const ActionEvents& e = events[k];
      const ActionChoices& c = e.choices;
      const double t_idle = e.idle_start * kDt;
      // Scripted leads and actions without a look at the object keep the eyes off the object
      // until t_obj: no switch to it near arrival, the walk destination beside it.
      const bool avoid = c.gaze_lead_sec.has_value() || !c.look_at_object;
      const double t_lead = c.gaze_lead_sec ? *c.gaze_lead_sec : Lead();
      const double t_prev_end = k > 0 ? events[k - 1].release * kDt + g_.release_hold_sec : 0.0;
      if (c.gaze_lead_sec && e.reach_onset * kDt - t_lead < t_prev_end) {
        throw std::invalid_argument(
            "EpisodeSpec::script[" + std::to_string(c.index) +
            "].gaze_lead_sec = " + std::to_string(t_lead) + " s does not fit: only " +
            std::to_string(e.reach_onset * kDt - t_prev_end) +
            " s between the previous action's release and the reach onset; hint: a shorter "
            "lead or a longer idle_sec");
      }
      const double t_obj = !c.look_at_object ? e.contact * kDt
                           : c.gaze_lead_sec ? e.reach_onset * kDt - t_lead
                                             : std::max(t_idle, e.reach_onset * kDt - t_lead);
      // Idle and the walk to the object.
      const double t_walk = e.walk_pick_start * kDt;
      Idle(std::min(t_idle, t_obj), std::min(t_walk, t_obj), e.goal, !avoid);
      if (k > 0 && !avoid && Uniform() < g_.previous_spot_probability) {
        // One re-fixation of the previous placement while turning away from it.
        GazeTarget prev;
        prev.point = events[k - 1].place_spot + Jitter(0.02);
        const double t_prev = std::min(t_walk, t_obj);
        if (t_prev > t_prev_end) {
          Push(std::max(t_prev_end, t_prev - Fix()), prev);
        }
      }
      const double t_switch = avoid ? 1e18 : e.walk_pick_end * kDt - g_.destination_switch_sec;
      std::vector<int> near;
      for (const auto& [goal, dist] : e.neighbours) {
        if (dist <= g_.neighbour_radius_m) near.push_back(goal);
      }
      if (avoid) near.clear();
      Walk(std::min(t_walk, t_obj), t_obj, avoid ? e.look_away : e.pick_destination, e.goal,
           t_switch, near, e.walk_pick_end * kDt - kLastStepsSec);
      // The object, from t_obj until shortly after lift-off (no saccade away during the reach).
      // The gaze leaves the object shortly after grasp completion (contact) or after lift-off.
      const int exit_ref =
          !avoid && Uniform() < g_.exit_at_contact_probability ? e.contact : e.lift;
      const double t_exit = exit_ref * kDt + SampleLogNormal(rng_, g_.exit_delay_median_sec,
                                                             g_.exit_delay_sigma_log, 0.03, 0.4);
      GazeTarget obj;
      obj.kind = GazeTarget::Kind::kGoal;
      obj.goal = e.goal;
      if (c.look_at_object) {
        const size_t first = out_.size();
        Dwell(t_obj, t_exit, obj, 0.01);
        if (c.gaze_lead_sec && first < out_.size()) {
          out_[first].arrive = true;
          out_[first].target.offset.setZero();
        }
      }
      // Scripted distractors: evenly spread over the approach before t_obj, each up to 0.4 s.
      if (!c.distractors.empty()) {
        const double w0 = std::min(t_walk, t_obj), w1 = t_obj - 0.05;
        const double slot = (w1 - w0) / static_cast<double>(c.distractors.size());
        if (slot < 0.15) {
          throw std::invalid_argument("EpisodeSpec::script[" + std::to_string(c.index) +
                                      "].distractors: " + std::to_string(c.distractors.size()) +
                                      " glances do not fit in the " +
                                      std::to_string(std::max(0.0, w1 - w0)) +
                                      " s approach; hint: fewer distractors");
        }
        for (size_t d = 0; d < c.distractors.size(); ++d) {
          GazeTarget target;
          const int body = c.distractors[d];
          const auto it = std::find(scene_.goal_bodies().begin(), scene_.goal_bodies().end(), body);
          if (it != scene_.goal_bodies().end()) {
            target.kind = GazeTarget::Kind::kGoal;
            target.goal = static_cast<int>(it - scene_.goal_bodies().begin());
          } else {
            target.point = scene_.body(body).X_WB.translation();
          }
          // Within its slot, the glance goes where the target is most in front of the body
          // (the eyes and head cannot look behind).
          const double dur = std::min(0.5, 0.8 * slot);
          const Eigen::Vector3d p_target = scene_.body(body).X_WB.translation();
          double best_t = w0 + static_cast<double>(d) * slot, best_angle = 1e9;
          for (double t = w0 + static_cast<double>(d) * slot;
               t <= w0 + static_cast<double>(d + 1) * slot - dur + 1e-9; t += 0.05) {
            double worst = 0.0;
            for (double u = t; u <= t + dur; u += 0.1) {
              const int f =
                  std::clamp(static_cast<int>(u * kFps), 0, static_cast<int>(frames.size()) - 1);
              const Eigen::Vector2d to = p_target.head<2>() - frames[f].cmd.p_W_base;
              const Eigen::Vector2d fwd = Forward(frames[f].cmd.yaw);
              worst = std::max(
                  worst, std::abs(std::atan2(fwd.x() * to.y() - fwd.y() * to.x(), fwd.dot(to))));
            }
            if (worst < best_angle - 1e-9) {
              best_angle = worst;
              best_t = t;
            }
          }
          forced_.push_back({best_t, dur, target, true});
        }
      }
      // To the placement: destination/path while walking, the spot from t_spot to release.
      double t_spot = e.place_onset * kDt - Lead();
      t_spot = std::min(t_spot, e.release * kDt - g_.place_lead_min_sec);
      t_spot = std::max(t_spot, t_exit);
      Walk(t_exit, t_spot, e.place_destination, e.goal, 1e18, {},
           e.walk_place_end * kDt - kLastStepsSec);
      GazeTarget spot;
      spot.point = e.place_spot;
      const double t_end = e.release * kDt + g_.release_hold_sec;
      Dwell(t_spot, t_end, spot, 0.015);
      // Look-ahead to the next object during this action's idle or walks (Mennie et al. 2007).
      if (k + 1 < events.size() && Uniform() < g_.look_ahead_probability) {
        const ActionChoices& next = events[k + 1].choices;
        GazeTarget target;
        target.kind = GazeTarget::Kind::kGoal;
        target.goal = events[k + 1].goal;
        const double t = events[k + 1].reach_onset * kDt - 2.0 - 2.0 * Uniform();
        const double dur = 0.2 + 0.2 * Uniform();
        if (!next.gaze_lead_sec && next.look_at_object)
          look_aheads_.push_back({t, dur, target, false});
      }
      busy_.push_back({t_obj, e.contact * kDt + 0.1});
      busy_.push_back({t_spot, t_end});
    }
    if (!events.empty()) {
      Idle(events.back().release * kDt + g_.release_hold_sec, num_frames * kDt + 1.0, -1, false);
    }
    for (const Glance& la : look_aheads_) InsertGlance(la, true);
    for (const Glance& la : forced_) InsertGlance(la, false);
    return out_;
  }

 private:
  struct Glance {
    double t, duration;
    GazeTarget target;
    bool arrive;  // scripted: the eyes land on the target at t (Fixation::arrive)
  };

  double Uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  double Fix() {
    return SampleLogNormal(rng_, g_.fixation_median_sec, g_.fixation_sigma_log, g_.fixation_min_sec,
                           g_.fixation_max_sec);
  }
  double Lead() {
    const double u = Uniform();
    if (u < g_.short_lead_probability) {
      return g_.short_lead_min_sec + (g_.short_lead_max_sec - g_.short_lead_min_sec) * Uniform();
    }
    if (u < g_.short_lead_probability + g_.late_lead_probability) {
      return g_.late_lead_min_sec + (g_.late_lead_max_sec - g_.late_lead_min_sec) * Uniform();
    }
    return SampleLogNormal(rng_, g_.lead_median_sec, g_.lead_sigma_log, g_.lead_min_sec,
                           g_.lead_max_sec);
  }
  Eigen::Vector3d Jitter(double sd) {
    std::normal_distribution<double> n(0.0, sd);
    return Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
  }
  void Push(double t, const GazeTarget& target) {
    if (!out_.empty() && t < out_.back().t) t = out_.back().t;
    out_.push_back({t, target, false});
  }
  GazeTarget Distractor(int current_goal) {
    GazeTarget t;
    const int n = scene_.num_goals();
    if (n > 1 && Uniform() < 0.75) {
      int g = std::uniform_int_distribution<int>(0, n - 2)(rng_);
      if (current_goal >= 0 && g >= current_goal) ++g;
      t.kind = GazeTarget::Kind::kGoal;
      t.goal = g;
      t.offset = Jitter(0.01);
    } else {
      const auto& locs = scene_.location_bodies();
      const int b = locs[std::uniform_int_distribution<size_t>(0, locs.size() - 1)(rng_)];
      t.point = scene_.body(b).X_WB.translation() + Jitter(0.15);
    }
    return t;
  }
  // Re-fixations on one target.
  void Dwell(double t0, double t1, GazeTarget target, double jitter_m) {
    for (double t = t0; t < t1; t += std::max(Fix(), 0.25)) {
      target.offset = Jitter(jitter_m);
      Push(t, target);
    }
  }
  // Idle: the scene, distractor objects, the previous spot; with `locate`, the next object too
  // (locating fixations).
  void Idle(double t0, double t1, int next_goal, bool locate) {
    for (double t = t0; t < t1;) {
      const double d = Fix() * 1.5;
      if (locate && next_goal >= 0 && g_.idle_next_object_share > 0.0 &&
          Uniform() < g_.idle_next_object_share) {
        // A locating fixation of the object the person will take next.
        GazeTarget next;
        next.kind = GazeTarget::Kind::kGoal;
        next.goal = next_goal;
        next.offset = Jitter(0.01);
        Push(t, next);
      } else {
        Push(t, Distractor(next_goal));
      }
      t += d;
    }
  }
  // Walking: the destination, the path ahead (travel fixations) and distractor glances; after
  // t_switch the object itself.
  // `near`: neighbours of the object, fixated instead of the destination (neighbour_share) and
  // instead of the object after t_switch (1 - switch_object_share).
  // No path fixation lasts beyond `t_path_end` (into the last steps, when the floor ahead is
  // under the furniture).
  void Walk(double t0, double t1, const Eigen::Vector3d& destination, int goal, double t_switch,
            const std::vector<int>& near, double t_path_end) {
    for (double t = t0; t < t1;) {
      const double d = Fix() * 1.6;
      GazeTarget target;
      const double u = Uniform();
      auto neighbour = [&] {
        target.kind = GazeTarget::Kind::kGoal;
        target.goal = near[std::uniform_int_distribution<size_t>(0, near.size() - 1)(rng_)];
        target.offset = Jitter(0.02);
      };
      // A path fixation that would last into the last steps goes to the destination, the object
      // or a neighbour instead (not to a distractor).
      const bool path = u < g_.path_fixation_share;
      if (path && t + d <= t_path_end) {
        target.kind = GazeTarget::Kind::kPath;
      } else if (!path && u < g_.path_fixation_share + g_.distractor_rate_hz * d) {
        target = Distractor(goal);
      } else if (t >= t_switch && goal >= 0) {
        if (near.empty() || Uniform() < g_.switch_object_share) {
          target.kind = GazeTarget::Kind::kGoal;
          target.goal = goal;
          target.offset = Jitter(0.02);
        } else {
          neighbour();
        }
      } else if (!near.empty() && Uniform() < g_.neighbour_share) {
        neighbour();
      } else {
        target.point = destination + Jitter(0.05);
      }
      Push(t, target);
      t += d;
    }
  }
  // Inserts a glance; `respect_busy`: not while the hand is in flight (look-aheads).
  void InsertGlance(const Glance& la, bool respect_busy) {
    const double t0 = la.t, t1 = la.t + la.duration;
    for (const auto& [b0, b1] : busy_) {
      if (respect_busy && t1 > b0 && t0 < b1) return;
    }
    if (t0 <= 0.0) return;
    // The fixation active at t1 resumes after the glance.
    auto active = [&](double t) {
      size_t i = 0;
      while (i + 1 < out_.size() && out_[i + 1].t <= t) ++i;
      return i;
    };
    if (out_.empty()) return;
    const Fixation resume{t1, out_[active(t1)].target, false};
    out_.erase(std::remove_if(out_.begin(), out_.end(),
                              [&](const Fixation& f) { return f.t >= t0 && f.t <= t1; }),
               out_.end());
    const GazeTarget& g = la.target;
    const size_t at = std::upper_bound(out_.begin(), out_.end(), t0,
                                       [](double t, const Fixation& f) { return t < f.t; }) -
                      out_.begin();
    out_.insert(out_.begin() + at, {Fixation{t0, g, la.arrive}, resume});
  }

  const SceneModel& scene_;
  const GazeParams& g_;
  std::mt19937_64& rng_;
  std::vector<Fixation> out_;
  std::vector<Glance> look_aheads_;
  std::vector<Glance> forced_;  // scripted distractor glances
  std::vector<std::pair<double, double>> busy_;
};

// The head pitch limit where the head meets furniture: checked when standing or reaching with
// the head pitched down by more than kHeadCheckPitch; the pitch shrinks by kHeadPitchBack up to
// kHeadPitchSteps times while the head or neck is deeper than kHeadClearance (metres). A head
// turned by more than kHeadCheckTurn (yaw or pitch) that those steps did not leave clear, or
// that was not pitched down that far, is checked as well: yaw and pitch shrink together in the
// same steps, back toward the trunk's facing (the head pose the planner checked).
constexpr double kHeadCheckPitch = 10.0 * kDegToRad;
constexpr double kHeadCheckTurn = 10.0 * kDegToRad;
constexpr double kHeadPitchBack = 0.7;
constexpr int kHeadPitchSteps = 4;
constexpr double kHeadClearance = 0.005;
// The head's pitch (relative to the level base frame, as the gaze's; down positive) goes from
// 40 degrees up to this far down, radians.
constexpr double kHeadPitchMax = 60.0 * kDegToRad;
// The head pitches down out of a board above only with the trunk leaning more than this, radians.
constexpr double kHeadDownLean = 20.0 * kDegToRad;

// Fastest turn of the right elbow about the shoulder-wrist line between two recorded frames,
// radians per second: where the elbow hint passes close to that line (the wrist folding up
// beside the head after a high board, a straight arm hanging along the hint) its projection
// swings round the line within a frame or two, and the elbow follows at this rate instead.
// Held back, the arm is not where the planner checked it: where that puts the right upper arm
// or forearm deeper than kArmClearance into furniture, the elbow takes the hint's direction
// after all (unless that is deeper still).
constexpr double kMaxElbowSwivelRate = 360.0 * kDegToRad;
constexpr double kArmClearance = 0.01;

// Deepest penetration of the right upper arm and forearm (the links the elbow's swivel moves;
// the hand follows its target) into furniture in the world's current human pose.
double ArmPenetration(const World& world) {
  static constexpr int kUpperArmAndForearm[] = {static_cast<int>(HumanJoint::kRShoulder),
                                                static_cast<int>(HumanJoint::kRElbow)};
  return world.HumanFurniturePenetration(std::numeric_limits<double>::infinity(),
                                         kUpperArmAndForearm);
}

// Deepest penetration of the head or neck into furniture in the world's current human pose.
double HeadPenetration(const World& world) {
  static constexpr int kHeadAndNeck[] = {static_cast<int>(HumanJoint::kHead),
                                         static_cast<int>(HumanJoint::kNeck)};
  return world.HumanFurniturePenetration(std::numeric_limits<double>::infinity(), kHeadAndNeck);
}

Eigen::Matrix<double, 1, 7> PoseRow(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  Eigen::Matrix<double, 1, 7> r;
  r << X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w();
  return r;
}

Eigen::Vector3d Slerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const double c = std::clamp(a.dot(b), -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle < 1e-9) return b;
  const double sn = std::sin(angle);
  if (sn < 1e-9) return (a * (1.0 - s) + b * s).normalized();
  return (a * std::sin((1.0 - s) * angle) + b * std::sin(s * angle)) / sn;
}

BodyKind RecordedKind(const SceneModel& scene, int b) {
  const SceneBody& body = scene.body(b);
  switch (body.kind) {
    case SceneBodyKind::kGoal:
      return BodyKind::kGoal;
    case SceneBodyKind::kObstacle:
      return BodyKind::kObstacle;
    case SceneBodyKind::kFurniture:
      break;
  }
  const auto& locs = scene.location_bodies();
  return std::find(locs.begin(), locs.end(), b) != locs.end() ? BodyKind::kLocation
                                                              : BodyKind::kObstacle;
}

}  // namespace

// ------------------------------------------------------------------------------------------------

void MotionParams::Validate() const {
  const char* t = "MotionParams";
  CheckRange(t, "walk_speed", walk_speed, 0.2, 3.0);
  CheckRange(t, "walk_ramp_sec", walk_ramp_sec, 0.1, 5.0);
  CheckRange(t, "carry_speed_factor", carry_speed_factor, 0.2, 1.5);
  CheckRange(t, "turn_rate_deg_per_sec", turn_rate_deg_per_sec, 10.0, 1000.0);
  CheckRange(t, "reach_duration_sec", reach_duration_sec, 0.2, 5.0);
  CheckRange(t, "reach_duration_sd_sec", reach_duration_sd_sec, 0.0, 2.0);
  CheckRange(t, "place_duration_factor", place_duration_factor, 0.5, 3.0);
  CheckRange(t, "pre_grasp_distance", pre_grasp_distance, 0.0, 0.5);
  CheckRange(t, "hand_turn_share", hand_turn_share, 0.3, 1.0);
  CheckRange(t, "side_grasp_tilt_deg", side_grasp_tilt_deg, -45.0, 45.0);
  CheckRange(t, "grasp_hold_sec", grasp_hold_sec, 0.0, 5.0);
  CheckRange(t, "release_hold_sec", release_hold_sec, 0.0, 5.0);
  CheckRange(t, "retract_sec", retract_sec, 0.1, 5.0);
  CheckRange(t, "idle_median_sec", idle_median_sec, 0.0, 60.0);
  CheckRange(t, "idle_sigma_log", idle_sigma_log, 0.0, 3.0);
  CheckRange(t, "idle_max_sec", idle_max_sec, 0.2, 600.0);
  CheckRange(t, "decide_median_sec", decide_median_sec, 0.0, 60.0);
  CheckRange(t, "decide_sigma_log", decide_sigma_log, 0.0, 3.0);
  CheckRange(t, "decide_max_sec", decide_max_sec, 0.0, 600.0);
  CheckRange(t, "stand_lateral_sd_m", stand_lateral_sd_m, 0.0, 1.0);
  CheckRange(t, "stride_length", stride_length, 0.3, 3.0);
  CheckRange(t, "stand_off", stand_off, 0.05, 1.0);
  CheckRange(t, "reach_overlap_sec", reach_overlap_sec, 0.0, 2.0);
  posture.Validate();
}

ParticipantParams ParticipantParams::Default(int participant) {
  Require(participant >= 1, "ParticipantParams::Default: participant = " +
                                std::to_string(participant) + ". Violated constraint: >= 1");
  ParticipantParams p;
  p.participant = participant;
  // Seven MoGaze-like people: size, pace, eye-hand span, head propensity, blink rate.
  struct Row {
    double height, arm, speed, lead, dead_zone, head_gain, blink, reach, idle, bias;
  };
  static const Row kRows[] = {
      {1.00, 1.00, 1.35, 0.55, 21.7, 0.67, 15.0, 0.600, 1.00, 1.00},
      {1.05, 1.02, 1.55, 0.50, 19.5, 0.71, 12.0, 0.560, 0.70, 0.80},
      {0.94, 0.98, 1.35, 0.65, 23.9, 0.62, 20.0, 0.680, 1.10, 1.20},
      {1.03, 1.00, 1.50, 0.45, 20.6, 0.69, 17.0, 0.576, 0.80, 0.90},
      {0.97, 1.03, 1.45, 0.60, 22.8, 0.64, 10.0, 0.640, 0.90, 1.10},
      {1.08, 1.01, 1.60, 0.52, 19.0, 0.72, 14.0, 0.544, 0.60, 0.70},
      {0.95, 0.99, 1.40, 0.70, 25.0, 0.60, 22.0, 0.704, 1.10, 1.40},
  };
  Row r;
  if (participant <= 7) {
    r = kRows[participant - 1];
  } else {
    std::mt19937_64 rng(DeriveSeed(0x5eed, participant, 0, 99));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    r = {0.93 + 0.15 * u(rng), 0.97 + 0.06 * u(rng), 1.35 + 0.25 * u(rng), 0.45 + 0.25 * u(rng),
         19.0 + 6.0 * u(rng),  0.6 + 0.12 * u(rng),  10.0 + 12.0 * u(rng), 0.544 + 0.16 * u(rng),
         0.6 + 0.5 * u(rng),   0.7 + 0.7 * u(rng)};
  }
  p.height_scale = r.height;
  p.arm_scale = r.arm;
  p.has_gaze = participant != 3;
  p.motion.walk_speed = r.speed;
  p.motion.reach_duration_sec = r.reach;
  p.motion.idle_median_sec *= r.idle;
  p.gaze.lead_median_sec = r.lead;
  p.gaze.head_dead_zone_deg = r.dead_zone;
  p.gaze.head_gain = r.head_gain;
  p.gaze.blink_rate_per_min = r.blink;
  p.gaze.bias_deg = r.bias;
  return p;
}

BoneOffsets ParticipantParams::Offsets(const HumanModel& model) const {
  BoneOffsets o = model.default_offsets() * height_scale;
  for (HumanJoint j :
       {HumanJoint::kLElbow, HumanJoint::kLWrist, HumanJoint::kRElbow, HumanJoint::kRWrist}) {
    o.col(static_cast<int>(j)) *= arm_scale;
  }
  return o;
}

void ParticipantParams::Validate() const {
  Require(participant >= 1, "ParticipantParams::participant = " + std::to_string(participant) +
                                ". Violated constraint: participant >= 1");
  CheckRange("ParticipantParams", "height_scale", height_scale, 0.7, 1.3);
  CheckRange("ParticipantParams", "arm_scale", arm_scale, 0.8, 1.2);
  motion.Validate();
  gaze.Validate();
}

void EpisodeSpec::Validate() const {
  Require(participant >= 1, "EpisodeSpec::participant = " + std::to_string(participant) +
                                ". Violated constraint: participant >= 1");
  Require(session >= 1, "EpisodeSpec::session = " + std::to_string(session) +
                            ". Violated constraint: session >= 1");
  Require(!script.empty() || actions >= 1,
          "EpisodeSpec::actions = " + std::to_string(actions) +
              ". Violated constraint: actions >= 1 (or a non-empty script)");
}

std::uint64_t DeriveSeed(std::uint64_t seed, int participant, int session, int component) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(seed);
  h = mix(h ^ static_cast<std::uint64_t>(participant));
  h = mix(h ^ static_cast<std::uint64_t>(session));
  h = mix(h ^ static_cast<std::uint64_t>(component));
  return h;
}

namespace {

// The scene's start state with the spec's start placement overrides.
SceneState StartState(const SceneModel& scene, const EpisodeSpec& spec) {
  SceneState state = SceneState::Start(scene);
  for (size_t i = 0; i < spec.start_placements.size(); ++i) {
    const auto& [object, placement] = spec.start_placements[i];
    const std::string where = "EpisodeSpec::start_placements[" + std::to_string(i) + "]: ";
    const auto goal = scene.goal_set().Find(object);
    Require(goal.has_value(), where + "unknown object '" + object + "' in scene '" + scene.name() +
                                  "'; hint: a goal body name such as 'cup_red'");
    const auto p = scene.FindPlacement(placement);
    Require(p.has_value(),
            where + "unknown placement '" + placement + "' in scene '" + scene.name() + "'");
    const std::string& type = scene.body(scene.goal_bodies()[*goal]).type;
    Require(
        scene.placements()[*p].Accepts(type),
        where + "placement '" + placement + "' does not accept '" + object + "' (a " + type + ")");
    state.placement_of_goal[*goal] = *p;
  }
  for (int a = 0; a < scene.num_goals(); ++a) {
    for (int b = a + 1; b < scene.num_goals(); ++b) {
      Require(state.placement_of_goal[a] != state.placement_of_goal[b],
              "EpisodeSpec::start_placements: '" + scene.goal_set().names[a] + "' and '" +
                  scene.goal_set().names[b] + "' both start on placement '" +
                  scene.placements()[state.placement_of_goal[a]].name +
                  "'; hint: give one of them another start placement");
    }
  }
  return state;
}

// The actions of a script, checked against the scene state as it evolves.
void ResolveScript(const SceneModel& scene, const EpisodeSpec& spec, SceneState state,
                   std::vector<PickPlaceAction>* actions, std::vector<ActionChoices>* choices) {
  for (size_t i = 0; i < spec.script.size(); ++i) {
    const ScriptedAction& sa = spec.script[i];
    const std::string where = "EpisodeSpec::script[" + std::to_string(i) + "]: ";
    const auto goal = scene.goal_set().Find(sa.object);
    Require(goal.has_value(), where + "unknown object '" + sa.object + "' in scene '" +
                                  scene.name() + "'; hint: a goal body name such as 'cup_red'");
    const auto to = scene.FindPlacement(sa.placement);
    Require(to.has_value(),
            where + "unknown placement '" + sa.placement + "' in scene '" + scene.name() + "'");
    const int body = scene.goal_bodies()[*goal];
    const std::string& type = scene.body(body).type;
    Require(scene.placements()[*to].Accepts(type), where + "placement '" + sa.placement +
                                                       "' does not accept '" + sa.object + "' (a " +
                                                       type + ")");
    for (int g = 0; g < scene.num_goals(); ++g) {
      Require(state.placement_of_goal[g] != *to,
              where + "placement '" + sa.placement + "' is occupied by '" +
                  scene.goal_set().names[g] + "' when the action comes");
    }
    ActionChoices c;
    c.scripted = true;
    c.index = static_cast<int>(i);
    c.look_at_object = sa.look_at_object;
    if (sa.gaze_lead_sec) {
      Require(std::isfinite(*sa.gaze_lead_sec) && *sa.gaze_lead_sec >= 0.0,
              where + "gaze_lead_sec = " + std::to_string(*sa.gaze_lead_sec) +
                  ". Violated constraint: gaze_lead_sec >= 0");
      Require(sa.look_at_object,
              where + "gaze_lead_sec is set but look_at_object is false; hint: one or the other");
      c.gaze_lead_sec = sa.gaze_lead_sec;
    }
    if (sa.idle_sec) {
      Require(std::isfinite(*sa.idle_sec) && *sa.idle_sec >= 0.0,
              where + "idle_sec = " + std::to_string(*sa.idle_sec) +
                  ". Violated constraint: idle_sec >= 0");
      c.idle_sec = sa.idle_sec;
    }
    for (const std::string& d : sa.distractors) {
      const auto b = scene.FindBody(d);
      Require(b.has_value(),
              where + "unknown distractor body '" + d + "' in scene '" + scene.name() + "'");
      c.distractors.push_back(*b);
    }
    actions->push_back({body, state.placement_of_goal[*goal], *to, static_cast<int>(i)});
    choices->push_back(c);
    state.placement_of_goal[*goal] = *to;
  }
}

}  // namespace

Recording SimulateEpisode(const SceneModel& scene, const ParticipantParams& participant,
                          const EpisodeSpec& spec, EpisodeStats* stats_out,
                          const HumanModel& model) {
  participant.Validate();
  spec.Validate();
  EpisodeStats stats;
  const BoneOffsets offsets = participant.Offsets(model);
  PostureComposer composer(model, offsets, participant.motion.posture);

  // Start state, task program and actions.
  const SceneState start = StartState(scene, spec);
  std::vector<Eigen::Isometry3d> start_poses;
  for (int b = 0; b < scene.num_bodies(); ++b) start_poses.push_back(scene.body(b).X_WB);
  for (int g = 0; g < scene.num_goals(); ++g) {
    const int b = scene.goal_bodies()[g];
    start_poses[b] = scene.PoseAtPlacement(b, start.placement_of_goal[g]);
  }
  std::mt19937_64 motion_rng(DeriveSeed(spec.seed, spec.participant, spec.session, kMotionStream));
  Scripter script(scene, model, participant, &composer, &motion_rng);
  std::vector<PickPlaceAction> actions;
  std::vector<ActionChoices> choices;
  if (spec.script.empty()) {
    std::mt19937_64 task_rng(DeriveSeed(spec.seed, spec.participant, spec.session, kTaskStream));
    RandomSessionProgram(scene, spec.actions, task_rng, &actions, &start,
                         [&](int body, int placement) { return script.CanPlace(body, placement); });
  } else {
    ResolveScript(scene, spec, start, &actions, &choices);
  }

  // Pass 1: the body script.
  script.Run(actions, choices, start_poses, spec.cancel);
  const int n = static_cast<int>(script.frames.size());

  // Pass 2: the gaze timeline.
  std::mt19937_64 gaze_rng(DeriveSeed(spec.seed, spec.participant, spec.session, kGazeStream));
  TimelineBuilder timeline_builder(scene, participant.gaze, &gaze_rng);
  const std::vector<Fixation> fixations = timeline_builder.Build(script.events, n, script.frames);

  // Recording skeleton.
  Recording rec;
  rec.participant = spec.participant;
  rec.session = spec.session;
  rec.name = "p" + std::to_string(spec.participant) + "_" + std::to_string(spec.session);
  rec.offsets = offsets;
  rec.joints.resize(n, kNumJointColumns);
  AdviseHugePagesFor(&rec.joints);
  std::vector<int> body_of_scene(scene.num_bodies());
  for (int b = 0; b < scene.num_bodies(); ++b) {
    RecordedBody rb;
    rb.name = scene.body(b).name;
    rb.kind = RecordedKind(scene, b);
    rb.rgba = scene.body(b).shapes.front().rgba;
    rec.bodies.push_back(rb);
  }
  {
    RecordedBody goggles;
    goggles.name = "goggles";
    goggles.kind = BodyKind::kTracker;
    rec.bodies.push_back(goggles);
  }
  AssignBodyIds(&rec.bodies);
  std::vector<int> order(rec.bodies.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return "body " + std::to_string(rec.bodies[a].id) < "body " + std::to_string(rec.bodies[b].id);
  });
  {
    std::vector<RecordedBody> sorted;
    for (int i : order) sorted.push_back(rec.bodies[i]);
    for (size_t k = 0; k < order.size(); ++k) {
      if (order[k] < scene.num_bodies()) body_of_scene[order[k]] = static_cast<int>(k);
    }
    rec.bodies = std::move(sorted);
  }
  int goggles_body = 0;
  for (size_t k = 0; k < rec.bodies.size(); ++k) {
    rec.bodies[k].poses.resize(n, 7);
    AdviseHugePagesFor(&rec.bodies[k].poses);
    if (rec.bodies[k].kind == BodyKind::kTracker) goggles_body = static_cast<int>(k);
  }
  GazeSamples gaze_samples(n, 6);
  AdviseHugePagesFor(&gaze_samples);
  const Eigen::Quaterniond calibration = [&] {
    std::mt19937_64 rng(DeriveSeed(spec.seed, spec.participant, spec.session, kTrackerStream + 10));
    std::normal_distribution<double> nd(0.0, 3.0 * kDegToRad);
    return TrackerCalibration(Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
  }();
  const Eigen::Matrix3d R_GT = calibration.toRotationMatrix();
  TrackerErrorModel tracker(participant.gaze, n, kFps,
                            DeriveSeed(spec.seed, spec.participant, spec.session, kTrackerStream));
  std::mt19937_64 blink_rng(
      DeriveSeed(spec.seed, spec.participant, spec.session, kTrackerStream + 20));
  std::uniform_real_distribution<double> uni(0.0, 1.0);

  // Pass 3: frames in the world.
  World world(scene, model);
  for (int b : scene.goal_bodies()) {
    if (!start_poses[b].isApprox(scene.body(b).X_WB, 0.0)) world.SetBodyPose(b, start_poses[b]);
  }
  HumanPose pose;
  Eigen::VectorXd row(kNumJointColumns);
  std::vector<int> goal_of_body(scene.num_bodies(), -1);
  for (int g = 0; g < scene.num_goals(); ++g) goal_of_body[scene.goal_bodies()[g]] = g;
  std::vector<int> settling;  // bodies released and not yet at rest
  settling.reserve(scene.num_goals());
  std::vector<int> rest_count(scene.num_bodies(), 0);
  const GazeParams& gp = participant.gaze;
  size_t fix = 0;
  // Saccade state of the current fixation.
  double sacc_t0 = 0.0, sacc_dur = 0.0, sacc_gain = 1.0, corr_dur = 0.0;
  size_t prev_fix = 0;
  Eigen::Vector3d last_dir = Eigen::Vector3d(0, -1, 0);
  double head_yaw = 0.0, head_pitch = 0.0;
  const double head_alpha = 1.0 - std::exp(-kDt / gp.head_time_constant_sec);
  Eigen::Vector3d p_eye = Eigen::Vector3d(0, 0, 1.5);
  size_t next_event = 0;
  int lift_body = -1;
  Eigen::Isometry3d X_HandObj = Eigen::Isometry3d::Identity();
  const double eye_range = gp.eye_range_deg * kDegToRad;
  // The eyes rest this far below the head's forward axis (down positive, as the pitch angles).
  const double eye_rest = gp.eye_rest_pitch_deg * kDegToRad;

  auto target_point = [&](const GazeTarget& t, int f) -> Eigen::Vector3d {
    switch (t.kind) {
      case GazeTarget::Kind::kGoal:
        return world.GoalCentre(t.goal) + t.offset;
      case GazeTarget::Kind::kPath: {
        const int ahead = std::min(
            n - 1,
            f + static_cast<int>(gp.path_lookahead_m / participant.motion.walk_speed * kFps));
        const Eigen::Vector2d p = script.frames[ahead].cmd.p_W_base;
        const Eigen::Vector2d here = script.frames[f].cmd.p_W_base;
        const Eigen::Vector2d fwd = Forward(script.frames[f].cmd.yaw);
        const Eigen::Vector2d q = (p - here).norm() < 0.8 ? Eigen::Vector2d(here + 1.2 * fwd) : p;
        return Eigen::Vector3d(q.x(), q.y(), 0.0);
      }
      case GazeTarget::Kind::kPoint:
        break;
    }
    return t.point + t.offset;
  };

  // First eye position.
  composer.Compose(script.frames.front().cmd, row, &pose);
  p_eye = pose.X_WGoggles.translation();

  std::vector<Eigen::Isometry3d> last_goal_pose(scene.num_goals());
  std::optional<Eigen::Vector3d> previous_elbow_dir;  // of the last recorded frame
  for (int f = 0; f < n; ++f) {
    if (f % kCancelPollFrames == 0 && spec.cancel && spec.cancel()) throw EpisodeCancelled();
    const double t = f * kDt;
    ScriptFrame sf = script.frames[f];

    // Object events of this frame.
    while (next_event < script.events.size() && script.events[next_event].done <= f) ++next_event;
    const ActionEvents* ev =
        next_event < script.events.size() ? &script.events[next_event] : nullptr;

    // Gaze: advance the fixation, start a saccade on a switch.
    bool switched = false, early = false;
    while (fix + 1 < fixations.size() && fixations[fix + 1].t <= t) {
      ++fix;
      switched = true;
    }
    if (!switched && fix + 1 < fixations.size() && fixations[fix + 1].arrive) {
      // A fixation that must arrive at its time: start the saccade when the remaining time is
      // what the saccade needs to bring the ray within 0.1 m of the target.
      const Eigen::Vector3d target = target_point(fixations[fix + 1].target, f);
      const double dist = (target - p_eye).norm();
      const double amp = std::acos(std::clamp(last_dir.dot((target - p_eye) / dist), -1.0, 1.0));
      const double within = std::atan2(0.1, dist);
      const double dur = SaccadeDurationSec(gp, amp / kDegToRad);
      double tau = 0.0;
      if (amp > within) {
        // MinimumJerk(tau).s = 1 - within / amp, by bisection (s is monotonic).
        double lo = 0.0, hi = 1.0;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          (MinimumJerk(mid).s < 1.0 - within / amp ? lo : hi) = mid;
        }
        tau = 0.5 * (lo + hi);
      }
      if (t + tau * dur >= fixations[fix + 1].t - 0.5 * kDt) {
        ++fix;
        switched = early = true;
      }
    }
    if (switched) {
      prev_fix = fix > 0 ? fix - 1 : 0;
      const Eigen::Vector3d to_new = (target_point(fixations[fix].target, f) - p_eye).normalized();
      const double amp_deg = std::acos(std::clamp(last_dir.dot(to_new), -1.0, 1.0)) / kDegToRad;
      sacc_t0 = early ? t : fixations[fix].t;
      sacc_dur = SaccadeDurationSec(gp, amp_deg);
      // Arriving saccades land on the target (no hypometric primary, no blink).
      sacc_gain = amp_deg > 10.0 && !fixations[fix].arrive ? gp.hypometric_gain : 1.0;
      corr_dur = SaccadeDurationSec(gp, amp_deg * (1.0 - sacc_gain));
      if (!fixations[fix].arrive && amp_deg > 40.0 &&
          uni(blink_rng) < gp.blink_on_large_shift_probability) {
        tracker.AddBlink(f, SampleLogNormal(blink_rng, gp.blink_duration_median_sec,
                                            gp.blink_duration_sigma_log, 0.08, 0.5));
      }
    }
    auto gaze_dir = [&](const Eigen::Vector3d& eye) {
      const Eigen::Vector3d d_new = (target_point(fixations[fix].target, f) - eye).normalized();
      if (fix == 0 || !std::isfinite(sacc_dur)) return d_new;
      const double since = t - sacc_t0;
      double frac = 1.0;
      if (since < sacc_dur) {
        frac = sacc_gain * MinimumJerk(since / sacc_dur).s;
      } else if (since < sacc_dur + gp.corrective_delay_sec) {
        frac = sacc_gain;
      } else if (since < sacc_dur + gp.corrective_delay_sec + corr_dur) {
        frac =
            sacc_gain + (1.0 - sacc_gain) *
                            MinimumJerk((since - sacc_dur - gp.corrective_delay_sec) / corr_dur).s;
      }
      if (frac >= 1.0) return d_new;
      const Eigen::Vector3d d_old =
          (target_point(fixations[prev_fix].target, f) - eye).normalized();
      return Slerp(d_old, d_new, frac);
    };
    const Eigen::Vector3d d_est = gaze_dir(p_eye);

    // Head: toward the gaze beyond the dead zone, toward the hand goal in reaches; lagged;
    // the eye stays within its range.
    const Eigen::Matrix3d R_WB = BaseFrame(sf.cmd.p_W_base, sf.cmd.yaw).linear();
    auto angles = [&](const Eigen::Vector3d& v_W) {
      const Eigen::Vector3d v = R_WB.transpose() * v_W;
      return Eigen::Vector2d(std::atan2(v.x(), -v.y()), std::atan2(-v.z(), v.head<2>().norm()));
    };
    const Eigen::Vector2d g_ang = angles(d_est);
    Eigen::Vector2d goal(HeadGoalDeg(gp, g_ang.x() / kDegToRad) * kDegToRad,
                         HeadGoalDeg(gp, (g_ang.y() - eye_rest) / kDegToRad) * kDegToRad);
    if (sf.hand_flight) {
      const Eigen::Vector2d h_ang = angles((sf.cmd.right_hand.p_WHand - p_eye).normalized());
      goal = (1.0 - gp.head_hand_weight) * goal +
             gp.head_hand_weight * Eigen::Vector2d(h_ang.x(), h_ang.y() - eye_rest);
    }
    head_yaw += head_alpha * WrapAngle(goal.x() - head_yaw);
    head_pitch += head_alpha * (goal.y() - head_pitch);
    head_yaw = std::clamp(head_yaw, g_ang.x() - eye_range, g_ang.x() + eye_range);
    // The eyes turn up to eye_range above the head's forward axis and eye_range below their rest.
    head_pitch = std::clamp(head_pitch, g_ang.y() - eye_rest - eye_range, g_ang.y() + eye_range);
    head_yaw = std::clamp(head_yaw, -80.0 * kDegToRad, 80.0 * kDegToRad);
    head_pitch = std::clamp(head_pitch, -40.0 * kDegToRad, kHeadPitchMax);
    auto command_head = [&] {
      sf.cmd.head_yaw = head_yaw + 0.03 * sf.cmd.gait_amplitude * std::sin(sf.cmd.gait_phase);
      sf.cmd.head_pitch = head_pitch;
    };
    command_head();

    // Body.
    sf.cmd.right_hand.previous_elbow_dir_W = previous_elbow_dir;
    sf.cmd.right_hand.max_swivel_step = kMaxElbowSwivelRate * kDt;
    ArmIkSolution ik = composer.Compose(sf.cmd, row, &pose);
    world.SetHumanPose(pose);
    if (ik.swivel_limited) {
      const double held_depth = ArmPenetration(world);
      if (held_depth > kArmClearance) {
        // The arm as planned, unless it is deeper still.
        BodyCommand planned = sf.cmd;
        planned.right_hand.previous_elbow_dir_W.reset();
        const ArmIkSolution free_ik = composer.Compose(planned, row, &pose);
        world.SetHumanPose(pose);
        if (ArmPenetration(world) < held_depth) {
          sf.cmd = planned;
          ik = free_ik;
        } else {
          ik = composer.Compose(sf.cmd, row, &pose);
          world.SetHumanPose(pose);
        }
      }
    }
    // Looking down into a shelf moves the head forward: where that puts the head or neck into
    // a board, the head pitches less (the eyes look down the rest). Checked while standing and
    // while the hand moves to a grasp or place, also in the last steps of the arrival.
    // A head turned toward the gaze (sideways, or up and down by less than that) can meet a
    // board too: then it turns back toward the trunk's facing.
    const bool head_checked = sf.motion < 0.3 || sf.hand_flight;
    // The body again with the head's present yaw and pitch.
    auto recompose = [&] {
      command_head();
      ik = composer.Compose(sf.cmd, row, &pose);
      world.SetHumanPose(pose);
    };
    // The pitch (with `turn`, yaw and pitch) × kHeadPitchBack, up to kHeadPitchSteps times, while
    // the head or neck is deeper than kHeadClearance; returns their depth at the end.
    auto head_back = [&](bool turn) {
      for (int k = 0;; ++k) {
        const double depth = HeadPenetration(world);
        if (depth <= kHeadClearance || k == kHeadPitchSteps) return depth;
        if (turn) head_yaw *= kHeadPitchBack;
        head_pitch *= kHeadPitchBack;
        recompose();
      }
    };
    std::optional<double> head_depth;  // of the head pose as it is now, once measured
    if (head_checked && head_pitch > kHeadCheckPitch) head_depth = head_back(false);
    const auto clear = [&] { return head_depth && *head_depth <= kHeadClearance; };
    if (head_checked && !clear() &&
        std::max(std::abs(head_yaw), std::abs(head_pitch)) > kHeadCheckTurn) {
      head_depth = head_back(true);
    }
    // A head still in a board above a trunk that leans far forward under it (more than
    // kHeadDownLean) goes down from under the board when it pitches down: toward the farthest
    // down the eyes' range allows (the eyes looking up eye_range_deg to the gaze, at most
    // kHeadPitchMax), in kHeadPitchSteps steps, until clear; the shallowest of these if none is.
    if (head_checked && !clear() && sf.cmd.lean > kHeadDownLean) {
      double depth = head_depth ? *head_depth : HeadPenetration(world);
      const double from = head_pitch;
      const double down = std::min(kHeadPitchMax, g_ang.y() + eye_range);
      double best = from;
      for (int k = 1; k <= kHeadPitchSteps && depth > kHeadClearance && down > from; ++k) {
        head_pitch = from + (down - from) * k / kHeadPitchSteps;
        recompose();
        const double d = HeadPenetration(world);
        if (d < depth) {
          depth = d;
          best = head_pitch;
        }
      }
      if (head_pitch != best) {
        head_pitch = best;
        recompose();
      }
    }
    rec.joints.row(f) = row.transpose();
    previous_elbow_dir = ik.elbow_dir_W;
    const double hand_err = (pose.p_WRHand - sf.cmd.right_hand.p_WHand).norm();
    if (!ik.reachable) {
      ++stats.unreachable_frames;
      stats.unreachable_flight_frames += sf.hand_flight ? 1 : 0;
      stats.unreachable_max_miss = std::max(stats.unreachable_max_miss, hand_err);
      stats.unreachable_miss_sum += hand_err;
    }
    stats.max_hand_error = std::max(stats.max_hand_error, ik.reachable ? hand_err : 0.0);
    Eigen::Isometry3d X_WHand = pose[HumanJoint::kRWrist];
    X_WHand.translation() = pose.p_WRHand;

    // Objects: attach at lift-off, follow the hand, release onto the placement.
    if (ev && f == ev->lift) {
      lift_body = ev->body;
      X_HandObj = ev->X_HandObj;
      settling.erase(std::remove(settling.begin(), settling.end(), ev->body), settling.end());
    }
    if (lift_body >= 0) {
      if (ev && f == ev->release) {
        world.SetBodyPose(lift_body, ev->X_WObj_place);
        world.Release(lift_body);
        settling.push_back(lift_body);
        rest_count[lift_body] = 0;
        lift_body = -1;
      } else {
        world.SetBodyPose(lift_body, X_WHand * X_HandObj);
      }
    }
    if (!settling.empty()) {
      world.Advance(kDt);
      stats.settle_steps += 2;
      for (size_t k = 0; k < settling.size();) {
        const int b = settling[k];
        rest_count[b] = world.IsAtRest(b) ? rest_count[b] + 1 : 0;
        // Settled: at rest for 0.2 s, or asleep (WorldOptions::sleep_after_rest_sec).
        if (rest_count[b] >= 24 || world.IsAsleep(b)) {
          settling.erase(settling.begin() + static_cast<long>(k));
        } else {
          ++k;
        }
      }
    }
    for (int g = 0; g < scene.num_goals(); ++g) {
      // Most objects lie still: an unchanged pose repeats the last row (no quaternion).
      const int b = scene.goal_bodies()[g];
      const Eigen::Isometry3d X_WB = world.BodyPose(b);
      auto& poses = rec.bodies[body_of_scene[b]].poses;
      if (f > 0 && X_WB.matrix() == last_goal_pose[g].matrix()) {
        poses.row(f) = poses.row(f - 1);
      } else {
        poses.row(f) = PoseRow(X_WB);
        last_goal_pose[g] = X_WB;
      }
    }
    rec.bodies[goggles_body].poses.row(f) = PoseRow(pose.X_WGoggles);

    // Gaze sample from the actual goggles pose.
    p_eye = pose.X_WGoggles.translation();
    const Eigen::Matrix3d R_WG = pose.X_WGoggles.linear();
    Eigen::Vector3d d_W = gaze_dir(p_eye);
    {
      // The eye saturates at its range: beyond it the gaze waits for the head and body. The
      // range reaches eye_rest further down (the share of the offset that points down).
      const Eigen::Vector3d h_W = R_WG * Eigen::Vector3d(0, -1, 0);
      const double off = std::acos(std::clamp(h_W.dot(d_W), -1.0, 1.0));
      const Eigen::Vector3d side_W = d_W - h_W.dot(d_W) * h_W;
      const double side = side_W.norm();
      const double down_share = side > 1e-12 ? std::max(0.0, -R_WG.col(2).dot(side_W) / side) : 0.0;
      const double range = eye_range + eye_rest * down_share;
      if (off > range) d_W = Slerp(h_W, d_W, range / off).normalized();
    }
    const Eigen::Vector3d true_T = R_GT.transpose() * (R_WG.transpose() * d_W);
    Eigen::Vector3d meas_T;
    double confidence = 0.0;
    tracker.Apply(f, sf.motion, true_T, &meas_T, &confidence);
    gaze_samples.row(f) << t, static_cast<double>(f), kGazeVectorLength * meas_T.x(),
        kGazeVectorLength * meas_T.y(), kGazeVectorLength * meas_T.z(), confidence;
    predictor::GazeRay ray;
    ray.origin_W = p_eye;
    ray.direction_W = R_WG * (R_GT * meas_T);
    ray.valid = confidence >= 0.6;
    if (const auto hit = world.CastGazeRay(ray);
        hit && hit->body >= 0 && goal_of_body[hit->body] >= 0) {
      ++stats.gaze_on_goal_frames;
    }
    last_dir = d_W;
  }
  // Static bodies keep their scene pose.
  for (int b = 0; b < scene.num_bodies(); ++b) {
    if (goal_of_body[b] >= 0) continue;
    rec.bodies[body_of_scene[b]].poses.rowwise() = PoseRow(scene.body(b).X_WB);
  }

  // Segments: null, then the object from lift-off to release, contiguous.
  int next = 0;
  for (const ActionEvents& e : script.events) {
    if (e.lift > next) rec.segments.push_back({next, e.lift - 1, "null"});
    rec.segments.push_back({e.lift, e.release, scene.body(e.body).name});
    next = e.release + 1;
  }
  if (next <= n - 1) rec.segments.push_back({next, n - 1, "null"});

  if (participant.has_gaze) {
    RecordedGaze gz;
    gz.samples = std::move(gaze_samples);
    gz.calibration = calibration;
    rec.gaze = std::move(gz);
  }
  rec.attributes["generator"] = kGeneratorVersion;
  rec.attributes["seed"] = std::to_string(spec.seed);
  rec.attributes["scene"] = scene.name();
  rec.attributes["actions"] = std::to_string(script.events.size());
  rec.attributes["gaze_columns"] = "time_sec, frame, gx, gy, gz, confidence";

  stats.actions = static_cast<int>(script.events.size());
  for (const ActionEvents& e : script.events) {
    stats.action_frames.push_back({e.idle_start, e.walk_pick_start, e.walk_pick_end, e.reach_onset,
                                   e.contact, e.lift, e.walk_place_start, e.walk_place_end,
                                   e.place_onset, e.release, e.done});
  }
  stats.frames = n;
  stats.seconds = n * kDt;
  stats.low_confidence_frames = tracker.low_confidence_frames();
  if (stats_out) *stats_out = stats;
  return rec;
}

}  // namespace intentsim::sim
