// Closed-loop drives of the planner alone: an exact laser over circles and boxes, ideal
// kinematics, the planner's own commands fed back.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "colav/core/planner.hpp"
#include "fixtures/shared_data.hpp"
#include "fixtures/synthetic_world.hpp"

namespace colav::core {
namespace {

using test::SyntheticWorld;

struct DriveLog {
  double max_speed = 0.0;
  double min_clearance = 1e9;
  bool reached = false;
  double time = 0.0;
  int cycles = 0;
  Pose2 final_pose;
  int escapes = 0;
  double driven = 0.0;       ///< path length, m
  Outcome last = Outcome::kDriving;
  double still_since = -1.0; ///< since when the robot has stood still (-1: moving at the end)
};

DriveLog drive(const SyntheticWorld& world, const Params& params, Pose2 pose, const Target& target,
               double duration_s, int beams = 360, double fov = 2 * M_PI) {
  Planner planner(params);
  LaserScan scan = LaserScan::uniform(beams, fov, 10.0);
  Velocity vel;
  DriveLog log;
  const Footprint fp = footprintOf(params);
  const double dt = params.dt_s;
  const int substeps = 10;
  for (double t = 0.0; t < duration_s; t += dt) {
    world.scan(pose, scan);
    const StepResult& r = planner.step(t, scan, pose, vel, target);
    ++log.cycles;
    if (std::getenv("COLAV_TRACE") != nullptr) {
      std::printf(
          "t=%.1f pose=(%.2f %.2f %.2f) v=%.2f w=%.2f out=%s cmd=(%.2f %.2f) dw=%.2f dc=%.2f "
          "dp=%.2f hit=%.2f a=%.2f reuse=%d path=%zu %s\n",
          t, pose.x, pose.y, pose.theta, vel.v, vel.omega, std::string(toString(r.outcome)).c_str(),
          r.command.v, r.command.omega, r.diagnostics.triangle.d_w, r.diagnostics.triangle.d_c,
          r.diagnostics.triangle.d_p, r.diagnostics.triangle.hit_distance,
          r.diagnostics.triangle.alpha, static_cast<int>(r.diagnostics.path_reused),
          r.diagnostics.smoothed_path.size(), r.message.c_str());
      if (std::getenv("COLAV_TRACE_CELL"))
        std::printf(
            "   robot cell %d,%d value %d (pose cell %d,%d) replaced %d planned (%.2f %.2f)\n",
            r.diagnostics.robot_cell.x, r.diagnostics.robot_cell.y,
            int(r.diagnostics.grid.at(r.diagnostics.robot_cell)),
            r.diagnostics.grid.cellAt(pose.position()).x,
            r.diagnostics.grid.cellAt(pose.position()).y, int(r.diagnostics.command_replaced),
            r.diagnostics.planned.v, r.diagnostics.planned.omega);
      if (std::getenv("COLAV_TRACE_PATH") != nullptr) {
        for (const auto& p : r.diagnostics.smoothed_path)
          std::printf("   (%.3f %.3f)", p.x(), p.y());
        std::printf("  local=(%.3f %.3f) in_grid=%d\n", r.diagnostics.local_target.x(),
                    r.diagnostics.local_target.y(), int(r.diagnostics.target_in_grid));
      }
    }
    if (r.outcome == Outcome::kEscaping) ++log.escapes;
    log.last = r.outcome;
    const bool still = std::hypot(vel.v, vel.vy) < 0.01 && std::abs(vel.omega) < 0.01;
    if (!still) log.still_since = -1.0;
    else if (log.still_since < 0) log.still_since = t;
    if (r.outcome == Outcome::kReached) {
      log.reached = true;
      log.time = t;
      break;
    }
    for (int k = 0; k < substeps; ++k) {
      vel = test::applyCommand(vel, r.command, params.max_acc_v_mps2, params.max_acc_omega_radps2,
                               dt / substeps);
      const Pose2 next = integrate(pose, vel, dt / substeps);
      log.driven += std::hypot(next.x - pose.x, next.y - pose.y);
      pose = next;
      log.min_clearance = std::min(log.min_clearance, world.clearance(fp, pose));
    }
    log.max_speed = std::max(log.max_speed, std::hypot(vel.v, vel.vy));
  }
  log.final_pose = pose;
  return log;
}

SyntheticWorld hallway() {
  SyntheticWorld w;
  w.addWall({-2, -1}, {30, -1});
  w.addWall({-2, 1}, {30, 1});
  return w;
}

TEST(PlannerDrive, OpenHallwayReachesEightyPercentOfMaxSpeed) {
  Params p;
  const DriveLog log = drive(hallway(), p, {0, 0, 0}, {{25, 0, 0}, false}, 40.0);
  EXPECT_GE(log.max_speed, 0.8 * p.max_v_mps);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

}  // namespace
}  // namespace colav::core

namespace colav::core {
namespace {

TEST(PlannerDrive, ForestOfCylindersWithoutTouching) {
  SyntheticWorld w;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> x(1.0, 9.0), y(-3.0, 3.0), r(0.05, 0.2);
  for (int k = 0; k < 30; ++k) w.circles.push_back({{x(rng), y(rng)}, r(rng)});
  // Keep a clear spot at the start and the goal.
  std::erase_if(w.circles, [](const auto& c) {
    return c.center.norm() < 0.8 || (c.center - Vec2(10, 0)).norm() < 0.8;
  });
  const DriveLog log = drive(w, Params{}, {0, 0, 0}, {{10, 0, 0}, false}, 60.0);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

TEST(PlannerDrive, GoalBehindTheRobot) {
  const DriveLog log = drive(hallway(), Params{}, {5, 0, 0}, {{0, 0, 0}, false}, 30.0);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

TEST(PlannerDrive, ObstacleAppearingAheadIsAvoidedOrStoppedFor) {
  // Driving down a 3 m wide hall at speed; a box appears in the lane 3 m ahead (farther than
  // the 1.3 m braking distance at 2 m/s).
  for (double lateral : {0.0, 0.6}) {
    SyntheticWorld w;
    w.addWall({-2, -1.5}, {40, -1.5});
    w.addWall({-2, 1.5}, {40, 1.5});
    Params p;
    Planner planner(p);
    LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
    Pose2 pose{0, 0, 0};
    Velocity vel;
    const Footprint fp = footprintOf(p);
    bool appeared = false;
    double min_clearance = 1e9;
    for (double t = 0; t < 30.0; t += p.dt_s) {
      if (!appeared && pose.x > 8.0 && vel.v > 1.5) {
        w.boxes.push_back({{pose.x + 3.0, lateral}, {0.2, 0.3}, 0.0});
        appeared = true;
      }
      w.scan(pose, scan);
      const StepResult& r = planner.step(t, scan, pose, vel, {{35, 0, 0}, false});
      for (int k = 0; k < 10; ++k) {
        vel = test::applyCommand(vel, r.command, p.max_acc_v_mps2, p.max_acc_omega_radps2, 0.01);
        pose = integrate(pose, vel, 0.01);
        min_clearance = std::min(min_clearance, w.clearance(fp, pose));
      }
      if (r.outcome == Outcome::kReached) break;
    }
    EXPECT_TRUE(appeared);
    EXPECT_GT(min_clearance, 0.0) << "lateral " << lateral;
  }
}

TEST(PlannerDrive, GoalInsideAnObstacleEndsStillAndUntouched) {
  // The box's inside is never seen, so the target's cell looks free: the planner has to find
  // out by driving that it cannot get there, and then stop.
  SyntheticWorld w;
  w.addWall({-6, -6}, {6, -6});
  w.addWall({-6, 6}, {6, 6});
  w.addWall({-6, -6}, {-6, 6});
  w.addWall({6, -6}, {6, 6});
  w.boxes.push_back({{4.0, 0.0}, {0.6, 0.6}, 0.0});
  Params p;
  p.dead_end_s = 4.0;
  p.memory_s = 30.0;
  Planner planner(p);
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  Pose2 pose{0, 0, 0};
  Velocity vel;
  const Footprint fp = footprintOf(p);
  double min_clearance = 1e9;
  Outcome last = Outcome::kDriving;
  double nearest = 1e9;
  for (double t = 0; t < 60.0; t += p.dt_s) {
    w.scan(pose, scan);
    nearest = std::min(nearest, std::hypot(pose.x - 4.0, pose.y));
    const StepResult& r = planner.step(t, scan, pose, vel, {{4.0, 0.0, 0}, false});
    if (std::getenv("COLAV_TRACE") != nullptr) {
      std::printf(
          "t=%.1f pose=(%.2f %.2f %.2f) v=%.2f out=%s cmd=(%.2f %.2f) local=(%.2f %.2f) reloc=%d "
          "in=%d reach=%d path=%zu %s\n",
          t, pose.x, pose.y, pose.theta, vel.v, std::string(toString(r.outcome)).c_str(),
          r.command.v, r.command.omega, r.diagnostics.local_target.x(),
          r.diagnostics.local_target.y(), int(r.diagnostics.target_relocated),
          int(r.diagnostics.target_in_grid), int(r.diagnostics.target_reachable),
          r.diagnostics.smoothed_path.size(), r.message.c_str());
    }
    ASSERT_NE(r.outcome, Outcome::kReached);
    last = r.outcome;
    for (int k = 0; k < 10; ++k) {
      vel = test::applyCommand(vel, r.command, p.max_acc_v_mps2, p.max_acc_omega_radps2, 0.01);
      pose = integrate(pose, vel, 0.01);
      min_clearance = std::min(min_clearance, w.clearance(fp, pose));
    }
  }
  EXPECT_EQ(last, Outcome::kNoPath);
  EXPECT_LT(std::hypot(vel.v, vel.vy), 0.05);
  EXPECT_GT(min_clearance, 0.0);
  EXPECT_LT(nearest, 1.2);  // it did go to the box
}

TEST(PlannerDrive, HalfCircleLaserOfTheB21) {
  Params p;
  p.memory_s = 5.0;
  SyntheticWorld w = hallway();
  w.circles.push_back({{4.0, 0.4}, 0.2});
  const DriveLog log = drive(w, p, {0, 0, 0}, {{10, 0, 0}, false}, 40.0, 180, M_PI);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

TEST(PlannerDrive, OmniBaseReachesASideGoal) {
  Params p;
  p.drive = DriveType::kOmni;
  SyntheticWorld w;
  w.addWall({-3, -3}, {3, -3});
  w.addWall({-3, 3}, {3, 3});
  w.addWall({-3, -3}, {-3, 3});
  w.addWall({3, -3}, {3, 3});
  const DriveLog log = drive(w, p, {0, -1.5, 0}, {{0, 1.5, 0}, false}, 20.0);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

TEST(PlannerDrive, ThroughADoorBarelyWiderThanTheRobot) {
  // A wall across the hall with a door of 2*l2 + 2*l_sec plus two cells.
  Params p;
  const double door = 2 * p.halfWidth() + 2 * p.l_sec_m + 2 * p.cell_size_m;
  SyntheticWorld w;
  w.addWall({-2, -2}, {12, -2});
  w.addWall({-2, 2}, {12, 2});
  w.addWall({5, -2}, {5, -0.5 * door}, 0.1);
  w.addWall({5, 0.5 * door}, {5, 2}, 0.1);
  const DriveLog log = drive(w, p, {0, 0.7, 0}, {{10, 0, 0}, false}, 60.0);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

}  // namespace
}  // namespace colav::core

namespace colav::core {
namespace {

/// The cylinders of a BARN field, read from its scenario file's flow-style lines.
SyntheticWorld barnField(const std::filesystem::path& file) {
  SyntheticWorld w;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    double x = 0, y = 0, r = 0;
    if (std::sscanf(line.c_str(), " - {type: cylinder, x: %lf, y: %lf, radius: %lf}", &x, &y,
                    &r) == 3) {
      w.circles.push_back({{x, y}, r});
    }
  }
  return w;
}

// A goal tolerance as wide as BARN's (1 m) counts only for the final goal: a way-point of the
// path nearer than that is driven to, not taken as reached (which stopped the robot short of
// the bends of a BARN field and wedged it against the cylinders there).
TEST(PlannerDrive, AWideGoalToleranceDoesNotStopTheRobotShortOfItsWayPoints) {
  COLAV_REQUIRE_SHARED_DATA(bench);
  const SyntheticWorld w = barnField(bench / "barn" / "barn_138.yaml");
  ASSERT_GT(w.circles.size(), 100u);
  Params p;
  p.goal_tolerance_m = 1.0;
  p.k_v = 0.25;
  p.l_sec_m = 0.03;
  p.max_acc_omega_radps2 = 6.0;
  const DriveLog log = drive(w, p, {-2.25, 3.0, 1.57}, {{-2.25, 13.0, 0}, false}, 40.0, 720,
                             270.0 * M_PI / 180.0);
  EXPECT_TRUE(log.reached);
  EXPECT_LT(log.time, 15.0);
  EXPECT_GT(log.min_clearance, 0.0);
}

// Wedged with a corner a few centimetres from a wall, every turn on the spot swings a corner
// into it: the robot creeps out first, instead of trading turns with the escape for ever. The
// place is where a drive of the office scenario ended: just past a door it must turn back to.
TEST(PlannerDrive, WedgedBesideAWallItCreepsOutAndTurns) {
  Params p;
  SyntheticWorld w;
  w.addWall({9.45, 2.0}, {12.55, 2.0});  // the corridor's upper wall, a 0.9 m door at x = 13
  w.addWall({13.45, 2.0}, {16.05, 2.0});
  w.addWall({9.5, 0.0}, {16.0, 0.0});    // its lower wall
  w.addWall({16.0, 0.0}, {16.0, 6.0});
  w.addWall({12.0, 2.0}, {12.0, 6.0});   // the room behind the door
  w.addWall({12.0, 6.0}, {16.0, 6.0});
  const Pose2 start{13.84, 1.63, -0.25};
  ASSERT_LT(w.clearance(footprintOf(p), start), 0.1);
  const DriveLog log = drive(w, p, start, {{14.0, 4.2, 0}, false}, 30.0);
  EXPECT_TRUE(log.reached);
  EXPECT_GT(log.min_clearance, 0.0);
}

// A goal deep inside a box looks reachable whenever the box's far side is unseen or forgotten:
// A* finds a way in round the back. The robot must not circle the box: with the goal behind
// the box's face and no progress, it declares a dead end and stands still.
TEST(PlannerDrive, AGoalInsideABoxIsNotCircledForEver) {
  Params p;
  SyntheticWorld w;
  w.boxes.push_back({{5.0, 0.0}, {1.0, 1.0}, 0.0});
  w.addWall({-2, -4}, {12, -4});
  w.addWall({-2, 4}, {12, 4});
  w.addWall({-2, -4}, {-2, 4});
  w.addWall({12, -4}, {12, 4});
  const DriveLog log = drive(w, p, {0, 0, 0}, {{5.0, 0.0, 0}, false}, 40.0);
  EXPECT_FALSE(log.reached);
  EXPECT_EQ(log.last, Outcome::kNoPath);
  EXPECT_GE(log.still_since, 0.0);
  EXPECT_LT(log.still_since, 30.0);
  EXPECT_LT(log.driven, 20.0) << "circled the box";
  EXPECT_GT(log.min_clearance, 0.0);
}

}  // namespace
}  // namespace colav::core
