#include "colav/core/motion_search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

}  // namespace
}  // namespace colav::core
