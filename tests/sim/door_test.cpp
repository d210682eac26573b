// No wedging in doors (issue 14, item 5; docs/algorithm.md §12.3-12.4): doorway_oblique and its
// variants in the suite, the narrowest door (0.10 m of room each side of the Jackal) approached
// 1-1.5 m off its axis with 180 and 270 degree lasers. Before the line-up and the swept-track
// memory all four ended stuck in the door's mouth (doorway_oblique facing the post 3 cm away,
// unable to turn or back up blind); they must be reached without touching anything.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fixtures/run_program.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

const fs::path kScenarios = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

std::vector<nlohmann::json> drive(const std::vector<std::string>& names, const std::string& set) {
  const fs::path dir = fs::temp_directory_path() / ("colav_door_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string files;
  for (const auto& n : names) files += shellQuoted((kScenarios / (n + ".yaml")).string()) + " ";
  const auto run = test::runProgram(COLAV_SIM_EXE,
                                    "batch " + files + set + " --jobs 2 --quiet --report " +
                                        shellQuoted((dir / "runs.jsonl").string()),
                                    true);
  std::printf("%s\n", run.out.c_str());
  EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.out;
  std::vector<nlohmann::json> out;
  std::ifstream in(dir / "runs.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  fs::remove_all(dir);
  return out;
}

const std::vector<std::string> kDoors = {"doorway_oblique", "doorway_oblique_270_off10",
                                         "doorway_oblique_180_off10",
                                         "doorway_oblique_180_left15"};

TEST(NoWedging, OffAxisNarrowDoorsAreLinedUpAndReachedWithoutTouching) {
  const auto runs = drive(kDoors, "");
  ASSERT_EQ(runs.size(), kDoors.size());
  for (const auto& r : runs) {
    SCOPED_TRACE(r["scenario"].get<std::string>());
    EXPECT_EQ(r["outcome"], "reached") << r.dump();
    EXPECT_FALSE(r["collided"].get<bool>());
    EXPECT_GE(r["min_clearance_m"].get<double>(), 0.02);  // the 3 cm margin, less range noise
  }
}

// Without the two (narrow_lineup=0, backout_memory=0) the planner is as before: it must still
// never touch a post, stuck or not. This is what the line-up and the memory are for: the
// figures printed are the "before".
TEST(NoWedging, WithoutTheLineUpAndTheTrackTheDoorsWedgeButNeverCollide) {
  const auto runs = drive(kDoors, "--set narrow_lineup=0 --set backout_memory=0");
  ASSERT_EQ(runs.size(), kDoors.size());
  int reached = 0;
  for (const auto& r : runs) {
    SCOPED_TRACE(r["scenario"].get<std::string>());
    EXPECT_FALSE(r["collided"].get<bool>());
    reached += r["outcome"] == "reached" ? 1 : 0;
  }
  std::printf("without the line-up and the swept track: %d of %zu reached\n", reached,
              runs.size());
  EXPECT_LT(reached, static_cast<int>(runs.size()));  // the features earn their keep
}

}  // namespace
}  // namespace colav::sim
