#pragma once

#include <optional>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/sim/recording.hpp"

namespace colav::sim {

/// One recorded cycle re-planned: the recorded and the new command and outcome.
struct ReplanCycle {
  double stamp = 0.0;
  core::Command recorded, replanned;
  core::Outcome recorded_outcome = core::Outcome::kDriving,
                replanned_outcome = core::Outcome::kDriving;
  std::string message;  ///< the new outcome's, when it is not driving
  [[nodiscard]] double dv() const { return std::abs(replanned.v - recorded.v); }
  [[nodiscard]] double domega() const { return std::abs(replanned.omega - recorded.omega); }
};

struct ReplanSummary {
  int cycles = 0;
  int identical = 0;        ///< the very same command, bit for bit
  int outcome_changes = 0;  ///< cycles whose outcome differs
  int bad_input = 0;        ///< cycles the planner found unusable
  double max_dv = 0.0, max_domega = 0.0, mean_dv = 0.0, mean_domega = 0.0;
  std::vector<int> changed_most;  ///< up to ten cycles where the command changed most, most first
};

struct ReplanResult {
  std::vector<ReplanCycle> cycles;
  ReplanSummary summary;
};

/// Runs the planner again over a recording's scans, poses, velocities and targets: with `params`
/// from the first cycle on, or, without, with the parameters as recorded (each change where it
/// happened), which gives the recorded commands again, bit for bit.
[[nodiscard]] ReplanResult replan(const Recording& recording,
                                  const std::optional<core::Params>& params);

}  // namespace colav::sim
