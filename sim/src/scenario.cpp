#include "colav/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "colav/io/params_yaml.hpp"
#include "colav/io/read_file.hpp"
#include "colav/io/yaml_reader.hpp"
#include "map_image.hpp"

namespace colav::sim {
namespace {

using core::Params;
using io::YamlBound;
using io::YamlEntry;
using io::YamlField;
using io::YamlMap;
using io::YamlSchema;
using io::YamlSign;
using io::YamlType;

constexpr double kRadPerDeg = M_PI / 180.0;

/// The largest magnitudes of numbers, and what the limit is, for messages.
constexpr YamlBound kExtent{kMaxScenarioMagnitude,
                            "the limit of a scenario's coordinates and sizes"};
constexpr YamlBound kDuration{kMaxDuration_s, "the longest drive a scenario may ask for (a day)"};
constexpr YamlBound kPathLength{100 * kMaxScenarioMagnitude,
                                "the longest path a scenario may name"};
constexpr YamlBound kRate{kMaxLaserRate_hz, "a laser's highest rate (the simulator's 10 ms step)"};
constexpr YamlBound kScenarioMay{0.0, "a scenario may have"};

// --- the schema: every key of a scenario file, its type, range and whether it is required ------

// Built field by field: GCC 12 warns (-Wmissing-field-initializers) on designated initializers.
constexpr YamlField field(std::string_view name, YamlType type,
                          std::string_view description = {}) {
  YamlField f;
  f.name = name;
  f.type = type;
  f.description = description;
  return f;
}
constexpr YamlField numberField(std::string_view name, YamlSign sign = YamlSign::kAny) {
  YamlField f = field(name, YamlType::kNumber);
  f.sign = sign;
  return f;
}
constexpr YamlField required(YamlField f) {
  f.required = true;
  return f;
}
constexpr YamlField bounded(YamlField f, YamlBound bound) {
  f.bound = bound;
  return f;
}
/// A value the reader reads itself (a map, a list, a pair), described for messages.
constexpr YamlField valueField(std::string_view name, std::string_view description = {}) {
  return field(name, YamlType::kAny, description);
}
constexpr YamlField choiceField(std::string_view name, std::span<const std::string_view> choices) {
  YamlField f = field(name, YamlType::kChoice);
  f.choices = choices;
  return f;
}
/// A whole number in [min, max], written as digits.
constexpr YamlField wholeField(std::string_view name, std::string_view description,
                               std::uint64_t min, std::uint64_t max) {
  YamlField f = field(name, YamlType::kWholeNumber, description);
  f.min_whole = min;
  f.max_whole = max;
  f.bound = kScenarioMay;
  return f;
}
constexpr YamlSchema schemaOf(std::span<const YamlField> fields) {
  YamlSchema schema;
  schema.fields = fields;
  schema.bound = kExtent;
  return schema;
}

constexpr YamlSign kPositive = YamlSign::kPositive;
constexpr YamlSign kNonNegative = YamlSign::kNonNegative;

constexpr std::array<std::string_view, 2> kExpectations{"reached", "stuck"};
constexpr std::array kTopFields{
    valueField("version", "version: 1"),
    field("name", YamlType::kText, "a name (text)"),
    bounded(numberField("duration_s", kPositive), kDuration),
    wholeField("seed", "a whole number >= 0", 0, UINT64_MAX),
    valueField("world"),
    valueField("robot"),
    valueField("laser"),
    required(valueField("goal", "a map {x, y, tolerance, yaw}")),
    valueField("params"),
    choiceField("expect", kExpectations),
    bounded(numberField("reference_path_length_m", kPositive), kPathLength),
    bounded(numberField("stuck_after_s", kPositive), kDuration)};
constexpr std::array kWorldFields{valueField("obstacles"), valueField("map")};

constexpr std::array<std::string_view, 3> kTypes{"cylinder", "box", "wall"};
constexpr YamlField kTypeField = required(choiceField("type", kTypes));
constexpr std::array kCylinderFields{kTypeField,
                                     required(numberField("x")),
                                     required(numberField("y")),
                                     required(numberField("radius", kPositive)),
                                     numberField("appear_at_s", kNonNegative),
                                     valueField("motion")};
constexpr std::array kBoxFields{kTypeField,
                                required(numberField("x")),
                                required(numberField("y")),
                                numberField("yaw"),
                                required(numberField("size_x", kPositive)),
                                required(numberField("size_y", kPositive)),
                                numberField("appear_at_s", kNonNegative),
                                valueField("motion")};
constexpr std::array kWallFields{
    kTypeField, required(valueField("points", "a list of at least 2 [x, y] points")),
    numberField("thickness", kPositive), numberField("appear_at_s", kNonNegative),
    valueField("motion")};
constexpr std::array kMotionFields{
    required(valueField("waypoints", "a list of one or more [x, y] points")),
    required(numberField("speed", kPositive)), numberField("start_s", kNonNegative),
    field("loop", YamlType::kBool)};
constexpr std::array kMapFields{
    required(field("image", YamlType::kText, "the path of a PGM or PNG image")),
    required(numberField("resolution", kPositive)), valueField("origin", "an [x, y, yaw] list"),
    numberField("occupied_thresh")};
constexpr std::array<std::string_view, 2> kDrives{"differential", "omni"};
constexpr std::array<std::string_view, 2> kShapes{"box", "circle"};
constexpr std::array kRobotFields{choiceField("drive", kDrives),
                                  numberField("length", kPositive),
                                  numberField("width", kPositive),
                                  numberField("max_v", kPositive),
                                  numberField("max_omega", kPositive),
                                  numberField("max_acc_v", kPositive),
                                  numberField("max_acc_omega", kPositive),
                                  numberField("track_width", kNonNegative),
                                  required(valueField("start", "a map {x, y, yaw}")),
                                  choiceField("shape", kShapes),
                                  numberField("radius", kPositive)};
constexpr std::array kStartFields{required(numberField("x")), required(numberField("y")),
                                  numberField("yaw")};
constexpr std::array kLaserFields{
    wholeField("beams", "a whole number of beams >= 1", 1, kMaxLaserBeams),
    numberField("fov_deg", kPositive),
    numberField("max_range", kPositive),
    bounded(numberField("rate_hz", kPositive), kRate),
    numberField("noise_std", kNonNegative),
    valueField("offset", "an [x, y, yaw] list"),
    valueField("blind_sectors_deg", "a list of [from, to] pairs of degrees")};
constexpr std::array kGoalFields{required(numberField("x")), required(numberField("y")),
                                 numberField("tolerance", kPositive), numberField("yaw")};

constexpr YamlSchema kTopSchema = schemaOf(kTopFields);
constexpr YamlSchema kWorldSchema = schemaOf(kWorldFields);
constexpr YamlSchema kCylinderSchema = schemaOf(kCylinderFields);
constexpr YamlSchema kBoxSchema = schemaOf(kBoxFields);
constexpr YamlSchema kWallSchema = schemaOf(kWallFields);
constexpr YamlSchema kMotionSchema = schemaOf(kMotionFields);
constexpr YamlSchema kMapSchema = schemaOf(kMapFields);
constexpr YamlSchema kRobotSchema = schemaOf(kRobotFields);
constexpr YamlSchema kStartSchema = schemaOf(kStartFields);
constexpr YamlSchema kLaserSchema = schemaOf(kLaserFields);
constexpr YamlSchema kGoalSchema = schemaOf(kGoalFields);
/// A coordinate, an item of an [x, y] pair or an [x, y, yaw] list.
constexpr YamlField kCoordinate = numberField("");

/// A number as messages show it: short, and as a person would write it.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

class Reader {
 public:
  Reader(std::string_view source, std::filesystem::path base_dir)
      : source_(source), base_dir_(std::move(base_dir)) {}

