#include "colav/link/robot_guard.hpp"

#include <algorithm>
#include <cmath>

namespace colav::link {
namespace {

double toward(double from, double to, double step) {
  return from + std::clamp(to - from, -step, step);
}

/// Scales v and omega down together (the turn kept in ratio) so that the faster wheel of a
/// differential drive of `track_width` stays within `max_v`; no track width, no limit.
void holdWheelLimit(Twist& t, double track_width, double max_v) {
  if (track_width <= 0.0) return;
  const double wheel = std::abs(t.v) + std::abs(t.omega) * 0.5 * track_width;
  if (wheel > max_v && wheel > 0.0) {
    const double k = max_v / wheel;
    t.v *= k;
    t.omega *= k;
  }
}

}  // namespace

RobotGuard::RobotGuard(const GuardConfig& config) : config_(config) {}

Twist RobotGuard::clampToLimits(const Twist& t) const {
  const Limits& l = config_.limits;
  Twist c{std::isfinite(t.v) ? std::clamp(t.v, -l.max_v_mps, l.max_v_mps) : 0.0,
          std::isfinite(t.vy) ? std::clamp(t.vy, -l.max_vy_mps, l.max_vy_mps) : 0.0,
          std::isfinite(t.omega) ? std::clamp(t.omega, -l.max_omega_radps, l.max_omega_radps)
                                 : 0.0};
  holdWheelLimit(c, config_.track_width_m, l.max_v_mps);
  return c;
}

RobotGuard::Verdict RobotGuard::command(std::uint64_t session, const Twist& wanted, bool deadman,
                                        bool release, double now_s) {
  now_s_ = std::max(now_s_, now_s);
  const bool holder_quiet = now_s - last_command_s_ > config_.control_timeout_s;
  if (controller_ != 0 && controller_ != session && !holder_quiet) return Verdict::kControlHeld;
  if (estop_) {
    // The holder is still there, only held: it keeps control through the stop.
    if (session == controller_) last_command_s_ = now_s;
    return Verdict::kEmergencyLatched;
  }
  last_command_s_ = now_s;
  commanded_ = true;
  watchdog_fired_ = false;
  if (release) {
    controller_ = 0;
    wanted_ = {};
    clamped_ = false;
    return Verdict::kAccepted;
  }
  controller_ = session;
  const Twist asked = deadman ? wanted : Twist{};
  wanted_ = clampToLimits(asked);
  clamped_ = wanted_.v != asked.v || wanted_.vy != asked.vy || wanted_.omega != asked.omega;
  return Verdict::kAccepted;
}

void RobotGuard::emergencyStop() {
  estop_ = true;
  wanted_ = {};
}

void RobotGuard::releaseEmergency() {
  estop_ = false;
  wanted_ = {};  // at rest until someone asks again
}

Twist RobotGuard::update(double now_s, double dt_s) {
  now_s_ = std::max(now_s_, now_s);
  if (!watchdog_fired_ && commanded_ && now_s_ - last_command_s_ > config_.watchdog_s) {
    watchdog_fired_ = true;
    wanted_ = {};
  }
  if (controller_ != 0 && now_s_ - last_command_s_ > config_.control_timeout_s) controller_ = 0;
  const Limits& l = config_.limits;
  const double dt = std::max(0.0, dt_s);
  applied_.v = toward(applied_.v, wanted_.v, l.max_acc_mps2 * dt);
  applied_.vy = toward(applied_.vy, wanted_.vy, l.max_acc_mps2 * dt);
  applied_.omega = toward(applied_.omega, wanted_.omega, l.max_acc_rot_radps2 * dt);
  // The ramps move v and omega at their own rates: the wheels' limit holds on the way too.
  holdWheelLimit(applied_, config_.track_width_m, l.max_v_mps);
  return applied_;
}

RobotState RobotGuard::state() const {
  if (estop_) return RobotState::kEmergencyStop;
  if (watchdog_fired_) return RobotState::kWatchdogStop;
  if (controller_ != 0) return RobotState::kDriven;
  return RobotState::kIdle;
}

}  // namespace colav::link
