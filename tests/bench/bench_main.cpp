// colav-bench: Google Benchmark's command line (--help, --benchmark_filter,
// --benchmark_format=json,
// ...), plus --version.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>

#include "bench_registry.hpp"
#include "colav/core/version.hpp"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--version") == 0) {
      std::printf("colav-bench %s\n", colav::kVersion);
      return 0;
    }
  }
  colav::bench::registerCycleBenchmarks();
  colav::bench::registerStageBenchmarks();
  colav::bench::registerCarmenBenchmarks();
  colav::bench::registerAStarBenchmarks();
  colav::bench::registerLinkBenchmarks();
#ifdef COLAV_BENCH_SIM
  colav::bench::registerSimBenchmarks();
#endif
#ifdef COLAV_BENCH_GUI
  colav::bench::registerGuiBenchmarks();
#endif

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
