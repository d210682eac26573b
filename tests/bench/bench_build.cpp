// BM_Build/world_wall/<boxes>: building the simulator's world (Bullet's collision tree) for one
// obstacle of that many boxes in a row, as a wall of that many points becomes; and
// BM_Build/carmen/<scans>: reading a CARMEN log of that many scans and as many odometry lines.
// Both are linear in their size since issue 20 (a 50,000-point wall took 92 s, a log of 100k
// scans and 100k odometry lines 42 s): the ratio between sizes shows it, not a timed test.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "bench_registry.hpp"
#include "colav/io/carmen_log.hpp"
#include "colav/sim/world.hpp"

namespace colav::bench {
namespace {

void buildWall(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  sim::Obstacle wall;
  for (std::size_t i = 0; i < n; ++i) {
    sim::Shape box;
    box.kind = sim::Shape::Kind::kBox;
    box.center = {0.1 * static_cast<double>(i), 5.0};
    box.half = {0.06, 0.05};
    wall.shapes.push_back(box);
  }
  for (auto _ : state) {
    sim::World world({wall});
    benchmark::DoNotOptimize(world);
  }
  state.SetComplexityN(state.range(0));
}

/// A CARMEN log of `n` FLASER lines of 180 beams and `n` ODOM lines, interleaved.
std::filesystem::path carmenLog(std::size_t n) {
  const auto path =
      std::filesystem::temp_directory_path() /
      ("colav_bench_carmen_" + std::to_string(::getpid()) + "_" + std::to_string(n) + ".log");
  std::ofstream out(path);
  std::string ranges;
  for (int b = 0; b < 180; ++b) ranges += " 2.50";
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.1 * static_cast<double>(i);
    const double x = 0.01 * static_cast<double>(i);
    out << "ODOM " << x << " 0 0 0 0 0 " << t + 0.05 << " host " << t + 0.05 << '\n';
    out << "FLASER 180" << ranges << ' ' << x << " 0 0 " << x << " 0 0 " << t << " host " << t
        << '\n';
  }
  return path;
}

void readCarmen(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto path = carmenLog(n);
  for (auto _ : state) {
    auto log = io::readCarmenLog(path);
    if (!log) {
      state.SkipWithError(log.error().message.c_str());
      break;
    }
    benchmark::DoNotOptimize(log->lasers.size());
  }
  std::filesystem::remove(path);
  state.SetComplexityN(state.range(0));
}

}  // namespace

void registerBuildBenchmarks() {
  benchmark::RegisterBenchmark("BM_Build/world_wall", buildWall)
      ->Arg(5000)->Arg(20000)->Arg(50000)
      ->Unit(benchmark::kMillisecond)
      ->Complexity();
  benchmark::RegisterBenchmark("BM_Build/carmen", readCarmen)
      ->Arg(10000)->Arg(100000)
      ->Unit(benchmark::kMillisecond)
      ->Complexity();
}

}  // namespace colav::bench
