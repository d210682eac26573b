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

/// Moves `x` down the 4-ary heap from slot `i` to where it belongs (the heap's order on
/// (f, h)), the one sift-down of heapify and pop.
template <class Heap, class Node>
inline void siftDown(Heap& heap, size_t i, const Node x) {
  const size_t n = heap.size();
  while (true) {
    const size_t first = 4 * i + 1;
    if (first >= n) break;
    size_t c = first;
    const size_t end = std::min(first + 4, n);
    for (size_t k = first + 1; k < end; ++k) {
      if (before(heap[k].f, heap[k].h, heap[c].f, heap[c].h)) c = k;
    }
    if (!before(heap[c].f, heap[c].h, x.f, x.h)) break;
    heap[i] = heap[c];
    i = c;
  }
  heap[i] = x;
}
}  // namespace

double gridHeuristic(Heuristic h, int dx, int dy) {
  dx = std::abs(dx);
  dy = std::abs(dy);
  if (h == Heuristic::kManhattan) return dx + dy;
  const int lo = std::min(dx, dy), hi = std::max(dx, dy);
  return (hi - lo) + kSqrt2 * lo;
}

void copyPassablePadded(const OccupancyGrid& grid, std::uint8_t* padded) {
  // Locals, so that the compiler knows the stores cannot change them and vectorises the copy.
  const std::uint8_t* src = grid.data();
  const int gw = grid.width(), gh = grid.height(), w = gw + 2;
  for (int y = 0; y < gh; ++y) {
    std::uint8_t* __restrict dst = padded + static_cast<size_t>(y + 1) * w + 1;
    const std::uint8_t* __restrict row = src + static_cast<size_t>(y) * gw;
    for (int x = 0; x < gw; ++x) dst[x] = row[x] < kOccupied ? 1 : 0;
  }
}

void GridAStar::prepare(const OccupancyGrid& grid) {
  const int w = grid.width() + 2, h = grid.height() + 2;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (w != width_ || h != height_) {
    width_ = w;
    height_ = h;
    passable_.assign(n, 0);
    state_.assign(n, 0);
    g_.assign(n, 0.0);
    generation_ = 0;
    heap_.reserve(n);
    pool_.reserve(n);
    pool_next_.reserve(n);
    fast_.reserve(n);
  }
  if (++generation_ >= (1u << (31 - kMoveBits))) {  // the stamps would wrap: start over
    std::fill(state_.begin(), state_.end(), 0u);
    generation_ = 1;
  }
  copyPassablePadded(grid, passable_.data());
  heap_.clear();
  pool_.clear();
  pool_next_.clear();
  pool_free_ = -1;
  for (int& head : ring_head_) head = -1;
  ring_count_ = 0;
}

void GridAStar::push(Node n) {
  const std::int64_t b = bucketOf(n.f);
  if (b <= bucket_) {
    heapPush(n);
  } else {  // b - bucket_ < kRing: see kRing
    const int slot = static_cast<int>(b & (kRing - 1));
    int e = pool_free_;
    if (e >= 0) {
      pool_free_ = pool_next_[static_cast<size_t>(e)];
      pool_[static_cast<size_t>(e)] = n;
      pool_next_[static_cast<size_t>(e)] = ring_head_[slot];
    } else {
      e = static_cast<int>(pool_.size());
      pool_.push_back(n);
      pool_next_.push_back(ring_head_[slot]);
    }
    ring_head_[slot] = e;
    ++ring_count_;
  }
}

// Moves a later bucket's list into the heap, leaving out cells closed since it was pushed.
void GridAStar::takeBucket(int slot) {
  const std::uint32_t* state = state_.data();
  for (int e = ring_head_[slot]; e >= 0;) {
    const size_t k = static_cast<size_t>(e);
    const Node& n = pool_[k];
    if (n.index < 0 || (state[n.index] >> kMoveBits) != closed_) heap_.push_back(n);
    const int next = pool_next_[k];
    pool_next_[k] = pool_free_;
    pool_free_ = e;
    e = next;
    --ring_count_;
  }
  ring_head_[slot] = -1;
}

bool GridAStar::pop(Node& n) {
  while (heap_.empty()) {
    if (ring_count_ == 0) return false;
    ++bucket_;
    takeBucket(static_cast<int>(bucket_ & (kRing - 1)));
    heapify();
  }
  n = heapPop();
  return true;
}

