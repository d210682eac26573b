#pragma once

#include <cstdint>
#include <vector>

#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// What one A* search found.
struct AStarResult {
  bool found = false;         ///< a path exists (to the goal, or to the nearest reachable cell)
  bool reached_goal = false;  ///< the path ends at the goal (or leaves the grid towards it)
  bool left_grid = false;     ///< the goal lies outside: the path ends at the best border cell
  Cell end;                   ///< the path's last cell
  double cost = 0.0;          ///< path length in cells (1 per straight step, sqrt(2) diagonal)
  double total = 0.0;         ///< cost plus, on leaving the grid, the heuristic rest to the goal
  int expansions = 0;         ///< cells taken off the open list
};

/// The A* heuristic in cells from (dx, dy) away: octile (admissible) or Manhattan (the seed's).
[[nodiscard]] double gridHeuristic(Heuristic h, int dx, int dy);

/// A* over the 8-connected grid: cost 1 to an orthogonal neighbour, sqrt(2) to a diagonal one,
/// a diagonal step only where both orthogonal cells beside it are passable. The start may lie
/// on any cell. When the goal cannot be reached, the path leads to the reachable cell nearest
/// to it. Among nodes of equal f, a successor of the node just expanded goes first (it waits on
/// a stack instead of the heap), then the node nearer the goal; either order keeps the cost
/// optimal with a consistent heuristic. Buffers are kept between searches: once
/// warm on a grid of a given size, a search allocates nothing. A goal outside the grid is
/// reached through the border cell that minimises the path to it plus the heuristic's distance
/// from there to the goal: the best way out towards it, not a fixed projection.
class GridAStar {
 public:
  /// Searches from `start` to `goal`; the path, start first, goes into `path`.
  AStarResult search(const OccupancyGrid& grid, Cell start, Cell goal, Heuristic heuristic,
                     std::vector<Cell>& path);

 private:
  struct Node {
    double f;
    float h;    // only breaks ties
    int index;  // a padded cell, or -(cell + 2) for leaving the grid from that cell
  };
  void prepare(const OccupancyGrid& grid);
  void push(Node n);
  Node pop();

  int width_ = 0;   // padded
  int height_ = 0;  // padded
  std::vector<std::uint8_t> passable_;  // padded by a blocked border of one cell
  struct CellData {   // what A* knows of a cell, in one cache-friendly record
    double g = 0.0;
    int parent = -1;
    std::uint32_t state = 0;  // 2*generation_: open (g, parent set); 2*generation_ + 1: closed
  };
  std::vector<CellData> cells_;
  std::uint32_t generation_ = 0;
  std::vector<Node> heap_;
  std::vector<Node> fast_;  // successors of equal f, expanded before the heap is touched
};

}  // namespace colav::core
