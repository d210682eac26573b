#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/geometry.hpp"
#include "colav/core/params.hpp"
#include "colav/core/result.hpp"
#include "colav/core/types.hpp"

namespace colav::sim {

using core::Vec2;

/// How an obstacle moves: from `start_s` on it travels from where it stands to each way-point
/// in turn at `speed`; with `loop` it heads back to the first way-point after the last and
/// starts over, else it stops at the last.
struct Motion {
  std::vector<Vec2> waypoints;
  double speed_mps = 0.0;
  double start_s = 0.0;
  bool loop = false;
};

/// One primitive of the world: a circle (a cylinder seen from above) or an oriented box.
struct Shape {
  enum class Kind { kCircle, kBox };
  Kind kind = Kind::kCircle;
  Vec2 center = Vec2::Zero();  ///< at rest, before any motion
  double yaw = 0.0;            ///< boxes only
  double radius = 0.0;         ///< circles only
  Vec2 half = Vec2::Zero();    ///< boxes only: half extents along the box's own axes
};

/// One obstacle of the scenario file: a cylinder or a box is one shape, a wall one box per
/// segment, a map image one box per run of occupied pixels in a row. All its shapes appear and
/// move together; `anchor` is the point that follows the motion's way-points.
struct Obstacle {
  std::vector<Shape> shapes;
  Vec2 anchor = Vec2::Zero();
  std::optional<double> appear_at_s;  ///< absent until then
  std::optional<Motion> motion;
  std::string where;  ///< "file:line" of its entry, for messages
};

/// The simulated robot: its body and limits (core::RobotLimits, where they and their defaults
/// live; a round robot, `shape: circle`, has a radius) and where it starts.
struct RobotSpec : core::RobotLimits {
  core::Pose2 start;

  /// The robot's outline, the one footprint of the drive (the runner's judge, the simulated
  /// robot's contacts, the studio's drawing): the circle of a round robot, else the
  /// length-by-width rectangle.
  [[nodiscard]] core::Footprint footprint() const {
    return {0.5 * length_m, 0.5 * width_m, radius_m};
  }
};

struct LaserSpec {
  int beams = 360;
  double fov_rad = 2.0 * M_PI;  ///< centred on the heading
  double max_range_m = 10.0;
  double rate_hz = 10.0;
  double noise_std_m = 0.01;
  core::Pose2 offset;                         ///< mounting pose on the robot
  std::vector<core::AngleSector> blind_sectors;  ///< radians, laser frame, from < to
};

struct GoalSpec {
  Vec2 position = Vec2::Zero();
  double tolerance_m = 0.25;
  std::optional<double> yaw;  ///< a final heading is required when set
};

enum class Expectation { kReached, kStuck };

/// A scenario file as ../shared/design/SCENARIO.md defines it, checked and with every default
/// filled in.
struct Scenario {
  std::filesystem::path file;  ///< where it was read from (empty when parsed from text)
  std::string name;            ///< the file's stem when the file names none
  double duration_s = 60.0;
  std::uint64_t seed = 0;
  std::vector<Obstacle> obstacles;
  RobotSpec robot;
  LaserSpec laser;
  GoalSpec goal;
  /// The planner's parameters: the defaults, then the robot's footprint and limits, the goal's
  /// tolerance and the laser's blind sectors, then the file's `params:`.
  core::Params params;
  Expectation expect = Expectation::kReached;
  std::optional<double> reference_path_length_m;
  double stuck_after_s = 30.0;
};

/// The limits of a scenario (resources/guide/formats.md): a file beyond one is refused with the
/// limit named, before anything is allocated for it.
inline constexpr double kMaxScenarioMagnitude = 1e5;  ///< |value| of a coordinate, length, speed
inline constexpr double kMaxDuration_s = 86400.0;     ///< duration_s and stuck_after_s: a day
inline constexpr double kMaxLaserRate_hz = 100.0;     ///< the simulator's 10 ms step
inline constexpr int kMaxLaserBeams = 100000;
inline constexpr std::size_t kMaxObstacles = 100000;
inline constexpr std::size_t kMaxWallPoints = 100000;  ///< points of one wall
inline constexpr std::size_t kMaxWaypoints = 10000;    ///< way-points of one motion
inline constexpr std::size_t kMaxBlindSectors = 64;
/// Circles and boxes of the whole world, a map image's boxes (merged runs of pixels) included.
inline constexpr std::size_t kMaxShapes = 1000000;

/// Reads and checks a scenario file, against its schema (scenario.cpp), with colav_io's one YAML
/// reader. Errors name the file, the line and column, the key and what was expected
/// ("barn_000.yaml:12:17: world.obstacles[3].radius: expected a positive number, got -1");
/// an unknown key is an error. Required: `version: 1`, robot.start {x, y} and goal {x, y}, an
/// obstacle's own geometry (x, y, radius / size_x, size_y / points) and a map's image and
/// resolution; everything else has the default of the structs above. A map image's path is
/// relative to the file's folder.
[[nodiscard]] Result<Scenario> loadScenario(const std::filesystem::path& path);

/// The same for scenario text; `source_name` stands for the file in errors, and relative map
/// image paths resolve against `base_dir`.
[[nodiscard]] Result<Scenario> parseScenario(std::string_view yaml_text,
                                             std::string_view source_name,
                                             const std::filesystem::path& base_dir = {});

/// Checks that `params` raises no limit above what the robot can do (a parameter file or a
/// --set may tighten the robot's limits, never loosen them); the error names the parameter.
/// The speeds and accelerations must not exceed the robot's (max_vy: its max_v, omni only), the
/// footprint (length, width, a radius, track_width) must not be smaller, the drive must match;
/// a round robot's footprint is a radius at least its own, or a rectangle that holds it.
[[nodiscard]] Status checkParamsAgainstRobot(const core::Params& params, const RobotSpec& robot);

[[nodiscard]] std::string_view toString(Expectation expectation);

}  // namespace colav::sim
