#pragma once

#include <span>
#include <vector>

#include "colav/core/hit_memory.hpp"
#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// Semi-axes of an obstacle ellipse, in metres: `along` the robot's heading, `across` it.
struct EllipseAxes {
  double along = 0.0;
  double across = 0.0;
};

/// One drawn ellipse, for the views.
struct EllipseInfo {
  Vec2 center = Vec2::Zero();
  EllipseAxes axes;
  double heading = 0.0;  ///< direction of the `along` axis in the odometry frame
};

/// How the ellipses grow: the speeds they grow with and the security distance.
struct Inflation {
  double v = 0.0;      ///< |translational speed| the ellipses grow with, m/s
  double omega = 0.0;  ///< |turn rate| the ellipses grow with, rad/s
  double l_sec = 0.0;  ///< security distance, m
  double k_v = 0.0;
  double k_omega = 0.0;
};

/// Semi-axes for a hit seen at `beam_angle` (robot frame):
/// along = l1 + l_sec + k_v*l1*|sin(beam)|*|v|,
/// across = l2 + l_sec + k_omega*l2*|cos(beam)|*|omega|.
[[nodiscard]] EllipseAxes ellipseAxes(const Params& params, const Inflation& inflation,
                                      double beam_angle);
/// The same from |sin| and |cos| of the beam angle.
[[nodiscard]] EllipseAxes ellipseAxes(const Params& params, const Inflation& inflation,
                                      double abs_sin, double abs_cos);

/// Where the grid lies: its origin (snapped to a world-aligned lattice of cells) and the
/// robot's cell, moved back against the direction of travel at speed (the grid shift).
struct GridPlacement {
  Vec2 origin = Vec2::Zero();
  Cell robot;
  double shift_fraction = 0.0;  ///< of half the grid
};

/// Places the grid for a robot at `pose` travelling along `travel_dir` (odometry frame, unit or
/// zero) at `speed`: shift = min(k_shift*|v|/max_v, shift_max) half-grids.
[[nodiscard]] GridPlacement placeGrid(const Params& params, const Pose2& pose,
                                      const Vec2& travel_dir, double speed);

/// Marks as occupied exactly the cells that some part of the ellipse covers (each row's span is
/// the ellipse's extent over the row's whole band, not at its centre line, which would miss up
/// to half a cell diagonal). Cells already marked kHit stay so.
void drawEllipse(OccupancyGrid& grid, const Vec2& center, const EllipseAxes& axes,
                 double heading);

/// Draws an ellipse around every hit (current and remembered: one per cell) into `grid`, which
/// must already be placed and cleared, then marks the hits' own cells kHit. Hits farther than
/// `cutoff_m` from the robot are skipped (0: no cut-off beyond the grid's reach).
void drawObstacles(const Params& params, const Inflation& inflation, const Pose2& robot,
                   std::span<const Hit> hits, double cutoff_m, OccupancyGrid& grid,
                   std::vector<EllipseInfo>* ellipses);

}  // namespace colav::core
