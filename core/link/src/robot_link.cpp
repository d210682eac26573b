#include "colav/link/robot_link.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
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
  // Only operators that finished the handshake get the robot's data: a replayer of an earlier
  // process's datagrams, or anyone without the key, gets none.
  for (const auto& [session, op] : operators_) {
    if (op.established && alive(op, now_s)) send_(op.peer, bytes);
  }
}

std::size_t RobotLink::establishedOperators(double now_s) const {
  return static_cast<std::size_t>(std::count_if(operators_.begin(), operators_.end(), [&](const auto& o) {
    return o.second.established && alive(o.second, now_s);
  }));
}

RobotLink::Operator* RobotLink::operatorFor(std::uint64_t session, double now_s) {
  if (const auto it = operators_.find(session); it != operators_.end()) return &it->second;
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

void RobotLink::notice(std::uint64_t session, Operator& op, NoticeCode code, double now_s) {
  if (now_s - op.last_notice_s < 0.5) return;  // told recently
  op.last_notice_s = now_s;
  // The holder is named only to an operator that finished the handshake.
  const std::uint64_t holder = op.established ? guard_.controller() : 0;
  const auto bytes = endpoint_.make(Notice{code, holder}, toNanoseconds(now_s));
  if (!bytes.empty()) send_(op.peer, bytes);
  note("refused operator " + std::to_string(session) + ": " + toString(code));
}

void RobotLink::refuseAnonymously(std::uint64_t peer, double now_s) {
  const Refused& r = endpoint_.lastRefused();
  NoticeCode code;
  if (r.why == Refused::Why::kUnauthenticated && endpoint_.keyed()) {
    code = NoticeCode::kUnsignedRefused;
  } else if (r.why == Refused::Why::kStale && r.type != MessageType::kHeartbeat) {
    code = NoticeCode::kStale;  // someone else may be sending as this session: say so
  } else {
    return;  // not decodable, or for another robot: not ours to answer
  }
  // One budget for every unverified sender together, so a flood earns a fixed trickle.
  refusal_tokens_ = std::min(kRefusalsPerS, refusal_tokens_ + (now_s - refusal_clock_s_) * kRefusalsPerS);
  refusal_clock_s_ = now_s;
  if (refusal_tokens_ < 1.0) {
    ++refusals_held_back_;
    return;
  }
  refusal_tokens_ -= 1.0;
  ++refusals_sent_;
  const auto bytes = Endpoint::refusal(code, r.robot_id);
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

void RobotLink::challenge(std::uint64_t session, Operator& op, std::uint64_t stamp_ns,
                          double now_s) {
  if (now_s - op.last_challenge_s < 0.2) return;  // one answer in flight is enough
  op.last_challenge_s = now_s;
  // Who we are and nothing more: no limits, state or controller before the handshake.
  Heartbeat hb;
  hb.role = Role::kRobot;
  hb.capabilities = config_.key ? kCapKeyed : 0;
  hb.echo_session = session;
  hb.echo_stamp_ns = stamp_ns;
  hb.flags = kBeatChallenge;
  const auto bytes = endpoint_.make(hb, toNanoseconds(now_s));
  if (!bytes.empty()) send_(op.peer, bytes);
}

bool RobotLink::echoesUs(const Heartbeat& hb, double now_s) const {
  const double echo_age = now_s - toSeconds(hb.echo_stamp_ns);
  return hb.role == Role::kOperator && hb.echo_session == endpoint_.session() &&
         echo_age >= -1e-6 && echo_age <= kEchoMaxAgeS;
}

void RobotLink::onHeartbeat(std::uint64_t session, Operator& op, const Header& h,
                            const Heartbeat& hb, double now_s) {
  if (hb.role != Role::kOperator) return;
  op.beat_stamp_ns = std::max(op.beat_stamp_ns, h.stamp_ns);
  // The echo proves the heartbeat was made after this process's heartbeat reached the
  // operator: a recording from before cannot hold our session, a held-back one a fresh stamp.
  const bool echoes_us = hb.echo_session == endpoint_.session();
  if (echoes_us && (op.established || echoesUs(hb, now_s))) {
    if (!op.established) {
      op.established = true;
      note("operator " + std::to_string(session) + " connected" +
           (endpoint_.keyed() ? " (authenticated)" : " (unauthenticated link)"));
      heartbeat(session, op, now_s);  // introduce ourselves at once, not at the next beat
    }
    return;
  }
  if (op.established) {
    op.established = false;  // it no longer knows us (another robot session): no more data
    note("operator " + std::to_string(session) + " lost the handshake");
  }
  challenge(session, op, h.stamp_ns, now_s);
}

void RobotLink::onCommand(std::uint64_t session, Operator& op, const Header& h,
                          const VelocityCommand& c, bool late, double now_s) {
  if (c.robot_session != endpoint_.session()) {
    notice(session, op, NoticeCode::kWrongSession, now_s);
    return;
  }
  if (!op.established) {
    ++unestablished_;
    notice(session, op, NoticeCode::kNotEstablished, now_s);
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
    note("operator " + std::to_string(session) + " left; its emergency stop is anyone's to release");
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

void RobotLink::onStop(std::uint64_t session, const EmergencyStop& s, bool authenticated,
                       double now_s) {
  // Stopping is always safe: late, unsigned or from an operator without the handshake, a stop
  // for this session (or any) latches.
  if (s.robot_session != 0 && s.robot_session != endpoint_.session()) return;
  if (!guard_.emergencyLatched()) {
    ++latch_;
    latched_by_ = authenticated || !endpoint_.keyed() ? session : 0;
    note("emergency stop " + std::to_string(latch_) + " from operator " + std::to_string(session) +
         (authenticated || !endpoint_.keyed() ? "" : " (unsigned)"));
  }
  guard_.emergencyStop();
  sendOdometry(now_s);
}

void RobotLink::onRelease(std::uint64_t session, Operator& op, const EmergencyRelease& r,
                          bool late, double now_s) {
  if (r.robot_session != endpoint_.session() || !guard_.emergencyLatched()) return;
  if (!op.established) {
    ++unestablished_;
    notice(session, op, NoticeCode::kNotEstablished, now_s);
    return;
  }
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
  note("emergency stop " + std::to_string(latch_) + " released by operator " + std::to_string(session));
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
  if (!trusted) {
    // A keyed robot takes an unsigned emergency stop and nothing else: no table entry, no reply.
    if (const auto* s = std::get_if<EmergencyStop>(&got->message.payload)) {
      onStop(h.session, *s, false, now_s);
    }
    return false;
  }
  Operator* op = operatorFor(h.session, now_s);
  if (op == nullptr) {
    if (const auto* s = std::get_if<EmergencyStop>(&got->message.payload)) {
      onStop(h.session, *s, true, now_s);
    }
    return false;  // every place is held by an operator still heard
  }
  // The age by this session's own clock, learned from its verified datagrams only and never
  // reset: from a new address, a held-back backlog is as late as it was.
  const double stamp_s = toSeconds(h.stamp_ns);
  const double age = op->clock.age(now_s, stamp_s);
  const bool future = op->clock.known() && age < -kFutureToleranceS;
  // A heartbeat that echoes a fresh stamp of ours was made within kEchoMaxAgeS, whatever the
  // clock says: when the session's first datagram came late (and so set its offset too high),
  // this one shows it, and the clock learns from it.
  const auto* beat = std::get_if<Heartbeat>(&got->message.payload);
  const bool proven_fresh = beat != nullptr && echoesUs(*beat, now_s);
  const bool late =
      !proven_fresh && (future || (op->clock.known() && age > config_.guard.watchdog_s));
  if (!future || proven_fresh) op->clock.add(now_s, stamp_s);
  if (!late) {
    op->peer = peer;  // a roaming operator moves; a backlog does not move it
    op->last_heard_s = now_s;
  } else if (op->last_heard_s < -1e299) {
    op->peer = peer;  // the first we hear of it: somewhere to answer
  }
  const std::uint64_t session = h.session;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Heartbeat>) {
          if (!late) {
            onHeartbeat(session, *op, h, m, now_s);
          } else if (!op->established) {
            // Late, or ahead of a clock a late first datagram set: a challenge costs nothing
            // and its echo puts the clock right.
            challenge(session, *op, h.stamp_ns, now_s);
          }
        } else if constexpr (std::is_same_v<T, VelocityCommand>) {
          onCommand(session, *op, h, m, late, now_s);
        } else if constexpr (std::is_same_v<T, EmergencyStop>) {
          onStop(session, m, got->authenticated, now_s);
        } else if constexpr (std::is_same_v<T, EmergencyRelease>) {
          onRelease(session, *op, m, late, now_s);
        }
      },
      got->message.payload);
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
    o.clearance_mm = std::isfinite(r.clearance_m)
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
      if (op.established && alive(op, now_s)) heartbeat(session, op, now_s);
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
