#include "colav/sim/runner.hpp"

#include "message_text.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>

namespace colav::sim {
namespace {

// Getting this much nearer to the goal counts as progress (less is noise and dithering).
constexpr double kProgressM = 0.1;

std::string speedText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  // Nearest rank: the smallest value with at least a fraction q of the values at or below it.
  const auto rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  const size_t k = std::min(v.size() - 1, rank > 0 ? rank - 1 : 0);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string_view toString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kReached:
      return "reached";
    case RunOutcome::kCollision:
      return "collision";
    case RunOutcome::kTimeout:
      return "timeout";
    case RunOutcome::kStuck:
      return "stuck";
    case RunOutcome::kRunning:
      return "running";
    case RunOutcome::kError:
      break;
  }
  return "error";
}

std::string_view toString(DriveMode mode) {
  switch (mode) {
    case DriveMode::kAssisted:
      return "assisted";
    case DriveMode::kDirect:
      return "direct";
    case DriveMode::kAutonomous:
      break;
  }
  return "autonomous";
}

bool RunReport::metExpectation() const {
  if (collided || outcome == RunOutcome::kError) return false;
  return expected == Expectation::kReached ? outcome == RunOutcome::kReached
                                           : outcome == RunOutcome::kStuck;
}

std::optional<double> RunReport::barnScore(double k) const {
  if (!reference_path_length_m) return std::nullopt;
  const bool success = outcome == RunOutcome::kReached && !collided;
  if (!success) return 0.0;
  const double t_opt = *reference_path_length_m / 2.0;
  return t_opt / std::clamp(time_s, k * t_opt, 8.0 * t_opt);
}

DriveSession::DriveSession(const Scenario& scenario, std::unique_ptr<RobotBackend> backend,
                           const core::Params& params, RunHooks hooks)
    : scenario_(scenario),
      params_(params),
      hooks_(std::move(hooks)),
      backend_(std::move(backend)),
      sensed_min_clearance_(std::numeric_limits<double>::infinity()),
      planner_(core::validate(params) ? params : core::Params{}),
      best_distance_(std::numeric_limits<double>::infinity()),
      reaction_in_force_(params.reaction_time_s) {
  report_.scenario = scenario_.name;
  report_.file = scenario_.file.string();
  report_.expected = scenario_.expect;
  report_.seed = scenario_.seed;
  report_.reference_path_length_m = scenario_.reference_path_length_m;
  report_.ground_truth = backend_->groundTruth() != nullptr;
  setGoal(scenario_.goal);
  previous_ = pose();
  cycle_us_.reserve(static_cast<size_t>(scenario_.duration_s * scenario_.laser.rate_hz) + 2);
  Status ok = checkParamsAgainstRobot(params, scenario_.robot);
  if (ok) ok = core::validate(params);
  if (!ok) {
    report_.message = ok.error().message;
    ended_ = true;  // outcome stays error
    return;
  }
  if (const auto t = trueState(); t && judge(*t)) {
    // The ground truth comes from the simulator's steps; the drive itself goes through the
    // interface every robot backend has (see cycle()).
    judged_each_step_ =
        backend_->groundTruth()->observeSteps([this](const SimState& st) { return judge(st); });
  }
}

std::optional<SimState> DriveSession::trueState() const {
  const GroundTruth* truth = backend_->groundTruth();
  return truth != nullptr ? truth->truth() : std::nullopt;
}

double DriveSession::now() const {
  if (const auto t = trueState()) return t->t_s;
  return std::isfinite(t0_) ? frame_.stamp_s - t0_ : 0.0;
}

core::Pose2 DriveSession::pose() const {
  if (const auto t = trueState()) return t->pose;
  return frame_.pose;
}

void DriveSession::setGoal(const GoalSpec& goal) {
  scenario_.goal = goal;
  target_.pose = {goal.position.x(), goal.position.y(), goal.yaw.value_or(0.0)};
  target_.has_heading = goal.yaw.has_value();
  // A goal inside an obstacle can only be approached, never reached (SCENARIO.md).
  const GroundTruth* truth = backend_->groundTruth();
  goal_blocked_ = truth != nullptr && truth->insideObstacle(goal.position);
  best_distance_ = std::numeric_limits<double>::infinity();
  last_progress_s_ = now();
}

Status DriveSession::setParams(const core::Params& params) {
  if (Status st = checkParamsAgainstRobot(params, scenario_.robot); !st) return st;
  if (Status st = planner_.setParams(params); !st) return st;
  params_ = params;
  reaction_in_force_ = params.reaction_time_s;  // the next cycle raises it again if need be
  return {};
}

