#pragma once

#include <QObject>
#include <QTimer>

#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "colav/sim/live_teleop.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "meta_types.hpp"
#include "snapshot.hpp"

namespace colav::sim {
class FoxgloveServer;
class ReplayRobot;
}  // namespace colav::sim

namespace colav::gui {

/// Where the robot has been, in a bounded number of points: one every step() metres, and when
/// it holds kMaxPoints, every other one dropped and the step doubled. An hour's drive keeps its
/// whole shape at a coarser spacing, and the copy each snapshot takes stays as small as after a
/// minute.
class Trail {
 public:
  static constexpr std::size_t kMaxPoints = 2048;
  static constexpr double kStepM = 0.05;

  void clear();
  /// The robot is at `p`: kept when it is step() or more from the last point kept.
  void add(const core::Vec2& p);
  [[nodiscard]] const std::vector<core::Vec2>& points() const { return points_; }
  [[nodiscard]] double step() const { return step_m_; }

 private:
  std::vector<core::Vec2> points_;
  double step_m_ = kStepM;
};

/// Runs a scenario's drive, cycle by cycle, on the thread it lives on, and hands a Snapshot to
/// the views after every cycle. The robot is the scenario's simulator unless a backend factory
/// says otherwise (a UDP robot, a log replay). Talk to it only through its slots (queued
/// from other threads).
class SimController : public QObject {
  Q_OBJECT

 public:
  explicit SimController(QObject* parent = nullptr);
  ~SimController() override;

  /// Makes the robot backend for a drive of a scenario.
  using BackendFactory = std::function<std::unique_ptr<sim::RobotBackend>(const sim::Scenario&)>;

  /// The robot for the drives from the next reset on; an empty factory is the simulator.
  void setBackendFactory(BackendFactory factory);

  /// Records every drive from the next reset on into `folder` (empty: none), keeping the folder's
  /// recordings within `cap_bytes` (the oldest go first).
  void setRecording(const std::filesystem::path& folder, std::uintmax_t cap_bytes);
  /// Ends this drive's recording now if it goes into `file` (the drive goes on unrecorded), so
  /// that the file can be read whole: a recording's last second is on disk only once closed.
  void closeRecordingInto(const std::filesystem::path& file);
  static constexpr std::uintmax_t kDefaultRecordingCap = 1000000000;  ///< 1 GB (--record-cap 1)

  /// How far back the snapshot's history reaches.
  static constexpr double kHistoryS = 20.0;
  /// Simulated seconds per wall-clock second; 0 runs as fast as the machine allows.
  static constexpr double kAsFastAsPossible = 0.0;

 public slots:
  /// A new drive of `scenario` with `params` (paused at t = 0).
  void load(const colav::sim::Scenario& scenario, const colav::core::Params& params);
  void play();
  void pause();
  /// One cycle, then paused.
  void step();
  /// The drive from the start again, keeping the current parameters and goal.
  void reset();
  void setSpeed(double factor);
  /// New parameters from the next cycle on; while paused, the current frame is planned again
  /// with them at once (on a copy of the planner) so the views show what they change.
  void setParams(const colav::core::Params& params);
  /// A new goal; after the drive ended, the drive goes on from where the robot stands (and
  /// plays), except after a collision or an error.
  void setGoal(const colav::sim::GoalSpec& goal);
  /// Runs `seconds` of simulated time at once (for scripts and tests), then pauses.
  void runFor(double seconds);
  /// Who drives; the planner's checks cap every mode's command.
  void setMode(colav::sim::DriveMode mode);
  /// The person's stick and deadman; a released deadman stops the robot at once.
  void setTeleop(const colav::sim::TeleopInput& input);
  /// Connects to the robot at `address` (waits up to 3 s for its heartbeat) and drives it from
  /// then on, under the lower of the scenario's and its limits; robotConnected tells how it went.
  void connectRobot(const colav::gui::RobotAddress& address);
  /// Replays a recorded drive: the recorded scans and poses, the planner run on them now with
  /// the current parameters (what if), the recorded paths and commands beside; paused at its
  /// first cycle. `params` are the recording's first set (what reproduces it).
  void openRecording(const colav::gui::RecordingPtr& recording, const std::string& name,
                     const colav::core::Params& params);
  /// In a replay: to cycle `index` (from 0), re-planning every cycle up to it.
  void seek(int index);
  /// Back to the scenario's simulator (the robot is told to stand and is released).
  void disconnectRobot();
  /// Latches or releases the emergency stop of the drive's robot.
  void setEmergencyStop(bool latched);
  /// Serves the drive live on 127.0.0.1:`port` (0: any free one) over the Foxglove WebSocket
  /// protocol, the channels a recording has, as `colav-sim run --foxglove` does; a Twist a client
  /// publishes on /cmd_vel drives the simulated robot directly (through Planner::limit, stopped
  /// 0.25 s after the last; never a UDP robot). liveChanged tells how it went. The protocol has
  /// no authentication.
  void startLive(int port);
  /// Stops serving (the clients are disconnected).
  void stopLive();

