#include "colav/sim/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace colav::sim {
namespace {

// Getting this much nearer to the goal counts as progress (less is noise and dithering).
constexpr double kProgressM = 0.1;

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
    case RunOutcome::kError:
      break;
  }
  return "error";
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

RunReport runScenario(const Scenario& scenario, const core::Params& params, const RunHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunReport r;
  r.scenario = scenario.name;
  r.file = scenario.file.string();
  r.expected = scenario.expect;
  r.seed = scenario.seed;
  r.reference_path_length_m = scenario.reference_path_length_m;
  const auto finish = [&](RunReport& rep) -> RunReport& {
    rep.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return rep;
  };
  if (Status st = checkParamsAgainstRobot(params, scenario.robot); !st) {
    r.message = st.error().message;
    return finish(r);
  }
  if (Status st = core::validate(params); !st) {
    r.message = st.error().message;
    return finish(r);
  }

  SimulatedRobot robot(scenario);
  core::Planner planner(params);
  const GoalSpec& goal = scenario.goal;
  core::Target target;
  target.pose = {goal.position.x(), goal.position.y(), goal.yaw.value_or(0.0)};
  target.has_heading = goal.yaw.has_value();
  // A goal inside an obstacle can only be approached, never reached (SCENARIO.md).
  const bool goal_blocked = robot.world().contains(goal.position);

  double best_distance = std::numeric_limits<double>::infinity();
  double last_progress_s = 0.0;
  bool planner_relocated = false;
  bool ended = false;
  core::Pose2 previous = robot.state().pose;

  const auto atGoal = [&](const core::Pose2& p) {
    if ((p.position() - goal.position).norm() > goal.tolerance_m) return false;
    if (goal.yaw && std::abs(core::wrapAngle(p.theta - *goal.yaw)) > params.goal_angle_tolerance_rad)
      return false;
    return !goal_blocked && !planner_relocated;
  };
  const auto end = [&](RunOutcome outcome, double t, std::string why) {
    r.outcome = outcome;
    r.time_s = t;
    r.message = std::move(why);
    ended = true;
  };
  // Judges the state after a step (and at the start): false ends the drive.
  const auto judge = [&](const SimState& s) {
    if (hooks.on_step) hooks.on_step(s);
    r.path_length_m += (s.pose.position() - previous.position()).norm();
    previous = s.pose;
    if (s.collided) {
      r.collided = true;
      end(RunOutcome::kCollision, s.t_s, "the footprint touched an obstacle");
      return false;
    }
    if (atGoal(s.pose)) {
      r.reached_goal = true;
      end(RunOutcome::kReached, s.t_s, "");
      return false;
    }
    const double d = (s.pose.position() - goal.position).norm();
    if (d < best_distance - kProgressM || !std::isfinite(best_distance)) {
      best_distance = d;
      last_progress_s = s.t_s;
    }
    if (s.t_s - last_progress_s >= scenario.stuck_after_s) {
      end(RunOutcome::kStuck, s.t_s, "no progress towards the goal for " +
                                         std::to_string(scenario.stuck_after_s) + " s");
      return false;
    }
    if (s.t_s >= scenario.duration_s - 1e-9) {
      end(RunOutcome::kTimeout, s.t_s, "time limit reached");
      return false;
    }
    return true;
  };

  std::vector<double> cycle_us;
  cycle_us.reserve(static_cast<size_t>(scenario.duration_s * scenario.laser.rate_hz) + 2);
  if (judge(robot.state())) {
    // The ground truth comes from the simulator; the drive itself goes through the interface
    // every robot backend has.
    robot.setStepObserver(judge);
    RobotBackend& backend = robot;
    SensorFrame frame;
    core::Outcome last = core::Outcome::kDriving;
    double no_path_since = -1.0;
    while (!ended && backend.nextFrame(frame)) {
      const auto t0 = std::chrono::steady_clock::now();
      const core::StepResult& res =
          planner.step(frame.stamp_s, frame.scan, frame.pose, frame.velocity, target);
      cycle_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      backend.sendCommand(res.command);
      ++r.cycles;
      const auto& d = res.diagnostics;
      if (!d.path_reused && !d.raw_path.empty()) ++r.replans;
      if (res.outcome == core::Outcome::kEscaping && last != core::Outcome::kEscaping) ++r.escapes;
      planner_relocated = d.target_in_grid && d.target_relocated;
      // No path for as long as no progress would take is stuck too.
      if (res.outcome == core::Outcome::kNoPath) {
        if (no_path_since < 0) no_path_since = frame.stamp_s;
        if (frame.stamp_s - no_path_since >= scenario.stuck_after_s) {
          end(RunOutcome::kStuck, frame.stamp_s,
              "no path for " + std::to_string(scenario.stuck_after_s) + " s: " + res.message);
        }
      } else {
        no_path_since = -1.0;
      }
      last = res.outcome;
      if (hooks.on_cycle) hooks.on_cycle(frame, res);
    }
    backend.stop();
  }
  if (!ended) end(RunOutcome::kTimeout, robot.state().t_s, "the simulation ended");
  r.min_clearance_m = robot.minClearance();
  r.cycle_us.max = cycle_us.empty() ? 0.0 : *std::max_element(cycle_us.begin(), cycle_us.end());
  r.cycle_us.p50 = percentile(cycle_us, 0.50);
  r.cycle_us.p95 = percentile(cycle_us, 0.95);
  r.cycle_us.p99 = percentile(cycle_us, 0.99);
  return finish(r);
}

}  // namespace colav::sim
