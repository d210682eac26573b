#include "colav/io/movingai.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "colav/core/grid_astar.hpp"
#include "colav/core/jump_point_search.hpp"
#include "fixtures/shared_data.hpp"

namespace colav::io {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

fs::path writeFile(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(testing::TempDir()) / name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

TEST(MovingAi, ParsesASmallMap) {
  const fs::path path = writeFile("colav_small.map",
                                  "type octile\r\nheight 3\r\nwidth 4\r\nmap\r\n"
                                  "..@.\r\nGTOW\r\n....\r\n");
  const auto map = readMovingAiMap(path);
  ASSERT_TRUE(map.ok()) << map.error().message;
  EXPECT_EQ(map->width, 4);
  EXPECT_EQ(map->height, 3);
  EXPECT_EQ(map->blocked,
            (std::vector<std::uint8_t>{0, 0, 1, 0, /**/ 0, 1, 1, 1, /**/ 0, 0, 0, 0}));
  EXPECT_TRUE(map->isBlocked(2, 0));
  EXPECT_FALSE(map->isBlocked(0, 1));

  const core::OccupancyGrid grid = toGrid(map.value());
  EXPECT_EQ(grid.width(), 4);
  EXPECT_EQ(grid.height(), 3);
  EXPECT_EQ(grid.cellSize(), 1.0);
  EXPECT_EQ(grid.origin(), core::Vec2::Zero());
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const core::Cell c = toCell(map.value(), x, y);
      EXPECT_EQ(grid.at(c), map->isBlocked(x, y) ? core::kOccupied : core::kFree) << x << y;
    }
  }
  EXPECT_EQ(toCell(map.value(), 2, 0), (core::Cell{2, 2}));  // file row 0 is the grid's top row
  fs::remove(path);
}

TEST(MovingAi, MapErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    int line;
    const char* expect;
  };
  const Case cases[] = {
      {"type octile\nheight 2\nwidth 3\nmap\n...\n.S.\n", 6,
       "column 2: unsupported map character 'S'"},
      {"type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6, "has 2 characters, expected 3"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n...\n", 6, "ends after 2 of the 3 map rows"},
      {"type octile\nheight 1\nwidth 3\nmap\n...\n@@@\n", 6, "unexpected text after"},
      {"type hex\nheight 1\nwidth 1\nmap\n.\n", 1, "expected 'type octile'"},
      {"type octile\nheight -4\nwidth 1\nmap\n.\n", 2, "'height N'"},
      {"type octile\nheight 1\nmap\n.\n", 3, "before the header's 'width W'"},
      {"type octile\nsize 4\n", 2, "expected a header line"},
      {"type octile\nheight 1\n", 2, "ends in its header"},
  };
  for (const auto& c : cases) {
    const fs::path path = writeFile("colav_bad.map", c.text);
    const auto map = readMovingAiMap(path);
    ASSERT_FALSE(map.ok()) << c.text;
    EXPECT_TRUE(has(map.error().message, path.string() + ":" + std::to_string(c.line) + ":"))
        << map.error().message;
    EXPECT_TRUE(has(map.error().message, c.expect)) << map.error().message;
    fs::remove(path);
  }
  EXPECT_FALSE(readMovingAiMap("/nonexistent/colav/x.map").ok());
}

TEST(MovingAi, ParsesAScenario) {
  const fs::path path = writeFile("colav_small.scen",
                                  "version 1\n"
                                  "0\tmaps/a.map\t4\t3\t0\t0\t3\t2\t3.82842712\n"
                                  "\n"
                                  "2\tmaps/a.map\t4\t3\t1\t2\t0\t0\t2.41421356\r\n");
  const auto scen = readMovingAiScen(path);
  ASSERT_TRUE(scen.ok()) << scen.error().message;
  ASSERT_EQ(scen->size(), 2u);
  const MovingAiProblem& p = scen.value()[0];
  EXPECT_EQ(p.bucket, 0);
  EXPECT_EQ(p.map_name, "maps/a.map");
  EXPECT_EQ(p.map_width, 4);
  EXPECT_EQ(p.map_height, 3);
  EXPECT_EQ(p.start_x, 0);
  EXPECT_EQ(p.start_y, 0);
  EXPECT_EQ(p.goal_x, 3);
  EXPECT_EQ(p.goal_y, 2);
  EXPECT_EQ(p.optimal_length, 3.82842712);
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(scen.value()[1].bucket, 2);
  EXPECT_EQ(scen.value()[1].optimal_length, 2.41421356);
  EXPECT_EQ(scen.value()[1].line, 4);
  fs::remove(path);
}

