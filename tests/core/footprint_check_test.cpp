#include "colav/core/footprint_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace colav::core {
namespace {

Footprint jackal() {
  Footprint fp;
  fp.half_length = 0.254;
  fp.half_width = 0.215;
  return fp;
}

TEST(FootprintCheck, StandingStillAlwaysPasses) {
  FootprintChecker check;
  const std::vector<Vec2> wall{{0.27, 0.0}, {0.27, 0.1}};  // 1.6 cm from the front
  const SweepResult r = check.sweep(jackal(), {0, 0, 0}, {}, {}, {}, wall);
  EXPECT_NEAR(r.clearance_now, 0.016, 1e-12);
  EXPECT_TRUE(sweepPasses(r, 0.03));
}

TEST(FootprintCheck, DrivingIntoAWallFailsAndBrakingDistanceIsRight) {
  FootprintChecker check;
  SweepSettings s;  // hold 0.15 s, 2 m/s^2
  // From 1 m/s holding 1 m/s: 0.15 m, then 0.25 m of braking.
  const SweepResult free_run = check.sweep(jackal(), {0, 0, 0}, {1, 0, 0}, {1, 0, 0}, s, {});
  EXPECT_NEAR(free_run.stop_pose.x, 0.4, 2e-3);
  const std::vector<Vec2> wall{{0.254 + 0.35, -0.1}, {0.254 + 0.35, 0.1}};
  EXPECT_FALSE(sweepPasses(check.sweep(jackal(), {0, 0, 0}, {1, 0, 0}, {1, 0, 0}, s, wall), 0.03));
  // At 0.5 m/s: 0.075 + 0.0625 m: clear of a wall 0.35 m ahead with the 3 cm margin.
  EXPECT_TRUE(
      sweepPasses(check.sweep(jackal(), {0, 0, 0}, {0.5, 0, 0}, {0.5, 0, 0}, s, wall), 0.03));
}

TEST(FootprintCheck, TurningSwingsTheCorners) {
  FootprintChecker check;
  SweepSettings s;
  // A post 3 mm off the left side, just past the front-left corner (40.2 degrees, 0.333 m from
  // the centre): turning left swings the corner into it, turning right swings it away.
  const double a = 43.0 * M_PI / 180.0;
  const std::vector<Vec2> post{{0.32 * std::cos(a), 0.32 * std::sin(a)}};
  const SweepResult left = check.sweep(jackal(), {0, 0, 0}, {}, {0, 0, 1.0}, s, post);
  EXPECT_LT(left.min_clearance, 0.0);
  EXPECT_FALSE(sweepPasses(left, 0.03));
  EXPECT_TRUE(sweepPasses(check.sweep(jackal(), {0, 0, 0}, {}, {0, 0, -1.0}, s, post), 0.03));
  // A circle robot of the same reach may turn either way.
  Footprint disk;
  disk.radius = 0.3;
  EXPECT_TRUE(sweepPasses(check.sweep(disk, {0, 0, 0}, {}, {0, 0, 1.0}, s, post), 0.03));
}

TEST(FootprintCheck, TheCommandInFlightCounts) {
  // At rest, but 2 m/s is in flight for 0.5 s: the robot rolls 0.5 m before the zero command
  // acts. A wall 0.4 m ahead must count, though the nearest hit is a post just behind.
  FootprintChecker check;
  SweepSettings s;
  s.previous = {2.0, 0, 0};
  s.latency_s = 0.5;
  const std::vector<Vec2> points{{-0.254 - 0.05, 0.0},
                                 {0.254 + 0.4, -0.1}, {0.254 + 0.4, 0.0}, {0.254 + 0.4, 0.1}};
  const SweepResult r = check.sweep(jackal(), {0, 0, 0}, {}, {}, s, points);
  EXPECT_NEAR(r.clearance_now, 0.05, 1e-12);
  EXPECT_LT(r.min_clearance, 0.0);
  EXPECT_FALSE(sweepPasses(r, 0.03));
}

TEST(FootprintCheck, ACloseRobotMayMoveAwayButNotCloser) {
  FootprintChecker check;
  SweepSettings s;
  const std::vector<Vec2> wall{{0.27, -0.2}, {0.27, 0.0}, {0.27, 0.2}};
  EXPECT_TRUE(sweepPasses(check.sweep(jackal(), {0, 0, 0}, {}, {-0.2, 0, 0}, s, wall), 0.03));
  EXPECT_FALSE(sweepPasses(check.sweep(jackal(), {0, 0, 0}, {}, {0.05, 0, 0}, s, wall), 0.03));
}

// The footprint's clearance to the points as it was computed point by point (before pairs of
// points were passed over at once): the same doubles are expected, not close ones.
double clearanceOneByOne(const Footprint& fp, const Pose2& pose, const std::vector<Vec2>& points) {
  double best = std::numeric_limits<double>::infinity();
  const double circ = fp.circumradius();
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const Vec2& p : points) {
    const double dx = p.x() - pose.x, dy = p.y() - pose.y;
    const double reach = circ + best;
    if (best > 0 && dx * dx + dy * dy > reach * reach) continue;
    const double u = std::abs(c * dx + s * dy) - fp.half_length;
    const double w = std::abs(-s * dx + c * dy) - fp.half_width;
    const double uu = std::max(u, 0.0), ww = std::max(w, 0.0);
    best = std::min(best, u <= 0.0 && w <= 0.0 ? std::max(u, w) : std::sqrt(uu * uu + ww * ww));
  }
  return best;
}

