#pragma once

#include <cstdint>
#include <limits>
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
  bool gave_up = false;       ///< stopped at the search's max_total
};

/// The A* heuristic in cells from (dx, dy) away: octile (admissible) or Manhattan (the seed's).
[[nodiscard]] double gridHeuristic(Heuristic h, int dx, int dy);

/// Writes the grid's passable cells (1, else 0) into `padded`, rows of width() + 2 bytes with
/// a blocked border of one cell, which stays as it was (the searches' own copies of the grid).
void copyPassablePadded(const OccupancyGrid& grid, std::uint8_t* padded);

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
  /// Searches from `start` to `goal`; the path, start first, goes into `path`. With the octile
  /// heuristic and a finite `max_total` (cells), the search gives up as soon as every way left
  /// would have a `total` above it: the goal counts as not reached, the path leads to the
  /// nearest cell so far, and a way of total <= max_total is found as without the bound. (With
  /// Manhattan, which is not consistent, the bound is not applied.)
  AStarResult search(const OccupancyGrid& grid, Cell start, Cell goal, Heuristic heuristic,
                     std::vector<Cell>& path,
                     double max_total = std::numeric_limits<double>::infinity());
  /// Goes on with the last search, which gave up at its bound, up to a bound of `max_total`:
  /// the same nodes in the same order as one search given that bound from the start, so the
  /// same answer (`expansions` counts those of both calls). Without a search that gave up, it
  /// returns an empty result.
  AStarResult resume(std::vector<Cell>& path,
                     double max_total = std::numeric_limits<double>::infinity());

 private:
  struct Node {
    double f;
    float h;    // only breaks ties
    int index;  // a padded cell, or -(cell + 2) for leaving the grid from that cell
  };
  // The open list is exact on (f, h): f is cut into buckets of 1/kBucketsPerCell cell. The heap
  // holds every node of the current bucket and below; each later bucket is an unsorted list in
  // a ring. A bucket becomes the heap when the heap runs empty, so the heap stays small and most
  // nodes are pushed in O(1). A node is pushed by one just taken off the open list (whose bucket
  // is at most the current one) and one step raises f by at most the step plus the change of
  // h, sqrt(2) + 2 with either heuristic: the ring reaches every bucket a push can go to.
  static constexpr int kBucketsPerCell = 16;
  static constexpr int kRing = 64;
  static_assert(kRing > kBucketsPerCell * 3.5 + 1 && (kRing & (kRing - 1)) == 0);
  void prepare(const OccupancyGrid& grid);
  AStarResult proceed(double max_total, std::vector<Cell>& path);
  void push(Node n);
  bool pop(Node& n);  // false when the open list is empty
  void heapPush(Node n);
  Node heapPop();
  void heapify();
  void takeBucket(int slot);
  [[nodiscard]] static std::int64_t bucketOf(double f) {
    return static_cast<std::int64_t>(f * kBucketsPerCell);
  }

  int width_ = 0;   // padded
  int height_ = 0;  // padded
  std::vector<std::uint8_t> passable_;  // padded by a blocked border of one cell
  // What A* knows of a cell: its state (the stamp of the search that reached it, 2*generation_
  // open or 2*generation_ + 1 closed, above the move from its parent, kNoMove at the start) and,
  // this search's stamp on it, its g. Stamps mean nothing is cleared between searches; the
  // states are 4 bytes a cell, so that the test for closed neighbours stays in cache.
  static constexpr int kMoveBits = 4;
  static constexpr std::uint32_t kMoveMask = (1u << kMoveBits) - 1, kNoMove = 8;
  std::vector<std::uint32_t> state_;
  std::vector<double> g_;
  std::uint32_t generation_ = 0;
  std::uint32_t closed_ = 0;  // this search's closed stamp (without the move)
  std::vector<Node> heap_;    // the current bucket (and below): a 4-ary heap
  std::int64_t bucket_ = 0;   // the current bucket
  int ring_head_[kRing] = {};  // per later bucket, its first entry in pool_ (-1: none)
  int ring_count_ = 0;        // nodes in the ring
  std::vector<Node> pool_;    // the ring's entries...
  std::vector<int> pool_next_;  // ...each with the next of its bucket (or of the free list)
  int pool_free_ = -1;
  std::vector<Node> fast_;  // successors of equal f, expanded before the heap is touched
  // What a search that gave up needs to go on: its query, what it found so far, and the node
  // it took off the open list above the bound (the least there, so the first on resuming).
  struct Run {
    bool resumable = false;
    Heuristic heuristic = Heuristic::kOctile;
    int start = 0;        // padded cells; the goal is -1 outside the grid
    int goal = -1;
    int gx = 0, gy = 0;   // the goal, padded coordinates
    std::uint8_t start_passable = 0;
    int best = 0;         // the reachable cell nearest the goal so far
    std::int64_t best_dist = 0;
    double best_g = 0.0;
    bool has_pending = false;
    Node pending{};
    int expansions = 0;
  };
  Run run_;
};

}  // namespace colav::core
