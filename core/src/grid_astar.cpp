#include "colav/core/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace colav::core {
namespace {
constexpr double kSqrt2 = 1.4142135623730951;

// A node goes before another when its f is smaller; on equal f, when it is nearer the goal.
inline bool before(double fa, float ha, double fb, float hb) {
  return fa < fb || (fa == fb && ha < hb);
}
}  // namespace

double gridHeuristic(Heuristic h, int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  if (h == Heuristic::kManhattan) return dx + dy;
  const int lo = std::min(dx, dy), hi = std::max(dx, dy);
  return (hi - lo) + kSqrt2 * lo;
}

void GridAStar::prepare(const OccupancyGrid& grid) {
  const int w = grid.width() + 2, h = grid.height() + 2;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (w != width_ || h != height_) {
    width_ = w;
    height_ = h;
    passable_.assign(n, 0);
    cells_.assign(n, CellData{});
    generation_ = 0;
    heap_.reserve(2 * n);  // lazy deletion pushes a cell more than once; rarely over twice
    fast_.reserve(n);
  }
  if (++generation_ >= (1u << 31)) {  // the stamps 2g and 2g+1 would wrap: start over
    for (CellData& c : cells_) c.state = 0;
    generation_ = 1;
  }
  // Locals, so that the compiler knows the stores cannot change them and vectorises the copy.
  const std::uint8_t* src = grid.data();
  const int gw = grid.width(), gh = grid.height();
  std::uint8_t* pass = passable_.data();
  for (int y = 0; y < gh; ++y) {
    std::uint8_t* __restrict dst = pass + static_cast<size_t>(y + 1) * w + 1;
    const std::uint8_t* __restrict row = src + static_cast<size_t>(y) * gw;
    for (int x = 0; x < gw; ++x) dst[x] = row[x] < kOccupied ? 1 : 0;
  }
  heap_.clear();
}

// A 4-ary heap: half the depth of a binary one, and the four children share a cache line.
void GridAStar::push(Node n) {
  heap_.push_back(n);
  size_t i = heap_.size() - 1;
  while (i > 0) {
    const size_t p = (i - 1) / 4;
    if (!before(n.f, n.h, heap_[p].f, heap_[p].h)) break;
    heap_[i] = heap_[p];
    i = p;
  }
  heap_[i] = n;
}

GridAStar::Node GridAStar::pop() {
  const Node top = heap_.front();
  const Node last = heap_.back();
  heap_.pop_back();
  const size_t n = heap_.size();
  if (n == 0) return top;
  size_t i = 0;
  while (true) {
    const size_t first = 4 * i + 1;
    if (first >= n) break;
    size_t c = first;
    const size_t end = std::min(first + 4, n);
    for (size_t k = first + 1; k < end; ++k) {
      if (before(heap_[k].f, heap_[k].h, heap_[c].f, heap_[c].h)) c = k;
    }
    if (!before(heap_[c].f, heap_[c].h, last.f, last.h)) break;
    heap_[i] = heap_[c];
    i = c;
  }
  heap_[i] = last;
  return top;
}

