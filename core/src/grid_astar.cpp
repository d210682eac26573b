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
    g_.assign(n, 0.0);
    parent_.assign(n, -1);
    state_.assign(n, 0);
    generation_ = 0;
    heap_.reserve(2 * n);  // lazy deletion pushes a cell more than once; rarely over twice
  }
  if (++generation_ >= (1u << 31)) {  // the stamps 2g and 2g+1 would wrap: start over
    std::fill(state_.begin(), state_.end(), 0);
    generation_ = 1;
  }
  const std::uint8_t* src = grid.data();
  for (int y = 0; y < grid.height(); ++y) {
    std::uint8_t* dst = &passable_[static_cast<size_t>(y + 1) * w + 1];
    const std::uint8_t* row = src + static_cast<size_t>(y) * grid.width();
    for (int x = 0; x < grid.width(); ++x) dst[x] = row[x] < kOccupied ? 1 : 0;
  }
  heap_.clear();
}

void GridAStar::push(Node n) {
  heap_.push_back(n);
  size_t i = heap_.size() - 1;
  while (i > 0) {
    const size_t p = (i - 1) / 2;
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
    size_t c = 2 * i + 1;
    if (c >= n) break;
    if (c + 1 < n && before(heap_[c + 1].f, heap_[c + 1].h, heap_[c].f, heap_[c].h)) ++c;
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

  g_[s] = 0.0;
  parent_[s] = -1;
  state_[s] = open;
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
  std::uint32_t* state = state_.data();
  double* g = g_.data();
  const int hp = height_;
  bool exited = false;
  while (!heap_.empty()) {
    const Node n = pop();
    if (n.index < 0) {  // the way out of the grid towards a goal outside it: done
      best = -n.index - 2;
      exited = true;
      result.reached_goal = true;
      break;
    }
    const int u = n.index;
    if (state[u] == closed) continue;
    state[u] = closed;
    ++result.expansions;
    if (u == t) {
      best = u;
      result.reached_goal = true;
      break;
    }
    const int uy = u / w, ux = u - uy * w;
    const double gu = g[u];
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
      const std::uint32_t sv = state[v];
      if (sv == closed) continue;
      const double gv = gu + (k < 4 ? 1.0 : kSqrt2);
      if (sv == open && g[v] <= gv) continue;
      state[v] = open;
      g[v] = gv;
      parent_[v] = u;
      const double hv = h_at(ux + kDx[k], uy + kDy[k]);
      push({gv + hv, static_cast<float>(hv), v});
    }
  }
  passable_[s] = start_passable;

  result.found = true;
  result.cost = g_[best];
  result.left_grid = exited;
  result.total = exited ? result.cost + h_at(best % w, best / w) : result.cost;
  for (int v = best; v != -1; v = parent_[v]) path.push_back({v % w - 1, v / w - 1});
  std::reverse(path.begin(), path.end());
  result.end = path.back();
  return result;
}

}  // namespace colav::core
