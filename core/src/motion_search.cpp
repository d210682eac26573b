#include "colav/core/motion_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace colav::core {
namespace {

using Buffers = detail::LatticeBuffers;
using Node = Buffers::Node;

// Minimal time to cover `rest` from speed w with acceleration a and top speed vmax, ending at
// no more than v_end: the unconstrained accelerate-cruise-decelerate profile, a lower bound on
// any sequence that must end that slowly.
double bangBangTime(double rest, double w, double a, double vmax, double v_end) {
  if (w < 0.0) {  // first stop the wrong-way motion, which adds distance to cover
    return -w / a + bangBangTime(rest + w * w / (2 * a), 0.0, a, vmax, v_end);
  }
  w = std::min(w, vmax);
  const double ve = std::clamp(v_end, 0.0, vmax);
  if (rest <= 0.0) return w > ve ? (w - ve) / a : 0.0;
  if (w > ve && rest <= (w * w - ve * ve) / (2 * a)) return (w - ve) / a;
  // Accelerating all the way ends at v_acc; if that is slow enough, no braking is needed.
  const double v_acc = std::sqrt(w * w + 2 * a * rest);
  if (v_acc <= ve) return (v_acc - w) / a;
  if (ve >= vmax) {  // cruise at vmax after the ramp
    const double d_acc = (vmax * vmax - w * w) / (2 * a);
    return (vmax - w) / a + (rest - d_acc) / vmax;
  }
  const double peak = std::sqrt(a * rest + 0.5 * (w * w + ve * ve));
  if (peak <= vmax) return (peak - w) / a + (peak - ve) / a;
  const double d_ramps = (vmax * vmax - w * w) / (2 * a) + (vmax * vmax - ve * ve) / (2 * a);
  return (vmax - w) / a + (vmax - ve) / a + (rest - d_ramps) / vmax;
}

// A small open-addressing set of (m, j) states, cleared in O(1) by a stamp.
class StateSet {
 public:
  explicit StateSet(Buffers& b, int max_nodes) : b_(b) {
    size_t want = 64;
    int bits = 6;
    while (want < static_cast<size_t>(max_nodes) * 4) {
      want <<= 1;
      ++bits;
    }
    shift_ = 64 - bits;
    if (b_.keys.size() != want) {
      b_.keys.assign(want, 0);
      b_.stamps.assign(want, 0);
      b_.stamp = 0;
    }
    if (++b_.stamp == 0) {
      std::fill(b_.stamps.begin(), b_.stamps.end(), 0);
      b_.stamp = 1;
    }
    mask_ = want - 1;
  }
  // Inserts; false when present already.
  bool insert(std::int32_t m, std::int32_t j) {
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(m)) << 32) |
                              static_cast<std::uint32_t>(j);
    // Fibonacci hashing: the product's top bits mix every bit of the key.
    size_t i = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
    while (b_.stamps[i] == b_.stamp) {
      if (b_.keys[i] == key) return false;
      i = (i + 1) & mask_;
    }
    b_.stamps[i] = b_.stamp;
    b_.keys[i] = key;
    return true;
  }

 private:
  Buffers& b_;
  size_t mask_ = 0;
  int shift_ = 58;
};

// The open list's binary heap, step for step the one of std::push_heap and std::pop_heap (as
// libstdc++ has them) with `worse` on (f, h), so that nodes of equal keys come off in the same
// order as before; its entries carry their keys instead of an index into the nodes.
using Open = Buffers::Open;
inline bool worse(const Open& p, const Open& q) {
  if (p.f != q.f) return p.f > q.f;
  return p.h > q.h;  // on a tie, the node nearer its goal first
}

void siftUp(std::vector<Open>& heap, std::ptrdiff_t hole, std::ptrdiff_t top, const Open v) {
  std::ptrdiff_t parent = (hole - 1) / 2;
  while (hole > top && worse(heap[static_cast<size_t>(parent)], v)) {
    heap[static_cast<size_t>(hole)] = heap[static_cast<size_t>(parent)];
    hole = parent;
    parent = (hole - 1) / 2;
  }
  heap[static_cast<size_t>(hole)] = v;
}

void pushOpen(std::vector<Open>& heap, const Open v) {
  heap.push_back(v);
  siftUp(heap, static_cast<std::ptrdiff_t>(heap.size()) - 1, 0, v);
}

