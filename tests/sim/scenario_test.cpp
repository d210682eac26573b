#include "colav/sim/scenario.hpp"
#include "colav/sim/resources.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fixtures/shared_data.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using core::ParamKind;
using core::Params;

constexpr double kDeg = M_PI / 180.0;
const fs::path kData = fs::path(COLAV_SOURCE_DIR) / "tests" / "sim" / "data";

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

bool inside(const Shape& s, const Vec2& p) {
  if (s.kind == Shape::Kind::kCircle) return (p - s.center).norm() <= s.radius;
  const Vec2 d = p - s.center;
  const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
  const Vec2 local(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());
  return std::abs(local.x()) <= s.half.x() + 1e-12 && std::abs(local.y()) <= s.half.y() + 1e-12;
}

bool insideAny(const std::vector<Shape>& shapes, const Vec2& p) {
  for (const auto& s : shapes) {
    if (inside(s, p)) return true;
  }
  return false;
}

/// The error of a scenario that must not load.
std::string errorOf(const std::string& yaml, const fs::path& base_dir = {}) {
  const Result<Scenario> s = parseScenario(yaml, "bad.yaml", base_dir);
  EXPECT_FALSE(s.ok()) << yaml;
  return s.ok() ? std::string() : s.error().message;
}

// Lines 1-3 of most inline scenarios: what every scenario needs.
const std::string kHead = "version: 1\nrobot: {start: {x: 0, y: 0}}\ngoal: {x: 5, y: 0}\n";

void expectDefaultParamsExceptGoalTolerance(const Params& p, double goal_tolerance) {
  const Params d;
  for (const auto& spec : core::parameterTable()) {
    if (spec.kind == ParamKind::kSectors || spec.name == "goal_tolerance") continue;
    EXPECT_EQ(core::paramValue(p, spec), core::paramValue(d, spec)) << spec.name;
  }
  EXPECT_TRUE(p.blind_sectors.empty());
  EXPECT_EQ(p.goal_tolerance_m, goal_tolerance);
}

