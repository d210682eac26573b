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
/// soon as a newer beam passes through it. A hit the laser does not look at now (outside its
/// field of view, or on a beam with no reading) expires later than one it looks at: what the
/// robot cannot see it remembers. Storage is a toroidal window that follows the
/// robot, so an update costs time in proportion to the hits held, and allocates nothing
/// once warm.
class HitMemory {
 public:
  /// Forgets everything and sets the lattice: `window` cells square, `cell_m` apart.
  void reset(int window_cells, double cell_m);
  /// Forgets those hits that `scan`, taken from `laser_pose` at `stamp`, sees through; those
  /// older than `stamp - duration_s` that it sees; and those older than `stamp -
  /// max(duration_s, unseen_s)` that it does not see. Then adds `fresh` (this scan's hits).
  void update(double stamp, double duration_s, double unseen_s, const Pose2& laser_pose,
              const LaserScan& scan, std::span<const Hit> fresh, const Vec2& window_center);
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
    bool fast = false;  // uniform, with spacings and angles sight's fast path may use
    double inv_spacing = 0.0;  // 1 / spacing, for the fast path
    // Behind a laser that does not see all round: the cone, about the direction (back_x,
    // back_y), of half-angle acos(cos_half) less than every bearing outside the field of view
    // by 1e-6 rad. A hit inside it is unseen without finding its beam.
    bool cone = false;
    double back_x = 0.0, back_y = 0.0, cos_half = 1.0;
  };
  // What a scan tells of a held hit's place.
  enum class Sight {
    kThrough,  // a valid return beyond it (by a tolerance): the place is free
    kSeen,     // a return near it or before it, or "nothing in range" (inf): the laser looks
    kUnseen,   // outside the field of view, or no reading (NaN, blind)
  };
  [[nodiscard]] std::int64_t keyOf(const Vec2& p, int* slot) const;
  [[nodiscard]] Sight sight(const Hit& h, const Pose2& laser_pose, const LaserScan& scan,
                            const BeamIndex& beams) const;
  // What beam i's return tells of the place at range r.
  [[nodiscard]] Sight sightOnBeam(size_t i, double r, const LaserScan& scan,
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
