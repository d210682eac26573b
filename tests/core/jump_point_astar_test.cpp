#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "colav/core/grid_astar.hpp"
#include "colav/core/jump_point_search.hpp"

namespace colav::core {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

// Random grids of three kinds: scattered cells, walls with gaps (long runs and many forced
// turns, like rooms), and both.
OccupancyGrid randomGrid(std::mt19937& rng, int kind) {
  const int w = 12 + static_cast<int>(rng() % 60), h = 12 + static_cast<int>(rng() % 60);
  OccupancyGrid g(w, h, 0.05);
  const double density = kind == 1 ? 0.0 : 0.02 + 0.3 * static_cast<double>(rng() % 8) / 7.0;
  std::bernoulli_distribution blocked(density);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) g.set(x, y, blocked(rng) ? kOccupied : kFree);
  }
  if (kind >= 1) {
    const int walls = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < walls; ++k) {
      const bool vertical = rng() % 2 == 0;
      const int at = static_cast<int>(rng() % static_cast<unsigned>(vertical ? w : h));
      const int len = vertical ? h : w;
      const int from = static_cast<int>(rng() % static_cast<unsigned>(len));
      const int to = from + static_cast<int>(rng() % static_cast<unsigned>(len));
      const int gap = static_cast<int>(rng() % static_cast<unsigned>(len));
      for (int i = from; i < std::min(to, len); ++i) {
        if (std::abs(i - gap) <= static_cast<int>(rng() % 2)) continue;
        vertical ? g.set(at, i, kOccupied) : g.set(i, at, kOccupied);
      }
    }
  }
  return g;
}

Cell randomCell(std::mt19937& rng, const OccupancyGrid& g) {
  return {static_cast<int>(rng() % static_cast<unsigned>(g.width())),
          static_cast<int>(rng() % static_cast<unsigned>(g.height()))};
}

// A goal outside the grid: beside an edge or off a corner, near or far.
Cell outsideCell(std::mt19937& rng, const OccupancyGrid& g) {
  const int far = 1 + static_cast<int>(rng() % 30);
  const Cell c = randomCell(rng, g);
  switch (rng() % 6) {
    case 0: return {-far, c.y};
    case 1: return {g.width() - 1 + far, c.y};
    case 2: return {c.x, -far};
    case 3: return {c.x, g.height() - 1 + far};
    case 4: return {-far, -static_cast<int>(rng() % 20) - 1};
    default: return {g.width() + far, g.height() + static_cast<int>(rng() % 20)};
  }
}

// The path is 8-connected, through passable cells (the start aside), cuts no corner and is
// `cost` long; it starts at the start.
void expectValidPath(const OccupancyGrid& g, const std::vector<Cell>& path, Cell start,
                     double cost, int trial) {
  ASSERT_FALSE(path.empty()) << "trial " << trial;
  EXPECT_EQ(path.front(), start) << "trial " << trial;
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) {
    const int dx = path[i].x - path[i - 1].x, dy = path[i].y - path[i - 1].y;
    ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx || dy)) << "trial " << trial;
    ASSERT_TRUE(g.passable(path[i])) << "through an obstacle, trial " << trial;
    if (dx && dy) {
      ASSERT_TRUE(g.passable(path[i - 1].x + dx, path[i - 1].y) &&
                  g.passable(path[i - 1].x, path[i - 1].y + dy))
          << "cuts a corner, trial " << trial;
      length += kSqrt2;
    } else {
      length += 1.0;
    }
  }
  EXPECT_NEAR(length, cost, 1e-9) << "trial " << trial;
}

