#include "colav/core/motion_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>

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

// A lower bound on the steps a translation needs to cover its goal distance, from what
// bangBangTime leaves out: every node must be able to brake before the obstacle,
// v*T + v^2/(2a) <= R - s with R = hit - margin, so its speed is at most the braking envelope
//   e(s) = min(cap, a * (sqrt(T^2 + 2 (R - s) / a) - T)),
// which falls to 0 at R about as (R - s) / T. A goal next to the obstacle is therefore crept up
// to, and bangBangTime, which brakes at a to v_end, misses those steps: the search then expands
// most of its budget on the plateau of nodes the missing steps leave below the goal's f.
//
// The bound relaxes the lattice to what each step can at most cover. Node k (after the first)
// has v_k <= e(s_k) and v_k <= U_k = v_0 + k * a * dt, so step k, s_k = s_{k-1} + dt/2 *
// (v_{k-1} + v_k), has
//   s_k - dt/2 * min(U_k, e(s_k)) <= s_{k-1} + dt/2 * min(U_{k-1}, e(s_{k-1})).
// The left side rises with s_k (e falls), so this bounds s_k from above in closed form; the
// right side rises with s_{k-1} when T >= dt/2 (its slope is at least 1 - dt / (2T)), so
// iterating from the node's position bounds every later node's position from above, and the
// first step at which the bound reaches the goal bounds the steps from below. Once U_k >= e(s_k),
// dropping U changes nothing, and the rest is the same map P for every node: the positions t_n
// from which n of its steps reach the goal are computed once per search (P^-1 in closed form
// too), and a node iterates only its acceleration steps (a few) before it looks its position up
// among them.
class EnvelopeBound {
 public:
  // `cap` is the lattice's top speed; `max_steps` how many of P's steps are worth tabling (the
  // horizon); `table` keeps its storage between searches.
  EnvelopeBound(const TranslationGoal& goal, const MotionLimits& lim, double cap, int max_steps,
                std::vector<double>& table)
      : t_(table) {
    a_ = lim.acc_v;
    h_ = 0.5 * lim.dt;
    T_ = goal.reaction_time;
    R_ = goal.hit_distance - goal.margin;
    cap_ = cap;
    goal_ = goal.distance - goal.rest_tolerance;
    t_.clear();
    // Needs the map to be monotone (T >= dt/2: the planner's T_react is dt + reaction_time) and
    // a goal some node can reach (v = 0 already fails the braking check beyond R).
    active_ = a_ > 0 && h_ > 0 && cap_ > 0 && T_ >= h_ && goal_ <= R_;
    if (!active_) return;
    t_.push_back(goal_);
    while (static_cast<int>(t_.size()) <= max_steps && t_.back() > 0.0) {
      const double t = t_.back();
      const double s = preimage(t - h_ * envelope(t));
      if (t - s < 1e-9) break;  // at R itself the envelope stands still: no further step
      t_.push_back(s);
    }
  }

  // At most the steps from (s, v) to s >= the goal (0 when the bound knows nothing), interpolated
  // within the last step so that nearer nodes rank first; never more than the true count.
  double steps(double s, double v) const {
    if (!active_ || v > cap_ || s >= goal_) return 0.0;
    double u = v;  // U_k
    for (int k = 0;; ++k) {
      const double e = envelope(s);
      // The node's own speed passes its braking check (only the root's need not).
      if (u >= e && (k > 0 || v <= e)) return k + pureSteps(s);
      const double rhs = s + h_ * (k == 0 ? v : u);
      u += 2.0 * h_ * a_;
      const double next = std::min(rhs + h_ * u, image(rhs));
      if (next >= goal_) return k + (goal_ - s) / (next - s);
      s = next;
    }
  }

