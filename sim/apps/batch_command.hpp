#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "colav/sim/runner.hpp"
#include "params_options.hpp"

namespace CLI {
class App;
}  // namespace CLI

namespace colav::sim {

/// What `colav-sim batch` was asked to do.
struct BatchOptions {
  std::vector<std::filesystem::path> scenarios;
  int jobs = 0;             ///< 0: one per core
  std::string shard;        ///< "I/N": run only this machine's share
  ParamOptions params;      ///< each --set may list several values to sweep
  std::filesystem::path report;  ///< JSON Lines, one line per run as it finishes
  std::filesystem::path path_lengths;
  bool quiet = false;
  bool no_progress = false;
};

/// Adds the `batch` subcommand: many scenarios (and parameter sweeps) in parallel.
CLI::App* addBatchCommand(CLI::App& app, BatchOptions& options);

/// 0 when every run met its expectation, 1 when one did not, 2 for bad input.
int runBatchCommand(const BatchOptions& options);

/// One row of a batch's summary: a parameter set and the reports of its runs.
struct SummaryRow {
  std::string label;  ///< the set's --set values ("(as given)" for none)
  std::vector<const RunReport*> runs;
};
/// The summary table a batch prints (a head line, then a row per set with runs): colav-sim merge
/// prints the same for the reports of a sharded batch, and colav-sim tune for each evaluation.
[[nodiscard]] std::string batchSummaryTable(const std::vector<SummaryRow>& rows);
/// A row's label for a set's --set values.
[[nodiscard]] std::string sweepLabel(const std::vector<std::string>& set);

/// The threads a batch of `runs` drives runs on for --jobs `jobs` (0: one per core).
[[nodiscard]] int batchThreads(int jobs, size_t runs);
/// Calls `work(j)` for j in 0..count-1 on `threads` threads (this one among them), each thread
/// taking the next j as it is free; returns when all are done.
void forEachOnThreads(size_t count, int threads, const std::function<void(size_t)>& work);
/// The batch's worker pool: drives 0..count-1 on `threads` threads, each by `drive(j)`;
/// `finished(j, report)` is called for each, one at a time, as it ends.
void runPool(size_t count, int threads, const std::function<RunReport(size_t)>& drive,
             const std::function<void(size_t, RunReport&&)>& finished);

}  // namespace colav::sim
