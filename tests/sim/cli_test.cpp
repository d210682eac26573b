// colav-sim run and batch, end to end: exit codes, reports, traces, sweeps, shards, the
// scenario suite and the BARN fields.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "colav/sim/recording.hpp"
#include "fixtures/background_program.hpp"
#include "fixtures/run_program.hpp"
#include "fixtures/shared_data.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

test::ProgramRun sim(const std::string& args, bool stderr_too = true) {
  return test::runProgram(COLAV_SIM_EXE, args, stderr_too);
}

/// A fresh folder for this test in this process (two test runs at once must not share one).
fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() /
                       ("colav_cli_" + std::to_string(getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<nlohmann::json> readLines(const fs::path& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

std::string files(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += shellQuoted(p.string()) + " ";
  return s;
}

std::vector<fs::path> yamlIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

const fs::path kSuite = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

fs::path writeFile(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

constexpr const char* kShortDrive = R"(version: 1
name: short
duration_s: 10
robot: {start: {x: 0, y: 0, yaw: 0}}
goal: {x: 2.0, y: 0.5, tolerance: 0.2}
)";

TEST(ColavSimRun, WritesTheReportAndATraceOfEveryStep) {
  const fs::path dir = tempDir();
  const fs::path scen = writeFile(dir / "short.yaml", kShortDrive);
  const auto run = sim("run " + shellQuoted(scen.string()) + " --report " +
                       shellQuoted((dir / "r.json").string()) + " --trace " +
                       shellQuoted((dir / "t.csv").string()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto lines = readLines(dir / "r.json");
  ASSERT_EQ(lines.size(), 1u);
  const auto& r = lines[0];
  for (const char* key : {"scenario", "outcome", "reached_goal", "collided", "time_s",
                          "path_length_m", "min_clearance_m", "cycles", "cycle_us", "replans",
                          "escapes"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  EXPECT_EQ(r["scenario"], "short");
  EXPECT_EQ(r["outcome"], "reached");
  for (const char* key : {"p50", "p95", "p99", "max"}) EXPECT_TRUE(r["cycle_us"].contains(key));

  // The trace: a header, then t,x,y,yaw,v,omega every 10 ms from 0 to the end of the drive.
  std::ifstream trace(dir / "t.csv");
  std::string line;
  ASSERT_TRUE(std::getline(trace, line));
  EXPECT_EQ(line, "t,x,y,yaw,v,omega");
  int rows = 0;
  double t = -1, x = 0, y = 0;
  while (std::getline(trace, line)) {
    std::istringstream ls(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 6u) << line;
    EXPECT_NEAR(v[0], rows * 0.01, 1e-9);
    t = v[0];
    x = v[1];
    y = v[2];
    ++rows;
  }
  EXPECT_NEAR(t, r["time_s"].get<double>(), 1e-9);
  EXPECT_LE(std::hypot(x - 2.0, y - 0.5), 0.2);  // it ended inside the goal's tolerance
}

TEST(ColavSimRun, ExitCodesSayMetNotMetAndBadInput) {
  const fs::path dir = tempDir();
  std::string text = kShortDrive;
  text.replace(text.find("duration_s: 10"), 14, "duration_s: 0.5");
  const fs::path too_short = writeFile(dir / "too_short.yaml", text);
  const auto timeout = sim("run " + shellQuoted(too_short.string()));
  EXPECT_EQ(timeout.exit_code, 1) << timeout.out;
  EXPECT_NE(timeout.out.find("timeout"), std::string::npos) << timeout.out;

  const fs::path bad = writeFile(dir / "bad.yaml", "version: 1\nrobot: {start: {x: 0, y: 0}}\n"
                                                   "goal: {x: 1, y: 0}\nlaser: {beams: many}\n");
  const auto malformed = sim("run " + shellQuoted(bad.string()));
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_NE(malformed.out.find("bad.yaml:4"), std::string::npos) << malformed.out;
  EXPECT_NE(malformed.out.find("laser.beams"), std::string::npos) << malformed.out;

  const fs::path good = writeFile(dir / "short.yaml", kShortDrive);
  const auto unknown = sim("run " + shellQuoted(good.string()) + " --set l_secc=0.1");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("l_secc"), std::string::npos) << unknown.out;
  const auto faster = sim("run " + shellQuoted(good.string()) + " --set max_v=3");
  EXPECT_EQ(faster.exit_code, 2);
  EXPECT_NE(faster.out.find("max_v"), std::string::npos) << faster.out;
}

TEST(ColavSimBatch, EveryScenarioOfTheSuiteMeetsItsExpectationWithoutACollision) {
  const fs::path dir = tempDir();
  const auto scenarios = yamlIn(kSuite);
  ASSERT_GE(scenarios.size(), 15u);
  const auto run = sim("batch " + files(scenarios) + " --jobs 2 --report " +
                       shellQuoted((dir / "suite.jsonl").string()));
  EXPECT_EQ(run.exit_code, 0) << run.out;
  const auto lines = readLines(dir / "suite.jsonl");
  ASSERT_EQ(lines.size(), scenarios.size());
  std::set<std::string> names;
  for (const auto& r : lines) {
    names.insert(r["scenario"].get<std::string>());
    EXPECT_TRUE(r["met_expectation"].get<bool>()) << r.dump();
    EXPECT_FALSE(r["collided"].get<bool>()) << r.dump();
  }
  EXPECT_EQ(names.size(), scenarios.size());  // every file names a scenario of its own
}

TEST(ColavSimBatch, TheSummaryCountsCollisionsOfTheRobotsFaultApartFromBeingHitStanding) {
  const fs::path dir = tempDir();
  // A robot that can barely start (0.1 m/s^2): a walker at 2 m/s runs into it at 0.2 s.
  const fs::path hit = writeFile(dir / "hit.yaml", R"(version: 1
name: hit
duration_s: 5
world:
  obstacles:
    - type: cylinder
      x: 0.9
      y: 0.0
      radius: 0.25
      motion: {waypoints: [[-3, 0]], speed: 2.0}
robot: {max_acc_v: 0.1, max_acc_omega: 0.1, start: {x: 0, y: 0, yaw: 0}}
goal: {x: 5.0, y: 0.0}
)");
  // The robot at speed when a box appears across its way, where it drives: a collision of the
  // robot's fault by the rule (it moved faster than 0.05 m/s), whatever the planner predicts.
  const fs::path fault = writeFile(dir / "fault.yaml", R"(version: 1
name: fault
duration_s: 6
world:
  obstacles:
    - {type: box, x: 5.0, y: 0.0, size_x: 8.0, size_y: 0.6, appear_at_s: 2.0}
robot: {start: {x: 0, y: 0, yaw: 0}}
goal: {x: 10.0, y: 0.0}
)");
  const auto run = sim("batch " + files({hit, fault}) + " --jobs 2 --report " +
                       shellQuoted((dir / "r.jsonl").string()));
  EXPECT_EQ(run.exit_code, 1) << run.out;
  EXPECT_NE(run.out.find(" fault    hit  t/out"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("not at fault: the robot stood (0.0"), std::string::npos) << run.out;
  std::map<std::string, nlohmann::json> by;
  for (const auto& r : readLines(dir / "r.jsonl")) by[r["scenario"].get<std::string>()] = r;
  ASSERT_EQ(by.size(), 2u);
  const auto& h = by["hit"];
  EXPECT_TRUE(h["collided"].get<bool>());
  EXPECT_FALSE(h["at_fault_collision"].get<bool>());
  EXPECT_TRUE(h["collision"]["obstacle_moving"].get<bool>());
  EXPECT_LE(h["collision"]["robot_speed_mps"].get<double>(), 0.05);
  EXPECT_NE(h["collision"]["obstacle"].get<std::string>().find("hit.yaml:6"), std::string::npos);
  const auto& f = by["fault"];
  ASSERT_TRUE(f.contains("collision")) << f.dump();
  EXPECT_TRUE(f["collided"].get<bool>());
  EXPECT_TRUE(f["at_fault_collision"].get<bool>());
  EXPECT_GT(f["collision"]["robot_speed_mps"].get<double>(), 0.5);
  // One of each in the summary's row: fault 1, hit 1.
  const size_t row = run.out.find("(as given)");
  ASSERT_NE(row, std::string::npos) << run.out;
  std::istringstream cells(run.out.substr(row + 10));
  std::string runs, success, met, at_fault, hit_standing;
  cells >> runs >> success >> met >> at_fault >> hit_standing;
  EXPECT_EQ(runs, "2");
  EXPECT_EQ(met, "0");
  EXPECT_EQ(at_fault, "1");
  EXPECT_EQ(hit_standing, "1");
}

TEST(ColavSimBatch, SweepsGiveOneRowPerParameterSetAndShardsSplitTheRuns) {
  const fs::path dir = tempDir();
  const std::vector<fs::path> two = {kSuite / "empty_room.yaml", kSuite / "doorway.yaml"};
  const auto swept = sim("batch " + files(two) + " --set l_sec=0.04,0.06 --set k_v=0.5 --report " +
                         shellQuoted((dir / "sweep.jsonl").string()));
  EXPECT_EQ(swept.exit_code, 0) << swept.out;
  EXPECT_NE(swept.out.find("l_sec=0.04 k_v=0.5"), std::string::npos) << swept.out;
  EXPECT_NE(swept.out.find("l_sec=0.06 k_v=0.5"), std::string::npos) << swept.out;
  const auto lines = readLines(dir / "sweep.jsonl");
  ASSERT_EQ(lines.size(), 4u);
  std::multiset<std::string> sets;
  for (const auto& r : lines) sets.insert(r["params"][0].get<std::string>());
  EXPECT_EQ(sets.count("l_sec=0.04"), 2u);
  EXPECT_EQ(sets.count("l_sec=0.06"), 2u);

  // Two shards together run each of the four runs once; results do not depend on --jobs.
  std::multiset<std::string> runs;
  for (const char* shard : {"0/2", "1/2"}) {
    const fs::path out = dir / ("shard" + std::string(1, shard[0]) + ".jsonl");
    const auto r = sim("batch " + files(two) + " --set l_sec=0.04,0.06 --jobs 1 --shard " +
                       shard + " --report " + shellQuoted(out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.out;
    for (const auto& l : readLines(out)) {
      runs.insert(l["scenario"].get<std::string>() + " " + l["params"][0].get<std::string>() +
                  " " + std::to_string(l["time_s"].get<double>()));
    }
  }
  std::multiset<std::string> all;
  for (const auto& l : lines) {
    all.insert(l["scenario"].get<std::string>() + " " + l["params"][0].get<std::string>() + " " +
               std::to_string(l["time_s"].get<double>()));
  }
  EXPECT_EQ(runs, all);
  EXPECT_EQ(sim("batch " + files(two) + " --shard 2/2").exit_code, 2);
}

TEST(ColavSimBatch, ABadFileStopsTheBatchBeforeAnythingRuns) {
  const fs::path dir = tempDir();
  const fs::path bad = writeFile(dir / "broken.yaml", "version: 1\ngoal: {x: 1, y: 0}\n");
  const auto run = sim("batch " + shellQuoted((kSuite / "empty_room.yaml").string()) + " " +
                       shellQuoted(bad.string()) + " --report " +
                       shellQuoted((dir / "r.jsonl").string()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("broken.yaml"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("robot"), std::string::npos) << run.out;  // what is missing
  EXPECT_TRUE(readLines(dir / "r.jsonl").empty());
}

TEST(ColavSimBarn, FiftyFieldsAtLeastNinetyPercentAndNoCollision) {
  COLAV_REQUIRE_SHARED_DATA(bench);
  const fs::path dir = tempDir();
  const auto fields = yamlIn(bench / "barn");
  ASSERT_EQ(fields.size(), 50u);
  const fs::path params = fs::path(COLAV_SOURCE_DIR) / "resources" / "params" / "barn.yaml";
  const auto run = sim("batch " + files(fields) + " --jobs 2 --params " +
                       shellQuoted(params.string()) + " --report " +
                       shellQuoted((dir / "barn.jsonl").string()));
  const auto lines = readLines(dir / "barn.jsonl");
  ASSERT_EQ(lines.size(), 50u) << run.out;
  int reached = 0, collisions = 0;
  double score = 0, score22 = 0;
  for (const auto& r : lines) {
    reached += r["outcome"] == "reached" ? 1 : 0;
    collisions += r["collided"].get<bool>() ? 1 : 0;
    ASSERT_TRUE(r.contains("barn_score")) << r.dump();  // path_lengths.txt was found
    score += r["barn_score"].get<double>();
    score22 += r["barn_score_2022"].get<double>();
  }
  RecordProperty("success", reached);
  RecordProperty("barn_score", std::to_string(score / 50));
  RecordProperty("barn_score_2022", std::to_string(score22 / 50));
  std::printf("BARN: %d/50 reached, %d collisions, score %.4f (2022 scale %.4f)\n", reached,
              collisions, score / 50, score22 / 50);
  EXPECT_EQ(collisions, 0);
  EXPECT_GE(reached, 45) << run.out;
}

}  // namespace
}  // namespace colav::sim

namespace colav::sim {
namespace {

TEST(ColavSimReplan, RecordsARunAndReplansItAsRecordedOrWithOtherParameters) {
  const fs::path dir = tempDir();
  const fs::path log = dir / "drive.mcap", report = dir / "replan.json", csv = dir / "replan.csv";
  auto run = sim("run " + shellQuoted((kSuite / "doorway.yaml").string()) + " --record " +
                 shellQuoted(log.string()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  run = sim("replan " + shellQuoted(log.string()) + " --recorded-params --report " +
            shellQuoted(report.string()) + " --csv " + shellQuoted(csv.string()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto r = readLines(report);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_GT(r[0]["cycles"].get<int>(), 50);
  EXPECT_EQ(r[0]["identical"], r[0]["cycles"]);
  EXPECT_EQ(r[0]["params"], "recorded");
  std::ifstream in(csv);
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, r[0]["cycles"].get<int>() + 1);  // a header and a row a cycle
  run = sim("replan " + shellQuoted(log.string()) + " --set l_sec=0.2 --report -");
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto other = nlohmann::json::parse(run.out);
  EXPECT_LT(other["identical"].get<int>(), other["cycles"].get<int>());
  EXPECT_FALSE(other["changed_most"].empty());
  // The recording's own numbers, a row a cycle: the commands as the report of the replan says.
  run = sim("export " + shellQuoted(log.string()) + " --csv -", false);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream rows_in(run.out);
  std::string head, first;
  std::getline(rows_in, head);
  std::getline(rows_in, first);
  EXPECT_TRUE(head.starts_with("t,x,y,theta,v,vy,omega,cmd_v,")) << head;
  int exported = 2;
  for (std::string l; std::getline(rows_in, l);) ++exported;
  EXPECT_EQ(exported, rows);
  const auto cell = [](const std::string& row, int k) {
    std::istringstream cells(row);
    std::string c;
    for (int i = 0; i <= k; ++i) std::getline(cells, c, ',');
    return c;
  };
  EXPECT_DOUBLE_EQ(std::stod(cell(first, 10)), r[0]["per_cycle"][0]["recorded"]["v"].get<double>());
  run = sim("replan " + shellQuoted(log.string()) + " --recorded-params --set l_sec=0.2");
  EXPECT_EQ(run.exit_code, 2);
  const fs::path junk = writeFile(dir / "junk.log", "FLASER not a number\n");
  run = sim("replan " + shellQuoted(junk.string()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("junk.log"), std::string::npos) << run.out;
}

/// colav-robot serving `scenario` on a free port; the port it printed, or 0.
int startRobot(test::BackgroundProgram& robot) {
  const auto line = robot.readLine(10.0);
  if (!line || !line->starts_with("port ")) return 0;
  return std::stoi(line->substr(5));
}

TEST(ColavRobot, TheRunnerDrivesItOverUdpToTheGoalWithoutAndWithAKey) {
  const fs::path dir = tempDir();
  const fs::path scenario = kSuite / "empty_room.yaml";
  const fs::path key = writeFile(dir / "robot.key", "correct horse battery staple\n");
  for (const bool keyed : {false, true}) {
    std::vector<std::string> args = {scenario.string(), "--port", "0", "--log"};
    if (keyed) args.insert(args.end(), {"--key", key.string()});
    test::BackgroundProgram robot(COLAV_ROBOT_EXE, args);
    ASSERT_TRUE(robot.started());
    const int port = startRobot(robot);
    ASSERT_GT(port, 0);
    const fs::path report = dir / (keyed ? "keyed.json" : "open.json");
    const auto run = sim("run " + shellQuoted(scenario.string()) + " --robot udp://127.0.0.1:" +
                         std::to_string(port) +
                         (keyed ? " --key " + shellQuoted(key.string()) : std::string()) +
                         " --report " + shellQuoted(report.string()));
    EXPECT_EQ(run.exit_code, 0) << run.out;
    // Without a key the operator side says that anyone can drive; with one it does not.
    EXPECT_EQ(run.out.find("not authenticated") != std::string::npos, !keyed) << run.out;
    const auto r = readLines(report);
    ASSERT_EQ(r.size(), 1u) << run.out;
    EXPECT_EQ(r[0]["outcome"], "reached") << run.out;
    EXPECT_FALSE(r[0]["collided"].get<bool>());
    EXPECT_TRUE(r[0]["ground_truth"].get<bool>());  // the robot's own simulator judged
    EXPECT_GT(r[0]["min_clearance_m"].get<double>(), 0.0);
    // In real time, not faster.
    EXPECT_GT(r[0]["wall_time_s"].get<double>(), 0.8 * r[0]["time_s"].get<double>());
    // The robot's log: the operator came, drove, and handed control back at the end.
    std::string log;
    while (auto line = robot.readLine(1.0)) log += *line + "\n";
    EXPECT_NE(log.find(keyed ? "connected (authenticated)" : "connected"), std::string::npos)
        << log;
    EXPECT_NE(log.find("-> driven"), std::string::npos) << log;
    EXPECT_NE(log.find("driven -> idle"), std::string::npos) << log;
    EXPECT_EQ(robot.stop(), 0);
  }
}

TEST(ColavRobot, ARunnerKilledMidDriveLeavesARecordingThatStillReads) {
  const fs::path dir = tempDir();
  const fs::path scenario = kSuite / "long_hallway.yaml", log = dir / "killed.mcap";
  test::BackgroundProgram robot(COLAV_ROBOT_EXE, {scenario.string(), "--port", "0"});
  const int port = startRobot(robot);
  ASSERT_GT(port, 0);
  test::BackgroundProgram runner(COLAV_SIM_EXE, {"run", scenario.string(), "--robot",
                                                 "udp://127.0.0.1:" + std::to_string(port),
                                                 "--record", log.string()});
  ASSERT_TRUE(runner.started());
  const auto moved = [](const Recording& r) {
    return r.cycles.empty() ? 0.0 : r.cycles.back().frame.pose.x - r.cycles.front().frame.pose.x;
  };
  // Killed once the real-time drive is under way, as the recording read so far shows it (polled:
  // how soon a drive gets going depends on the machine, and on a sanitizer's build).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool under_way = false;
  while (!under_way && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto partial = readRecording(log);
    under_way = partial.ok() && partial->cycles.size() >= 10 && moved(partial.value()) > 0.5;
  }
  runner.stop(SIGKILL);
  ASSERT_TRUE(under_way) << "the drive did not get under way in 30 s";
  auto rec = readRecording(log);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_FALSE(rec->complete);  // no footer: it was killed
  EXPECT_GE(rec->cycles.size(), 10u) << rec->problem;
  EXPECT_GT(moved(rec.value()), 0.5);  // the recorded drive went somewhere, and all of it reads
  robot.stop();
}

TEST(ColavRobot, WithoutAKeyItListensOnLoopbackAndSaysWhatAnOpenLinkMeans) {
  const fs::path scenario = kSuite / "empty_room.yaml";
  // An address that is not this machine's cannot be bound: a clear error, exit 2.
  auto run = test::runProgram(COLAV_ROBOT_EXE, shellQuoted(scenario.string()) +
                                                   " --port 0 --bind 203.0.113.7", true);
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("cannot bind UDP 203.0.113.7"), std::string::npos) << run.out;
  // Unkeyed: loopback only, and the warning names what an open link lets anyone do.
  run = test::runProgram("timeout", "-s TERM 1 " + shellQuoted(COLAV_ROBOT_EXE) + " " +
                                        shellQuoted(scenario.string()) + " --port 0", true);
  for (const char* word : {"eavesdropping", "hijack", "lockout", "loopback"}) {
    EXPECT_NE(run.out.find(word), std::string::npos) << word << " in: " << run.out;
  }
  // --bind takes an address of the machine: IPv6's loopback, reached as [::1].
  test::BackgroundProgram robot(COLAV_ROBOT_EXE,
                                {scenario.string(), "--port", "0", "--bind", "::1"});
  const int port = startRobot(robot);
  ASSERT_GT(port, 0);
  run = sim("run " + shellQuoted(scenario.string()) + " --robot udp://[::1]:" +
            std::to_string(port) + " -q");
  EXPECT_EQ(run.exit_code, 0) << run.out;  // it connected and drove to the goal
  EXPECT_EQ(robot.stop(), 0);
}

TEST(ColavRobot, AWrongKeyOrAnAbsentRobotIsAClearError) {
  const fs::path dir = tempDir();
  const fs::path scenario = kSuite / "empty_room.yaml";
  const fs::path key = writeFile(dir / "robot.key", "correct horse battery staple\n");
  const fs::path wrong = writeFile(dir / "wrong.key", "incorrect horse battery staple\n");
  const fs::path shorty = writeFile(dir / "short.key", "abc\n");
  test::BackgroundProgram robot(COLAV_ROBOT_EXE, {scenario.string(), "--port", "0", "--key",
                                                  key.string()});
  const int port = startRobot(robot);
  ASSERT_GT(port, 0);
  const std::string at = " --robot udp://127.0.0.1:" + std::to_string(port);
  auto run =
      sim("run " + shellQuoted(scenario.string()) + at + " --key " + shellQuoted(wrong.string()));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("no heartbeat from robot 1"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("key"), std::string::npos) << run.out;
  run =
      sim("run " + shellQuoted(scenario.string()) + at + " --key " + shellQuoted(shorty.string()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("short.key: a key needs at least 16 bytes"), std::string::npos) << run.out;
  run = sim("run " + shellQuoted(scenario.string()) + " --robot tcp://somewhere:1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("expected udp://HOST:PORT"), std::string::npos) << run.out;
  robot.stop();
  // Nobody there at all.
  run = sim("run " + shellQuoted(scenario.string()) + at);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("nothing heard"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace colav::sim