  Result<Scenario> read(std::string_view text);

 private:
  /// "file:line" of a node, for an obstacle's `where` (contacts and reports name it).
  [[nodiscard]] std::string where(const YAML::Mark& mark) const {
    return source_ + ":" + std::to_string(mark.is_null() ? 1 : mark.line + 1);
  }
  [[nodiscard]] Error fail(const YAML::Mark& mark, const std::string& path,
                           const std::string& what) const {
    return io::yamlError(source_, mark, path, what);
  }

  /// The map under `key` of `parent`, read with `schema` (empty, placed at the parent, when
  /// absent; placed at its key when given, so a missing entry is reported on the line that names
  /// the map).
  Result<YamlMap> section(const YamlMap& parent, std::string_view key, const YamlSchema& schema,
                          const std::string& context) const {
    const YamlEntry* e = parent.find(key);
    if (e == nullptr) {
      return YamlMap::read(source_, YAML::Node(), parent.mark(), parent.pathOf(key), &schema);
    }
    return YamlMap::read(source_, e->value, e->key.Mark(), parent.pathOf(key), &schema, context);
  }

  /// At most `max` items in the list `v` (checked before any is read).
  Status atMost(const YAML::Node& v, const YAML::Mark& mark, const std::string& path,
                std::size_t max, const std::string& items) const {
    if (!v.IsSequence() || v.size() <= max) return {};
    return fail(mark, path,
                "a list of " + std::to_string(v.size()) + " " + items + ", more than the " +
                    std::to_string(max) + " a scenario may have");
  }

  /// A list of exactly `n` finite numbers ([x, y] or [x, y, yaw]).
  Result<std::vector<double>> tuple(const YamlMap& f, const YAML::Node& v, const YAML::Mark& mark,
                                    const std::string& path, size_t n,
                                    const std::string& expected) const {
    if (!v.IsSequence() || v.size() != n) {
      return fail(mark, path, "expected " + expected + ", got " + io::describeYaml(v));
    }
    std::vector<double> out;
    for (size_t i = 0; i < n; ++i) {
      const YAML::Node item = v[i];
      Result<double> d =
          f.toNumber(item, item.Mark(), path + "[" + std::to_string(i) + "]", kCoordinate);
      if (!d) return d.error();
      out.push_back(d.value());
    }
    return out;
  }

