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
  // Only operators that finished the handshake are kept, and only those still heard get the
  // robot's data: a replayer of an earlier process's datagrams, or anyone without the key,
  // gets none.
  for (const auto& [session, op] : operators_) {
    if (alive(op, now_s)) send_(op.peer, bytes);
  }
}

std::size_t RobotLink::establishedOperators(double now_s) const {
  return static_cast<std::size_t>(std::count_if(
      operators_.begin(), operators_.end(), [&](const auto& o) { return alive(o.second, now_s); }));
}

RobotLink::Operator* RobotLink::addOperator(std::uint64_t session, double now_s) {
  if (operators_.size() >= kMaxOperators) {
    // Make room by the operator heard longest ago, never one still heard.
    auto oldest = operators_.begin();
    for (auto it = operators_.begin(); it != operators_.end(); ++it) {
      if (it->second.last_heard_s < oldest->second.last_heard_s) oldest = it;
    }
    if (alive(oldest->second, now_s)) return nullptr;
    operators_.erase(oldest);
  }
  return &operators_[session];
}

bool RobotLink::RateLimit::take(double now_s) {
  tokens = std::min(per_s, tokens + std::max(0.0, now_s - clock_s) * per_s);
  clock_s = now_s;
  if (tokens < 1.0) return false;
  tokens -= 1.0;
  return true;
}

void RobotLink::notice(std::uint64_t session, Operator& op, NoticeCode code, double now_s) {
  if (now_s - op.last_notice_s < 0.5) return;  // told recently
  op.last_notice_s = now_s;
  const auto bytes = endpoint_.make(Notice{code, guard_.controller()}, toNanoseconds(now_s));
  if (!bytes.empty()) send_(op.peer, bytes);
  note("refused operator " + std::to_string(session) + ": " + toString(code));
}

void RobotLink::refuseAnonymously(std::uint64_t peer, double now_s) {
  const Refused& r = endpoint_.lastRefused();
  if (endpoint_.keyed() &&
      (r.why == Refused::Why::kUnauthenticated || r.why == Refused::Why::kWrongRobot)) {
    // Whatever id it named: answering only our own id would tell a prober which it is.
    sendRefusal(peer, NoticeCode::kUnsignedRefused, r.robot_id, now_s);
  } else if (r.why == Refused::Why::kStale && r.type != MessageType::kHeartbeat) {
    sendRefusal(peer, NoticeCode::kStale, r.robot_id, now_s);  // someone else may be sending as it
  }
}

void RobotLink::sendRefusal(std::uint64_t peer, NoticeCode code, std::uint32_t robot_id,
                            double now_s) {
  // One budget for every unverified sender together, so a flood earns a fixed trickle.
  if (!refusals_.take(now_s)) {
    ++refusals_held_back_;
    return;
  }
  ++refusals_sent_;
  const auto bytes = Endpoint::refusal(code, robot_id);
  if (!bytes.empty()) send_(peer, bytes);
}

void RobotLink::heartbeat(std::uint64_t session, const Operator& op, double now_s) {
  Heartbeat hb;
  hb.role = Role::kRobot;
  hb.state = config_.simulated && report_.collided ? RobotState::kCollided : guard_.state();
  hb.capabilities = static_cast<std::uint16_t>((config_.omni ? kCapOmni : 0) |
                                               (config_.simulated ? kCapSimulated : 0) |
                                               (config_.key ? kCapKeyed : 0));
  hb.limits = config_.guard.limits;
  hb.watchdog_ms = static_cast<std::uint32_t>(
      std::lround(std::clamp(config_.guard.watchdog_s * 1000.0, 0.0, 4.0e9)));
  hb.controller_session = guard_.controller();
  hb.echo_session = session;
  hb.echo_stamp_ns = op.beat_stamp_ns;
  const auto bytes = endpoint_.make(hb, toNanoseconds(now_s));
  if (!bytes.empty()) send_(op.peer, bytes);
}

