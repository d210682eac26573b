// BM_Gui/render_frame/<scenario>: one frame of the studio's map view, every layer on, a full
// 200 x 200 grid with its ellipses, rendered offscreen into a 1200 x 800 image (the studio's
// budget: a frame at the display's rate, under 16 ms, with room to spare).
// BM_Gui/long_drive/office/<minutes>: the whole studio window, offscreen, recording, driving the
// office there and back as fast as the machine allows for that many simulated minutes; its
// counters are the resident memory (MB) after 1, 10, 30 and 60 simulated minutes and the peak,
// which stay flat after the first minute (rss_mb_growth_after_1min, the end's less the first
// minute's, within 5 MB), malloc's bytes in use at the same times (heap_mb_*: RSS growing
// without them is not the program's), and how many legs ended short of their goal.
// COLAV_BENCH_RSS_LOG=FILE logs every simulated minute (RSS, heap in use and free, anonymous and
// file pages, threads).
#include <benchmark/benchmark.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QImage>
#include <QPainter>
#include <QThread>

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "bench_registry.hpp"
#include "colav/sim/resources.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "main_window.hpp"
#include "map_view.hpp"
#include "sim_controller.hpp"

namespace colav::bench {
namespace {

QApplication& application() {
  static int argc = 1;
  static char name[] = "colav-bench";
  static char* argv[] = {name, nullptr};
  // Never destroyed: at exit, after the studio's window has lived, ~QApplication would run
  // among the static destructors after Qt's own (and crash in ~QInputDevice).
  static QApplication* app = [] {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    return new QApplication(argc, argv);
  }();
  return *app;
}

void renderFrame(benchmark::State& state, const std::string& scenario_name, double run_s) {
  application();
  auto scenario = sim::loadScenario(
      sim::resourceFile(std::filesystem::path("scenarios") / (scenario_name + ".yaml")));
  if (!scenario) {
    state.SkipWithError(scenario.error().message.c_str());
    return;
  }
  gui::SimController controller;
  gui::SnapshotPtr snapshot;
  QObject::connect(&controller, &gui::SimController::snapshotReady,
                   [&snapshot](gui::SnapshotPtr s) { snapshot = std::move(s); });
  controller.load(scenario.value(), scenario->params);
  controller.runFor(run_s);
  if (!snapshot || !snapshot->has_cycle) {
    state.SkipWithError("no snapshot");
    return;
  }
  gui::MapView view;
  view.resize(1200, 800);
  view.setSnapshot(snapshot);
  view.fitToWorld();
  // COLAV_BENCH_LAYERS_OFF=grid,laser,...: the frame without those layers (to see what costs).
  for (const QString& key :
       qEnvironmentVariable("COLAV_BENCH_LAYERS_OFF").split(',', Qt::SkipEmptyParts)) {
    for (const auto& info : gui::layerInfos()) {
      if (key == QLatin1String(info.key)) view.setLayerVisible(info.layer, false);
    }
  }
  QImage image(1200, 800, QImage::Format_ARGB32_Premultiplied);
  for (auto _ : state) {
    QPainter painter(&image);
    view.render(painter, image.size());
    painter.end();
    benchmark::DoNotOptimize(image.constBits());
  }
  state.counters["ellipses"] = static_cast<double>(snapshot->diagnostics.ellipses.size());
  state.counters["hits"] = static_cast<double>(snapshot->hits.size());
}

/// This process's resident memory now and at its peak, in MB.
double residentMb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}
/// The heap's bytes in use (every arena's, and the blocks mapped on their own), in MB: RSS that
/// grows without them grows outside malloc's books (or in its free lists: fragmentation).
double heapInUseMb() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / 1e6;
}
/// What the resident memory is made of, for the log: anonymous (heap, stacks, images) and file
/// pages (code, fonts), and malloc's free bytes kept in its arenas, in MB.
std::string memoryBreakdown() {
  std::ifstream rollup("/proc/self/smaps_rollup");
  std::string key;
  double rss_kb = 0.0, anon_kb = 0.0, value = 0.0;
  while (rollup >> key) {
    if (key == "Rss:" && rollup >> value) rss_kb = value;
    if (key == "Anonymous:" && rollup >> value) anon_kb = value;
  }
  const struct mallinfo2 m = mallinfo2();
  return std::to_string(anon_kb / 1e3) + ' ' + std::to_string((rss_kb - anon_kb) / 1e3) + ' ' +
         std::to_string(static_cast<double>(m.fordblks) / 1e6) + ' ' +
         std::to_string(static_cast<double>(m.arena + m.hblkhd) / 1e6);
}
double peakResidentMb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  double kb = 0.0;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> kb;
      return kb / 1e3;
    }
  }
  return 0.0;
}