TEST(Scenario, DesignExampleLoadsAsWritten) {
  const fs::path path = kData / "example.yaml";
  const Result<Scenario> r = loadScenario(path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Scenario& s = r.value();
  EXPECT_EQ(s.file, path);
  EXPECT_EQ(s.name, "doorway_fast");
  EXPECT_EQ(s.duration_s, 60.0);
  EXPECT_EQ(s.seed, 7u);

  ASSERT_EQ(s.obstacles.size(), 6u);  // five listed, then the map
  const Obstacle& cyl = s.obstacles[0];
  ASSERT_EQ(cyl.shapes.size(), 1u);
  EXPECT_EQ(cyl.shapes[0].kind, Shape::Kind::kCircle);
  EXPECT_EQ(cyl.shapes[0].center, Vec2(1.0, 2.0));
  EXPECT_EQ(cyl.shapes[0].radius, 0.075);
  EXPECT_EQ(cyl.anchor, Vec2(1.0, 2.0));
  EXPECT_FALSE(cyl.appear_at_s.has_value());
  EXPECT_FALSE(cyl.motion.has_value());
  EXPECT_TRUE(has(cyl.where, "example.yaml:7")) << cyl.where;

  const Obstacle& box = s.obstacles[1];
  ASSERT_EQ(box.shapes.size(), 1u);
  EXPECT_EQ(box.shapes[0].kind, Shape::Kind::kBox);
  EXPECT_EQ(box.shapes[0].center, Vec2(3.0, 0.0));
  EXPECT_EQ(box.shapes[0].yaw, 0.3);
  EXPECT_EQ(box.shapes[0].half, Vec2(0.5, 0.1));
  EXPECT_TRUE(has(box.where, "example.yaml:8")) << box.where;

  const Obstacle& wall = s.obstacles[2];
  ASSERT_EQ(wall.shapes.size(), 2u);
  EXPECT_EQ(wall.anchor, Vec2(0.0, 0.0));
  EXPECT_NEAR(wall.shapes[0].center.x(), 2.5, 1e-12);
  EXPECT_NEAR(wall.shapes[0].half.x(), 2.55, 1e-12);
  EXPECT_NEAR(wall.shapes[1].center.y(), 2.0, 1e-12);
  EXPECT_NEAR(wall.shapes[1].yaw, M_PI / 2, 1e-12);

  const Obstacle& sudden = s.obstacles[3];
  ASSERT_TRUE(sudden.appear_at_s.has_value());
  EXPECT_EQ(*sudden.appear_at_s, 3.0);
  EXPECT_EQ(sudden.shapes[0].half, Vec2(0.2, 0.2));
  EXPECT_EQ(sudden.shapes[0].yaw, 0.0);

  const Obstacle& mover = s.obstacles[4];
  EXPECT_EQ(mover.shapes[0].radius, 0.25);
  EXPECT_EQ(mover.anchor, Vec2(4.0, -2.0));
  ASSERT_TRUE(mover.motion.has_value());
  ASSERT_EQ(mover.motion->waypoints.size(), 2u);
  EXPECT_EQ(mover.motion->waypoints[0], Vec2(4.0, -2.0));
  EXPECT_EQ(mover.motion->waypoints[1], Vec2(4.0, 2.0));
  EXPECT_EQ(mover.motion->speed_mps, 0.8);
  EXPECT_EQ(mover.motion->start_s, 1.0);
  EXPECT_TRUE(mover.motion->loop);
  EXPECT_TRUE(has(mover.where, "example.yaml:11")) << mover.where;

  // maps/office.pgm: 3 x 2 pixels, black at the top left and the bottom right.
  const Obstacle& map = s.obstacles[5];
  ASSERT_EQ(map.shapes.size(), 2u);
  EXPECT_FALSE(map.motion.has_value());
  EXPECT_EQ(map.anchor, Vec2(-10.0, -10.0));
  EXPECT_TRUE(insideAny(map.shapes, Vec2(-10.0 + 0.025, -10.0 + 0.075)));   // (0, 0): top left
  EXPECT_TRUE(insideAny(map.shapes, Vec2(-10.0 + 0.125, -10.0 + 0.025)));   // (2, 1)
  EXPECT_FALSE(insideAny(map.shapes, Vec2(-10.0 + 0.025, -10.0 + 0.025)));  // (0, 1)

  EXPECT_EQ(s.robot.drive, core::DriveType::kDifferential);
  EXPECT_EQ(s.robot.length_m, 0.508);
  EXPECT_EQ(s.robot.width_m, 0.430);
  EXPECT_EQ(s.robot.max_v_mps, 2.0);
  EXPECT_EQ(s.robot.max_omega_radps, 3.0);
  EXPECT_EQ(s.robot.max_acc_v_mps2, 2.0);
  EXPECT_EQ(s.robot.max_acc_omega_radps2, 4.0);
  EXPECT_EQ(s.robot.track_width_m, 0.37);
  EXPECT_EQ(s.robot.start.x, -2.25);
  EXPECT_EQ(s.robot.start.y, 3.0);
  EXPECT_EQ(s.robot.start.theta, 1.57);

  EXPECT_EQ(s.laser.beams, 360);
  EXPECT_NEAR(s.laser.fov_rad, 2 * M_PI, 1e-12);
  EXPECT_EQ(s.laser.max_range_m, 10.0);
  EXPECT_EQ(s.laser.rate_hz, 10.0);
  EXPECT_EQ(s.laser.noise_std_m, 0.01);
  EXPECT_EQ(s.laser.offset.x, 0.0);
  EXPECT_EQ(s.laser.offset.theta, 0.0);
  ASSERT_EQ(s.laser.blind_sectors.size(), 1u);
  EXPECT_NEAR(s.laser.blind_sectors[0].from_rad, 170 * kDeg, 1e-12);
  EXPECT_NEAR(s.laser.blind_sectors[0].to_rad, 190 * kDeg, 1e-12);

  EXPECT_EQ(s.goal.position, Vec2(-2.25, 13.0));
  EXPECT_EQ(s.goal.tolerance_m, 1.0);
  EXPECT_FALSE(s.goal.yaw.has_value());
  EXPECT_EQ(s.expect, Expectation::kReached);
  ASSERT_TRUE(s.reference_path_length_m.has_value());
  EXPECT_EQ(*s.reference_path_length_m, 11.3);
  EXPECT_EQ(s.stuck_after_s, 10.0);

  EXPECT_EQ(s.params.track_width_m, 0.37);
  EXPECT_EQ(s.params.goal_tolerance_m, 1.0);
  ASSERT_EQ(s.params.blind_sectors.size(), 1u);
  EXPECT_NEAR(s.params.blind_sectors[0].from_rad, 170 * kDeg, 1e-12);
  EXPECT_NEAR(s.params.blind_sectors[0].to_rad, 190 * kDeg, 1e-12);
}

TEST(Scenario, MinimalFileGetsEveryDefault) {
  const Result<Scenario> r = loadScenario(kData / "minimal.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Scenario& s = r.value();
  const Scenario d;
  EXPECT_EQ(s.name, "minimal");
  EXPECT_EQ(s.duration_s, d.duration_s);
  EXPECT_EQ(s.seed, 0u);
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_EQ(s.robot.drive, d.robot.drive);
  EXPECT_EQ(s.robot.length_m, d.robot.length_m);
  EXPECT_EQ(s.robot.width_m, d.robot.width_m);
  EXPECT_EQ(s.robot.max_v_mps, d.robot.max_v_mps);
  EXPECT_EQ(s.robot.max_omega_radps, d.robot.max_omega_radps);
  EXPECT_EQ(s.robot.max_acc_v_mps2, d.robot.max_acc_v_mps2);
  EXPECT_EQ(s.robot.max_acc_omega_radps2, d.robot.max_acc_omega_radps2);
  EXPECT_EQ(s.robot.track_width_m, 0.0);
  EXPECT_EQ(s.robot.start.x, 1.5);
  EXPECT_EQ(s.robot.start.y, -2.0);
  EXPECT_EQ(s.robot.start.theta, 0.0);
  EXPECT_EQ(s.laser.beams, d.laser.beams);
  EXPECT_EQ(s.laser.fov_rad, d.laser.fov_rad);
  EXPECT_EQ(s.laser.max_range_m, d.laser.max_range_m);
  EXPECT_EQ(s.laser.rate_hz, d.laser.rate_hz);
  EXPECT_EQ(s.laser.noise_std_m, d.laser.noise_std_m);
  EXPECT_TRUE(s.laser.blind_sectors.empty());
  EXPECT_EQ(s.goal.position, Vec2(4.0, 5.0));
  EXPECT_EQ(s.goal.tolerance_m, 0.25);
  EXPECT_FALSE(s.goal.yaw.has_value());
  EXPECT_EQ(s.expect, Expectation::kReached);
  EXPECT_FALSE(s.reference_path_length_m.has_value());
  EXPECT_EQ(s.stuck_after_s, d.stuck_after_s);
  // The default robot is the planner's default robot: only the goal's tolerance differs.
  expectDefaultParamsExceptGoalTolerance(s.params, 0.25);
}

TEST(Scenario, AllBarnWorldsLoad) {
  COLAV_REQUIRE_SHARED_DATA(bench);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(bench / "barn")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const Result<Scenario> r = loadScenario(entry.path());
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Scenario& s = r.value();
    SCOPED_TRACE(entry.path().string());
    EXPECT_EQ(s.name, entry.path().stem().string());
    EXPECT_GT(s.obstacles.size(), 100u);
    EXPECT_EQ(s.laser.beams, 720);
    EXPECT_NEAR(s.laser.fov_rad, 270 * kDeg, 1e-12);
    EXPECT_EQ(s.goal.position, Vec2(-2.25, 13.0));
    EXPECT_EQ(s.goal.tolerance_m, 1.0);
    EXPECT_EQ(s.robot.max_acc_omega_radps2, 6.0);
    EXPECT_EQ(s.params.max_acc_omega_radps2, 6.0);
    EXPECT_EQ(s.params.goal_tolerance_m, 1.0);
    EXPECT_EQ(s.duration_s, 100.0);
    EXPECT_EQ(s.robot.start.y, 3.0);
    for (const auto& o : s.obstacles) {
      ASSERT_EQ(o.shapes.size(), 1u);
      EXPECT_EQ(o.shapes[0].kind, Shape::Kind::kCircle);
      EXPECT_EQ(o.shapes[0].radius, 0.075);
    }
  }
  EXPECT_EQ(files, 50);
}

TEST(Scenario, WallBecomesOneBoxPerSegmentClosingTheCorners) {
  const Result<Scenario> r = parseScenario(
      kHead +
          "world:\n  obstacles:\n    - {type: wall, points: [[0, 0], [2, 0], [2, 1]], "
          "thickness: 0.2}\n    - {type: wall, points: [[1, 1], [0, 1]]}\n",
      "wall.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->obstacles.size(), 2u);
  const Obstacle& w = r->obstacles[0];
  EXPECT_EQ(w.anchor, Vec2(0.0, 0.0));
  ASSERT_EQ(w.shapes.size(), 2u);
  EXPECT_EQ(w.shapes[0].kind, Shape::Kind::kBox);
  EXPECT_NEAR(w.shapes[0].center.x(), 1.0, 1e-12);
  EXPECT_NEAR(w.shapes[0].center.y(), 0.0, 1e-12);
  EXPECT_NEAR(w.shapes[0].yaw, 0.0, 1e-12);
  EXPECT_NEAR(w.shapes[0].half.x(), 1.1, 1e-12);
  EXPECT_NEAR(w.shapes[0].half.y(), 0.1, 1e-12);
  EXPECT_NEAR(w.shapes[1].center.x(), 2.0, 1e-12);
  EXPECT_NEAR(w.shapes[1].center.y(), 0.5, 1e-12);
  EXPECT_NEAR(w.shapes[1].yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(w.shapes[1].half.x(), 0.6, 1e-12);
  EXPECT_NEAR(w.shapes[1].half.y(), 0.1, 1e-12);
  // The outer corner at (2, 0) is closed: its far point lies in both boxes.
  EXPECT_TRUE(inside(w.shapes[0], Vec2(2.099, -0.099)));
  EXPECT_TRUE(inside(w.shapes[1], Vec2(2.099, -0.099)));
  EXPECT_FALSE(insideAny(w.shapes, Vec2(2.11, -0.05)));
  // The default thickness, and a segment running towards -x.
  const Obstacle& v = r->obstacles[1];
  ASSERT_EQ(v.shapes.size(), 1u);
  EXPECT_NEAR(v.shapes[0].half.y(), 0.05, 1e-12);
  EXPECT_NEAR(v.shapes[0].half.x(), 0.55, 1e-12);
  EXPECT_NEAR(std::abs(v.shapes[0].yaw), M_PI, 1e-12);
  EXPECT_EQ(v.anchor, Vec2(1.0, 1.0));
}

// tiny.pgm and tiny.png: 5 x 4 pixels, row 0 at the top ('#' occupied at the default 0.65;
// the 100 and the 80 are occupancies 0.61 and 0.69):
//   row 0:   0   0 255 255   0    # # . . #
//   row 1: 255 255 255 255 255    . . . . .
//   row 2: 100 200 255   0   0    . . . # #
//   row 3:  80 255 255 255 255    # . . . .
const bool kTinyOccupied[4][5] = {{true, true, false, false, true},
                                  {false, false, false, false, false},
                                  {false, false, false, true, true},
                                  {true, false, false, false, false}};

void expectTinyMap(const std::string& image) {
  SCOPED_TRACE(image);
  const double res = 0.1, ox = 1.0, oy = -2.0, yaw = 0.5;
  const std::string yaml =
      kHead + "world:\n  map: {image: " + image + ", resolution: 0.1, origin: [1.0, -2.0, 0.5]}\n";
  const Result<Scenario> r = parseScenario(yaml, "map.yaml", kData);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->obstacles.size(), 1u);
  const Obstacle& map = r->obstacles[0];
  EXPECT_EQ(map.shapes.size(), 4u);  // one box per run in a row
  for (const auto& b : map.shapes) {
    EXPECT_EQ(b.kind, Shape::Kind::kBox);
    EXPECT_EQ(b.yaw, yaw);
    EXPECT_NEAR(b.half.y(), 0.05, 1e-12);
  }
  EXPECT_TRUE(has(map.where, "map.yaml:5")) << map.where;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 5; ++col) {
      const double lx = (col + 0.5) * res, ly = (4 - 1 - row + 0.5) * res;
      const Vec2 centre(ox + c * lx - s * ly, oy + s * lx + c * ly);
      EXPECT_EQ(insideAny(map.shapes, centre), kTinyOccupied[row][col])
          << "pixel col " << col << " row " << row;
    }
  }
  // Nothing outside the image.
  EXPECT_FALSE(insideAny(map.shapes, Vec2(ox - 0.05 * c + 0.35 * s, oy - 0.05 * s - 0.35 * c)));
}

