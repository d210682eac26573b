#include "colav/core/motion_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace colav::core {
namespace {

TEST(MotionSearch, BrakingDistanceByHand) {
  // 2 m/s, 0.15 s to react, 2 m/s^2: 0.3 m before braking starts, then 1 m.
  EXPECT_DOUBLE_EQ(brakingDistance(2.0, 0.15, 2.0), 1.3);
  EXPECT_DOUBLE_EQ(brakingDistance(-1.0, 0.0, 2.0), 0.25);
}

TEST(MotionSearch, QuarterTurnFromRestIsBangBang) {
  MotionLimits lim;  // a = 4 rad/s^2, 3 rad/s, dt 0.1
  RotationSearch search;
  const MotionPlan plan = search.search(M_PI / 2, 0.0, lim);
  ASSERT_TRUE(plan.reached);
  ASSERT_FALSE(plan.velocities.empty());
  EXPECT_NEAR(plan.velocities.front(), 0.4, 1e-12);  // full acceleration first
  EXPECT_EQ(plan.velocities.back(), 0.0);
  // The continuous optimum: 2 * sqrt(alpha / a) = 1.25 s; the lattice adds at most a few steps.
  EXPECT_GE(plan.velocities.size(), 13u);
  EXPECT_LE(plan.velocities.size(), 16u);
  EXPECT_NEAR(plan.covered, M_PI / 2, 0.5 * 0.4 * 0.1 + 1e-9);
}

TEST(MotionSearch, RotationNeverOvershootsItsAngle) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), rate(-3.0, 3.0);
  MotionLimits lim;
  RotationSearch search;
  const double tol = 0.5 * lim.acc_omega * lim.dt * lim.dt;  // half a step of angle
  int reached = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double alpha = angle(rng);
    const double omega0 = trial % 3 == 0 ? 0.0 : rate(rng);
    const MotionPlan plan = search.search(alpha, omega0, lim);
    const double sign = alpha < 0 ? -1.0 : 1.0;
    double covered = 0.0,
           w = std::lround(omega0 / (lim.acc_omega * lim.dt)) * lim.acc_omega * lim.dt;
    for (double next : plan.velocities) {
      ASSERT_LE(std::abs(next - w), lim.acc_omega * lim.dt + 1e-9) << "acceleration limit";
      covered += 0.5 * (w + next) * lim.dt;
      w = next;
      ASSERT_LE(sign * covered, std::abs(alpha) + tol + 1e-9) << "overshoot, trial " << trial;
      ASSERT_LE(std::abs(w), lim.max_omega + lim.acc_omega * lim.dt + 1e-9);
    }
    if (plan.reached) {
      ++reached;
      EXPECT_EQ(w, 0.0);
      EXPECT_NEAR(covered, alpha, tol + 1e-9);
    }
  }
  EXPECT_GT(reached, 1200);
}

TEST(MotionSearch, TranslationAcceleratesThenKeepsEveryNodeBrakeable) {
  MotionLimits lim;  // 2 m/s, 2 m/s^2
  TranslationSearch search;
  TranslationGoal goal;
  goal.distance = 1.0;
  goal.hit_distance = 3.0;
  goal.margin = 0.03;
  goal.reaction_time = 0.15;
  const MotionPlan plan = search.search(goal, 0.0, {}, lim);
  ASSERT_TRUE(plan.reached);
  EXPECT_NEAR(plan.velocities.front(), 0.2, 1e-12);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    TranslationGoal g;
    g.hit_distance = 0.1 + 6.0 * u(rng);
    g.distance = std::min(g.hit_distance, 0.1 + 6.0 * u(rng));
    g.margin = 0.03;
    g.reaction_time = 0.15;
    g.arrive_at_rest = trial % 4 == 0;
    const double v0 = 2.0 * u(rng);
    std::vector<double> omegas(static_cast<size_t>(trial % 20), 3.0 * u(rng));
    MotionLimits l = lim;
    l.wheel_half_track = trial % 2 ? 0.2 : 0.0;
    const MotionPlan p = search.search(g, v0, omegas, l);
    const double dv = l.acc_v * l.dt / 3.0;
    double s = 0.0, v = std::lround(v0 / dv) * dv;
    for (size_t k = 0; k < p.velocities.size(); ++k) {
      const double next = p.velocities[k];
      ASSERT_LE(std::abs(next - v), l.acc_v * l.dt + 1e-9);
      s += 0.5 * (v + next) * l.dt;
      v = next;
      const double omega = k < omegas.size() ? omegas[k] : 0.0;
      ASSERT_LE(std::abs(v) + omega * l.wheel_half_track, l.max_v + 1e-9) << "wheel limit";
      ASSERT_LE(brakingDistance(v, g.reaction_time, l.acc_v), g.hit_distance - s - g.margin + 1e-9)
          << "cannot brake before the obstacle, trial " << trial;
    }
    if (p.reached && g.arrive_at_rest) {
      EXPECT_EQ(v, 0.0);
      EXPECT_NEAR(s, g.distance, g.rest_tolerance + 1e-9);
    }
  }
}

