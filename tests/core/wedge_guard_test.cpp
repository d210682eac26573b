// The wedge guard of docs/algorithm.md §12.3-12.4: the swept-track memory a robot that does not
// see behind backs out along, and the line-up before a narrow passage.
#include "colav/core/wedge_guard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "colav/core/planner.hpp"
#include "colav/core/safety_filter.hpp"
#include "fixtures/synthetic_world.hpp"

namespace colav::core {
namespace {

Footprint jackal() {
  Footprint fp;
  fp.half_length = 0.254;
  fp.half_width = 0.215;
  return fp;
}

// Drives the track forwards along +x from x0 to x1 at heading 0, a pose every 2 cm (10 Hz at
// 0.2 m/s), stamped from t0.
double driveStraight(SweptTrack& track, const Footprint& fp, double x0, double x1, double t0) {
  double t = t0;
  for (double x = x0; x <= x1 + 1e-9; x += 0.02, t += 0.1) track.add(fp, {x, 0.0, 0.0}, t);
  return t;
}

TEST(SweptTrack, CoversWhereTheFootprintWasAndNothingBeyond) {
  SweptTrack track;
  track.reset(4.0);
  EXPECT_TRUE(track.empty());
  EXPECT_FALSE(track.covers(jackal(), {0, 0, 0}, -1e9));  // an empty track covers nothing
  const double t = driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  EXPECT_FALSE(track.empty());
  // Every pose driven through, and the footprint back 0.5 m along the way it came.
  EXPECT_TRUE(track.covers(jackal(), {1.0, 0.0, 0.0}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {0.0, 0.0, 0.0}, 0.0));
  // Behind where it started, beside the track and turned across it: never swept.
  EXPECT_FALSE(track.covers(jackal(), {-0.05, 0.0, 0.0}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {0.5, 0.05, 0.0}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {0.5, 0.0, M_PI_2}, 0.0));
  // A space swept long ago does not count: only what was swept at or after `since`.
  EXPECT_FALSE(track.covers(jackal(), {0.0, 0.0, 0.0}, t - 1.0));
  EXPECT_TRUE(track.covers(jackal(), {1.0, 0.0, 0.0}, t - 1.0));
}

TEST(SweptTrack, ATurnInPlaceSweepsItsDiscAndAJumpIsNotFilledIn) {
  SweptTrack track;
  track.reset(4.0);
  // A half turn on the spot, in steps of 0.1 rad: the footprint at every angle in between.
  for (int k = 0; k <= 31; ++k) track.add(jackal(), {0.0, 0.0, 0.1 * k}, 0.1 * k);
  EXPECT_TRUE(track.covers(jackal(), {0.0, 0.0, M_PI_4}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {0.0, 0.0, 1.23}, 0.0));
  // A teleport (odometry reset) 2 m away: its end is marked, the 2 m between are not.
  track.add(jackal(), {2.0, 0.0, M_PI}, 4.0);
  EXPECT_TRUE(track.covers(jackal(), {2.0, 0.0, M_PI}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {1.0, 0.0, M_PI}, 0.0));
}

TEST(SweptTrack, FollowsTheRobotInABoundedWindowAndForgetsWhatFallsOut) {
  SweptTrack track;
  track.reset(4.0);  // the robot stays in the middle half: at least 1 m of track behind it
  const double t = driveStraight(track, jackal(), 0.0, 5.0, 0.0);
  EXPECT_TRUE(track.covers(jackal(), {5.0, 0.0, 0.0}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {4.0, 0.0, 0.0}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));  // out of the window: forgotten
  (void)t;
}

TEST(SweptTrack, AReversedSweepInsideTheTrackIsCoveredOneLeavingItIsNot) {
  SweptTrack track;
  track.reset(4.0);
  driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  SweepSettings s;  // 0.15 s hold, 2 m/s^2
  const Pose2 here{1.0, 0.0, 0.0};
  // Backing up at 0.2 m/s: 3 cm of hold and 1 cm of braking, inside the 1 m driven.
  EXPECT_TRUE(track.coversSweep(jackal(), here, {}, {-0.2, 0.0, 0.0}, s, 0.0));
  // Backing while turning swings the rear corners off the straight track.
  EXPECT_FALSE(track.coversSweep(jackal(), here, {}, {-0.2, 0.0, 1.0}, s, 0.0));
  // At the track's start the sweep leaves it by 4 cm (two of its cells).
  const Pose2 start{0.0, 0.0, 0.0};
  EXPECT_FALSE(track.coversSweep(jackal(), start, {}, {-0.2, 0.0, 0.0}, s, 0.0));
  // Forgotten space: none of it is there to back into.
  EXPECT_FALSE(track.coversSweep(jackal(), here, {}, {-0.2, 0.0, 0.0}, s, 100.0));
}

TEST(SweptTrack, BackingUpBlindIsAllowedOnlyAlongTheTrack) {
  Params p;
  SweptTrack track;
  track.reset(4.0);
  driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  SafetyInput in;
  in.params = &p;
  in.footprint = jackal();
  in.pose = {1.0, 0.0, 0.0};
  in.back_seen = false;
  const Command back{-0.2, 0.0, 0.0};
  EXPECT_FALSE(SafetyFilter::backAllowed(in, back));  // no track: never blind
  in.track = &track;
  in.track_since = 0.0;
  EXPECT_TRUE(SafetyFilter::backAllowed(in, back));
  EXPECT_TRUE(SafetyFilter::backAllowed(in, {0.2, 0.0, 0.0}));  // forwards: not its business
  in.pose = {0.5, 0.3, 0.0};  // beside the track
  EXPECT_FALSE(SafetyFilter::backAllowed(in, back));
  in.back_seen = true;  // a laser that sees behind needs no track
  EXPECT_TRUE(SafetyFilter::backAllowed(in, back));
  // With the track allowed, the filter's creep away backs out of a wedge it could not before:
  // the front 1.5 cm from a wall, no room to turn, a turn wanted.
  in.back_seen = false;
  in.pose = {1.0, 0.0, 0.0};
  std::vector<Vec2> wall, wall_robot;
  for (double y = -1.0; y <= 1.0; y += 0.01) {
    wall.push_back({1.0 + 0.254 + 0.015, y});
    wall_robot.push_back({0.254 + 0.015, y});
  }
  in.points = wall;
  in.points_robot = wall_robot;
  SafetyFilter filter;
  const SafetyVerdict with_track = filter.check(in, {0.0, 0.0, 1.0});
  EXPECT_LT(with_track.command.v, 0.0);
  in.track = nullptr;
  const SafetyVerdict blind = filter.check(in, {0.0, 0.0, 1.0});
  EXPECT_TRUE(blind.command.isZero());
}

TEST(SweptTrack, ForgetsWhereItHasSinceSeenAHitOrAMover) {
  // Review finding 1: the track outlived every hit and mover seen in it since.
  SweptTrack track;
  track.reset(4.0);
  driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  ASSERT_TRUE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));
  ASSERT_TRUE(track.covers(jackal(), {0.15, 0.0, 0.0}, 0.0));
  const std::vector<Vec2> hit{{0.5, 0.1}};
  track.forgetSeen(hit, {});
  EXPECT_FALSE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {1.0, 0.0, 0.0}, 0.0));  // far from it: still swept
  // No pose the track still covers reaches the hit (the cells cleared reach far enough).
  for (double x = 0.1; x <= 0.9; x += 0.003) {
    for (double y = -0.2; y <= 0.2; y += 0.007) {
      for (const double th : {0.0, 0.05, -0.05}) {
        const Pose2 pose{x, y, th};
        if (track.covers(jackal(), pose, 0.0)) {
          EXPECT_GT(jackal().distanceTo(pose, hit[0]), 0.0) << x << " " << y;
        }
      }
    }
  }
  // A mover's disc now and where it is predicted.
  MovingDisc m;
  m.position = {0.9, 0.6};
  m.velocity = {0.0, -0.5};
  m.radius = 0.2;
  m.horizon_s = 1.2;  // reaches (0.9, 0.0)
  track.forgetSeen({}, std::span<const MovingDisc>(&m, 1));
  EXPECT_FALSE(track.covers(jackal(), {1.0, 0.0, 0.0}, 0.0));
  EXPECT_TRUE(track.covers(jackal(), {0.15, 0.0, 0.0}, 0.0));
}