TEST(Scenario, MapImagePgmBecomesBoxesInTheirWorldPlaces) {
  expectTinyMap("tiny.pgm");
}
TEST(Scenario, MapImagePngBecomesBoxesInTheirWorldPlaces) {
  expectTinyMap("tiny.png");
}
TEST(Scenario, MapImageAbsolutePath) {
  expectTinyMap((kData / "tiny.pgm").string());
}

TEST(Scenario, MapThresholdAndSixteenBitPgm) {
  const fs::path dir =
      fs::temp_directory_path() / ("colav_scenario_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  {
    // 16-bit binary PGM, 3 x 1: occupancies 0.7, 0.6 and 1.0.
    std::ofstream out(dir / "deep.pgm", std::ios::binary);
    out << "P5\n3 1\n65535\n";
    for (const int v : {19660, 26214, 0}) {
      out.put(static_cast<char>(v >> 8));
      out.put(static_cast<char>(v & 0xff));
    }
  }
  const std::string head = kHead + "world:\n  map: {image: deep.pgm, resolution: 1, ";
  Result<Scenario> r = parseScenario(head + "origin: [0, 0, 0]}\n", "deep.yaml", dir);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->obstacles.size(), 1u);
  ASSERT_EQ(r->obstacles[0].shapes.size(), 2u);  // pixel 1 is free at 0.65: runs [0] and [2]
  EXPECT_EQ(r->obstacles[0].shapes[0].center, Vec2(0.5, 0.5));
  EXPECT_EQ(r->obstacles[0].shapes[1].center, Vec2(2.5, 0.5));
  r = parseScenario(head + "origin: [0, 0, 0], occupied_thresh: 0.5}\n", "deep.yaml", dir);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->obstacles[0].shapes.size(), 1u);  // all three, one run
  EXPECT_EQ(r->obstacles[0].shapes[0].center, Vec2(1.5, 0.5));
  EXPECT_EQ(r->obstacles[0].shapes[0].half, Vec2(1.5, 0.5));

  const std::string bad = errorOf(head + "occupied_thresh: 1.5}\n", dir);
  EXPECT_TRUE(has(bad, "bad.yaml:5:58: world.map.occupied_thresh: expected a number in (0, 1)"))
      << bad;
  {
    std::ofstream out(dir / "short.pgm", std::ios::binary);
    out << "P2\n3 2\n255\n0 0 0\n0\n";
  }
  const std::string truncated =
      errorOf(kHead + "world:\n  map: {image: short.pgm, resolution: 1}\n", dir);
  EXPECT_TRUE(has(truncated, "bad.yaml:5:16: world.map.image: ")) << truncated;
  EXPECT_TRUE(has(truncated, "short.pgm: the pixel data ends after 4 of 6 pixels")) << truncated;
  fs::remove_all(dir);
}

