#include "colav/sim/laser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace colav::sim {

Laser::Laser(const LaserSpec& spec, std::uint64_t seed)
    : spec_(spec),
      pattern_(core::LaserScan::uniform(spec.beams, spec.fov_rad, spec.max_range_m)),
      rng_(seed),
      noise_(0.0, 1.0) {
  pattern_.mount = spec.offset;
  blind_.assign(pattern_.angles.size(), false);
  for (size_t i = 0; i < pattern_.angles.size(); ++i) {
    for (const auto& s : spec.blind_sectors) {
      // Sectors may wrap past +-180 degrees ([170, 190]): measure from the sector's start.
      const double from_start = std::fmod(pattern_.angles[i] - s.from_rad + 4.0 * M_PI, 2.0 * M_PI);
      if (from_start <= s.to_rad - s.from_rad) blind_[i] = true;
    }
  }
}

void Laser::scan(const World& world, const core::Pose2& robot_pose, core::LaserScan& scan) {
  scan.angles = pattern_.angles;
  scan.mount = pattern_.mount;
  scan.max_range_m = pattern_.max_range_m;
  scan.ranges.resize(pattern_.angles.size());
  const double c = std::cos(robot_pose.theta), s = std::sin(robot_pose.theta);
  const core::Vec2 origin{robot_pose.x + c * spec_.offset.x - s * spec_.offset.y,
                          robot_pose.y + s * spec_.offset.x + c * spec_.offset.y};
  const double heading = robot_pose.theta + spec_.offset.theta;
  const double max_range = spec_.max_range_m;
  constexpr double kNoReturn = std::numeric_limits<double>::infinity();
  // The true ranges of every beam at once (the world casts them shape by shape), then each
  // beam's noise in beam order.
  beam_angles_.resize(pattern_.angles.size());
  for (size_t i = 0; i < beam_angles_.size(); ++i) beam_angles_[i] = heading + pattern_.angles[i];
  world.castFan(origin, beam_angles_, max_range, ranges_);
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    // Noise is drawn for every beam, blind or not, so that a blind sector does not shift the
    // noise of the others: the same seed gives the same noise on the same beam.
    const double n = spec_.noise_std_m > 0.0 ? spec_.noise_std_m * noise_(rng_) : 0.0;
    if (blind_[i]) {
      scan.ranges[i] = kNoReturn;
      continue;
    }
    const double r = ranges_[i];
    scan.ranges[i] = std::isfinite(r) ? std::clamp(r + n, 1e-3, max_range) : kNoReturn;
  }
}

}  // namespace colav::sim
