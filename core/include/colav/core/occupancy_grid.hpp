#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "colav/core/types.hpp"

namespace colav::core {

/// What a grid cell holds. Values below kOccupied are passable for the robot's centre.
enum CellValue : std::uint8_t {
  kFree = 0,
  kExit = 1,      ///< inside an ellipse, but on a way out from an occupied start
  kOccupied = 2,  ///< inside an obstacle's ellipse
  kHit = 3,       ///< a laser hit lies in this cell (occupied too)
};

struct Cell {
  int x = 0;
  int y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

/// A robot-centred occupancy grid, axis-aligned with the odometry frame. Cell (0, 0) has its
/// lower-left corner at `origin()`; x grows to the right, y upwards.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(int width, int height, double cell_size_m, Vec2 origin = Vec2::Zero()) {
    reset(width, height, cell_size_m, origin);
  }

  /// Resizes (allocating only when it grows) and marks every cell free.
  void reset(int width, int height, double cell_size_m, Vec2 origin);
  void fill(std::uint8_t value);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double cellSize() const { return cell_; }
  [[nodiscard]] const Vec2& origin() const { return origin_; }
  [[nodiscard]] int size() const { return width_ * height_; }

  [[nodiscard]] bool contains(int x, int y) const {
    return x >= 0 && y >= 0 && x < width_ && y < height_;
  }
  [[nodiscard]] bool contains(Cell c) const { return contains(c.x, c.y); }
  [[nodiscard]] int index(Cell c) const { return c.y * width_ + c.x; }
  [[nodiscard]] Cell cellOf(int index) const { return {index % width_, index / width_}; }

  [[nodiscard]] std::uint8_t at(int x, int y) const { return cells_[y * width_ + x]; }
  [[nodiscard]] std::uint8_t at(Cell c) const { return at(c.x, c.y); }
  void set(int x, int y, std::uint8_t v) { cells_[y * width_ + x] = v; }
  void set(Cell c, std::uint8_t v) { set(c.x, c.y, v); }
  /// Inside the grid and passable for the robot's centre.
  [[nodiscard]] bool passable(int x, int y) const { return contains(x, y) && at(x, y) < kOccupied; }
  [[nodiscard]] bool passable(Cell c) const { return passable(c.x, c.y); }

  /// The cells, row by row. kPadding bytes that belong to no cell follow the last one, so that
  /// a row's cells can be raised in whole 16-byte blocks up to the grid's very end.
  static constexpr int kPadding = 16;
  [[nodiscard]] std::uint8_t* data() { return cells_.data(); }
  [[nodiscard]] const std::uint8_t* data() const { return cells_.data(); }

  /// The cell holding a point in the odometry frame (possibly outside the grid).
  [[nodiscard]] Cell cellAt(const Vec2& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / cell_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / cell_))};
  }
  /// The centre of a cell in the odometry frame.
  [[nodiscard]] Vec2 center(Cell c) const {
    return {origin_.x() + (c.x + 0.5) * cell_, origin_.y() + (c.y + 0.5) * cell_};
  }
  /// Point in grid units (cell edge = 1, origin at the corner of cell (0, 0)).
  [[nodiscard]] Vec2 toGrid(const Vec2& p) const { return (p - origin_) / cell_; }
  [[nodiscard]] Vec2 fromGrid(const Vec2& g) const { return origin_ + g * cell_; }

 private:
  int width_ = 0;
  int height_ = 0;
  double cell_ = 0.05;
  Vec2 origin_ = Vec2::Zero();
  std::vector<std::uint8_t> cells_;
};

}  // namespace colav::core