TEST(Scenario, ParamsFollowTheRobotGoalAndLaser) {
  const Result<Scenario> r = parseScenario(
      "version: 1\n"
      "robot: {drive: omni, length: 0.6, width: 0.5, max_v: 0.8, max_omega: 2, max_acc_v: 1,\n"
      "        max_acc_omega: 3, start: {x: 0, y: 0, yaw: 0.5}}\n"
      "laser: {offset: [0.1, 0, 1.0], blind_sectors_deg: [[-10, 20]], fov_deg: 180}\n"
      "goal: {x: 1, y: 2, tolerance: 0.3, yaw: -1}\n"
      "params: {l_sec: 0.1, max_v: 0.7}\n"
      "expect: stuck\n",
      "dir/omni_case.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Scenario& s = r.value();
  EXPECT_EQ(s.name, "omni_case");
  EXPECT_TRUE(s.file.empty());
  EXPECT_EQ(s.expect, Expectation::kStuck);
  EXPECT_EQ(s.params.drive, core::DriveType::kOmni);
  EXPECT_EQ(s.params.length_m, 0.6);
  EXPECT_EQ(s.params.width_m, 0.5);
  EXPECT_EQ(s.params.max_v_mps, 0.7);   // tightened by params:
  EXPECT_EQ(s.params.max_vy_mps, 0.8);  // min(default 1, the robot's max_v)
  EXPECT_EQ(s.params.max_omega_radps, 2.0);
  EXPECT_EQ(s.params.max_acc_v_mps2, 1.0);
  EXPECT_EQ(s.params.max_acc_omega_radps2, 3.0);
  EXPECT_EQ(s.params.goal_tolerance_m, 0.3);
  EXPECT_EQ(s.params.l_sec_m, 0.1);
  ASSERT_TRUE(s.goal.yaw.has_value());
  EXPECT_EQ(*s.goal.yaw, -1.0);
  EXPECT_NEAR(s.laser.fov_rad, M_PI, 1e-12);
  EXPECT_EQ(s.laser.offset.x, 0.1);
  ASSERT_EQ(s.laser.blind_sectors.size(), 1u);
  EXPECT_NEAR(s.laser.blind_sectors[0].from_rad, -10 * kDeg, 1e-12);  // the laser's frame
  ASSERT_EQ(s.params.blind_sectors.size(), 1u);
  EXPECT_NEAR(s.params.blind_sectors[0].from_rad, -10 * kDeg + 1.0, 1e-12);  // the robot's
  EXPECT_NEAR(s.params.blind_sectors[0].to_rad, 20 * kDeg + 1.0, 1e-12);
  EXPECT_EQ(toString(Expectation::kStuck), "stuck");
  EXPECT_EQ(toString(Expectation::kReached), "reached");
}

TEST(Scenario, CheckParamsAgainstRobotNamesTheParameter) {
  RobotSpec robot;
  Params p;
  EXPECT_TRUE(checkParamsAgainstRobot(p, robot).ok());
  p.max_v_mps = 2.5;
  Status st = checkParamsAgainstRobot(p, robot);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(has(st.error().message, "'max_v' (2.5 m/s)")) << st.error().message;
  EXPECT_TRUE(has(st.error().message, "robot's max_v (2 m/s)")) << st.error().message;
  p = Params{};
  p.width_m = 0.4;
  st = checkParamsAgainstRobot(p, robot);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(has(st.error().message, "'width' (0.4 m) must not be smaller")) << st.error().message;
  EXPECT_TRUE(has(st.error().message, "0.43 m")) << st.error().message;
  p = Params{};
  p.max_acc_omega_radps2 = 4.5;
  EXPECT_TRUE(has(checkParamsAgainstRobot(p, robot).error().message, "'max_acc_omega'"));
  p = Params{};
  p.max_omega_radps = 1.0;  // tightening is fine
  p.length_m = 0.6;         // and so is a larger footprint
  EXPECT_TRUE(checkParamsAgainstRobot(p, robot).ok());
  robot.drive = core::DriveType::kOmni;
  robot.max_v_mps = 0.5;
  p = Params{};
  p.drive = core::DriveType::kOmni;
  p.max_v_mps = 0.5;
  p.max_vy_mps = 0.6;
  st = checkParamsAgainstRobot(p, robot);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(has(st.error().message, "'max_vy' (0.6 m/s)")) << st.error().message;
  p.max_vy_mps = 0.5;
  EXPECT_TRUE(checkParamsAgainstRobot(p, robot).ok());
  p.drive = core::DriveType::kDifferential;
  EXPECT_TRUE(has(checkParamsAgainstRobot(p, robot).error().message, "'drive'"));
}

TEST(Scenario, ARoundRobotIsItsCircleForTheSimulatorAndThePlanner) {
  const Result<Scenario> r = parseScenario(
      "version: 1\nrobot:\n  shape: circle\n  radius: 0.26\n  max_v: 1.0\n"
      "  start: {x: 0, y: 0}\ngoal: {x: 5, y: 0}\n",
      "b21.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Scenario& s = r.value();
  EXPECT_EQ(s.robot.radius_m, 0.26);
  EXPECT_EQ(s.robot.length_m, 0.52);  // its diameter, both ways
  EXPECT_EQ(s.robot.width_m, 0.52);
  const core::Footprint fp = s.robot.footprint();
  EXPECT_TRUE(fp.isCircle());
  EXPECT_EQ(fp.radius, 0.26);
  EXPECT_EQ(s.params.radius_m, 0.26);  // the planner's footprint is the same circle
  EXPECT_EQ(s.params.halfLength(), 0.26);
  EXPECT_EQ(s.params.halfWidth(), 0.26);
  // A box robot stays a box; shape: box says so explicitly.
  const Result<Scenario> box = parseScenario(
      "version: 1\nrobot: {shape: box, length: 0.6, start: {x: 0, y: 0}}\ngoal: {x: 5, y: 0}\n",
      "box.yaml");
  ASSERT_TRUE(box.ok()) << box.error().message;
  EXPECT_FALSE(box->robot.footprint().isCircle());
  EXPECT_EQ(box->robot.footprint().half_length, 0.3);
  EXPECT_EQ(box->params.radius_m, 0.0);

  // The planner's footprint may be larger, never smaller: a circle at least its own, or a
  // rectangle that holds it.
  RobotSpec round = s.robot;
  Params p = s.params;
  p.radius_m = 0.3;
  EXPECT_TRUE(checkParamsAgainstRobot(p, round).ok());
  p.radius_m = 0.25;
  Status st = checkParamsAgainstRobot(p, round);
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(has(st.error().message, "'radius' (0.25 m) must not be smaller than the robot's "
                                      "radius (0.26 m)"))
      << st.error().message;
  p.radius_m = 0.0;  // a rectangle of its diameter holds it
  EXPECT_TRUE(checkParamsAgainstRobot(p, round).ok());
  p.width_m = 0.5;
  EXPECT_TRUE(has(checkParamsAgainstRobot(p, round).error().message, "'width' (0.5 m)"));
  // A file's params: may not shrink it either, and the error is at the line that does.
  const std::string e = errorOf(
      "version: 1\nrobot:\n  shape: circle\n  radius: 0.26\n  start: {x: 0, y: 0}\n"
      "goal: {x: 5, y: 0}\nparams:\n  radius: 0.2\n");
  EXPECT_TRUE(has(e, "bad.yaml:8:3: params.radius: parameter 'radius' (0.2 m) must not be smaller"))
      << e;
}

TEST(ScenarioErrors, ARoundRobotHasARadiusAndNothingElse) {
  const std::string head = "version: 1\ngoal: {x: 5, y: 0}\nrobot:\n  start: {x: 0, y: 0}\n";
  std::string e = errorOf(head + "  shape: circle\n");
  EXPECT_TRUE(
      has(e, "bad.yaml:3:1: robot.radius: required key missing (expected a positive number)"))
      << e;
  e = errorOf(head + "  shape: circle\n  radius: -0.2\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:11: robot.radius: expected a positive number, got -0.2")) << e;
  e = errorOf(head + "  shape: circle\n  radius: 2\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:11: robot.radius: expected a radius of at most 1.5 m")) << e;
  e = errorOf(head + "  shape: circle\n  radius: 0.3\n  length: 0.5\n");
  EXPECT_TRUE(has(e, "bad.yaml:7:3: robot.length: a round robot (shape: circle) has a radius, "
                     "not a length"))
      << e;
  e = errorOf(head + "  radius: 0.3\n");
  EXPECT_TRUE(has(e, "bad.yaml:5:3: robot.radius: a radius applies to a round robot only")) << e;
  e = errorOf(head + "  shape: round\n  radius: 0.3\n");
  EXPECT_TRUE(has(e, "bad.yaml:5:10: robot.shape: expected box or circle, got 'round'")) << e;
}

