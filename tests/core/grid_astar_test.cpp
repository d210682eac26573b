#include "colav/core/grid_astar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <random>

namespace colav::core {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

// Plain Dijkstra with the same moves, as an independent reference: cost and step counts.
struct Reference {
  double cost = -1;
  int straight = 0, diagonal = 0;
};
Reference dijkstra(const OccupancyGrid& g, Cell s, Cell t) {
  const int n = g.size();
  std::vector<double> dist(n, 1e300);
  std::vector<int> st(n, 0), dg(n, 0);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[g.index(s)] = 0;
  q.push({0, g.index(s)});
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (d > dist[u]) continue;
    const Cell c = g.cellOf(u);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const Cell v{c.x + dx, c.y + dy};
        if (!g.passable(v)) continue;
        if (dx && dy && (!g.passable(c.x + dx, c.y) || !g.passable(c.x, c.y + dy))) continue;
        const double nd = d + (dx && dy ? kSqrt2 : 1.0);
        if (nd < dist[g.index(v)] - 1e-12) {
          dist[g.index(v)] = nd;
          st[g.index(v)] = st[u] + !(dx && dy);
          dg[g.index(v)] = dg[u] + (dx && dy);
          q.push({nd, g.index(v)});
        }
      }
    }
  }
  Reference r;
  if (dist[g.index(t)] < 1e299) r = {dist[g.index(t)], st[g.index(t)], dg[g.index(t)]};
  return r;
}

OccupancyGrid randomGrid(std::mt19937& rng, int w, int h, double density) {
  OccupancyGrid g(w, h, 0.05);
  std::bernoulli_distribution blocked(density);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) g.set(x, y, blocked(rng) ? kOccupied : kFree);
  }
  return g;
}

TEST(GridAStar, StraightAndDiagonalCosts) {
  OccupancyGrid g(50, 50, 0.05);
  GridAStar astar;
  std::vector<Cell> path;
  AStarResult r = astar.search(g, {5, 5}, {25, 5}, Heuristic::kOctile, path);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_DOUBLE_EQ(r.cost, 20.0);
  EXPECT_EQ(path.size(), 21u);
  r = astar.search(g, {5, 5}, {25, 15}, Heuristic::kOctile, path);
  EXPECT_NEAR(r.cost, 10 + 10 * kSqrt2, 1e-12);
}

TEST(GridAStar, NeverCutsACorner) {
  // Two blocked cells touching at a corner: the diagonal between them is closed.
  OccupancyGrid g(5, 5, 0.05);
  for (int x = 0; x < 5; ++x) {
    for (int y = 0; y < 5; ++y) g.set(x, y, kOccupied);
  }
  g.set(1, 1, kFree);
  g.set(2, 2, kFree);
  GridAStar astar;
  std::vector<Cell> path;
  AStarResult r = astar.search(g, {1, 1}, {2, 2}, Heuristic::kOctile, path);
  EXPECT_FALSE(r.reached_goal);
  g.set(2, 1, kFree);
  r = astar.search(g, {1, 1}, {2, 2}, Heuristic::kOctile, path);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_DOUBLE_EQ(r.cost, 2.0);  // around the corner, not sqrt(2) through it
}

TEST(GridAStar, UnreachableGoalLeadsToTheNearestReachableCell) {
  OccupancyGrid g(30, 30, 0.05);
  for (int y = 0; y < 30; ++y) g.set(20, y, kOccupied);  // a wall across the grid
  GridAStar astar;
  std::vector<Cell> path;
  const AStarResult r = astar.search(g, {5, 5}, {25, 12}, Heuristic::kOctile, path);
  EXPECT_TRUE(r.found);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_EQ(r.end, (Cell{19, 12}));
  EXPECT_EQ(path.back(), (Cell{19, 12}));
}

TEST(GridAStar, LeavesAnOccupiedStart) {
  OccupancyGrid g(10, 10, 0.05);
  g.set(2, 2, kOccupied);
  GridAStar astar;
  std::vector<Cell> path;
  const AStarResult r = astar.search(g, {2, 2}, {7, 2}, Heuristic::kOctile, path);
  EXPECT_TRUE(r.reached_goal);
  EXPECT_DOUBLE_EQ(r.cost, 5.0);
  EXPECT_EQ(g.at(2, 2), kOccupied);  // the grid is untouched
}

// The bound that the planner's narrow-passage retry uses: a way within it is found exactly as
// without it (the same path), and without one the search gives up having expanded less.
TEST(GridAStar, ABoundGivesUpOnlyWhenNoWayWithinItIsLeft) {
  std::mt19937 rng(7);
  GridAStar astar;
  std::vector<Cell> free_path, bounded_path;
  int checked = 0, outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 40), h = 20 + static_cast<int>(rng() % 40);
    OccupancyGrid g = randomGrid(rng, w, h, 0.1 + 0.25 * (trial % 5) / 4.0);
    const Cell s{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    // Every fourth goal lies outside the grid: then the bound is on the total.
    const Cell t = trial % 4 == 0 ? Cell{w + 5, static_cast<int>(rng() % h)}
                                  : Cell{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    g.set(s, kFree);
    if (g.contains(t)) g.set(t, kFree);
    const AStarResult r = astar.search(g, s, t, Heuristic::kOctile, free_path);
    if (!r.reached_goal || r.total < 2.0) continue;
    ++checked;
    outside += r.left_grid;
    EXPECT_FALSE(r.gave_up);
    const AStarResult within =
        astar.search(g, s, t, Heuristic::kOctile, bounded_path, r.total + 1e-9);
    EXPECT_TRUE(within.reached_goal) << "trial " << trial;
    EXPECT_FALSE(within.gave_up) << "trial " << trial;
    EXPECT_EQ(within.total, r.total) << "trial " << trial;
    EXPECT_EQ(within.expansions, r.expansions) << "trial " << trial;
    EXPECT_EQ(bounded_path, free_path) << "trial " << trial;
    const AStarResult short_of =
        astar.search(g, s, t, Heuristic::kOctile, bounded_path, r.total - 0.5);
    EXPECT_FALSE(short_of.reached_goal) << "trial " << trial;
    EXPECT_TRUE(short_of.gave_up) << "trial " << trial;
    EXPECT_LE(short_of.expansions, r.expansions) << "trial " << trial;
    ASSERT_FALSE(bounded_path.empty());
    EXPECT_EQ(bounded_path.front(), s);
    // Manhattan is not consistent: no bound is applied to it.
    const AStarResult m = astar.search(g, s, t, Heuristic::kManhattan, free_path);
    const AStarResult mb = astar.search(g, s, t, Heuristic::kManhattan, bounded_path, 0.0);
    EXPECT_EQ(mb.reached_goal, m.reached_goal);
    EXPECT_FALSE(mb.gave_up);
  }
  EXPECT_GT(checked, 60);
  EXPECT_GT(outside, 10);
}

