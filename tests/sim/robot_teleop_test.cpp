// A person's Twist on the robot side (colav-robot --foxglove, Foxglove's Teleop panel): the
// robot node runs a planner on its own scans (RobotNode::watch) and caps the Twist with
// Planner::limit, stops it kTeleopHoldS after the last one, and gives way to an operator on the
// link. Stepped in process, on the simulator's clock.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "colav/sim/robot_node.hpp"

namespace colav::sim {
namespace {

const std::filesystem::path kScenarios =
    std::filesystem::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

/// No network: the node is stepped by the test.
class NoNetwork final : public Transport {
 public:
  [[nodiscard]] double now() const override { return 0.0; }
  void send(std::span<const std::uint8_t>, std::uint64_t) override {}
  std::optional<Datagram> receive(double) override { return std::nullopt; }
  [[nodiscard]] std::string describe() const override { return "none"; }
};

struct Cycle {
  double stamp_s;
  core::Command sent;
  bool teleop;
  core::Velocity velocity;
};

Scenario emptyRoom() {
  auto s = loadScenario(kScenarios / "empty_room.yaml");
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.value();
}

TEST(RobotTeleop, AFullSpeedTwistTowardsAWallIsBrakedBeforeIt) {
  // The robot faces the room's wall 8.5 m ahead (its inside at x = 9.95); the person holds the
  // stick at full speed (2 m/s) for 9 s. The guard alone would drive it into the wall at 2 m/s.
  const Scenario s = emptyRoom();
  NoNetwork net;
  RobotNode node(s, {}, net);
  std::vector<Cycle> cycles;
  node.watch([&cycles](const CycleRecord& c) {
    cycles.push_back({c.frame.stamp_s, c.sent, c.teleop_wanted.has_value(), c.frame.velocity});
  });
  double top_speed = 0.0;
  while (node.simulator().state().t_s < 9.0) {
    if (std::lround(node.simulator().state().t_s * 100) % 5 == 0) node.teleop({2.0, 0.0, 0.0});
    node.step();
    top_speed = std::max(top_speed, node.simulator().state().velocity.v);
  }
  const SimState& st = node.simulator().state();
  EXPECT_TRUE(node.teleoperated());
  EXPECT_FALSE(node.simulator().collided());
  EXPECT_GT(top_speed, 1.5);  // it did drive fast, far from the wall
  EXPECT_GT(st.pose.x, 7.0);  // and came close to it
  EXPECT_LT(st.pose.x + 0.5 * s.robot.length_m, 9.95);
  EXPECT_LT(std::abs(st.velocity.v), 0.05);  // standing before it, the stick still held
  ASSERT_GT(cycles.size(), 80u);
  // Every cycle took the person's Twist, and the last ones capped it to a stop.
  for (const Cycle& c : cycles) EXPECT_TRUE(c.teleop) << c.stamp_s;
  EXPECT_LT(cycles.back().sent.v, 0.05);
}

TEST(RobotTeleop, WhenTheTwistsStopTheSetPointIsZeroWithinHalfASecondAndTheRobotStands) {
  const Scenario s = emptyRoom();
  NoNetwork net;
  RobotNode node(s, {}, net);
  std::vector<Cycle> cycles;
  node.watch([&cycles](const CycleRecord& c) {
    cycles.push_back({c.frame.stamp_s, c.sent, c.teleop_wanted.has_value(), c.frame.velocity});
  });
  double last_twist = 0.0;
  while (node.simulator().state().t_s < 1.5) {  // turn in place at 1 rad/s, 20 Twists a second
    if (std::lround(node.simulator().state().t_s * 100) % 5 == 0) {
      node.teleop({0.0, 0.0, 1.0});
      last_twist = node.simulator().state().t_s;
    }
    node.step();
  }
  EXPECT_GT(node.simulator().state().velocity.omega, 0.7);
  while (node.simulator().state().t_s < last_twist + 1.5) node.step();
  int during = 0, after = 0;
  for (const Cycle& c : cycles) {
    if (c.stamp_s > 0.5 && c.stamp_s <= last_twist) {
      ++during;
      EXPECT_TRUE(c.teleop);
      EXPECT_GT(c.sent.omega, 0.5) << c.stamp_s;  // as asked, or capped a little near the walls
      EXPECT_LE(c.sent.omega, 1.0 + 1e-9) << c.stamp_s;
      EXPECT_EQ(c.sent.v, 0.0);
    }
    if (c.stamp_s >= last_twist + RobotNode::kTeleopHoldS + 0.011) {
      ++after;
      EXPECT_FALSE(c.teleop) << c.stamp_s;
      EXPECT_EQ(c.sent.omega, 0.0) << c.stamp_s;
    }
  }
  EXPECT_GE(during, 8);
  EXPECT_GE(after, 10);
  // Braked at full deceleration (4 rad/s^2) from 1 rad/s: at rest 0.25 s after the stop.
  EXPECT_EQ(node.simulator().state().velocity.omega, 0.0);
  EXPECT_FALSE(node.teleoperated());
}

TEST(RobotTeleop, AnOperatorInControlOnTheLinkHasThePriority) {
  const Scenario s = emptyRoom();
  NoNetwork net;
  RobotNode node(s, {}, net);
  node.watch({});
  link::Endpoint op(1, std::nullopt);
  link::Heartbeat answer;
  answer.echo_session = node.link().session();
  node.receive({op.make(answer, 1), 1}, 0.0);
  // The operator on the link holds the robot still (deadman held, zero speed) every 50 ms;
  // the person's Twist asks for full speed all along.
  while (node.simulator().state().t_s < 2.0) {
    const double t = node.simulator().state().t_s;
    if (std::lround(t * 100) % 5 == 0) {
      // Echoing the robot's clock now: a command that echoes an old stamp is refused as late.
      const auto t_ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
      node.receive(
          {op.make(link::VelocityCommand{0.0, 0, 0, link::kCmdDeadman, node.link().session(), t_ns},
                   t_ns + 1),
           1},
          t);
      node.teleop({2.0, 0.0, 0.0});
    }
    node.step();
  }
  EXPECT_NE(node.link().guard().controller(), 0u);
  EXPECT_FALSE(node.teleoperated());
  EXPECT_EQ(node.simulator().state().velocity.v, 0.0);
  EXPECT_NEAR(node.simulator().state().pose.x, s.robot.start.x, 1e-9);
}

}  // namespace
}  // namespace colav::sim
