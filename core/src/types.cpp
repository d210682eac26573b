#include "colav/core/types.hpp"

namespace colav::core {

LaserScan LaserScan::uniform(int beams, double fov_rad, double max_range_m) {
  LaserScan scan;
  scan.max_range_m = max_range_m;
  if (beams <= 0) return scan;
  scan.ranges.assign(static_cast<size_t>(beams), max_range_m);
  scan.angles.resize(static_cast<size_t>(beams));
  // A full circle spaces n beams 2*pi/n apart; a partial fan puts its first and last beams on
  // the fan's edges.
  const bool full = fov_rad >= 2.0 * M_PI - 1e-9;
  const double step = beams == 1 ? 0.0 : (full ? fov_rad / beams : fov_rad / (beams - 1));
  const double first = full ? -M_PI + step : -0.5 * fov_rad;
  for (int i = 0; i < beams; ++i)
    scan.angles[static_cast<size_t>(i)] = beams == 1 ? 0.0 : first + i * step;
  return scan;
}

std::vector<Vec2> LaserScan::hitPoints(const Pose2& robot) const {
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  const Vec2 origin{robot.x + c * mount.x - s * mount.y, robot.y + s * mount.x + c * mount.y};
  std::vector<Vec2> hits;
  hits.reserve(ranges.size());
  for (size_t i = 0; i < ranges.size() && i < angles.size(); ++i) {
    if (!std::isfinite(ranges[i])) continue;
    const double a = robot.theta + mount.theta + angles[i];
    hits.push_back(origin + ranges[i] * Vec2(std::cos(a), std::sin(a)));
  }
  return hits;
}

}  // namespace colav::core
