#pragma once
// The floor the scripted human walks on (private to intentsim::sim): an occupancy grid around the
// furniture with margins by how high each shape reaches, A* over it, corner cutting, polylines by
// arc length, and the walking path to a stand point.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "intentsim/sim/scene_model.h"
#include "intentsim/sim/scripted_human.h"

namespace intentsim::sim::scripted {

/// Occupancy of the floor: cells whose centre is within a margin of a furniture or obstacle
/// shape's footprint (shapes between ankle and head height: 0.05-1.9 m). The hard margin, which
/// the base centre never enters, depends on how high the shape reaches: below the hanging hands
/// (a chair seat, its legs) only the legs pass it; up to the hands (a table top, a chair's
/// backrest) the hands hang beside it; above them (shelf sides) the swinging arm would hit it.
/// Within `soft_extra` more a cell is walkable at an extra cost. Goal bodies do not count.
class FloorGrid {
 public:
  /// Extra A* cost of a step into a cell of the soft margin (a step costs 1 or sqrt 2).
  static constexpr float kSoftCost = 0.5f;
  /// Shapes whose top stays below this height (metres) pass under the hanging hands.
  static constexpr double kLegTop = 0.5;
  /// Shapes whose top stays below this height reach the hands, not the swinging arms.
  static constexpr double kLowTop = 0.8;
  /// SoftCells of a line that enters a hard margin.
  static constexpr int kBlocked = 1 << 20;
  /// The hard margins (metres) of shapes up to kLegTop, up to kLowTop and above it.
  struct Margins {
    double legs, low, high;
  };
  /// Shapes reaching above `min_top` and starting below `max_bottom` count; the grid reaches
  /// `border` beyond their footprints. Metres.
  struct Extent {
    double min_top, max_bottom, border;
  };

  /// A grid of square cells `cell` metres wide over the scene's footprints and `extent.border`
  /// around them.
  FloorGrid(const SceneModel& scene, const Margins& margins, double soft_extra, double cell,
            const Extent& extent);

  /// Horizontal distance from p to the nearest footprint that reaches above kLegTop (up to the
  /// hands), ignoring bodies `skip_a` and `skip_b` (-1: none), metres.
  double HandClearance(const Eigen::Vector2d& p, int skip_a, int skip_b) const;
  Eigen::Vector2d Centre(int ix, int iy) const {
    return origin_ + cell_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
  }
  bool Inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  /// The body whose hard margin holds the point, or -1.
  int HardBodyAt(const Eigen::Vector2d& p) const {
    const auto [ix, iy] = Cell(p);
    return Inside(ix, iy) ? hard_body_[Index(ix, iy)] : -1;
  }
  /// Walkable: not within the hard margin of a footprint (the soft margin costs extra).
  bool Free(int ix, int iy) const { return Inside(ix, iy) && occ_[Index(ix, iy)] < 2; }
  /// Outside every margin.
  bool Clear(int ix, int iy) const { return Inside(ix, iy) && occ_[Index(ix, iy)] == 0; }
  /// Samples, half a cell apart, of the straight line a-b in the soft margin; kBlocked when one
  /// is in a hard margin or off the grid.
  int SoftCells(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  std::pair<int, int> Cell(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d q = (p - origin_) / cell_;
    return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
  }
  bool FreeAt(const Eigen::Vector2d& p) const {
    const auto [ix, iy] = Cell(p);
    return Free(ix, iy);
  }
  int Index(int ix, int iy) const { return iy * nx_ + ix; }
  /// p when its cell is clear, else the nearest clear cell centre (breadth-first over rings of
  /// cells); nothing when no cell is clear.
  std::optional<Eigen::Vector2d> NearestFree(const Eigen::Vector2d& p) const;
  /// A* over 8-connected free cells from start to goal, then shortcut by line of sight (never
  /// through the hard margin, through the soft margin no more than the cells it replaces). The
  /// path begins at `start` and ends at `goal`; empty when no path exists.
  std::vector<Eigen::Vector2d> Plan(const Eigen::Vector2d& start,
                                    const Eigen::Vector2d& goal) const;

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
  std::vector<uint8_t> occ_;    // 0 clear, 1 soft margin, 2 hard margin
  std::vector<int> hard_body_;  // body whose hard margin holds the cell, or -1
};

/// The walking grid of WalkParams; with `carrying`, the carrying grid (the object held in front
/// of the chest would sweep through the corners of shelves: WalkParams::carry_margin_high_m).
FloorGrid WalkingGrid(const SceneModel& scene, const WalkParams& walk, bool carrying);

/// Cuts the corners of a polyline (Chaikin, `iterations` rounds), keeping the end points and the
/// first and last segments' outer ends.
std::vector<Eigen::Vector2d> CutCorners(const std::vector<Eigen::Vector2d>& in, int iterations);

/// A polyline parametrised by arc length (metres). At least one point.
struct Polyline {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> s;  ///< cumulative length at each point
  explicit Polyline(std::vector<Eigen::Vector2d> pts);
  double length() const { return s.empty() ? 0.0 : s.back(); }
  /// Index of the segment that holds arc length d.
  size_t Segment(double d) const;
  /// The point at arc length d (clamped to the polyline).
  Eigen::Vector2d At(double d) const;
  /// Unit direction of the segment at arc length d (the first longer than 1e-9 m from it on);
  /// (0, -1) for a single point.
  Eigen::Vector2d Tangent(double d) const;
};

/// The point in front of a stand point where the free floor of `grid` begins, at most
/// WalkParams::approach_max_m out along `outward` (unit), searched inward in approach_step_m
/// steps.
Eigen::Vector2d ApproachPoint(const FloorGrid& grid, const WalkParams& walk,
                              const Eigen::Vector2d& stand, const Eigen::Vector2d& outward);

/// The walking path from `from` to the stand point `stand` at the furniture whose outward normal
/// is `outward`: straight when it is closer than WalkParams::straight_path_m; else A* to the
/// approach point in front of it, corners cut where that stays out of the hard margins, then
/// straight to the stand point from the last point that sees it over free floor. Throws
/// std::runtime_error naming the scene (`scene_name`) and both points when there is no path.
std::vector<Eigen::Vector2d> PathToStandPoint(const FloorGrid& grid, const WalkParams& walk,
                                              const Eigen::Vector2d& from,
                                              const Eigen::Vector2d& stand,
                                              const Eigen::Vector2d& outward,
                                              const std::string& scene_name);

}  // namespace intentsim::sim::scripted
