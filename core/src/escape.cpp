#include "colav/core/escape.hpp"

#include <algorithm>
#include <cmath>

namespace colav::core {

double roomAlong(const Params& params, std::span<const Vec2> points_robot, double direction,
                 double max_range) {
  const Vec2 u{std::cos(direction), std::sin(direction)};
  const double half_len = params.halfLength(), half_wid = params.halfWidth();
  double room = max_range;
  for (const Vec2& p : points_robot) {
    const double along = p.dot(u);
    const double across = std::abs(u.x() * p.y() - u.y() * p.x());
    if (along <= 0.0 || across > half_wid + params.margin_m) continue;
    room = std::min(room, along - half_len);
  }
  return std::max(room, 0.0);
}

Command escapeCommand(const Params& params, double direction, bool backward) {
  Command cmd;
  if (params.drive == DriveType::kOmni) {
    // Scale both components, so that a sideways limit slows the escape but keeps its direction.
    const double vx = params.escape_v_mps * std::cos(direction);
    const double vy = params.escape_v_mps * std::sin(direction);
    const double scale = std::abs(vy) > params.max_vy_mps ? params.max_vy_mps / std::abs(vy) : 1.0;
    cmd.v = vx * scale;
    cmd.vy = vy * scale;
    return cmd;
  }
  const double turn = backward ? wrapAngle(direction - M_PI) : direction;
  cmd.omega = std::clamp(2.0 * turn, -params.escape_omega_radps, params.escape_omega_radps);
  constexpr double kAligned = 0.35;  // rad: creep only once roughly aligned
  if (std::abs(turn) < kAligned) {
    cmd.v = (backward ? -1.0 : 1.0) * params.escape_v_mps * (1.0 - std::abs(turn) / kAligned);
  }
  return cmd;
}

}  // namespace colav::core
