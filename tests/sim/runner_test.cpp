// Closed-loop drives in the simulator: outcomes, expectations, reports and determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "colav/sim/report.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "fixtures/odometry_robot.hpp"
#include "shapes.hpp"

namespace colav::sim {
namespace {

Shape box(double x, double y, double hx, double hy) { return test::box(x, y, 0.0, hx, hy); }
Obstacle obstacle(const Shape& s) { return test::single(s); }

Scenario open(double goal_x, double goal_y) {
  Scenario s;
  s.name = "open";
  s.duration_s = 30;
  s.robot.start = {0, 0, 0};
  s.goal.position = {goal_x, goal_y};
  s.goal.tolerance_m = 0.2;
  s.params.goal_tolerance_m = 0.2;
  return s;
}

TEST(Runner, ReachesAGoalInTheOpenAndReportsTheDrive) {
  const Scenario s = open(4.0, 0.0);
  const RunReport r = runScenario(s, s.params);
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.message;
  EXPECT_TRUE(r.reached_goal);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.metExpectation());
  EXPECT_GT(r.time_s, 3.8 / s.robot.max_v_mps);
  EXPECT_LT(r.time_s, 8.0);
  EXPECT_NEAR(r.path_length_m, 3.8, 0.3);
  EXPECT_EQ(r.cycles, static_cast<int>(std::ceil(r.time_s * 10.0 - 1e-9)));
  EXPECT_FALSE(std::isfinite(r.min_clearance_m));  // nothing anywhere
}

TEST(Runner, DrivesAroundAWallWithoutTouchingIt) {
  Scenario s = open(6.0, 0.0);
  s.obstacles = {obstacle(box(3.0, 0.3, 0.1, 1.5))};
  const RunReport r = runScenario(s, s.params);
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.message;
  EXPECT_FALSE(r.collided);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_LT(r.min_clearance_m, 1.0);
  EXPECT_GT(r.path_length_m, 6.0);
}

TEST(Runner, AGoalInsideAnObstacleEndsStuckAsExpected) {
  Scenario s = open(4.0, 0.0);
  s.obstacles = {obstacle(box(4.0, 0.0, 0.5, 0.5))};
  s.goal.tolerance_m = 1.0;  // within reach of the box's side: still not "reached"
  s.params.goal_tolerance_m = 1.0;
  s.stuck_after_s = 4.0;
  s.expect = Expectation::kStuck;
  const RunReport r = runScenario(s, s.params);
  EXPECT_EQ(r.outcome, RunOutcome::kStuck) << r.message;
  EXPECT_FALSE(r.reached_goal);
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.metExpectation());
}

TEST(Runner, TimesOutAndRejectsParametersAboveTheRobot) {
  Scenario s = open(40.0, 0.0);
  s.duration_s = 2.0;
  const RunReport t = runScenario(s, s.params);
  EXPECT_EQ(t.outcome, RunOutcome::kTimeout);
  EXPECT_NEAR(t.time_s, 2.0, 1e-9);
  EXPECT_FALSE(t.metExpectation());

  core::Params fast = s.params;
  fast.max_v_mps = 3.0;  // the robot can do 2
  const RunReport e = runScenario(s, fast);
  EXPECT_EQ(e.outcome, RunOutcome::kError);
  EXPECT_NE(e.message.find("max_v"), std::string::npos) << e.message;
}

TEST(Runner, SameScenarioSameDriveAndTheTraceHasEveryStep) {
  Scenario s = open(6.0, 1.0);
  s.obstacles = {obstacle(box(3.0, 0.5, 0.2, 0.8))};
  s.laser.noise_std_m = 0.02;
  std::vector<std::string> trace_a, trace_b;
  const RunReport a = runScenario(
      s, s.params, {[&](const SimState& st) { trace_a.push_back(traceRow(st)); }, {}, {}});
  const RunReport b = runScenario(
      s, s.params, {[&](const SimState& st) { trace_b.push_back(traceRow(st)); }, {}, {}});
  EXPECT_EQ(a.outcome, RunOutcome::kReached);
  EXPECT_EQ(trace_a, trace_b);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.min_clearance_m, b.min_clearance_m);
  // One row at t = 0 and one per 10 ms step to the end.
  EXPECT_EQ(trace_a.size(), static_cast<size_t>(std::lround(a.time_s / 0.01)) + 1);
  EXPECT_EQ(trace_a.front().substr(0, 2), "0,");
  EXPECT_EQ(traceHeader(), "t,x,y,yaw,v,omega");
}

