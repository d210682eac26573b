#pragma once

// Teleoperation from a live-view client: the latest Twist a client of the Foxglove WebSocket
// server (colav/sim/foxglove_server.hpp) published on /cmd_vel (Foxglove's Teleop panel), handed
// from the server's thread to the drive's as a TeleopInput, which the drive caps with
// Planner::limit like every teleop command. Shared by `colav-sim run --foxglove` and the studio's
// live view.

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

#include "colav/core/params.hpp"
#include "colav/sim/runner.hpp"

namespace colav::sim {

class LiveTeleop {
 public:
  /// The topic a Twist drives on.
  static constexpr const char* kTopic = "/cmd_vel";
  /// How long a Twist drives the robot: without a newer one, it stops (a released deadman).
  /// Polled before every cycle, which then waits for its scan (0.1 s at 10 Hz): the stop is
  /// commanded at most 0.25 + 2 x 0.1 s after the last Twist, within 0.5 s. Foxglove's Teleop
  /// panel publishes at 10 Hz by default.
  static constexpr double kHoldS = 0.25;

  /// A message a client published on `topic` (any thread): a Twist (linear.x, angular.z
  /// numbers; an axis left out is 0) on /cmd_vel is taken, anything else ignored. True when taken.
  bool take(const std::string& topic, const std::string& json);

  /// Before a cycle (the drive's thread): what the drive is to do now, if anything. While Twists
  /// come, the latest as direct teleop (v / max_v and omega / max_omega, clamped to -1..1, the
  /// deadman held); once, when they stop (older than kHoldS), a released deadman; else nothing
  /// (no client drives: the person's own input stands).
  [[nodiscard]] std::optional<TeleopInput> poll(const core::Params& params);

 private:
  std::mutex mutex_;
  double v_ = 0.0, omega_ = 0.0;
  std::chrono::steady_clock::time_point when_;
  bool fresh_ = false;  ///< a Twist came whose stop poll has not yet returned
};

}  // namespace colav::sim