// Whether cell (x, y) (absolute, kCell a side) was swept at or after `since`: a disc small
// enough to hold that cell's centre alone.
bool cellSwept(const SweptTrack& track, int x, int y, double since) {
  Footprint dot;
  dot.radius = 0.25 * SweptTrack::kCell;
  return track.covers(dot, {(x + 0.5) * SweptTrack::kCell, (y + 0.5) * SweptTrack::kCell, 0.0},
                      since);
}

TEST(SweptTrack, ForgettingClearsExactlyTheCellsNearEveryHitAcrossRecentring) {
  // forgetSeen skips the hits near no swept cell (most lie where the robot never stood). The
  // cells it clears must still be exactly those within kHitClear of a hit seen since the cell
  // was last swept, cell by cell, also after the window has moved with the robot.
  SweptTrack track, kept;  // the same drive; `kept` forgets nothing
  track.reset(3.0);
  kept.reset(3.0);
  std::uint64_t state = 12345;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  constexpr int kCycles = 80;
  std::vector<std::vector<Vec2>> hits(kCycles);
  Pose2 pose{0.0, 0.0, 0.0};
  for (int k = 0; k < kCycles; ++k) {
    // A wandering drive, 4 cm a cycle: the 3 m window recentres along it.
    pose = {pose.x + 0.04 * std::cos(pose.theta), pose.y + 0.04 * std::sin(pose.theta),
            pose.theta + uniform(-0.1, 0.15)};
    track.add(jackal(), pose, 0.1 * k);
    kept.add(jackal(), pose, 0.1 * k);
    // Hits all around, a quarter of them on or beside the track.
    for (int i = 0; i < 40; ++i) {
      const double r = i < 10 ? uniform(0.0, 0.4) : uniform(0.2, 3.0);
      const double a = uniform(-M_PI, M_PI);
      hits[static_cast<size_t>(k)].push_back({pose.x + r * std::cos(a), pose.y + r * std::sin(a)});
    }
    track.forgetSeen(hits[static_cast<size_t>(k)], {});
  }
  const int cx = static_cast<int>(std::floor(pose.x / SweptTrack::kCell));
  const int cy = static_cast<int>(std::floor(pose.y / SweptTrack::kCell));
  const double r2 = SweptTrack::kHitClear * SweptTrack::kHitClear;
  int swept = 0, cleared = 0;
  for (int y = cy - 80; y <= cy + 80; ++y) {
    for (int x = cx - 80; x <= cx + 80; ++x) {
      if (!cellSwept(kept, x, y, 0.0)) {
        EXPECT_FALSE(cellSwept(track, x, y, 0.0)) << x << " " << y;
        continue;
      }
      ++swept;
      // The cycle of its last sweep; the hits of that cycle and later were seen after it.
      int last = 0;
      while (last + 1 < kCycles && cellSwept(kept, x, y, 0.1 * (last + 1))) ++last;
      bool near = false;
      for (int k = last; k < kCycles && !near; ++k) {
        for (const Vec2& h : hits[static_cast<size_t>(k)]) {
          const double dx = (x + 0.5) * SweptTrack::kCell - h.x();
          const double dy = (y + 0.5) * SweptTrack::kCell - h.y();
          near = near || dx * dx + dy * dy <= r2;
        }
      }
      EXPECT_EQ(cellSwept(track, x, y, 0.0), !near) << x << " " << y;
      cleared += near ? 1 : 0;
    }
  }
  EXPECT_GT(swept, 1000);
  EXPECT_GT(cleared, 20);
  EXPECT_LT(cleared, swept);
}

