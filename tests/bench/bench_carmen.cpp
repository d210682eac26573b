// BM_CarmenLog/intel: the planner over every scan of the Intel Research Lab log (CARMEN format,
// 910 scans of 180 beams over the front 180 degrees). One iteration is one pass over the whole
// log; Google Benchmark's time is that of a pass, and the counters give the distribution of
// single Planner::step calls (steady_clock per call; cpu_*: the same calls' thread CPU time).
// Each scan's target lies 3 m ahead of its (corrected) pose, the previous command is fed back as
// the velocity, the time stamps are the log's IPC stamps. Where a stamp goes backwards (4 times
// in this log) the planner is reset, which makes it a fresh planner (Planner::reset forgets the
// path, the hits and the time), and that scan is planned on: every scan is planned once a pass.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "bench_registry.hpp"
#include "bench_stats.hpp"
#include "bench_worlds.hpp"
#include "colav/io/carmen_log.hpp"

namespace colav::bench {
namespace {

using core::Outcome;


struct LogCycle {
  double stamp = 0.0;
  core::LaserScan scan;
  core::Pose2 pose;
  core::Target target;
};

struct LoadedLog {
  std::string error;  ///< empty when loaded
  std::vector<LogCycle> cycles;
};

const LoadedLog& intelLog() {
  static const LoadedLog log = [] {
    LoadedLog out;
    const std::filesystem::path log_path = benchmarksDir() / "carmen" / "intel-corrected.log.gz";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(log_path, ec)) {
      out.error = missingData(log_path);
      return out;
    }
    auto read = io::readCarmenLog(log_path);
    if (!read) {
      out.error = "cannot read the CARMEN log: " + read.error().message;
      return out;
    }
    for (const io::CarmenLaser& laser : read->lasers) {
      LogCycle c;
      c.stamp = laser.ipc_timestamp;
      c.scan = io::toScan(laser);  // 180 beams over the front pi
      c.pose = laser.pose;
      c.target.pose = {laser.pose.x + 3.0 * std::cos(laser.pose.theta),
                       laser.pose.y + 3.0 * std::sin(laser.pose.theta), laser.pose.theta};
      out.cycles.push_back(std::move(c));
    }
    if (out.cycles.empty()) out.error = "no FLASER scans in " + log_path.string();
    return out;
  }();
  return log;
}

void carmenBenchmark(benchmark::State& state) {
  const LoadedLog& log = intelLog();
  if (!log.error.empty()) {
    state.SkipWithError(log.error.c_str());
    return;
  }
  core::Planner planner(benchParams());
  CallSamples samples, cpu_samples("cpu_");
  samples.reserve(static_cast<size_t>(state.max_iterations) * log.cycles.size());
  cpu_samples.reserve(static_cast<size_t>(state.max_iterations) * log.cycles.size());
  double resets = 0, driving = 0, narrow = 0, escaping = 0, no_path = 0, bad_input = 0, reused = 0,
         astar_runs = 0, translation_exp = 0;
  for (auto _ : state) {
    planner.reset();
    core::Velocity vel;
    bool has_last = false;
    double last = 0.0;
    for (const LogCycle& c : log.cycles) {
      if (has_last && c.stamp < last) {
        planner.reset();  // time went backwards: start over with a fresh planner
        ++resets;
      }
      const double c0 = threadCpuMicroseconds();
      const Clock::time_point t0 = Clock::now();
      const core::StepResult& r = planner.step(c.stamp, c.scan, c.pose, vel, c.target);
      const Clock::time_point t1 = Clock::now();
      const double c1 = threadCpuMicroseconds();
      samples.add(microseconds(t1 - t0));
      cpu_samples.add(c1 - c0);
      vel = r.command;
      last = c.stamp;
      has_last = true;
      driving += r.outcome == Outcome::kDriving ? 1 : 0;
      narrow += r.outcome == Outcome::kNarrowPassage ? 1 : 0;
      escaping += r.outcome == Outcome::kEscaping ? 1 : 0;
      no_path += r.outcome == Outcome::kNoPath ? 1 : 0;
      bad_input += r.outcome == Outcome::kBadInput ? 1 : 0;
      reused += r.diagnostics.path_reused ? 1 : 0;
      astar_runs += r.diagnostics.astar_expansions > 0 ? 1 : 0;
      translation_exp += r.diagnostics.translation_expansions;
    }
  }
  const double passes = static_cast<double>(state.iterations());
  const double cycles = passes * static_cast<double>(log.cycles.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(cycles));
  samples.report(state);
  cpu_samples.report(state);
  state.counters["scans"] = static_cast<double>(log.cycles.size());
  state.counters["resets_per_pass"] = perEvent(resets, passes);
  state.counters["driving_share"] = perEvent(driving, cycles);
  state.counters["narrow_share"] = perEvent(narrow, cycles);
  state.counters["escape_share"] = perEvent(escaping, cycles);
  state.counters["nopath_share"] = perEvent(no_path, cycles);
  state.counters["bad_input"] = perEvent(bad_input, passes);
  state.counters["reuse_share"] = perEvent(reused, cycles);
  state.counters["astar_share"] = perEvent(astar_runs, cycles);
  state.counters["translation_expansions"] = perEvent(translation_exp, cycles);
}

}  // namespace

void registerCarmenBenchmarks() {
  benchmark::RegisterBenchmark("BM_CarmenLog/intel", carmenBenchmark)
      ->Unit(benchmark::kMillisecond);
}

}  // namespace colav::bench