void DriveSession::setMode(DriveMode mode) {
  mode_ = mode;
  if (mode_ != DriveMode::kAutonomous) setTeleop({});  // nobody at the stick yet: stand
}

void DriveSession::setTeleop(const TeleopInput& input) {
  // Assisted: the direction is fixed in the world when it is given (a key goes down, the stick
  // moves), so a held key drives that way rather than swinging with the robot's heading.
  const bool was_steering = teleop_.deadman && std::hypot(teleop_.forward, teleop_.left) > 0.05;
  const double was = std::atan2(teleop_.left, teleop_.forward);
  teleop_ = input;
  teleop_.forward = std::isfinite(input.forward) ? std::clamp(input.forward, -1.0, 1.0) : 0.0;
  teleop_.left = std::isfinite(input.left) ? std::clamp(input.left, -1.0, 1.0) : 0.0;
  if (teleop_.deadman && std::hypot(teleop_.forward, teleop_.left) > 0.05) {
    const double now_dir = std::atan2(teleop_.left, teleop_.forward);
    if (!was_steering || std::abs(core::wrapAngle(now_dir - was)) > 1e-3) {
      assist_direction_ = pose().theta + now_dir;
    }
  }
  if (mode_ != DriveMode::kAutonomous && !teleop_.deadman && !ended_) {
    backend_->stop();  // at once: the next cycle is up to a laser period away
  }
}

void DriveSession::setEmergencyStop(bool latched) {
  if (latched) backend_->emergencyStop();
  else if (emergency_) backend_->releaseEmergency();
  emergency_ = latched;
}

bool DriveSession::atGoal(const core::Pose2& p) const {
  const GoalSpec& goal = scenario_.goal;
  if ((p.position() - goal.position).norm() > goal.tolerance_m) return false;
  if (goal.yaw &&
      std::abs(core::wrapAngle(p.theta - *goal.yaw)) > params_.goal_angle_tolerance_rad) {
    return false;
  }
  return !goal_blocked_ && !planner_relocated_;
}

void DriveSession::end(RunOutcome outcome, double t, std::string why) {
  report_.outcome = outcome;
  report_.time_s = t;
  report_.message = std::move(why);
  ended_ = true;
}

bool DriveSession::heldByPerson() const {
  return emergency_ || (mode_ != DriveMode::kAutonomous && !teleop_.deadman);
}

Status DriveSession::driveOn(const GoalSpec& goal) {
  if (!ended_) {
    setGoal(goal);
    return {};
  }
  if (report_.outcome == RunOutcome::kCollision || report_.outcome == RunOutcome::kError ||
      frames_over_) {
    std::string why = "the drive ended (" + std::string(toString(report_.outcome));
    if (!report_.message.empty()) why += ": " + report_.message;
    return Error{why + "); only a new drive (reset) goes on from here"};
  }
  if (judged_each_step_) {
    // The simulator stopped stepping when the drive ended: observed afresh, it steps on.
    judged_each_step_ =
        backend_->groundTruth()->observeSteps([this](const SimState& st) { return judge(st); });
  }
  ended_ = false;
  report_.outcome = RunOutcome::kError;  // as before any end; report() says running
  report_.reached_goal = false;
  report_.message.clear();
  time_base_s_ = now();
  held_s_ = 0.0;
  no_path_since_ = -1.0;
  planner_.restartProgressWatch();
  setGoal(goal);
  return {};
}

void DriveSession::resume() { resuming_ = true; }

std::optional<core::StepResult> DriveSession::previewPlan(const core::Params& params) const {
  if (last_ == nullptr || !checkParamsAgainstRobot(params, scenario_.robot)) return std::nullopt;
  core::Planner copy = planner_;
  core::Params raised = params;
  // The reaction time raised over a link as cycle() raises it.
  raised.reaction_time_s =
      std::min(std::max(params.reaction_time_s, backend_->reactionAllowance()), 2.0);
  if (!copy.setParams(raised) && !copy.setParams(params)) return std::nullopt;
  return copy.step(frame_.stamp_s, frame_.scan, frame_.pose, frame_.velocity, aim_);
}