TEST(Runner, BarnScoresFollowTheBenchmarksFormula) {
  RunReport r;
  r.outcome = RunOutcome::kReached;
  r.reference_path_length_m = 10.0;  // t_opt = 5 s
  r.time_s = 12.0;
  EXPECT_NEAR(*r.barnScore(2.0), 5.0 / 12.0, 1e-12);
  EXPECT_NEAR(*r.barnScore(4.0), 5.0 / 20.0, 1e-12);  // clipped at 4 t_opt
  r.time_s = 60.0;
  EXPECT_NEAR(*r.barnScore(2.0), 5.0 / 40.0, 1e-12);  // clipped at 8 t_opt
  r.collided = true;
  EXPECT_EQ(*r.barnScore(2.0), 0.0);
  r.reference_path_length_m.reset();
  EXPECT_FALSE(r.barnScore(2.0).has_value());
}

TEST(DriveSession, SteppedCycleByCycleItDrivesAsTheRunnerAndTakesNewGoalsAndParameters) {
  Scenario s = open(6.0, 1.0);
  s.obstacles = {obstacle(box(3.0, 0.5, 0.2, 0.8))};
  const RunReport whole = runScenario(s, s.params);
  SimulatedDrive stepped(s, s.params);
  int cycles = 0;
  while (stepped.cycle()) ++cycles;
  EXPECT_TRUE(stepped.ended());
  const RunReport r = stepped.report();
  EXPECT_EQ(r.cycles, cycles);
  EXPECT_EQ(r.outcome, whole.outcome);
  EXPECT_EQ(r.time_s, whole.time_s);
  EXPECT_EQ(r.path_length_m, whole.path_length_m);
  EXPECT_FALSE(stepped.cycle());  // nothing after the end

  SimulatedDrive moved(s, s.params);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(moved.cycle());
  ASSERT_NE(moved.lastResult(), nullptr);
  GoalSpec behind = s.goal;
  behind.position = {-3.0, 0.0};
  moved.setGoal(behind);
  core::Params faster = s.params;
  faster.max_v_mps = 2.5;  // above the robot's 2 m/s
  EXPECT_FALSE(moved.setParams(faster));
  core::Params slower = s.params;
  slower.max_v_mps = 1.0;
  slower.escape_v_mps = 0.2;
  EXPECT_TRUE(moved.setParams(slower));
  while (moved.cycle()) {
  }
  const RunReport m = moved.report();
  EXPECT_EQ(m.outcome, RunOutcome::kReached) << m.message;
  EXPECT_LT((moved.simulator().state().pose.position() - behind.position).norm(),
            s.goal.tolerance_m);
}

// Steered straight at a wall, full stick, in every mode: the checks stop the robot short of it.
TEST(DriveSession, NoModeLetsARobotSteeredAtAWallHitIt) {
  for (const DriveMode mode : {DriveMode::kDirect, DriveMode::kAssisted, DriveMode::kAutonomous}) {
    Scenario s = open(12.0, 0.0);
    s.obstacles = {obstacle(box(4.0, 0.0, 0.1, 3.0))};  // a wall across the way, face at x = 3.9
    s.duration_s = 12.0;
    s.stuck_after_s = 100.0;
    SimulatedDrive drive(s, s.params);
    drive.setMode(mode);
    drive.setTeleop({1.0, 0.0, true});
    double max_x = 0.0, top_speed = 0.0;
    while (drive.cycle()) {
      max_x = std::max(max_x, drive.simulator().state().pose.x);
      top_speed = std::max(top_speed, drive.simulator().state().velocity.v);
    }
    const RunReport r = drive.report();
    EXPECT_FALSE(r.collided) << toString(mode);
    EXPECT_GT(r.min_clearance_m, 0.0) << toString(mode);
    if (mode != DriveMode::kAutonomous) {
      EXPECT_EQ(r.outcome, RunOutcome::kTimeout) << toString(mode);  // a person drives: not stuck
      EXPECT_GT(top_speed, 1.0) << toString(mode);                   // it did go for the wall
      EXPECT_GT(max_x, 3.9 - 0.254 - 0.4) << toString(mode);         // and stopped near it
    }
  }
}