  Result<Vec2> point(const YamlMap& f, const YAML::Node& v, const YAML::Mark& mark,
                     const std::string& path) const {
    Result<std::vector<double>> t = tuple(f, v, mark, path, 2, "an [x, y] pair");
    if (!t) return t.error();
    return Vec2(t.value()[0], t.value()[1]);
  }

  /// A list of at least `min` [x, y] points.
  Result<std::vector<Vec2>> points(const YamlMap& f, std::string_view key, size_t min,
                                   size_t max) const {
    const YamlEntry* e = f.find(key);
    const std::string what = min == 1
                                 ? std::string("a list of one or more [x, y] points")
                                 : "a list of at least " + std::to_string(min) + " [x, y] points";
    if (e == nullptr) return f.missing(key, what);
    const std::string path = f.pathOf(key);
    if (!e->value.IsSequence() || e->value.size() < min) {
      return fail(e->mark(), path, "expected " + what + ", got " + io::describeYaml(e->value));
    }
    if (Status st = atMost(e->value, e->mark(), path, max, "points"); !st) return st.error();
    std::vector<Vec2> out;
    for (size_t i = 0; i < e->value.size(); ++i) {
      const YAML::Node item = e->value[i];
      Result<Vec2> p = point(f, item, item.Mark(), path + "[" + std::to_string(i) + "]");
      if (!p) return p.error();
      out.push_back(p.value());
    }
    return out;
  }

  Result<core::Pose2> pose(const YamlMap& f, std::string_view key, core::Pose2 fallback) const {
    const YamlEntry* e = f.find(key);
    if (e == nullptr) return fallback;
    Result<std::vector<double>> t =
        tuple(f, e->value, e->mark(), f.pathOf(key), 3, "an [x, y, yaw] list");
    if (!t) return t.error();
    return core::Pose2{t.value()[0], t.value()[1], t.value()[2]};
  }

  // --- sections ---------------------------------------------------------------------------
  Status readWorld(const YamlMap& top, Scenario& s) const;
  Status readObstacle(const YAML::Node& node, const std::string& path, Obstacle& out) const;
  Status readMotion(const YamlMap& obstacle, Obstacle& out) const;
  Status readMap(const YamlMap& world, Scenario& s, std::size_t shapes) const;
  Status readRobot(const YamlMap& top, RobotSpec& robot, YamlMap& robot_fields) const;
  Status readLaser(const YamlMap& top, LaserSpec& laser) const;
  Status readGoal(const YamlMap& top, GoalSpec& goal, YamlMap& goal_fields) const;
  Status readParams(const YamlMap& top, const YamlMap& robot_fields, const YamlMap& goal_fields,
                    Scenario& s) const;