TEST(SweptTrack, AGapInTimeStartsItAfreshNothingInBetweenIsFilledIn) {
  // Review finding 6: a displacement after missed cycles was filled in as if driven.
  SweptTrack track;
  track.reset(4.0);
  const double t = driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  ASSERT_TRUE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));
  // One second later, 0.3 m to the side (a localisation correction): not a sideways drive.
  track.add(jackal(), {1.0, 0.3, 0.0}, t + 1.0);
  EXPECT_TRUE(track.covers(jackal(), {1.0, 0.3, 0.0}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {1.0, 0.15, 0.0}, 0.0));
  EXPECT_FALSE(track.covers(jackal(), {0.5, 0.0, 0.0}, 0.0));  // the old frame: forgotten
}

TEST(SafetyFilter, EveryBackwardCandidateKeepsTheTrackRuleWhenBlind) {
  // Review finding 2: the filter's fallbacks ({v, 0}, {v/3, 0}, creeps) skipped the track rule.
  Params p;
  SweptTrack track;
  track.reset(4.0);
  driveStraight(track, jackal(), 0.0, 1.0, 0.0);
  SafetyInput in;
  in.params = &p;
  in.footprint = jackal();
  in.pose = {1.0, 0.0, 0.0};
  in.back_seen = false;
  SafetyFilter filter;
  SweepResult r;
  SafetyVerdict v;
  // No track: nothing backwards passes, whatever the path.
  EXPECT_FALSE(filter.passes(in, {-0.2, 0.0, 0.0}, &r));
  EXPECT_TRUE(filter.limit(in, {-0.2, 0.0, 0.8}, &v));
  EXPECT_GE(v.command.v, 0.0);
  EXPECT_GE(filter.check(in, {-0.2, 0.0, 0.0}).command.v, 0.0);
  // Along the track straight: allowed, but blind only at escape_v at most.
  in.track = &track;
  EXPECT_TRUE(filter.passes(in, {-p.escape_v_mps, 0.0, 0.0}, &r));
  EXPECT_FALSE(filter.passes(in, {-0.5, 0.0, 0.0}, &r));
  EXPECT_FALSE(SafetyFilter::backAllowed(in, {-0.5, 0.0, 0.0}));
  // A backward curve off the straight track: its straight fallback may go, the curve may not.
  ASSERT_TRUE(filter.limit(in, {-p.escape_v_mps, 0.0, 1.0}, &v));
  EXPECT_TRUE(v.command.v >= 0.0 || v.command.omega == 0.0) << v.command.omega;
  in.back_seen = true;  // seeing behind: the track is not needed
  EXPECT_TRUE(filter.passes(in, {-0.5, 0.0, 0.0}, &r));
}

