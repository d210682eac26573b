#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "colav/sim/runner.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim tune` was asked to do.
struct TuneOptions {
  std::vector<std::filesystem::path> scenarios;  ///< tuned on these
  std::vector<std::string> vary;                 ///< NAME=LO:HI, the parameters searched
  std::filesystem::path params;                  ///< the base parameter file (optional)
  std::filesystem::path path_lengths;            ///< reference lengths for the BARN score
  int budget = 60;                               ///< evaluations (batches), the base's included
  int jobs = 0;                                  ///< drives at once in an evaluation (0: 1/core)
  long long seed = 1;
  std::string objective = "barn";  ///< barn (BARN score, k = 2), barn2022 (k = 4) or time
  std::vector<std::filesystem::path> validate;   ///< re-run the best set on these
  std::filesystem::path out = "tune";            ///< the tune's folder (its state and outputs)
  std::string runner;  ///< a command that runs an evaluation's batch elsewhere (Slurm)
  bool quiet = false;
};

/// What a tune maximises (or for time minimises) over an evaluation's runs.
enum class TuneObjective {
  kBarn,      ///< the mean BARN score, t_opt / clip(t, 2 t_opt, 8 t_opt), 0 for a failure
  kBarn2022,  ///< the same with 4 t_opt
  kTime,      ///< the mean drive time
};

/// What one evaluation (a batch of every scenario with one parameter set) came to.
struct TuneFigures {
  int runs = 0, met = 0, collisions = 0, failed = 0;  ///< failed: not as expected, no collision
  double objective = 0.0;  ///< the mean score (or time) over the runs
  double cost = 0.0;       ///< what the search minimises
  [[nodiscard]] bool feasible() const { return collisions == 0 && failed == 0 && runs > 0; }
};

/// The figures of an evaluation's reports. Success and zero collisions are constraints, never
/// traded for speed: the cost is lexicographic, 2 per failed run and 2 (N + 1) per collision
/// (N runs) above a speed term within [-0.5, 1] (minus the score, or the mean time over
/// `longest_s`, the longest time a scenario allows), so one failure less beats any gain in
/// speed, and one collision less beats any number of failures.
[[nodiscard]] TuneFigures tuneFigures(const std::vector<RunReport>& reports,
                                      TuneObjective objective, double longest_s);

/// Adds the `tune` subcommand: a search of the parameters for the best objective.
CLI::App* addTuneCommand(CLI::App& app, TuneOptions& options);

/// 0 when a set with every run as expected and no collision was found (and validated so), 1 when
/// none was (or validation had a failure), 2 for bad input.
int runTuneCommand(const TuneOptions& options);

}  // namespace colav::sim
