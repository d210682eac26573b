#include "colav/core/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fixtures/synthetic_world.hpp"

namespace colav::core {
namespace {

using test::SyntheticWorld;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

LaserScan roomScan(const Pose2& pose) {
  SyntheticWorld w;
  w.addWall({-4, -4}, {4, -4});
  w.addWall({4, -4}, {4, 4});
  w.addWall({4, 4}, {-4, 4});
  w.addWall({-4, 4}, {-4, -4});
  LaserScan s = LaserScan::uniform(360, 2 * M_PI, 10.0);
  w.scan(pose, s);
  return s;
}

TEST(Planner, BadInputGivesAZeroCommandAndAReason) {
  Planner planner;
  const LaserScan scan = roomScan({0, 0, 0});
  const Target goal{{3, 0, 0}, false};
  struct Case {
    const char* what;
    double stamp;
    Pose2 pose;
    Velocity vel;
    Target target;
  };
  const Case cases[] = {
      {"pose", 1.0, {kNaN, 0, 0}, {}, goal},
      {"pose", 1.0, {0, 0, kInf}, {}, goal},
      {"velocity", 1.0, {}, {kNaN, 0, 0}, goal},
      {"target", 1.0, {}, {}, {{kInf, 0, 0}, false}},
      {"target", 1.0, {}, {}, {{0, 0, kNaN}, true}},
      {"time stamp", kNaN, {}, {}, goal},
      {"odometry pose", 1.0, {1e300, 0, 0}, {}, goal},
      {"velocity", 1.0, {}, {1e300, 0, 0}, goal},
      {"velocity", 1.0, {}, {0, 0, -1e9}, goal},
  };
  for (const Case& c : cases) {
    const StepResult& r = planner.step(c.stamp, scan, c.pose, c.vel, c.target);
    EXPECT_EQ(r.outcome, Outcome::kBadInput) << c.what;
    EXPECT_TRUE(r.command.isZero()) << c.what;
    EXPECT_NE(r.message.find(c.what), std::string::npos) << r.message;
  }
  LaserScan short_scan = scan;
  short_scan.angles.pop_back();
  const StepResult& mismatch = planner.step(1.0, short_scan, {}, {}, goal);
  EXPECT_EQ(mismatch.outcome, Outcome::kBadInput);
  EXPECT_NE(mismatch.message.find("360 ranges but 359 angles"), std::string::npos);

  LaserScan far = scan;
  far.max_range_m = 1e300;
  far.ranges[0] = 1e299;
  const StepResult& huge = planner.step(1.0, far, {}, {}, goal);
  EXPECT_EQ(huge.outcome, Outcome::kBadInput);
  EXPECT_NE(huge.message.find("maximum range"), std::string::npos) << huge.message;

  // Time going backwards after a good cycle.
  EXPECT_EQ(planner.step(2.0, scan, {}, {}, goal).outcome, Outcome::kDriving);
  const StepResult& back = planner.step(1.5, scan, {}, {}, goal);
  EXPECT_EQ(back.outcome, Outcome::kBadInput);
  EXPECT_NE(back.message.find("backwards"), std::string::npos);
  EXPECT_EQ(planner.step(2.1, scan, {}, {}, goal).outcome, Outcome::kDriving);  // recovers
}

TEST(Planner, InvalidBeamsAreSkippedAndCounted) {
  Planner planner;
  LaserScan scan = roomScan({0, 0, 0});
  scan.ranges[0] = kNaN;
  scan.ranges[1] = kInf;
  scan.ranges[2] = 0.0;
  scan.ranges[3] = -1.0;
  scan.ranges[4] = 11.0;  // beyond max range
  const StepResult& r = planner.step(0.0, scan, {}, {}, {{3, 0, 0}, false});
  EXPECT_EQ(r.outcome, Outcome::kDriving);
  EXPECT_EQ(r.diagnostics.invalid_beams, 5);
  EXPECT_EQ(r.diagnostics.hits, 355);
}

TEST(Planner, BlindSectorsAreSkipped) {
  Params p;
  p.blind_sectors = {{170 * M_PI / 180, 190 * M_PI / 180}};
  Planner planner(p);
  const StepResult& r = planner.step(0.0, roomScan({0, 0, 0}), {}, {}, {{3, 0, 0}, false});
  EXPECT_EQ(r.diagnostics.blind_beams, 21);
  EXPECT_EQ(r.diagnostics.hits, 360 - 21);
}

TEST(Planner, SameInputSameOutput) {
  Planner a, b;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 30; ++k) {
    const Pose2 pose{u(rng), u(rng), 3 * u(rng)};
    const Velocity vel{std::abs(u(rng)), 0, u(rng)};
    const LaserScan scan = roomScan(pose);
    const Target t{{3 * u(rng), 3 * u(rng), 0}, false};
    const StepResult& ra = a.step(0.1 * k, scan, pose, vel, t);
    const Command ca = ra.command;
    const auto path_a = ra.diagnostics.smoothed_path;
    const StepResult& rb = b.step(0.1 * k, scan, pose, vel, t);
    EXPECT_EQ(ca.v, rb.command.v);
    EXPECT_EQ(ca.omega, rb.command.omega);
    EXPECT_EQ(path_a, rb.diagnostics.smoothed_path);
  }
}

TEST(Planner, DiagnosticsHoldEveryStage) {
  Planner planner;
  const StepResult& r = planner.step(0.0, roomScan({0, 0, 0}), {}, {}, {{3, 1.5, 0}, false});
  const Diagnostics& d = r.diagnostics;
  EXPECT_EQ(d.grid.width(), 200);
  EXPECT_EQ(d.ellipses.size(), 360u);
  EXPECT_GE(d.raw_path.size(), 2u);
  EXPECT_GE(d.smoothed_path.size(), 2u);
  EXPECT_TRUE(d.target_in_grid);
  EXPECT_TRUE(d.target_reachable);
  EXPECT_TRUE(d.has_triangle);
  EXPECT_FALSE(d.rotation_sequence.empty());
  EXPECT_FALSE(d.translation_sequence.empty());
  EXPECT_GT(d.times.total_us, 0.0);
  EXPECT_GT(r.command.omega, 0.0);  // the target is to the left
}

TEST(Planner, TurnsToTheGoalHeadingThenReportsReached) {
  Planner planner;
  const LaserScan scan = roomScan({0, 0, 0});
  const Target goal{{0.02, 0, M_PI / 2}, true};
  const StepResult& r = planner.step(0.0, scan, {0, 0, 0}, {}, goal);
  EXPECT_EQ(r.outcome, Outcome::kDriving);
  EXPECT_GT(r.command.omega, 0.0);
  EXPECT_EQ(r.command.v, 0.0);
  const StepResult& done =
      planner.step(0.1, roomScan({0, 0, M_PI / 2}), {0, 0, M_PI / 2}, {}, goal);
  EXPECT_EQ(done.outcome, Outcome::kReached);
  EXPECT_TRUE(done.command.isZero());
}

TEST(Planner, ATargetOnAnObstacleIsMovedToAFreeCell) {
  SyntheticWorld w;
  w.boxes.push_back({{2.5, 0.0}, {0.5, 1.0}, 0.0});  // its near face at x = 2
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  w.scan({0, 0, 0}, scan);
  Planner planner;
  const StepResult& r = planner.step(0.0, scan, {}, {}, {{2.0, 0.0, 0}, false});
  EXPECT_TRUE(r.diagnostics.target_relocated);
  EXPECT_EQ(r.diagnostics.grid.at(r.diagnostics.grid.cellAt(r.diagnostics.local_target)), kFree);
  EXPECT_NE(r.outcome, Outcome::kReached);
}

TEST(Planner, BoxedInEscapesWithoutTouching) {
  // A dead-end box just wider than the robot, towards a target beyond its end wall: the
  // robot cannot get nearer, and the room it has lies behind it.
  SyntheticWorld w;
  w.addWall({-0.9, -0.31}, {0.42, -0.31}, 0.02);
  w.addWall({-0.9, 0.31}, {0.42, 0.31}, 0.02);
  w.addWall({0.42, -0.31}, {0.42, 0.31}, 0.02);
  w.addWall({-0.9, -0.31}, {-0.9, 0.31}, 0.02);
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  const Pose2 pose{0, 0, 0};
  w.scan(pose, scan);
  Planner planner;
  const StepResult& r = planner.step(0.0, scan, pose, {}, {{5, 0, 0}, false});
  EXPECT_EQ(r.outcome, Outcome::kEscaping);
  EXPECT_TRUE(sweepPasses(r.diagnostics.sweep, planner.params().margin_m));
  EXPECT_NEAR(std::abs(r.diagnostics.escape.direction), M_PI, 0.2);
  EXPECT_TRUE(r.diagnostics.escape.backward);
  EXPECT_LE(r.command.v, 0.0);
}

// Every command, over random worlds, poses and speeds: it can brake before the obstacle
// ahead on the grid (the braking check), and an independent sweep of the footprint along the
// commanded motion and its braking stop keeps min(margin, current clearance) from every hit.
TEST(Planner, EveryCommandPassesTheBrakingAndFootprintChecks) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  int driving = 0, doomed = 0;
  for (int trial = 0; trial < 150; ++trial) {
    SyntheticWorld w;
    for (int k = 0; k < 25; ++k) {
      const Vec2 c{-4 + 8 * u(rng), -4 + 8 * u(rng)};
      if (c.norm() < 0.7) continue;
      w.circles.push_back({c, 0.05 + 0.25 * u(rng)});
    }
    w.addWall({-5, -5}, {5, -5});
    w.addWall({-5, 5}, {5, 5});
    Params p;
    p.track_width_m = trial % 2 ? 0.37 : 0.0;
    Planner planner(p);
    const Pose2 pose{0, 0, 2 * M_PI * u(rng)};
    const Velocity vel{p.max_v_mps * u(rng), 0, p.max_omega_radps * (2 * u(rng) - 1) * 0.5};
    LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
    w.scan(pose, scan);
    const Target target{{-4 + 8 * u(rng), -4 + 8 * u(rng), 0}, false};
    // Two cycles: the second one grows its ellipses with the speed the first allowed.
    planner.step(0.0, scan, pose, vel, target);
    const StepResult& r = planner.step(0.1, scan, pose, vel, target);
    const Command c = r.command;
    ASSERT_TRUE(c.finite());
    ASSERT_LE(std::abs(c.v) + std::abs(c.omega) * 0.5 * p.track_width_m, p.max_v_mps + 1e-9);
    if (r.outcome == Outcome::kDriving && r.diagnostics.has_triangle && c.v > 0 &&
        !r.diagnostics.command_replaced) {
      ++driving;
      EXPECT_LE(brakingDistance(c.v, p.reactionTime(), p.max_acc_v_mps2),
                r.diagnostics.triangle.hit_distance - p.margin_m + 1e-9)
          << "trial " << trial;
    }
    // The independent sweep: fixed 2 ms steps, ramp to the command, hold, brake.
    std::vector<Vec2> hits;
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      if (std::isfinite(scan.ranges[i])) {
        const double a = pose.theta + scan.angles[i];
        hits.push_back(
            {pose.x + scan.ranges[i] * std::cos(a), pose.y + scan.ranges[i] * std::sin(a)});
      }
    }
    const Footprint fp = footprintOf(p);
    auto clearance = [&](const Pose2& q) {
      double best = kInf;
      for (const Vec2& h : hits) best = std::min(best, fp.distanceTo(q, h));
      return best;
    };
    auto sweep = [&](const Command& cmd) {
      Pose2 q = pose;
      Velocity v = vel;
      double worst = clearance(pose);
      const double h = 0.002;
      for (double t = 0; t < 5.0; t += h) {
        v = test::applyCommand(v, t < p.reactionTime() ? cmd : Command{}, p.max_acc_v_mps2,
                               p.max_acc_omega_radps2, h);
        q = integrate(q, v, h);
        worst = std::min(worst, clearance(q));
        if (t > p.reactionTime() && v.isZero()) break;
      }
      return worst;
    };
    const double now = clearance(pose);
    const double need = std::min(p.margin_m, now) - 0.005;
    const double braking = sweep(Command{});
    if (braking < need) {
      // Doomed by its start: even braking at once does not keep the clearance. The command
      // must then do no worse than braking.
      ++doomed;
      EXPECT_GE(sweep(c), braking - 0.005) << "trial " << trial;
      continue;
    }
    EXPECT_GE(sweep(c), need) << "trial " << trial << " v0 " << vel.v << " w0 " << vel.omega
                              << " cmd " << c.v << " " << c.omega << " now " << now << " "
                              << toString(r.outcome);
  }
  EXPECT_LT(doomed, 40);
  EXPECT_GT(driving, 40);
}

}  // namespace
}  // namespace colav::core