bool DriveSession::judge(const SimState& s) {
  if (hooks_.on_step) hooks_.on_step(s);
  // Time a person holds the robot still counts neither as lack of progress nor against the
  // time limit: a long emergency stop, released, lets the drive go on.
  const bool held = heldByPerson();
  if (held && std::isfinite(last_judged_s_)) held_s_ += std::max(0.0, s.t_s - last_judged_s_);
  last_judged_s_ = s.t_s;
  report_.path_length_m += (s.pose.position() - previous_.position()).norm();
  previous_ = s.pose;
  if (s.collided) {
    report_.collided = true;
    report_.at_fault_collision = true;  // unless the ground truth says otherwise
    std::string why = "the footprint touched an obstacle";
    const GroundTruth* truth = backend_->groundTruth();
    if (const std::optional<Contact> contact = truth != nullptr ? truth->contact() : std::nullopt) {
      const Contact& c = *contact;
      report_.contact = c;
      report_.at_fault_collision = c.at_fault;
      std::string what = "an obstacle";
      if (c.obstacle >= 0) {
        report_.contact_obstacle = truth->obstacleSource(c.obstacle);
        what = std::string(c.obstacle_moving ? "a moving" : "a still") + " obstacle (" +
               (report_.contact_obstacle.empty() ? "obstacle " + std::to_string(c.obstacle)
                                                 : report_.contact_obstacle) +
               ")";
      }
      const std::string speed = speedText(c.robot_speed_mps);
      why = c.at_fault ? "at fault: the robot, at " + speed + " m/s, touched " + what
                       : "not at fault: the robot stood (" + speed + " m/s) and " + what +
                             " ran into it";
    }
    end(RunOutcome::kCollision, s.t_s, why);
    return false;
  }
  if (mode_ == DriveMode::kAutonomous && atGoal(s.pose)) {
    report_.reached_goal = true;
    end(RunOutcome::kReached, s.t_s, "");
    return false;
  }
  const double d = (s.pose.position() - scenario_.goal.position).norm();
  if (d < best_distance_ - kProgressM || !std::isfinite(best_distance_)) {
    best_distance_ = d;
    last_progress_s_ = s.t_s;
  }
  // A person drives, or holds the robot: never stuck.
  if (mode_ != DriveMode::kAutonomous || held) last_progress_s_ = s.t_s;
  if (s.t_s - last_progress_s_ >= scenario_.stuck_after_s) {
    end(RunOutcome::kStuck, s.t_s,
        "no progress towards the goal for " + secondsText(scenario_.stuck_after_s) + " s");
    return false;
  }
  if (s.t_s - time_base_s_ - held_s_ >= scenario_.duration_s - 1e-9) {
    end(RunOutcome::kTimeout, s.t_s, "time limit reached");
    return false;
  }
  return true;
}

void DriveSession::judgeFrame() {
  // A simulator stepped through has judged the drive already and knows the true clearance.
  if (judged_each_step_) return;
  const core::Footprint fp = scenario_.robot.footprint();
  double sensed = std::numeric_limits<double>::infinity();
  for (const core::Vec2& hit : frame_.scan.hitPoints(frame_.pose)) {
    sensed = std::min(sensed, fp.distanceTo(frame_.pose, hit));
  }
  sensed_clearance_ = sensed;
  sensed_min_clearance_ = std::min(sensed_min_clearance_, sensed);
  // No ground truth to step through: judge the drive from the frame (odometry and time), and a
  // backend that simulates but cannot be stepped through by its state now.
  SimState s;
  if (const auto t = trueState()) {
    s = *t;
  } else {
    if (!std::isfinite(t0_)) t0_ = frame_.stamp_s;  // a robot's clock need not start at 0
    if (resuming_ && std::isfinite(last_stamp_s_)) {
      // A real robot's clock ran on while the drive was paused: the pause is not drive time.
      const double gap = frame_.stamp_s - last_stamp_s_ - 1.0 / scenario_.laser.rate_hz;
      if (gap > 0.0) t0_ += gap;
    }
    s.t_s = frame_.stamp_s - t0_;
    s.pose = frame_.pose;
    s.velocity = frame_.velocity;
    s.command = backend_->command();
    s.clearance_m = sensed;
    const GroundTruth* truth = backend_->groundTruth();
    s.collided = truth != nullptr && truth->sawCollision();  // a remote simulator tells
  }
  if (!frame_judged_) previous_ = s.pose;  // the first pose known
  frame_judged_ = true;
  judge(s);
}

