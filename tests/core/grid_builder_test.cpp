#include "colav/core/grid_builder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace colav::core {
namespace {

int countOccupied(const OccupancyGrid& g) {
  int n = 0;
  for (int i = 0; i < g.size(); ++i) n += g.data()[i] >= kOccupied;
  return n;
}

TEST(GridBuilder, EllipseAxesByHand) {
  Params p;  // l1 = 0.254, l2 = 0.215
  const Inflation moving{1.0, 2.0, 0.05, 0.5, 0.5};
  // A hit beside the robot (beam at 90 degrees) stretches along the heading with v...
  EllipseAxes side = ellipseAxes(p, moving, M_PI / 2);
  EXPECT_NEAR(side.along, 0.254 + 0.05 + 0.5 * 0.254 * 1.0 * 1.0, 1e-12);
  EXPECT_NEAR(side.across, 0.215 + 0.05, 1e-12);  // |cos 90°| = 0: no growth with omega
  // ...one dead ahead widens with omega and does not grow with v.
  EllipseAxes ahead = ellipseAxes(p, moving, 0.0);
  EXPECT_NEAR(ahead.along, 0.254 + 0.05, 1e-12);
  EXPECT_NEAR(ahead.across, 0.215 + 0.05 + 0.5 * 0.215 * 1.0 * 2.0, 1e-12);
  // Standing still: the bare robot ellipse plus l_sec.
  EllipseAxes rest = ellipseAxes(p, {0, 0, 0.05, 0.5, 0.5}, 0.7);
  EXPECT_NEAR(rest.along, 0.304, 1e-12);
  EXPECT_NEAR(rest.across, 0.265, 1e-12);
}

TEST(GridBuilder, CircleOfTwoCellsCoversTwentyOneCells) {
  // Radius 0.1 m = 2 cells around a cell's centre touches the cells whose nearest point lies
  // within 2 cells: the 5 x 5 block without its 4 corners (those are 2.12 cells away).
  OccupancyGrid g(20, 20, 0.05);
  drawEllipse(g, g.center({10, 10}), {0.1, 0.1}, 0.3);
  EXPECT_EQ(countOccupied(g), 21);
  EXPECT_EQ(g.at(12, 10), kOccupied);
  EXPECT_EQ(g.at(12, 11), kOccupied);
  EXPECT_EQ(g.at(12, 12), kFree);
  EXPECT_EQ(g.at(13, 10), kFree);
}

TEST(GridBuilder, EllipseCellsAreExactlyThoseItTouches) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    OccupancyGrid g(60, 60, 0.05);
    const Vec2 c{1.0 + u(rng) * 1.0, 1.0 + u(rng) * 1.0};
    const EllipseAxes ax{0.1 + 0.3 * u(rng), 0.08 + 0.2 * u(rng)};
    const double heading = 2 * M_PI * u(rng);
    drawEllipse(g, c, ax, heading);
    const double ch = std::cos(heading), sh = std::sin(heading);
    auto q = [&](const Vec2& p, double grow) {
      const Vec2 d = p - c;
      const double a = ax.along + grow, b = ax.across + grow;
      const double along = ch * d.x() + sh * d.y(), across = -sh * d.x() + ch * d.y();
      return along * along / (a * a) + across * across / (b * b);
    };
    for (int y = 0; y < g.height(); ++y) {
      for (int x = 0; x < g.width(); ++x) {
        bool touched = false;  // any of 11 x 11 samples of the cell inside the ellipse
        for (int i = 0; i <= 10 && !touched; ++i) {
          for (int j = 0; j <= 10 && !touched; ++j) {
            touched = q(g.origin() + Vec2(x + i / 10.0, y + j / 10.0) * 0.05, 0.0) <= 1.0;
          }
        }
        if (touched) {
          EXPECT_EQ(g.at(x, y), kOccupied) << "cell " << x << "," << y << " missed";
        }
        if (g.at(x, y) == kOccupied && !touched) {
          // Only a sliver may have escaped the samples: a slightly larger ellipse touches it.
          bool near = false;
          for (int i = 0; i <= 40 && !near; ++i) {
            for (int j = 0; j <= 40 && !near; ++j) {
              near = q(g.origin() + Vec2(x + i / 40.0, y + j / 40.0) * 0.05, 0.002) <= 1.0;
            }
          }
          EXPECT_TRUE(near) << "cell " << x << "," << y << " does not touch the ellipse";
        }
      }
    }
  }
}