TEST(GridAStar, AResumedSearchGoesOnAsOneSearchWithTheLastBound) {
  std::mt19937 rng(11);
  GridAStar astar, other;
  std::vector<Cell> whole_path, path, other_path;
  int resumed = 0, unreachable = 0, outside = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 40), h = 20 + static_cast<int>(rng() % 40);
    OccupancyGrid g = randomGrid(rng, w, h, 0.1 + 0.3 * (trial % 5) / 4.0);
    const Cell s{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    const Cell t = trial % 4 == 0 ? Cell{-4, static_cast<int>(rng() % h)}
                                  : Cell{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    g.set(s, kFree);
    if (g.contains(t)) g.set(t, kFree);
    const AStarResult whole = astar.search(g, s, t, Heuristic::kOctile, whole_path);
    // The same search given bounds that rise in steps, while another instance searches a
    // different grid in between (as the planner's two searches take turns).
    AStarResult r = astar.search(g, s, t, Heuristic::kOctile, path, 1.0);
    double bound = 1.0;
    while (r.gave_up) {
      ++resumed;
      EXPECT_FALSE(r.reached_goal) << "trial " << trial;
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), s);
      (void)other.search(randomGrid(rng, h, w, 0.2), {0, 0}, {h - 1, w - 1}, Heuristic::kOctile,
                         other_path, 10.0);
      bound += 0.5 + static_cast<double>(rng() % 7);
      r = astar.resume(path, bound);
    }
    unreachable += !whole.reached_goal;
    outside += whole.left_grid;
    EXPECT_EQ(r.reached_goal, whole.reached_goal) << "trial " << trial;
    EXPECT_EQ(r.left_grid, whole.left_grid) << "trial " << trial;
    EXPECT_EQ(r.total, whole.total) << "trial " << trial;
    EXPECT_EQ(r.cost, whole.cost) << "trial " << trial;
    EXPECT_EQ(r.expansions, whole.expansions) << "trial " << trial;
    EXPECT_EQ(path, whole_path) << "trial " << trial;
    // Once it has ended (or after a new search), there is nothing to go on with.
    EXPECT_FALSE(astar.resume(path).found);
    EXPECT_TRUE(path.empty());
  }
  EXPECT_GT(resumed, 200);
  EXPECT_GT(unreachable, 10);
  EXPECT_GT(outside, 10);
}

TEST(GridAStar, RandomGridsMatchDijkstraAndStayConnectedAndFree) {
  std::mt19937 rng(42);
  GridAStar astar;
  std::vector<Cell> path;
  int solved = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 20 + static_cast<int>(rng() % 40), h = 20 + static_cast<int>(rng() % 40);
    OccupancyGrid g = randomGrid(rng, w, h, 0.05 + 0.3 * (trial % 7) / 6.0);
    const Cell s{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    const Cell t{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    g.set(s, kFree);
    g.set(t, kFree);
    const Reference ref = dijkstra(g, s, t);
    const AStarResult r = astar.search(g, s, t, Heuristic::kOctile, path);
    ASSERT_EQ(r.reached_goal, ref.cost >= 0) << "trial " << trial;
    if (!r.reached_goal) continue;
    ++solved;
    EXPECT_NEAR(r.cost, ref.cost, 1e-9) << "trial " << trial;
    int straight = 0, diagonal = 0;
    ASSERT_EQ(path.front(), s);
    ASSERT_EQ(path.back(), t);
    for (size_t i = 1; i < path.size(); ++i) {
      const int dx = path[i].x - path[i - 1].x, dy = path[i].y - path[i - 1].y;
      ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx || dy)) << "not connected";
      ASSERT_TRUE(g.passable(path[i])) << "through an obstacle";
      if (dx && dy) {
        ASSERT_TRUE(g.passable(path[i - 1].x + dx, path[i - 1].y) &&
                    g.passable(path[i - 1].x, path[i - 1].y + dy))
            << "cuts a corner";
        ++diagonal;
      } else {
        ++straight;
      }
    }
    EXPECT_EQ(straight, ref.straight) << "trial " << trial;
    EXPECT_EQ(diagonal, ref.diagonal) << "trial " << trial;

    // Manhattan (the seed's) is not admissible: a valid path, never shorter than optimal.
    const AStarResult m = astar.search(g, s, t, Heuristic::kManhattan, path);
    EXPECT_TRUE(m.reached_goal);
    EXPECT_GE(m.cost, ref.cost - 1e-9);
  }
  EXPECT_GT(solved, 150);
}

}  // namespace
}  // namespace colav::core