TEST(ScenarioErrors, FileNotFound) {
  const Result<Scenario> r = loadScenario("/nonexistent/colav/nowhere.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has(r.error().message, "/nonexistent/colav/nowhere.yaml: cannot open"))
      << r.error().message;
}

TEST(ScenarioErrors, MalformedYaml) {
  const std::string e = errorOf("version: 1\nrobot: {start: {x: 0, y: 0}\ngoal: [1, 2\n");
  EXPECT_TRUE(has(e, "bad.yaml:")) << e;
  EXPECT_TRUE(has(e, "malformed YAML")) << e;
  const std::string tab = errorOf("version: 1\nrobot:\n  start: {x: 0, y: 0}\n   max_v: 1\n");
  EXPECT_TRUE(has(tab, "bad.yaml:4:4: malformed YAML")) << tab;
}

TEST(ScenarioErrors, EmptyOrNotAMap) {
  EXPECT_TRUE(has(errorOf(""), "bad.yaml:1:1: the file is empty"));
  EXPECT_TRUE(has(errorOf("- 1\n- 2\n"), "bad.yaml:1:1: expected a map"));
}

TEST(ScenarioErrors, Version) {
  std::string e = errorOf("robot: {start: {x: 0, y: 0}}\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:1:1: version: required key missing")) << e;
  e = errorOf("goal: {x: 5, y: 0}\nversion: 2\nrobot: {start: {x: 0, y: 0}}\n");
  EXPECT_TRUE(has(e, "bad.yaml:2:10: version: unsupported version 2")) << e;
  e = errorOf("version: one\nrobot: {start: {x: 0, y: 0}}\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:1:10: version: expected 1, got 'one'")) << e;
}

