// Evasion (docs/algorithm.md §4.2) called alone: microsecond tests of its rules on a robot
// standing in an open field or before a wall, a predicted disc coming at it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "colav/core/evasion.hpp"
#include "colav/core/footprint_check.hpp"
#include "colav/core/safety_filter.hpp"

namespace colav::core {
namespace {

MovingDisc walker(Vec2 at, Vec2 velocity, double radius = 0.35) {
  MovingDisc d;
  d.position = at;
  d.velocity = velocity;
  d.radius = radius;
  d.growth_mps = 0.05;
  d.horizon_s = 2.0;
  return d;
}

// A robot at the origin heading +x, standing, with the given hits and movers.
struct Field {
  Params params;
  std::vector<Vec2> points;  // the robot stands at the origin, heading +x: the same in its frame
  std::vector<MovingDisc> movers;
  bool back_seen = false;
  SafetyInput input() const {
    SafetyInput in;
    in.params = &params;
    in.footprint = footprintOf(params);
    in.points = points;
    in.points_robot = points;
    in.back_seen = back_seen;
    in.movers = movers;
    return in;
  }
  // What the planner would send: standing still, with its (trivial) sweep.
  SafetyVerdict standing() {
    SafetyVerdict v;
    (void)filter.passes(input(), {}, &v.sweep);
    return v;
  }
  SafetyFilter filter;
};

double staticMinClearance(const Field& f, const Command& c) {
  FootprintChecker checker;
  SweepSettings s;
  s.hold_s = f.params.reactionTime();
  s.acc_v = f.params.max_acc_v_mps2;
  s.acc_omega = f.params.max_acc_omega_radps2;
  s.latency_s = f.params.reaction_time_s;
  s.margin_m = f.params.margin_m;
  return checker.sweep(footprintOf(f.params), {}, {}, c, s, f.points, {}).min_clearance;
}

TEST(RestingClearance, FollowsTheDiscToItsHorizonAndNoFurther) {
  const Footprint fp = footprintOf(Params{});
  const std::vector<MovingDisc> none;
  EXPECT_EQ(restingClearance(fp, {}, 0.0, none), std::numeric_limits<double>::infinity());
  // Coming head-on from 3 m at 1 m/s: within its 2 s horizon it gets to 1 m, no nearer.
  const std::vector<MovingDisc> head_on{walker({3.0, 0.0}, {-1.0, 0.0})};
  const double front = fp.half_length;
  EXPECT_NEAR(restingClearance(fp, {}, 0.0, head_on), 1.0 - front - (0.35 + 0.1), 1e-9);
  // Seen from after its horizon, it stands where the horizon left it.
  EXPECT_NEAR(restingClearance(fp, {}, 5.0, head_on), 1.0 - front - (0.35 + 0.1), 1e-9);
  // Going away, the nearest is now.
  const std::vector<MovingDisc> away{walker({3.0, 0.0}, {1.0, 0.0})};
  EXPECT_NEAR(restingClearance(fp, {}, 0.0, away), 3.0 - front - 0.35, 1e-9);
}

// Review finding 10: a step that does not advance, or an endless horizon, ends (this hung).
TEST(RestingClearance, EndsForAnyStepAndHorizon) {
  const Footprint fp = footprintOf(Params{});
  std::vector<MovingDisc> away{walker({3.0, 0.0}, {1.0, 0.0})};
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(restingClearance(fp, {}, 0.0, away, 0.0), 3.0 - fp.half_length - 0.35, 1e-9);
  EXPECT_NEAR(restingClearance(fp, {}, 0.0, away, -1.0), 3.0 - fp.half_length - 0.35, 1e-9);
  away[0].horizon_s = inf;
  EXPECT_TRUE(std::isfinite(restingClearance(fp, {}, 0.0, away, 0.05, inf)));
  away[0].horizon_s = 1e12;
  EXPECT_TRUE(std::isfinite(restingClearance(fp, {}, 1e12, away, 0.05, 2e12)));
}

TEST(Evasion, ThreatenedOnlyByADiscThatReachesTheRobotAtRest) {
  Field f;
  f.movers = {walker({2.0, 0.0}, {-1.5, 0.0})};  // head-on, on it within the horizon
  EXPECT_TRUE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  f.movers = {walker({2.0, 0.0}, {1.5, 0.0})};  // walking away
  EXPECT_FALSE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  f.movers = {walker({4.0, -3.0}, {0.0, 1.0})};  // crossing 4 m ahead
  EXPECT_FALSE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  f.movers.clear();
  EXPECT_FALSE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
}

// A mover on a curve (the track's turn rate, docs/tracking.md): where it gets if it keeps
// turning, a quarter of a circle of 1 m from (-1, 1) heading +x to the robot at the origin.
TEST(MovingDisc, KeepsTurningAtTheTracksTurnRateToItsHorizon) {
  MovingDisc d = walker({-1.0, 1.0}, {1.2, 0.0});
  const double quarter = 0.5 * M_PI / 1.2;
  EXPECT_NEAR((d.curvedAt(quarter) - d.at(quarter)).norm(), 0.0, 1e-12);  // not turning: at()
  d.turn_radps = -1.2;  // clockwise, a circle of 1 m round (-1, 0)
  EXPECT_NEAR(d.curvedAt(quarter).x(), 0.0, 1e-9);
  EXPECT_NEAR(d.curvedAt(quarter).y(), 0.0, 1e-9);
  EXPECT_NEAR((d.curvedAt(0.3) - Vec2(-1.0, 0.0)).norm(), 1.0, 1e-9);  // on the circle
  EXPECT_NEAR((d.curvedAt(9.0) - d.curvedAt(d.horizon_s)).norm(), 0.0, 1e-12);
}

// dynabarn_hard_005: a cylinder curving round towards where the robot stands. Its straight way
// passes 1 m to the side; kept to its curve, it comes onto the robot within the horizon. Evasion
// counts the nearer of the two, so the robot is threatened, and a way out scores against both.
TEST(Evasion, ThreatenedByAMoverThatKeepsTurningTowardsTheRobot) {
  Field f;
  f.movers = {walker({-1.0, 1.0}, {1.2, 0.0})};
  EXPECT_FALSE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  f.movers[0].turn_radps = 1.2;  // turning away (left): no threat either
  EXPECT_FALSE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  f.movers[0].turn_radps = -1.2;  // turning right, onto the robot
  EXPECT_TRUE(Evasion::threatened(f.input(), f.standing().sweep, Evasion::kNeedM));
  const Footprint fp = footprintOf(f.params);
  EXPECT_LT(restingClearance(fp, {}, 0.0, f.movers), 0.0);
  Evasion e;
  SafetyVerdict out;
  ASSERT_TRUE(e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out));
  EXPECT_GT(e.judge(f.input(), out.command, Evasion::kHoldS, {10, 0}).score,
            e.judge(f.input(), {}, Evasion::kHoldS, {10, 0}).score + Evasion::kGainM);
}

TEST(Evasion, NothingToDoWithoutAMoverOrAThreat) {
  Field f;
  Evasion e;
  SafetyVerdict out;
  EXPECT_FALSE(e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out));
  f.movers = {walker({0.0, 5.0}, {0.0, 1.0})};  // behind the robot's left, going away
  EXPECT_FALSE(e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out));
}