namespace colav::core {
namespace {

TEST(Planner, HitsAtTheFarEdgeOfAShiftedGridAreDrawn) {
  // At speed the grid reaches 1.5 half-grids (7.5 m) ahead; a wall 7 m ahead must be in it.
  SyntheticWorld w;
  w.addWall({7.0, -3}, {7.0, 3});
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  w.scan({0, 0, 0}, scan);
  Planner planner;
  const Velocity fast{2.0, 0, 0};
  planner.step(0.0, scan, {}, fast, {{20, 0, 0}, false});
  const StepResult& r = planner.step(0.1, scan, {}, fast, {{20, 0, 0}, false});
  EXPECT_DOUBLE_EQ(r.diagnostics.shift_fraction, 0.5);
  const Cell wall = r.diagnostics.grid.cellAt({7.0, 0.0});
  ASSERT_TRUE(r.diagnostics.grid.contains(wall));
  EXPECT_GE(r.diagnostics.grid.at(wall), kOccupied);
  EXPECT_LT(r.diagnostics.triangle.hit_distance, 7.0);
}

TEST(Planner, AScanMostlyWithoutReadingsIsBadInput) {
  Planner planner;
  LaserScan scan = roomScan({0, 0, 0});
  for (size_t i = 0; i < 200; ++i) scan.ranges[i] = kNaN;
  const StepResult& r = planner.step(0.0, scan, {}, {}, {{3, 0, 0}, false});
  EXPECT_EQ(r.outcome, Outcome::kBadInput);
  EXPECT_NE(r.message.find("200 of its 360 beams"), std::string::npos) << r.message;
  EXPECT_TRUE(r.command.isZero());
  LaserScan empty;
  EXPECT_EQ(planner.step(0.1, empty, {}, {}, {{3, 0, 0}, false}).outcome, Outcome::kBadInput);
  // Nothing returned at all (an open field: inf everywhere) is information, not a fault.
  LaserScan open = LaserScan::uniform(360, 2 * M_PI, 10.0);
  for (auto& range : open.ranges) range = kInf;
  EXPECT_EQ(planner.step(0.2, open, {}, {}, {{3, 0, 0}, false}).outcome, Outcome::kDriving);
  EXPECT_EQ(planner.step(0.3, open, {}, {}, {{1e12, 0, 0}, false}).outcome, Outcome::kBadInput);
}

TEST(Planner, TheRangeCutOffHidesNothingFromTheFootprintCheck) {
  // Cut-off 0.5 m: a wall 0.9 m ahead of the robot's front is not in the grid, but the
  // footprint check measures its clearance to it all the same.
  SyntheticWorld w;
  w.addWall({0.9 + 0.254 + 0.01, -2}, {0.9 + 0.254 + 0.01, 2}, 0.02);
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  w.scan({0, 0, 0}, scan);
  Params p;
  p.range_cutoff_m = 0.5;
  Planner planner(p);
  const StepResult& r = planner.step(0.0, scan, {}, {1.0, 0, 0}, {{5, 0, 0}, false});
  EXPECT_EQ(r.diagnostics.grid.at(r.diagnostics.grid.cellAt({1.164, 0.0})), kFree);
  EXPECT_NEAR(r.diagnostics.sweep.clearance_now, 0.9, 0.01);
  EXPECT_TRUE(sweepPasses(r.diagnostics.sweep, p.margin_m));
  EXPECT_LT(r.diagnostics.sweep.stop_pose.x + 0.254, 1.164);
}

TEST(Escape, OmniKeepsItsDirectionUnderTheSidewaysLimit) {
  Params p;
  p.drive = DriveType::kOmni;
  p.max_vy_mps = 0.05;
  const Command c = escapeCommand(p, 2.0 * M_PI / 3.0, false);  // 120 degrees
  EXPECT_NEAR(std::atan2(c.vy, c.v), 2.0 * M_PI / 3.0, 1e-9);
  EXPECT_LE(std::abs(c.vy), 0.05 + 1e-12);
}

// A person's command goes through the planner's own checks: driving at a wall it is slowed to
// what can still stop before it; backwards into the unseen rear it is refused; garbage is zero.
TEST(Planner, LimitCapsAPersonsCommandByTheSameChecks) {
  Params p;
  SyntheticWorld w;
  w.addWall({1.5, -2.0}, {1.5, 2.0});  // face at x = 1.45: 1.196 m from the robot's front
  const Pose2 pose{0, 0, 0};
  const Velocity moving{1.8, 0.0, 0.0};
  LaserScan scan = LaserScan::uniform(720, 1.5 * M_PI, 10.0);  // 270 degrees: the rear unseen
  w.scan(pose, scan);
  Planner planner(p);
  planner.step(0.0, scan, pose, moving, {{-3.0, 0.0, 0}, false});
  const Command fast = planner.limit(pose, moving, {2.0, 0.0, 0.0});
  EXPECT_LT(fast.v, 2.0);
  // Worked out here: the set-point held for a cycle and the reaction time, then full braking.
  const double hold = p.reactionTime() + p.reaction_time_s, acc = p.max_acc_v_mps2;
  double v = moving.v, x = 0.0;
  for (double t = 0.0; t < hold; t += 1e-4) {
    v += std::clamp(fast.v - v, -acc * 1e-4, acc * 1e-4);
    x += v * 1e-4;
  }
  x += v * v / (2.0 * acc);
  EXPECT_LE(x, 1.45 - p.halfLength() - p.margin_m + 0.01) << "commanded " << fast.v;

  const Command back = planner.limit(pose, {}, {-1.0, 0.0, 0.5});
  EXPECT_EQ(back.v, 0.0);
  EXPECT_EQ(back.omega, 0.5);
  EXPECT_TRUE(planner.limit(pose, {}, {kNaN, 0.0, 1.0}).isZero());
  EXPECT_EQ(planner.limit(pose, {}, {0.0, 0.0, 99.0}).omega, p.max_omega_radps);
}

}  // namespace
}  // namespace colav::core
