#pragma once

#include <vector>

#include "colav/core/occupancy_grid.hpp"
#include "colav/core/params.hpp"

namespace colav::core {

/// Why a previous path was or was not reused.
enum class ReuseVerdict { kReused, kNoPath, kLeftGrid, kFarFromRobot, kFarFromTarget, kBlocked };

/// Checks the previous path (odometry frame) against the current grid and trims it for reuse:
/// drops the way-points the robot has passed, starts it at the robot, re-attaches its end to
/// the local target when the way there is free, and checks every cell each segment touches.
/// The local target is `goal` when `goal_in_grid`; else it is where the line from the path's
/// end towards `goal` crosses the grid's border (a far goal's projection moves with the robot).
/// On kReused `path` holds the path to follow; otherwise it is left unspecified.
[[nodiscard]] ReuseVerdict reusePath(const OccupancyGrid& grid, const Vec2& robot,
                                     const Vec2& goal, bool goal_in_grid, const Params& params,
                                     std::vector<Vec2>& path);

/// The local target: `target` itself when it lies inside the grid (half a cell in from the
/// border), else the point where the line from `robot` to it crosses that border.
[[nodiscard]] Vec2 projectTarget(const OccupancyGrid& grid, const Vec2& robot, const Vec2& target,
                                 bool* inside);

/// Keeps way-points about `spacing_m` apart (the first and last always stay), and every point
/// whose removal would make a segment cross a cell that is not passable.
void thinPath(const OccupancyGrid& grid, std::vector<Vec2>& path, double spacing_m);

/// Pushes every inner way-point away from obstacles, to the middle between the nearest
/// occupied cells found stepping out along its left and right normals (at most `eps_max` cells
/// each way). A move that would put the point, or a segment to its neighbours, on a cell that
/// is not passable is not made, so a free path stays free.
void smoothPath(const OccupancyGrid& grid, int eps_max, std::vector<Vec2>& path);

/// Cells of a cell path as points at the cells' centres.
void cellsToPoints(const OccupancyGrid& grid, const std::vector<Cell>& cells,
                   std::vector<Vec2>& points);

/// Sum of segment lengths.
[[nodiscard]] double pathLength(const std::vector<Vec2>& path);

}  // namespace colav::core