TEST(TurnInPlace, FitsInTheOpenAndNotWithAPostBesideACorner) {
  const Footprint fp = jackal();
  EXPECT_TRUE(canTurnInPlace({}, fp, {0, 0}, 0.0, M_PI, 0.03));
  // A post ahead, a little left: inside the circumradius (0.333 m), 4.6 cm from the front.
  const std::vector<Vec2> post{{0.30, 0.12}};
  EXPECT_GT(fp.distanceTo({0, 0, 0}, post[0]), 0.03);
  // Turning left brings it in front of the bumper; turning right swings the front-left corner
  // through it.
  EXPECT_TRUE(canTurnInPlace(post, fp, {0, 0}, 0.0, 0.3, 0.03));
  EXPECT_FALSE(canTurnInPlace(post, fp, {0, 0}, 0.0, -1.0, 0.03));
}

// A wall across x = 3.5 with a 0.63 m door centred on y = 0 (doorway_oblique's), as hits every
// 1 cm on both faces.
std::vector<Vec2> doorWall() {
  std::vector<Vec2> pts;
  for (double y = -3.0; y <= 3.0; y += 0.01) {
    if (std::abs(y) < 0.315) continue;
    pts.push_back({3.45, y});
    pts.push_back({3.55, y});
  }
  for (double x = 3.45; x <= 3.55; x += 0.01) {
    pts.push_back({x, 0.315});
    pts.push_back({x, -0.315});
  }
  return pts;
}

TEST(LineUp, AnOffAxisApproachAimsInFrontOfTheDoorNotThroughItsPost) {
  const std::vector<Vec2> wall = doorWall();
  // The path of an A* on the bare grid: diagonally to the door, a point in front of it on the
  // axis, a point in the door's mouth 9 cm off the axis, then through.
  const std::vector<Vec2> path{{1.2, -1.4}, {2.0, -0.9}, {2.6, -0.3}, {2.95, 0.05},
                               {3.27, -0.09}, {3.48, -0.09}, {3.7, 0.0}, {4.1, 0.0}, {5.8, 1.2}};
  // From the start the body reaches the mouth point straight, by a hair; there it could neither
  // turn in place nor drive on into the door straight (its side would touch the post): the
  // point in front of the door, where it can turn, is the aim.
  const size_t from_start = lastStraightReach(wall, path[0], path, jackal(), 0.03);
  EXPECT_EQ(path[from_start], path[3]) << from_start;
  // Lined up on the axis in front of the door: straight through to the far side.
  const std::vector<Vec2> on_axis{{2.95, 0.0}, {3.48, 0.0}, {3.7, 0.0}, {4.1, 0.0}, {5.8, 1.2}};
  const size_t lined_up = lastStraightReach(wall, on_axis[0], on_axis, jackal(), 0.03);
  EXPECT_GE(lined_up, 3u);
  // In the open nothing is capped: the path's end.
  EXPECT_EQ(lastStraightReach({}, path[0], path, jackal(), 0.03), path.size() - 1);
  // A round robot of the same width lines up the same way (its strip is its diameter).
  Footprint round;
  round.radius = 0.26;
  EXPECT_LT(lastStraightReach(wall, path[0], path, round, 0.03), 5u);
}