void RobotLink::challenge(std::uint64_t peer, std::uint64_t session, std::uint64_t stamp_ns,
                          double now_s) {
  // Stateless, as DTLS's cookie: nothing is kept for a sender until its echo comes back, and
  // all challenges together are rate-limited (a replayer earns at most one per datagram).
  // Two slots a session, from a hash salted per process: a session is held back only when both
  // are busy, so a new operator shares both with a replayer's few sessions only by rare chance.
  const std::uint64_t h = (session ^ challenge_salt_) * 0x9E3779B97F4A7C15ull;
  double& first = challenged_s_[h >> 56];
  double& second = challenged_s_[(h >> 40) & 0xFF];
  if (now_s - first < kChallengesPerSessionS && now_s - second < kChallengesPerSessionS) return;
  if (!challenges_.take(now_s)) return;
  first = second = now_s;
  // Who we are and nothing more: no limits, state or controller before the handshake.
  Heartbeat hb;
  hb.role = Role::kRobot;
  hb.capabilities = config_.key ? kCapKeyed : 0;
  hb.echo_session = session;
  hb.echo_stamp_ns = stamp_ns;
  hb.flags = kBeatChallenge;
  const auto bytes = endpoint_.make(hb, toNanoseconds(now_s));
  if (!bytes.empty()) send_(peer, bytes);
}

bool RobotLink::onHeartbeat(std::uint64_t peer, const Header& h, const Heartbeat& hb,
                            double now_s) {
  if (hb.role != Role::kOperator) return false;
  // The echo proves the heartbeat was made after this process's datagram reached the operator:
  // a recording from before cannot hold our session, a held-back one a fresh stamp.
  const bool proven =
      hb.echo_session == endpoint_.session() && echoFresh(hb.echo_stamp_ns, now_s, kEchoMaxAgeS);
  const auto it = operators_.find(h.session);
  if (it == operators_.end()) {
    Operator* op = proven ? addOperator(h.session, now_s) : nullptr;
    if (op == nullptr) {
      if (!proven) challenge(peer, h.session, h.stamp_ns, now_s);
      return false;
    }
    op->peer = peer;
    op->last_heard_s = now_s;
    op->beat_stamp_ns = h.stamp_ns;
    note("operator " + std::to_string(h.session) + " connected" +
         (endpoint_.keyed() ? " (authenticated)" : " (unauthenticated link)"));
    heartbeat(h.session, *op, now_s);  // introduce ourselves at once, not at the next beat
    return true;
  }
  Operator& op = it->second;
  if (hb.echo_session != endpoint_.session()) {
    // It no longer knows us (it took up another robot session): no more data, and ask again.
    note("operator " + std::to_string(h.session) + " lost the handshake");
    operators_.erase(it);
    challenge(peer, h.session, h.stamp_ns, now_s);
    return false;
  }
  if (!proven) return false;  // held back: it does not count as heard, nor move the address
  op.peer = peer;  // a roaming operator moves
  op.last_heard_s = now_s;
  op.beat_stamp_ns = std::max(op.beat_stamp_ns, h.stamp_ns);
  return true;
}

void RobotLink::onCommand(std::uint64_t session, Operator& op, const Header& h,
                          const VelocityCommand& c, bool late, double now_s) {
  if (c.robot_session != endpoint_.session()) {
    notice(session, op, NoticeCode::kWrongSession, now_s);
    return;
  }
  if (late) {
    ++late_commands_;  // the watchdog would already have stopped it: do not start again
    notice(session, op, NoticeCode::kLate, now_s);
    return;
  }
  if ((c.flags & kCmdReleaseControl) != 0 && guard_.emergencyLatched() && latched_by_ == session) {
    // An operator that leaves hands back its stop too: from now on anyone's to release.
    latched_by_ = 0;
    note("operator " + std::to_string(session) +
         " left; its emergency stop is anyone's to release");
  }
  const auto verdict = guard_.command(session, {c.v, c.vy, c.omega}, (c.flags & kCmdDeadman) != 0,
                                      (c.flags & kCmdReleaseControl) != 0, now_s);
  if (verdict == RobotGuard::Verdict::kControlHeld) {
    notice(session, op, NoticeCode::kControlHeld, now_s);
  } else if (verdict == RobotGuard::Verdict::kEmergencyLatched) {
    notice(session, op, NoticeCode::kEmergencyLatched, now_s);
  } else {
    echo_sequence_ = h.sequence;
    echo_stamp_ns_ = h.stamp_ns;
    sendOdometry(now_s);  // at once: the operator's round-trip time
  }
}