// A walker crossing from the robot's left straight through where it stands: standing, it is
// walked into; the way out drives forwards (the laser does not see behind) out of the disc's
// way, leaving clearly more room than standing, and keeps the margin to every hit.
TEST(Evasion, StepsOutOfTheWayOfAWalkerCrossingThroughTheRobot) {
  Field f;
  f.movers = {walker({0.0, 2.0}, {0.0, -1.2})};
  Evasion e;
  const SafetyInput in = f.input();
  const double standing = e.judge(in, {}, Evasion::kHoldS, {10, 0}).score;
  EXPECT_LT(standing, 0.0);  // walked into
  SafetyVerdict out;
  ASSERT_TRUE(e.evade(in, f.filter, {10, 0}, f.standing(), &out));
  EXPECT_TRUE(out.replaced);
  EXPECT_GT(out.command.v, 0.0);
  const double away = e.judge(in, out.command, Evasion::kHoldS, {10, 0}).score;
  EXPECT_GT(away, standing + Evasion::kGainM);
  EXPECT_GE(away, Evasion::kNeedM);
  // Never a speed it cannot brake from: the one-cycle sweep keeps the margin (no hits here,
  // and the walker is still 2 m off).
  EXPECT_TRUE(sweepPasses(out.sweep, f.params.margin_m));
}

TEST(Evasion, BacksOffOnlyWhereTheLaserSees) {
  Field f;
  f.movers = {walker({3.0, 0.0}, {-1.2, 0.0})};  // head-on: on the robot within 2 s
  for (double y = -3.0; y <= 3.0; y += 0.02) {  // a corridor 1.2 m wide along x
    f.points.push_back({y * 2, 0.6});
    f.points.push_back({y * 2, -0.6});
  }
  Evasion e;
  SafetyVerdict out;
  f.back_seen = false;
  if (e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out)) {
    EXPECT_GE(out.command.v, 0.0);
  }
  f.back_seen = true;
  ASSERT_TRUE(e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out));
  EXPECT_LT(out.command.v, 0.0);  // in a corridor, away from it is backwards
  EXPECT_GE(staticMinClearance(f, out.command), f.params.margin_m - 1e-9);
}