TEST(MotionSearch, TurnFirstWhenTheTargetIsBehind) {
  MotionLimits lim;
  TranslationSearch search;
  TranslationGoal goal;
  goal.distance = -0.5;  // d_p <= 0: alpha >= 90 degrees
  goal.hit_distance = 3.0;
  const MotionPlan plan = search.search(goal, 0.0, {}, lim);
  EXPECT_TRUE(plan.reached);
  EXPECT_TRUE(plan.velocities.empty());  // nothing to translate: the caller brakes
}


// The translation lattice of a goal, as the search builds it: dv = acc_v * dt / 3, distance
// m * dv * dt / 2, and every rule a child must keep.
struct Lattice {
  const TranslationGoal& goal;
  const MotionLimits& lim;
  double dv = lim.acc_v * lim.dt / 3.0;
  double unit = 0.5 * dv * lim.dt;
  std::int32_t jmax = static_cast<std::int32_t>(std::floor(lim.max_v / dv + 1e-9));

  bool isGoal(std::int32_t m, std::int32_t j) const {
    const double s = m * unit;
    if (goal.arrive_at_rest) return j == 0 && std::abs(s - goal.distance) <= goal.rest_tolerance;
    return s >= goal.distance - goal.rest_tolerance;
  }
  // The child (m + j + jc, jc) of (m, j) at step k, if the search allows it.
  bool child(std::int32_t m, std::int32_t j, std::int32_t jc, double omega,
             std::int32_t* mc) const {
    if ((jc > jmax && jc >= j) || jc < 0) return false;
    const double v = jc * dv;
    if (v + omega * lim.wheel_half_track > lim.wheel_max_v + 1e-9) return false;
    *mc = m + j + jc;
    const double s = *mc * unit;
    if (goal.arrive_at_rest && s > goal.distance + goal.rest_tolerance) return false;
    return brakingDistance(v, goal.reaction_time, lim.acc_v) <= goal.hit_distance - s - goal.margin;
  }
};

TranslationGoal randomGoal(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TranslationGoal g;
  g.hit_distance = 0.2 + 3.0 * u(rng);
  // Half of them right before the obstacle, as d = d_c - margin makes them in the planner.
  g.margin = 0.03;
  g.distance = trial % 2 ? g.hit_distance - g.margin
                         : std::min(g.hit_distance - g.margin, 3.0 * u(rng));
  g.reaction_time = trial % 3 == 0 ? 0.1 : 0.15 + 0.1 * u(rng);  // dt + reaction_time
  g.arrive_at_rest = trial % 5 == 0;
  g.rest_tolerance = g.arrive_at_rest ? 0.02 + 0.5 * u(rng) : 0.02;
  return g;
}