void RobotLink::onStop(std::uint64_t session, bool owned, double now_s) {
  // Stopping is always safe: late, unsigned, naming another session of the robot, or from an
  // operator without the handshake, a stop latches.
  if (!guard_.emergencyLatched()) {
    ++latch_;
    latched_by_ = owned ? session : 0;
    note("emergency stop " + std::to_string(latch_) + " from operator " + std::to_string(session) +
         (owned ? "" : " (unsigned)"));
  } else if (latched_by_ == 0 && owned) {
    latched_by_ = session;  // a signed stop on an unsigned one: its person holds it now
  }
  guard_.emergencyStop();
  sendOdometry(now_s);
}

void RobotLink::onRelease(std::uint64_t session, Operator& op, const EmergencyRelease& r,
                          bool late, double now_s) {
  if (r.robot_session != endpoint_.session() || !guard_.emergencyLatched()) return;
  if (late) {
    ++late_commands_;  // a release held back chooses when the stop ends: refused
    notice(session, op, NoticeCode::kLate, now_s);
    return;
  }
  // Whose stop: the operator that latched it releases it. A stop that came unsigned (a person
  // without the key, a button), or whose operator handed back control or is gone, any operator
  // in the handshake may release: its person decides.
  const auto latcher = operators_.find(latched_by_);
  const bool latcher_gone = latcher == operators_.end() || !alive(latcher->second, now_s);
  if (r.latch != latch_ || (latched_by_ != 0 && latched_by_ != session && !latcher_gone)) {
    notice(session, op, NoticeCode::kNotYours, now_s);
    return;
  }
  guard_.releaseEmergency();
  note("emergency stop " + std::to_string(latch_) + " released by operator " +
       std::to_string(session));
  sendOdometry(now_s);
}

bool RobotLink::receive(std::span<const std::uint8_t> datagram, std::uint64_t peer, double now_s) {
  const auto got = endpoint_.accept(datagram);
  if (!got) {
    refuseAnonymously(peer, now_s);
    return false;
  }
  const Header& h = got->message.header;
  if (h.session == 0) return false;  // an anonymous refusal: nothing for a robot
  const bool trusted = got->authenticated || !endpoint_.keyed();
  if (std::holds_alternative<EmergencyStop>(got->message.payload)) {
    onStop(h.session, trusted, now_s);
    return false;
  }
  if (!trusted) return false;  // a keyed robot takes an unsigned stop and nothing else
  if (const auto* hb = std::get_if<Heartbeat>(&got->message.payload)) {
    return onHeartbeat(peer, h, *hb, now_s);
  }
  const auto it = operators_.find(h.session);
  if (it == operators_.end()) {
    // A command or release from a session without the handshake: nothing is kept for it.
    ++unestablished_;
    sendRefusal(peer, NoticeCode::kNotEstablished, h.robot_id, now_s);
    return false;
  }
  Operator& op = it->second;
  const auto* c = std::get_if<VelocityCommand>(&got->message.payload);
  const auto* r = std::get_if<EmergencyRelease>(&got->message.payload);
  if (c == nullptr && r == nullptr) return false;  // nothing else comes from an operator
  // Its age on the robot's own clock: it echoes the newest stamp of ours its operator had, so
  // a command held back, from whatever address, is as late as it was, and no clock offset is
  // estimated that a patient relay could move.
  const bool late = !echoFresh(c != nullptr ? c->echo_stamp_ns : r->echo_stamp_ns, now_s,
                               config_.guard.watchdog_s + kOdometryPeriodS);
  if (!late) {
    op.peer = peer;  // a roaming operator moves; a backlog does not move it
    op.last_heard_s = now_s;
  }
  if (c != nullptr) onCommand(h.session, op, h, *c, late, now_s);
  else onRelease(h.session, op, *r, late, now_s);
  return !late;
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
  o.latch = latch_;
  o.latched_by = latched_by_;
  if (config_.simulated) {
    o.clearance_mm =
        std::isfinite(r.clearance_m)
            ? static_cast<std::uint16_t>(std::clamp(r.clearance_m * 1000.0, 0.0, 65534.0))
            : kRangeNoReturn;
  }
  toPeers(o, now_s);
  last_odometry_s_ = now_s;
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
    for (const auto& [session, op] : operators_) {
      if (alive(op, now_s)) heartbeat(session, op, now_s);
    }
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
