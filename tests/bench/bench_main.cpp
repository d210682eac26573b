// colav-bench: Google Benchmark timings of the planner, the simulator, the link and the studio.
// Its own options (--help, --version, --data) are taken out of argv first; everything else goes
// to Google Benchmark (--benchmark_filter=..., --benchmark_format=json, ...).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bench_data.hpp"
#include "bench_registry.hpp"
#include "colav/core/version.hpp"

namespace {

// The help, laid out as the other programs' (CLI11's columns): options, exit status, examples.
constexpr const char* kHelp =
    R"(colav-bench: timings of the colav planner and its parts (Google Benchmark)
Usage: colav-bench [OPTIONS] [--benchmark_...=VALUE]...

What it times (--benchmark_list_tests=true lists every benchmark):
  BM_Cycle/<world>            Planner::step in closed loop in synthetic worlds (empty_room,
                              hallway_door, cluttered)
  BM_Stage/<stage>/<world>    Each stage alone: grid, astar, smooth, triangle, rotation,
                              translation, footprint
  BM_CarmenLog/intel          The planner over every scan of the Intel Research Lab log
                              (shared data)
  BM_AStar/{colav,boost}/<grid>
                              Our grid A* against Boost.Graph's astar_search, same problems,
                              same costs (arena and maze512: MovingAI maps from the shared data)
  BM_Link/<what>/{crc,hmac}   The robot link's codec: publishing and decoding a 720-beam scan,
                              a command
  BM_Sim/{scan,drive,drive_recorded}/<field>
                              The simulator on BARN fields (shared data): one laser scan, whole
                              closed-loop drives, a drive recorded to MCAP
  BM_Gui/render_frame/<scenario>
                              One frame of the studio's map view, offscreen

Options:
  -h,--help                   Print this help message and exit
  --version                   Print the version and exit
  --data DIR                  The folder holding benchmarks/ (barn/, carmen/, movingai/): the
                              shared benchmark data. Default: $COLAV_SHARED_DIR, else the
                              build's COLAV_SHARED_DIR

Google Benchmark's options, passed through (each as --benchmark_NAME=VALUE):
  --benchmark_filter=REGEX    Run only the benchmarks whose name matches (default: all)
  --benchmark_list_tests=true List the benchmarks' names instead of running them
  --benchmark_min_time=SECONDS
                              Run each benchmark at least this long (default 0.5)
  --benchmark_min_warmup_time=SECONDS
                              Run each this long before measuring (default 0)
  --benchmark_repetitions=N   Repeat each benchmark N times and report mean, median, stddev and cv
  --benchmark_enable_random_interleaving=true
                              Interleave the repetitions of different benchmarks (less drift)
  --benchmark_report_aggregates_only=true
                              With repetitions, report only the aggregates (console and file)
  --benchmark_display_aggregates_only=true
                              With repetitions, show only the aggregates on the console
  --benchmark_format=console|json|csv
                              Format of the report on stdout (default: console)
  --benchmark_out=FILE        Also write the report to FILE
  --benchmark_out_format=json|console|csv
                              Format of that file (default: json)
  --benchmark_color=auto|true|false
                              Colour the console report (default: auto)
  --benchmark_counters_tabular=true
                              Show the counters as table columns
  --benchmark_context=KEY=VALUE,...
                              Add these pairs to the report's context
  --benchmark_time_unit=ns|us|ms|s
                              Unit of the times of benchmarks that set none
  --v=N                       Google Benchmark's log verbosity

A benchmark that cannot run (its data missing, our A* and Boost's disagreeing) reports ERROR
OCCURRED with the reason in its row; the others still run.

Exit status: 0 the selected benchmarks ran (some may report an error), 2 bad input (an option
neither colav-bench nor Google Benchmark knows, a --data folder without benchmarks/, a
--benchmark_format or --benchmark_out_format other than console, json, csv, or a number flag's
value that is no finite number in its range: --benchmark_min_time=nan), 1 no benchmark matches
--benchmark_filter.

Examples:
  colav-bench --benchmark_filter=BM_Cycle
  colav-bench --data ../shared --benchmark_filter=BM_Sim/drive --benchmark_format=json > sim.json
  colav-bench --benchmark_filter=BM_Stage/astar --benchmark_repetitions=5 )"
    R"(--benchmark_report_aggregates_only=true
  colav-bench --benchmark_list_tests=true
)";

