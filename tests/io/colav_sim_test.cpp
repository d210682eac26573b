// Runs the built colav-sim binary (its path comes from CMake as COLAV_SIM_EXE).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "colav/io/params_file.hpp"
#include "fixtures/run_program.hpp"
#include "fixtures/shared_data.hpp"

#ifdef COLAV_SIM_EXE
#include <nlohmann/json.hpp>

#include "colav/core/version.hpp"
#endif

namespace colav::io {
namespace {

namespace fs = std::filesystem;

using SimRun = test::ProgramRun;

/// Runs `colav-sim <args>`; `stderr_too` merges its stderr into the output.
SimRun runSim(const std::string& args, bool stderr_too) {
#ifdef COLAV_SIM_EXE
  return test::runProgram(COLAV_SIM_EXE, args, stderr_too);
#else
  (void)args;
  (void)stderr_too;
  return {};
#endif
}

#ifdef COLAV_SIM_EXE
#define COLAV_REQUIRE_SIM()
#else
#define COLAV_REQUIRE_SIM() GTEST_SKIP() << "colav-sim is not built (COLAV_BUILD_SIM=OFF)"
#endif

TEST(ColavSim, PrintsItsVersion) {
  COLAV_REQUIRE_SIM();
#ifdef COLAV_SIM_EXE
  const SimRun run = runSim("--version", false);
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.out, std::string("colav-sim ") + colav::kVersion + "\n");
  const SimRun help = runSim("--help", false);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("pathfind"), std::string::npos) << help.out;
#endif
}

