#include "colav/link/robot_link.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace colav::link {

RobotLink::RobotLink(RobotLinkConfig config, Send send, std::uint64_t session)
    : config_(std::move(config)),
      send_(std::move(send)),
      endpoint_(config_.robot_id, config_.key, session),
      guard_(config_.guard) {}

void RobotLink::toPeers(const Payload& payload, double now_s) {
  const auto bytes = endpoint_.make(payload, toNanoseconds(now_s));
  if (bytes.empty()) return;
  for (const auto& [id, peer] : peers_) {
    // On a keyed link only authenticated operators get the robot's data.
    if (peer.trusted && now_s - peer.last_heard_s <= kPeerTimeoutS) send_(id, bytes);
  }
}

void RobotLink::forgetQuietPeers(double now_s) {
  if (peers_.size() < kMaxPeers) return;
  for (auto it = peers_.begin(); it != peers_.end();) {
    it = now_s - it->second.last_heard_s > kPeerTimeoutS ? peers_.erase(it) : std::next(it);
  }
}

void RobotLink::notice(std::uint64_t peer, NoticeCode code, double now_s) {
  Peer& p = peers_[peer];
  if (now_s - p.last_notice_s < 0.5) return;  // told recently
  p.last_notice_s = now_s;
  const auto bytes = endpoint_.make(Notice{code, guard_.controller()}, toNanoseconds(now_s));
  if (!bytes.empty()) send_(peer, bytes);
  note(std::string("refused operator ") + std::to_string(p.session) + ": " + toString(code));
}

void RobotLink::sendOdometry(double now_s) {
  const RobotReport& r = report_;
  Odometry o;
  o.x = r.x;
  o.y = r.y;
  o.theta = r.theta;
  o.v = r.measured.v;
  o.vy = r.measured.vy;
  o.omega = r.measured.omega;
  o.applied_v = guard_.applied().v;
  o.applied_vy = guard_.applied().vy;
  o.applied_omega = guard_.applied().omega;
  o.state = config_.simulated && r.collided ? RobotState::kCollided : guard_.state();
  o.flags = static_cast<std::uint8_t>((r.collided ? kOdoCollided : 0) |
                                      (guard_.emergencyLatched() ? kOdoEmergencyLatched : 0) |
                                      (guard_.clamped() ? kOdoClamped : 0));
  o.echo_sequence = echo_sequence_;
  o.echo_stamp_ns = echo_stamp_ns_;
  o.controller_session = guard_.controller();
  if (config_.simulated) {
    o.clearance_mm = std::isfinite(r.clearance_m)
                         ? static_cast<std::uint16_t>(std::clamp(r.clearance_m * 1000.0, 0.0, 65534.0))
                         : kRangeNoReturn;
  }
  toPeers(o, now_s);
  last_odometry_s_ = now_s;
}

