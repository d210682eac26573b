#include "colav/sim/robot_model.hpp"

#include <algorithm>
#include <cmath>

#include "colav/core/geometry.hpp"

namespace colav::sim {
namespace {

double towards(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}

}  // namespace

RobotModel::RobotModel(const RobotSpec& spec) : spec_(spec) { reset(spec.start); }

void RobotModel::reset(const core::Pose2& pose) {
  pose_ = pose;
  velocity_ = {};
  command_ = {};
}

core::Command RobotModel::limited(const core::Command& c) const {
  if (!c.finite()) return {};
  core::Command out = c;
  const bool omni = spec_.drive == core::DriveType::kOmni;
  if (!omni) out.vy = 0.0;
  out.omega = std::clamp(out.omega, -spec_.max_omega_radps, spec_.max_omega_radps);
  const double speed = std::hypot(out.v, out.vy);
  if (speed > spec_.max_v_mps) {
    const double k = spec_.max_v_mps / speed;
    out.v *= k;
    out.vy *= k;
  }
  if (!omni && spec_.track_width_m > 0.0) {
    // Both wheels within max_v: |v| + |omega| b / 2 <= max_v, scaled down as one.
    const double wheel = std::abs(out.v) + std::abs(out.omega) * 0.5 * spec_.track_width_m;
    if (wheel > spec_.max_v_mps) {
      const double k = spec_.max_v_mps / wheel;
      out.v *= k;
      out.omega *= k;
    }
  }
  return out;
}

void RobotModel::setCommand(const core::Command& command) { command_ = limited(command); }

void RobotModel::step(double dt_s) {
  const double dv = spec_.max_acc_v_mps2 * dt_s;
  const double dw = spec_.max_acc_omega_radps2 * dt_s;
  const core::Velocity before = velocity_;
  velocity_.v = towards(velocity_.v, command_.v, dv);
  velocity_.vy = towards(velocity_.vy, command_.vy, dv);
  velocity_.omega = towards(velocity_.omega, command_.omega, dw);
  // The mean velocity over the step: exact for the linear ramp in speed, to second order in the
  // turn.
  const core::Velocity mean{0.5 * (before.v + velocity_.v), 0.5 * (before.vy + velocity_.vy),
                            0.5 * (before.omega + velocity_.omega)};
  pose_ = core::integrate(pose_, mean, dt_s);
}

}  // namespace colav::sim
