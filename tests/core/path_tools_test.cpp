#include "colav/core/path_tools.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "colav/core/grid_astar.hpp"
#include "colav/core/grid_lines.hpp"

namespace colav::core {
namespace {

OccupancyGrid centredGrid() { return OccupancyGrid(200, 200, 0.05, {-5.0, -5.0}); }

TEST(PathTools, FarTargetProjectsOntoTheBorder) {
  const OccupancyGrid g = centredGrid();
  bool inside = true;
  // Along the line from the robot to (100, 50): it leaves the inset box at x = 4.975.
  const Vec2 p = projectTarget(g, {0, 0}, {100, 50}, &inside);
  EXPECT_FALSE(inside);
  EXPECT_NEAR(p.x(), 4.975, 1e-12);
  EXPECT_NEAR(p.y(), 4.975 / 2, 1e-12);
  // From off-centre, towards a corner region.
  const Vec2 q = projectTarget(g, {1, 1}, {1, -100}, &inside);
  EXPECT_NEAR(q.x(), 1.0, 1e-12);
  EXPECT_NEAR(q.y(), -4.975, 1e-12);
  // A target far beyond any grid still projects exactly (no overflow).
  const Vec2 r = projectTarget(g, {0, 0}, {1e300, 1e300}, &inside);
  EXPECT_NEAR(r.x(), 4.975, 1e-9);
  EXPECT_NEAR(r.y(), 4.975, 1e-9);
  const Vec2 t = projectTarget(g, {0, 0}, {2, 3}, &inside);
  EXPECT_TRUE(inside);
  EXPECT_EQ(t, Vec2(2, 3));
}

TEST(PathTools, ReuseTrimsPassedPointsAndChecksFreeness) {
  OccupancyGrid g = centredGrid();
  Params p;
  std::vector<Vec2> path{{0, 0}, {1, 0}, {2, 0}, {3, 1}};
  // The robot moved on to (1.5, 0.05): the first two points are behind it.
  std::vector<Vec2> reused = path;
  ASSERT_EQ(reusePath(g, {1.5, 0.05}, {3, 1}, true, p, reused), ReuseVerdict::kReused);
  ASSERT_EQ(reused.size(), 3u);
  EXPECT_EQ(reused[0], Vec2(1.5, 0.05));
  EXPECT_EQ(reused[1], Vec2(2, 0));
  // Too far from the robot.
  reused = path;
  EXPECT_EQ(reusePath(g, {1.5, 1.0}, {3, 1}, true, p, reused), ReuseVerdict::kFarFromRobot);
  // A new obstacle on a segment.
  g.set(g.cellAt({2.5, 0.5}), kOccupied);
  reused = path;
  EXPECT_EQ(reusePath(g, {1.5, 0.0}, {3, 1}, true, p, reused), ReuseVerdict::kBlocked);
  // A target in the grid that moved away is a new target...
  OccupancyGrid open = centredGrid();
  reused = path;
  EXPECT_EQ(reusePath(open, {1.5, 0.0}, {4, 1}, true, p, reused), ReuseVerdict::kFarFromTarget);
  // ...but a far goal's projection, which moves with the robot, is re-attached where the line
  // from the path's end towards the goal crosses the border, when the way there is free...
  reused = path;
  ASSERT_EQ(reusePath(open, {1.5, 0.0}, {100, 1}, false, p, reused), ReuseVerdict::kReused);
  EXPECT_NEAR(reused.back().x(), 4.975, 1e-9);
  EXPECT_NEAR(reused.back().y(), 1.0, 0.01);
  // ...and not when it is blocked.
  for (int y = 0; y < 200; ++y) open.set(open.cellAt({3.5, 0.0}).x, y, kOccupied);
  reused = path;
  EXPECT_EQ(reusePath(open, {1.5, 0.0}, {100, 1}, false, p, reused), ReuseVerdict::kFarFromTarget);
}

TEST(PathTools, SmoothingCentresAWayPointInADoorway) {
  // A wall across x in cells 48..52 with a door in rows 45..55; the path runs along row 47.
  OccupancyGrid g(100, 100, 0.05);
  for (int y = 0; y < 100; ++y) {
    if (y >= 45 && y <= 55) continue;
    for (int x = 48; x <= 52; ++x) g.set(x, y, kOccupied);
  }
  std::vector<Vec2> path;
  for (int x = 30; x <= 70; ++x) path.push_back(g.center({x, 47}));
  thinPath(g, path, 4 * 0.05);
  smoothPath(g, 15, path);
  int in_door = 0;
  for (const Vec2& p : path) {
    const Cell c = g.cellAt(p);
    if (c.x >= 48 && c.x <= 52) {
      ++in_door;
      // The door's free rows 45..55 span y in [45, 56) cells: its middle is 50.5 cells.
      EXPECT_NEAR(p.y() / 0.05, 50.5, 0.5) << "x cell " << c.x;
    }
  }
  EXPECT_GE(in_door, 1);
  for (size_t i = 1; i < path.size(); ++i) EXPECT_TRUE(segmentFree(g, path[i - 1], path[i]));
}

TEST(PathTools, SmoothedPathsStayCollisionFreeOnRandomGrids) {
  std::mt19937 rng(7);
  GridAStar astar;
  std::vector<Cell> cells;
  std::vector<Vec2> path;
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    OccupancyGrid g(80, 80, 0.05);
    std::uniform_int_distribution<int> pos(0, 79), size(1, 8);
    for (int k = 0; k < 25; ++k) {  // random blocks
      const int x = pos(rng), y = pos(rng), w = size(rng), h = size(rng);
      for (int yy = y; yy < std::min(80, y + h); ++yy) {
        for (int xx = x; xx < std::min(80, x + w); ++xx) g.set(xx, yy, kOccupied);
      }
    }
    const Cell s{pos(rng), pos(rng)}, t{pos(rng), pos(rng)};
    if (!g.passable(s) || !g.passable(t)) continue;
    const AStarResult r = astar.search(g, s, t, Heuristic::kOctile, cells);
    if (!r.reached_goal || cells.size() < 3) continue;
    cellsToPoints(g, cells, path);
    thinPath(g, path, 0.05 * (1 + trial % 6));
    for (int round = 0; round < 3; ++round)
      smoothPath(g, 15, path);  // as reuse does, cycle on cycle
    ++checked;
    ASSERT_EQ(g.cellAt(path.front()), s);
    ASSERT_EQ(g.cellAt(path.back()), t);
    for (size_t i = 1; i < path.size(); ++i) {
      ASSERT_TRUE(segmentFree(g, path[i - 1], path[i])) << "trial " << trial << " segment " << i;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(PathTools, SupercoverTouchesBothCellsAtACorner) {
  OccupancyGrid g(10, 10, 1.0);
  g.set(1, 0, kOccupied);
  // The diagonal from (0,0) to (2,2) passes exactly through the corner shared with (1,0).
  EXPECT_FALSE(segmentFree(g, {0.5, 0.5}, {2.5, 2.5}));
  g.set(1, 0, kFree);
  EXPECT_TRUE(segmentFree(g, {0.5, 0.5}, {2.5, 2.5}));
  g.set(5, 5, kOccupied);
  EXPECT_NEAR(castRay(g, {0.5, 5.5}, {1, 0}, 100), 4.5, 1e-12);
  EXPECT_NEAR(castRay(g, {0.5, 5.5}, {-1, 0}, 100), 0.5, 1e-12);  // the border
}

}  // namespace
}  // namespace colav::core