TEST(ScenarioErrors, UnknownKeyAtTheTopLevel) {
  const std::string e = errorOf(kHead + "duration: 60\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:1: duration: unknown key 'duration' at the top level")) << e;
  EXPECT_TRUE(has(e, "duration_s")) << e;  // among the expected keys
}

TEST(ScenarioErrors, UnknownKeyInRobot) {
  const std::string e =
      errorOf("version: 1\nrobot:\n  start: {x: 0, y: 0}\n  max_speed: 2\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e,
                  "bad.yaml:4:3: robot.max_speed: unknown key 'max_speed' in robot "
                  "(expected one of: drive, length, width, max_v,"))
      << e;
  const std::string start =
      errorOf("version: 1\nrobot:\n  start: {x: 0, y: 0, z: 1}\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(start, "bad.yaml:3:23: robot.start.z: unknown key 'z' in robot.start")) << start;
}

TEST(ScenarioErrors, UnknownKeyInAnObstacle) {
  const std::string e = errorOf(kHead +
                                "world:\n"
                                "  obstacles:\n"
                                "    - {type: cylinder, x: 1, y: 2, radius: 0.1}\n"
                                "    - {type: cylinder, x: 1, y: 2, radius: 0.1, size_x: 3}\n");
  EXPECT_TRUE(has(e,
                  "bad.yaml:7:49: world.obstacles[1].size_x: unknown key 'size_x' in "
                  "world.obstacles[1], a cylinder (expected one of: type, x, y, radius"))
      << e;
  const std::string motion =
      errorOf(kHead +
              "world:\n  obstacles:\n    - type: box\n      x: 1\n      y: 1\n"
              "      size_x: 1\n      size_y: 1\n      motion:\n        speed: 1\n"
              "        waypoints: [[0, 0]]\n        repeat: true\n");
  EXPECT_TRUE(has(motion, "bad.yaml:14:9: world.obstacles[0].motion.repeat: unknown key"))
      << motion;
}

