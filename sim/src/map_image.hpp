#pragma once

// Private to colav_sim: reads a ROS map_server style occupancy image into boxes.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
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

/// The largest image read: 4096 x 4096 pixels (checked against the header before any pixel is
/// decoded or allocated); the file itself at most io::kMaxImageBytes.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 24;

/// Reads a PGM (P2 or P5, 8 or 16 bit) or PNG image; the occupancy of a pixel of value v is
/// (maxval - v) / maxval, as map_server's with negate 0 (so black is occupied). A colour PNG
/// is read as its luminance, a transparent pixel as white. Errors name the file and, for a PGM,
/// the byte offset; anything after the pixels is an error.
[[nodiscard]] Result<OccupancyImage> readOccupancyImage(const std::filesystem::path& image);

/// The same for an image's bytes; `name` stands for the file in errors.
[[nodiscard]] Result<OccupancyImage> decodeOccupancyImage(std::string_view data,
                                                          const std::string& name);

/// Where and how an occupancy image lies in the world.
struct MapPlacement {
  double resolution_m = 0.05;  ///< edge of one pixel
  core::Pose2 origin;          ///< pose of the lower-left corner of the lower-left pixel
  double occupied_thresh = 0.65;
};

/// The occupied pixels (occupancy > occupied_thresh) as boxes: runs of consecutive occupied
/// pixels in a row, and a run merged with the same run (same first and last column) in the rows
/// below it, in one pass (linear in the pixels). Pixel (col, row), row 0 at the top, has its
/// centre at origin + R(origin.theta) * ((col + 0.5) * res, (height - 1 - row + 0.5) * res);
/// each box has the origin's yaw. More than `max_boxes` boxes is an error.
[[nodiscard]] Result<std::vector<Shape>> occupiedBoxes(const OccupancyImage& image,
                                                       const MapPlacement& placement,
                                                       std::size_t max_boxes);

}  // namespace colav::sim
