// Drives over the robot link, in process, on a simulated clock: the planner on the operator's
// side, colav-robot's robot node on the other, and a network between them that can lose,
// duplicate, reorder, delay and corrupt datagrams.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <deque>

#include "colav/sim/link_robot.hpp"
#include "colav/sim/robot_node.hpp"
#include "colav/sim/runner.hpp"
#include "fixtures/virtual_network.hpp"

namespace colav::sim {
namespace {

using test::Faults;
using test::VirtualNetwork;

const std::filesystem::path kScenarios =
    std::filesystem::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

Scenario load(const char* name) {
  auto s = loadScenario(kScenarios / name);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.value();
}

link::Key key(const char* text) {
  return link::Key{std::vector<std::uint8_t>(text, text + std::strlen(text))};
}

/// A drive of `scenario` over `net`, the scenario's parameters under the robot's limits.
struct LinkDrive {
  LinkRobot* robot = nullptr;
  std::unique_ptr<DriveSession> session;
  std::string error;
  // What the planner was given: every frame newer than the last, and fresh.
  int frames = 0;
  bool frames_in_order = true;
  double oldest_frame_age_s = 0.0;
};

LinkDrive connect(VirtualNetwork& net, Scenario scenario, LinkRobotOptions options = {}) {
  LinkDrive d;
  auto robot = LinkRobot::connect(net.operatorSide(), options);
  if (!robot) {
    d.error = robot.error().message;
    return d;
  }
  d.robot = robot.value().get();
  core::Params params = scenario.params;
  holdLowerLimits(d.robot->robotLimits(), scenario.robot, params);
  RunHooks hooks;
  auto last_stamp = std::make_shared<double>(-1.0);
  hooks.on_cycle = [&d, &net, last_stamp](const SensorFrame& f, const core::StepResult&) {
    ++d.frames;
    if (f.stamp_s <= *last_stamp) d.frames_in_order = false;
    *last_stamp = f.stamp_s;
    d.oldest_frame_age_s = std::max(d.oldest_frame_age_s, net.now() - f.stamp_s);
  };
  d.session = std::make_unique<DriveSession>(scenario, std::move(robot.value()), params, hooks);
  return d;
}

TEST(LinkDrive, ReachesTheGoalOverTheLinkWithTheRobotsOwnCollisionFigures) {
  const Scenario s = load("doorway.yaml");
  VirtualNetwork net(s, {}, {});
  LinkDrive d = connect(net, s);
  ASSERT_TRUE(d.session) << d.error;
  while (d.session->cycle()) {
  }
  const RunReport r = d.session->report();
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.message;
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.ground_truth);  // the robot is a simulator and says so
  // The clearance is the robot's truth, the one its own simulator measured.
  EXPECT_NEAR(r.min_clearance_m, net.robot().simulator().minClearance(), 0.0011);
  EXPECT_TRUE(d.frames_in_order);
  EXPECT_GT(d.frames, 50);
  // The planner allows for the scan's age, the round trip, the command's repeats (0.15 s) and
  // the robot's watchdog (0.3 s).
  EXPECT_GE(d.session->planner().params().reaction_time_s, 0.3 + 0.15 + 0.004 - 0.0011);
  EXPECT_NEAR(d.session->planner().params().reaction_time_s, d.robot->reactionAllowance(), 0.011);
  EXPECT_EQ(d.robot->staleScans(), 0u);
  const link::LinkStatus st = d.robot->status();
  EXPECT_NEAR(st.rtt_s, 0.004, 0.0015);  // 2 ms each way
  EXPECT_TRUE(st.in_control);
}

TEST(LinkDrive, WithAKeyOnBothSidesItDrivesAndWithAnotherKeyItCannotConnect) {
  const Scenario s = load("empty_room.yaml");
  RobotNodeOptions keyed;
  keyed.key = key("sixteen bytes or more of secret");
  {
    VirtualNetwork net(s, keyed, {});
    LinkRobotOptions o;
    o.key = keyed.key;
    LinkDrive d = connect(net, s, o);
    ASSERT_TRUE(d.session) << d.error;
    while (d.session->cycle()) {
    }
    EXPECT_EQ(d.session->report().outcome, RunOutcome::kReached) << d.session->report().message;
    EXPECT_TRUE(d.robot->status().keyed);
    EXPECT_EQ(net.robot().link().counters().refused(), 0u);
  }
  for (const bool with_key : {false, true}) {
    VirtualNetwork net(s, keyed, {});
    LinkRobotOptions o;
    if (with_key) o.key = key("not the robot's secret at all");
    o.connect_timeout_s = 1.5;
    const LinkDrive d = connect(net, s, o);
    EXPECT_FALSE(d.session);
    // The robot heard nothing it could act on; the operator says what it heard.
    EXPECT_NE(d.error.find("no heartbeat from robot 1"), std::string::npos) << d.error;
    // The robot's anonymous refusals came back: the person is pointed at the key.
    EXPECT_NE(d.error.find("the robot refused"), std::string::npos) << d.error;
    EXPECT_NE(d.error.find("key"), std::string::npos) << d.error;
    EXPECT_EQ(net.robot().link().guard().controller(), 0u);
    EXPECT_GT(net.robot().link().counters().refused(), 0u);
  }
}

TEST(LinkDrive, WhenTheOperatorFallsSilentTheRobotIsAtRestWithinWatchdogPlusBrakingTime) {
  Scenario s = load("long_hallway.yaml");
  VirtualNetwork net(s, {}, {});
  LinkDrive d = connect(net, s);
  ASSERT_TRUE(d.session) << d.error;
  double v = 0.0;
  while (v < 1.5 && d.session->cycle()) v = net.robot().simulator().state().velocity.v;
  ASSERT_GE(v, 1.5) << "under way down the hallway";
  // The operator's side stops: no more commands, nobody listening.
  const double silent_from = net.now();
  const double watchdog = 0.3;
  double moving_until = silent_from, top = v;
  for (double t = silent_from; t < silent_from + watchdog + 3.0; t += 0.01) {
    net.runUntil(t, true);
    const double now_v = std::abs(net.robot().simulator().state().velocity.v);
    if (now_v > 1e-9) moving_until = t;
    top = std::max(top, now_v);  // it may speed up to its last command until the watchdog fires
  }
  const double brake = top / s.robot.max_acc_v_mps2;
  // The last command was sent up to 50 ms before the silence, and arrives 2 ms later.
  EXPECT_LE(moving_until, silent_from + watchdog + brake + 0.05 + 0.02);
  EXPECT_GE(moving_until, silent_from + watchdog - 0.06);  // it kept the last command that long
  EXPECT_EQ(net.robot().link().guard().state(), link::RobotState::kWatchdogStop);
  EXPECT_FALSE(net.robot().simulator().collided());
}

TEST(LinkDrive, TheEmergencyStopHoldsTheRobotUntilReleasedThenTheDriveGoesOn) {
  const Scenario s = load("long_hallway.yaml");
  VirtualNetwork net(s, {}, {});
  LinkDrive d = connect(net, s);
  ASSERT_TRUE(d.session) << d.error;
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(d.session->cycle());
  ASSERT_GT(net.robot().simulator().state().velocity.v, 0.5);
  d.robot->emergencyStop();
  const double x_stop = net.robot().simulator().state().pose.x;
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(d.session->cycle());  // the planner keeps commanding
  EXPECT_EQ(net.robot().simulator().state().velocity.v, 0.0);
  EXPECT_TRUE(d.robot->status().emergency_latched);
  EXPECT_EQ(d.robot->status().state, link::RobotState::kEmergencyStop);
  const double x_held = net.robot().simulator().state().pose.x;
  EXPECT_LT(x_held - x_stop, 1.2);  // braked at once: v^2 / 2a from under 2 m/s
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(d.session->cycle());
  EXPECT_EQ(net.robot().simulator().state().pose.x, x_held);  // still latched
  d.robot->releaseEmergency();
  while (d.session->cycle()) {
  }
  EXPECT_EQ(d.session->report().outcome, RunOutcome::kReached) << d.session->report().message;
  EXPECT_FALSE(d.session->report().collided);
}

TEST(LinkDrive, ThroughAFaultyNetworkNothingStaleIsActedOnAndTheDriveEndsSafely) {
  const Scenario s = load("doorway.yaml");
  int reached = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Faults f;
    f.loss = 0.1;
    f.duplicate = 0.1;
    f.bitflip = 0.05;
    f.delay_s = 0.01;
    f.jitter_s = 0.03;  // datagrams overtake one another
    f.seed = seed;
    VirtualNetwork net(s, {}, f);
    LinkDrive d = connect(net, s);
    ASSERT_TRUE(d.session) << d.error;
    while (d.session->cycle()) {
    }
    const RunReport r = d.session->report();
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + std::string(toString(r.outcome)) + " " +
                 r.message);
    EXPECT_FALSE(r.collided);
    EXPECT_FALSE(net.robot().simulator().collided());
    EXPECT_TRUE(d.frames_in_order);
    EXPECT_LE(d.oldest_frame_age_s, 0.3 + 1e-9);  // no scan older than the limit planned on
    const auto& c = net.robot().link().counters();
    EXPECT_GT(c.stale, 0u);          // the duplicates, refused
    EXPECT_GT(c.bad_checksum, 0u);   // the flipped bits, refused
    EXPECT_GT(net.flipped(), 0u);
    reached += r.outcome == RunOutcome::kReached;
    // Whatever the drive's end, the robot comes to rest by itself.
    const double t = net.now();
    net.runUntil(t + 0.3 + 2.0 / s.robot.max_acc_v_mps2 + 0.1, true);
    EXPECT_EQ(net.robot().simulator().state().velocity.v, 0.0);
  }
  EXPECT_GE(reached, 3);
}