void RobotLink::receive(std::span<const std::uint8_t> datagram, std::uint64_t peer,
                        double now_s) {
  const std::uint64_t unauthenticated =
      endpoint_.counters().unsigned_refused + endpoint_.counters().bad_tag;
  const auto got = endpoint_.accept(datagram);
  if (!got) {
    // Tell a sender we cannot authenticate why it is ignored (signed, rate-limited): a person
    // with the wrong key, or none, then learns it from the operator side's error.
    if (endpoint_.keyed() &&
        endpoint_.counters().unsigned_refused + endpoint_.counters().bad_tag > unauthenticated) {
      forgetQuietPeers(now_s);
      notice(peer, NoticeCode::kUnsignedRefused, now_s);
    }
    return;
  }
  const Header& h = got->message.header;
  forgetQuietPeers(now_s);
  Peer& p = peers_[peer];
  const bool trusted = got->authenticated || !endpoint_.keyed();
  const bool new_peer = now_s - p.last_heard_s > kPeerTimeoutS || p.session != h.session;
  if (p.session != h.session) p.clock = ClockOffset();
  p.last_heard_s = now_s;
  p.session = h.session;
  p.trusted = trusted;
  if (trusted) p.clock.add(now_s, toSeconds(h.stamp_ns));
  if (new_peer && h.type == MessageType::kHeartbeat) {
    last_heartbeat_s_ = -1e300;  // introduce ourselves at once, not at the next beat
    note("operator " + std::to_string(h.session) + " connected" +
         (got->authenticated ? " (authenticated)" : ""));
  }
  if (const auto* c = std::get_if<VelocityCommand>(&got->message.payload)) {
    if (c->robot_session != endpoint_.session()) {
      notice(peer, NoticeCode::kWrongSession, now_s);
      return;
    }
    if (p.clock.age(now_s, toSeconds(h.stamp_ns)) > config_.guard.watchdog_s) {
      ++late_commands_;  // the watchdog would already have stopped it: do not start again
      return;
    }
    const auto verdict = guard_.command(h.session, {c->v, c->vy, c->omega},
                                        (c->flags & kCmdDeadman) != 0,
                                        (c->flags & kCmdReleaseControl) != 0, now_s);
    if (verdict == RobotGuard::Verdict::kControlHeld) {
      notice(peer, NoticeCode::kControlHeld, now_s);
    } else if (verdict == RobotGuard::Verdict::kEmergencyLatched) {
      notice(peer, NoticeCode::kEmergencyLatched, now_s);
    } else {
      echo_sequence_ = h.sequence;
      echo_stamp_ns_ = h.stamp_ns;
      sendOdometry(now_s);  // at once: the operator's round-trip time
    }
  } else if (const auto* s = std::get_if<EmergencyStop>(&got->message.payload)) {
    if (s->robot_session == 0 || s->robot_session == endpoint_.session()) {
      if (!guard_.emergencyLatched()) {
        note(std::string("emergency stop from operator ") + std::to_string(h.session) +
             (got->authenticated ? "" : " (unsigned)"));
      }
      guard_.emergencyStop();
      sendOdometry(now_s);
    }
  } else if (const auto* r = std::get_if<EmergencyRelease>(&got->message.payload)) {
    // The endpoint let it through: signed on a keyed link. It must name this session.
    if (r->robot_session == endpoint_.session() && guard_.emergencyLatched()) {
      guard_.releaseEmergency();
      note("emergency stop released by operator " + std::to_string(h.session));
      sendOdometry(now_s);
    }
  }
}

Twist RobotLink::control(const RobotReport& report, double now_s, double dt_s) {
  report_ = report;
  const Twist t = guard_.update(now_s, dt_s);
  const RobotState state = guard_.state();
  if (state != last_state_) {
    note(std::string("state: ") + toString(last_state_) + " -> " + toString(state));
    last_state_ = state;
  }
  if (now_s - last_heartbeat_s_ >= kHeartbeatPeriodS) {
    last_heartbeat_s_ = now_s;
    Heartbeat hb;
    hb.role = Role::kRobot;
    hb.state = state;
    hb.capabilities = static_cast<std::uint16_t>((config_.omni ? kCapOmni : 0) |
                                                 (config_.simulated ? kCapSimulated : 0) |
                                                 (config_.key ? kCapKeyed : 0));
    hb.limits = config_.guard.limits;
    hb.watchdog_ms = static_cast<std::uint16_t>(std::lround(config_.guard.watchdog_s * 1000.0));
    hb.peer_session = guard_.controller();
    toPeers(hb, now_s);
  }
  if (now_s - last_odometry_s_ >= kOdometryPeriodS - 1e-9) sendOdometry(now_s);
  return t;
}

void RobotLink::publishScan(const RobotScan& scan) {
  std::vector<std::uint16_t> mm(scan.ranges_m.size());
  for (std::size_t i = 0; i < mm.size(); ++i) mm[i] = rangeToMm(scan.ranges_m[i], scan.range_max);
  ScanSegment proto;
  proto.scan_id = ++scan_id_;
  proto.scan_stamp_ns = toNanoseconds(scan.stamp_s);
  proto.x = scan.pose.x;
  proto.y = scan.pose.y;
  proto.theta = scan.pose.theta;
  proto.v = scan.pose.measured.v;
  proto.vy = scan.pose.measured.vy;
  proto.omega = scan.pose.measured.omega;
  proto.angle_min = scan.angle_min;
  proto.angle_increment = scan.angle_increment;
  proto.range_max = scan.range_max;
  proto.mount_x = scan.mount_x;
  proto.mount_y = scan.mount_y;
  proto.mount_theta = scan.mount_theta;
  for (const ScanSegment& s : splitScan(proto, mm)) toPeers(s, scan.stamp_s);
}

}  // namespace colav::link
