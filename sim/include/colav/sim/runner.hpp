#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/core/planner.hpp"
#include "colav/sim/robot_backend.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {

/// How a drive ended (the `outcome` of SCENARIO.md's report); kRunning only in the report of a
/// drive that has not ended yet (the studio's report mid-drive).
enum class RunOutcome { kReached, kCollision, kTimeout, kStuck, kError, kRunning };
[[nodiscard]] std::string_view toString(RunOutcome outcome);

/// Percentiles of the planner's wall-clock time per cycle, in microseconds.
struct CycleTimes {
  double p50 = 0, p95 = 0, p99 = 0, max = 0;
};

/// The report of one drive: the fields of SCENARIO.md's run report, and a few more.
struct RunReport {
  std::string scenario;
  std::string file;
  RunOutcome outcome = RunOutcome::kError;
  Expectation expected = Expectation::kReached;
  bool reached_goal = false;
  bool collided = false;
  /// A collision the robot caused: it moved faster than kAtFaultSpeedMps when it touched, or
  /// what it touched stood still. A robot standing and hit by something moving is not at fault.
  /// Without a ground truth that tells (a remote simulator) every collision counts as at fault.
  bool at_fault_collision = false;
  /// What the ground truth saw at the collision (empty without one, or without a collision).
  std::optional<Contact> contact;
  std::string contact_obstacle;  ///< "file:line" of the obstacle touched, when known
  double time_s = 0.0;
  double path_length_m = 0.0;
  double min_clearance_m = 0.0;  ///< +inf when no obstacle was ever near
  int cycles = 0;
  CycleTimes cycle_us;
  int replans = 0;  ///< cycles with a fresh A* search (the previous path not reused)
  int escapes = 0;  ///< times the planner started escaping
  std::string message;  ///< what ended the drive, or what was wrong
  std::uint64_t seed = 0;
  double wall_time_s = 0.0;
  std::optional<double> reference_path_length_m;
  /// Whether a ground truth judged the drive (a simulator); otherwise the robot's odometry did,
  /// no collision could be seen and the clearance is the one the laser sensed.
  bool ground_truth = true;
  /// The parameters a batch sweep set for this run, as name=value texts.
  std::vector<std::string> swept;

  /// Whether the drive met the scenario's expectation: reached without a collision, or the
  /// expected stuck without one.
  [[nodiscard]] bool metExpectation() const;
  /// The BARN score `success * t_opt / clip(t, k t_opt, 8 t_opt)`, t_opt = reference / 2 m/s
  /// (k = 2 since 2024, k = 4 in 2022); empty without a reference length.
  [[nodiscard]] std::optional<double> barnScore(double k) const;
};

/// One cycle, with all a recording needs.
struct CycleRecord {
  const SensorFrame& frame;
  const core::Target& target;       ///< what the planner aimed at
  const core::StepResult& result;   ///< what it decided
  const core::Command& sent;        ///< the command sent to the robot
  const core::Params& params;       ///< what the planner ran with
  std::uint64_t params_version = 0;  ///< Planner::paramsVersion(): changes when `params` do
  std::optional<core::Command> teleop_wanted;  ///< a person's command, capped by Planner::limit
};

/// Callbacks into a drive, for traces, views and recordings.
struct RunHooks {
  std::function<void(const SimState&)> on_step;  ///< after every simulation step (and t = 0)
  std::function<void(const SensorFrame&, const core::StepResult&)> on_cycle;
  /// After every cycle, all a recording needs.
  std::function<void(const CycleRecord&)> on_command;
};

/// Who drives. In every mode the planner's braking and footprint checks cap the command.
enum class DriveMode {
  kAutonomous,  ///< the planner drives to the goal
  kAssisted,    ///< the person gives a direction and speed; the planner finds the way that way
  kDirect,      ///< the person's command as given (capped by the checks)
};
[[nodiscard]] std::string_view toString(DriveMode mode);

/// A person's input: stick axes in [-1, 1] (forward, left), and the deadman (held or not).
struct TeleopInput {
  double forward = 0.0;  ///< +1: full speed ahead; direct: v = forward * max_v
  double left = 0.0;     ///< direct: turn rate = left * max_omega; assisted: steers the direction
  bool deadman = false;  ///< the robot moves only while it is held
};

/// One drive of a scenario, a planner cycle at a time (the studio steps it; the runner loops it),
/// on any robot backend (in the simulator: SimulatedDrive, simulated_drive.hpp). A collision,
/// the goal reached, no progress for stuck_after_s, or the time limit ends it. A backend with a
/// ground truth that steps (the simulator) is judged after every step on it; any other from its
/// odometry once a frame, its clearance then the one its laser senses.
class DriveSession {
 public:
  /// A drive on `backend` (not null): the scenario gives the goal, the limits and the time
  /// allowed; its world is the backend's own. Checks `params` against the robot; a problem ends
  /// the drive at once with outcome error.
  DriveSession(const Scenario& scenario, std::unique_ptr<RobotBackend> backend,
               const core::Params& params, RunHooks hooks = {});
  DriveSession(const DriveSession&) = delete;
  DriveSession& operator=(const DriveSession&) = delete;

