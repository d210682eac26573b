#include "batch_command.hpp"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <mutex>
#include <optional>
#include <thread>

#include "colav/core/params.hpp"
#include "colav/sim/output_file.hpp"
#include "colav/sim/report.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "cli_checks.hpp"
#include "help_examples.hpp"
#include "scenario_setup.hpp"

namespace colav::sim {
namespace {

/// The most parameter sets a sweep may make (the product of the --set value counts).
constexpr size_t kMaxParamSets = 10000;
/// The most runs (parameter sets times scenarios) a batch reads in before running: each holds
/// its scenario's world in memory.
constexpr size_t kMaxRuns = 100000;

/// One combination of the swept values: the --set texts it adds.
using ParamSet = std::vector<std::string>;

/// Splits "name=v1,v2" into one "name=v" per value (sectors keep their commas: one value).
Result<std::vector<std::string>> sweepValues(const std::string& set) {
  const size_t eq = set.find('=');
  if (eq == std::string::npos) return Error{"--set '" + set + "' is not name=value[,value...]"};
  const std::string name = set.substr(0, eq);
  const core::ParamSpec* spec = core::findParam(name);
  if (spec == nullptr) return Error{"--set: unknown parameter '" + name + "'"};
  std::vector<std::string> out;
  const std::string values = set.substr(eq + 1);
  if (spec->kind == core::ParamKind::kSectors) return std::vector<std::string>{set};
  size_t from = 0;
  while (true) {
    const size_t comma = values.find(',', from);
    const std::string v = values.substr(from, comma == std::string::npos ? comma : comma - from);
    if (v.empty()) return Error{"--set '" + set + "': an empty value"};
    out.push_back(name + "=" + v);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

/// All combinations of the swept values, the first --set varying slowest.
std::vector<ParamSet> combinations(const std::vector<std::vector<std::string>>& axes) {
  std::vector<ParamSet> out{{}};
  for (const auto& axis : axes) {
    std::vector<ParamSet> next;
    for (const auto& partial : out) {
      for (const auto& v : axis) {
        ParamSet s = partial;
        s.push_back(v);
        next.push_back(std::move(s));
      }
    }
    out = std::move(next);
  }
  return out;
}

Result<std::pair<int, int>> parseShard(const std::string& text) {
  // from_chars, not sscanf: a number too large for an int is an error, not undefined.
  int i = -1, n = 0;
  const char* end = text.data() + text.size();
  const auto first = std::from_chars(text.data(), end, i);
  const bool slash = first.ec == std::errc{} && first.ptr != end && *first.ptr == '/';
  const auto second = slash ? std::from_chars(first.ptr + 1, end, n) : first;
  if (!slash || second.ec != std::errc{} || second.ptr != end || n < 1 || i < 0 || i >= n) {
    return Error{"--shard '" + text + "': expected I/N with 0 <= I < N (e.g. 0/4 ... 3/4)"};
  }
  return std::pair{i, n};
}

/// A run's report line: its report, then its place in the batch (run `run` of `runs`, shard I of
/// N), by which colav-sim merge puts the shards of a batch back together.
std::string reportLine(const RunReport& r, int run, int runs, std::pair<int, int> shard) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(toJson(r));
  j["run"] = run;
  j["runs"] = runs;
  j["shard"] = shard.first;
  j["shards"] = shard.second;
  return j.dump();
}

void progressBar(int done, int total, int failed, double elapsed_s) {
  constexpr int kWidth = 30;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  const double eta = done > 0 ? elapsed_s * (total - done) / done : 0.0;
  std::fprintf(stderr, "\r[%s] %d/%d  not as expected: %d  elapsed %.0f s  left ~%.0f s ",
               bar.c_str(), done, total, failed, elapsed_s, eta);
  std::fflush(stderr);
}

}  // namespace

namespace {

struct Tally {
  int runs = 0, met = 0, reached = 0, timeouts = 0, stuck = 0;
  int at_fault = 0;  // collisions the robot caused (moving, or into something still)
  int hit = 0;       // the robot stood and something moving ran into it
  double time_sum = 0.0;  // over reached runs
  int scored = 0;
  double score_sum = 0.0, score22_sum = 0.0;
  double sim_s = 0.0, wall_s = 0.0;