TEST(FootprintCheck, TheClearanceIsTheSameDoubleAsPointByPoint) {
  std::uint64_t state = 7;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  FootprintChecker check;
  for (int k = 0; k < 2000; ++k) {
    // Odd and even counts, points far and near (some inside the footprint), a few exactly at
    // the same distance, and a NaN now and then.
    const Pose2 pose{uniform(-1, 1), uniform(-1, 1), uniform(-M_PI, M_PI)};
    std::vector<Vec2> points(static_cast<size_t>(k % 37));
    for (Vec2& p : points) {
      const double r = uniform(0.0, 1.0) < 0.2 ? uniform(0.0, 0.4) : uniform(0.3, 6.0);
      const double a = uniform(-M_PI, M_PI);
      p = {pose.x + r * std::cos(a), pose.y + r * std::sin(a)};
    }
    if (points.size() > 3 && k % 5 == 0) points[2] = points[1];
    if (points.size() > 4 && k % 97 == 0) points[3].x() = std::nan("");
    const SweepResult r = check.sweep(jackal(), pose, {}, {}, {}, points);
    const double expected = clearanceOneByOne(jackal(), pose, points);
    if (std::isnan(expected)) {
      EXPECT_TRUE(std::isnan(r.clearance_now)) << k;
    } else {
      EXPECT_EQ(r.clearance_now, expected) << k;
    }
  }
}

// Long sweeps look at their points nearest first and stop where the rest are too far to
// matter (FootprintChecker::setSortAfter): every result must be the same double as when they
// look at every point. Turns on the spot and creeps among points a few centimetres away (fine
// steps, hundreds of samples), fast drives at points, with a command in flight, a NaN now and
// then.
TEST(FootprintCheck, ALongSweepGivesTheSameResultsNearestFirst) {
  std::uint64_t state = 11;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  FootprintChecker sorted, every;
  every.setSortAfter(std::numeric_limits<int>::max());
  Footprint round;
  round.radius = 0.3;
  int long_sweeps = 0;
  for (int k = 0; k < 3000; ++k) {
    const Footprint fp = k % 4 == 3 ? round : jackal();
    const Pose2 pose{uniform(-1, 1), uniform(-1, 1), uniform(-M_PI, M_PI)};
    std::vector<Vec2> points(static_cast<size_t>(20 + k % 400));
    for (Vec2& p : points) {
      const double r = uniform(0.0, 1.0) < 0.3 ? uniform(0.3, 0.45) : uniform(0.3, 4.0);
      const double a = uniform(-M_PI, M_PI);
      p = {pose.x + r * std::cos(a), pose.y + r * std::sin(a)};
    }
    if (k % 53 == 0) points[1].y() = std::nan("");
    const double kind = uniform(0.0, 1.0);
    const Command c = kind < 0.4   ? Command{0.0, 0.0, uniform(-2.0, 2.0)}
                      : kind < 0.7 ? Command{uniform(-0.2, 0.2), 0.0, uniform(-1.0, 1.0)}
                                   : Command{uniform(0.0, 2.0), 0.0, uniform(-1.0, 1.0)};
    const Velocity v{uniform(0.0, 1.0) < 0.5 ? 0.0 : uniform(-0.5, 1.5), 0.0, uniform(-1, 1)};
    SweepSettings s;
    s.latency_s = 0.05;
    s.previous = {uniform(0.0, 1.0), 0.0, uniform(-1.0, 1.0)};
    const SweepResult a = sorted.sweep(fp, pose, v, c, s, points);
    const SweepResult b = every.sweep(fp, pose, v, c, s, points);
    ASSERT_EQ(a.samples, b.samples) << k;
    EXPECT_EQ(a.clearance_now, b.clearance_now) << k;
    EXPECT_EQ(a.min_clearance, b.min_clearance) << k;
    EXPECT_EQ(a.final_clearance, b.final_clearance) << k;
    EXPECT_EQ(a.stop_pose.x, b.stop_pose.x) << k;
    EXPECT_EQ(a.stop_pose.theta, b.stop_pose.theta) << k;
    EXPECT_EQ(a.stop_time_s, b.stop_time_s) << k;
    long_sweeps += a.samples >= 50 ? 1 : 0;
  }
  EXPECT_GT(long_sweeps, 300);  // the case it is for
}

}  // namespace
}  // namespace colav::core