// drawEllipse as it was before it computed its band edges' spans in chunks, two at a time
// (issue 19): every cell must come out the same, bit for bit, whatever the ellipse.
void referenceEllipse(OccupancyGrid& grid, const Vec2& center, const EllipseAxes& axes,
                      double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  const double cs = grid.cellSize();
  const double a = axes.along / cs, b = axes.across / cs;
  if (!(a > 0.0) || !(b > 0.0)) return;
  const double ia = 1.0 / (a * a), ib = 1.0 / (b * b);
  const double A = c * c * ia + s * s * ib;
  const double B = 2.0 * c * s * (ia - ib);
  const double C = s * s * ia + c * c * ib;
  const double ex = std::sqrt(a * a * c * c + b * b * s * s);
  const double ey = std::sqrt(a * a * s * s + b * b * c * c);
  const double y_at_left = B * ex / (2.0 * C);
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

TEST(GridBuilder, EllipsesAreDrawnBitForBitAsBefore) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(0, 1);
  const double headings[] = {0.0, M_PI / 2, M_PI, -M_PI / 4, 3 * M_PI / 4};
  OccupancyGrid got(120, 90, 0.05, {-1.0, 2.0}), want(120, 90, 0.05, {-1.0, 2.0});
  for (int trial = 0; trial < 3000; ++trial) {
    // Centres inside and up to a metre outside the grid (6 x 4.5 m), on cell edges and corners
    // now and then; axes from a sliver of a cell to 4 m (more rows than one pass handles).
    Vec2 c{-2.0 + 8.0 * u(rng), 1.0 + 6.5 * u(rng)};
    if (trial % 7 == 0) c = want.fromGrid({std::round(c.x() / 0.05), std::round(c.y() / 0.05)});
    const double scale = trial % 10 == 0 ? 4.0 : (trial % 3 == 0 ? 0.03 : 0.8);
    const EllipseAxes ax{scale * u(rng) + 1e-3, scale * u(rng) + 1e-3};
    const double heading = trial % 5 == 0 ? headings[trial / 5 % 5] : 2 * M_PI * u(rng) - M_PI;
    drawEllipse(got, c, ax, heading);
    referenceEllipse(want, c, ax, heading);
    ASSERT_TRUE(std::equal(got.data(), got.data() + got.size(), want.data()))
        << "trial " << trial << ": centre " << c.transpose() << ", axes " << ax.along << " x "
        << ax.across << ", heading " << heading;
    if (trial % 20 == 19) {  // overlapping ellipses for a while, then an empty grid again
      got.fill(kFree);
      want.fill(kFree);
    }
  }
  // Spans that end exactly on cell edges: cells of 1/8 m, centres on the lattice of half
  // cells, axes whole cells, headings along the grid. Every floor sits on its boundary.
  OccupancyGrid got8(64, 48, 0.125), want8(64, 48, 0.125);
  for (int trial = 0; trial < 400; ++trial) {
    const Vec2 c{std::floor(u(rng) * 140) * 0.0625 - 0.5, std::floor(u(rng) * 110) * 0.0625 - 0.5};
    const EllipseAxes ax{0.125 * (1 + std::floor(u(rng) * 8)),
                         0.125 * (1 + std::floor(u(rng) * 8))};
    const double heading = M_PI / 2 * std::floor(u(rng) * 4) - M_PI;
    drawEllipse(got8, c, ax, heading);
    referenceEllipse(want8, c, ax, heading);
    ASSERT_TRUE(std::equal(got8.data(), got8.data() + got8.size(), want8.data()))
        << "on the lattice, trial " << trial;
    if (trial % 10 == 9) {
      got8.fill(kFree);
      want8.fill(kFree);
    }
  }
}

