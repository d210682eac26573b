// Boost.Graph's A* on an occupancy grid, set up as a skilled Boost user would for many queries on
// one static grid: a compressed_sparse_row_graph built once (a vertex per cell, an edge of weight
// 1 to each free orthogonal neighbour and sqrt(2) to each free diagonal one whose two orthogonal
// neighbours are free too, as core::GridAStar moves), distance, cost, predecessor and colour
// maps allocated once and reset after each search only where it touched them, astar_search_no_init,
// and the documented visitor exception to stop at the goal.
#pragma once

#include <algorithm>
#include <boost/graph/astar_search.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/two_bit_color_map.hpp>
#include <boost/property_map/property_map.hpp>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "colav/core/occupancy_grid.hpp"

namespace colav::bench {

class BoostGridAStar {
 public:
  struct EdgeWeight {
    double w = 0.0;
  };
  using Graph =
      boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeWeight,
                                         boost::no_property, std::uint32_t, std::uint32_t>;
  using Vertex = boost::graph_traits<Graph>::vertex_descriptor;
  using IndexMap = boost::property_map<Graph, boost::vertex_index_t>::const_type;

  /// Builds the graph of `grid` (cells below kOccupied are free). Not timed by the benchmarks.
  explicit BoostGridAStar(const core::OccupancyGrid& grid)
      : width_(grid.width()),
        graph_(buildGraph(grid)),
        index_(get(boost::vertex_index, graph_)),
        colour_(num_vertices(graph_), index_),
        distance_(num_vertices(graph_), kInf),
        cost_(num_vertices(graph_), kInf),
        predecessor_(num_vertices(graph_)) {
    for (Vertex v = 0; v < predecessor_.size(); ++v) predecessor_[v] = v;
    touched_.reserve(num_vertices(graph_));
  }

  [[nodiscard]] std::size_t edges() const { return num_edges(graph_); }

  /// A* from cell `start` to cell `goal` with the octile heuristic. Returns whether the goal was
  /// reached; then `cost` is the path's length in cells and `path` the cells, start first.
  /// `examined` counts the vertices taken off the queue.
  bool search(core::Cell start, core::Cell goal, std::vector<core::Cell>& path, double* cost,
              int* examined) {
    const Vertex s = vertexOf(start), t = vertexOf(goal);
    const Octile h(width_, t);
    distance_[s] = 0.0;
    cost_[s] = h(s);
    bool found = false;
    try {
      boost::astar_search_no_init(graph_, s, h, GoalVisitor(t, &touched_, examined),
                                  boost::make_iterator_property_map(predecessor_.begin(), index_),
                                  boost::make_iterator_property_map(cost_.begin(), index_),
                                  boost::make_iterator_property_map(distance_.begin(), index_),
                                  get(&EdgeWeight::w, graph_), colour_, index_, std::less<double>(),
                                  std::plus<double>(), kInf, 0.0);
    } catch (const FoundGoal&) {
      found = true;
    }
    path.clear();
    if (found) {
      *cost = distance_[t];
      for (Vertex v = t;; v = predecessor_[v]) {
        path.push_back(cellOf(v));
        if (predecessor_[v] == v) break;
      }
      std::reverse(path.begin(), path.end());
    }
    // Reset what this search touched (every vertex it discovered) for the next one.
    for (const Vertex v : touched_) {
      distance_[v] = kInf;
      cost_[v] = kInf;
      predecessor_[v] = v;
      put(colour_, v, boost::two_bit_white);
    }
    touched_.clear();
    return found;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kSqrt2 = 1.4142135623730951;

  struct FoundGoal {};

  // The same octile distance as core::gridHeuristic, in cells.
  class Octile : public boost::astar_heuristic<Graph, double> {
   public:
    Octile(int width, Vertex goal)
        : width_(width), gx_(static_cast<int>(goal) % width), gy_(static_cast<int>(goal) / width) {}
    double operator()(Vertex v) const {
      const int dx = std::abs(static_cast<int>(v) % width_ - gx_);
      const int dy = std::abs(static_cast<int>(v) / width_ - gy_);
      const int lo = std::min(dx, dy), hi = std::max(dx, dy);
      return (hi - lo) + kSqrt2 * lo;
    }

   private:
    int width_, gx_, gy_;
  };

  // Stops the search when the goal comes off the queue (Boost's documented idiom), and records
  // every vertex the search discovers so that only those are reset afterwards.
  class GoalVisitor : public boost::default_astar_visitor {
   public:
    GoalVisitor(Vertex goal, std::vector<Vertex>* touched, int* examined)
        : goal_(goal), touched_(touched), examined_(examined) {}
    template <class G>
    void discover_vertex(Vertex u, const G&) {
      touched_->push_back(u);
    }
    template <class G>
    void examine_vertex(Vertex u, const G&) {
      ++*examined_;
      if (u == goal_) throw FoundGoal{};
    }

   private:
    Vertex goal_;
    std::vector<Vertex>* touched_;
    int* examined_;
  };

  static Graph buildGraph(const core::OccupancyGrid& grid) {
    std::vector<std::pair<Vertex, Vertex>> edges;
    std::vector<EdgeWeight> weights;
    const int w = grid.width(), h = grid.height();
    edges.reserve(static_cast<size_t>(grid.size()) * 8);
    weights.reserve(edges.capacity());
    // Row-major sources: the edge list comes out sorted by source, as the CSR graph wants.
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (!grid.passable(x, y)) continue;
        const Vertex u = static_cast<Vertex>(y * w + x);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx == 0 && dy == 0) || !grid.passable(x + dx, y + dy)) continue;
            const bool diagonal = dx != 0 && dy != 0;
            if (diagonal && (!grid.passable(x + dx, y) || !grid.passable(x, y + dy))) continue;
            edges.emplace_back(u, static_cast<Vertex>((y + dy) * w + x + dx));
            weights.push_back({diagonal ? kSqrt2 : 1.0});
          }
        }
      }
    }
    return Graph(boost::edges_are_sorted, edges.begin(), edges.end(), weights.begin(),
                 static_cast<Vertex>(grid.size()));
  }

  [[nodiscard]] Vertex vertexOf(core::Cell c) const {
    return static_cast<Vertex>(c.y * width_ + c.x);
  }
  [[nodiscard]] core::Cell cellOf(Vertex v) const {
    return {static_cast<int>(v) % width_, static_cast<int>(v) / width_};
  }

  int width_;
  Graph graph_;
  IndexMap index_;
  boost::two_bit_color_map<IndexMap> colour_;
  std::vector<double> distance_;
  std::vector<double> cost_;
  std::vector<Vertex> predecessor_;
  std::vector<Vertex> touched_;
};

}  // namespace colav::bench