 private:
  double envelope(double s) const {
    if (s >= R_) return 0.0;
    // A hair above the exact root, so that rounding never puts a node above its envelope.
    const double e = a_ * (std::sqrt(T_ * T_ + 2.0 * (R_ - s) / a_) - T_) * (1.0 + 1e-12);
    return std::min(cap_, e);
  }
  // The largest x with x - dt/2 * e(x) <= r. With y = sqrt(T^2 + 2 (R - x) / a) the envelope's
  // branch is (y + dt/2)^2 = (T + dt/2)^2 + 2 (R - r) / a.
  double image(double r) const {
    if (r >= R_) return r;
    const double y = -h_ + std::sqrt((T_ + h_) * (T_ + h_) + 2.0 * (R_ - r) / a_);
    return std::min(r + h_ * cap_, R_ - 0.5 * a_ * (y * y - T_ * T_));
  }
  // The smallest x with x + dt/2 * e(x) >= r: (y - dt/2)^2 = (T - dt/2)^2 + 2 (R - r) / a.
  double preimage(double r) const {
    if (r >= R_) return R_;
    const double y = h_ + std::sqrt((T_ - h_) * (T_ - h_) + 2.0 * (R_ - r) / a_);
    return std::max(r - h_ * cap_, R_ - 0.5 * a_ * (y * y - T_ * T_));
  }

  // The steps of P from s (below the goal): n - 1 and a fraction where t_n <= s < t_{n-1}.
  double pureSteps(double s) const {
    // t_ falls: the first entry at or below s.
    const auto it = std::lower_bound(t_.begin(), t_.end(), s, std::greater<>());
    if (it == t_.end()) {  // beyond the table: no step covers more than dt * cap
      return static_cast<double>(t_.size() - 1) + (t_.back() - s) / (2.0 * h_ * cap_);
    }
    const size_t n = static_cast<size_t>(it - t_.begin());
    return static_cast<double>(n - 1) + (t_[n - 1] - s) / (t_[n - 1] - t_[n]);
  }

  std::vector<double>& t_;  // t_n, falling
  double a_ = 0, h_ = 0, T_ = 0, R_ = 0, cap_ = 0, goal_ = 0;
  bool active_ = false;
};

// The translation search's heuristic in steps: the larger of the unconstrained profile's time
// and the braking envelope's bound, 0 on a goal node (braking to v_end is not asked of it).
class TranslationHeuristic {
 public:
  // `bounded`: the braking envelope's bound; else the unconstrained profile alone, as the
  // search first had it (its v_end from d, and goal nodes ranked by their braking to it).
  TranslationHeuristic(const TranslationGoal& goal, const MotionLimits& lim, int max_depth,
                       std::vector<double>& table, bool bounded)
      : goal_(goal),
        bounded_(bounded),
        lim_(lim),
        dv_(lim.acc_v * lim.dt / 3.0),
        unit_(0.5 * dv_ * lim.dt),
        envelope_(goal, lim, bounded ? std::floor(lim.max_v / dv_ + 1e-9) * dv_ : 0.0,
                  max_depth + 1, table) {
    // The fastest speed at which the goal distance may be covered: at rest for the final goal,
    // else the speed that can still brake before the obstacle from the nearest point that
    // counts as covered (from d itself it would be slower, and the bound would not be one).
    const double t_react = goal.reaction_time;
    const double room =
        goal.hit_distance - goal.distance + (bounded ? goal.rest_tolerance : 0.0) - goal.margin;
    v_end_ = goal.arrive_at_rest || room <= 0
                 ? 0.0
                 : lim.acc_v * (-t_react + std::sqrt(t_react * t_react + 2.0 * room / lim.acc_v));
  }

  double operator()(std::int32_t m, std::int32_t j) const {
    const double s = m * unit_;
    if (bounded_ && !goal_.arrive_at_rest && s >= goal_.distance - goal_.rest_tolerance) return 0.0;
    const double rest = goal_.distance - m * unit_ - goal_.rest_tolerance;
    // Above the top speed (entering a passage fast), where the speed must come down a step a
    // cycle, the profile starts from the top speed: more than the steps then, but it makes the
    // search come down at once, as before.
    const double w = j * dv_;
    const double h = bangBangTime(rest, w, lim_.acc_v, lim_.max_v, v_end_) / lim_.dt;
    return std::max(h, envelope_.steps(s, w));
  }

