#include "colav/core/occupancy_grid.hpp"

#include <algorithm>

namespace colav::core {

void OccupancyGrid::reset(int width, int height, double cell_size_m, Vec2 origin) {
  width_ = std::max(width, 0);
  height_ = std::max(height, 0);
  cell_ = cell_size_m;
  origin_ = origin;
  cells_.assign(static_cast<size_t>(width_) * static_cast<size_t>(height_) + kPadding, kFree);
}

void OccupancyGrid::fill(std::uint8_t value) { std::fill(cells_.begin(), cells_.end(), value); }

}  // namespace colav::core