// The planner's own wiring: a robot with a 270 degree laser drives 1 m down a corridor; a person
// backing it up is let through along the track it came, and refused without the track, or 0.3 m
// beside it (nothing there was ever swept).
TEST(SweptTrack, ThePlannerLetsABlindRobotBackUpAlongTheWayItCame) {
  for (const double memory : {30.0, 0.0}) {
    Params p;
    p.backout_memory_s = memory;
    test::SyntheticWorld w;
    w.addWall({-2.0, 0.6}, {4.0, 0.6});
    w.addWall({-2.0, -0.6}, {4.0, -0.6});
    Planner planner(p);
    LaserScan scan = LaserScan::uniform(720, 1.5 * M_PI, 10.0);  // the rear unseen
    const Target goal{{3.5, 0.0, 0.0}, false};
    w.scan({0, 0, 0}, scan);
    planner.step(0.0, scan, {0, 0, 0}, {}, goal);
    double t = 0.0;
    for (double x = 0.02; x <= 1.0 + 1e-9; x += 0.02) {
      t += 0.1;
      w.scan({x, 0, 0}, scan);
      planner.step(t, scan, {x, 0, 0}, {0.2, 0.0, 0.0}, goal);
    }
    EXPECT_EQ(planner.limit({1.0, 0.3, 0}, {}, {-0.2, 0.0, 0.0}).v, 0.0) << "beside the track";
    const Command back = planner.limit({1.0, 0, 0}, {}, {-0.2, 0.0, 0.0});
    if (memory > 0.0) {
      EXPECT_LT(back.v, 0.0) << "along the track";
    } else {
      EXPECT_EQ(back.v, 0.0) << "never blind";
    }
  }
}

// A turn in place swings the rear corners through space a 180 degree laser last saw a while
// ago (doorway_oblique_180_left15: a rear corner turned into the door post 3 s after the post
// left the laser's view, when the memory had forgotten it). Hits the laser does not see now are
// kept `unseen_memory` seconds for the checks: a person holding a clockwise turn turns the robot
// until the post is a margin away, no farther. With unseen_memory = 0 (as before) the post is
// forgotten and the robot turned into it.
TEST(HitMemory, AnUnseenPostStopsATurnInPlaceLongAfterTheLaserLeftIt) {
  test::SyntheticWorld w;
  w.circles.push_back({{-0.17, 0.30}, 0.03});  // 5.5 cm beside the left side, near its rear
  const Footprint fp = jackal();
  ASSERT_GT(w.clearance(fp, {0, 0, 0}), 0.05);
  ASSERT_LT(w.clearance(fp, {0, 0, -0.35}), 0.0);  // a clockwise turn of 20 degrees touches it
  for (const double unseen : {30.0, 0.0}) {
    SCOPED_TRACE(unseen);
    Params p;
    p.unseen_memory_s = unseen;
    Planner planner(p);
    LaserScan scan = LaserScan::uniform(360, M_PI, 10.0);  // the front half
    const Target goal{{3.0, 0.0, 0.0}, false};
    double t = 0.0;
    // Facing +y the laser sees the post; it turns to +x over a second (the post leaves its view
    // at about 35 degrees) and stands there for 4 s.
    Pose2 pose;
    for (int k = 0; k <= 50; ++k, t += 0.1) {
      pose = {0.0, 0.0, std::max(0.0, M_PI / 2 * (1.0 - k / 10.0))};
      w.scan(pose, scan);
      planner.step(t, scan, pose, {}, goal);
    }
    // Then a person holds a clockwise turn for 2 s (the robot reaches what it is let at 4
    // rad/s^2).
    Velocity vel;
    double least = w.clearance(fp, pose), turned = 0.0;
    for (int k = 0; k < 20; ++k, t += 0.1) {
      const Command cmd = planner.limit(pose, vel, {0.0, 0.0, -1.0});
      const double omega = std::clamp(cmd.omega, vel.omega - 0.4, vel.omega + 0.4);
      pose.theta += omega * 0.1;
      turned += omega * 0.1;
      vel.omega = omega;
      least = std::min(least, w.clearance(fp, pose));
      w.scan(pose, scan);
      planner.step(t, scan, pose, vel, goal);
    }
    if (unseen > 0.0) {
      EXPECT_GE(least, 0.02) << "turned " << turned << " rad";
      EXPECT_LT(turned, -0.05) << "the turn was let go on until the post was near";
    } else {
      EXPECT_LT(least, 0.0) << "forgotten after `memory`: the flaw this fixes";
    }
  }
}

}  // namespace
}  // namespace colav::core
