#include "scripted/floor_grid.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>

namespace intentsim::sim::scripted {
namespace {

// Samples (half a cell apart) in soft margins that a straight final approach to a stand point
// may have: enough for the stand point's own cells, too few for a line along the furniture.
constexpr int kStandSoftSamples = 3;

}  // namespace

FloorGrid::FloorGrid(const SceneModel& scene, const Margins& margins, double soft_extra,
                     double cell, const Extent& extent)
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
      if (top < extent.min_top || c.z() - ext.z() > extent.max_bottom) continue;
      const double margin =
          top <= kLegTop ? margins.legs : (top <= kLowTop ? margins.low : margins.high);
      boxes_.push_back({c.head<2>() - ext.head<2>(), c.head<2>() + ext.head<2>(), bi, margin, top});
      lo = lo.cwiseMin(boxes_.back().lo);
      hi = hi.cwiseMax(boxes_.back().hi);
    }
  }
  if (boxes_.empty()) {
    lo = Eigen::Vector2d(-1, -1);
    hi = Eigen::Vector2d(1, 1);
  }
  origin_ = lo - Eigen::Vector2d(extent.border, extent.border);
  const Eigen::Vector2d size = hi - lo + Eigen::Vector2d(2.0 * extent.border, 2.0 * extent.border);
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

double FloorGrid::HandClearance(const Eigen::Vector2d& p, int skip_a, int skip_b) const {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes_) {
    if (b.top <= kLegTop || b.body == skip_a || b.body == skip_b) continue;
    nearest = std::min(nearest, (p - p.cwiseMax(b.lo).cwiseMin(b.hi)).norm());
  }
  return nearest;
}

int FloorGrid::SoftCells(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * cell_))));
  int soft = 0;
  for (int k = 0; k <= n; ++k) {
    const auto [ix, iy] = Cell(a + (b - a) * (static_cast<double>(k) / n));
    if (!Free(ix, iy)) return kBlocked;
    soft += occ_[Index(ix, iy)] == 1 ? 1 : 0;
  }
  return soft;
}

std::optional<Eigen::Vector2d> FloorGrid::NearestFree(const Eigen::Vector2d& p) const {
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

std::vector<Eigen::Vector2d> FloorGrid::Plan(const Eigen::Vector2d& start,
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

FloorGrid WalkingGrid(const SceneModel& scene, const WalkParams& walk, bool carrying) {
  const FloorGrid::Margins margins{walk.margin_legs_m, walk.margin_low_m,
                                   carrying ? walk.carry_margin_high_m : walk.margin_high_m};
  const FloorGrid::Extent extent{walk.grid_min_top_m, walk.grid_max_bottom_m, walk.grid_border_m};
  return FloorGrid(scene, margins, walk.soft_margin_m, walk.grid_cell_m, extent);
}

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

Polyline::Polyline(std::vector<Eigen::Vector2d> pts) : points(std::move(pts)) {
  s.assign(points.size(), 0.0);
  for (size_t i = 1; i < points.size(); ++i) s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
}

size_t Polyline::Segment(double d) const {
  size_t i = 0;
  while (i + 2 < points.size() && s[i + 1] < d) ++i;
  return i;
}

Eigen::Vector2d Polyline::At(double d) const {
  if (points.size() == 1) return points[0];
  const size_t i = Segment(d);
  const double len = s[i + 1] - s[i];
  const double u = len > 1e-12 ? std::clamp((d - s[i]) / len, 0.0, 1.0) : 1.0;
  return points[i] + u * (points[i + 1] - points[i]);
}

Eigen::Vector2d Polyline::Tangent(double d) const {
  if (points.size() == 1) return Eigen::Vector2d(0, -1);
  size_t i = Segment(d);
  while (i + 1 < points.size() && (points[i + 1] - points[i]).norm() < 1e-9) ++i;
  if (i + 1 >= points.size()) return Eigen::Vector2d(0, -1);
  return (points[i + 1] - points[i]).normalized();
}

Eigen::Vector2d ApproachPoint(const FloorGrid& grid, const WalkParams& walk,
                              const Eigen::Vector2d& stand, const Eigen::Vector2d& outward) {
  for (double d = walk.approach_max_m; d > walk.approach_step_m; d -= walk.approach_step_m) {
    const Eigen::Vector2d p = stand + outward * d;
    const auto [ix, iy] = grid.Cell(p);
    if (grid.Free(ix, iy)) return p;
  }
  return stand + outward * walk.approach_step_m;
}

std::vector<Eigen::Vector2d> PathToStandPoint(const FloorGrid& grid, const WalkParams& walk,
                                              const Eigen::Vector2d& from,
                                              const Eigen::Vector2d& stand,
                                              const Eigen::Vector2d& outward,
                                              const std::string& scene_name) {
  const Eigen::Vector2d goal = stand;
  if ((goal - from).norm() < walk.straight_path_m) return {from, goal};
  const Eigen::Vector2d goal_approach = ApproachPoint(grid, walk, goal, outward);
  std::vector<Eigen::Vector2d> head{from};
  const auto a = grid.NearestFree(from);
  const auto b = grid.NearestFree(goal_approach);
  std::vector<Eigen::Vector2d> middle;
  if (a && b) middle = grid.Plan(*a, *b);
  if (middle.empty()) {
    throw std::runtime_error(
        "scripted human: no collision-free path in scene '" + scene_name + "' from (" +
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
    if (grid.SoftCells(smooth[k], smooth[k + 1]) >= FloorGrid::kBlocked) {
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

}  // namespace intentsim::sim::scripted
