#pragma once

#include <vector>

#include "colav/core/occupancy_grid.hpp"

namespace colav::core {

/// The collision-free triangle of the seed and its measures (docs/algorithm.md §10).
struct CollisionTriangle {
  Vec2 robot = Vec2::Zero();      ///< p_r
  Vec2 hit = Vec2::Zero();        ///< p_hit: first occupied cell straight ahead (or the border)
  Vec2 collision = Vec2::Zero();  ///< p_c: on the heading line, farthest with a free triangle
  Vec2 visible = Vec2::Zero();    ///< p_w: last visible way-point of the path
  Vec2 projection = Vec2::Zero(); ///< p_p: p_w projected onto the heading line
  int visible_index = 0;          ///< index of p_w in the path
  double hit_distance = 0.0;      ///< |p_r p_hit|
  double d_w = 0.0;               ///< |p_w p_c|
  double d_c = 0.0;               ///< |p_c p_r|
  double d_p = 0.0;               ///< signed distance of p_p along the heading
  double alpha = 0.0;             ///< signed angle from the heading to p_w, positive left
};

/// Visits every cell that the triangle abc touches (conservatively, including cells it only
/// grazes). `visit(Cell)` returns false to stop; returns false if stopped. Cells outside the
/// grid are visited too.
template <class Visit>
bool forEachCellInTriangle(const OccupancyGrid& grid, const Vec2& a, const Vec2& b, const Vec2& c,
                           Visit&& visit);

/// True when every cell the triangle touches lies in the grid and is passable.
[[nodiscard]] bool triangleFree(const OccupancyGrid& grid, const Vec2& a, const Vec2& b,
                                const Vec2& c);

/// Builds the triangle for a robot at `robot` heading along `heading` (radians) and a path
/// starting at the robot. p_w lies at most `max_visible` way-points along (the line-up before a
/// narrow passage caps it). Returns false when the path has fewer than two points.
bool buildTriangle(const OccupancyGrid& grid, const Vec2& robot, double heading,
                   const std::vector<Vec2>& path, CollisionTriangle& out,
                   size_t max_visible = static_cast<size_t>(-1));

// ---- implementation of the template ----

namespace detail {
void triangleRowSpans(const Vec2& a, const Vec2& b, const Vec2& c, int y, double* x_lo,
                      double* x_hi);
}

template <class Visit>
bool forEachCellInTriangle(const OccupancyGrid& grid, const Vec2& a, const Vec2& b, const Vec2& c,
                           Visit&& visit) {
  const Vec2 ga = grid.toGrid(a), gb = grid.toGrid(b), gc = grid.toGrid(c);
  const int y0 = static_cast<int>(std::floor(std::min({ga.y(), gb.y(), gc.y()})));
  const int y1 = static_cast<int>(std::floor(std::max({ga.y(), gb.y(), gc.y()})));
  for (int y = y0; y <= y1; ++y) {
    double lo = 0, hi = -1;
    detail::triangleRowSpans(ga, gb, gc, y, &lo, &hi);
    if (hi < lo) continue;
    const int x0 = static_cast<int>(std::floor(lo)), x1 = static_cast<int>(std::floor(hi));
    for (int x = x0; x <= x1; ++x) {
      if (!visit(Cell{x, y})) return false;
    }
  }
  return true;
}

}  // namespace colav::core