  /// Advances the simulator to the next scan and runs one planner cycle on it; false (and
  /// nothing done) once the drive has ended.
  bool cycle();
  [[nodiscard]] bool ended() const { return ended_; }
  /// The report so far (final once ended()).
  [[nodiscard]] RunReport report() const;

  /// New parameters from the next cycle on (checked against the robot; the error names the
  /// parameter and nothing changes).
  Status setParams(const core::Params& params);
  /// A new goal (the drive's judgement follows it).
  void setGoal(const GoalSpec& goal);
  /// A new goal after the drive ended (as rviz's goal tool does): the drive goes on from where
  /// the robot stands, its time limit counted afresh. Refused (nothing changes) after a
  /// collision or an error, which only a new drive gets past. Before the end: setGoal.
  Status driveOn(const GoalSpec& goal);
  /// The drive was paused (no cycles) and goes on now: the pause is no lack of progress and
  /// does not count against the time limit, however long a real robot's clock ran meanwhile.
  void resume();
  /// The planner's plan for the last frame with `params`, as the next cycle would make it, on a
  /// copy of the planner (the drive itself is untouched): what a change of parameters while
  /// paused does, shown at once. Empty before the first cycle or when `params` are refused.
  [[nodiscard]] std::optional<core::StepResult> previewPlan(const core::Params& params) const;
  /// Whether a person holds the robot still now (the emergency stop latched, or a teleop mode
  /// with the deadman released): that time is no lack of progress.
  [[nodiscard]] bool heldByPerson() const;
  /// Who drives from the next cycle on. Out of autonomous mode the drive never ends as reached
  /// or stuck: a person is driving.
  void setMode(DriveMode mode);
  [[nodiscard]] DriveMode mode() const { return mode_; }
  /// The person's input. A released deadman (or no input) stops the robot at once, not at the
  /// next cycle.
  void setTeleop(const TeleopInput& input);

  /// Latches (true) or releases an emergency stop: while latched the robot is told to stop and
  /// every cycle commands zero, whatever the mode.
  void setEmergencyStop(bool latched);
  [[nodiscard]] bool emergencyStopped() const { return emergency_; }

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const RobotBackend& backend() const { return *backend_; }
  /// The backend's ground truth, or null (a real robot).
  [[nodiscard]] const GroundTruth* groundTruth() const { return backend_->groundTruth(); }
  /// The drive's clock: the true time where known, else the last frame's stamp.
  [[nodiscard]] double now() const;
  /// The robot's pose now: the true one where known, else the last frame's odometry.
  [[nodiscard]] core::Pose2 pose() const;
  /// The last frame's footprint to its nearest laser hit (+inf: no hit; not measured for a
  /// simulator judged step by step, which knows the true clearance).
  [[nodiscard]] double sensedClearance() const { return sensed_clearance_; }
  [[nodiscard]] const core::Planner& planner() const { return planner_; }
  /// The last cycle's frame and result (valid once a cycle ran).
  [[nodiscard]] const SensorFrame& lastFrame() const { return frame_; }
  [[nodiscard]] const core::StepResult* lastResult() const { return last_; }

 private:
  /// The true state now, where the backend knows it.
  [[nodiscard]] std::optional<SimState> trueState() const;
  bool judge(const SimState& s);
  void judgeFrame();
  [[nodiscard]] bool atGoal(const core::Pose2& p) const;
  void end(RunOutcome outcome, double t, std::string why);

  Scenario scenario_;
  core::Params params_;
  RunHooks hooks_;
  std::unique_ptr<RobotBackend> backend_;
  bool judged_each_step_ = false;
  double sensed_min_clearance_;
  double sensed_clearance_ = std::numeric_limits<double>::infinity();
  double t0_ = std::numeric_limits<double>::quiet_NaN();  ///< first frame's stamp (no truth)
  core::Planner planner_;
  core::Target target_;
  bool goal_blocked_ = false;
  RunReport report_;
  bool ended_ = false;
  double best_distance_;
  double reaction_in_force_;
  bool frame_judged_ = false;  ///< the planner's reaction time (raised over a link)
  double last_progress_s_ = 0.0;
  double time_base_s_ = 0.0;  ///< the time limit counts from here (a drive gone on after its end)
  double held_s_ = 0.0;       ///< time a person held the robot still (not against the limit)
  double last_judged_s_ = std::numeric_limits<double>::quiet_NaN();
  bool resuming_ = false;     ///< the next frame follows a pause
  bool frames_over_ = false;  ///< the backend sends no more frames
  core::Target aim_;          ///< what the last cycle's planner aimed at
  double last_stamp_s_ = std::numeric_limits<double>::quiet_NaN();  ///< the last frame's stamp
  bool planner_relocated_ = false;
  core::Pose2 previous_;
  core::Outcome last_outcome_ = core::Outcome::kDriving;
  DriveMode mode_ = DriveMode::kAutonomous;
  TeleopInput teleop_;
  double assist_direction_ = 0.0;  ///< assisted: the person's direction, in the world
  bool emergency_ = false;
  double no_path_since_ = -1.0;
  std::vector<double> cycle_us_;
  double wall_s_ = 0.0;
  SensorFrame frame_;
  const core::StepResult* last_ = nullptr;
};

}  // namespace colav::sim