// A wall 0.2 m before the robot's front and a walker from the left: any way out keeps the
// margin to the wall in its one-cycle sweep, and in its held judgement too.
TEST(Evasion, NeverDrivesIntoAHitToGetAway) {
  Field f;
  const double wall = footprintOf(f.params).half_length + 0.2;
  for (double y = -3.0; y <= 3.0; y += 0.02) f.points.push_back({wall, y});
  f.movers = {walker({0.0, 2.0}, {0.0, -1.2})};
  Evasion e;
  SafetyVerdict out;
  if (e.evade(f.input(), f.filter, {10, 0}, f.standing(), &out)) {
    EXPECT_GE(staticMinClearance(f, out.command), f.params.margin_m - 1e-9);
    EXPECT_TRUE(sweepPasses(out.sweep, f.params.margin_m) ||
                out.sweep.min_clearance >= -1e-9);
  }
}

// Review finding 3: when even braking cannot keep the margin to a mover, a way out is taken
// only slowly (escape_v at most), and comes no nearer to any one disc than braking would.
TEST(Evasion, ALooserWayOutIsSlowAndNoNearerToAnyDisc) {
  Field f;
  f.back_seen = true;
  Evasion e;
  int loose = 0;
  for (double x = -0.6; x <= 0.61; x += 0.1) {
    for (double y = 0.6; y <= 1.01; y += 0.05) {
      f.movers = {walker({x, y}, {0.0, -1.5})};
      const SafetyInput here = f.input();
      SafetyVerdict out;
      if (!e.evade(here, f.filter, {10, 0}, f.standing(), &out)) continue;
      SweepResult r;
      if (f.filter.passes(here, out.command, &r)) continue;
      ++loose;
      EXPECT_LE(std::max(std::abs(out.command.v), std::abs(out.command.vy)),
                f.params.escape_v_mps + 1e-9) << x << " " << y;
    }
  }
  EXPECT_GT(loose, 0) << "loose";  // the case is exercised
}

// Review finding 4: no way out drives or swings into a bearing the laser does not see.
TEST(Evasion, NeverTurnsIntoABearingTheLaserDoesNotSee) {
  Field f;
  const double wall = footprintOf(f.params).half_length + 0.6;
  for (double y = -3.0; y <= 3.0; y += 0.02) f.points.push_back({wall, y});
  f.movers = {walker({-0.3, 2.0}, {0.0, -1.2})};
  Evasion e;
  for (const int side : {1, -1}) {
    SafetyInput in = f.input();
    // Blind from 0.4 rad to 2.5 rad on one side (e.g. a mast), seen elsewhere ahead.
    static int blind_side;
    blind_side = side;
    in.sees = [](const void*, double a) {
      const double b = wrapAngle(a) * blind_side;
      return !(b > 0.4 && b < 2.5) && std::abs(wrapAngle(a)) < 2.4;
    };
    SafetyVerdict out;
    if (!e.evade(in, f.filter, {10, 0}, f.standing(), &out)) continue;
    const double hold_end = f.params.reaction_time_s + Evasion::kHoldS;
    for (int k = 0; k <= 20; ++k) {
      const double way = out.command.v < 0 ? M_PI : 0.0;
      const double bearing = way + out.command.omega * hold_end * k / 20;
      EXPECT_TRUE(in.sees(nullptr, bearing)) << side << " " << out.command.omega;
    }
  }
}

// Review finding 5: a way out obeys the planner's limits: the wheels' top speed of a
// differential robot, and escape_v in a narrow passage.
TEST(Evasion, KeepsTheWheelLimitAndTheNarrowPassageSpeed) {
  Field f;
  f.params.track_width_m = 0.5;
  f.movers = {walker({0.0, 2.0}, {0.0, -1.2})};
  Evasion e;
  SafetyInput in = f.input();
  SafetyVerdict out;
  ASSERT_TRUE(e.evade(in, f.filter, {10, 0}, f.standing(), &out));
  EXPECT_LE(std::abs(out.command.v) + std::abs(out.command.omega) * 0.25,
            f.params.max_v_mps + 1e-9);
  in.narrow = true;
  if (e.evade(in, f.filter, {10, 0}, f.standing(), &out)) {
    EXPECT_LE(std::abs(out.command.v), f.params.escape_v_mps + 1e-9);
    EXPECT_LE(std::abs(out.command.omega), f.params.escape_omega_radps + 1e-9);
  }
}

}  // namespace
}  // namespace colav::core
