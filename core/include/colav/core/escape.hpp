#pragma once

#include <span>

#include "colav/core/params.hpp"
#include "colav/core/types.hpp"

namespace colav::core {

/// Where escape wants to go and how.
struct EscapeDecision {
  double direction = 0.0;  ///< chosen direction of motion, robot frame
  double room = 0.0;       ///< how far the footprint can translate that way, m
  bool backward = false;   ///< a differential robot backs out
  Command command;         ///< before the footprint check
};

/// Picks the direction with the most room for the footprint among the hits (`points_robot`,
/// robot frame) and creeps towards it at the escape speeds: turning first, then forward or
/// backward. Directions the laser does not see (`seen(angle)` false) have no room, so the
/// robot never backs into a blind sector.
template <class Seen>
[[nodiscard]] EscapeDecision chooseEscape(const Params& params, std::span<const Vec2> points_robot,
                                          double max_range, Seen&& seen);

/// The room for a footprint aligned with `direction` (robot frame) to translate that way.
[[nodiscard]] double roomAlong(const Params& params, std::span<const Vec2> points_robot,
                               double direction, double max_range);

/// The escape command for a chosen direction.
[[nodiscard]] Command escapeCommand(const Params& params, double direction, bool backward);

template <class Seen>
EscapeDecision chooseEscape(const Params& params, std::span<const Vec2> points_robot,
                            double max_range, Seen&& seen) {
  EscapeDecision best;
  best.room = -1.0;
  constexpr int kDirections = 36;
  for (int i = 0; i < kDirections; ++i) {
    // 0, +10, -10, +20, ... degrees: on equal room the smaller turn wins.
    const int k = (i + 1) / 2 * (i % 2 == 1 ? 1 : -1);
    const double phi = wrapAngle(k * 2.0 * M_PI / kDirections);
    if (!seen(phi)) continue;
    const double room = roomAlong(params, points_robot, phi, max_range);
    if (room > best.room + 1e-9) {
      best.room = room;
      best.direction = phi;
    }
  }
  if (best.room < 0.0) best.room = 0.0;
  best.backward = params.drive == DriveType::kDifferential && std::abs(best.direction) > M_PI_2;
  best.command = escapeCommand(params, best.direction, best.backward);
  return best;
}

}  // namespace colav::core
