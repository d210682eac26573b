#include "colav/core/grid_lines.hpp"

#include <algorithm>

namespace colav::core {

bool segmentFree(const OccupancyGrid& grid, const Vec2& a, const Vec2& b) {
  return forEachCellOnSegment(grid, a, b, [&](Cell c) { return grid.passable(c); });
}

double castRay(const OccupancyGrid& grid, const Vec2& origin, const Vec2& dir, double max_dist) {
  const double cs = grid.cellSize();
  const Vec2 g = grid.toGrid(origin);
  int x = static_cast<int>(std::floor(g.x())), y = static_cast<int>(std::floor(g.y()));
  if (!grid.passable(x, y)) return 0.0;
  const int sx = dir.x() > 0 ? 1 : (dir.x() < 0 ? -1 : 0);
  const int sy = dir.y() > 0 ? 1 : (dir.y() < 0 ? -1 : 0);
  constexpr double kInf = 1e300;
  // Parametric distances in metres to the next vertical and horizontal cell edges.
  const double tdx = sx != 0 ? cs / std::abs(dir.x()) : kInf;
  const double tdy = sy != 0 ? cs / std::abs(dir.y()) : kInf;
  double tx = sx > 0 ? (x + 1 - g.x()) * tdx : (sx < 0 ? (g.x() - x) * tdx : kInf);
  double ty = sy > 0 ? (y + 1 - g.y()) * tdy : (sy < 0 ? (g.y() - y) * tdy : kInf);
  while (true) {
    double t;
    if (std::abs(tx - ty) < 1e-12) {
      // Through a corner: the robot's centre would touch both side cells.
      t = tx;
      if (t >= max_dist) return max_dist;
      if (!grid.passable(x + sx, y) || !grid.passable(x, y + sy)) return t;
      x += sx;
      y += sy;
      tx += tdx;
      ty += tdy;
    } else if (tx < ty) {
      t = tx;
      if (t >= max_dist) return max_dist;
      x += sx;
      tx += tdx;
    } else {
      t = ty;
      if (t >= max_dist) return max_dist;
      y += sy;
      ty += tdy;
    }
    if (!grid.passable(x, y)) return t;
  }
}

}  // namespace colav::core
