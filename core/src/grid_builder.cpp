#include "colav/core/grid_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace colav::core {

EllipseAxes ellipseAxes(const Params& params, const Inflation& inf, double beam_angle) {
  return ellipseAxes(params, inf, std::abs(std::sin(beam_angle)), std::abs(std::cos(beam_angle)));
}

EllipseAxes ellipseAxes(const Params& params, const Inflation& inf, double abs_sin,
                        double abs_cos) {
  const double l1 = params.halfLength(), l2 = params.halfWidth();
  return {l1 + inf.l_sec + inf.k_v * l1 * abs_sin * std::abs(inf.v),
          l2 + inf.l_sec + inf.k_omega * l2 * abs_cos * std::abs(inf.omega)};
}

GridPlacement placeGrid(const Params& params, const Pose2& pose, const Vec2& travel_dir,
                        double speed) {
  GridPlacement out;
  const int w = params.grid_width_cells, h = params.grid_height_cells;
  const double cs = params.cell_size_m;
  out.shift_fraction =
      std::min(params.k_shift * std::abs(speed) / params.max_v_mps, params.shift_max);
  const Vec2 dir = travel_dir.norm() > 1e-9 ? Vec2(travel_dir.normalized()) : Vec2(Vec2::Zero());
  // The robot's place in the grid, in cells from the grid's corner.
  const Vec2 g{0.5 * w * (1.0 - out.shift_fraction * dir.x()),
               0.5 * h * (1.0 - out.shift_fraction * dir.y())};
  const Vec2 corner = pose.position() - g * cs;
  out.origin = Vec2{std::floor(corner.x() / cs) * cs, std::floor(corner.y() / cs) * cs};
  out.robot = {static_cast<int>(std::floor((pose.x - out.origin.x()) / cs)),
               static_cast<int>(std::floor((pose.y - out.origin.y()) / cs))};
  out.robot.x = std::clamp(out.robot.x, 0, w - 1);
  out.robot.y = std::clamp(out.robot.y, 0, h - 1);
  return out;
}

namespace {

// drawEllipse with the heading's cosine and sine given: all ellipses of a cycle share them.
void drawEllipseCS(OccupancyGrid& grid, const Vec2& center, const EllipseAxes& axes, double c,
                   double s) {
  const double cs = grid.cellSize();
  const double a = axes.along / cs, b = axes.across / cs;  // grid units
  if (!(a > 0.0) || !(b > 0.0)) return;
  // Q(dx, dy) = A dx^2 + B dx dy + C dy^2 <= 1 around the centre, in grid units.
  const double ia = 1.0 / (a * a), ib = 1.0 / (b * b);
  const double A = c * c * ia + s * s * ib;
  const double B = 2.0 * c * s * (ia - ib);
  const double C = s * s * ia + c * c * ib;
  const double ex = std::sqrt(a * a * c * c + b * b * s * s);  // half extents
  const double ey = std::sqrt(a * a * s * s + b * b * c * c);
  const double y_at_left = B * ex / (2.0 * C);  // dy of the leftmost point; rightmost: -it
  auto span = [&](double dy, double* lo, double* hi) {
    const double disc = std::max(0.0, B * B * dy * dy - 4.0 * A * (C * dy * dy - 1.0));
    const double root = std::sqrt(disc);
    *lo = (-B * dy - root) / (2.0 * A);
    *hi = (-B * dy + root) / (2.0 * A);
  };
  const Vec2 g = grid.toGrid(center);
  const int y0 = std::max(0, static_cast<int>(std::floor(g.y() - ey)));
  const int y1 = std::min(grid.height() - 1, static_cast<int>(std::floor(g.y() + ey)));
  std::uint8_t* cells = grid.data();
  const int w = grid.width();
  // The ellipse's x-extent over a row's band [y, y + 1]: a convex shape's extremes lie on the
  // band's edges, or at its leftmost / rightmost point when that falls in the band. A row's
  // top edge is the next row's bottom edge: each edge's span is computed once.
  double lo0 = 0, hi0 = 0;
  double edge0 = std::max(y0 - g.y(), -ey);
  span(edge0, &lo0, &hi0);
  for (int y = y0; y <= y1; ++y) {
    const double b0 = edge0, b1 = std::min(y + 1.0 - g.y(), ey);
    double lo1, hi1;
    span(b1, &lo1, &hi1);
    double lo = std::min(lo0, lo1), hi = std::max(hi0, hi1);
    if (y_at_left >= b0 && y_at_left <= b1) lo = -ex;
    if (-y_at_left >= b0 && -y_at_left <= b1) hi = ex;
    edge0 = b1;
    lo0 = lo1;
    hi0 = hi1;
    if (b0 > b1) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(g.x() + lo)));
    const int x1 = std::min(w - 1, static_cast<int>(std::floor(g.x() + hi)));
    std::uint8_t* row = cells + static_cast<size_t>(y) * w;
    for (int x = x0; x <= x1; ++x) row[x] = std::max<std::uint8_t>(row[x], kOccupied);
  }
}

}  // namespace

void drawEllipse(OccupancyGrid& grid, const Vec2& center, const EllipseAxes& axes,
                 double heading) {
  drawEllipseCS(grid, center, axes, std::cos(heading), std::sin(heading));
}

void drawObstacles(const Params& params, const Inflation& inflation, const Pose2& robot,
                   std::span<const Hit> hits, double cutoff_m, OccupancyGrid& grid,
                   std::vector<EllipseInfo>* ellipses) {
  if (ellipses != nullptr) ellipses->clear();
  const double cs = grid.cellSize();
  const double reach_margin = std::max(params.halfLength(), params.halfWidth()) + inflation.l_sec +
                              (inflation.k_v + inflation.k_omega) *
                                  std::max(params.halfLength(), params.halfWidth()) *
                                  std::max(std::abs(inflation.v), std::abs(inflation.omega)) +
                              cs;
  const Vec2 lo = grid.origin() - Vec2::Constant(reach_margin);
  const Vec2 hi =
      grid.origin() + Vec2(grid.width() * cs, grid.height() * cs) + Vec2::Constant(reach_margin);
  const double cutoff2 = cutoff_m > 0 ? cutoff_m * cutoff_m : 1e300;
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  for (const Hit& h : hits) {
    const Vec2& p = h.point;
    if (p.x() < lo.x() || p.y() < lo.y() || p.x() > hi.x() || p.y() > hi.y()) continue;
    const double dx = p.x() - robot.x, dy = p.y() - robot.y;
    const double r2 = dx * dx + dy * dy;
    if (r2 > cutoff2) continue;
    // |sin| and |cos| of the beam angle in the robot frame, without trigonometry.
    const double r = std::sqrt(r2);
    const double sin_beam = r > 0 ? std::abs(c * dy - s * dx) / r : 0.0;
    const double cos_beam = r > 0 ? std::abs(c * dx + s * dy) / r : 1.0;
    const EllipseAxes axes = ellipseAxes(params, inflation, sin_beam, cos_beam);
    drawEllipseCS(grid, p, axes, c, s);
    if (ellipses != nullptr) ellipses->push_back({p, axes, robot.theta});
    const Cell hit_cell = grid.cellAt(p);
    if (grid.contains(hit_cell)) grid.set(hit_cell, kHit);  // later ellipses never lower it
  }
}

}  // namespace colav::core