TEST(ColavSim, PathfindOnArenaMatchesEveryOptimalLength) {
  COLAV_REQUIRE_SIM();
  COLAV_REQUIRE_SHARED_DATA(shared);
#ifdef COLAV_SIM_EXE
  const fs::path dir = shared / "movingai";
  const SimRun run = runSim("pathfind --map " + test::shellQuoted((dir / "arena.map").string()) +
                                " --scen " + test::shellQuoted((dir / "arena.map.scen").string()),
                            false);
  EXPECT_EQ(run.exit_code, 0) << run.out;
  ASSERT_FALSE(run.out.empty());
  EXPECT_EQ(run.out.find('\n'), run.out.size() - 1) << "exactly one line: " << run.out;
  const auto json = nlohmann::json::parse(run.out, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << run.out;
  ASSERT_TRUE(json.is_object());
  EXPECT_EQ(json.size(), 4u) << run.out;
  EXPECT_EQ(json.at("problems").get<int>(), 160);
  EXPECT_EQ(json.at("mismatches").get<int>(), 0);
  EXPECT_LE(json.at("max_abs_error").get<double>(), 1e-4);
  EXPECT_GT(json.at("median_us").get<double>(), 0.0);
#endif
}

TEST(ColavSim, PathfindExitCodeFollowsMismatches) {
  COLAV_REQUIRE_SIM();
  COLAV_REQUIRE_SHARED_DATA(shared);
#ifdef COLAV_SIM_EXE
  const fs::path dir = shared / "movingai";
  // Manhattan overestimates diagonal moves, so some paths come out longer than optimal.
  const SimRun run = runSim("pathfind --heuristic manhattan --map " +
                                test::shellQuoted((dir / "arena.map").string()) + " --scen " +
                                test::shellQuoted((dir / "arena.map.scen").string()),
                            false);
  const auto json = nlohmann::json::parse(run.out, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << run.out;
  EXPECT_EQ(json.at("problems").get<int>(), 160);
  EXPECT_EQ(run.exit_code, json.at("mismatches").get<int>() > 0 ? 1 : 0);
#endif
}

TEST(ColavSim, PathfindComparesWithThePrecisionTheScenPrints) {
  COLAV_REQUIRE_SIM();
#ifdef COLAV_SIM_EXE
  // A GPPC-style problem: an open 700 x 700 field beside a walled-off pocket; the diagonal's
  // length, 699 * sqrt(2) = 988.5353..., printed with six significant digits as GPPC does
  // (off by 3e-4, beyond 1e-4 but within the digits), and a problem with no path (length 0).
  const fs::path map = fs::path(testing::TempDir()) / "colav_gppc.map";
  const fs::path scen = fs::path(testing::TempDir()) / "colav_gppc.scen";
  {
    std::ofstream m(map);
    m << "type octile\nheight 700\nwidth 703\nmap\n";
    for (int y = 0; y < 700; ++y) m << std::string(700, '.') << "@.@\n";  // column 701: the pocket
  }
  const auto write_scen = [&scen](const std::string& problems) {
    std::ofstream(scen) << "version 1\n" << problems;
  };
  write_scen("0\tm.map\t703\t700\t0\t0\t699\t699\t988.535\n"
             "0\tm.map\t703\t700\t0\t0\t701\t5\t0\n");
  const SimRun ok = runSim("pathfind --map " + test::shellQuoted(map.string()) + " --scen " +
                               test::shellQuoted(scen.string()),
                           true);
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  const auto json = nlohmann::json::parse(ok.out, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << ok.out;
  EXPECT_EQ(json.at("problems").get<int>(), 2);
  EXPECT_EQ(json.at("mismatches").get<int>(), 0);
  EXPECT_GT(json.at("max_abs_error").get<double>(), 1e-4);  // the printed digits, not our A*
  EXPECT_LT(json.at("max_abs_error").get<double>(), 5e-4);
  // Wrong beyond the printed digits, and a "no path" that has one: both mismatches.
  write_scen("0\tm.map\t703\t700\t0\t0\t699\t699\t988.6\n"
             "0\tm.map\t703\t700\t0\t0\t5\t5\t0\n");
  const SimRun bad = runSim("pathfind --map " + test::shellQuoted(map.string()) + " --scen " +
                                test::shellQuoted(scen.string()),
                            true);
  EXPECT_EQ(bad.exit_code, 1) << bad.out;
  EXPECT_NE(bad.out.find("\"mismatches\":2"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("no path (optimal length 0), A* found"), std::string::npos) << bad.out;
  fs::remove(map);
  fs::remove(scen);
#endif
}

TEST(ColavSim, PathfindBadInputExitsTwoNamingTheFile) {
  COLAV_REQUIRE_SIM();
#ifdef COLAV_SIM_EXE
  const SimRun missing =
      runSim("pathfind --map /nonexistent/colav/a.map --scen /nonexistent/colav/a.scen", true);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("/nonexistent/colav/a.map"), std::string::npos) << missing.out;

  const fs::path map = fs::path(testing::TempDir()) / "colav_sim_bad.map";
  const fs::path scen = fs::path(testing::TempDir()) / "colav_sim_bad.scen";
  {
    FILE* f = std::fopen(map.string().c_str(), "w");
    std::fputs("type octile\nheight 2\nwidth 2\nmap\n..\n.@\n", f);
    std::fclose(f);
    f = std::fopen(scen.string().c_str(), "w");
    std::fputs("version 1\n0\tm\t2\t2\t0\t0\t1\t0\t1\n0\tm\t2\t2\t0\t0\t1\t1\t1.41421356\n", f);
    std::fclose(f);
  }
  const SimRun blocked = runSim("pathfind --map " + test::shellQuoted(map.string()) + " --scen " +
                                    test::shellQuoted(scen.string()),
                                true);
  EXPECT_EQ(blocked.exit_code, 2);
  EXPECT_NE(blocked.out.find(scen.string() + ":3:"), std::string::npos) << blocked.out;
  EXPECT_NE(blocked.out.find("blocked"), std::string::npos) << blocked.out;

  const SimRun usage = runSim("pathfind --map", true);
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
  const SimRun heuristic = runSim("pathfind --map a --scen b --heuristic euclid", true);
  EXPECT_EQ(heuristic.exit_code, 2) << heuristic.out;
  const SimRun none = runSim("", true);
  EXPECT_EQ(none.exit_code, 2) << none.out;
  fs::remove(map);
  fs::remove(scen);
#endif
}

}  // namespace
}  // namespace colav::io

namespace colav::io {
namespace {

TEST(ColavSim, DemoReachesTheGoalWithoutTouching) {
  COLAV_REQUIRE_SIM();
  const SimRun run = runSim("demo --quiet", false);
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_NE(run.out.find("reached the goal"), std::string::npos) << run.out;
}

TEST(ColavSim, BadParameterIsExitTwoNamingIt) {
  COLAV_REQUIRE_SIM();
  const SimRun run = runSim("demo --set l_sec=0.9", true);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.out.find("'l_sec'"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("[0, 0.5]"), std::string::npos) << run.out;
  EXPECT_EQ(runSim("demo --set nonsense", true).exit_code, 2);
}

TEST(ColavSim, ShippedDefaultParameterFileIsCurrent) {
  COLAV_REQUIRE_SIM();
  // resources/params/default.yaml is `colav-sim params`; regenerate it when the table changes.
  const SimRun run = runSim("params", false);
  ASSERT_EQ(run.exit_code, 0);
  FILE* f = std::fopen(COLAV_SOURCE_DIR "/resources/params/default.yaml", "rb");
  ASSERT_NE(f, nullptr);
  std::string shipped;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) shipped.append(buf, n);
  std::fclose(f);
  EXPECT_EQ(shipped, run.out) << "stale: run `colav-sim params > resources/params/default.yaml`";
  // And what it prints reads back.
  const SimRun tuned = runSim("params --set k_v=1.25 --set heuristic=manhattan", false);
  const auto parsed = parseParams(tuned.out, "colav-sim params");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_DOUBLE_EQ(parsed->k_v, 1.25);
  EXPECT_EQ(parsed->heuristic, core::Heuristic::kManhattan);
}

}  // namespace
}  // namespace colav::io