TEST(MotionSearch, TranslationHeuristicNeverExceedsTheStepsToTheGoal) {
  // The fewest steps to the goal from every state of the lattice, by a search backwards from
  // the goal states; the heuristic, rounded up as the search ranks it, must stay at or below.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, tight = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const TranslationGoal g = randomGoal(rng, trial);
    MotionLimits lim;
    lim.max_v = trial % 4 == 1 ? 0.2 + 0.5 * u(rng) : 2.0;  // a narrow passage's top speed too
    const Lattice lat{g, lim};
    const std::int32_t mmax =
        static_cast<std::int32_t>((g.hit_distance - g.margin) / lat.unit) + 2;
    const std::int32_t jtop = lat.jmax;
    const auto id = [&](std::int32_t m, std::int32_t j) {
      return static_cast<size_t>(m) * static_cast<size_t>(jtop + 1) + static_cast<size_t>(j);
    };
    std::vector<std::vector<size_t>> parents(static_cast<size_t>(mmax + 1) *
                                             static_cast<size_t>(jtop + 1));
    std::vector<int> steps(parents.size(), std::numeric_limits<int>::max());
    std::queue<size_t> queue;
    for (std::int32_t m = 0; m <= mmax; ++m) {
      for (std::int32_t j = 0; j <= jtop; ++j) {
        // A state the search can hold: it passes its braking check.
        if (brakingDistance(j * lat.dv, g.reaction_time, lim.acc_v) >
            g.hit_distance - m * lat.unit - g.margin) {
          continue;
        }
        if (lat.isGoal(m, j)) {
          steps[id(m, j)] = 0;
          queue.push(id(m, j));
          continue;  // the search ends there
        }
        for (int c = -3; c <= 3; ++c) {
          std::int32_t mc = 0;
          if (lat.child(m, j, j + c, 0.0, &mc) && mc <= mmax) {
            parents[id(mc, j + c)].push_back(id(m, j));
          }
        }
      }
    }
    while (!queue.empty()) {
      const size_t s = queue.front();
      queue.pop();
      for (size_t p : parents[s]) {
        if (steps[p] != std::numeric_limits<int>::max()) continue;
        steps[p] = steps[s] + 1;
        queue.push(p);
      }
    }
    for (std::int32_t m = 0; m <= mmax; m += 3) {
      for (std::int32_t j = 0; j <= jtop; ++j) {
        const int need = steps[id(m, j)];
        if (need == std::numeric_limits<int>::max()) continue;
        const double h = detail::translationHeuristic(g, lim, m, j);
        ASSERT_LE(std::ceil(h - 1e-9), need)
            << "trial " << trial << " m " << m << " j " << j << " d " << g.distance << " hit "
            << g.hit_distance << " T " << g.reaction_time << " rest " << g.arrive_at_rest
            << " max_v " << lim.max_v << " h " << h;
        ++checked;
        tight += std::ceil(h - 1e-9) == need ? 1 : 0;
      }
    }
  }
  EXPECT_GT(checked, 100000);
  // And it is a good bound: most states get the exact count.
  EXPECT_GT(tight, checked / 2);
}

// The search as it was before the braking envelope's heuristic (a2e6930 to 5c77844): weighted A*
// on (f, h) with f = g + 1.2 h, h the unconstrained profile's time; std::push_heap and
// std::pop_heap order equal keys as the search's own heap does.
struct OldPlan {
  std::vector<double> velocities;
  bool reached = false;
  int expansions = 0;
};

double oldBangBang(double rest, double w, double a, double vmax, double v_end) {
  w = std::min(w, vmax);
  const double ve = std::clamp(v_end, 0.0, vmax);
  if (rest <= 0.0) return w > ve ? (w - ve) / a : 0.0;
  if (w > ve && rest <= (w * w - ve * ve) / (2 * a)) return (w - ve) / a;
  const double v_acc = std::sqrt(w * w + 2 * a * rest);
  if (v_acc <= ve) return (v_acc - w) / a;
  if (ve >= vmax) {
    const double d_acc = (vmax * vmax - w * w) / (2 * a);
    return (vmax - w) / a + (rest - d_acc) / vmax;
  }
  const double peak = std::sqrt(a * rest + 0.5 * (w * w + ve * ve));
  if (peak <= vmax) return (peak - w) / a + (peak - ve) / a;
  const double d_ramps = (vmax * vmax - w * w) / (2 * a) + (vmax * vmax - ve * ve) / (2 * a);
  return (vmax - w) / a + (vmax - ve) / a + (rest - d_ramps) / vmax;
}

