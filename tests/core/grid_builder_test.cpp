#include "colav/core/grid_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