/// Google Benchmark 1.7 prints its usage and exits 0 on a bad format: say what is wrong instead.
bool validFormat(std::string_view arg, std::string_view flag) {
  if (!arg.starts_with(flag)) return true;
  const std::string_view value = arg.substr(flag.size());
  return value == "console" || value == "json" || value == "csv";
}

/// Google Benchmark's flags that take a number, as its help above lists them: it reads
/// --benchmark_min_time=nan and runs with it. Each is checked here first, like the other
/// programs' numbers (sim/apps/cli_checks.hpp): finite, in range, or exit 2 naming the flag.
struct NumberFlag {
  std::string_view flag;  ///< with its '='
  bool whole;
  double min, max;
};
constexpr NumberFlag kNumberFlags[] = {
    {"--benchmark_min_time=", false, 0.0, 86400.0},
    {"--benchmark_min_warmup_time=", false, 0.0, 86400.0},
    {"--benchmark_repetitions=", true, 1.0, 1e6},
    {"--v=", true, 0.0, 100.0},
};

/// Why `arg` is a number flag with a bad value; empty when it is none or its value is good.
std::string badNumber(std::string_view arg) {
  for (const NumberFlag& f : kNumberFlags) {
    if (!arg.starts_with(f.flag)) continue;
    const std::string value(arg.substr(f.flag.size()));
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    const bool read = !value.empty() && end == value.c_str() + value.size();
    const std::string name(f.flag.substr(0, f.flag.size() - 1));
    char range[64];
    std::snprintf(range, sizeof range, "%s in [%g, %g]", f.whole ? "a whole number" : "a number",
                  f.min, f.max);
    if (!read || !std::isfinite(v) || (f.whole && v != std::floor(v)) || v < f.min ||
        v > f.max) {
      return name + ": " + value + " is not " + range;
    }
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  // Our options out of argv, before Google Benchmark sees it.
  std::vector<char*> rest{argv[0]};
  std::string data;
  bool has_data = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (arg == "--version") {
      std::printf("colav-bench %s\n", colav::kVersion);
      return 0;
    }
    if (arg == "--data" || std::string_view(arg).starts_with("--data=")) {
      if (arg == "--data") {
        if (i + 1 >= argc) {
          std::fprintf(stderr,
                       "colav-bench: --data needs a folder (the one holding benchmarks/)\n");
          return 2;
        }
        data = argv[++i];
      } else {
        data = std::string(arg.substr(7));
      }
      has_data = true;
      continue;
    }
    if (const std::string why = badNumber(arg); !why.empty()) {
      std::fprintf(stderr, "colav-bench: %s\n", why.c_str());
      return 2;
    }
    if (!validFormat(arg, "--benchmark_format=") || !validFormat(arg, "--benchmark_out_format=")) {
      std::fprintf(stderr, "colav-bench: %s: the format is console, json or csv\n", argv[i]);
      return 2;
    }
    rest.push_back(argv[i]);
  }
  if (has_data) {
    std::error_code ec;
    if (!std::filesystem::is_directory(std::filesystem::path(data) / "benchmarks", ec)) {
      std::fprintf(stderr,
                   "colav-bench: --data %s: no benchmarks/ folder in it (give the folder that "
                   "holds benchmarks/)\n",
                   data.c_str());
      return 2;
    }
    colav::bench::setDataRoot(data);
  }
  {
    std::error_code ec;
    const std::filesystem::path dir = colav::bench::benchmarksDir();
    if (!std::filesystem::is_directory(dir, ec)) {
      std::fprintf(stderr,
                   "colav-bench: no shared benchmark data at %s (from %s): the benchmarks that "
                   "need it (BM_CarmenLog, BM_AStar on arena and maze512, BM_Sim) will report an "
                   "error; give --data DIR, DIR the folder holding benchmarks/, or set "
                   "COLAV_SHARED_DIR\n",
                   dir.c_str(), colav::bench::dataSource().c_str());
    }
  }

  colav::bench::registerCycleBenchmarks();
  colav::bench::registerStageBenchmarks();
  colav::bench::registerCarmenBenchmarks();
  colav::bench::registerAStarBenchmarks();
  colav::bench::registerLinkBenchmarks();
  colav::bench::registerTrackerBenchmarks();
#ifdef COLAV_BENCH_SIM
  colav::bench::registerSimBenchmarks();
  colav::bench::registerBuildBenchmarks();
#endif
#ifdef COLAV_BENCH_GUI
  colav::bench::registerGuiBenchmarks();
#endif

  int rest_argc = static_cast<int>(rest.size());
  rest.push_back(nullptr);
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 2;
  const size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return ran > 0 ? 0 : 1;
}
