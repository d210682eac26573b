#include "colav/core/grid_lines.hpp"
#include "colav/core/path_tools.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace colav::core {
namespace {

// Distance from p to segment ab and the parameter of the nearest point.
double segmentDistance(const Vec2& p, const Vec2& a, const Vec2& b, double* t_out) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  *t_out = t;
  return (a + t * ab - p).norm();
}

// The grid less half a cell all round: where a local target or a path may lie.
struct InsetBox {
  Vec2 lo, hi;
  explicit InsetBox(const OccupancyGrid& grid) {
    const double cs = grid.cellSize();
    lo = grid.origin() + Vec2::Constant(0.5 * cs);
    hi = grid.origin() + Vec2(grid.width() * cs, grid.height() * cs) - Vec2::Constant(0.5 * cs);
  }
  [[nodiscard]] bool contains(const Vec2& p) const {
    return p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y();
  }
};

}  // namespace

Vec2 projectTarget(const OccupancyGrid& grid, const Vec2& robot, const Vec2& target,
                   bool* inside) {
  const InsetBox box(grid);
  const Vec2& lo = box.lo;
  const Vec2& hi = box.hi;
  *inside = box.contains(target);
  if (*inside) return target;
  // Clip the segment robot -> target to the inset box. Work with the direction, not the
  // difference, so that a target a light-year away still projects exactly.
  const Vec2 d = target - robot;
  const double len = std::hypot(d.x(), d.y());
  const Vec2 u = d / len;
  double t_max = len;
  for (int i = 0; i < 2; ++i) {
    if (u[i] > 0) t_max = std::min(t_max, (hi[i] - robot[i]) / u[i]);
    if (u[i] < 0) t_max = std::min(t_max, (lo[i] - robot[i]) / u[i]);
  }
  return robot + std::max(t_max, 0.0) * u;
}

double pathLength(const std::vector<Vec2>& path) {
  double len = 0.0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

void cellsToPoints(const OccupancyGrid& grid, const std::vector<Cell>& cells,
                   std::vector<Vec2>& points) {
  points.clear();
  for (const Cell& c : cells) points.push_back(grid.center(c));
}

ReuseVerdict reusePath(const OccupancyGrid& grid, const Vec2& robot, const Vec2& goal,
                       bool goal_in_grid, const Params& params, std::vector<Vec2>& path) {
  if (path.size() < 2) return ReuseVerdict::kNoPath;
  // The segment nearest the robot: everything before it has been passed.
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    double t = 0;
    const double d = segmentDistance(robot, path[i], path[i + 1], &t);
    if (d < best_d - 1e-12) {
      best_d = d;
      best = i;
    }
  }
  if (best_d > params.reuse_start_tolerance_m) return ReuseVerdict::kFarFromRobot;
  path.erase(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(best) + 1);
  path.insert(path.begin(), robot);

  // Where the grid moved on (its shift follows the speed), cut the path at the border: the
  // part beyond it is out of sight, not wrong.
  const InsetBox box(grid);
  if (!box.contains(robot)) return ReuseVerdict::kLeftGrid;
  for (size_t i = 1; i < path.size(); ++i) {
    if (box.contains(path[i])) continue;
    bool ignored = false;
    path[i] = projectTarget(grid, path[i - 1], path[i], &ignored);
    path.resize(i + 1);
    break;
  }
  bool inside = true;
  const Vec2 local_target = goal_in_grid ? goal : projectTarget(grid, path.back(), goal, &inside);
  const double end_gap = (path.back() - local_target).norm();
  if (end_gap < 1e-9) {
    // Ends at the local target already.
  } else if (end_gap <= params.reuse_end_tolerance_m) {
    // Near enough: end exactly at the local target when the way there is free.
    if (path.size() > 2 && segmentFree(grid, path[path.size() - 2], local_target)) {
      path.back() = local_target;
    } else if (segmentFree(grid, path.back(), local_target)) {
      path.push_back(local_target);
    }
  } else {
    // A far goal's projection moves with the robot: follow it if the way there is free. A
    // target inside the grid that moved away is a new target: plan anew.
    if (goal_in_grid || !segmentFree(grid, path.back(), local_target)) {
      return ReuseVerdict::kFarFromTarget;
    }
    path.push_back(local_target);
  }
  for (const Vec2& p : path) {
    if (!grid.contains(grid.cellAt(p))) return ReuseVerdict::kLeftGrid;
  }
  for (size_t i = 1; i < path.size(); ++i) {
    if (!segmentFree(grid, path[i - 1], path[i])) return ReuseVerdict::kBlocked;
  }
  return ReuseVerdict::kReused;
}

}  // namespace colav::core
