#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "colav/core/types.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"

namespace colav::sim {

/// The simulated laser: exact ranges from the world, Gaussian noise from the scenario's seed,
/// nothing from blind sectors or beyond the maximum range (+inf: no return).
class Laser {
 public:
  Laser(const LaserSpec& spec, std::uint64_t seed);

  /// Fills `scan` (angles, mount and ranges) for the robot at `robot_pose` in `world`.
  void scan(const World& world, const core::Pose2& robot_pose, core::LaserScan& scan);

  [[nodiscard]] const LaserSpec& spec() const { return spec_; }

 private:
  LaserSpec spec_;
  core::LaserScan pattern_;  // angles and mount
  std::vector<bool> blind_;
  std::vector<double> beam_angles_, ranges_;  // one scan's absolute beam angles and true ranges
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

}  // namespace colav::sim