  void add(const RunReport& r) {
    ++runs;
    met += r.metExpectation() ? 1 : 0;
    at_fault += r.collided && r.at_fault_collision ? 1 : 0;
    hit += r.collided && !r.at_fault_collision ? 1 : 0;
    timeouts += r.outcome == RunOutcome::kTimeout ? 1 : 0;
    stuck += r.outcome == RunOutcome::kStuck ? 1 : 0;
    if (r.outcome == RunOutcome::kReached) {
      ++reached;
      time_sum += r.time_s;
    }
    if (r.reference_path_length_m) {
      ++scored;
      score_sum += *r.barnScore(2.0);
      score22_sum += *r.barnScore(4.0);
    }
    sim_s += r.time_s;
    wall_s += r.wall_time_s;
  }
};

}  // namespace

std::string batchSummaryTable(const std::vector<SummaryRow>& rows) {
  std::string out;
  char line[512];
  // Collisions in two columns: "fault" the robot caused (it moved, or touched something still),
  // "hit" it suffered standing.
  std::snprintf(line, sizeof line, "%-28s %5s %8s %6s %6s %6s %6s %6s %8s %7s %7s %8s\n",
                "parameters", "runs", "success", "met", "fault", "hit", "t/out", "stuck", "mean t",
                "BARN", "BARN22", "x real");
  out += line;
  for (const SummaryRow& row : rows) {
    Tally t;
    for (const RunReport* r : row.runs) t.add(*r);
    if (t.runs == 0) continue;
    char barn[16] = "-", barn22[16] = "-";
    if (t.scored > 0) {
      std::snprintf(barn, sizeof barn, "%.4f", t.score_sum / t.scored);
      std::snprintf(barn22, sizeof barn22, "%.4f", t.score22_sum / t.scored);
    }
    std::snprintf(line, sizeof line,
                  "%-28s %5d %7.1f%% %6d %6d %6d %6d %6d %7.2fs %7s %7s %7.0fx\n",
                  row.label.c_str(), t.runs, 100.0 * t.reached / t.runs, t.met, t.at_fault, t.hit,
                  t.timeouts, t.stuck, t.reached > 0 ? t.time_sum / t.reached : 0.0, barn, barn22,
                  t.wall_s > 0 ? t.sim_s / t.wall_s : 0.0);
    out += line;
  }
  return out;
}

std::string sweepLabel(const std::vector<std::string>& set) {
  if (set.empty()) return "(as given)";
  std::string s;
  for (const auto& v : set) s += (s.empty() ? "" : " ") + v;
  return s;
}

int batchThreads(int jobs, size_t runs) {
  const int wanted = jobs > 0 ? jobs : static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min<int>(static_cast<int>(std::min<size_t>(runs, kMaxJobs)), wanted));
}

void forEachOnThreads(size_t count, int threads, const std::function<void(size_t)>& work) {
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    for (size_t j = next++; j < count; j = next++) work(j);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

void runPool(size_t count, int threads, const std::function<RunReport(size_t)>& drive,
             const std::function<void(size_t, RunReport&&)>& finished) {
  std::mutex mutex;
  forEachOnThreads(count, threads, [&](size_t j) {
    RunReport r = drive(j);
    std::lock_guard lock(mutex);
    finished(j, std::move(r));
  });
}

CLI::App* addBatchCommand(CLI::App& app, BatchOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "batch", "Drive many scenarios in parallel (and sweep parameters) and summarise");
  cmd->add_option("scenarios", o.scenarios, "Scenario files (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-j,--jobs", o.jobs, "Runs at once (default: one per core)")
      ->check(wholeIn(0, kMaxJobs));
  cmd->add_option("--shard", o.shard,
                  "Run only share I of N (0 <= I < N), for splitting a batch across machines: "
                  "run i goes to shard i mod N");
  addParamOptions(*cmd, o.params);
  cmd->add_option("--report", o.report,
                  "Write one JSON report line per run as it finishes (an existing file is "
                  "replaced only when the batch is done)");
  cmd->add_option("--path-lengths", o.path_lengths,
                  "Reference path lengths for the BARN score (default: path_lengths.txt beside "
                  "each barn_NNN scenario)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-progress", o.no_progress, "No progress bar, even on a terminal");
  cmd->add_flag("-q,--quiet", o.quiet, "Print only the summary table");
  cmd->footer(
      "A --set with several values (--set l_sec=0.03,0.05,0.08) sweeps them; several such "
      "--set sweep all combinations, with one summary row per parameter set: at most " +
      std::to_string(kMaxParamSets) + " sets and " + std::to_string(kMaxRuns) +
      " runs (sets times scenarios), counted before anything is read.\n"
      "Exit status: 0 when every run met its scenario's expectation, 1 when one did not, 2 for "
      "bad input (nothing is run then).\n"
      "Examples:\n"
      "  colav-sim batch " + exampleScenarioFolder() + "/*.yaml --report runs.jsonl\n"
      "  colav-sim batch ../shared/benchmarks/barn/*.yaml --set l_sec=0.03,0.05 --jobs 2\n"
      "  colav-sim batch barn/*.yaml --shard $SLURM_ARRAY_TASK_ID/8 --report part.jsonl");
  return cmd;
}

int runBatchCommand(const BatchOptions& o) {
  const auto fail = [](const std::string& msg) {
    std::fprintf(stderr, "colav-sim batch: %s\n", msg.c_str());
    return 2;
  };
  // The parameter sets: fixed --set values apply to all, lists sweep.
  std::vector<std::vector<std::string>> axes;
  for (const auto& s : o.params.sets) {
    auto values = sweepValues(s);
    if (!values) return fail(values.error().message);
    axes.push_back(std::move(values.value()));
  }
  // Counted before they are made: six sweeps of 30 values are 729 million parameter sets.
  size_t combination_count = 1;
  for (const auto& axis : axes) {
    if (axis.size() > kMaxParamSets / combination_count) {
      return fail("the --set sweeps make more than " + std::to_string(kMaxParamSets) +
                  " parameter sets (the most a batch runs; their values multiply)");
    }
    combination_count *= axis.size();
  }
  if (combination_count * o.scenarios.size() > kMaxRuns) {
    return fail(std::to_string(combination_count) + " parameter sets of " +
                std::to_string(o.scenarios.size()) + " scenarios make more than " +
                std::to_string(kMaxRuns) + " runs (the most a batch holds; split it with --shard "
                "or into several batches)");
  }
  const std::vector<ParamSet> sets = combinations(axes);
  std::pair<int, int> shard{0, 1};
  if (!o.shard.empty()) {
    auto parsed = parseShard(o.shard);
    if (!parsed) return fail(parsed.error().message);
    shard = parsed.value();
  }

  // Read and check everything before running anything: a bad file stops the batch at once.
  struct Job {
    size_t set = 0;
    int run = 0;  ///< its place in the whole batch (all shards)
    RunSetup setup;
  };
  struct Wanted {
    size_t set = 0;
    int run = 0;
    const std::filesystem::path* file = nullptr;
  };
  std::vector<Wanted> wanted;
  int index = 0;
  for (size_t s = 0; s < sets.size(); ++s) {
    for (const auto& file : o.scenarios) {
      const int i = index++;
      if (i % shard.second == shard.first) wanted.push_back({s, i, &file});
    }
  }
  // Read on the batch's threads: a BARN field's YAML takes longer to parse than a tenth of its
  // drive, and read on one thread it was what kept two jobs from running twice as many drives.
  std::vector<std::optional<Result<RunSetup>>> setups(wanted.size());
  forEachOnThreads(wanted.size(), batchThreads(o.jobs, wanted.size()), [&](size_t j) {
    setups[j] = loadRunSetup(*wanted[j].file, ParamOptions{o.params.file, sets[wanted[j].set]},
                             o.path_lengths);
  });
  std::vector<Job> jobs;
  std::vector<std::string> problems;  // in the batch's order, as they were read one by one
  for (size_t j = 0; j < wanted.size(); ++j) {
    Result<RunSetup>& setup = *setups[j];
    if (!setup) {
      problems.push_back(setup.error().message);
      continue;
    }
    jobs.push_back({wanted[j].set, wanted[j].run, std::move(setup.value())});
  }
  setups.clear();
  if (!problems.empty()) {
    for (const auto& p : problems) std::fprintf(stderr, "colav-sim batch: %s\n", p.c_str());
    return fail(std::to_string(problems.size()) + " bad input(s); nothing was run");
  }
  // The report of a long batch is its log: a new one is written in place, a line as each run
  // finishes, so a batch stopped with Ctrl+C keeps the lines of the runs it did; an existing
  // one is replaced only when the batch is done, so an interrupted batch leaves it as it was.
  std::optional<OutputFile> report;
  if (!o.report.empty()) {
    auto out = OutputFile::open(o.report, "the report", OutputTarget::WhenKilled::kWhatWasWritten);
    if (!out) return fail(out.error().message);
    report = std::move(out.value());
  }

  const int threads = batchThreads(o.jobs, jobs.size());
  const bool progress = !o.no_progress && !o.quiet && isatty(fileno(stderr)) != 0;
  const int runs = index;
  std::vector<RunReport> reports(jobs.size());
  int done = 0, failed = 0;
  const auto start = std::chrono::steady_clock::now();
  runPool(
      jobs.size(), threads,
      [&](size_t j) {
        RunReport r = runScenario(jobs[j].setup.scenario, jobs[j].setup.params);
        r.swept = sets[jobs[j].set];
        return r;
      },
      [&](size_t j, RunReport&& r) {
        ++done;
        failed += r.metExpectation() ? 0 : 1;
        if (report) {  // each line lands as it finishes
          report->stream() << reportLine(r, jobs[j].run, runs, shard) << std::endl;
        }
        if (progress) std::fputs("\r\033[K", stderr);
        if (!o.quiet && (!progress || !r.metExpectation())) {
          std::fprintf(progress ? stderr : stdout, "%s%s\n", summaryLine(r).c_str(),
                       r.swept.empty() ? "" : ("  [" + sweepLabel(r.swept) + "]").c_str());
        }
        if (progress) {
          progressBar(done, static_cast<int>(jobs.size()), failed,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                          .count());
        }
        reports[j] = std::move(r);
      });
  if (progress) std::fputs("\r\033[K", stderr);

  // The summary: one row per parameter set.
  std::vector<SummaryRow> rows(sets.size());
  for (size_t s = 0; s < sets.size(); ++s) rows[s].label = sweepLabel(sets[s]);
  for (size_t j = 0; j < jobs.size(); ++j) rows[jobs[j].set].runs.push_back(&reports[j]);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("\n%s", batchSummaryTable(rows).c_str());
  std::printf("%d runs in %.1f s on %d thread(s)%s\n", done, wall, threads,
              shard.second > 1 ? (", shard " + o.shard).c_str() : "");
  if (report) {
    if (Status st = report->commit(); !st) return fail(st.error().message);
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace colav::sim