OldPlan oldTranslation(const TranslationGoal& goal, double v0, const std::vector<double>& omegas,
                       const MotionLimits& lim) {
  const Lattice lat{goal, lim};
  const std::int32_t j0 = static_cast<std::int32_t>(std::lround(v0 / lat.dv));
  const int max_depth = std::max(1, static_cast<int>(std::lround(lim.horizon / lim.dt)));
  const double t = goal.reaction_time;
  const double room = goal.hit_distance - goal.distance - goal.margin;
  const double v_end = goal.arrive_at_rest || room <= 0
                           ? 0.0
                           : lim.acc_v * (-t + std::sqrt(t * t + 2.0 * room / lim.acc_v));
  const auto heuristic = [&](std::int32_t m, std::int32_t j) {
    const double rest = goal.distance - m * lat.unit - goal.rest_tolerance;
    return oldBangBang(rest, j * lat.dv, lim.acc_v, lim.max_v, v_end) / lim.dt;
  };
  struct Node {
    std::int32_t m, j, depth, parent;
    double h;
  };
  struct Open {
    double f, h;
    std::int32_t id;
  };
  const auto worse = [](const Open& p, const Open& q) {
    return p.f != q.f ? p.f > q.f : p.h > q.h;
  };
  std::vector<Node> nodes{{0, j0, 0, -1, heuristic(0, j0)}};
  std::vector<Open> open{{1.2 * nodes[0].h, nodes[0].h, 0}};
  std::set<std::pair<std::int32_t, std::int32_t>> closed;
  OldPlan plan;
  int best = 0, end = -1;
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), worse);
    const std::int32_t id = open.back().id;
    open.pop_back();
    const Node n = nodes[static_cast<size_t>(id)];
    if (!closed.insert({n.m, n.j}).second) continue;
    ++plan.expansions;
    if (lat.isGoal(n.m, n.j)) {
      plan.reached = true;
      end = id;
      break;
    }
    const Node& b = nodes[static_cast<size_t>(best)];
    if (n.h < b.h || (n.h == b.h && n.depth < b.depth)) best = id;
    if (n.depth >= max_depth) {
      end = id;
      break;
    }
    if (plan.expansions >= lim.max_nodes) break;
    const size_t k = static_cast<size_t>(n.depth);
    const double omega = k < omegas.size() ? std::abs(omegas[k]) : 0.0;
    for (int c = 3; c >= -3; --c) {
      std::int32_t m = 0;
      if (!lat.child(n.m, n.j, n.j + c, omega, &m)) continue;
      const double h = heuristic(m, n.j + c);
      nodes.push_back({m, n.j + c, n.depth + 1, id, h});
      open.push_back({n.depth + 1 + 1.2 * h, h, static_cast<std::int32_t>(nodes.size() - 1)});
      std::push_heap(open.begin(), open.end(), worse);
    }
  }
  if (end < 0) end = best;
  for (int i = end; nodes[static_cast<size_t>(i)].parent != -1;
       i = nodes[static_cast<size_t>(i)].parent) {
    plan.velocities.push_back(nodes[static_cast<size_t>(i)].j * lat.dv);
  }
  std::reverse(plan.velocities.begin(), plan.velocities.end());
  return plan;
}

// The fewest steps to the goal within the horizon (-1: none), breadth first over the lattice.
int fewestSteps(const TranslationGoal& goal, double v0, const std::vector<double>& omegas,
                const MotionLimits& lim) {
  const Lattice lat{goal, lim};
  const int max_depth = std::max(1, static_cast<int>(std::lround(lim.horizon / lim.dt)));
  std::set<std::pair<std::int32_t, std::int32_t>> layer{
      {0, static_cast<std::int32_t>(std::lround(v0 / lat.dv))}};
  for (int k = 0; k <= max_depth; ++k) {
    for (const auto& [m, j] : layer) {
      if (lat.isGoal(m, j)) return k;
    }
    std::set<std::pair<std::int32_t, std::int32_t>> next;
    const double omega = static_cast<size_t>(k) < omegas.size() ? std::abs(omegas[k]) : 0.0;
    for (const auto& [m, j] : layer) {
      for (int c = 3; c >= -3; --c) {
        std::int32_t mc = 0;
        if (lat.child(m, j, j + c, omega, &mc)) next.insert({mc, j + c});
      }
    }
    layer.swap(next);
  }
  return -1;
}