TEST(DriveSession, ReleasingTheDeadmanStopsTheRobotAtOnce) {
  Scenario s = open(12.0, 0.0);
  SimulatedDrive drive(s, s.params);
  drive.setMode(DriveMode::kDirect);
  drive.setTeleop({0.8, 0.2, true});
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(drive.cycle());
  EXPECT_GT(drive.simulator().model().command().v, 1.0);
  const double before = drive.simulator().state().velocity.v;
  EXPECT_GT(before, 1.0);
  drive.setTeleop({0.8, 0.2, false});  // stick still pushed, deadman let go
  EXPECT_TRUE(drive.simulator().model().command().isZero());  // before any further cycle
  ASSERT_TRUE(drive.cycle());
  EXPECT_TRUE(drive.simulator().model().command().isZero());
  // Braking at full deceleration (2 m/s^2) through the whole cycle (0.1 s).
  EXPECT_NEAR(drive.simulator().state().velocity.v, before - 0.2, 1e-9);
  // Switching modes hands nobody the stick: the robot stands.
  drive.setMode(DriveMode::kAssisted);
  EXPECT_TRUE(drive.simulator().model().command().isZero());
}

TEST(DriveSession, AnEmergencyStopHoldsTheRobotInEveryModeUntilReleased) {
  for (const DriveMode mode : {DriveMode::kAutonomous, DriveMode::kDirect}) {
    Scenario s = open(12.0, 0.0);
    SimulatedDrive drive(s, s.params);
    drive.setMode(mode);
    drive.setTeleop({1.0, 0.0, true});
    for (int i = 0; i < 15; ++i) ASSERT_TRUE(drive.cycle());
    ASSERT_GT(drive.simulator().state().velocity.v, 1.0) << toString(mode);
    drive.setEmergencyStop(true);
    EXPECT_TRUE(drive.simulator().command().isZero());  // at once
    for (int i = 0; i < 30; ++i) ASSERT_TRUE(drive.cycle());
    EXPECT_EQ(drive.simulator().state().velocity.v, 0.0) << toString(mode);
    const double x = drive.simulator().state().pose.x;
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(drive.cycle());
    EXPECT_EQ(drive.simulator().state().pose.x, x) << toString(mode);
    drive.setEmergencyStop(false);
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(drive.cycle());
    EXPECT_GT(drive.simulator().state().pose.x, x + 0.1) << toString(mode);
  }
}

using colav::test::OdometryOnlyRobot;

TEST(DriveSession, DrivesAnyBackendAndJudgesOneWithoutGroundTruthFromItsOdometry) {
  Scenario s = open(6.0, 0.0);
  s.obstacles = {obstacle(box(3.0, 0.3, 0.1, 1.5))};
  const RunReport truth = runScenario(s, s.params);
  ASSERT_EQ(truth.outcome, RunOutcome::kReached) << truth.message;
  EXPECT_TRUE(truth.ground_truth);

  auto backend = std::make_unique<OdometryOnlyRobot>(s);
  const OdometryOnlyRobot& robot = *backend;
  DriveSession drive(s, std::move(backend), s.params);
  EXPECT_EQ(drive.groundTruth(), nullptr);
  EXPECT_EQ(drive.backend().name(), "odometry robot");
  while (drive.cycle()) {
  }
  const RunReport r = drive.report();
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.message;
  EXPECT_FALSE(r.ground_truth);
  EXPECT_FALSE(robot.inside().collided());
  // Judged once a frame instead of once a step: the same drive, ended up to a cycle later.
  EXPECT_GE(r.time_s, truth.time_s - 1e-9);
  EXPECT_LE(r.time_s, truth.time_s + 0.1 + 1e-9);
  EXPECT_NEAR(r.path_length_m, truth.path_length_m, 0.15);
  EXPECT_LT(r.time_s, 100.0);  // the robot's own clock did not leak into the drive's
  // The clearance the laser sensed: never less than the true one, and near it at the wall.
  EXPECT_GE(r.min_clearance_m, truth.min_clearance_m - 0.03);
  EXPECT_LT(r.min_clearance_m, truth.min_clearance_m + 0.15);
  EXPECT_NEAR(drive.pose().x, robot.inside().state().pose.x, 1e-9);
  EXPECT_TRUE(toJson(r).find("\"ground_truth\":false") != std::string::npos);
}

