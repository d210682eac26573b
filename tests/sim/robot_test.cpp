// The simulated robot: kinematics and limits, the laser, and the backend's determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "colav/sim/laser.hpp"
#include "colav/sim/robot_model.hpp"
#include "colav/sim/simulated_robot.hpp"
#include "shapes.hpp"

namespace colav::sim {
namespace {

using core::Vec2;

RobotSpec jackal() {
  RobotSpec r;
  r.max_acc_v_mps2 = 2.0;
  r.max_acc_omega_radps2 = 4.0;
  return r;
}

TEST(RobotModel, AcceleratesWithinItsLimitsAndDrivesStraight) {
  RobotModel m(jackal());
  m.setCommand({1.0, 0.0, 0.0});
  for (int i = 0; i < 25; ++i) m.step(0.01);  // 0.25 s at 2 m/s^2: 0.5 m/s
  EXPECT_NEAR(m.velocity().v, 0.5, 1e-12);
  for (int i = 0; i < 75; ++i) m.step(0.01);
  EXPECT_NEAR(m.velocity().v, 1.0, 1e-12);
  // 0.5 s ramp (0.25 m) then 0.5 s at 1 m/s (0.5 m).
  EXPECT_NEAR(m.pose().x, 0.75, 1e-9);
  EXPECT_NEAR(m.pose().y, 0.0, 1e-12);
}

TEST(RobotModel, ClampsSpeedsAndTheWheelsAndIgnoresSidewaysOnADifferentialDrive) {
  RobotSpec spec = jackal();
  spec.track_width_m = 0.4;
  RobotModel m(spec);
  const core::Command c = m.limited({5.0, 1.0, 10.0});
  EXPECT_EQ(c.vy, 0.0);
  EXPECT_LE(std::abs(c.omega), spec.max_omega_radps + 1e-12);
  EXPECT_LE(std::abs(c.v) + std::abs(c.omega) * 0.2, spec.max_v_mps + 1e-12);
  EXPECT_EQ(m.limited({NAN, 0, 0}).v, 0.0);  // a broken command stops the base

  spec.drive = core::DriveType::kOmni;
  RobotModel omni(spec);
  const core::Command o = omni.limited({3.0, 4.0, 0.0});
  EXPECT_NEAR(std::hypot(o.v, o.vy), spec.max_v_mps, 1e-12);
  omni.setCommand({0.0, 0.5, 0.0});
  for (int i = 0; i < 100; ++i) omni.step(0.01);
  EXPECT_GT(omni.pose().y, 0.3);  // sideways, heading unchanged
  EXPECT_NEAR(omni.pose().theta, 0.0, 1e-12);
}

TEST(RobotModel, TurnsOnTheExactArc) {
  RobotModel m(jackal());
  m.reset({0, 0, 0});
  m.setCommand({1.0, 0.0, 1.0});
  for (int i = 0; i < 100; ++i) m.step(0.01);  // ramps up within 0.5 s and 0.25 s
  for (int i = 0; i < 1000; ++i) m.step(0.01);
  // At constant (1, 1) the robot circles a unit circle; its distance from the centre it
  // circles stays 1 (the centre is 1 m to its left).
  const core::Pose2 p = m.pose();
  const Vec2 centre = p.position() + Vec2(-std::sin(p.theta), std::cos(p.theta));
  for (int i = 0; i < 300; ++i) {
    m.step(0.01);
    EXPECT_NEAR((m.pose().position() - centre).norm(), 1.0, 1e-9);
  }
}

Scenario wallScenario() {
  Scenario s;
  s.name = "wall";
  s.obstacles = {test::single(test::box(3.0, 0.0, 0.0, 0.1, 2.0))};
  s.laser.beams = 360;
  s.laser.noise_std_m = 0.02;
  s.laser.blind_sectors = {{M_PI * 170 / 180, M_PI * 190 / 180}};
  s.seed = 11;
  return s;
}

TEST(Laser, SeesTheWallWithSeededNoiseAndNothingInItsBlindSector) {
  const Scenario s = wallScenario();
  const World world(s.obstacles);
  Laser a(s.laser, s.seed), b(s.laser, s.seed), other(s.laser, s.seed + 1);
  core::LaserScan sa, sb, so;
  a.scan(world, {0, 0, 0}, sa);
  b.scan(world, {0, 0, 0}, sb);
  other.scan(world, {0, 0, 0}, so);
  EXPECT_EQ(sa.ranges, sb.ranges);  // same seed, same noise
  EXPECT_NE(sa.ranges, so.ranges);
  int blind = 0;
  double sum_err = 0, sum_sq = 0;
  int hits = 0;
  for (size_t i = 0; i < sa.ranges.size(); ++i) {
    const double ang = sa.angles[i];
    if (std::abs(std::abs(ang) - M_PI) < M_PI * 9.9 / 180) {
      EXPECT_TRUE(std::isinf(sa.ranges[i])) << ang;
      ++blind;
    }
    if (std::abs(ang) < 0.5) {  // the wall's face at x = 2.9
      const double truth = 2.9 / std::cos(ang);
      sum_err += sa.ranges[i] - truth;
      sum_sq += (sa.ranges[i] - truth) * (sa.ranges[i] - truth);
      ++hits;
    }
  }
  EXPECT_GE(blind, 19);
  const double mean = sum_err / hits, sd = std::sqrt(sum_sq / hits - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sd, 0.02, 0.008);
}

TEST(SimulatedRobot, StepsAtTheLaserRateAndMeasuresClearanceAndCollision) {
  const Scenario s = wallScenario();
  SimulatedRobot robot(s);
  SensorFrame f;
  ASSERT_TRUE(robot.nextFrame(f));
  EXPECT_EQ(f.stamp_s, 0.0);
  EXPECT_NEAR(robot.state().clearance_m, 2.9 - 0.254, 1e-12);
  robot.sendCommand({1.0, 0.0, 0.0});
  int steps = 0;
  robot.observeSteps([&](const SimState&) {
    ++steps;
    return true;
  });
  ASSERT_TRUE(robot.nextFrame(f));
  EXPECT_NEAR(f.stamp_s, 0.1, 1e-12);
  EXPECT_EQ(steps, 10);
  while (robot.nextFrame(f) && !robot.collided()) {
  }
  EXPECT_TRUE(robot.collided());
  EXPECT_LE(robot.minClearance(), 0.0);
  EXPECT_NEAR(robot.state().pose.x, 2.9 - 0.254, 0.02);  // touching the wall's face
}

TEST(SimulatedRobot, SameScenarioSameRunBitForBit) {
  const Scenario s = wallScenario();
  const auto drive = [&s] {
    SimulatedRobot robot(s);
    std::vector<double> record;
    robot.observeSteps([&](const SimState& st) {
      record.insert(record.end(), {st.t_s, st.pose.x, st.pose.y, st.pose.theta, st.velocity.v});
      return st.t_s < 2.0;
    });
    SensorFrame f;
    int k = 0;
    while (robot.nextFrame(f)) {
      record.insert(record.end(), f.scan.ranges.begin(), f.scan.ranges.end());
      robot.sendCommand({0.3 + 0.1 * std::sin(k), 0.0, std::cos(k) * 0.5});
      ++k;
    }
    return record;
  };
  const auto a = drive(), b = drive();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
}

TEST(SimulatedRobot, TellsAContactItDroveIntoFromOneThatRanIntoItStanding) {
  // Driving into a still wall: at fault, at the speed it had.
  {
    SimulatedRobot robot(wallScenario());
    SensorFrame f;
    robot.sendCommand({1.0, 0.0, 0.0});
    while (robot.nextFrame(f) && !robot.collided()) {
    }
    ASSERT_TRUE(robot.contact().has_value());
    EXPECT_TRUE(robot.contact()->at_fault);
    EXPECT_FALSE(robot.contact()->obstacle_moving);
    EXPECT_EQ(robot.contact()->obstacle, 0);
    EXPECT_NEAR(robot.contact()->robot_speed_mps, 1.0, 1e-9);
  }
  // Standing, a person walks into it: not at fault. Standing, but the person stood there
  // first and it turned into them: at fault (something still was touched).
  Scenario s;
  s.name = "walker";
  Obstacle walker = test::single(test::circle(3.0, 0.0, 0.25));
  walker.motion = Motion{{{0.0, 0.0}}, 1.0, 0.5, false};
  s.obstacles = {walker};
  SimulatedRobot robot(s);
  SensorFrame f;
  while (robot.nextFrame(f) && !robot.collided()) {
  }
  ASSERT_TRUE(robot.contact().has_value());
  EXPECT_FALSE(robot.contact()->at_fault);
  EXPECT_TRUE(robot.contact()->obstacle_moving);
  EXPECT_EQ(robot.contact()->robot_speed_mps, 0.0);
  EXPECT_NEAR(robot.contact()->t_s, 0.5 + (3.0 - 0.25 - 0.254), 0.011);

  // Round: a circle of its radius is what touches (a box of its length would touch sooner).
  Scenario round = wallScenario();
  round.robot.radius_m = 0.26;
  round.robot.length_m = round.robot.width_m = 0.52;
  SimulatedRobot b21(round);
  b21.sendCommand({1.0, 0.0, 0.2});  // a gentle left turn
  b21.observeSteps([](const SimState& st) { return !st.collided && st.t_s < 30.0; });
  while (b21.nextFrame(f)) {
  }
  ASSERT_TRUE(b21.collided());
  const core::Pose2 at = b21.state().pose;
  EXPECT_NEAR(at.x, 2.9 - 0.26, 0.011);  // its rim on the wall's face, whatever its heading
  EXPECT_GT(std::abs(at.theta), 0.3);     // turned: a 0.52 m square would have touched sooner
  // Its speed counts the turn at its rim: v + |omega| r.
  EXPECT_NEAR(b21.contact()->robot_speed_mps, 1.0 + 0.2 * 0.26, 1e-9);
}

}  // namespace
}  // namespace colav::sim