bool DriveSession::cycle() {
  if (ended_) return false;
  const auto wall_start = std::chrono::steady_clock::now();
  if (!backend_->nextFrame(frame_)) {
    if (!ended_) {
      std::string why = backend_->error();
      if (why.empty()) why = std::string(backend_->name()) + " sent no more frames";
      frames_over_ = true;
      // The simulator here (it knows the true state) and a log end as the drive ends.
      const bool simulation = trueState().has_value();
      const bool normal_end = simulation || backend_->traits().replay;
      end(normal_end ? RunOutcome::kTimeout : RunOutcome::kError, now(),
          simulation ? "the simulation ended" : why);
    }
    backend_->stop();
    return false;
  }
  judgeFrame();
  last_stamp_s_ = frame_.stamp_s;
  if (resuming_ || heldByPerson()) {
    // A pause or a person's stop is no lack of progress for the planner's dead-end watch
    // either (its clock is the robot's stamps), nor for the no-path clock below.
    planner_.restartProgressWatch();
    no_path_since_ = -1.0;
    resuming_ = false;
  }
  if (ended_) {
    backend_->stop();
    return false;
  }
  // Over a link a command acts later, and a lost link keeps it for the robot's watchdog time.
  const double allowance = backend_->reactionAllowance();
  // Beyond the parameter's bound no braking distance is honest: the robot stands.
  const bool too_slow_to_react = allowance > 2.0;
  const double wanted_reaction = std::min(std::max(params_.reaction_time_s, allowance), 2.0);
  if (std::abs(reaction_in_force_ - wanted_reaction) > 0.01) {
    core::Params raised = params_;
    raised.reaction_time_s = wanted_reaction;  // within the parameter's own bound
    if (planner_.setParams(raised)) reaction_in_force_ = wanted_reaction;
  }
  const auto t0 = std::chrono::steady_clock::now();
  core::Target aim = target_;
  const core::Params& p = planner_.params();
  const double stick = std::min(1.0, std::hypot(teleop_.forward, teleop_.left));
  if (mode_ == DriveMode::kAssisted && teleop_.deadman && stick > 0.05) {
    // The planner plans to a point a few metres out in the person's direction.
    constexpr double kAheadM = 3.0;
    const double dir = assist_direction_;
    aim.pose = {frame_.pose.x + kAheadM * std::cos(dir), frame_.pose.y + kAheadM * std::sin(dir),
                0.0};
    aim.has_heading = false;
  }
  aim_ = aim;
  const core::StepResult& res =
      planner_.step(frame_.stamp_s, frame_.scan, frame_.pose, frame_.velocity, aim);
  core::Command command = res.command;
  std::optional<core::Command> teleop_wanted;
  if (mode_ != DriveMode::kAutonomous) {
    core::Command wanted;  // no deadman, no motion
    if (teleop_.deadman && mode_ == DriveMode::kDirect) {
      wanted = {teleop_.forward * p.max_v_mps, 0.0, teleop_.left * p.max_omega_radps};
    } else if (teleop_.deadman && stick > 0.05) {
      wanted = {std::min(res.command.v, stick * p.max_v_mps), 0.0, res.command.omega};
    }
    command = planner_.limit(frame_.pose, frame_.velocity, wanted);
    teleop_wanted = wanted;
  }
  if (emergency_ || too_slow_to_react) command = {};  // the planner runs on, the robot stands
  cycle_us_.push_back(
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  last_ = &res;
  backend_->sendCommand(command);
  ++report_.cycles;
  const auto& d = res.diagnostics;
  if (!d.path_reused && !d.raw_path.empty()) ++report_.replans;
  if (res.outcome == core::Outcome::kEscaping && last_outcome_ != core::Outcome::kEscaping) {
    ++report_.escapes;
  }
  planner_relocated_ = d.target_in_grid && d.target_relocated;
  // No path for as long as no progress would take is stuck too.
  if (res.outcome == core::Outcome::kNoPath && mode_ == DriveMode::kAutonomous) {
    if (no_path_since_ < 0) no_path_since_ = frame_.stamp_s;
    if (frame_.stamp_s - no_path_since_ >= scenario_.stuck_after_s) {
      end(RunOutcome::kStuck, now(),
          "no path for " + secondsText(scenario_.stuck_after_s) + " s: " + res.message);
    }
  } else {
    no_path_since_ = -1.0;
  }
  last_outcome_ = res.outcome;
  if (hooks_.on_cycle) hooks_.on_cycle(frame_, res);
  if (hooks_.on_command) {
    hooks_.on_command({frame_, aim, res, command, planner_.params(), planner_.paramsVersion(),
                       teleop_wanted});
  }
  if (ended_) backend_->stop();
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return true;
}

RunReport DriveSession::report() const {
  RunReport r = report_;
  const GroundTruth* truth = backend_->groundTruth();
  r.min_clearance_m = truth != nullptr ? truth->minClearance() : sensed_min_clearance_;
  std::vector<double> us = cycle_us_;
  r.cycle_us.max = us.empty() ? 0.0 : *std::max_element(us.begin(), us.end());
  r.cycle_us.p50 = percentile(us, 0.50);
  r.cycle_us.p95 = percentile(us, 0.95);
  r.cycle_us.p99 = percentile(us, 0.99);
  r.wall_time_s = wall_s_;
  if (!ended_) {
    r.outcome = RunOutcome::kRunning;
    r.time_s = now();
  }
  return r;
}

}  // namespace colav::sim
