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
      origin_s_(transport.now()),
      params_(scenario.params),
      teleop_guard_(linkConfig(scenario, options).guard) {
  target_.pose = {scenario.goal.position.x(), scenario.goal.position.y(),
                  scenario.goal.yaw.value_or(0.0)};
  target_.has_heading = scenario.goal.yaw.has_value();
}

void RobotNode::watch(std::function<void(const CycleRecord&)> on_cycle) {
  if (!planner_) planner_ = std::make_unique<core::Planner>(params_);
  on_cycle_ = std::move(on_cycle);
}

void RobotNode::teleop(const core::Command& wanted) {
  std::lock_guard<std::mutex> lock(teleop_mutex_);
  teleop_inbox_ = wanted;
}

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
  link::Twist set = link_.control(report(), t, robot_.stepSeconds());
  const bool scanned = robot_.scanDue();
  if (scanned) {
    robot_.takeScan(frame_);
    link::RobotScan scan;
    scan.stamp_s = frame_.stamp_s;
    scan.pose = report();
    const auto& a = frame_.scan.angles;
    scan.angle_min = a.empty() ? 0.0 : a.front();
    scan.angle_increment = a.size() > 1 ? a[1] - a[0] : 0.0;
    scan.range_max = frame_.scan.max_range_m;
    scan.mount_x = frame_.scan.mount.x;
    scan.mount_y = frame_.scan.mount.y;
    scan.mount_theta = frame_.scan.mount.theta;
    scan.ranges_m = frame_.scan.ranges;
    link_.publishScan(scan);
  }
  if (planner_) set = teleopStep(t, scanned ? &frame_ : nullptr, set);
  robot_.sendCommand({set.v, set.vy, set.omega});
  robot_.stepOnce();
}

link::Twist RobotNode::teleopStep(double t, const SensorFrame* frame, const link::Twist& link_set) {
  {
    std::lock_guard<std::mutex> lock(teleop_mutex_);
    if (teleop_inbox_) {
      teleop_wanted_ = *teleop_inbox_;
      teleop_inbox_.reset();
      teleop_at_s_ = t;
    }
  }
  // The link first: an operator in control there (or a latched emergency stop) drives, and a
  // person's Twist waits until control is free again.
  const link::RobotGuard& g = link_.guard();
  const bool link_drives = g.controller() != 0 || g.emergencyLatched();
  const bool fresh = !link_drives && t - teleop_at_s_ <= kTeleopHoldS;
  const core::StepResult* res = nullptr;
  if (frame != nullptr) {
    res = &planner_->step(frame->stamp_s, frame->scan, frame->pose, frame->velocity, target_);
    // The same braking and footprint checks as the planner's own, against this scan.
    if (fresh) teleop_limited_ = planner_->limit(frame->pose, frame->velocity, teleop_wanted_);
  }
  if (!fresh) teleop_limited_ = {};  // the Twists stopped (or the link took over): stop
  link::Twist set = link_set;
  if (link_drives) {
    teleop_driving_ = false;
    teleop_guard_ = link::RobotGuard(teleop_guard_.config());  // a later Twist ramps from rest
  } else if (fresh || teleop_driving_) {
    // The person's set-point through the guard's limits and ramps: braking at full
    // deceleration once the Twists stop, until at rest.
    (void)teleop_guard_.command(kTeleopSession,
                                {teleop_limited_.v, teleop_limited_.vy, teleop_limited_.omega},
                                true, false, t);
    set = teleop_guard_.update(t, robot_.stepSeconds());
    teleop_driving_ = fresh || !set.isZero();
  }
  if (res != nullptr && on_cycle_) {
    // What the robot was told: the person's capped Twist (zero once they stopped) while a
    // person drives, else the link guard's set-point.
    const core::Command sent =
        teleop_driving_ ? teleop_limited_ : core::Command{set.v, set.vy, set.omega};
    std::optional<core::Command> wanted;
    if (fresh) wanted = teleop_wanted_;
    on_cycle_(
        {*frame, target_, *res, sent, planner_->params(), planner_->paramsVersion(), wanted});
  }
  return set;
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