 private:
  const TranslationGoal& goal_;
  bool bounded_;
  const MotionLimits& lim_;
  double dv_, unit_, v_end_ = 0.0;
  EnvelopeBound envelope_;
};

// A small open-addressing set of (m, j) states, cleared in O(1) by a stamp. It uses the first
// `want` slots of a table that only grows: the translation search's two stages ask for different
// sizes, and a table sized to each would be refilled twice in every cycle that runs both (the
// slots beyond hold older stamps, which never equal the current one).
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
    if (b_.keys.size() < want) {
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
// and `heuristic(m, j)` in steps. Returns the node that ends the plan. With `whole_steps`, f
// takes the heuristic rounded up: a plan has whole steps, so a bound on them rounded up is still
// a bound, and f no longer ranks a node whose goal is 6.1 steps away as if it were 7.3 - 1.2;
// the fraction still breaks f's ties (nearer the goal first) and picks the best plan.
template <class Expand, class IsGoal, class Heuristic>
int latticeSearch(Buffers& b, std::int32_t m0, std::int32_t j0, int max_depth, int max_nodes,
                  Expand&& expand, IsGoal&& is_goal, Heuristic&& heuristic, bool* reached,
                  int* expansions, bool whole_steps, bool* out_of_nodes = nullptr) {
  auto key = [whole_steps](double h) {
    return kWeight * (whole_steps ? std::ceil(h - 1e-9) : h);
  };
  b.nodes.clear();
  b.open.clear();
  StateSet closed(b, max_nodes);
  const double h0 = heuristic(m0, j0);
  b.nodes.push_back({m0, j0, 0, -1, key(h0), h0});
  b.open.push_back({key(h0), h0, 0});
  int best = 0;
  *reached = false;
  *expansions = 0;
  if (out_of_nodes != nullptr) *out_of_nodes = false;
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
    if (*expansions >= max_nodes) {
      if (out_of_nodes != nullptr) *out_of_nodes = true;
      break;
    }
    expand(n, [&](std::int32_t m, std::int32_t j) {
      const double h = heuristic(m, j);
      const double f = n.depth + 1 + key(h);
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

double detail::translationHeuristic(const TranslationGoal& goal, const MotionLimits& limits,
                                    std::int32_t m, std::int32_t j) {
  std::vector<double> table;
  const int max_depth = std::max(1, static_cast<int>(std::lround(limits.horizon / limits.dt)));
  return TranslationHeuristic(goal, limits, max_depth, table, true)(m, j);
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
                                heuristic, &reached, &plan.expansions, false);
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
  // First the search as it always was, which most goals cost a few tens of nodes, so that its
  // plans stay as they were. When it is still at it after kPlainNodes (a goal right before the
  // obstacle, crept up to, leaves it a plateau of thousands), the search with the braking
  // envelope's bound takes over with the rest of the budget and finds a plan of the fewest steps
  // in a hundred or so. Among equally short plans the two need not pick the same: with 150 here,
  // one drive of the suite (thesis_laser) took another plan once and ended stuck against a wall
  // (the Intel log's commands stayed the same); with 500 every drive of the suite and BARN is as
  // before.
  static constexpr int kPlainNodes = 500;
  bool reached = false, cut = false;
  const TranslationHeuristic plain(goal, lim, max_depth, envelope_, false);
  int end = latticeSearch(buffers_, 0, j0, max_depth, std::min(lim.max_nodes, kPlainNodes),
                          expand, is_goal, plain, &reached, &plan.expansions, false, &cut);
  if (cut && lim.max_nodes > kPlainNodes) {
    const int spent = plan.expansions;
    const TranslationHeuristic bounded(goal, lim, max_depth, envelope_, true);
    end = latticeSearch(buffers_, 0, j0, max_depth, lim.max_nodes - spent, expand, is_goal,
                        bounded, &reached, &plan.expansions, true);
    plan.expansions += spent;
  }
  collect(buffers_, end, dv, plan.velocities);
  plan.reached = reached;
  plan.covered = buffers_.nodes[static_cast<size_t>(end)].m * unit;
  return plan;
}

}  // namespace colav::core