TEST(ScenarioErrors, WrongTypes) {
  std::string e = errorOf(
      "version: 1\nrobot:\n  max_v: fast\n  start: {x: 0, y: 0}\n"
      "goal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:3:10: robot.max_v: expected a positive number, got 'fast'")) << e;
  e = errorOf(kHead + "laser:\n  beams: 7.5\n");
  EXPECT_TRUE(has(e, "bad.yaml:5:10: laser.beams: expected a whole number of beams >= 1, got 7.5"))
      << e;
  e = errorOf(kHead + "seed: -1\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:7: seed: expected a whole number >= 0, got -1")) << e;
  e = errorOf(kHead + "duration_s: nan\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:13: duration_s: expected a positive number, got nan")) << e;
  e = errorOf("version: 1\nrobot: {start: {x: inf, y: 0}}\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:2:20: robot.start.x: expected a finite number, got inf")) << e;
  e = errorOf(kHead + "laser: {offset: [0, 0]}\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:17: laser.offset: expected an [x, y, yaw] list, got a list of 2"))
      << e;
  e = errorOf(kHead + "robot2: 1\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:1: robot2: unknown key")) << e;
  e = errorOf("version: 1\nrobot: {drive: tank, start: {x: 0, y: 0}}\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:2:16: robot.drive: expected differential or omni, got 'tank'")) << e;
  e = errorOf(kHead + "expect: success\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:9: expect: expected reached or stuck, got 'success'")) << e;
  e = errorOf(kHead + "laser: {fov_deg: 400}\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:18: laser.fov_deg: expected a number of degrees in (0, 360]"))
      << e;
  e = errorOf(kHead + "laser: {blind_sectors_deg: [[10, 20], [190, 170]]}\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:39: laser.blind_sectors_deg[1]: expected from < to")) << e;
  e = errorOf(kHead +
              "world:\n  obstacles:\n    - {type: cylinder, x: 1, y: 1, radius: 1,\n"
              "       motion: {waypoints: [[1, 1]], speed: 1, loop: yes}}\n");
  EXPECT_TRUE(has(e,
                  "bad.yaml:7:54: world.obstacles[0].motion.loop: expected true or false, got "
                  "'yes'"))
      << e;
  e = errorOf(kHead + "world:\n  obstacles: {type: cylinder}\n");
  EXPECT_TRUE(has(e, "bad.yaml:5:14: world.obstacles: expected a list of obstacles, got a map"))
      << e;
  e = errorOf(kHead + "world:\n  obstacles:\n    - {type: wall, points: [[0, 0]]}\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:28: world.obstacles[0].points: expected a list of at least 2"))
      << e;
  e = errorOf(kHead + "world:\n  obstacles:\n    - {type: wall, points: [[0, 0], [0, 0]]}\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:37: world.obstacles[0].points[1]:")) << e;
  e = errorOf(kHead + "name: x\nname: y\n");
  EXPECT_TRUE(has(e, "bad.yaml:5:1: name: key 'name' is given twice (first on line 4)")) << e;
  e = errorOf(kHead +
              "world:\n  obstacles:\n    - {type: cylinder, x: 1, y: 1, radius: 1, "
              "appear_at_s: -2}\n");
  EXPECT_TRUE(
      has(e, "bad.yaml:6:60: world.obstacles[0].appear_at_s: expected a number >= 0, got -2"))
      << e;
}

TEST(ScenarioErrors, MissingGoal) {
  const std::string e = errorOf("version: 1\nrobot: {start: {x: 0, y: 0}}\n");
  EXPECT_TRUE(has(e, "bad.yaml:1:1: goal: required key missing")) << e;
  const std::string y = errorOf("version: 1\nrobot: {start: {x: 0, y: 0}}\ngoal: {x: 1}\n");
  EXPECT_TRUE(has(y, "bad.yaml:3:1: goal.y: required key missing")) << y;
}

TEST(ScenarioErrors, MissingRobotStart) {
  std::string e = errorOf("version: 1\nrobot:\n  max_v: 1\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:2:1: robot.start: required key missing")) << e;
  e = errorOf("version: 1\ngoal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:1:1: robot.start: required key missing")) << e;
}

TEST(ScenarioErrors, BadObstacleType) {
  std::string e = errorOf(kHead + "world:\n  obstacles:\n    - {type: sphere, x: 1, y: 1}\n");
  EXPECT_TRUE(has(e,
                  "bad.yaml:6:14: world.obstacles[0].type: expected cylinder, box or wall, got "
                  "'sphere'"))
      << e;
  e = errorOf(kHead + "world:\n  obstacles:\n    - {x: 1, y: 1}\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:7: world.obstacles[0].type: required key missing")) << e;
}

TEST(ScenarioErrors, NegativeRadius) {
  const std::string e = errorOf(kHead +
                                "world:\n"
                                "  obstacles:\n"
                                "    - {type: cylinder, x: 0, y: 1, radius: 0.5}\n"
                                "    - {type: box, x: 0, y: 1, size_x: 1, size_y: 2}\n"
                                "    - {type: wall, points: [[0, 0], [1, 0]]}\n"
                                "    - {type: cylinder, x: 0, y: 1,\n"
                                "       radius: -1}\n");
  EXPECT_TRUE(
      has(e, "bad.yaml:10:16: world.obstacles[3].radius: expected a positive number, got -1"))
      << e;
  const std::string size = errorOf(
      kHead + "world:\n  obstacles:\n    - {type: box, x: 0, y: 1, size_x: 0, size_y: 2}\n");
  EXPECT_TRUE(
      has(size, "bad.yaml:6:39: world.obstacles[0].size_x: expected a positive number, got 0"))
      << size;
}