void longDrive(benchmark::State& state, double minutes) {
  application();
  // COLAV_BENCH_DRIVE_MIN=M: a drive of M simulated minutes instead (a quick look).
  if (const double m = qEnvironmentVariable("COLAV_BENCH_DRIVE_MIN").toDouble(); m > 0) minutes = m;
  const std::filesystem::path office = sim::resourceFile("scenarios/office.yaml");
  auto scenario = sim::loadScenario(office);
  if (!scenario) {
    state.SkipWithError(scenario.error().message.c_str());
    return;
  }
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("colav-bench-drive-" + std::to_string(getpid()));
  for (auto _ : state) {
    gui::MainWindow window(nullptr, false);
    window.setRecording(folder);
    window.resize(1400, 900);
    window.show();
    if (Status st = window.open({office, {}, {}}); !st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    // As a person would: the speed box to "as fast as possible", then Play.
    for (auto* box : window.findChildren<QComboBox*>()) {
      const int i = box->findData(gui::SimController::kAsFastAsPossible);
      if (i >= 0 && box->itemText(i).contains("fast")) box->setCurrentIndex(i);
    }
    window.playAction()->trigger();
    // The goal's room and the corridor's west end, in turn.
    const core::Vec2 there = scenario->goal.position, back(1.0, 1.0);
    int ends = 0;
    bool to_there = true;
    int next_minute = 1;
    // COLAV_BENCH_RSS_LOG=FILE: every simulated minute's RSS and heap in use, a line each.
    std::ofstream log;
    if (const QString file = qEnvironmentVariable("COLAV_BENCH_RSS_LOG"); !file.isEmpty()) {
      log.open(file.toStdString());
      log << "minute rss_mb heap_in_use_mb wall_s anon_mb file_mb heap_free_mb heap_mb threads\n";
    }
    const auto started = std::chrono::steady_clock::now();
    while (window.latest() && window.latest()->t_s < 60.0 * minutes) {
      QApplication::processEvents(QEventLoop::AllEvents, 20);
      QThread::msleep(1);
      const gui::SnapshotPtr s = window.latest();
      if (s->t_s >= 60.0 * next_minute) {
        for (const int m : {1, 10, 30, 60}) {
          if (m != next_minute) continue;
          state.counters["rss_mb_" + std::to_string(m) + "min"] = residentMb();
          state.counters["heap_mb_" + std::to_string(m) + "min"] = heapInUseMb();
        }
        if (log) {
          const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - started;
          log << next_minute << ' ' << residentMb() << ' ' << heapInUseMb() << ' ' << wall.count()
              << ' ' << memoryBreakdown() << ' '
              << std::distance(std::filesystem::directory_iterator("/proc/self/task"),
                               std::filesystem::directory_iterator())
              << std::endl;
        }
        ++next_minute;
      }
      if (s->ended) {
        // Reached (or stuck, which a new goal drives on from): the other end next.
        ends += s->report.outcome == sim::RunOutcome::kReached ? 0 : 1;
        to_there = !to_there;
        const core::Vec2 g = to_there ? there : back;
        window.setGoal(g.x(), g.y(), std::nullopt);  // drives on from where the robot stands
      }
    }
    state.counters["rss_mb_end"] = residentMb();
    // The criterion: flat after the first minute, within 5 MB of it at the end.
    if (state.counters.count("rss_mb_1min") != 0) {
      state.counters["rss_mb_growth_after_1min"] =
          state.counters["rss_mb_end"] - state.counters["rss_mb_1min"];
    }
    state.counters["not_reached"] = ends;
    state.counters["simulated_min"] = window.latest() ? window.latest()->t_s / 60.0 : 0.0;
  }
  state.counters["rss_mb_peak"] = peakResidentMb();
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
}

}  // namespace

void registerGuiBenchmarks() {
  benchmark::RegisterBenchmark("BM_Gui/render_frame/office",
                               [](benchmark::State& s) { renderFrame(s, "office", 6.0); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Gui/render_frame/forest",
                               [](benchmark::State& s) { renderFrame(s, "forest", 4.0); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Gui/long_drive/office/60",
                               [](benchmark::State& s) { longDrive(s, 60.0); })
      ->Iterations(1)
      ->Unit(benchmark::kSecond);
}

}  // namespace colav::bench
