#include "colav/sim/robot_node.hpp"

#include <algorithm>
#include <cmath>

namespace colav::sim {

link::Limits limitsOf(const RobotSpec& robot) {
  link::Limits l;
  l.max_v_mps = robot.max_v_mps;
  l.max_vy_mps = robot.drive == core::DriveType::kOmni ? robot.max_v_mps : 0.0;
  l.max_omega_radps = robot.max_omega_radps;
  l.max_acc_mps2 = robot.max_acc_v_mps2;
  l.max_acc_rot_radps2 = robot.max_acc_omega_radps2;
  return l;
}

namespace {

link::RobotLinkConfig linkConfig(const Scenario& s, const RobotNodeOptions& o) {
  link::RobotLinkConfig c;
  c.robot_id = o.robot_id;
  c.key = o.key;
  c.guard.limits = limitsOf(s.robot);
  c.guard.watchdog_s = o.watchdog_s;
  c.guard.control_timeout_s = o.control_timeout_s;
  c.guard.track_width_m = s.robot.track_width_m;
  c.omni = s.robot.drive == core::DriveType::kOmni;
  c.simulated = true;
  return c;
}

}  // namespace

RobotNode::RobotNode(const Scenario& scenario, const RobotNodeOptions& options,
                     Transport& transport)
    : transport_(transport),
      robot_(scenario),
      link_(linkConfig(scenario, options),
            [this](std::uint64_t peer, std::span<const std::uint8_t> bytes) {
              transport_.send(bytes, peer);
            }),
      origin_s_(transport.now()) {}

void RobotNode::setLog(std::function<void(const std::string&)> log) {
  link_.log = [this, log = std::move(log)](const std::string& line) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[%9.3f] ", robot_.state().t_s);
    log(stamp + line);
  };
}

void RobotNode::receive(const Datagram& datagram, double now_s) {
  if (link_.receive(datagram.bytes, datagram.peer, now_s)) transport_.verified(datagram.peer);
}

double RobotNode::nextStepTime() const { return robot_.state().t_s; }

link::RobotReport RobotNode::report() const {
  const SimState& s = robot_.state();
  link::RobotReport r;
  r.x = s.pose.x;
  r.y = s.pose.y;
  r.theta = s.pose.theta;
  r.measured = {s.velocity.v, s.velocity.vy, s.velocity.omega};
  r.collided = robot_.collided();
  r.clearance_m = s.clearance_m;
  return r;
}

void RobotNode::step() {
  const double t = robot_.state().t_s;
  const link::Twist set = link_.control(report(), t, robot_.stepSeconds());
  robot_.sendCommand({set.v, set.vy, set.omega});
  if (robot_.scanDue()) {
    SensorFrame f;
    robot_.takeScan(f);
    link::RobotScan scan;
    scan.stamp_s = f.stamp_s;
    scan.pose = report();
    const auto& a = f.scan.angles;
    scan.angle_min = a.empty() ? 0.0 : a.front();
    scan.angle_increment = a.size() > 1 ? a[1] - a[0] : 0.0;
    scan.range_max = f.scan.max_range_m;
    scan.mount_x = f.scan.mount.x;
    scan.mount_y = f.scan.mount.y;
    scan.mount_theta = f.scan.mount.theta;
    scan.ranges_m = f.scan.ranges;
    link_.publishScan(scan);
  }
  robot_.stepOnce();
}

void RobotNode::serve(const std::atomic<bool>& stop) {
  while (!stop.load()) {
    // A due step first: a flood of datagrams must not starve the control loop (the watchdog).
    const double next = origin_s_ + nextStepTime();
    if (transport_.now() >= next) {
      step();
      continue;
    }
    // One clock for everything the robot stamps and times: the simulator's. A datagram is timed
    // no later than the step it is taken at.
    if (auto d = transport_.receive(next)) {
      receive(*d, std::min(transport_.now() - origin_s_, nextStepTime()));
    }
  }
}

}  // namespace colav::sim
