#pragma once

// Private to colav_sim: reads a ROS map_server style occupancy image into boxes.

#include <filesystem>
#include <vector>

#include "colav/core/result.hpp"
#include "colav/core/types.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {

/// A grey image as occupancy probabilities, row 0 at the top (as stored in the file).
struct OccupancyImage {
  int width = 0;
  int height = 0;
  std::vector<double> occupancy;  ///< width * height values in [0, 1], row by row

  [[nodiscard]] double at(int col, int row) const {
    return occupancy[static_cast<size_t>(row) * static_cast<size_t>(width) +
                     static_cast<size_t>(col)];
  }
};

/// Reads a PGM (P2 or P5, 8 or 16 bit) or PNG image; the occupancy of a pixel of value v is
/// (maxval - v) / maxval, as map_server's with negate 0 (so black is occupied). A colour PNG
/// is read as its luminance, a transparent pixel as white. Errors name the file.
[[nodiscard]] Result<OccupancyImage> readOccupancyImage(const std::filesystem::path& image);

/// Where and how an occupancy image lies in the world.
struct MapPlacement {
  double resolution_m = 0.05;  ///< edge of one pixel
  core::Pose2 origin;          ///< pose of the lower-left corner of the lower-left pixel
  double occupied_thresh = 0.65;
};

/// The occupied pixels (occupancy > occupied_thresh) as boxes, one per run of consecutive
/// occupied pixels in a row. Pixel (col, row), row 0 at the top, has its centre at
/// origin + R(origin.theta) * ((col + 0.5) * res, (height - 1 - row + 0.5) * res); each box has
/// the origin's yaw.
[[nodiscard]] std::vector<Shape> occupiedBoxes(const OccupancyImage& image,
                                               const MapPlacement& placement);

}  // namespace colav::sim
