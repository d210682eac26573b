#include <cmath>

#include "colav/core/grid_lines.hpp"
#include "colav/core/path_tools.hpp"

namespace colav::core {

void thinPath(const OccupancyGrid& grid, std::vector<Vec2>& path, double spacing_m) {
  if (path.size() < 3) return;
  size_t out = 1;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    // Drop a point only where the shortcut past it is free: thinning never cuts a corner.
    if ((path[i] - path[out - 1]).norm() >= spacing_m ||
        !segmentFree(grid, path[out - 1], path[i + 1])) {
      path[out++] = path[i];
    }
  }
  // Keep the end; drop a kept point that crowds it when the way past it is free.
  if (out > 1 && (path.back() - path[out - 1]).norm() < 0.5 * spacing_m &&
      segmentFree(grid, path[out - 2], path.back())) {
    --out;
  }
  path[out++] = path.back();
  path.resize(out);
}

void smoothPath(const OccupancyGrid& grid, int eps_max, std::vector<Vec2>& path) {
  if (path.size() < 3 || eps_max <= 0) return;
  const double cs = grid.cellSize();
  auto blocked = [&](const Vec2& p) { return !grid.passable(grid.cellAt(p)); };
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const Vec2 grad = 0.5 * (path[i - 1] - path[i + 1]);
    if (grad.norm() < 1e-9) continue;
    const Vec2 g = grad.normalized();
    const Vec2 left{g.y(), -g.x()};  // the seed's (dp/dy, -dp/dx)
    int eps_l = eps_max, eps_r = eps_max;
    for (int e = 1; e <= eps_max; ++e) {
      if (blocked(path[i] + e * cs * left)) {
        eps_l = e;
        break;
      }
    }
    for (int e = 1; e <= eps_max; ++e) {
      if (blocked(path[i] - e * cs * left)) {
        eps_r = e;
        break;
      }
    }
    const double shift_cells = 0.5 * (eps_l - eps_r);
    if (shift_cells == 0.0) continue;
    // Try the full move, then half of it: a move that breaks freeness is not made.
    for (double part : {1.0, 0.5}) {
      const Vec2 moved = path[i] + part * shift_cells * cs * left;
      if (blocked(moved) || !segmentFree(grid, path[i - 1], moved) ||
          !segmentFree(grid, moved, path[i + 1])) {
        continue;
      }
      path[i] = moved;
      break;
    }
  }
}

}  // namespace colav::core
