// Once warm, the hot path allocates nothing: a global operator new that counts while armed.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "colav/core/grid_astar.hpp"
#include "colav/core/jump_point_search.hpp"
#include "colav/core/planner.hpp"
#include "fixtures/synthetic_world.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
}  // namespace

// Every replaceable form, so that no allocation escapes the count and every pair matches.
namespace {
void* counted(std::size_t n) noexcept {
  if (g_armed.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
}  // namespace
void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace colav::core {
namespace {

struct Counting {
  Counting() {
    g_allocations = 0;
    g_armed = true;
  }
  ~Counting() { g_armed = false; }
  long count() const { return g_allocations.load(); }
};

TEST(Allocation, WarmAStarAllocatesNothing) {
  OccupancyGrid g(200, 200, 0.05);
  for (int y = 20; y < 180; ++y) g.set(100, y, kOccupied);
  GridAStar astar;
  std::vector<Cell> path;
  path.reserve(1000);
  (void)astar.search(g, {10, 100}, {190, 100}, Heuristic::kOctile, path);  // warm-up
  Counting counting;
  for (int k = 0; k < 20; ++k) {
    (void)astar.search(g, {10, 100 + k}, {190, 100 - k}, Heuristic::kOctile, path);
    (void)astar.search(g, {10, 100}, {250, 100}, Heuristic::kOctile, path);  // goal outside
  }
  EXPECT_EQ(counting.count(), 0);
}

// The planner's search (JumpPointSearch), warmed by one search that jump points answer: the
// searches that fall back on plain A* (an unreachable goal, a bound reached between jump points)
// allocate nothing either, nor do a way out of the grid, a bound and a resume.
TEST(Allocation, WarmJumpPointSearchAllocatesNothing) {
  OccupancyGrid g(200, 200, 0.05);
  for (int y = 20; y < 180; ++y) g.set(100, y, kOccupied);
  for (int y = 0; y < 200; ++y) g.set(150, y, kOccupied);  // cuts off the right of the grid
  JumpPointSearch jps;
  std::vector<Cell> path;
  path.reserve(1000);
  (void)jps.search(g, {10, 100}, {140, 100}, Heuristic::kOctile, path);  // warm-up
  Counting counting;
  int fell_back = 0;
  for (int k = 0; k < 20; ++k) {
    (void)jps.search(g, {10, 100 + k}, {140, 100 - k}, Heuristic::kOctile, path);
    (void)jps.search(g, {10, 100}, {100, -50}, Heuristic::kOctile, path);  // goal outside
    const AStarResult cut = jps.search(g, {10, 100}, {190, 100 - k}, Heuristic::kOctile, path);
    fell_back += !cut.reached_goal;
    double bound = 50.0;
    AStarResult r = jps.search(g, {10, 100}, {140, 100}, Heuristic::kOctile, path, bound);
    while (r.gave_up) r = jps.resume(path, bound += 20.0);
  }
  EXPECT_EQ(counting.count(), 0);
  EXPECT_EQ(fell_back, 20);
}

TEST(Allocation, WarmPlannerCycleAllocatesNothing) {
  test::SyntheticWorld w;
  w.addWall({-2, -1.5}, {30, -1.5});
  w.addWall({-2, 1.5}, {30, 1.5});
  w.circles.push_back({{4.0, 0.3}, 0.2});
  Planner planner;
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  const Target target{{20, 0, 0}, false};
  auto run = [&](double t0, bool counted) {
    Pose2 pose{0, 0, 0};
    Velocity vel;
    long before = g_allocations.load();
    g_armed = counted;
    for (int k = 0; k < 40; ++k) {
      g_armed = false;
      w.scan(pose, scan);  // the world's laser is not the planner's business
      g_armed = counted;
      const StepResult& r = planner.step(t0 + 0.1 * k, scan, pose, vel, target);
      vel = r.command;
      pose = integrate(pose, vel, 0.1);
    }
    g_armed = false;
    return g_allocations.load() - before;
  };
  run(0.0, false);   // warm-up: buffers grow to their working size
  run(10.0, false);
  g_allocations = 0;
  EXPECT_EQ(run(20.0, true), 0);
}

}  // namespace
}  // namespace colav::core