// What must be the same as GridAStar's: whether and how the search ended and the optimal cost.
// Where the goal cannot be reached, the search is GridAStar's: the same cell and path too.
void expectSameAnswer(const AStarResult& jps, const AStarResult& astar,
                      const std::vector<Cell>& jps_path, const std::vector<Cell>& astar_path,
                      int trial) {
  EXPECT_EQ(jps.found, astar.found) << "trial " << trial;
  EXPECT_EQ(jps.reached_goal, astar.reached_goal) << "trial " << trial;
  EXPECT_EQ(jps.left_grid, astar.left_grid) << "trial " << trial;
  EXPECT_EQ(jps.gave_up, astar.gave_up) << "trial " << trial;
  if (jps.gave_up) return;  // the path then ends at the nearest cell each has expanded
  EXPECT_NEAR(jps.total, astar.total, 1e-9) << "trial " << trial;
  // Out of the grid, ways out of the same total may leave by border cells of different cost.
  if (!jps.left_grid) {
    EXPECT_NEAR(jps.cost, astar.cost, 1e-9) << "trial " << trial;
  }
  if (jps.reached_goal) {
    if (!jps.left_grid) {
      EXPECT_EQ(jps.end, astar.end) << "trial " << trial;
    }
  } else {
    EXPECT_EQ(jps.end, astar.end) << "trial " << trial;
    EXPECT_EQ(jps_path, astar_path) << "trial " << trial;
  }
}

TEST(JumpPointSearch, FindsGridAStarsOptimalCostOnRandomGrids) {
  std::mt19937 rng(19);
  JumpPointSearch jps;
  GridAStar astar;
  std::vector<Cell> jps_path, astar_path;
  int reached = 0, unreachable = 0, outside = 0, blocked_start = 0;
  long jps_expansions = 0, astar_expansions = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    OccupancyGrid g = randomGrid(rng, trial % 3);
    const Cell s = randomCell(rng, g);
    const bool goal_outside = trial % 4 == 1;
    const Cell t = goal_outside ? outsideCell(rng, g) : randomCell(rng, g);
    g.set(s, trial % 5 == 0 ? kOccupied : kFree);  // the robot may stand on an obstacle
    if (!goal_outside && trial % 7 != 0) g.set(t, kFree);
    blocked_start += !g.passable(s);
    const AStarResult a = astar.search(g, s, t, Heuristic::kOctile, astar_path);
    const AStarResult j = jps.search(g, s, t, Heuristic::kOctile, jps_path);
    expectSameAnswer(j, a, jps_path, astar_path, trial);
    expectValidPath(g, jps_path, s, j.cost, trial);
    if (j.reached_goal && !j.left_grid) {
      EXPECT_EQ(jps_path.back(), t) << "trial " << trial;
    }
    if (j.left_grid) {
      const Cell b = jps_path.back();
      EXPECT_TRUE(b.x == 0 || b.y == 0 || b.x == g.width() - 1 || b.y == g.height() - 1);
      EXPECT_NEAR(j.total, j.cost + gridHeuristic(Heuristic::kOctile, t.x - b.x, t.y - b.y),
                  1e-9);
    }
    reached += a.reached_goal;
    unreachable += !a.reached_goal;
    outside += a.left_grid;
    if (a.reached_goal && !a.left_grid) {
      jps_expansions += j.expansions;
      astar_expansions += a.expansions;
    }
  }
  EXPECT_GT(reached, 900);
  EXPECT_GT(unreachable, 50);
  EXPECT_GT(outside, 250);
  EXPECT_GT(blocked_start, 100);
  // Jump points are a small share of the cells A* expands (on the way to a goal in the grid).
  EXPECT_LT(jps_expansions * 2, astar_expansions);
}