TEST(MovingAi, AScenariosLengthsCarryThePrecisionTheyArePrintedWith) {
  // MovingAI's files print eight decimals; GPPC's six significant digits, and 0 for no path.
  const fs::path path = writeFile("colav_gppc.scen",
                                  "version 1\n"
                                  "0\tm.map\t800\t800\t0\t0\t699\t699\t988.535\n"
                                  "0\tm.map\t800\t800\t0\t0\t3\t2\t3.82842712\n"
                                  "0\tm.map\t800\t800\t0\t0\t5\t0\t0\n"
                                  "0\tm.map\t800\t800\t4\t4\t4\t4\t0\n"
                                  "0\tm.map\t800\t800\t0\t0\t1\t0\t1.5e+03\n");
  const auto scen = readMovingAiScen(path);
  ASSERT_TRUE(scen.ok()) << scen.error().message;
  ASSERT_EQ(scen->size(), 5u);
  EXPECT_DOUBLE_EQ(scen.value()[0].length_precision, 0.0005);
  EXPECT_DOUBLE_EQ(scen.value()[1].length_precision, 0.5e-8);
  EXPECT_TRUE(scen.value()[2].no_path);   // 0 between different cells
  EXPECT_FALSE(scen.value()[3].no_path);  // 0 from a cell to itself: a path of no length
  EXPECT_FALSE(scen.value()[0].no_path);
  EXPECT_DOUBLE_EQ(scen.value()[4].length_precision, 50.0);
  fs::remove(path);
}

TEST(MovingAi, ScenarioErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    int line;
    const char* expect;
  };
  const Case cases[] = {
      {"0\ta.map\t4\t3\t0\t0\t3\t2\t3.8\n", 1, "expected 'version 1'"},
      {"version 1\n0\ta.map\t4\t3\t0\t0\t3\t2\n", 2, "expected 9 tab-separated fields"},
      {"version 1\n0\ta.map\t4\t3\t0\tx\t3\t2\t1\n", 2, "field 6 (start_y) is 'x'"},
      {"version 1\n0\ta.map\t4\t3\t0\t0\t3\t2\tfar\n", 2, "field 9 (optimal_length)"},
      {"version 1\n0\ta.map\t4\t3\t0\t0\t3\t2\t1\n0\ta.map\t4\t3\t4\t0\t3\t2\t1\n", 3,
       "outside the stated 4x3 map"},
  };
  for (const auto& c : cases) {
    const fs::path path = writeFile("colav_bad.scen", c.text);
    const auto scen = readMovingAiScen(path);
    ASSERT_FALSE(scen.ok()) << c.text;
    EXPECT_TRUE(has(scen.error().message, path.string() + ":" + std::to_string(c.line) + ":"))
        << scen.error().message;
    EXPECT_TRUE(has(scen.error().message, c.expect)) << scen.error().message;
    fs::remove(path);
  }
  EXPECT_FALSE(readMovingAiScen(writeFile("colav_empty.scen", "")).ok());
}

TEST(MovingAi, ReadsTheSharedMapsAndScenarios) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  const fs::path dir = shared / "movingai";
  const auto arena = readMovingAiMap(dir / "arena.map");
  ASSERT_TRUE(arena.ok()) << arena.error().message;
  EXPECT_EQ(arena->width, 49);
  EXPECT_EQ(arena->height, 49);
  EXPECT_TRUE(arena->isBlocked(0, 0));  // the 'T' border
  EXPECT_FALSE(arena->isBlocked(3, 1));
  const auto maze = readMovingAiMap(dir / "maze512-32-9.map");
  ASSERT_TRUE(maze.ok()) << maze.error().message;
  EXPECT_EQ(maze->width, 512);
  EXPECT_EQ(maze->height, 512);

  const auto arena_scen = readMovingAiScen(dir / "arena.map.scen");
  ASSERT_TRUE(arena_scen.ok()) << arena_scen.error().message;
  EXPECT_EQ(arena_scen->size(), 160u);
  EXPECT_EQ(arena_scen->front().optimal_length, 1.0);
  EXPECT_EQ(arena_scen->back().optimal_length, 62.1543);
  const auto maze_scen = readMovingAiScen(dir / "maze512-32-9.map.scen");
  ASSERT_TRUE(maze_scen.ok()) << maze_scen.error().message;
  EXPECT_EQ(maze_scen->size(), 8010u);
  EXPECT_EQ(maze_scen->back().optimal_length, 3201.44696807);
  for (const auto& p : maze_scen.value()) {
    ASSERT_EQ(p.map_width, 512);
    ASSERT_FALSE(maze->isBlocked(p.start_x, p.start_y)) << "line " << p.line;
    ASSERT_FALSE(maze->isBlocked(p.goal_x, p.goal_y)) << "line " << p.line;
  }
}

