#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"
#include "colav/link/operator_link.hpp"
#include "colav/sim/robot_backend.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/transport.hpp"

namespace colav::sim {

struct LinkRobotOptions {
  std::uint32_t robot_id = 1;
  std::optional<link::Key> key;
  double connect_timeout_s = 3.0;  ///< waiting for the robot's first heartbeat
  double max_scan_age_s = 0.3;     ///< an older scan is not planned on
  double link_timeout_s = 2.0;     ///< nothing valid from the robot for this long ends the drive
  double command_hold_s = 0.15;    ///< a command is repeated (20 Hz) this long, then zero is sent
  /// A pose the robot reports farther than this from its origin ends the drive as an error.
  double max_pose_m = 1.0e5;
};

/// A robot at the other end of a link (UDP, or an in-process network in tests), as a robot
/// backend: frames are its whole, fresh scans; commands go out at once and are repeated at
/// 20 Hz while they are fresh. The planner's reaction time must include the link's round trip and
/// the robot's watchdog (reactionAllowance). emergencyStop(), releaseEmergency() and status()
/// may be called from any thread.
class LinkRobot final : public RobotBackend {
 public:
  /// Waits for the robot's heartbeat: the error names the address and what was heard.
  [[nodiscard]] static Result<std::unique_ptr<LinkRobot>> connect(
      std::unique_ptr<Transport> transport, const LinkRobotOptions& options);
  /// The robot at `host`:`port` over UDP, with the link's key read from `key_file` (none when
  /// empty): what every operator front end (colav-sim, the studio) does to connect.
  [[nodiscard]] static Result<std::unique_ptr<LinkRobot>> connectUdp(
      const std::string& host, int port, std::uint32_t robot_id,
      const std::string& key_file);
  ~LinkRobot() override;
  LinkRobot(const LinkRobot&) = delete;
  LinkRobot& operator=(const LinkRobot&) = delete;

  [[nodiscard]] std::string_view name() const override { return name_; }
  [[nodiscard]] BackendTraits traits() const override {
    return {.real_time = true, .replay = false};
  }
  bool nextFrame(SensorFrame& frame) override;
  void sendCommand(const core::Command& command) override;
  void stop() override;
  [[nodiscard]] core::Command command() const override;
  [[nodiscard]] double reactionAllowance() const override;
  /// A simulated robot's (simulated()): the collisions and the smallest clearance it reports.
  [[nodiscard]] GroundTruth* groundTruth() override;

  /// Keeps the link alive while no drive asks for frames (a paused or ended drive): reads what
  /// came in without waiting, sends the heartbeat and what else is due, and keeps the robot's
  /// scans current (a fresh one counts as heard; none is planned on). Any thread.
  void service();
  /// Stands and hands control back, and sends no more commands until the next sendCommand or
  /// stop (a drive that is over): another operator may drive, and the link stays alive.
  void releaseControl();

  void emergencyStop() override;
  /// Our person's release: asks the robot to release its stop (refused if another operator
  /// latched it and is still there), and lets our planner drive again, unless the stop is
  /// another operator's. After any stop, by anyone, the planner's commands are sent as stand
  /// until our person releases here with the robot released or ours to release.
  void releaseEmergency() override;
  /// Whether our planner stands because a stop was latched since our person last released.
  [[nodiscard]] bool heldAfterStop() const;
  [[nodiscard]] link::LinkStatus status() const;
  /// The robot's advertised limits and watchdog.
  [[nodiscard]] link::Limits robotLimits() const;
  [[nodiscard]] double robotWatchdog() const;
  [[nodiscard]] bool simulated() const;
  /// Scans dropped as too old to plan on.
  [[nodiscard]] std::uint64_t staleScans() const;
  [[nodiscard]] std::string error() const override;

 private:
  /// What a simulator at the far end tells: collisions and the smallest clearance, from its
  /// status reports.
  class RemoteTruth final : public GroundTruth {
   public:
    explicit RemoteTruth(const LinkRobot& robot) : robot_(robot) {}
    [[nodiscard]] bool sawCollision() const override;
    [[nodiscard]] double minClearance() const override;

   private:
    const LinkRobot& robot_;
  };

  LinkRobot(std::unique_ptr<Transport> transport, const LinkRobotOptions& options);
  /// Receives one datagram (or waits until `until_s`) and sends what is due.
  void pump(double until_s);
  void sendLocked(const std::vector<std::uint8_t>& bytes);
  /// 1 s once the handshake is done, 0.25 s before.
  [[nodiscard]] double heartbeatPeriodLocked() const;
  void serviceLocked(double now_s);
  /// The robot's latest whole scan when it is fresh enough to plan on (counted as heard); an
  /// older one is counted stale and dropped.
  std::optional<link::AssembledScan> takeFreshScanLocked(double now_s);
  /// Holds our planner when the robot's latch counter moved.
  void noteLatchLocked(double now_s);
  [[nodiscard]] bool poseInBounds(double x, double y) const;

  std::unique_ptr<Transport> transport_;
  LinkRobotOptions options_;
  std::string name_;
  mutable std::mutex mutex_;
  link::OperatorLink link_;
  core::Command command_;
  bool deadman_ = false;
  double command_set_s_ = -1e300;
  double last_command_sent_s_ = -1e300;
  double last_heartbeat_s_ = -1e300;
  std::uint64_t stale_scans_ = 0;
  double last_frame_age_s_ = 0.0;
  double last_fresh_frame_s_ = -1.0;
  bool estop_unconfirmed_ = false;  ///< repeated until the robot reports it latched
  bool released_ = false;           ///< control handed back: no commands until a new one
  std::uint32_t seen_latch_ = 0;    ///< the robot's latch counter when we last looked
  bool held_after_stop_ = false;    ///< a stop latched since our person's last release
  std::uint64_t robot_session_ = 0;
  std::string error_;
  RemoteTruth remote_truth_{*this};
};

/// The lower of the scenario's limits and a robot's advertised ones hold: lowers `robot` and
/// `params` to `limits` where the robot's are lower.
void holdLowerLimits(const link::Limits& limits, RobotSpec& robot, core::Params& params);

}  // namespace colav::sim
