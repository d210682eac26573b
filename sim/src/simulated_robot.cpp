#include "colav/sim/simulated_robot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace colav::sim {
namespace {

// Obstacles nearer than this are measured at every step; beyond it only the smallest
// clearance so far is kept exact.
constexpr double kClearanceReachM = 2.0;
// A step moves the robot a few centimetres: the last step's clearance plus this much is where
// the nearest obstacle is looked for first (a query a fraction of the size; see measure()).
constexpr double kClearanceGuessMarginM = 0.1;

}  // namespace

SimulatedRobot::SimulatedRobot(const Scenario& scenario, double step_s)
    : world_(scenario.obstacles),
      model_(scenario.robot),
      laser_(scenario.laser, scenario.seed),
      footprint_(scenario.robot.footprint()),
      step_s_(step_s),
      scan_period_s_(1.0 / scenario.laser.rate_hz),
      min_clearance_(std::numeric_limits<double>::infinity()) {
  state_.pose = model_.pose();
  measure();
}

void SimulatedRobot::measure() {
  // Exact up to the larger of the reach and the smallest clearance so far, so the minimum over
  // the drive is exact while each step's query stays small.
  const double within = std::isfinite(min_clearance_) ? std::max(kClearanceReachM, min_clearance_)
                                                      : 1e6;
  // The nearest obstacle within a smaller distance is the nearest within any larger one, to
  // the bit: look near the last step's nearest first, and further only when nothing is there.
  double d = std::numeric_limits<double>::infinity();
  const double guess = std::max(state_.clearance_m, 0.0) + kClearanceGuessMarginM;
  if (std::isfinite(state_.clearance_m) && guess < within) {
    d = world_.clearance(footprint_, state_.pose, guess);
  }
  if (!std::isfinite(d)) d = world_.clearance(footprint_, state_.pose, within);
  state_.clearance_m = d;
  state_.collided = d <= 0.0;
  min_clearance_ = std::min(min_clearance_, d);
  collided_ = collided_ || state_.collided;
  if (state_.collided && !contact_) noteContact();
}

void SimulatedRobot::noteContact() {
  Contact c;
  c.t_s = state_.t_s;
  const core::Velocity& v = state_.velocity;
  c.robot_speed_mps = std::hypot(v.v, v.vy) + std::abs(v.omega) * footprint_.circumradius();
  c.obstacle_moving = true;
  for (const int o : world_.touching(footprint_, state_.pose)) {
    // An obstacle that appeared within the last step came to the robot, as one moving does.
    const bool moving = world_.movingNow(o, step_s_);
    if (c.obstacle < 0 || (!moving && c.obstacle_moving)) c.obstacle = o;
    c.obstacle_moving = c.obstacle_moving && moving;
  }
  if (c.obstacle < 0) c.obstacle_moving = false;  // not expected: a contact touches something
  c.at_fault = c.robot_speed_mps > kAtFaultSpeedMps || !c.obstacle_moving;
  contact_ = c;
}

std::string SimulatedRobot::obstacleSource(int index) const {
  const auto& obstacles = world_.obstacles();
  if (index < 0 || static_cast<size_t>(index) >= obstacles.size()) return {};
  return obstacles[static_cast<size_t>(index)].where;
}

bool SimulatedRobot::scanDue() const {
  return static_cast<double>(step_) * step_s_ >=
         static_cast<double>(scans_) * scan_period_s_ - 1e-9;
}

bool SimulatedRobot::stepOnce() {
  if (ended_) return false;
  // On integer counts, so no time drifts.
  model_.step(step_s_);
  ++step_;
  world_.setTime(static_cast<double>(step_) * step_s_);
  state_.t_s = static_cast<double>(step_) * step_s_;
  state_.pose = model_.pose();
  state_.velocity = model_.velocity();
  state_.command = model_.command();
  measure();
  if (observer_ && !observer_(state_)) {
    ended_ = true;
    return false;
  }
  return true;
}

void SimulatedRobot::takeScan(SensorFrame& frame) {
  ++scans_;
  frame.stamp_s = state_.t_s;
  frame.pose = state_.pose;
  frame.velocity = state_.velocity;
  laser_.scan(world_, state_.pose, frame.scan);
}

bool SimulatedRobot::nextFrame(SensorFrame& frame) {
  if (ended_) return false;
  while (!scanDue()) {
    if (!stepOnce()) return false;
  }
  takeScan(frame);
  return true;
}

}  // namespace colav::sim
