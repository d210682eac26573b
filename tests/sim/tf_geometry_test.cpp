// The geometry a 3D panel (Foxglove's, Lichtblick's) draws from a recording, as it draws it:
// every /scan end point (foxglove.LaserScan in `laser`, its beams evenly spread from start_angle
// to end_angle), taken through the /tf of the same cycle (odom -> base_link -> laser, full
// quaternions) into odom, lands on a laser-hit cell of the /grid of that cycle (foxglove.Grid,
// base64 cells, its own pose), or next to one (within one cell: a hit on a cell's edge). The
// recording and the live view write the same messages (Recorder's tap), so this holds for both.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "colav/core/occupancy_grid.hpp"
#include "colav/sim/mcap_chunked.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "colav/sim/scenario.hpp"

namespace colav::sim {
namespace {

using nlohmann::json;

const std::filesystem::path kScenarios =
    std::filesystem::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

/// A rigid transform in 3D: a translation and a unit quaternion (x, y, z, w).
struct Rigid {
  std::array<double, 3> t{0, 0, 0};
  std::array<double, 4> q{0, 0, 0, 1};

  [[nodiscard]] std::array<double, 3> rotate(const std::array<double, 3>& v) const {
    const auto [x, y, z, w] = q;
    // v + 2 w (u x v) + 2 u x (u x v), u the quaternion's vector part.
    const std::array<double, 3> c{y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]};
    const std::array<double, 3> cc{y * c[2] - z * c[1], z * c[0] - x * c[2], x * c[1] - y * c[0]};
    return {v[0] + 2 * (w * c[0] + cc[0]), v[1] + 2 * (w * c[1] + cc[1]),
            v[2] + 2 * (w * c[2] + cc[2])};
  }
  [[nodiscard]] std::array<double, 3> apply(const std::array<double, 3>& v) const {
    const auto r = rotate(v);
    return {r[0] + t[0], r[1] + t[1], r[2] + t[2]};
  }
  [[nodiscard]] Rigid inverse() const {
    Rigid i;
    i.q = {-q[0], -q[1], -q[2], q[3]};
    const auto r = i.rotate(t);
    i.t = {-r[0], -r[1], -r[2]};
    return i;
  }
};

Rigid fromPose(const json& position, const json& orientation) {
  Rigid r;
  r.t = {position["x"].get<double>(), position["y"].get<double>(), position["z"].get<double>()};
  r.q = {orientation["x"].get<double>(), orientation["y"].get<double>(),
         orientation["z"].get<double>(), orientation["w"].get<double>()};
  return r;
}

std::string unbase64(const std::string& s) {
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    else if (c >= '0' && c <= '9') v = c - '0' + 52;
    else if (c == '+') v = 62;
    else if (c == '/') v = 63;
    if (v < 0) continue;  // '=' padding
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

/// Records a drive of `scenario_file` to `file` as colav-sim run --record does.
void record(const std::filesystem::path& scenario_file, const std::filesystem::path& file) {
  auto s = loadScenario(scenario_file);
  ASSERT_TRUE(s.ok()) << s.error().message;
  std::ifstream in(scenario_file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto rec = Recorder::create(file, s->name, text, "simulator");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  RunHooks hooks;
  hooks.on_command = [r = rec.value().get()](const CycleRecord& c) { r->cycle(c); };
  const RunReport report = runScenario(s.value(), s->params, hooks);
  ASSERT_TRUE(rec.value()->close(&report).ok());
}

TEST(TfGeometry, EveryScanEndPointThroughTfLandsOnAHitCellOfTheSameCyclesGrid) {
  const auto file = std::filesystem::path(testing::TempDir()) / "tf_geometry.mcap";
  // doorway: walls at many angles and distances, the robot turning on its way.
  record(kScenarios / "doorway.yaml", file);
  std::map<std::uint64_t, json> scans, tfs, grids;  // by log time: one cycle's
  auto read =
      readMcapChunked(file, [&](const io::McapChannel& c, const io::McapMessage& m) -> Status {
        if (c.topic == "/scan") scans[m.log_time_ns] = json::parse(m.data);
        if (c.topic == "/tf") tfs[m.log_time_ns] = json::parse(m.data);
        if (c.topic == "/grid") grids[m.log_time_ns] = json::parse(m.data);
        return {};
      });
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_TRUE(read->complete) << read->problem;
  ASSERT_GE(grids.size(), 5u);  // once a second
  std::size_t points = 0, on_hit = 0, outside = 0, cycles = 0;
  std::string first_miss;
  for (const auto& [t, grid] : grids) {
    ASSERT_EQ(scans.count(t), 1u) << "no scan with the grid at " << t;
    ASSERT_EQ(tfs.count(t), 1u) << "no /tf with the grid at " << t;
    const json& scan = scans[t];
    ASSERT_EQ(scan["frame_id"], "laser");
    ASSERT_EQ(grid["frame_id"], "odom");
    // The transforms of the cycle, by their frames: odom -> base_link -> laser.
    Rigid odom_base, base_laser;
    int found = 0;
    for (const json& tr : tfs[t]["transforms"]) {
      const Rigid r = fromPose(tr["translation"], tr["rotation"]);
      if (tr["parent_frame_id"] == "odom" && tr["child_frame_id"] == "base_link") {
        odom_base = r;
        ++found;
      }
      if (tr["parent_frame_id"] == "base_link" && tr["child_frame_id"] == "laser") {
        base_laser = r;
        ++found;
      }
    }
    ASSERT_EQ(found, 2) << "a /tf without odom->base_link and base_link->laser at " << t;
    const Rigid laser_pose = fromPose(scan["pose"]["position"], scan["pose"]["orientation"]);
    const Rigid grid_inv =
        fromPose(grid["pose"]["position"], grid["pose"]["orientation"]).inverse();
    const std::string cells = unbase64(grid["data"].get<std::string>());
    const int columns = grid["column_count"].get<int>();
    const double cell_x = grid["cell_size"]["x"].get<double>(),
                 cell_y = grid["cell_size"]["y"].get<double>();
    const int row_stride = grid["row_stride"].get<int>(),
              cell_stride = grid["cell_stride"].get<int>();
    const int rows = static_cast<int>(cells.size()) / row_stride;
    const auto at = [&](int col, int row) {
      return static_cast<std::uint8_t>(
          cells[static_cast<std::size_t>(row * row_stride + col * cell_stride)]);
    };
    const auto& ranges = scan["ranges"];
    const double a0 = scan["start_angle"].get<double>(), a1 = scan["end_angle"].get<double>();
    const std::size_t n = ranges.size();
    ASSERT_GT(n, 1u);
    ++cycles;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = ranges[i].get<double>();
      if (!(r > 0.0 && r <= 10.0)) continue;  // no return (doorway's laser reaches 10 m)
      const double a = a0 + (a1 - a0) * static_cast<double>(i) / static_cast<double>(n - 1);
      const auto p = grid_inv.apply(odom_base.apply(
          base_laser.apply(laser_pose.apply({r * std::cos(a), r * std::sin(a), 0.0}))));
      const int col = static_cast<int>(std::floor(p[0] / cell_x)),
                row = static_cast<int>(std::floor(p[1] / cell_y));
      if (col < 1 || row < 1 || col >= columns - 1 || row >= rows - 1) {
        ++outside;  // beyond the grid (or on its border): nothing to compare with
        continue;
      }
      ++points;
      bool hit = false;
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        for (int dx = -1; dx <= 1 && !hit; ++dx) hit = at(col + dx, row + dy) == core::kHit;
      }
      if (hit) {
        ++on_hit;
      } else if (first_miss.empty()) {
        first_miss = "t " + std::to_string(t) + " ns, beam " + std::to_string(i) + " (range " +
                     std::to_string(r) + " m) at cell " + std::to_string(col) + "," +
                     std::to_string(row);
      }
    }
  }
  std::printf(
      "%zu grids, %zu scan end points inside them (%zu outside), %zu on or next to a hit cell\n",
      cycles, points, outside, on_hit);
  EXPECT_GT(points, 1000u);
  EXPECT_EQ(on_hit, points) << "first end point off every hit cell: " << first_miss;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace colav::sim