/// The key acceptance test: with the octile heuristic, the grid A* finds every optimal length.
/// Checks the problems i with i % shards == shard, with GridAStar or JumpPointSearch.
template <class Search = core::GridAStar>
void expectOptimalLengths(const fs::path& map_path, const fs::path& scen_path, int shard = 0,
                          int shards = 1) {
  const auto map = readMovingAiMap(map_path);
  ASSERT_TRUE(map.ok()) << map.error().message;
  const auto scen = readMovingAiScen(scen_path);
  ASSERT_TRUE(scen.ok()) << scen.error().message;
  const core::OccupancyGrid grid = toGrid(map.value());
  Search astar;
  std::vector<core::Cell> path;
  int mismatches = 0;
  double max_error = 0.0;
  int checked = 0;
  std::ostringstream report;
  for (size_t k = static_cast<size_t>(shard); k < scen.value().size();
       k += static_cast<size_t>(shards)) {
    const MovingAiProblem& p = scen.value()[k];
    ++checked;
    const core::Cell start = toCell(map.value(), p.start_x, p.start_y);
    const core::Cell goal = toCell(map.value(), p.goal_x, p.goal_y);
    const core::AStarResult r = astar.search(grid, start, goal, core::Heuristic::kOctile, path);
    const double error = std::abs(r.cost - p.optimal_length);
    max_error = std::max(max_error, error);
    if (!r.reached_goal || error > 1e-4) {
      if (++mismatches <= 20) {
        report << scen_path.filename().string() << ":" << p.line << " (" << p.start_x << ","
               << p.start_y << ")->(" << p.goal_x << "," << p.goal_y << ") optimal "
               << p.optimal_length << " got " << r.cost << (r.reached_goal ? "" : " (unreached)")
               << "\n";
      }
    }
    // The path itself: from start to goal, 8-connected, no corner cutting, of length `cost`.
    ASSERT_FALSE(path.empty());
    EXPECT_EQ(path.front(), start);
    EXPECT_EQ(path.back(), goal);
    double length = 0.0;
    for (size_t i = 1; i < path.size(); ++i) {
      const int dx = path[i].x - path[i - 1].x, dy = path[i].y - path[i - 1].y;
      ASSERT_TRUE(std::abs(dx) <= 1 && std::abs(dy) <= 1 && (dx != 0 || dy != 0));
      ASSERT_TRUE(grid.passable(path[i]));
      if (dx != 0 && dy != 0) {
        ASSERT_TRUE(grid.passable(path[i - 1].x + dx, path[i - 1].y));
        ASSERT_TRUE(grid.passable(path[i - 1].x, path[i - 1].y + dy));
        length += std::sqrt(2.0);
      } else {
        length += 1.0;
      }
    }
    EXPECT_NEAR(length, r.cost, 1e-9);
  }
  EXPECT_GT(checked, 0);
  EXPECT_EQ(mismatches, 0) << "of " << checked << " problems; max |error| " << max_error << "\n"
                           << report.str();
}

TEST(MovingAi, GridAStarReproducesArenaOptimalLengths) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  expectOptimalLengths(shared / "movingai" / "arena.map", shared / "movingai" / "arena.map.scen");
}

// The 8010 maze problems take minutes (the long ones expand most of the 512x512 map), so they
// run as shards that ctest can spread over cores and time out separately.
constexpr int kMazeShards = 8;

class MazeOptimalLengths : public testing::TestWithParam<int> {};

TEST_P(MazeOptimalLengths, GridAStarReproducesThem) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  expectOptimalLengths(shared / "movingai" / "maze512-32-9.map",
                       shared / "movingai" / "maze512-32-9.map.scen", GetParam(), kMazeShards);
}

INSTANTIATE_TEST_SUITE_P(Shards, MazeOptimalLengths, testing::Range(0, kMazeShards));

// The planner's search: jump points over the same grid, the same optimal lengths.
TEST(MovingAi, JumpPointSearchReproducesArenaOptimalLengths) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  expectOptimalLengths<core::JumpPointSearch>(shared / "movingai" / "arena.map",
                                              shared / "movingai" / "arena.map.scen");
}

TEST(MovingAi, JumpPointSearchReproducesMazeOptimalLengths) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  expectOptimalLengths<core::JumpPointSearch>(shared / "movingai" / "maze512-32-9.map",
                                              shared / "movingai" / "maze512-32-9.map.scen");
}

}  // namespace
}  // namespace colav::io
