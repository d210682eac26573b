#pragma once

// The robot side's safety rules, enforced on the robot whatever the operator side does: a
// watchdog that brakes to a stop when valid commands stop, speed and acceleration clamps, a
// latched emergency stop, and one operator at a time.

#include <cstdint>

#include "colav/link/protocol.hpp"

namespace colav::link {

/// A velocity set-point (robot frame).
struct Twist {
  double v = 0.0, vy = 0.0, omega = 0.0;
  [[nodiscard]] bool isZero() const { return v == 0.0 && vy == 0.0 && omega == 0.0; }
};

struct GuardConfig {
  Limits limits;
  double watchdog_s = 0.3;        ///< no valid command for this long: brake to a stop
  double control_timeout_s = 1.0; ///< an operator quiet this long loses control
  double track_width_m = 0.0;     ///< > 0: wheel speed |v| + |omega| b / 2 <= max_v
};

class RobotGuard {
 public:
  explicit RobotGuard(const GuardConfig& config);

  enum class Verdict { kAccepted, kControlHeld, kEmergencyLatched };

  /// A velocity command from operator `session`. Accepted from the operator in control (or any,
  /// when nobody is); `deadman` false asks for a stop; `release` hands control back.
  Verdict command(std::uint64_t session, const Twist& wanted, bool deadman, bool release,
                  double now_s);
  /// Latches the emergency stop: braking at full deceleration, commands refused until released.
  void emergencyStop();
  /// Releases a latched emergency stop (the robot stays at rest until a new command).
  void releaseEmergency();

  /// The set-point to apply for the next `dt_s`: the wanted one clamped to the limits and ramped
  /// within the accelerations, or a stop at full deceleration when the watchdog has fired, the
  /// deadman is released or the emergency stop is latched.
  Twist update(double now_s, double dt_s);

  [[nodiscard]] RobotState state() const;
  [[nodiscard]] const Twist& applied() const { return applied_; }
  /// Whether the last accepted command had to be clamped to the limits.
  [[nodiscard]] bool clamped() const { return clamped_; }
  [[nodiscard]] bool emergencyLatched() const { return estop_; }
  [[nodiscard]] std::uint64_t controller() const { return controller_; }
  [[nodiscard]] const GuardConfig& config() const { return config_; }

 private:
  [[nodiscard]] Twist clampToLimits(const Twist& t) const;

  GuardConfig config_;
  Twist wanted_;
  Twist applied_;
  bool clamped_ = false;
  bool estop_ = false;
  bool watchdog_fired_ = false;
  bool commanded_ = false;  ///< a command was ever accepted (the watchdog guards from then on)
  std::uint64_t controller_ = 0;
  double last_command_s_ = -1e300;
  double now_s_ = 0.0;
};

}  // namespace colav::link