AStarResult GridAStar::search(const OccupancyGrid& grid, Cell start, Cell goal,
                              Heuristic heuristic, std::vector<Cell>& path) {
  AStarResult result;
  path.clear();
  if (!grid.contains(start) || grid.width() == 0) return result;
  prepare(grid);
  const int w = width_;
  auto padded = [w](Cell c) { return (c.y + 1) * w + (c.x + 1); };
  const int s = padded(start);
  const bool goal_inside = grid.contains(goal);
  const int t = goal_inside ? padded(goal) : -1;
  const int gx = goal.x + 1, gy = goal.y + 1;
  auto h_at = [&](int x, int y) { return gridHeuristic(heuristic, x - gx, y - gy); };
  const std::uint32_t open = 2 * generation_, closed = open + 1;

  // The start is a passable cell for this search wherever the robot stands.
  const std::uint8_t start_passable = passable_[s];
  passable_[s] = 1;

  CellData* cell = cells_.data();
  cell[s] = {0.0, -1, open};
  const double hs = h_at(start.x + 1, start.y + 1);
  push({hs, static_cast<float>(hs), s});
  // The reachable cell nearest the goal, for when the goal cannot be reached.
  auto dist2 = [&](int x, int y) {
    const std::int64_t dx = x - gx, dy = y - gy;
    return dx * dx + dy * dy;
  };
  int best = s;
  std::int64_t best_dist = dist2(start.x + 1, start.y + 1);
  double best_g = 0.0;

  constexpr int kDx[8] = {1, -1, 0, 0, 1, -1, 1, -1};
  constexpr int kDy[8] = {0, 0, 1, -1, 1, 1, -1, -1};
  const int off[8] = {1, -1, w, -w, w + 1, w - 1, -w + 1, -w - 1};
  const std::uint8_t* pass = passable_.data();
  const int hp = height_;
  bool exited = false;
  // Successors whose f equals that of the node just expanded (the usual case moving towards the
  // goal) would come off the heap next anyway: they wait on a stack instead, sparing the heap.
  // Among nodes of equal f the order does not change the optimal cost.
  fast_.clear();
  while (!fast_.empty() || !heap_.empty()) {
    Node n;
    if (!fast_.empty()) {
      n = fast_.back();
      fast_.pop_back();
    } else {
      n = pop();
    }
    if (n.index < 0) {  // the way out of the grid towards a goal outside it: done
      best = -n.index - 2;
      exited = true;
      result.reached_goal = true;
      break;
    }
    const int u = n.index;
    if (cell[u].state == closed) continue;
    cell[u].state = closed;
    ++result.expansions;
    if (u == t) {
      best = u;
      result.reached_goal = true;
      break;
    }
    const int uy = u / w, ux = u - uy * w;
    const double gu = cell[u].g;
    const std::int64_t dist = dist2(ux, uy);
    if (dist < best_dist || (dist == best_dist && gu < best_g)) {
      best = u;
      best_dist = dist;
      best_g = gu;
    }
    if (!goal_inside && (ux == 1 || uy == 1 || ux == w - 2 || uy == hp - 2)) {
      // A border cell: leaving the grid here costs the rest of the way, measured with the
      // heuristic's own metric (so it stays admissible and consistent).
      push({gu + h_at(ux, uy), 0.0f, -u - 2});
    }
    const bool e = pass[u + 1], west = pass[u - 1], north = pass[u + w], south = pass[u - w];
    const bool ok[8] = {e,
                        west,
                        north,
                        south,
                        north && e && pass[u + w + 1],
                        north && west && pass[u + w - 1],
                        south && e && pass[u - w + 1],
                        south && west && pass[u - w - 1]};
    for (int k = 0; k < 8; ++k) {
      if (!ok[k]) continue;
      const int v = u + off[k];
      CellData& cv = cell[v];
      if (cv.state == closed) continue;
      const double gv = gu + (k < 4 ? 1.0 : kSqrt2);
      if (cv.state == open && cv.g <= gv) continue;
      cv = {gv, u, open};
      const double hv = h_at(ux + kDx[k], uy + kDy[k]);
      const double fv = gv + hv;
      if (fv <= n.f) {
        fast_.push_back({fv, static_cast<float>(hv), v});
      } else {
        push({fv, static_cast<float>(hv), v});
      }
    }
  }
  passable_[s] = start_passable;

  result.found = true;
  result.cost = cells_[best].g;
  result.left_grid = exited;
  result.total = exited ? result.cost + h_at(best % w, best / w) : result.cost;
  for (int v = best; v != -1; v = cells_[v].parent) path.push_back({v % w - 1, v / w - 1});
  std::reverse(path.begin(), path.end());
  result.end = path.back();
  return result;
}

}  // namespace colav::core