  std::string source_;
  std::filesystem::path base_dir_;
};

Status Reader::readObstacle(const YAML::Node& node, const std::string& path, Obstacle& out) const {
  Result<YamlMap> fr = YamlMap::read(source_, node, node.Mark(), path);
  if (!fr) return fr.error();
  YamlMap& f = fr.value();
  if (!node.IsMap()) {
    return fail(node.Mark(), path,
                "expected a map {type: cylinder|box|wall, ...}, got " + io::describeYaml(node));
  }
  f.readWith(kCylinderSchema);  // the type first: it says which keys the others may be
  int type = 0;
  if (Status st = f.choice("type", type); !st) return st;
  const YamlSchema& schema = type == 0 ? kCylinderSchema : type == 1 ? kBoxSchema : kWallSchema;
  if (Status st = f.checkKeys(schema, "in " + path + ", a " + std::string(kTypes[type])); !st) {
    return st;
  }
  out.where = where(node.Mark());

  if (type == 0 || type == 1) {
    Shape shape;
    double x = 0.0, y = 0.0;
    if (Status st = f.number("x", x); !st) return st;
    if (Status st = f.number("y", y); !st) return st;
    shape.center = Vec2(x, y);
    if (type == 0) {
      shape.kind = Shape::Kind::kCircle;
      if (Status st = f.number("radius", shape.radius); !st) return st;
    } else {
      shape.kind = Shape::Kind::kBox;
      double sx = 0.0, sy = 0.0;
      if (Status st = f.number("yaw", shape.yaw); !st) return st;
      if (Status st = f.number("size_x", sx); !st) return st;
      if (Status st = f.number("size_y", sy); !st) return st;
      shape.half = Vec2(0.5 * sx, 0.5 * sy);
    }
    out.shapes.push_back(shape);
    out.anchor = shape.center;
  } else {
    Result<std::vector<Vec2>> pts = points(f, "points", 2, kMaxWallPoints);
    if (!pts) return pts.error();
    double thickness = 0.1;
    if (Status st = f.number("thickness", thickness); !st) return st;
    const std::vector<Vec2>& p = pts.value();
    for (size_t i = 1; i < p.size(); ++i) {
      const Vec2 d = p[i] - p[i - 1];
      const double length = d.norm();
      if (!(length > 0.0)) {
        const YAML::Node item = f.find("points")->value[i];
        return fail(item.Mark(), f.pathOf("points") + "[" + std::to_string(i) + "]",
                    "expected a point other than the one before it (a wall segment needs a "
                    "length)");
      }
      Shape box;
      box.kind = Shape::Kind::kBox;
      box.center = 0.5 * (p[i - 1] + p[i]);
      box.yaw = std::atan2(d.y(), d.x());
      // Half a thickness beyond both ends, so that segments meeting at a corner close it.
      box.half = Vec2(0.5 * length + 0.5 * thickness, 0.5 * thickness);
      out.shapes.push_back(box);
    }
    out.anchor = p.front();
  }

  if (Status st = f.number("appear_at_s", out.appear_at_s); !st) {
    return st;
  }
  return readMotion(f, out);
}

Status Reader::readMotion(const YamlMap& obstacle, Obstacle& out) const {
  if (obstacle.find("motion") == nullptr) return {};
  Result<YamlMap> fr =
      section(obstacle, "motion", kMotionSchema, "in " + obstacle.pathOf("motion"));
  if (!fr) return fr.error();
  const YamlMap& f = fr.value();
  const YamlEntry* e = obstacle.find("motion");
  if (!e->value.IsMap()) {
    return fail(
        e->mark(), f.path(),
        "expected a map {waypoints, speed, start_s, loop}, got " + io::describeYaml(e->value));
  }
  Motion m;
  Result<std::vector<Vec2>> wps = points(f, "waypoints", 1, kMaxWaypoints);
  if (!wps) return wps.error();
  m.waypoints = std::move(wps.value());
  if (Status st = f.number("speed", m.speed_mps); !st) return st;
  if (Status st = f.number("start_s", m.start_s); !st) return st;
  if (Status st = f.boolean("loop", m.loop); !st) return st;
  out.motion = std::move(m);
  return {};
}

Status Reader::readMap(const YamlMap& world, Scenario& s, std::size_t shapes) const {
  const YamlEntry* e = world.find("map");
  if (e == nullptr) return {};
  Result<YamlMap> fr = section(world, "map", kMapSchema, "in world.map");
  if (!fr) return fr.error();
  const YamlMap& f = fr.value();
  if (!e->value.IsMap()) {
    return fail(e->mark(), f.path(),
                "expected a map {image, resolution, origin, occupied_thresh}, got " +
                    io::describeYaml(e->value));
  }
  std::string image;
  if (Status st = f.text("image", image); !st) return st;
  MapPlacement placement;
  if (Status st = f.number("resolution", placement.resolution_m); !st) {
    return st;
  }
  Result<core::Pose2> origin = pose(f, "origin", core::Pose2{});
  if (!origin) return origin.error();
  placement.origin = origin.value();
  if (Status st = f.number("occupied_thresh", placement.occupied_thresh); !st) {
    return st;
  }
  if (!(placement.occupied_thresh > 0.0 && placement.occupied_thresh < 1.0)) {
    const YamlEntry* t = f.find("occupied_thresh");
    return fail(t->mark(), f.pathOf("occupied_thresh"),
                "expected a number in (0, 1), got " + io::describeYaml(t->value));
  }
  std::filesystem::path path(image);
  if (path.is_relative() && !base_dir_.empty()) path = base_dir_ / path;
  const YAML::Mark image_mark = f.find("image")->mark();
  Result<OccupancyImage> img = readOccupancyImage(path);
  if (!img) return fail(image_mark, f.pathOf("image"), img.error().message);
  const OccupancyImage& pixels = img.value();
  const double reach = std::hypot(placement.origin.x, placement.origin.y) +
                       placement.resolution_m * std::hypot(pixels.width, pixels.height);
  if (!(reach <= kMaxScenarioMagnitude)) {
    return fail(image_mark, f.pathOf("image"),
                "the map reaches " + num(reach) + " m from (0, 0), beyond " +
                    num(kMaxScenarioMagnitude) + " m, " + std::string(kExtent.why));
  }
  Obstacle map;
  Result<std::vector<Shape>> boxes = occupiedBoxes(pixels, placement, kMaxShapes - shapes);
  if (!boxes) {
    return fail(image_mark, f.pathOf("image"),
                path.string() + ": " + boxes.error().message + " (the world may hold " +
                    std::to_string(kMaxShapes) + " shapes, " + std::to_string(shapes) +
                    " are obstacles)");
  }
  map.shapes = std::move(boxes).value();
  map.anchor = placement.origin.position();
  map.where = where(e->key.Mark());
  if (!map.shapes.empty()) s.obstacles.push_back(std::move(map));
  return {};
}

Status Reader::readWorld(const YamlMap& top, Scenario& s) const {
  Result<YamlMap> fr = section(top, "world", kWorldSchema, "in world");
  if (!fr) return fr.error();
  const YamlMap& world = fr.value();
  std::size_t shapes = 0;  // circles and boxes so far
  if (const YamlEntry* e = world.find("obstacles"); e != nullptr && !e->value.IsNull()) {
    if (!e->value.IsSequence()) {
      return fail(e->mark(), "world.obstacles",
                  "expected a list of obstacles, got " + io::describeYaml(e->value));
    }
    if (Status st = atMost(e->value, e->mark(), "world.obstacles", kMaxObstacles, "obstacles");
        !st) {
      return st;
    }
    for (size_t i = 0; i < e->value.size(); ++i) {
      Obstacle o;
      const std::string path = "world.obstacles[" + std::to_string(i) + "]";
      if (Status st = readObstacle(e->value[i], path, o); !st) return st;
      shapes += o.shapes.size();
      if (shapes > kMaxShapes) {
        return fail(e->value[i].Mark(), path,
                    "the world's obstacles have " + std::to_string(shapes) +
                        " shapes so far, more than the " + std::to_string(kMaxShapes) +
                        " a scenario may have");
      }
      s.obstacles.push_back(std::move(o));
    }
  }
  return readMap(world, s, shapes);
}

Status Reader::readRobot(const YamlMap& top, RobotSpec& robot, YamlMap& robot_fields) const {
  Result<YamlMap> fr = section(top, "robot", kRobotSchema, "in robot");
  if (!fr) return fr.error();
  const YamlMap& f = fr.value();
  int drive = static_cast<int>(robot.drive);
  if (Status st = f.choice("drive", drive); !st) return st;
  robot.drive = static_cast<core::DriveType>(drive);
  int shape = 0;
  if (Status st = f.choice("shape", shape); !st) return st;
  if (shape == 1) {
    // A round robot has a radius and no length or width (the seed's B21: 0.26 m).
    for (const std::string_view key : {"length", "width"}) {
      if (const YamlEntry* e = f.find(key); e != nullptr) {
        return fail(e->key.Mark(), f.pathOf(key),
                    "a round robot (shape: circle) has a radius, not a " + std::string(key));
      }
    }
    if (Status st = f.require("radius"); !st) return st;
    if (Status st = f.number("radius", robot.radius_m); !st) return st;
    // The planner's footprint bound (its 'radius' parameter): a diameter of at most 3 m.
    if (robot.radius_m > 1.5) {
      const YamlEntry* e = f.find("radius");
      return fail(e->mark(), f.pathOf("radius"),
                  "expected a radius of at most 1.5 m (the planner's largest footprint), got " +
                      io::describeYaml(e->value));
    }
    robot.length_m = robot.width_m = 2.0 * robot.radius_m;
  } else {
    if (const YamlEntry* e = f.find("radius"); e != nullptr) {
      return fail(e->key.Mark(), f.pathOf("radius"),
                  "a radius applies to a round robot only (add shape: circle); a box robot has a "
                  "length and a width");
    }
    if (Status st = f.number("length", robot.length_m); !st) return st;
    if (Status st = f.number("width", robot.width_m); !st) return st;
  }
  if (Status st = f.number("max_v", robot.max_v_mps); !st) return st;
  if (Status st = f.number("max_omega", robot.max_omega_radps); !st) return st;
  if (Status st = f.number("max_acc_v", robot.max_acc_v_mps2); !st) return st;
  if (Status st = f.number("max_acc_omega", robot.max_acc_omega_radps2); !st) {
    return st;
  }
  if (Status st = f.number("track_width", robot.track_width_m); !st) {
    return st;
  }
  if (robot.drive == core::DriveType::kOmni && robot.track_width_m > 0.0) {
    const YamlEntry* e = f.find("track_width");
    return fail(e->mark(), f.pathOf("track_width"),
                "a wheel track applies to a differential drive only, not to an omni base");
  }

  const YamlEntry* start = f.find("start");
  if (start == nullptr) return f.missing("start", "a map {x, y, yaw}");
  Result<YamlMap> sr = section(f, "start", kStartSchema, "in robot.start");
  if (!sr) return sr.error();
  if (!start->value.IsMap()) {
    return fail(start->mark(), "robot.start",
                "expected a map {x, y, yaw}, got " + io::describeYaml(start->value));
  }
  if (Status st = sr.value().number("x", robot.start.x); !st) return st;
  if (Status st = sr.value().number("y", robot.start.y); !st) return st;
  if (Status st = sr.value().number("yaw", robot.start.theta); !st) return st;
  robot_fields = f;
  return {};
}

Status Reader::readLaser(const YamlMap& top, LaserSpec& laser) const {
  Result<YamlMap> fr = section(top, "laser", kLaserSchema, "in laser");
  if (!fr) return fr.error();
  const YamlMap& f = fr.value();
  std::uint64_t beams = static_cast<std::uint64_t>(laser.beams);
  if (Status st = f.wholeNumber("beams", beams); !st) return st;
  laser.beams = static_cast<int>(beams);
  double fov_deg = laser.fov_rad / kRadPerDeg;
  if (Status st = f.number("fov_deg", fov_deg); !st) return st;
  if (fov_deg > 360.0) {
    const YamlEntry* e = f.find("fov_deg");
    return fail(e->mark(), f.pathOf("fov_deg"),
                "expected a number of degrees in (0, 360], got " + io::describeYaml(e->value));
  }
  laser.fov_rad = f.find("fov_deg") == nullptr ? laser.fov_rad : fov_deg * kRadPerDeg;
  if (Status st = f.number("max_range", laser.max_range_m); !st) return st;
  if (Status st = f.number("rate_hz", laser.rate_hz); !st) return st;
  if (Status st = f.number("noise_std", laser.noise_std_m); !st) return st;
  Result<core::Pose2> offset = pose(f, "offset", laser.offset);
  if (!offset) return offset.error();
  laser.offset = offset.value();

  if (const YamlEntry* e = f.find("blind_sectors_deg"); e != nullptr && !e->value.IsNull()) {
    const std::string path = f.pathOf("blind_sectors_deg");
    if (!e->value.IsSequence()) {
      return fail(
          e->mark(), path,
          "expected a list of [from, to] pairs of degrees, got " + io::describeYaml(e->value));
    }
    if (Status st = atMost(e->value, e->mark(), path, kMaxBlindSectors, "sectors"); !st) {
      return st;
    }
    laser.blind_sectors.clear();
    for (size_t i = 0; i < e->value.size(); ++i) {
      const YAML::Node item = e->value[i];
      const std::string item_path = path + "[" + std::to_string(i) + "]";
      Result<std::vector<double>> t =
          tuple(f, item, item.Mark(), item_path, 2, "a [from, to] pair of degrees");
      if (!t) return t.error();
      const double from = t.value()[0];
      const double to = t.value()[1];
      if (!(from < to)) {
        return fail(item.Mark(), item_path,
                    "expected from < to (a sector runs counter-clockwise from 'from' to 'to'), "
                    "got [" +
                        num(from) + ", " + num(to) + "]");
      }
      if (to - from > 360.0) {
        return fail(item.Mark(), item_path,
                    "a sector spans at most 360 degrees, got [" + num(from) + ", " + num(to) + "]");
      }
      laser.blind_sectors.push_back({from * kRadPerDeg, to * kRadPerDeg});
    }
  }
  return {};
}

Status Reader::readGoal(const YamlMap& top, GoalSpec& goal, YamlMap& goal_fields) const {
  const YamlEntry* e = top.find("goal");
  if (e == nullptr) return top.missing("goal", "a map {x, y, tolerance, yaw}");
  Result<YamlMap> fr = section(top, "goal", kGoalSchema, "in goal");
  if (!fr) return fr.error();
  const YamlMap& f = fr.value();
  if (!e->value.IsMap()) {
    return fail(e->mark(), "goal",
                "expected a map {x, y, tolerance, yaw}, got " + io::describeYaml(e->value));
  }
  double x = 0.0, y = 0.0;
  if (Status st = f.number("x", x); !st) return st;
  if (Status st = f.number("y", y); !st) return st;
  goal.position = Vec2(x, y);
  if (Status st = f.number("tolerance", goal.tolerance_m); !st) return st;
  if (Status st = f.number("yaw", goal.yaw); !st) return st;
  goal_fields = f;
  return {};
}

/// The first robot limit `params` loosens: the parameter's name and what is wrong.
std::optional<std::pair<std::string_view, std::string>> robotLimitViolation(
    const Params& p, const RobotSpec& robot) {
  auto above = [](std::string_view name, double value, std::string_view robot_name, double limit,
                  const char* unit) {
    return std::make_pair(name, "parameter '" + std::string(name) + "' (" + num(value) + " " +
                                    unit + ") must not exceed the robot's " +
                                    std::string(robot_name) + " (" + num(limit) + " " + unit + ")");
  };
  auto below = [](std::string_view name, double value, double limit) {
    return std::make_pair(name, "parameter '" + std::string(name) + "' (" + num(value) +
                                    " m) must not be smaller than the robot's " +
                                    std::string(name) + " (" + num(limit) + " m)");
  };
  if (p.drive != robot.drive) {
    return std::make_pair(std::string_view("drive"),
                          "parameter 'drive' (" + std::string(core::toString(p.drive)) +
                              ") must match the robot's drive (" +
                              std::string(core::toString(robot.drive)) + ")");
  }
  if (p.max_v_mps > robot.max_v_mps) {
    return above("max_v", p.max_v_mps, "max_v", robot.max_v_mps, "m/s");
  }
  if (robot.drive == core::DriveType::kOmni && p.max_vy_mps > robot.max_v_mps) {
    return above("max_vy", p.max_vy_mps, "max_v", robot.max_v_mps, "m/s");
  }
  if (p.max_omega_radps > robot.max_omega_radps) {
    return above("max_omega", p.max_omega_radps, "max_omega", robot.max_omega_radps, "rad/s");
  }
  if (p.max_acc_v_mps2 > robot.max_acc_v_mps2) {
    return above("max_acc_v", p.max_acc_v_mps2, "max_acc_v", robot.max_acc_v_mps2, "m/s^2");
  }
  if (p.max_acc_omega_radps2 > robot.max_acc_omega_radps2) {
    return above("max_acc_omega", p.max_acc_omega_radps2, "max_acc_omega",
                 robot.max_acc_omega_radps2, "rad/s^2");
  }
  // A rectangle footprint must hold the robot (a round robot's length and width are its
  // diameter); a circle footprint's length and width are unused, its radius is checked below.
  if (p.radius_m <= 0.0 && p.length_m < robot.length_m) {
    return below("length", p.length_m, robot.length_m);
  }
  if (p.radius_m <= 0.0 && p.width_m < robot.width_m) {
    return below("width", p.width_m, robot.width_m);
  }
  if (robot.track_width_m > 0.0 && p.track_width_m < robot.track_width_m) {
    // A narrower track lets the planner believe it may turn faster at speed.
    return below("track_width", p.track_width_m, robot.track_width_m);
  }
  if (robot.radius_m > 0.0 && p.radius_m > 0.0 && p.radius_m < robot.radius_m) {
    // A round robot's footprint: a circle at least its own, or a rectangle that holds it (the
    // length and width checks above).
    return std::make_pair(std::string_view("radius"),
                          "parameter 'radius' (" + num(p.radius_m) +
                              " m) must not be smaller than the robot's radius (" +
                              num(robot.radius_m) + " m)");
  }
  if (robot.radius_m <= 0.0 && p.radius_m > 0.0) {
    const double needed = std::hypot(0.5 * robot.length_m, 0.5 * robot.width_m);
    if (p.radius_m < needed) {
      return std::make_pair(std::string_view("radius"),
                            "parameter 'radius' (" + num(p.radius_m) +
                                " m) must cover the robot's footprint: at least half its "
                                "diagonal (" +
                                num(needed) + " m)");
    }
  }
  return std::nullopt;
}

Status Reader::readParams(const YamlMap& top, const YamlMap& robot_fields,
                          const YamlMap& goal_fields, Scenario& s) const {
  Params p;
  const RobotSpec& r = s.robot;
  // The robot's own values; one out of the planner's range is reported at its key.
  auto set = [&](const YamlMap& f, std::string_view key, std::string_view param,
                 double value) -> Status {
    const core::ParamSpec* spec = core::findParam(param);
    if (Status st = core::setParamValue(p, *spec, value); !st) {
      const YamlEntry* e = f.find(key);
      return fail(e != nullptr ? e->mark() : f.mark(), f.pathOf(key), st.error().message);
    }
    return {};
  };
  p.drive = r.drive;
  // A round robot's length and width are its diameter, given as its radius.
  const bool round = r.radius_m > 0.0;
  if (Status st = set(robot_fields, round ? "radius" : "length", "length", r.length_m); !st) {
    return st;
  }
  if (Status st = set(robot_fields, round ? "radius" : "width", "width", r.width_m); !st) {
    return st;
  }
  if (Status st = set(robot_fields, "max_v", "max_v", r.max_v_mps); !st) return st;
  if (Status st = set(robot_fields, "max_omega", "max_omega", r.max_omega_radps); !st) return st;
  if (Status st = set(robot_fields, "max_acc_v", "max_acc_v", r.max_acc_v_mps2); !st) return st;
  if (Status st = set(robot_fields, "max_acc_omega", "max_acc_omega", r.max_acc_omega_radps2);
      !st) {
    return st;
  }
  if (Status st = set(robot_fields, "track_width", "track_width", r.track_width_m); !st) {
    return st;
  }
  if (r.radius_m > 0.0) {  // a round robot: the planner's footprint is its circle
    if (Status st = set(robot_fields, "radius", "radius", r.radius_m); !st) return st;
  }
  if (r.drive == core::DriveType::kOmni) p.max_vy_mps = std::min(p.max_vy_mps, r.max_v_mps);
  if (Status st = set(goal_fields, "tolerance", "goal_tolerance", s.goal.tolerance_m); !st) {
    return st;
  }
  // The planner's sectors are in the robot frame, the laser's in its own.
  p.blind_sectors.clear();
  for (const auto& b : s.laser.blind_sectors) {
    p.blind_sectors.push_back({b.from_rad + s.laser.offset.theta, b.to_rad + s.laser.offset.theta});
  }

  const YamlEntry* e = top.find("params");
  if (e != nullptr) {
    Result<Params> applied = io::parseParamsNode(e->value, source_, p, "params");
    if (!applied) return applied.error();
    p = applied.value();
  }

  if (const auto bad = robotLimitViolation(p, r)) {
    // Only the file's params: can loosen a limit; point at the line that does.
    YAML::Mark mark = e != nullptr ? e->key.Mark() : top.mark();
    if (e != nullptr && e->value.IsMap()) {
      for (const auto& kv : e->value) {
        if (kv.first.IsScalar() && kv.first.Scalar() == bad->first) mark = kv.first.Mark();
      }
    }
    return fail(mark, "params." + std::string(bad->first), bad->second);
  }
  if (Status st = core::validate(p); !st) {
    const YamlEntry* robot = top.find("robot");
    if (e != nullptr) return fail(e->key.Mark(), "params", st.error().message);
    if (robot != nullptr) return fail(robot->key.Mark(), "robot", st.error().message);
    return fail(top.mark(), "params", st.error().message);
  }
  s.params = std::move(p);
  return {};
}

Result<Scenario> Reader::read(std::string_view yaml_text) {
  Result<YAML::Node> doc = io::parseYamlDocument(yaml_text, source_);
  if (!doc) return doc.error();
  const YAML::Node& root = doc.value();
  try {
    if (!root.IsDefined() || root.IsNull()) {
      return fail(YAML::Mark::null_mark(), "",
                  "the file is empty; expected a scenario map starting with 'version: 1'");
    }
    if (!root.IsMap()) {
      return fail(
          root.Mark(), "",
          "expected a map of 'key: value' entries at the top level, got " + io::describeYaml(root));
    }
    Result<YamlMap> fr = YamlMap::read(source_, root, root.Mark(), "");
    if (!fr) return fr.error();
    YamlMap& top = fr.value();

    // The version first: a file of another version may well have other keys.
    const YamlEntry* version = top.find("version");
    if (version == nullptr) return top.missing("version", "version: 1");
    const auto v =
        version->value.IsScalar() ? io::parseNumber(version->value.Scalar()) : std::nullopt;
    if (!v)
      return fail(version->mark(), "version",
                  "expected 1, got " + io::describeYaml(version->value));
    if (*v != 1.0) {
      return fail(
          version->mark(), "version",
          "unsupported version " + version->value.Scalar() + " (this reader reads version 1)");
    }
    if (Status st = top.checkKeys(kTopSchema, "at the top level"); !st) return st.error();

    Scenario s;
    s.name = std::filesystem::path(source_).stem().string();
    if (Status st = top.text("name", s.name); !st) return st.error();
    if (Status st = top.number("duration_s", s.duration_s); !st) return st.error();
    if (Status st = top.wholeNumber("seed", s.seed); !st) return st.error();
    int expect = static_cast<int>(s.expect);
    if (Status st = top.choice("expect", expect); !st) return st.error();
    s.expect = static_cast<Expectation>(expect);
    if (Status st = top.number("reference_path_length_m", s.reference_path_length_m); !st) {
      return st.error();
    }
    if (Status st = top.number("stuck_after_s", s.stuck_after_s); !st) return st.error();

    YamlMap robot_fields = YamlMap::read(source_, YAML::Node(), top.mark(), "robot").value();
    YamlMap goal_fields = YamlMap::read(source_, YAML::Node(), top.mark(), "goal").value();
    if (Status st = readWorld(top, s); !st) return st.error();
    if (Status st = readRobot(top, s.robot, robot_fields); !st) return st.error();
    if (Status st = readLaser(top, s.laser); !st) return st.error();
    if (Status st = readGoal(top, s.goal, goal_fields); !st) return st.error();
    if (Status st = readParams(top, robot_fields, goal_fields, s); !st) return st.error();
    return s;
  } catch (const YAML::Exception& e) {  // not expected: every access above is checked
    return fail(e.mark, "", std::string("YAML error: ") + e.what());
  } catch (const std::exception& e) {  // bad_alloc and the like: an error, never an abort
    return fail(YAML::Mark::null_mark(), "", std::string("cannot read the scenario: ") + e.what());
  }
}

}  // namespace

Result<Scenario> parseScenario(std::string_view yaml_text, std::string_view source_name,
                               const std::filesystem::path& base_dir) {
  return Reader(source_name, base_dir).read(yaml_text);
}

Result<Scenario> loadScenario(const std::filesystem::path& path) {
  Result<std::string> text = io::readRegularFile(path, "scenario file", io::kMaxScenarioBytes);
  if (!text) return text.error();
  Result<Scenario> s = parseScenario(text.value(), path.string(), path.parent_path());
  if (s) s->file = path;
  return s;
}

Status checkParamsAgainstRobot(const core::Params& params, const RobotSpec& robot) {
  if (const auto bad = robotLimitViolation(params, robot)) return Error{bad->second};
  return {};
}

std::string_view toString(Expectation expectation) {
  switch (expectation) {
    case Expectation::kReached:
      return "reached";
    case Expectation::kStuck:
      return "stuck";
  }
  return "reached";
}

}  // namespace colav::sim
