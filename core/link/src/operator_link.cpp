#include "colav/link/operator_link.hpp"

#include <algorithm>
#include <cmath>

namespace colav::link {
namespace {

constexpr double kLossWindowS = 5.0;
constexpr std::size_t kRttSamples = 20;
constexpr double kNoticeShownS = 3.0;

}  // namespace

OperatorLink::OperatorLink(std::uint32_t robot_id, std::optional<Key> key, std::uint64_t session)
    : endpoint_(robot_id, std::move(key), session) {}

void OperatorLink::countSequence(const Header& h) {
  // Only what the robot sends every operator alike: its heartbeats and notices are each
  // operator's own, and their sequence has gaps that are no loss.
  if (h.type != MessageType::kOdometry && h.type != MessageType::kScanSegment) return;
  std::uint32_t& last = last_seq_[static_cast<std::size_t>(h.type)];
  if (last != 0 && h.sequence > last) lost_ += h.sequence - last - 1;
  last = std::max(last, h.sequence);
  got_ += 1;
}

bool OperatorLink::adopt(const Header& h, const Heartbeat& hb, double now_s) {
  if (hb.role != Role::kRobot || hb.echo_session != endpoint_.session()) return false;
  if (!echoFresh(hb.echo_stamp_ns, now_s, kEchoMaxAgeS)) return false;
  if (std::find(retired_.begin(), retired_.end(), h.session) != retired_.end()) return false;
  if (robot_session_ != 0) {
    ++robot_restarts_;
    retired_.push_back(robot_session_);
    if (retired_.size() > kRetiredSessions) retired_.pop_front();
  }
  robot_session_ = h.session;
  established_ = false;
  robot_stamp_ns_ = 0;
  clock_ = ClockOffset();
  last_seq_.fill(0);
  assembler_ = ScanAssembler();
  scan_.reset();
  odometry_.reset();
  last_echo_ = 0;
  return true;
}

void OperatorLink::receive(std::span<const std::uint8_t> datagram, double now_s) {
  const auto got = endpoint_.accept(datagram);
  if (!got) return;
  const Header& h = got->message.header;
  if (h.session == 0) {
    // An anonymous refusal: the robot could not take something of ours as ours.
    if (const auto* n = std::get_if<Notice>(&got->message.payload)) {
      notice_ = toString(n->code);
      notice_s_ = now_s;
    }
    return;
  }
  const auto* hb = std::get_if<Heartbeat>(&got->message.payload);
  if (h.session != robot_session_) {
    // Only a robot heartbeat that answers our session opens one: a recording of the robot from
    // before we started, or of a session we left, answers nobody here.
    if (hb == nullptr || !adopt(h, *hb, now_s)) return;
  }
  // The newest stamp of the robot's, echoed in all we send: the robot times what we send by it.
  robot_stamp_ns_ = std::max(robot_stamp_ns_, h.stamp_ns);
  if (hb != nullptr) {
    if ((hb->flags & kBeatChallenge) != 0 || hb->echo_session != endpoint_.session()) {
      heartbeat_due_ = true;  // the robot does not know us (yet): answer at once
    } else {
      established_ = true;
    }
  }
  last_heard_s_ = now_s;
  countSequence(h);
  if (now_s - window_start_s_ >= kLossWindowS) {
    last_loss_ = got_ + lost_ > 0 ? lost_ / (got_ + lost_) : 0.0;
    got_ = lost_ = 0;
    window_start_s_ = now_s;
  }
  clock_.add(now_s, toSeconds(h.stamp_ns));
  if (hb != nullptr) {
    if ((hb->flags & kBeatChallenge) == 0) robot_heartbeat_ = *hb;
  } else if (const auto* o = std::get_if<Odometry>(&got->message.payload)) {
    odometry_ = *o;
    if (o->clearance_mm != kRangeNoReturn) {
      min_clearance_m_ = std::min(min_clearance_m_, o->clearance_mm / 1000.0);
    }
    // A new echo only: an echo repeated while the robot refuses commands (an emergency stop) is
    // not a round trip.
    // ... and of our own commands: another operator's echo is timed by its clock, not ours.
    if (o->echo_stamp_ns != 0 && o->echo_sequence != 0 && o->echo_sequence != last_echo_ &&
        o->controller_session == endpoint_.session()) {
      last_echo_ = o->echo_sequence;
      const double rtt = now_s - toSeconds(o->echo_stamp_ns);
      if (rtt >= 0.0 && rtt < 60.0) {
        rtt_s_ = rtt_s_ < 0 ? rtt : 0.875 * rtt_s_ + 0.125 * rtt;  // as TCP smooths it
        rtts_.push_back(rtt);
        if (rtts_.size() > kRttSamples) rtts_.pop_front();
      }
    }
  } else if (const auto* s = std::get_if<ScanSegment>(&got->message.payload)) {
    if (auto whole = assembler_.add(*s)) {
      scan_stamp_s_ = toSeconds(whole->stamp_ns);
      scan_ = std::move(whole);
    }
  } else if (const auto* n = std::get_if<Notice>(&got->message.payload)) {
    ++notices_;
    notice_ = toString(n->code);
    notice_s_ = now_s;
  }
}

std::vector<std::uint8_t> OperatorLink::heartbeat(double now_s) {
  Heartbeat hb;
  hb.role = Role::kOperator;
  hb.capabilities = endpoint_.keyed() ? kCapKeyed : 0;
  hb.echo_session = robot_session_;
  hb.echo_stamp_ns = robot_stamp_ns_;
  heartbeat_due_ = false;
  return endpoint_.make(hb, toNanoseconds(now_s));
}

std::vector<std::uint8_t> OperatorLink::command(const Twist& t, bool deadman, double now_s) {
  if (!connected()) return {};
  VelocityCommand c{t.v, t.vy, t.omega, static_cast<std::uint8_t>(deadman ? kCmdDeadman : 0),
                    robot_session_, robot_stamp_ns_};
  return endpoint_.make(c, toNanoseconds(now_s));
}

std::vector<std::uint8_t> OperatorLink::releaseControl(double now_s) {
  if (!connected()) return {};
  return endpoint_.make(
      VelocityCommand{0, 0, 0, kCmdReleaseControl, robot_session_, robot_stamp_ns_},
      toNanoseconds(now_s));
}

std::vector<std::uint8_t> OperatorLink::emergencyStop(double now_s) {
  return endpoint_.make(EmergencyStop{robot_session_}, toNanoseconds(now_s));
}

std::vector<std::uint8_t> OperatorLink::releaseEmergency(double now_s) {
  if (!connected()) return {};
  // It names the latch it releases: a release held back past a newer stop releases nothing.
  const std::uint32_t latch = odometry_ ? odometry_->latch : 0;
  return endpoint_.make(EmergencyRelease{robot_session_, latch, robot_stamp_ns_},
                        toNanoseconds(now_s));
}

std::optional<AssembledScan> OperatorLink::takeScan() {
  std::optional<AssembledScan> s = std::move(scan_);
  scan_.reset();
  return s;
}

double OperatorLink::robotTime(double now_s) const {
  return clock_.known() ? now_s - clock_.value(now_s) : now_s;
}

LinkStatus OperatorLink::status(double now_s) const {
  LinkStatus s;
  s.connected = connected();
  s.keyed = endpoint_.keyed();
  s.rtt_s = rtt_s_;
  s.rtt_max_s = rtts_.empty() ? -1.0 : *std::max_element(rtts_.begin(), rtts_.end());
  s.loss = last_loss_;
  if (got_ + lost_ > 20) s.loss = lost_ / (got_ + lost_);
  s.quiet_s = last_heard_s_ < 0 ? -1.0 : now_s - last_heard_s_;
  if (odometry_) {
    s.state = odometry_->state;
    s.emergency_latched = (odometry_->flags & kOdoEmergencyLatched) != 0;
    s.collided = (odometry_->flags & kOdoCollided) != 0;
    s.in_control = odometry_->controller_session == endpoint_.session();
    s.latch = odometry_->latch;
    s.latched_by_us = s.emergency_latched && odometry_->latched_by == endpoint_.session();
    s.latched_by_other = s.emergency_latched && odometry_->latched_by != 0 && !s.latched_by_us;
  } else {
    s.state = robot_heartbeat_.state;
  }
  if (scan_stamp_s_ >= 0) s.scan_age_s = std::max(0.0, robotTime(now_s) - scan_stamp_s_);
  if (now_s - notice_s_ < kNoticeShownS) s.notice = notice_;
  s.counters = endpoint_.counters();
  s.refused_by_robot = notices_ + s.counters.refusals_heard;
  return s;
}

}  // namespace colav::link