// Row ends that fall within a hair of a cell boundary, where the quick single-precision row ends
// cannot tell the cell and the exact spans must decide: centres a tiny distance (1e-12 to 1e-4
// cells) off the lattice of cells and half cells, whole-cell and near-whole-cell axes, headings
// along the grid and off it by a tiny angle, extreme points on band edges. Also a grid wider than
// the quick code takes, and rows longer than two 16-byte blocks.
TEST(GridBuilder, EllipsesNearCellBoundariesAreDrawnBitForBitAsBefore) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  OccupancyGrid got(96, 80, 0.05, {-1.0, 2.0}), want(96, 80, 0.05, {-1.0, 2.0});
  const double offsets[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-7, -1e-7, 3e-6, -3e-6, 1e-4};
  for (int trial = 0; trial < 4000; ++trial) {
    const double ox = offsets[trial % 10], oy = offsets[trial / 10 % 10];
    const Vec2 cell{std::floor(u(rng) * 200) * 0.5 - 2.0, std::floor(u(rng) * 170) * 0.5 - 2.0};
    const Vec2 c = want.fromGrid(cell + Vec2(ox, oy));
    const double along = 0.05 * (1 + std::floor(u(rng) * 12)) + (trial % 3 == 0 ? 1e-10 : 0.0);
    const double across = 0.05 * (1 + std::floor(u(rng) * 8)) - (trial % 5 == 0 ? 1e-10 : 0.0);
    const double tilt = trial % 4 == 0 ? 1e-9 * (u(rng) - 0.5) : 0.0;
    const double heading = trial % 7 == 0 ? 2 * M_PI * u(rng) : M_PI / 2 * (trial % 4) + tilt;
    drawEllipse(got, c, {along, across}, heading);
    referenceEllipse(want, c, {along, across}, heading);
    ASSERT_TRUE(std::equal(got.data(), got.data() + got.size(), want.data()))
        << "trial " << trial << ": centre " << c.transpose() << ", axes " << along << " x "
        << across << ", heading " << heading;
    if (trial % 15 == 14) {
      got.fill(kFree);
      want.fill(kFree);
    }
  }
  // A grid wider than 4096 cells (the exact code alone) and ellipses with rows of 40+ cells.
  OccupancyGrid wide_got(4200, 30, 0.05), wide_want(4200, 30, 0.05);
  OccupancyGrid long_got(120, 120, 0.05), long_want(120, 120, 0.05);
  for (int trial = 0; trial < 200; ++trial) {
    const double heading = 2 * M_PI * u(rng);
    const Vec2 c{200.0 * u(rng), 1.5 * u(rng)};
    const EllipseAxes small{0.3 + 0.2 * u(rng), 0.2 + 0.2 * u(rng)};
    drawEllipse(wide_got, c, small, heading);
    referenceEllipse(wide_want, c, small, heading);
    ASSERT_TRUE(std::equal(wide_got.data(), wide_got.data() + wide_got.size(), wide_want.data()))
        << "wide grid, trial " << trial;
    const Vec2 d{6.0 * u(rng), 6.0 * u(rng)};
    const EllipseAxes big{1.0 + 2.0 * u(rng), 1.0 + 2.0 * u(rng)};
    drawEllipse(long_got, d, big, heading);
    referenceEllipse(long_want, d, big, heading);
    ASSERT_TRUE(std::equal(long_got.data(), long_got.data() + long_got.size(), long_want.data()))
        << "long rows, trial " << trial;
  }
}

// drawObstacles as it was (issue 19), over referenceEllipse.
void referenceObstacles(const Params& params, const Inflation& inflation, const Pose2& robot,
                        const std::vector<Hit>& hits, double cutoff_m, OccupancyGrid& grid) {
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
    const double r = std::sqrt(r2);
    const double sin_beam = r > 0 ? std::abs(c * dy - s * dx) / r : 0.0;
    const double cos_beam = r > 0 ? std::abs(c * dx + s * dy) / r : 1.0;
    referenceEllipse(grid, p, ellipseAxes(params, inflation, sin_beam, cos_beam), robot.theta);
    const Cell hit_cell = grid.cellAt(p);
    if (grid.contains(hit_cell)) grid.set(hit_cell, kHit);
  }
}

