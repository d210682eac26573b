#pragma once

#include <cmath>

#include "colav/core/occupancy_grid.hpp"

namespace colav::core {

/// Visits every cell the segment a-b touches (a supercover line: where it passes exactly
/// through a corner, both cells beside the corner are visited too). `visit(Cell)` returns
/// false to stop; returns false if it was stopped. Cells outside the grid are visited too.
template <class Visit>
bool forEachCellOnSegment(const OccupancyGrid& grid, const Vec2& a, const Vec2& b, Visit&& visit) {
  const Vec2 ga = grid.toGrid(a), gb = grid.toGrid(b);
  int x = static_cast<int>(std::floor(ga.x())), y = static_cast<int>(std::floor(ga.y()));
  const int x_end = static_cast<int>(std::floor(gb.x())),
            y_end = static_cast<int>(std::floor(gb.y()));
  const double dx = gb.x() - ga.x(), dy = gb.y() - ga.y();
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0), sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  constexpr double kInf = 1e300;
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : kInf, tdy = sy != 0 ? std::abs(1.0 / dy) : kInf;
  double tx = sx > 0 ? (x + 1 - ga.x()) * tdx : (sx < 0 ? (ga.x() - x) * tdx : kInf);
  double ty = sy > 0 ? (y + 1 - ga.y()) * tdy : (sy < 0 ? (ga.y() - y) * tdy : kInf);
  if (!visit(Cell{x, y})) return false;
  const int steps = std::abs(x_end - x) + std::abs(y_end - y);
  for (int i = 0; i < steps; ++i) {
    if (std::abs(tx - ty) < 1e-9) {  // through a corner: touch both side cells
      if (!visit(Cell{x + sx, y}) || !visit(Cell{x, y + sy})) return false;
      x += sx;
      y += sy;
      tx += tdx;
      ty += tdy;
      ++i;
    } else if (tx < ty) {
      x += sx;
      tx += tdx;
    } else {
      y += sy;
      ty += tdy;
    }
    if (!visit(Cell{x, y})) return false;
  }
  return true;
}

/// True when every cell the segment touches is inside the grid and passable.
[[nodiscard]] bool segmentFree(const OccupancyGrid& grid, const Vec2& a, const Vec2& b);

/// Distance from `origin` along the unit `dir` to the first cell that is not passable, or to
/// the grid border, at most `max_dist`.
[[nodiscard]] double castRay(const OccupancyGrid& grid, const Vec2& origin, const Vec2& dir,
                             double max_dist);

}  // namespace colav::core