TEST(ScenarioErrors, UnknownParameterInParams) {
  const std::string e = errorOf(kHead +
                                "params:\n"
                                "  l_sec: 0.1\n"
                                "  max_speed: 3\n");
  EXPECT_TRUE(has(e, "bad.yaml:6:3: params.max_speed: unknown parameter 'max_speed'")) << e;
  const std::string typo = errorOf(kHead + "params: {l_secc: 0.1}\n");
  EXPECT_TRUE(has(typo,
                  "bad.yaml:4:10: params.l_secc: unknown parameter 'l_secc' (did you mean "
                  "'l_sec'?)"))
      << typo;
  const std::string range = errorOf(kHead + "params:\n  cell_size: 7\n");
  EXPECT_TRUE(has(range, "bad.yaml:5:14: params.cell_size: 7 is outside its range")) << range;
  const std::string list = errorOf(kHead + "params: [1, 2]\n");
  EXPECT_TRUE(has(list, "bad.yaml:4:9: params: expected a map")) << list;
}

TEST(ScenarioErrors, ParamsMayNotRaiseTheRobotsLimits) {
  const std::string e = errorOf(kHead +
                                "params:\n"
                                "  l_sec: 0.1\n"
                                "  max_v: 2.5\n");
  EXPECT_TRUE(has(e,
                  "bad.yaml:6:3: params.max_v: parameter 'max_v' (2.5 m/s) must not exceed "
                  "the robot's max_v (2 m/s)"))
      << e;
  const std::string length = errorOf(kHead + "params: {length: 0.3}\n");
  EXPECT_TRUE(has(length,
                  "bad.yaml:4:10: params.length: parameter 'length' (0.3 m) must not be "
                  "smaller than the robot's length (0.508 m)"))
      << length;
  const std::string drive = errorOf(kHead + "params: {drive: omni}\n");
  EXPECT_TRUE(has(drive, "bad.yaml:4:10: params.drive:")) << drive;
}

TEST(ScenarioErrors, RobotOutsideThePlannersRangesOrRules) {
  std::string e = errorOf(
      "version: 1\nrobot:\n  max_v: 6\n  start: {x: 0, y: 0}\n"
      "goal: {x: 5, y: 0}\n");
  EXPECT_TRUE(has(e, "bad.yaml:3:10: robot.max_v: parameter 'max_v': 6 is outside its range")) << e;
  // A slow robot needs a slower escape speed than the planner's default.
  const std::string slow =
      "version: 1\nrobot: {max_v: 0.1, start: {x: 0, y: 0}}\n"
      "goal: {x: 5, y: 0}\n";
  e = errorOf(slow);
  EXPECT_TRUE(has(e, "bad.yaml:2:1: robot: parameter 'escape_v' must not exceed 'max_v'")) << e;
  const Result<Scenario> ok = parseScenario(slow + "params: {escape_v: 0.05}\n", "slow.yaml");
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  e = errorOf(kHead + "goal2: 1\n");
  EXPECT_TRUE(has(e, "bad.yaml:4:1: goal2: unknown key")) << e;
}

TEST(ScenarioErrors, MissingMapImage) {
  const std::string e = errorOf(kHead +
                                    "world:\n"
                                    "  map:\n"
                                    "    image: maps/nothing_here.pgm\n"
                                    "    resolution: 0.05\n",
                                kData);
  EXPECT_TRUE(has(e, "bad.yaml:6:12: world.map.image: ")) << e;
  EXPECT_TRUE(has(e, "maps/nothing_here.pgm: cannot open the map image: No such file or directory"))
      << e;
  const std::string not_image =
      errorOf(kHead + "world:\n  map: {image: minimal.yaml, resolution: 0.05}\n", kData);
  EXPECT_TRUE(has(not_image, "bad.yaml:5:16: world.map.image: ")) << not_image;
  EXPECT_TRUE(has(not_image, "minimal.yaml: not a PGM (P2 or P5) or PNG image")) << not_image;
  const std::string no_res = errorOf(kHead + "world:\n  map: {image: tiny.pgm}\n", kData);
  EXPECT_TRUE(has(no_res, "bad.yaml:5:3: world.map.resolution: required key missing")) << no_res;
}

}  // namespace
}  // namespace colav::sim

TEST(Resources, ColavDataDirOverridesWhereTheProgramsLookForTheirData) {
  const auto source = colav::sim::resourceFile("scenarios/office.yaml");
  EXPECT_TRUE(std::filesystem::is_regular_file(source)) << source;
  ::setenv("COLAV_DATA_DIR", "/opt/robots/colav-data", 1);
  const auto moved = colav::sim::resourceFile("scenarios/office.yaml");
  const auto scenario = colav::sim::defaultScenario();
  ::unsetenv("COLAV_DATA_DIR");
  EXPECT_EQ(moved, std::filesystem::path("/opt/robots/colav-data/scenarios/office.yaml"));
  EXPECT_EQ(scenario, moved);
  EXPECT_EQ(colav::sim::resourceFile("scenarios/office.yaml"), source);
}