TEST(GridBuilder, ObstaclesAreDrawnBitForBitAsBefore) {
  // Scans of walls and scattered points around a robot at rest, driving, turning and both, with
  // and without a cut-off: the grids the planner builds must not change by a cell.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  Params p;
  const Inflation inflations[] = {{0, 0, p.l_sec_m, p.k_v, p.k_omega},
                                  {1.7, 0, p.l_sec_m, p.k_v, p.k_omega},
                                  {0, 1.2, p.l_sec_m, p.k_v, p.k_omega},
                                  {2.0, 0.8, p.l_sec_m, p.k_v, p.k_omega}};
  for (int trial = 0; trial < 40; ++trial) {
    const Pose2 robot{-3 + 6 * u(rng), -3 + 6 * u(rng), 2 * M_PI * u(rng) - M_PI};
    std::vector<Hit> hits;
    for (int i = 0; i < 360; ++i) {  // a smooth wall 1 to 5 m away, then clutter
      const double angle = 2 * M_PI * i / 360, range = 3 + 2 * std::sin(3 * angle + trial);
      hits.push_back({{robot.x + range * std::cos(angle), robot.y + range * std::sin(angle)}, 0});
    }
    for (int i = 0; i < 200; ++i) hits.push_back({{-8 + 16 * u(rng), -8 + 16 * u(rng)}, 0});
    const Inflation& inf = inflations[trial % 4];
    const double cutoff = trial % 3 == 0 ? 3.0 : 0.0;
    const GridPlacement place = placeGrid(p, robot, {std::cos(robot.theta), std::sin(robot.theta)},
                                          inf.v);
    OccupancyGrid got(p.grid_width_cells, p.grid_height_cells, p.cell_size_m, place.origin);
    OccupancyGrid want = got;
    std::vector<EllipseInfo> ellipses;
    drawObstacles(p, inf, robot, hits, cutoff, got, &ellipses);
    referenceObstacles(p, inf, robot, hits, cutoff, want);
    EXPECT_GT(ellipses.size(), 100u);
    ASSERT_TRUE(std::equal(got.data(), got.data() + got.size(), want.data())) << "trial " << trial;
  }
}

TEST(GridBuilder, GridShiftAtSpeed) {
  Params p;  // 200 x 200, 5 cm, k_shift 1, shift_max 0.5, max_v 2
  const GridPlacement rest = placeGrid(p, {0, 0, 0}, {1, 0}, 0.0);
  EXPECT_EQ(rest.robot.x, 100);
  EXPECT_EQ(rest.robot.y, 100);
  // At half speed: shift = min(1 * 1/2, 0.5) = 0.5 half-grids = 50 cells back.
  const GridPlacement fast = placeGrid(p, {0, 0, 0}, {1, 0}, 1.0);
  EXPECT_DOUBLE_EQ(fast.shift_fraction, 0.5);
  EXPECT_EQ(fast.robot.x, 50);
  EXPECT_EQ(fast.robot.y, 100);
  // The cap: at top speed still 0.5. Driving north moves the robot down the grid.
  const GridPlacement north = placeGrid(p, {3.01, -2.02, 1.57}, {0, 1}, 2.0);
  EXPECT_EQ(north.robot.x, 100);
  EXPECT_EQ(north.robot.y, 50);
  p.k_shift = 0.5;
  EXPECT_DOUBLE_EQ(placeGrid(p, {0, 0, 0}, {1, 0}, 1.0).shift_fraction, 0.25);
  // The origin lies on the world lattice of cells, so cells do not jitter between cycles.
  EXPECT_NEAR(std::remainder(north.origin.x(), 0.05), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(north.origin.y(), 0.05), 0.0, 1e-9);
}

TEST(GridBuilder, HitsMarkedAndCutOff) {
  Params p;
  p.grid_width_cells = p.grid_height_cells = 100;
  OccupancyGrid g(100, 100, 0.05, {-2.5, -2.5});
  std::vector<Hit> hits{{{1.0, 0.0}, 0}, {{-2.0, 0.0}, 0}};
  std::vector<EllipseInfo> ellipses;
  drawObstacles(p, {0, 0, p.l_sec_m, 0, 0}, {0, 0, 0}, hits, 1.5, g, &ellipses);
  EXPECT_EQ(ellipses.size(), 1u);  // the hit 2 m away is beyond the 1.5 m cut-off
  EXPECT_EQ(g.at(g.cellAt({1.0, 0.0})), kHit);
  EXPECT_EQ(g.at(g.cellAt({1.0 - 0.3, 0.0})), kOccupied);  // 0.254 + 0.05 along the heading
  EXPECT_EQ(g.at(g.cellAt({1.0 - 0.36, 0.0})), kFree);
  EXPECT_EQ(g.at(g.cellAt({-2.0, 0.0})), kFree);
}

}  // namespace
}  // namespace colav::core
