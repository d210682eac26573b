#include "colav/core/triangle.hpp"

#include <algorithm>
#include <cmath>

#include "colav/core/grid_lines.hpp"

namespace colav::core {
namespace detail {

void triangleRowSpans(const Vec2& a, const Vec2& b, const Vec2& c, int y, double* x_lo,
                      double* x_hi) {
  // The x-extent of the triangle clipped to the band [y, y + 1]: from the vertices inside the
  // band and the edges' crossings of its two lines.
  double lo = 1e300, hi = -1e300;
  const double yb = y, yt = y + 1.0;
  const Vec2* v[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Vec2& p = *v[i];
    const Vec2& q = *v[(i + 1) % 3];
    if (p.y() >= yb && p.y() <= yt) {
      lo = std::min(lo, p.x());
      hi = std::max(hi, p.x());
    }
    const double ylo = std::min(p.y(), q.y()), yhi = std::max(p.y(), q.y());
    for (double line : {yb, yt}) {
      if (line < ylo || line > yhi || yhi == ylo) continue;
      const double x = p.x() + (q.x() - p.x()) * (line - p.y()) / (q.y() - p.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  *x_lo = lo;
  *x_hi = hi;
}

}  // namespace detail

bool triangleFree(const OccupancyGrid& grid, const Vec2& a, const Vec2& b, const Vec2& c) {
  return forEachCellInTriangle(grid, a, b, c, [&](Cell cell) { return grid.passable(cell); });
}

bool buildTriangle(const OccupancyGrid& grid, const Vec2& robot, double heading,
                   const std::vector<Vec2>& path, CollisionTriangle& out, size_t max_visible) {
  out = CollisionTriangle{};
  out.robot = robot;
  if (path.size() < 2) return false;
  const Vec2 dir{std::cos(heading), std::sin(heading)};
  const double max_dist = std::hypot(grid.width(), grid.height()) * grid.cellSize();
  out.hit_distance = castRay(grid, robot, dir, max_dist);
  out.hit = robot + out.hit_distance * dir;

  // p_w: the way-point before the first one the robot cannot see in a straight line.
  out.visible_index = 0;
  for (size_t i = 1; i < path.size() && i <= std::max<size_t>(max_visible, 1); ++i) {
    if (!segmentFree(grid, robot, path[i])) break;
    out.visible_index = static_cast<int>(i);
  }
  out.visible = path[static_cast<size_t>(out.visible_index)];

  // p_c: the triangle only shrinks as p_c slides towards p_r, so bisect on |p_r p_c|.
  const double eps = 1e-6;
  double good = 0.0, bad = std::max(out.hit_distance - eps, 0.0);
  if (triangleFree(grid, robot, robot + bad * dir, out.visible)) {
    good = bad;
  } else {
    const double step = 0.25 * grid.cellSize();
    while (bad - good > step) {
      const double mid = 0.5 * (good + bad);
      if (triangleFree(grid, robot, robot + mid * dir, out.visible)) {
        good = mid;
      } else {
        bad = mid;
      }
    }
  }
  out.d_c = good;
  out.collision = robot + good * dir;
  out.d_w = (out.visible - out.collision).norm();
  const Vec2 rw = out.visible - robot;
  out.d_p = rw.dot(dir);
  out.projection = robot + out.d_p * dir;
  out.alpha =
      rw.norm() > 1e-12 ? std::atan2(dir.x() * rw.y() - dir.y() * rw.x(), dir.dot(rw)) : 0.0;
  return true;
}

}  // namespace colav::core