 signals:
  // Each is emitted after handover::release(this), and the window acquires on delivery, so that
  // ThreadSanitizer sees Qt's ordering of the handover (thread_handover.hpp); snapshotReady is
  // taken on this thread, through the window's mailbox (MainWindow::offerSnapshot).
  void snapshotReady(colav::gui::SnapshotPtr snapshot);
  void playingChanged(bool playing);
  /// A parameter change or goal the drive refused, with why.
  void problem(QString message);
  /// The outcome of connectRobot: the robot (null on failure) and what happened.
  void robotConnected(colav::gui::HandedLinkRobot robot, QString message);
  /// The live view serves on `port` now, or (`serving` false) does not, with why.
  void liveChanged(bool serving, int port, QString message);
  /// A live-view client took the drive (a Twist): direct mode from now on.
  void modeTaken(colav::sim::DriveMode mode);

 private:
  void tick();
  /// Stops the drive's clock (pause() without publishing: the caller publishes what follows).
  void halt();
  /// In a replay, the drive's robot as the replay it is (null otherwise).
  [[nodiscard]] const sim::ReplayRobot* replayRobot() const;
  /// While no cycle runs (paused, ended), the link to a UDP robot is kept alive.
  void serviceLink();
  /// A robot that reports its emergency stop latched latches the drive's too.
  void adoptRobotLatch();
  std::chrono::steady_clock::time_point released_at_{};
  void cycleOnce();
  void publish();
  /// A new drive from t = 0 (reset() without telling the views: the caller publishes).
  void restart();
  /// Ends the drive, then the link: the robot is told to stand and released.
  void dropLink();
  [[nodiscard]] sim::SimState state() const;

  sim::Scenario scenario_;
  core::Params params_;
  std::optional<sim::GoalSpec> goal_override_;
  BackendFactory backend_factory_;
  /// The drive's robot when it is a replay (made by backend_factory_, owned by the drive).
  const sim::ReplayRobot* replay_robot_ = nullptr;
  LinkRobotPtr link_;
  RecordingPtr replay_;
  std::vector<int> replay_marks_;
  void updateMarks();
  void finishRecording();
  /// The live view's recorder (no file: every message to the server) for this drive.
  void startLiveDrive();
  void finishLiveDrive();
  /// Before a cycle: a live-view client's Twist, if any, drives.
  void applyLiveTeleop();
  std::filesystem::path record_folder_;
  std::uintmax_t record_cap_ = kDefaultRecordingCap;
  std::unique_ptr<sim::Recorder> recorder_;
  std::filesystem::path recording_file_;
  bool emergency_ = false;
  // The live view: its Twists, its server (destroyed first: its thread hands Twists to the
  // teleop), the drive's messages for it, and those made before it listened.
  sim::LiveTeleop live_teleop_;
  std::unique_ptr<sim::FoxgloveServer> live_;
  std::unique_ptr<sim::Recorder> live_recorder_;
  struct EarlyMessage {
    std::uint16_t channel;
    std::uint64_t t;
    std::string data;
  };
  std::vector<EarlyMessage> live_early_;
  bool live_starting_ = false;
  bool live_driving_ = false;  ///< the last Twist polled drives (not yet released)
  std::unique_ptr<sim::DriveSession> session_;
  Trail trail_;
  std::deque<Sample> history_;
  /// The drive's report as last asked for: while the drive plays it is asked for at most every
  /// kReportEvery, since making it goes over every cycle's time so far.
  sim::RunReport report_;
  std::chrono::steady_clock::time_point report_at_{};
  QTimer timer_;
  QTimer link_timer_;
  /// The current frame planned again with parameters changed while paused (until the next cycle).
  std::optional<core::StepResult> preview_;
  double speed_ = 1.0;
  sim::DriveMode mode_ = sim::DriveMode::kAutonomous;
  bool playing_ = false;
};

}  // namespace colav::gui