TEST(DriveSession, ABackendThatFallsSilentEndsTheDriveAsAnErrorAndStopsIt) {
  const Scenario s = open(12.0, 0.0);
  auto backend = std::make_unique<OdometryOnlyRobot>(s, 15);
  const OdometryOnlyRobot& robot = *backend;
  DriveSession drive(s, std::move(backend), s.params);
  int cycles = 0;
  while (drive.cycle()) ++cycles;
  EXPECT_EQ(cycles, 15);
  EXPECT_GT(robot.inside().state().velocity.v, 0.5);  // it was under way
  EXPECT_TRUE(robot.command().isZero());               // and was told to stop
  const RunReport r = drive.report();
  EXPECT_EQ(r.outcome, RunOutcome::kError);
  EXPECT_NE(r.message.find("odometry robot sent no more frames"), std::string::npos) << r.message;
  EXPECT_NEAR(r.time_s, 1.4, 1e-9);
}

TEST(Runner, TellsAnAtFaultCollisionFromBeingHitStanding) {
  // The robot held by an emergency stop; a walker comes at it from ahead and runs into it.
  Scenario s = open(8.0, 0.0);
  Obstacle walker = obstacle(test::circle(4.0, 0.0, 0.25));
  walker.motion = Motion{{{-2.0, 0.0}}, 1.2, 0.0, false};
  walker.where = "walker.yaml:7";
  s.obstacles = {walker};
  SimulatedDrive held(s, s.params);
  held.setEmergencyStop(true);
  while (held.cycle()) {
  }
  const RunReport hit = held.report();
  EXPECT_EQ(hit.outcome, RunOutcome::kCollision);
  EXPECT_TRUE(hit.collided);
  EXPECT_FALSE(hit.at_fault_collision);
  ASSERT_TRUE(hit.contact.has_value());
  EXPECT_TRUE(hit.contact->obstacle_moving);
  EXPECT_EQ(hit.contact_obstacle, "walker.yaml:7");
  EXPECT_NE(hit.message.find("not at fault"), std::string::npos) << hit.message;
  EXPECT_NE(hit.message.find("walker.yaml:7"), std::string::npos) << hit.message;
  const std::string json = toJson(hit);
  EXPECT_NE(json.find("\"at_fault_collision\":false"), std::string::npos) << json;
  EXPECT_NE(json.find("\"obstacle_moving\":true"), std::string::npos) << json;
  EXPECT_FALSE(hit.metExpectation());  // hit or not, a collision does not meet "reached"

  // A box appears 0.3 m in front of the robot at full speed: it cannot stop, and drove in.
  Scenario sudden = open(12.0, 0.0);
  Obstacle box_ahead = obstacle(box(5.0, 0.0, 0.1, 1.0));
  box_ahead.appear_at_s = 100.0;  // placed below once the robot's pose is known
  sudden.obstacles = {box_ahead};
  SimulatedDrive drive(sudden, sudden.params);
  double appear_at = -1.0;
  while (appear_at < 0.0 && drive.cycle()) {
    const SimState& st = drive.simulator().state();
    if (st.velocity.v > 1.5) appear_at = st.t_s;
  }
  ASSERT_GT(appear_at, 0.0);
  const double x = drive.simulator().state().pose.x;
  sudden.obstacles[0] = obstacle(box(x + 0.254 + 0.3 + 0.1, 0.0, 0.1, 1.0));
  sudden.obstacles[0].appear_at_s = appear_at;
  const RunReport r = runScenario(sudden, sudden.params);  // the same drive up to there
  EXPECT_EQ(r.outcome, RunOutcome::kCollision);
  EXPECT_TRUE(r.at_fault_collision);
  ASSERT_TRUE(r.contact.has_value());
  EXPECT_GT(r.contact->robot_speed_mps, 0.05);
  EXPECT_EQ(r.message.rfind("at fault: the robot, at ", 0), 0u) << r.message;
}

}  // namespace
}  // namespace colav::sim