// A 4-ary heap: half the depth of a binary one, and the four children share a cache line.
void GridAStar::heapPush(Node n) {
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

void GridAStar::heapify() {
  const size_t n = heap_.size();
  if (n < 2) return;
  for (size_t top = (n - 2) / 4 + 1; top-- > 0;) siftDown(heap_, top, heap_[top]);
}

GridAStar::Node GridAStar::heapPop() {
  const Node top = heap_.front();
  const Node last = heap_.back();
  heap_.pop_back();
  if (!heap_.empty()) siftDown(heap_, 0, last);
  return top;
}

AStarResult GridAStar::search(const OccupancyGrid& grid, Cell start, Cell goal,
                              Heuristic heuristic, std::vector<Cell>& path, double max_total) {
  path.clear();
  run_.resumable = false;
  if (!grid.contains(start) || grid.width() == 0) return {};
  prepare(grid);
  const int w = width_;
  auto padded = [w](Cell c) { return (c.y + 1) * w + (c.x + 1); };
  Run& run = run_;
  run.heuristic = heuristic;
  run.start = padded(start);
  run.goal = grid.contains(goal) ? padded(goal) : -1;
  run.gx = goal.x + 1;
  run.gy = goal.y + 1;
  run.has_pending = false;
  run.expansions = 0;
  // The start is a passable cell for this search wherever the robot stands.
  const int s = run.start;
  run.start_passable = passable_[s];
  passable_[s] = 1;
  const std::uint32_t open = (2 * generation_) << kMoveBits;
  closed_ = (open >> kMoveBits) + 1;
  state_[static_cast<size_t>(s)] = open | kNoMove;
  g_[static_cast<size_t>(s)] = 0.0;
  const double hs = gridHeuristic(heuristic, start.x + 1 - run.gx, start.y + 1 - run.gy);
  bucket_ = bucketOf(hs);
  push({hs, static_cast<float>(hs), s});
  // The reachable cell nearest the goal, for when the goal cannot be reached.
  run.best = s;
  const std::int64_t dx = start.x + 1 - run.gx, dy = start.y + 1 - run.gy;
  run.best_dist = dx * dx + dy * dy;
  run.best_g = 0.0;
  fast_.clear();
  run.resumable = true;
  return proceed(max_total, path);
}

AStarResult GridAStar::resume(std::vector<Cell>& path, double max_total) {
  path.clear();
  if (!run_.resumable) return {};
  return proceed(max_total, path);
}

AStarResult GridAStar::proceed(double max_total, std::vector<Cell>& path) {
  AStarResult result;
  Run& run = run_;
  const int w = width_;
  const Heuristic heuristic = run.heuristic;
  const int s = run.start, t = run.goal;
  const bool goal_inside = t >= 0;
  const int gx = run.gx, gy = run.gy;
  auto h_at = [&](int x, int y) { return gridHeuristic(heuristic, x - gx, y - gy); };
  // A cell's state: its stamp (2 * generation_ open, + 1 closed) above the move that reached it.
  const std::uint32_t open = (2 * generation_) << kMoveBits, closed = open + (1u << kMoveBits);
  std::uint32_t* state = state_.data();
  double* g = g_.data();
  auto dist2 = [&](int x, int y) {
    const std::int64_t dx = x - gx, dy = y - gy;
    return dx * dx + dy * dy;
  };
  int best = run.best;
  std::int64_t best_dist = run.best_dist;
  double best_g = run.best_g;
  int expansions = run.expansions;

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
  const double bound = heuristic == Heuristic::kOctile ? max_total
                                                       : std::numeric_limits<double>::infinity();
  while (true) {
    Node n;
    if (!fast_.empty()) {
      n = fast_.back();
      fast_.pop_back();
    } else if (run.has_pending) {
      n = run.pending;
      run.has_pending = false;
    } else if (!pop(n)) {
      break;
    }
    if (n.f > bound) {  // the open list's least f: every way left costs more (f never falls)
      run.pending = n;  // (the stack is empty here: its nodes' f is at most a popped one's)
      run.has_pending = true;
      result.gave_up = true;
      break;
    }
    if (n.index < 0) {  // the way out of the grid towards a goal outside it: done
      best = -n.index - 2;
      exited = true;
      result.reached_goal = true;
      break;
    }
    const int u = n.index;
    if (state[u] >= closed) continue;  // stamps of earlier searches are all below `open`
    state[u] += 1u << kMoveBits;
    ++expansions;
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
      if (sv >= closed) continue;
      const double gv = gu + (k < 4 ? 1.0 : kSqrt2);
      if (sv >= open && g[v] <= gv) continue;
      state[v] = open | static_cast<std::uint32_t>(k);
      g[v] = gv;
      const double hv = h_at(ux + kDx[k], uy + kDy[k]);
      const double fv = gv + hv;
      if (fv <= n.f) {
        fast_.push_back({fv, static_cast<float>(hv), v});
      } else {
        push({fv, static_cast<float>(hv), v});
      }
    }
  }
  run.best = best;
  run.best_dist = best_dist;
  run.best_g = best_g;
  run.expansions = expansions;
  if (!result.gave_up) {
    run.resumable = false;
    passable_[s] = run.start_passable;
  }

  result.expansions = expansions;
  result.found = true;
  result.cost = g[best];
  result.left_grid = exited;
  result.total = exited ? result.cost + h_at(best % w, best / w) : result.cost;
  for (int v = best;;) {
    path.push_back({v % w - 1, v / w - 1});
    const std::uint32_t move = state[v] & kMoveMask;
    if (move == kNoMove) break;
    v -= off[move];
  }
  std::reverse(path.begin(), path.end());
  result.end = path.back();
  return result;
}

}  // namespace colav::core
