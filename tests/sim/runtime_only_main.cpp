// colav_runtime_only: a program on colav_runtime alone, without the simulator (no Bullet). A
// CARMEN log's first cycles (imported as a recording) drive the planner through a DriveSession
// on a ReplayRobot, judged from odometry as a real robot's drive is; the drive is recorded, read
// back and re-planned, which must give the recorded commands bit for bit. The test
// runtime.links_without_bullet links it, checks that no Bullet is in it, and runs it.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "colav/sim/recording.hpp"
#include "colav/sim/replan.hpp"
#include "colav/sim/replay_robot.hpp"
#include "colav/sim/runner.hpp"

int main(int argc, char** argv) {
  using namespace colav::sim;
  if (argc != 4) {
    std::cerr << "usage: colav_runtime_only CARMEN_LOG OUT.mcap CYCLES\n";
    return 2;
  }
  auto imported = importCarmen(argv[1]);
  if (!imported) {
    std::cerr << imported.error().message << "\n";
    return 2;
  }
  const int cycles = std::stoi(argv[3]);
  if (cycles > 0 && static_cast<int>(imported->cycles.size()) > cycles) {
    imported->cycles.resize(static_cast<size_t>(cycles));
  }
  const auto log = std::make_shared<const Recording>(std::move(imported.value()));
  const Scenario scenario = replayScenario(*log);
  const colav::core::Params params = log->params.empty() ? scenario.params : log->params.front();

  const std::filesystem::path out = argv[2];
  auto recorder = Recorder::create(out, scenario.name, "", "replay");
  if (!recorder) {
    std::cerr << recorder.error().message << "\n";
    return 2;
  }
  RunHooks hooks;
  hooks.on_command = [r = recorder.value().get()](const CycleRecord& c) { r->cycle(c); };
  DriveSession drive(scenario, std::make_unique<ReplayRobot>(log, "replay"), params, hooks);
  while (drive.cycle()) {
  }
  const RunReport report = drive.report();
  if (colav::Status st = recorder.value()->close(&report); !st) {
    std::cerr << st.error().message << "\n";
    return 2;
  }

  auto recorded = readRecording(out);
  if (!recorded) {
    std::cerr << recorded.error().message << "\n";
    return 2;
  }
  const ReplanSummary s = replan(recorded.value(), std::nullopt).summary;
  std::printf("drove %d cycles (%s, ground truth %s); replanned %d of %d identical\n",
              report.cycles, std::string(toString(report.outcome)).c_str(),
              drive.groundTruth() != nullptr ? "yes" : "no", s.identical, s.cycles);
  return report.cycles > 0 && s.cycles == report.cycles && s.identical == s.cycles ? 0 : 1;
}
