// BM_Gui/render_frame/<scenario>: one frame of the studio's map view, every layer on, a full
// 200 x 200 grid with its ellipses, rendered offscreen into a 1200 x 800 image (the studio's
// budget: well under 33 ms a frame).
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QImage>
#include <QPainter>

#include <filesystem>
#include <memory>
#include <string>

#include "bench_registry.hpp"
#include "colav/sim/resources.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/scenario.hpp"
#include "map_view.hpp"
#include "sim_controller.hpp"

namespace colav::bench {
namespace {

QApplication& application() {
  static int argc = 1;
  static char name[] = "colav-bench";
  static char* argv[] = {name, nullptr};
  static std::unique_ptr<QApplication> app = [] {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    return std::make_unique<QApplication>(argc, argv);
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

}  // namespace

void registerGuiBenchmarks() {
  benchmark::RegisterBenchmark("BM_Gui/render_frame/office",
                               [](benchmark::State& s) { renderFrame(s, "office", 6.0); })
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Gui/render_frame/forest",
                               [](benchmark::State& s) { renderFrame(s, "forest", 4.0); })
      ->Unit(benchmark::kMillisecond);
}

}  // namespace colav::bench