// Takes the best entry off: the last one fills the hole, which first sinks to a leaf along the
// better children, then rises to its place.
Open popOpen(std::vector<Open>& heap) {
  const Open best = heap.front();
  const Open v = heap.back();
  heap.pop_back();
  const std::ptrdiff_t len = static_cast<std::ptrdiff_t>(heap.size());
  if (len == 0) return best;
  std::ptrdiff_t hole = 0, child = 0;
  while (child < (len - 1) / 2) {
    child = 2 * (child + 1);
    if (worse(heap[static_cast<size_t>(child)], heap[static_cast<size_t>(child - 1)])) --child;
    heap[static_cast<size_t>(hole)] = heap[static_cast<size_t>(child)];
    hole = child;
  }
  if ((len & 1) == 0 && child == (len - 2) / 2) {
    child = 2 * (child + 1);
    heap[static_cast<size_t>(hole)] = heap[static_cast<size_t>(child - 1)];
    hole = child - 1;
  }
  siftUp(heap, hole, 0, v);
  return best;
}

// The heuristic's weight. Speeds a step apart cost nearly the same time, so plain A* (weight
// 1) wades through a plateau of almost equal f before it commits; a small weight above 1 goes
// straight for the fast profile and costs at most that factor in optimality.
constexpr double kWeight = 1.2;

// A* over lattice states. `expand(node, emit)` calls emit(m, j) for each child; `is_goal(node)`
// and `heuristic(m, j, depth)` in steps. Returns the node that ends the plan.
template <class Expand, class IsGoal, class Heuristic>
int latticeSearch(Buffers& b, std::int32_t m0, std::int32_t j0, int max_depth, int max_nodes,
                  Expand&& expand, IsGoal&& is_goal, Heuristic&& heuristic, bool* reached,
                  int* expansions) {
  b.nodes.clear();
  b.open.clear();
  StateSet closed(b, max_nodes);
  const double h0 = heuristic(m0, j0);
  b.nodes.push_back({m0, j0, 0, -1, kWeight * h0, h0});
  b.open.push_back({kWeight * h0, h0, 0});
  int best = 0;
  *reached = false;
  *expansions = 0;
  while (!b.open.empty()) {
    const std::int32_t id = popOpen(b.open).id;
    const Node n = b.nodes[static_cast<size_t>(id)];
    if (!closed.insert(n.m, n.j)) continue;
    ++*expansions;
    if (is_goal(n)) {
      *reached = true;
      return id;
    }
    if (n.h < b.nodes[static_cast<size_t>(best)].h ||
        (n.h == b.nodes[static_cast<size_t>(best)].h &&
         n.depth < b.nodes[static_cast<size_t>(best)].depth)) {
      best = id;
    }
    if (n.depth >= max_depth) return id;  // the horizon: the best plan the search can see
    if (*expansions >= max_nodes) break;
    expand(n, [&](std::int32_t m, std::int32_t j) {
      const double h = heuristic(m, j);
      const double f = n.depth + 1 + kWeight * h;
      b.nodes.push_back({m, j, n.depth + 1, id, f, h});
      pushOpen(b.open, {f, h, static_cast<std::int32_t>(b.nodes.size() - 1)});
    });
  }
  return best;
}

void collect(const Buffers& b, int id, double unit, std::vector<double>& out) {
  out.clear();
  for (int i = id; b.nodes[static_cast<size_t>(i)].parent != -1;
       i = b.nodes[static_cast<size_t>(i)].parent) {
    out.push_back(b.nodes[static_cast<size_t>(i)].j * unit);
  }
  std::reverse(out.begin(), out.end());
}

}  // namespace

double brakingDistance(double v, double reaction_time, double acc) {
  const double s = std::abs(v);
  return s * reaction_time + s * s / (2.0 * acc);
}

