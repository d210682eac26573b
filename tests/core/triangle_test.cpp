#include "colav/core/triangle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "colav/core/grid_lines.hpp"

namespace colav::core {
namespace {

void block(OccupancyGrid& g, int x0, int x1, int y0, int y1) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) g.set(x, y, kOccupied);
  }
}

TEST(Triangle, CornersMeasuresAndAreaOnAKnownGrid) {
  OccupancyGrid g(100, 100, 0.05);
  block(g, 60, 70, 45, 55);  // x in [3.0, 3.55), y in [2.25, 2.8)
  const Vec2 robot{1.0, 2.5};
  const std::vector<Vec2> path{robot, {2.0, 3.5}};
  CollisionTriangle t;
  ASSERT_TRUE(buildTriangle(g, robot, 0.0, path, t));
  EXPECT_NEAR(t.hit_distance, 2.0, 1e-9);
  EXPECT_NEAR(t.d_c, 2.0, 1e-5);
  EXPECT_NEAR(t.collision.x(), 3.0, 1e-5);
  EXPECT_EQ(t.visible, Vec2(2.0, 3.5));
  EXPECT_NEAR(t.alpha, M_PI / 4, 1e-12);
  EXPECT_NEAR(t.d_p, 1.0, 1e-12);
  EXPECT_NEAR(t.d_w, std::sqrt(2.0), 1e-5);
  const Vec2 e1 = t.collision - t.robot, e2 = t.visible - t.robot;
  EXPECT_NEAR(0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x()), 1.0, 1e-5);  // area
  EXPECT_TRUE(triangleFree(g, t.robot, t.collision, t.visible));
}

TEST(Triangle, CollisionPointSlidesBackWhenAnObstacleSitsInside) {
  OccupancyGrid g(100, 100, 0.05);
  block(g, 60, 70, 45, 55);
  g.set(g.cellAt({2.3, 2.9}), kOccupied);  // inside the big triangle, not on its edges' cells
  const Vec2 robot{1.0, 2.5};
  const std::vector<Vec2> path{robot, {2.0, 3.5}};
  CollisionTriangle t;
  ASSERT_TRUE(buildTriangle(g, robot, 0.0, path, t));
  EXPECT_LT(t.d_c, 2.0);
  EXPECT_TRUE(triangleFree(g, t.robot, t.collision, t.visible));
  // Nearly the farthest: a quarter cell further is not free.
  EXPECT_FALSE(triangleFree(g, t.robot, t.robot + Vec2(t.d_c + 0.0126, 0), t.visible));
}

TEST(Triangle, VisiblePointIsTheLastBeforeTheFirstHidden) {
  OccupancyGrid g(100, 100, 0.05);
  block(g, 40, 42, 20, 60);  // a wall at x = 2.0 .. 2.15
  const Vec2 robot{1.0, 1.0};
  const std::vector<Vec2> path{robot, {1.5, 2.0}, {1.8, 3.2}, {2.5, 3.4}, {3.0, 1.0}};
  CollisionTriangle t;
  ASSERT_TRUE(buildTriangle(g, robot, M_PI / 2, path, t));
  EXPECT_EQ(t.visible_index, 2);
  EXPECT_GT(t.alpha, -M_PI / 2);
  EXPECT_LT(t.alpha, 0.0);  // to the right of a robot heading north
}

TEST(Triangle, EveryCellOfEveryTriangleIsFreeOnRandomGrids) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int built = 0;
  for (int trial = 0; trial < 400; ++trial) {
    OccupancyGrid g(80, 80, 0.05);
    for (int k = 0; k < 30; ++k) {
      const int x = static_cast<int>(u(rng) * 80), y = static_cast<int>(u(rng) * 80);
      block(g, x, std::min(79, x + 2), y, std::min(79, y + 2));
    }
    const Vec2 robot{0.5 + 3.0 * u(rng), 0.5 + 3.0 * u(rng)};
    if (!g.passable(g.cellAt(robot))) continue;
    std::vector<Vec2> path{robot};
    for (int k = 0; k < 4; ++k) path.push_back({0.2 + 3.6 * u(rng), 0.2 + 3.6 * u(rng)});
    CollisionTriangle t;
    ASSERT_TRUE(buildTriangle(g, robot, 2 * M_PI * u(rng), path, t));
    if (t.visible_index == 0) continue;
    ++built;
    // Independently of the rasteriser: dense samples of the triangle all lie on free cells.
    for (int i = 0; i <= 60; ++i) {
      for (int j = 0; j <= 60 - i; ++j) {
        const Vec2 p =
            t.robot + (t.collision - t.robot) * (i / 60.0) + (t.visible - t.robot) * (j / 60.0);
        ASSERT_TRUE(g.passable(g.cellAt(p))) << "trial " << trial;
      }
    }
    ASSERT_LE(t.d_c, t.hit_distance + 1e-9);
  }
  EXPECT_GT(built, 100);
}

}  // namespace
}  // namespace colav::core