TEST(MotionSearch, TranslationPlansAreAsBeforeUnlessTheOldSearchWasSlow) {
  // Random goals, half of them right before the obstacle, where the old heuristic spent most of
  // its budget. Where the old search took at most 500 nodes the plan is the same to the bit;
  // where it took more, the plan is as short as the lattice allows (the old search's weight let
  // it end a step late now and then), reaches wherever the old one did, and costs far fewer
  // nodes. Every plan keeps every rule.
  std::mt19937 rng(33);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TranslationSearch search;
  int slow = 0, same = 0, old_worst = 0, new_worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const TranslationGoal g = randomGoal(rng, trial);
    MotionLimits lim;
    lim.wheel_half_track = trial % 2 ? 0.2 : 0.0;
    if (trial % 7 == 3) lim.max_v = 0.2;  // a narrow passage, maybe entered fast
    const double v0 = 2.0 * u(rng);
    std::vector<double> omegas(static_cast<size_t>(trial % 12), 3.0 * u(rng));
    const OldPlan before = oldTranslation(g, v0, omegas, lim);
    const MotionPlan& now = search.search(g, v0, omegas, lim);
    if (before.expansions <= 500) {
      ASSERT_EQ(now.velocities, before.velocities) << "trial " << trial;
      ASSERT_EQ(now.reached, before.reached);
      ASSERT_EQ(now.expansions, before.expansions);
      ++same;
    } else {
      ++slow;
      if (before.reached) {
        ASSERT_TRUE(now.reached) << "trial " << trial;
        ASSERT_LE(now.velocities.size(), before.velocities.size()) << "trial " << trial;
      }
      const int fewest = fewestSteps(g, v0, omegas, lim);
      // (Above the top speed the heuristic is the old profile's, which is no bound there.)
      if (now.reached && fewest >= 0 && v0 <= lim.max_v) {
        EXPECT_EQ(static_cast<int>(now.velocities.size()), fewest)
            << "trial " << trial << " v0 " << v0 << " max_v " << lim.max_v << " d "
            << g.distance << " hit " << g.hit_distance << " T " << g.reaction_time;
      }
      if (fewest >= 0) {  // a goal the lattice cannot reach costs both the whole budget
        old_worst = std::max(old_worst, before.expansions);
        new_worst = std::max(new_worst, now.expansions);
      }
    }
    // The rules every node keeps.
    const double dv = lim.acc_v * lim.dt / 3.0;
    double s = 0.0, v = std::lround(v0 / dv) * dv;
    for (size_t k = 0; k < now.velocities.size(); ++k) {
      const double next = now.velocities[k];
      ASSERT_LE(std::abs(next - v), lim.acc_v * lim.dt + 1e-9);
      s += 0.5 * (v + next) * lim.dt;
      v = next;
      const double omega = k < omegas.size() ? omegas[k] : 0.0;
      ASSERT_LE(v + omega * lim.wheel_half_track, lim.wheel_max_v + 1e-9) << "wheel limit";
      ASSERT_LE(brakingDistance(v, g.reaction_time, lim.acc_v),
                g.hit_distance - s - g.margin + 1e-9)
          << "cannot brake before the obstacle, trial " << trial;
    }
  }
  EXPECT_GT(same, 100);
  EXPECT_GT(slow, 20);
  // The old search's slow cases ran to thousands of nodes; now 500 and a few hundred more.
  EXPECT_GT(old_worst, 2500);
  EXPECT_LT(new_worst, 1000);
}

TEST(MotionSearch, AGoalRightBeforeTheObstacleIsFoundWithoutAPlateau) {
  // Cycle 165 of the Intel log: d = d_c - margin, so the last 2 cm are crept up to at the
  // envelope's pace; the old search expanded 3238 nodes for the 26-step plan.
  MotionLimits lim;
  TranslationGoal g;
  g.distance = 2.3177331739389997;
  g.hit_distance = 2.3477341739389996;
  g.margin = 0.03;
  g.reaction_time = 0.15;
  g.rest_tolerance = 0.02;
  TranslationSearch search;
  const std::vector<double> omegas{-0.4, 0.0};
  const MotionPlan& plan = search.search(g, 2.0 / 15.0, omegas, lim);
  ASSERT_TRUE(plan.reached);
  EXPECT_EQ(static_cast<int>(plan.velocities.size()), fewestSteps(g, 2.0 / 15.0, omegas, lim));
  EXPECT_EQ(plan.velocities.size(), 26u);
  EXPECT_LT(plan.expansions, 500 + 200);  // the old search's 500, then the bounded one
  EXPECT_GT(oldTranslation(g, 2.0 / 15.0, omegas, lim).expansions, 3000);
}

}  // namespace
}  // namespace colav::core
