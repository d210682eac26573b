#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "colav/core/grid_astar.hpp"
#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// Jump-point search (Harabor & Grastien) on GridAStar's grid and moves: 8-connected, cost 1
/// straight and sqrt(2) diagonal, a diagonal step only where both orthogonal cells beside it are
/// passable, the octile heuristic. It finds the same optimal cost as GridAStar and offers what
/// GridAStar does (a start on any cell, a goal outside the grid left through its best border
/// cell, a bound and resume); only which of equally short paths it gives may differ. Instead of
/// pushing every neighbour it scans straight and diagonal runs and pushes only their jump
/// points: cells where a way turns that no other equally short way covers.
///
/// The rules for this "no corner cutting" grid: along a straight run a cell is a jump point
/// where the cell beside the run turns from blocked (one back) to passable (here); a diagonal
/// run has no forced neighbours, its cell is a jump point where one of its two straight side
/// runs finds one. A border cell is not a jump point: every run that reaches the border offers
/// its first border cell as a way out (f never falls along a run, so that one is the run's
/// best), and the search ends on the best way out once nothing on the open list is better.
///
/// Where jump points cannot give GridAStar's answer exactly, the search is GridAStar's: when
/// the goal cannot be reached (the nearest reachable cell depends on every cell), when a bound
/// is given and the jump points run out below it, and with the Manhattan heuristic. A search
/// that gave up at its bound gives the jump point nearest the goal so far as its path's end.
/// The grid of the last search must stay alive and unchanged until `resume` is done with it.
class JumpPointSearch {
 public:
  /// As GridAStar::search.
  AStarResult search(const OccupancyGrid& grid, Cell start, Cell goal, Heuristic heuristic,
                     std::vector<Cell>& path,
                     double max_total = std::numeric_limits<double>::infinity());
  /// As GridAStar::resume: the same answer as one search with the last bound.
  AStarResult resume(std::vector<Cell>& path,
                     double max_total = std::numeric_limits<double>::infinity());

 private:
  struct Node {
    double f;
    float h;  // only breaks ties: nearer the goal first
    int index;
  };
  enum class Mode : std::uint8_t { kNone, kJumps, kFallback };
  void prepare(const OccupancyGrid& grid);
  AStarResult proceed(double max_total, std::vector<Cell>& path);
  AStarResult fallBack(double max_total, std::vector<Cell>& path);
  void expand(int u);
  int jumpStraight(int o, int x, int y, int dx, int dy, double g);
  int jumpDiagonal(int o, int x, int y, int dx, int dy, double g);
  void relax(int u, int v, int move, double gv);
  void offerExit(int via, int cell, int x, int y, double g);
  void heapPush(Node n);
  void heapPop();
  void trace(int from, int to, std::vector<Cell>& path) const;
  void setPassable(int cell);
  [[nodiscard]] bool isBorder(int x, int y) const {
    return x == 1 || y == 1 || x == width_ - 2 || y == height_ - 2;
  }

  int width_ = 0;   // padded
  int height_ = 0;  // padded
  std::vector<std::uint8_t> passable_;  // padded by a blocked border of one cell
  // The same as bits, a row (and a column) at a time, so that a straight run is scanned 64
  // cells at once: bit x of row y's words is cell (x, y), and bit y of column x's.
  std::vector<std::uint64_t> rows_, cols_;
  int row_words_ = 0, col_words_ = 0;
  // Per cell: the stamp of the search that reached it (2 * generation_ open, + 1 closed) above
  // the move from its parent jump point (kNoMove at the start), its g and its parent.
  static constexpr int kMoveBits = 4;
  static constexpr std::uint32_t kMoveMask = (1u << kMoveBits) - 1, kNoMove = 8;
  std::vector<std::uint32_t> state_;
  std::vector<double> g_;
  std::vector<int> parent_;
  std::uint32_t generation_ = 0;
  std::vector<Node> heap_;  // a binary heap on (f, h)
  // The search under way: its query, what it found so far, its best way out of the grid.
  struct Run {
    Mode mode = Mode::kNone;
    const OccupancyGrid* grid = nullptr;
    Cell start_cell, goal_cell;
    Heuristic heuristic = Heuristic::kOctile;
    int start = 0;  // padded cells; the goal is -1 outside the grid
    int goal = -1;
    int gx = 0, gy = 0;  // the goal, padded coordinates
    int best = 0;        // the expanded jump point nearest the goal so far
    std::int64_t best_dist = 0;
    double best_g = 0.0;
    int expansions = 0;
    int expanding = 0;  // the jump point being expanded, the parent of what it finds
    bool has_exit = false;  // the best way out so far: from `exit_from` diagonally to
    double exit_f = 0.0;    // `exit_via`, then straight to the border cell `exit_cell`
    double exit_g = 0.0;
    int exit_from = 0, exit_via = 0, exit_cell = 0;
  };
  Run run_;
  GridAStar fallback_;
};

}  // namespace colav::core