TEST(JumpPointSearch, ABoundAndResumeGiveGridAStarsAnswers) {
  std::mt19937 rng(23);
  JumpPointSearch jps, other;
  GridAStar astar;
  std::vector<Cell> jps_path, astar_path, whole_path, other_path;
  int gave_up = 0, resumed = 0, unreachable = 0, outside = 0;
  for (int trial = 0; trial < 600; ++trial) {
    OccupancyGrid g = randomGrid(rng, trial % 3);
    const Cell s = randomCell(rng, g);
    const bool goal_outside = trial % 3 == 1;
    const Cell t = goal_outside ? outsideCell(rng, g) : randomCell(rng, g);
    g.set(s, trial % 5 == 0 ? kOccupied : kFree);
    if (!goal_outside && trial % 6 != 0) g.set(t, kFree);
    const AStarResult whole = astar.search(g, s, t, Heuristic::kOctile, whole_path);
    unreachable += !whole.reached_goal;
    outside += whole.left_grid;
    // Bounds below, at and above the optimal total (the planner's bounds carry a small eps).
    const double bounds[3] = {std::max(0.0, whole.total - 0.5 - (rng() % 20)),
                              whole.total + 1e-6, whole.total + 5.0};
    for (const double bound : bounds) {
      const AStarResult a = astar.search(g, s, t, Heuristic::kOctile, astar_path, bound);
      const AStarResult j = jps.search(g, s, t, Heuristic::kOctile, jps_path, bound);
      expectSameAnswer(j, a, jps_path, astar_path, trial);
      expectValidPath(g, jps_path, s, j.cost, trial);
      gave_up += j.gave_up;
    }
    // Rising bounds, resumed, while another instance searches another grid in between (as the
    // planner's two searches take turns): the answer of one search with the last bound.
    double bound = 1.0;
    AStarResult j = jps.search(g, s, t, Heuristic::kOctile, jps_path, bound);
    while (j.gave_up) {
      ++resumed;
      EXPECT_FALSE(j.reached_goal) << "trial " << trial;
      expectValidPath(g, jps_path, s, j.cost, trial);
      const OccupancyGrid between = randomGrid(rng, 0);
      (void)other.search(between, {0, 0}, {between.width() - 1, between.height() - 1},
                         Heuristic::kOctile, other_path, 10.0);
      bound += 0.5 + static_cast<double>(rng() % 7);
      j = jps.resume(jps_path, bound);
    }
    const AStarResult a = astar.search(g, s, t, Heuristic::kOctile, astar_path, bound);
    expectSameAnswer(j, a, jps_path, astar_path, trial);
    expectValidPath(g, jps_path, s, j.cost, trial);
    EXPECT_FALSE(jps.resume(jps_path).found);  // it has ended: nothing to go on with
    EXPECT_TRUE(jps_path.empty());
  }
  EXPECT_GT(gave_up, 400);
  EXPECT_GT(resumed, 1000);
  EXPECT_GT(unreachable, 30);
  EXPECT_GT(outside, 100);
}

TEST(JumpPointSearch, ManhattanIsGridAStarsSearch) {
  std::mt19937 rng(5);
  JumpPointSearch jps;
  GridAStar astar;
  std::vector<Cell> jps_path, astar_path;
  for (int trial = 0; trial < 100; ++trial) {
    OccupancyGrid g = randomGrid(rng, trial % 3);
    const Cell s = randomCell(rng, g), t = randomCell(rng, g);
    const AStarResult a = astar.search(g, s, t, Heuristic::kManhattan, astar_path);
    const AStarResult j = jps.search(g, s, t, Heuristic::kManhattan, jps_path);
    EXPECT_EQ(j.cost, a.cost) << "trial " << trial;
    EXPECT_EQ(j.expansions, a.expansions) << "trial " << trial;
    EXPECT_EQ(jps_path, astar_path) << "trial " << trial;
  }
}

TEST(JumpPointSearch, AnOpenRoomTakesAFewJumpPoints) {
  OccupancyGrid g(200, 200, 0.05);
  for (int y = 20; y < 180; ++y) g.set(100, y, kOccupied);  // a wall to go round
  JumpPointSearch jps;
  GridAStar astar;
  std::vector<Cell> path;
  const AStarResult a = astar.search(g, {90, 100}, {110, 100}, Heuristic::kOctile, path);
  const AStarResult j = jps.search(g, {90, 100}, {110, 100}, Heuristic::kOctile, path);
  EXPECT_TRUE(j.reached_goal);
  EXPECT_NEAR(j.cost, a.cost, 1e-9);
  EXPECT_EQ(path.back(), (Cell{110, 100}));
  EXPECT_LT(j.expansions * 20, a.expansions);
}

}  // namespace
}  // namespace colav::core
