#include "colav/sim/link_robot.hpp"

#include "message_text.hpp"

#include <algorithm>
#include <cmath>

namespace colav::sim {
namespace {

constexpr double kCommandPeriodS = 0.05;  // 20 Hz while driving
constexpr double kHeartbeatPeriodS = 1.0;
constexpr double kHelloPeriodS = 0.25;  // before the handshake: a lost hello costs little

}  // namespace

LinkRobot::LinkRobot(std::unique_ptr<Transport> transport, const LinkRobotOptions& options)
    : transport_(std::move(transport)),
      options_(options),
      name_(transport_->describe()),
      link_(options.robot_id, options.key) {}

Result<std::unique_ptr<LinkRobot>> LinkRobot::connectUdp(const std::string& host, int port,
                                                         std::uint32_t robot_id,
                                                         const std::string& key_file) {
  LinkRobotOptions options;
  options.robot_id = robot_id;
  if (!key_file.empty()) {
    std::string why;
    options.key = link::readKeyFile(key_file, &why);
    if (!options.key) return Error{why};
  }
  auto transport = sim::connectUdp(host, port);
  if (!transport) return transport.error();
  return connect(std::move(transport.value()), options);
}

Result<std::unique_ptr<LinkRobot>> LinkRobot::connect(std::unique_ptr<Transport> transport,
                                                      const LinkRobotOptions& options) {
  std::unique_ptr<LinkRobot> robot(new LinkRobot(std::move(transport), options));
  const double deadline = robot->transport_->now() + options.connect_timeout_s;
  while (robot->transport_->now() < deadline) {
    robot->pump(std::min(deadline, robot->transport_->now() + 0.2));
    std::lock_guard lock(robot->mutex_);
    if (robot->link_.connected()) {
      robot->robot_session_ = robot->link_.robotSession();
      // Stops latched before we came are not ours to have seen: a latched robot stays latched,
      // and our planner is not held for them.
      robot->seen_latch_ = robot->link_.status(robot->transport_->now()).latch;
      robot->last_fresh_frame_s_ = robot->transport_->now();
      return robot;
    }
  }
  std::lock_guard lock(robot->mutex_);
  const link::LinkCounters& c = robot->link_.status(robot->transport_->now()).counters;
  std::string heard = "nothing heard";
  if (c.refused() > 0) {
    heard = std::to_string(c.refused()) + " datagrams refused (" + std::to_string(c.bad_tag) +
            " bad tag, " + std::to_string(c.unsigned_refused) + " unsigned, " +
            std::to_string(c.wrong_robot) + " for another robot id, " +
            std::to_string(c.malformed + c.too_short + c.bad_checksum) + " malformed)";
    if (c.bad_tag > 0) heard += ": the robot's key and ours differ, or only one of us has one";
  }
  const link::LinkStatus st = robot->link_.status(robot->transport_->now());
  if (st.refused_by_robot > 0) {
    heard = "the robot refused " + std::to_string(st.refused_by_robot) + " of our datagrams (" +
            st.notice + ")";
    if (st.notice == link::toString(link::NoticeCode::kUnsignedRefused)) {
      heard += ": the robot's key and ours differ, or only one of us has one";
    }
  }
  return Error{robot->name_ + ": no heartbeat from robot " + std::to_string(options.robot_id) +
               " within " + secondsText(options.connect_timeout_s) + " s: " + heard};
}

LinkRobot::~LinkRobot() {
  std::lock_guard lock(mutex_);
  // Stand, then hand control back, so another operator may drive.
  sendLocked(link_.command({}, false, transport_->now()));
  sendLocked(link_.releaseControl(transport_->now()));
}

double LinkRobot::heartbeatPeriodLocked() const {
  return link_.connected() ? kHeartbeatPeriodS : kHelloPeriodS;
}

void LinkRobot::sendLocked(const std::vector<std::uint8_t>& bytes) {
  if (!bytes.empty()) transport_->send(bytes);
}

void LinkRobot::serviceLocked(double now_s) {
  constexpr double kEps = 1e-9;  // a due time reached is due, whatever the rounding
  if (now_s - last_heartbeat_s_ >= heartbeatPeriodLocked() - kEps || link_.heartbeatDue()) {
    last_heartbeat_s_ = now_s;
    sendLocked(link_.heartbeat(now_s));
  }
  if (estop_unconfirmed_) {
    if (link_.status(now_s).emergency_latched) {
      estop_unconfirmed_ = false;
    } else if (now_s - last_command_sent_s_ >= kCommandPeriodS - kEps) {
      sendLocked(link_.emergencyStop(now_s));  // until the robot says it holds
      last_command_sent_s_ = now_s;
      return;
    }
  }
  noteLatchLocked(now_s);
  if (!released_ && command_set_s_ > -1e299 &&
      now_s - last_command_sent_s_ >= kCommandPeriodS - kEps) {
    // A command the planner has not renewed for a while is stale: stand instead. So does one
    // after an emergency stop our person has not released.
    const bool fresh = now_s - command_set_s_ <= options_.command_hold_s && !held_after_stop_;
    const link::Twist t =
        fresh ? link::Twist{command_.v, command_.vy, command_.omega} : link::Twist{};
    sendLocked(link_.command(t, fresh && deadman_, now_s));
    last_command_sent_s_ = now_s;
  }
}

void LinkRobot::pump(double until_s) {
  double wake = until_s;
  {
    std::lock_guard lock(mutex_);
    const double now = transport_->now();
    serviceLocked(now);
    wake = std::min({until_s, last_heartbeat_s_ + heartbeatPeriodLocked(),
                     command_set_s_ > -1e299 && !released_
                         ? last_command_sent_s_ + kCommandPeriodS
                         : until_s});
    wake = std::max(wake, now + 1e-6);  // the clock moves on, even for a due time just missed
  }
  // Receiving does not hold the lock: an emergency stop from another thread goes out at once.
  if (auto d = transport_->receive(wake)) {
    std::lock_guard lock(mutex_);
    link_.receive(d->bytes, transport_->now());
    if (link_.heartbeatDue()) serviceLocked(transport_->now());  // the handshake, at once
  }
}

void LinkRobot::service() {
  // Everything that is there now, a bounded number (a flood must not hold the caller), then
  // what is due.
  constexpr int kMaxDatagrams = 256;
  for (int i = 0; i < kMaxDatagrams; ++i) {
    auto d = transport_->receive(transport_->now());
    if (!d) break;
    std::lock_guard lock(mutex_);
    link_.receive(d->bytes, transport_->now());
  }
  std::lock_guard lock(mutex_);
  const double now = transport_->now();
  serviceLocked(now);
  takeFreshScanLocked(now);  // heard, not planned on
}

std::optional<link::AssembledScan> LinkRobot::takeFreshScanLocked(double now_s) {
  std::optional<link::AssembledScan> scan = link_.takeScan();
  if (!scan) return scan;
  const double age = link_.robotTime(now_s) - link::toSeconds(scan->stamp_ns);
  if (age > options_.max_scan_age_s) {
    ++stale_scans_;  // the world has moved on since: not planned on
    return std::nullopt;
  }
  last_frame_age_s_ = std::max(0.0, age);
  last_fresh_frame_s_ = now_s;
  return scan;
}

void LinkRobot::releaseControl() {
  std::lock_guard lock(mutex_);
  const double now = transport_->now();
  command_ = {};
  deadman_ = false;
  sendLocked(link_.command({}, false, now));
  sendLocked(link_.releaseControl(now));
  released_ = true;
}

bool LinkRobot::nextFrame(SensorFrame& frame) {
  for (;;) {
    std::optional<link::AssembledScan> scan;
    {
      std::lock_guard lock(mutex_);
      const double now = transport_->now();
      scan = takeFreshScanLocked(now);
      if (link_.robotSession() != robot_session_) {
        // A new process of the robot: its odometry frame and state are not the drive's.
        error_ = name_ + ": the robot restarted (a new session) during the drive";
        return false;
      }
      if (scan && !poseInBounds(scan->first.x, scan->first.y)) {
        // Nonsense from the robot (or a broken odometry) must not pass for progress.
        error_ = name_ + ": the robot reports a pose (" + std::to_string(scan->first.x) + ", " +
                 std::to_string(scan->first.y) + ") beyond " +
                 secondsText(options_.max_pose_m) + " m of its origin";
        return false;
      }
      if (!scan) {
        const link::LinkStatus st = link_.status(now);
        if (st.quiet_s > options_.link_timeout_s) {
          error_ = name_ + ": nothing from the robot for " + secondsText(st.quiet_s) + " s";
          return false;
        }
        if (now - last_fresh_frame_s_ > options_.link_timeout_s) {
          error_ = name_ + ": no fresh scan for " + secondsText(now - last_fresh_frame_s_) +
                   " s (" + std::to_string(stale_scans_) + " too old to plan on)";
          return false;
        }
      }
    }
    if (!scan) {
      pump(transport_->now() + 0.1);
      continue;
    }
    const link::ScanSegment& g = scan->first;
    frame.stamp_s = link::toSeconds(scan->stamp_ns);
    frame.pose = {g.x, g.y, g.theta};
    frame.velocity = {g.v, g.vy, g.omega};
    core::LaserScan& s = frame.scan;
    const size_t n = scan->ranges_mm.size();
    s.ranges.resize(n);
    s.angles.resize(n);
    for (size_t i = 0; i < n; ++i) {
      s.ranges[i] = link::rangeFromMm(scan->ranges_mm[i]);
      s.angles[i] = g.angle_min + static_cast<double>(i) * g.angle_increment;
    }
    s.max_range_m = g.range_max;
    s.mount = {g.mount_x, g.mount_y, g.mount_theta};
    return true;
  }
}

void LinkRobot::sendCommand(const core::Command& command) {
  std::lock_guard lock(mutex_);
  const double now = transport_->now();
  noteLatchLocked(now);
  command_ = command.finite() ? command : core::Command{};
  deadman_ = command.finite();
  released_ = false;
  command_set_s_ = now;
  if (held_after_stop_) {
    sendLocked(link_.command({}, false, now));  // the person resumes, not the planner
  } else {
    sendLocked(link_.command({command_.v, command_.vy, command_.omega}, deadman_, now));
  }
  last_command_sent_s_ = now;
}

void LinkRobot::stop() {
  std::lock_guard lock(mutex_);
  const double now = transport_->now();
  command_ = {};
  deadman_ = false;
  released_ = false;
  command_set_s_ = now;
  sendLocked(link_.command({}, false, now));
  last_command_sent_s_ = now;
}

core::Command LinkRobot::command() const {
  std::lock_guard lock(mutex_);
  return command_;
}

GroundTruth* LinkRobot::groundTruth() { return simulated() ? &remote_truth_ : nullptr; }

bool LinkRobot::RemoteTruth::sawCollision() const {
  std::lock_guard lock(robot_.mutex_);
  return robot_.link_.status(robot_.transport_->now()).collided;
}

double LinkRobot::RemoteTruth::minClearance() const {
  std::lock_guard lock(robot_.mutex_);
  return robot_.link_.minClearance();
}

double LinkRobot::reactionAllowance() const {
  std::lock_guard lock(mutex_);
  // A command answers a scan that was already this old; it reaches the robot half a round trip
  // later (the round trip, to be safe); it is repeated while fresh; and when the link is lost
  // the robot keeps the last one it got for its watchdog time.
  const link::LinkStatus st = link_.status(transport_->now());
  constexpr double kUnmeasuredRttS = 0.05;
  const double rtt = st.rtt_max_s >= 0 ? st.rtt_max_s : kUnmeasuredRttS;
  return last_frame_age_s_ + rtt + options_.command_hold_s +
         link_.robotHeartbeat().watchdog_ms / 1000.0;
}

void LinkRobot::emergencyStop() {
  std::lock_guard lock(mutex_);
  // Twice now, and again at 20 Hz until the robot reports it latched: a stop must not be lost.
  sendLocked(link_.emergencyStop(transport_->now()));
  sendLocked(link_.emergencyStop(transport_->now()));
  estop_unconfirmed_ = true;
}

void LinkRobot::releaseEmergency() {
  std::lock_guard lock(mutex_);
  estop_unconfirmed_ = false;
  // Our person's act: the drive may go on, unless the stop is another operator's (the robot
  // refuses our release then, and our person releases again once it has been released there).
  const double now = transport_->now();
  noteLatchLocked(now);
  if (!link_.status(now).latched_by_other) held_after_stop_ = false;
  sendLocked(link_.releaseEmergency(now));
}

void LinkRobot::noteLatchLocked(double now_s) {
  const link::LinkStatus st = link_.status(now_s);
  if (st.latch != seen_latch_) {
    // A stop latched on the robot, by us or anyone: whoever releases it, our planner stands
    // until our person releases (or resumes) here.
    seen_latch_ = st.latch;
    if (st.latch != 0) held_after_stop_ = true;
  }
}

bool LinkRobot::heldAfterStop() const {
  std::lock_guard lock(mutex_);
  return held_after_stop_;
}

bool LinkRobot::poseInBounds(double x, double y) const {
  return std::isfinite(x) && std::isfinite(y) && std::abs(x) <= options_.max_pose_m &&
         std::abs(y) <= options_.max_pose_m;
}

link::LinkStatus LinkRobot::status() const {
  std::lock_guard lock(mutex_);
  return link_.status(transport_->now());
}

link::Limits LinkRobot::robotLimits() const {
  std::lock_guard lock(mutex_);
  return link_.robotHeartbeat().limits;
}

double LinkRobot::robotWatchdog() const {
  std::lock_guard lock(mutex_);
  return link_.robotHeartbeat().watchdog_ms / 1000.0;
}

bool LinkRobot::simulated() const {
  std::lock_guard lock(mutex_);
  return (link_.robotHeartbeat().capabilities & link::kCapSimulated) != 0;
}

std::uint64_t LinkRobot::staleScans() const {
  std::lock_guard lock(mutex_);
  return stale_scans_;
}

std::string LinkRobot::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void holdLowerLimits(const link::Limits& limits, RobotSpec& robot, core::Params& params) {
  const auto lower = [](double& ours, double theirs) { ours = std::min(ours, theirs); };
  lower(robot.max_v_mps, limits.max_v_mps);
  lower(robot.max_omega_radps, limits.max_omega_radps);
  lower(robot.max_acc_v_mps2, limits.max_acc_mps2);
  lower(robot.max_acc_omega_radps2, limits.max_acc_rot_radps2);
  lower(params.max_v_mps, robot.max_v_mps);
  lower(params.max_omega_radps, robot.max_omega_radps);
  lower(params.max_acc_v_mps2, robot.max_acc_v_mps2);
  lower(params.max_acc_omega_radps2, robot.max_acc_omega_radps2);
  if (robot.drive == core::DriveType::kOmni) lower(params.max_vy_mps, limits.max_vy_mps);
}

}  // namespace colav::sim