// A network that, from `flood_from_s` on, delivers garbage as fast as it is read, on a clock
// that moves 0.1 ms a read, and stops the robot's serve() at `end_s`.
class FloodTransport final : public Transport {
 public:
  FloodTransport(double flood_from_s, double end_s, std::atomic<bool>& stop)
      : flood_from_s_(flood_from_s), end_s_(end_s), stop_(stop) {}
  [[nodiscard]] double now() const override { return t_; }
  void send(std::span<const std::uint8_t>, std::uint64_t) override {}
  std::optional<Datagram> receive(double until_s) override {
    if (t_ >= end_s_) stop_ = true;
    if (!pending_.empty()) {
      Datagram d{std::move(pending_.front()), 1};
      pending_.pop_front();
      return d;
    }
    if (t_ < flood_from_s_) {
      t_ = std::max(t_, std::min(until_s, flood_from_s_));
      return std::nullopt;
    }
    t_ += 1e-4;
    return Datagram{std::vector<std::uint8_t>(64, 0xAB), 1};
  }
  [[nodiscard]] std::string describe() const override { return "flood"; }
  void inject(std::vector<std::uint8_t> d) { pending_.push_back(std::move(d)); }

 private:
  double t_ = 0.0;
  double flood_from_s_, end_s_;
  std::atomic<bool>& stop_;
  std::deque<std::vector<std::uint8_t>> pending_;
};

TEST(RobotNode, AFloodOfDatagramsDoesNotStarveTheWatchdog) {
  const Scenario s = load("long_hallway.yaml");
  std::atomic<bool> stop{false};
  FloodTransport net(0.1, 3.0, stop);
  RobotNode node(s, {}, net);
  link::Endpoint op(1, std::nullopt);
  // The handshake's answer (the robot's challenge goes at time 0), one command at t = 0, then
  // nothing but garbage from 0.1 s on.
  link::Heartbeat answer;
  answer.echo_session = node.link().session();
  net.inject(op.make(answer, 1));
  net.inject(
      op.make(link::VelocityCommand{1.0, 0, 0, link::kCmdDeadman, node.link().session()}, 1));
  node.serve(stop);
  // The steps went on under the flood: the watchdog fired 0.3 s after the command and the robot
  // braked to rest (from at most 0.6 m/s at 2 m/s^2).
  EXPECT_GE(node.simulator().state().t_s, 2.9);
  EXPECT_EQ(node.simulator().state().velocity.v, 0.0);
  EXPECT_EQ(node.link().guard().state(), link::RobotState::kWatchdogStop);
  EXPECT_GT(node.link().counters().malformed, 10000u);
}

}  // namespace
}  // namespace colav::sim
