// BM_Sim/scan/<field>: one 720-beam, 270-degree scan of a BARN field through colav_sim's World
// (Bullet's AABB tree, exact circles and boxes), from poses along the field's centre line.
// BM_Sim/drive/<field>: one whole closed-loop drive of the field (simulator and planner, with
// resources/params/barn.yaml) on one thread; the counter x_real_time is simulated seconds per
// wall-clock second. BM_Sim/drive_recorded/barn_000: the same drive recorded to MCAP.
// (The drives run as in colav-sim, with freed memory kept for the next one: see
// sim::keepFreedMemoryForReuse; it stays so for the benchmarks run after them.)
// BM_Record/barn_000: recording alone, the cycles of that drive captured once and then written
// (Recorder::cycle, chunked zstd MCAP): the cost per cycle and the bytes per cycle;
// BM_Record/unchunked/barn_000: the same messages unchunked and uncompressed, as before.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "bench_registry.hpp"
#include "colav/io/mcap.hpp"
#include "colav/io/params_file.hpp"
#include "colav/sim/laser.hpp"
#include "colav/sim/process_memory.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/resources.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"

namespace colav::bench {
namespace {

namespace fs = std::filesystem;


/// The field and its tuned parameters, or an error message.
struct Field {
  std::string error;
  sim::Scenario scenario;
  core::Params params;
};

Field loadField(const std::string& name) {
  Field f;
  const fs::path file = benchmarksDir() / "barn" / (name + ".yaml");
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    f.error = missingData(file);
    return f;
  }
  auto s = sim::loadScenario(file);
  if (!s) {
    f.error = s.error().message;
    return f;
  }
  f.scenario = std::move(s.value());
  // The tuned BARN parameters ship with colav (share/colav/params/ when installed).
  auto p = io::loadParams(sim::resourceFile(fs::path("params") / "barn.yaml"), f.scenario.params);
  if (!p) {
    f.error = p.error().message;
    return f;
  }
  f.params = p.value();
  return f;
}

void scanField(benchmark::State& state, const std::string& name) {
  const Field f = loadField(name);
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  const sim::World world(f.scenario.obstacles);
  sim::Laser laser(f.scenario.laser, 1);
  core::LaserScan scan;
  // Poses from the start to the goal, every 0.25 m, each turned a little.
  std::vector<core::Pose2> poses;
  const core::Vec2 a = f.scenario.robot.start.position(), b = f.scenario.goal.position;
  for (double t = 0; t <= 1.0; t += 0.025) {
    const core::Vec2 p = a + t * (b - a);
    poses.push_back({p.x(), p.y(), f.scenario.robot.start.theta + 0.3 * std::sin(40 * t)});
  }
  size_t i = 0;
  long beams = 0;
  for (auto _ : state) {
    laser.scan(world, poses[i], scan);
    benchmark::DoNotOptimize(scan.ranges.data());
    beams += static_cast<long>(scan.ranges.size());
    i = (i + 1) % poses.size();
  }
  state.counters["beams_per_s"] =
      benchmark::Counter(static_cast<double>(beams), benchmark::Counter::kIsRate);
}

void driveField(benchmark::State& state, const std::string& name) {
  const Field f = loadField(name);
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  sim::keepFreedMemoryForReuse();  // as colav-sim, which runs drive after drive, does
  double simulated = 0.0;
  sim::RunReport last;
  for (auto _ : state) {
    last = sim::runScenario(f.scenario, f.params);
    simulated += last.time_s;
  }
  state.counters["x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["sim_s"] = last.time_s;
  state.counters["reached"] = last.outcome == sim::RunOutcome::kReached ? 1 : 0;
  state.counters["cycle_p50_us"] = last.cycle_us.p50;
}

/// The same drive, recorded (MCAP, every cycle flushed): side by side with BM_Sim/drive, what
/// recording costs.
void driveFieldRecorded(benchmark::State& state, const std::string& name) {
  const Field f = loadField(name);
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  sim::keepFreedMemoryForReuse();
  const fs::path file = fs::temp_directory_path() / ("colav_bench_" + name + ".mcap");
  double simulated = 0.0;
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    auto rec = sim::Recorder::create(file, f.scenario.name, "", "simulator");
    if (!rec) {
      state.SkipWithError(rec.error().message.c_str());
      return;
    }
    sim::RunHooks hooks;
    hooks.on_command = [r = rec.value().get()](const sim::CycleRecord& c) { r->cycle(c); };
    const sim::RunReport report = sim::runScenario(f.scenario, f.params, hooks);
    (void)rec.value()->close(&report);
    bytes = rec.value()->bytes();
    simulated += report.time_s;
  }
  fs::remove(file);
  state.counters["x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

/// One cycle of a drive, copied (a CycleRecord only refers to the drive's own).
struct CapturedCycle {
  sim::SensorFrame frame;
  core::Target target;
  core::StepResult result;
  core::Command sent;
  core::Params params;
  std::uint64_t params_version = 0;
  std::optional<core::Command> teleop_wanted;
};

/// Every cycle of `f`'s drive, copied.
std::vector<CapturedCycle> captureCycles(const Field& f) {
  std::vector<CapturedCycle> cycles;
  sim::RunHooks hooks;
  hooks.on_command = [&](const sim::CycleRecord& c) {
    cycles.push_back(
        {c.frame, c.target, c.result, c.sent, c.params, c.params_version, c.teleop_wanted});
  };
  (void)sim::runScenario(f.scenario, f.params, hooks);
  return cycles;
}

void recordCycles(benchmark::State& state, const std::string& name) {
  const Field f = loadField(name);
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  const std::vector<CapturedCycle> cycles = captureCycles(f);
  const fs::path file = fs::temp_directory_path() / ("colav_bench_record_" + name + ".mcap");
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    auto rec = sim::Recorder::create(file, f.scenario.name, "", "simulator");
    if (!rec) {
      state.SkipWithError(rec.error().message.c_str());
      return;
    }
    for (const CapturedCycle& c : cycles) {
      rec.value()->cycle(c.frame, c.target, c.result, c.sent, c.params, c.params_version,
                         c.teleop_wanted);
    }
    (void)rec.value()->close(nullptr);
    bytes = rec.value()->bytes();
  }
  fs::remove(file);
  const auto n = static_cast<double>(cycles.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(cycles.size()));
  state.counters["cycles"] = n;
  state.counters["bytes_per_cycle"] = static_cast<double>(bytes) / n;
  state.counters["us_per_cycle"] = benchmark::Counter(
      n * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// BM_Record/unchunked/barn_000: the same messages (Recorder's, through its tap) written the
/// way colav recorded before chunked MCAP: unchunked, uncompressed, unindexed (io::McapWriter),
/// flushed every cycle. Beside BM_Record/barn_000, what chunks and zstd cost and save.
void recordCyclesUnchunked(benchmark::State& state, const std::string& name) {
  const Field f = loadField(name);
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  const std::vector<CapturedCycle> cycles = captureCycles(f);
  const fs::path file =
      fs::temp_directory_path() / ("colav_bench_record_unchunked_" + name + ".mcap");
  std::uint64_t bytes = 0;
  for (auto _ : state) {
    auto w = io::McapWriter::create(file, "colav bench");
    if (!w) {
      state.SkipWithError(w.error().message.c_str());
      return;
    }
    io::McapWriter* out = w.value().get();
    std::vector<std::uint16_t> ids;  // the recorder's channel id -> the writer's
    struct Early {
      std::uint16_t channel;
      std::uint64_t t;
      std::string data;
    };
    std::vector<Early> early;  // what the recorder writes before its channels are known here
    auto rec =
        sim::Recorder::create({}, f.scenario.name, "", "simulator",
                              [&](std::uint16_t channel, std::uint64_t t, const std::string& data) {
                                if (channel < ids.size() && ids[channel] != 0) {
                                  out->write(ids[channel], t, data);
                                } else {
                                  early.push_back({channel, t, data});
                                }
                              });
    if (!rec) {
      state.SkipWithError(rec.error().message.c_str());
      return;
    }
    for (const sim::RecordedChannel& c : rec.value()->channels()) {
      if (ids.size() <= c.id) ids.resize(c.id + 1u, 0);
      ids[c.id] = out->addChannel(out->addSchema(c.schema_name, c.schema), c.topic);
    }
    for (const Early& e : early) out->write(ids[e.channel], e.t, e.data);
    for (const CapturedCycle& c : cycles) {
      rec.value()->cycle(c.frame, c.target, c.result, c.sent, c.params, c.params_version,
                         c.teleop_wanted);
      out->flush();
    }
    (void)rec.value()->close(nullptr);
    (void)out->close();
    bytes = out->bytesWritten();
  }
  fs::remove(file);
  const auto n = static_cast<double>(cycles.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(cycles.size()));
  state.counters["cycles"] = n;
  state.counters["bytes_per_cycle"] = static_cast<double>(bytes) / n;
  state.counters["us_per_cycle"] = benchmark::Counter(
      n * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

void registerSimBenchmarks() {
  benchmark::RegisterBenchmark("BM_Record/barn_000",
                               [](benchmark::State& s) { recordCycles(s, "barn_000"); })
      ->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_Record/unchunked/barn_000",
                               [](benchmark::State& s) { recordCyclesUnchunked(s, "barn_000"); })
      ->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()
      ->UseRealTime();
  benchmark::RegisterBenchmark("BM_Sim/drive_recorded/barn_000",
                               [](benchmark::State& s) { driveFieldRecorded(s, "barn_000"); })
      ->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()
      ->UseRealTime();
  for (const char* field : {"barn_000", "barn_150", "barn_294"}) {
    benchmark::RegisterBenchmark((std::string("BM_Sim/scan/") + field).c_str(),
                                 [f = std::string(field)](benchmark::State& s) { scanField(s, f); })
        ->Unit(benchmark::kMicrosecond);
  }
  for (const char* field : {"barn_000", "barn_150", "barn_294"}) {
    benchmark::RegisterBenchmark(
        (std::string("BM_Sim/drive/") + field).c_str(),
        [f = std::string(field)](benchmark::State& s) { driveField(s, f); })
        ->Unit(benchmark::kMillisecond)
        ->MeasureProcessCPUTime()
        ->UseRealTime();
  }
}

}  // namespace colav::bench
