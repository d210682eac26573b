#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "colav/core/occupancy_grid.hpp"
#include "colav/core/types.hpp"

namespace colav::core {

/// A laser hit in the odometry frame.
struct Hit {
  Vec2 point = Vec2::Zero();
  double stamp = 0.0;  ///< time stamp of the scan that saw it
};

/// Short-term memory of hits, binned one per cell of a world-aligned lattice: a newer hit
/// replaces an older one in its cell, hits expire after a while, and a hit is forgotten as
/// soon as a newer beam passes through it. Storage is a toroidal window that follows the
/// robot, so an update costs time in proportion to the hits held, and allocates nothing
/// once warm.
class HitMemory {
 public:
  /// Forgets everything and sets the lattice: `window` cells square, `cell_m` apart.
  void reset(int window_cells, double cell_m);
  /// Forgets hits older than `stamp - duration_s` and those that `scan`, taken from
  /// `laser_pose` at `stamp`, sees through; then adds `fresh` (this scan's hits).
  void update(double stamp, double duration_s, const Pose2& laser_pose, const LaserScan& scan,
              std::span<const Hit> fresh, const Vec2& window_center);
  /// The hits held, one per cell.
  [[nodiscard]] std::span<const Hit> hits() const { return list_; }
  [[nodiscard]] double cellSize() const { return cell_; }
  [[nodiscard]] int window() const { return window_; }

 private:
  struct Slot {
    std::int64_t key = -1;  // global cell key, -1 when empty
    int list_index = -1;
  };
  struct Place {  // where a held hit is filed: its cell's key and its slot
    std::int64_t key = -1;
    int slot = -1;
  };
  struct BeamIndex {  // how to find the beam that looks at a bearing
    bool sorted = false;
    bool uniform = false;
    bool full_circle = false;
    double spacing = 0.0;
    bool fast = false;  // uniform, with spacings and angles seenThrough's fast path may use
    double inv_spacing = 0.0;  // 1 / spacing, for the fast path
  };
  [[nodiscard]] std::int64_t keyOf(const Vec2& p, int* slot) const;
  [[nodiscard]] bool seenThrough(const Hit& h, const Pose2& laser_pose, const LaserScan& scan,
                                 const BeamIndex& beams) const;
  // Whether beam i's return lies beyond range r (past the hit, by a tolerance).
  [[nodiscard]] bool beyond(size_t i, double r, const LaserScan& scan,
                            const BeamIndex& beams) const;

  int window_ = 0;
  double cell_ = 0.05;
  std::vector<Slot> slots_;
  std::vector<Hit> list_;
  std::vector<Place> places_;  // list_[i] is filed at places_[i]
  std::vector<Hit> scratch_;
  std::vector<Place> scratch_places_;
};

}  // namespace colav::core
