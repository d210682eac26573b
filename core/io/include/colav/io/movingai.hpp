#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "colav/core/occupancy_grid.hpp"
#include "colav/core/result.hpp"

namespace colav::io {

/// A MovingAI grid map (`.map`), row 0 at the top as in the file.
struct MovingAiMap {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> blocked;  ///< width*height, row-major, 1 = blocked

  /// Whether file cell (x, y) is blocked; x to the right, y (the row) downwards.
  [[nodiscard]] bool isBlocked(int x, int y) const {
    return blocked[static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x)] !=
           0;
  }
};

/// One problem of a MovingAI scenario (`.scen`), in file coordinates (y = row, downwards).
struct MovingAiProblem {
  int bucket = 0;
  int start_x = 0;
  int start_y = 0;
  int goal_x = 0;
  int goal_y = 0;
  double optimal_length = 0.0;
  /// What optimal_length may be off by as the file writes it: half a unit in its last digit
  /// (GPPC's files print six significant digits: 988.535 for 988.5353...).
  double length_precision = 0.0;
  /// No path joins start and goal: GPPC's files write the length 0 between different cells.
  bool no_path = false;
  std::string map_name;  ///< the map field, as written
  int map_width = 0;     ///< the map size the scenario states
  int map_height = 0;
  int line = 0;  ///< 1-based line in the .scen file
};

/// Reads a `.map`: `type octile`, `height H`, `width W`, `map`, then H rows of W characters.
/// `.` and `G` are free; `@`, `O`, `T` and `W` are blocked; any other character (the swamp
/// `S`, say) is rejected with an error naming its line and column. The file must be a regular
/// file of at most io::kMaxMovingAiBytes, and hold the header's H x W cells (checked before
/// they are allocated); W and H are at most 100000.
[[nodiscard]] Result<MovingAiMap> readMovingAiMap(const std::filesystem::path& path);

/// Reads a `.scen`: `version 1`, then tab-separated lines `bucket map width height start_x
/// start_y goal_x goal_y optimal_length`. Blank lines are skipped.
[[nodiscard]] Result<std::vector<MovingAiProblem>> readMovingAiScen(
    const std::filesystem::path& path);

/// The map as an occupancy grid of cell size 1 at the origin: free cells kFree, blocked ones
/// kOccupied. The grid's y grows upwards, so file row r becomes grid row `height - 1 - r` (the
/// picture keeps its orientation); use toCell to convert scenario coordinates.
[[nodiscard]] core::OccupancyGrid toGrid(const MovingAiMap& map);

/// The grid cell of toGrid(map) holding file (scenario) coordinates (x, y).
[[nodiscard]] core::Cell toCell(const MovingAiMap& map, int x, int y);

}  // namespace colav::io