const MotionPlan& RotationSearch::search(double alpha, double omega0, const MotionLimits& lim) {
  MotionPlan& plan = plan_;
  plan.expansions = 0;
  const double sign = alpha < 0 ? -1.0 : 1.0;  // mirror so that the turn is positive
  const double target = std::abs(alpha);
  const double dw = lim.acc_omega * lim.dt;          // rate lattice step
  const double unit = 0.5 * dw * lim.dt;             // angle per (j_k + j_{k+1})
  const double tol = unit * (1.0 + 1e-9);            // half of the stop lattice's 2*unit
  const std::int32_t jmax = static_cast<std::int32_t>(std::floor(lim.max_omega / dw + 1e-9));
  // The measured rate, on the lattice; above the limit, the search may only slow it down.
  const std::int32_t j0 = static_cast<std::int32_t>(std::lround(sign * omega0 / dw));
  const int max_depth = std::max(1, static_cast<int>(std::lround(lim.horizon / lim.dt)));
  auto heuristic = [&](std::int32_t m, std::int32_t j) {
    return bangBangTime(target - m * unit - tol, j * dw, lim.acc_omega, lim.max_omega, 0.0) /
           lim.dt;
  };
  auto is_goal = [&](const Node& n) { return n.j == 0 && std::abs(n.m * unit - target) <= tol; };
  auto expand = [&](const Node& n, auto&& emit) {
    for (int c = -1; c <= 1; ++c) {
      const std::int32_t j = n.j + c;
      if (std::abs(j) > jmax && std::abs(j) >= std::abs(n.j)) continue;
      const std::int32_t m = n.m + n.j + j;
      if (m * unit > target + tol) continue;  // never past the wanted angle
      emit(m, j);
    }
  };
  bool reached = false;
  const int end = latticeSearch(buffers_, 0, j0, max_depth, lim.max_nodes, expand, is_goal,
                                heuristic, &reached, &plan.expansions);
  collect(buffers_, end, sign * dw, plan.velocities);
  plan.reached = reached;
  plan.covered = sign * buffers_.nodes[static_cast<size_t>(end)].m * unit;
  return plan;
}

const MotionPlan& TranslationSearch::search(const TranslationGoal& goal, double v0,
                                            const std::vector<double>& omegas,
                                            const MotionLimits& lim) {
  MotionPlan& plan = plan_;
  plan.expansions = 0;
  const double dv = lim.acc_v * lim.dt / 3.0;  // c in thirds
  const double unit = 0.5 * dv * lim.dt;       // distance per (j_k + j_{k+1})
  const std::int32_t jmax = static_cast<std::int32_t>(std::floor(lim.max_v / dv + 1e-9));
  const std::int32_t jmin = static_cast<std::int32_t>(std::ceil(goal.min_v / dv - 1e-9));
  const std::int32_t j0 = static_cast<std::int32_t>(std::lround(v0 / dv));
  const int max_depth = std::max(1, static_cast<int>(std::lround(lim.horizon / lim.dt)));
  const double t_react = goal.reaction_time;
  // The fastest speed at which the goal distance may be covered: at rest for the final goal,
  // else the speed that can still brake before the obstacle from there.
  const double room = goal.hit_distance - goal.distance - goal.margin;
  const double v_end =
      goal.arrive_at_rest || room <= 0
          ? 0.0
          : lim.acc_v * (-t_react + std::sqrt(t_react * t_react + 2.0 * room / lim.acc_v));
  auto heuristic = [&](std::int32_t m, std::int32_t j) {
    const double rest = goal.distance - m * unit - goal.rest_tolerance;
    return bangBangTime(rest, j * dv, lim.acc_v, lim.max_v, v_end) / lim.dt;
  };
  // Covering d to within the tolerance is enough: the triangle and d are recomputed next cycle.
  auto is_goal = [&](const Node& n) {
    const double s = n.m * unit;
    if (goal.arrive_at_rest) return n.j == 0 && std::abs(s - goal.distance) <= goal.rest_tolerance;
    return s >= goal.distance - goal.rest_tolerance;
  };
  auto expand = [&](const Node& n, auto&& emit) {
    const size_t k = static_cast<size_t>(n.depth);
    const double omega = k < omegas.size() ? std::abs(omegas[k]) : 0.0;
    for (int c = 3; c >= -3; --c) {
      const std::int32_t j = n.j + c;
      // Above the top speed (entering a passage fast, say) only slowing down is allowed; the
      // wheels' physical limit holds always.
      if ((j > jmax && j >= n.j) || j < jmin) continue;
      const double v = j * dv;
      if (std::abs(v) + omega * lim.wheel_half_track > lim.wheel_max_v + 1e-9) continue;
      const std::int32_t m = n.m + n.j + j;
      const double s = m * unit;
      if (goal.arrive_at_rest && s > goal.distance + goal.rest_tolerance) continue;
      if (v >= 0 && brakingDistance(v, t_react, lim.acc_v) > goal.hit_distance - s - goal.margin) {
        continue;
      }
      emit(m, j);
    }
  };
  bool reached = false;
  const int end = latticeSearch(buffers_, 0, j0, max_depth, lim.max_nodes, expand, is_goal,
                                heuristic, &reached, &plan.expansions);
  collect(buffers_, end, dv, plan.velocities);
  plan.reached = reached;
  plan.covered = buffers_.nodes[static_cast<size_t>(end)].m * unit;
  return plan;
}

}  // namespace colav::core
