#include "colav/sim/recording.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <utility>
#include <nlohmann/json.hpp>

#include "colav/core/version.hpp"
#include "colav/io/carmen_log.hpp"
#include "colav/io/mcap.hpp"
#include "colav/io/params_file.hpp"
#include "colav/io/read_file.hpp"
#include "colav/link/protocol.hpp"
#include "colav/sim/report.hpp"
#include "colav/sim/resources.hpp"
#include "colav/sim/runner.hpp"
#include "mcap_schemas.hpp"

namespace colav::sim {
namespace {

using nlohmann::json;

/// A range /scan shows for a beam with no valid range: a JSON number (JSON has no NaN or
/// infinity) beyond a float's largest, which the 3D panels of Foxglove and Lichtblick (which
/// read ranges into float arrays) take as an infinite range, the way they take a NaN or an
/// infinity of a protobuf message: not drawn, not in the colour range, not at the sensor. The
/// exact value is in the cycle's scan_exact.
constexpr double kNotDrawn = 1e39;

/// The schema of resources/schemas/`file`, compact.
std::string schema(const char* file) {
  return json::parse(embeddedSchema(file)).dump();
}
/// colav.Params: the set as YAML, and each parameter as text and (but sectors) as a number.
std::string paramsSchema() {
  json text = json::object(), numbers = json::object();
  for (const core::ParamSpec& spec : core::parameterTable()) {
    text[std::string(spec.name)] = {{"type", "string"}};
    if (!std::holds_alternative<std::vector<core::AngleSector> core::Params::*>(spec.field)) {
      numbers[std::string(spec.name)] = {{"type", "number"},
                                         {"description", std::string(spec.description)}};
    }
  }
  return json{{"title", "colav.Params"},
              {"description",
               "The planner's full parameter set, from this cycle on: as YAML, each "
               "parameter as text, and each (but sectors, in degrees in the text) as "
               "a number to plot (an enum as the index of its value)"},
              {"type", "object"},
              {"properties",
               {{"index", {{"type", "integer"}, {"minimum", 0}}},
                {"yaml", {{"type", "string"}}},
                {"values", {{"type", "object"}, {"properties", text}}},
                {"numbers", {{"type", "object"}, {"properties", numbers}}}}},
              {"required", {"index", "yaml", "values", "numbers"}}}
      .dump();
}

json stamp(double t) {
  const double s = std::max(0.0, t);
  auto sec = static_cast<std::int64_t>(std::floor(s));
  auto nsec = static_cast<std::int64_t>(std::llround((s - static_cast<double>(sec)) * 1e9));
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}
json pose3(double x, double y, double yaw) {
  return {{"position", {{"x", x}, {"y", y}, {"z", 0.0}}},
          {"orientation",
           {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}};
}
json transform(const json& when, const char* parent, const char* child, double x, double y,
               double yaw) {
  return {
      {"timestamp", when},
      {"parent_frame_id", parent},
      {"child_frame_id", child},
      {"translation", {{"x", x}, {"y", y}, {"z", 0.0}}},
      {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}};
}
/// `v` when finite; JSON has no NaN or infinity (nlohmann writes them as null).
void putFinite(json& j, const char* key, double v) {
  if (std::isfinite(v)) j[key] = v;
}
json xy(const core::Vec2& v) { return json::array({v.x(), v.y()}); }
json path(const std::vector<core::Vec2>& p) {
  json a = json::array();
  for (const auto& v : p) a.push_back(xy(v));
  return a;
}
json twist(const core::Command& c) { return {{"v", c.v}, {"vy", c.vy}, {"omega", c.omega}}; }
core::Outcome outcomeFrom(const std::string& s) {
  for (const auto o :
       {core::Outcome::kDriving, core::Outcome::kReached, core::Outcome::kNarrowPassage,
        core::Outcome::kEscaping, core::Outcome::kNoPath, core::Outcome::kBadInput}) {
    if (core::toString(o) == s) return o;
  }
  return core::Outcome::kBadInput;
}

}  // namespace

Result<std::unique_ptr<Recorder>> Recorder::create(const std::filesystem::path& file,
                                                   const std::string& scenario_name,
                                                   const std::string& scenario_text,
                                                   const std::string& backend, MessageTap tap) {
  std::unique_ptr<ChunkedMcapWriter> writer;
  if (!file.empty()) {
    auto w = ChunkedMcapWriter::create(file, std::string("colav ") + kVersion);
    if (!w) return w.error();
    writer = std::move(w.value());
  }
  std::unique_ptr<Recorder> r(new Recorder(std::move(writer), std::move(tap)));
  ChunkedMcapWriter* m = r->writer_.get();
  const auto channel = [&](const char* name, const std::string& text, const char* topic) {
    const auto id = m != nullptr ? m->addChannel(m->addSchema(name, text), topic)
                                 : static_cast<std::uint16_t>(r->channels_.size() + 1);
    r->channels_.push_back({id, topic, name, text});
    return id;
  };
  const auto scenario = channel("colav.Scenario", schema("colav/Scenario.json"), "/colav/scenario");
  r->params_ = channel("colav.Params", paramsSchema(), "/colav/params");
  r->geometry_ =
      channel("colav.LaserGeometry", schema("colav/LaserGeometry.json"), "/colav/laser_geometry");
  r->scan_ = channel("foxglove.LaserScan", schema("foxglove/LaserScan.json"), "/scan");
  r->tf_ = channel("foxglove.FrameTransforms", schema("foxglove/FrameTransforms.json"), "/tf");
  r->pose_ = channel("foxglove.PoseInFrame", schema("foxglove/PoseInFrame.json"), "/pose");
  r->cycle_ = channel("colav.Cycle", schema("colav/Cycle.json"), "/colav/cycle");
  r->plot_ = channel("colav.Plot", schema("colav/Plot.json"), "/colav/plot");
  r->grid_ = channel("foxglove.Grid", schema("foxglove/Grid.json"), "/grid");
  r->scene_ = channel("foxglove.SceneUpdate", schema("foxglove/SceneUpdate.json"), "/colav/scene");
  r->report_ = channel("colav.RunReport", schema("colav/RunReport.json"), "/colav/report");
  r->put(scenario, 0,
         json{{"name", scenario_name}, {"text", scenario_text}, {"backend", backend}}.dump());
  // In a chunk of its own: a file cut short later is still a recording.
  if (m != nullptr) m->flush();
  return r;
}

void Recorder::put(std::uint16_t channel, std::uint64_t t, const std::string& data) {
  if (writer_) writer_->write(channel, t, data);
  if (tap_) tap_(channel, t, data);
}

void Recorder::cycle(const SensorFrame& f, const core::Target& target, const core::StepResult& res,
                     const core::Command& sent, const core::Params& params,
                     std::uint64_t params_version,
                     const std::optional<core::Command>& teleop_wanted) {
  const std::uint64_t t = link::toNanoseconds(f.stamp_s);
  if (last_params_version_ != params_version) {  // the set is written only on a change
    ++params_index_;
    json values = json::object(), numbers = json::object();
    for (const core::ParamSpec& spec : core::parameterTable()) {
      values[std::string(spec.name)] = core::formatParam(params, spec);
      if (!std::holds_alternative<std::vector<core::AngleSector> core::Params::*>(spec.field)) {
        numbers[std::string(spec.name)] = core::paramValue(params, spec);
      }
    }
    put(params_, t,
                   json{{"index", params_index_}, {"yaml", io::dumpParams(params)},
                        {"values", values}, {"numbers", numbers}}
                       .dump());
    last_params_version_ = params_version;
  }
  const json when = stamp(f.stamp_s);
  const core::LaserScan& s = f.scan;
  if (s.angles != last_angles_ || s.max_range_m != last_max_range_ || s.mount.x != last_mount_.x ||
      s.mount.y != last_mount_.y || s.mount.theta != last_mount_.theta) {
    put(geometry_, t,
                   json{{"angles", s.angles},
                        {"mount", {{"x", s.mount.x}, {"y", s.mount.y}, {"theta", s.mount.theta}}},
                        {"max_range", s.max_range_m}}
                       .dump());
    last_angles_ = s.angles;
    last_max_range_ = s.max_range_m;
    last_mount_ = s.mount;
  }
  // The frames: odom (fixed), base_link (the robot, at the odometry pose) and laser (at the
  // mount), linked by /tf every cycle; the scan in laser, the pose, grid and scene in odom.
  put(tf_, t,
      json{{"transforms",
            {transform(when, "odom", "base_link", f.pose.x, f.pose.y, f.pose.theta),
             transform(when, "base_link", "laser", s.mount.x, s.mount.y, s.mount.theta)}}}
          .dump());
  json ranges = json::array();
  ranges.get_ref<json::array_t&>().reserve(s.ranges.size());
  json nan = json::array(), inf = json::array(), neg_inf = json::array(), finite = json::array();
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    const double r = s.ranges[i];
    if (std::isfinite(r) && r > 0.0 && r <= s.max_range_m) {
      ranges.push_back(r);
      continue;
    }
    ranges.push_back(kNotDrawn);
    if (std::isfinite(r)) {
      finite.push_back({i, r});
    } else {
      (std::isnan(r) ? nan : r > 0 ? inf : neg_inf).push_back(i);
    }
  }
  put(scan_, t,
                 json{{"timestamp", when},
                      {"frame_id", "laser"},
                      {"pose", pose3(0.0, 0.0, 0.0)},
                      {"start_angle", s.angles.empty() ? 0.0 : s.angles.front()},
                      {"end_angle", s.angles.empty() ? 0.0 : s.angles.back()},
                      {"ranges", ranges},
                      {"intensities", json::array()}}
                     .dump());
  put(pose_, t,
                 json{{"timestamp", when}, {"frame_id", "odom"},
                      {"pose", pose3(f.pose.x, f.pose.y, f.pose.theta)}}
                     .dump());
  const core::Diagnostics& d = res.diagnostics;
  json c{{"stamp", f.stamp_s},
         {"pose", {{"x", f.pose.x}, {"y", f.pose.y}, {"theta", f.pose.theta}}},
         {"velocity", twist(f.velocity)},
         {"target", {{"x", target.pose.x}, {"y", target.pose.y}, {"theta", target.pose.theta},
                     {"has_heading", target.has_heading}}},
         {"command", twist(sent)},
         {"planner_command", twist(res.command)},
         {"outcome", std::string(core::toString(res.outcome))},
         {"message", res.message},
         {"times_us", {{"grid", d.times.grid_us}, {"search", d.times.search_us},
                       {"smooth", d.times.smooth_us}, {"command", d.times.command_us},
                       {"total", d.times.total_us}}},
         {"raw_path", path(d.raw_path)},
         {"smoothed_path", path(d.smoothed_path)},
         {"params_index", params_index_},
         {"scan_exact", {{"nan", nan}, {"inf", inf}, {"neg_inf", neg_inf}, {"finite", finite}}}};
  if (teleop_wanted) c["teleop_wanted"] = twist(*teleop_wanted);
  if (d.has_triangle) {
    const core::CollisionTriangle& tr = d.triangle;
    c["triangle"] = {{"robot", xy(tr.robot)}, {"hit", xy(tr.hit)}, {"collision", xy(tr.collision)},
                     {"visible", xy(tr.visible)}};
  }
  put(cycle_, t, c.dump());

  // The numbers of the cycle, for plots: no arrays, no text.
  json plot{{"stamp", f.stamp_s},
            {"command", twist(sent)},
            {"planner_command", twist(res.command)},
            {"velocity", twist(f.velocity)},
            {"outcome", static_cast<int>(res.outcome)},
            {"teleop", teleop_wanted ? 1 : 0},
            {"times_us", c["times_us"]},
            {"beams", d.beams},
            {"invalid_beams", d.invalid_beams},
            {"hits", d.hits},
            {"astar_expansions", d.astar_expansions},
            {"path_points", d.smoothed_path.size()},
            {"params_index", params_index_}};
  if (d.sweep.samples > 0) {
    putFinite(plot, "clearance_m", d.sweep.clearance_now);
    putFinite(plot, "min_clearance_m", d.sweep.min_clearance);
  }
  put(plot_, t, plot.dump());

  // For Foxglove: the paths and the triangle as line strips, every cycle, and the occupancy
  // grid once a second (it is what most of a recording's size would be).
  const auto line = [&](const std::vector<core::Vec2>& pts, double r, double g, double b,
                        double width) {
    json points = json::array();
    for (const auto& p : pts) points.push_back({{"x", p.x()}, {"y", p.y()}, {"z", 0.0}});
    return json{{"type", 0},
                {"pose", pose3(0, 0, 0)},
                {"thickness", width},
                {"scale_invariant", true},
                {"points", points},
                {"color", {{"r", r}, {"g", g}, {"b", b}, {"a", 1.0}}},
                {"colors", json::array()},
                {"indices", json::array()}};
  };
  json lines = json::array(
      {line(d.raw_path, 0.94, 0.59, 0.08, 1.5), line(d.smoothed_path, 0.08, 0.63, 0.24, 2.5)});
  if (d.has_triangle) {
    const core::CollisionTriangle& tr = d.triangle;
    lines.push_back(line({tr.robot, tr.collision, tr.visible, tr.robot}, 0.0, 0.67, 0.75, 1.5));
  }
  const json none = json::array();
  const json entity{{"timestamp", when}, {"frame_id", "odom"}, {"id", "planner"},
                    {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false},
                    {"metadata", none}, {"arrows", none}, {"cubes", none}, {"spheres", none},
                    {"cylinders", none}, {"lines", lines}, {"triangles", none}, {"texts", none},
                    {"models", none}};
  put(scene_, t, json{{"deletions", none}, {"entities", json::array({entity})}}.dump());
  if (f.stamp_s - last_grid_s_ >= 1.0 - 1e-9 && d.grid.width() > 0) {
    last_grid_s_ = f.stamp_s;
    const core::OccupancyGrid& g = d.grid;
    const size_t n = static_cast<size_t>(g.width()) * static_cast<size_t>(g.height());
    static constexpr char kB64[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    b64.reserve((n + 2) / 3 * 4);
    const std::uint8_t* cells = g.data();
    for (size_t i = 0; i < n; i += 3) {
      const std::uint32_t v = (static_cast<std::uint32_t>(cells[i]) << 16) |
                              (i + 1 < n ? static_cast<std::uint32_t>(cells[i + 1]) << 8 : 0) |
                              (i + 2 < n ? cells[i + 2] : 0);
      b64 += kB64[(v >> 18) & 63];
      b64 += kB64[(v >> 12) & 63];
      b64 += i + 1 < n ? kB64[(v >> 6) & 63] : '=';
      b64 += i + 2 < n ? kB64[v & 63] : '=';
    }
    put(grid_, t,
        json{{"timestamp", when},
             {"frame_id", "odom"},
             {"pose", pose3(g.origin().x(), g.origin().y(), 0.0)},
             {"column_count", g.width()},
             {"cell_size", {{"x", g.cellSize()}, {"y", g.cellSize()}}},
             {"row_stride", g.width()},
             {"cell_stride", 1},
             {"fields", json::array({{{"name", "occupancy"}, {"offset", 0}, {"type", 1}}})},
             {"data", b64}}
            .dump());
  }
  // On disk with the chunk it is in: at least once a second (ChunkedMcapWriter).
}

void Recorder::cycle(const CycleRecord& c) {
  cycle(c.frame, c.target, c.result, c.sent, c.params, c.params_version, c.teleop_wanted);
}

Status Recorder::close(const RunReport* report) {
  if (report != nullptr) {
    // A value with no number (JSON's null) is left out: the schema's numbers are numbers.
    json j = json::parse(toJson(*report));
    for (auto it = j.begin(); it != j.end();) it = it->is_null() ? j.erase(it) : std::next(it);
    put(report_, link::toNanoseconds(report->time_s), j.dump());
  }
  return writer_ ? writer_->close() : Status{};
}

namespace {

/// A value that is not what a colav recording holds: where in the message, and what.
struct BadField : std::runtime_error {
  BadField(std::string where, const std::string& what)
      : std::runtime_error(what), key(std::move(where)) {}
  std::string key;
};

/// A JSON value of a message with its key ("pose.x", "ranges[3]"), so that an error names it.
class Field {
 public:
  Field(const json& j, std::string key) : j_(j), key_(std::move(key)) {}

  Field operator[](const char* name) const {
    const std::string key = key_.empty() ? std::string(name) : key_ + "." + name;
    if (!j_.is_object()) throw BadField(key_, "expected an object, got " + kind());
    const auto it = j_.find(name);
    if (it == j_.end()) throw BadField(key, "missing");
    return {*it, key};
  }
  Field operator[](size_t i) const {
    return {array().at(i), key_ + "[" + std::to_string(i) + "]"};
  }
  [[nodiscard]] bool has(const char* name) const { return j_.is_object() && j_.contains(name); }
  [[nodiscard]] size_t size() const { return array().size(); }

  [[nodiscard]] double number() const {
    if (!j_.is_number()) throw BadField(key_, "expected a number, got " + kind());
    return j_.get<double>();
  }
  /// A whole number in [0, `end`).
  [[nodiscard]] std::uint64_t index(std::uint64_t end) const {
    if (!j_.is_number_unsigned() || j_.get<std::uint64_t>() >= end) {
      throw BadField(key_, "expected a whole number in [0, " + std::to_string(end) + "), got " +
                               j_.dump());
    }
    return j_.get<std::uint64_t>();
  }
  [[nodiscard]] std::string text() const {
    if (!j_.is_string()) throw BadField(key_, "expected a text, got " + kind());
    return j_.get<std::string>();
  }
  [[nodiscard]] bool boolean() const {
    if (!j_.is_boolean()) throw BadField(key_, "expected true or false, got " + kind());
    return j_.get<bool>();
  }
  /// A list of numbers; with `null_as`, a null item is that number.
  [[nodiscard]] std::vector<double> numbers(std::optional<double> null_as = std::nullopt) const {
    const json::array_t& a = array();
    std::vector<double> out(a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i].is_number()) {
        out[i] = a[i].get<double>();
      } else if (null_as && a[i].is_null()) {
        out[i] = *null_as;
      } else {
        (void)(*this)[i].number();  // throws, naming the item
      }
    }
    return out;
  }
  [[nodiscard]] core::Vec2 vec() const {
    return {(*this)[size_t{0}].number(), (*this)[1].number()};
  }
  [[nodiscard]] std::vector<core::Vec2> path() const {
    std::vector<core::Vec2> p(size());
    for (size_t i = 0; i < p.size(); ++i) p[i] = (*this)[i].vec();
    return p;
  }
  [[nodiscard]] core::Command twist() const {
    return {(*this)["v"].number(), (*this)["vy"].number(), (*this)["omega"].number()};
  }

 private:
  const json::array_t& array() const {
    if (!j_.is_array()) throw BadField(key_, "expected a list, got " + kind());
    return j_.get_ref<const json::array_t&>();
  }
  [[nodiscard]] std::string kind() const { return j_.type_name(); }

  const json& j_;
  std::string key_;
};

/// Reads the recording's messages in order, as the MCAP reader gives them; the first bad one
/// is the error.
class RecordingReader {
 public:
  explicit RecordingReader(std::string file) : file_(std::move(file)) {}

  Status take(const io::McapChannel& ch, const io::McapMessage& msg) {
    const std::string& t = ch.topic;
    const auto where = [&] { return file_ + ": at byte " + std::to_string(msg.offset) + ": " + t; };
    try {
      if (Status st = message(t, msg); !st) return Error{where() + ": " + st.error().message};
    } catch (const BadField& e) {
      return Error{where() + ": key " + e.key + ": " + e.what()};
    } catch (const json::exception& e) {
      return Error{where() + ": " + e.what()};
    }
    return {};
  }

  Result<Recording> finish(const McapReadSummary& summary) {
    rec_.complete = summary.complete;
    rec_.problem = summary.problem;
    if (!scenario_seen_) {
      if (!summary.complete) {
        return Error{summary.problem + ", before the recording's first message (/colav/scenario)"};
      }
      return Error{file_ + ": an MCAP file, but not a colav recording (no /colav/scenario)"};
    }
    return std::move(rec_);
  }

 private:
  Status message(const std::string& t, const io::McapMessage& msg) {
    if (t != "/colav/scenario" && t != "/colav/params" && t != "/colav/laser_geometry" &&
        t != "/scan" && t != "/colav/cycle") {
      return {};  // /tf, /pose, /grid, /colav/plot, /colav/scene, /colav/report: for other tools
    }
    const json parsed = json::parse(msg.data);
    const Field j(parsed, "");
    if (t == "/colav/scenario") {
      rec_.scenario_name = j["name"].text();
      rec_.scenario_text = j["text"].text();
      rec_.backend = j.has("backend") ? j["backend"].text() : "";
      scenario_seen_ = true;
    } else if (t == "/colav/params") {
      auto p = io::parseParams(j["yaml"].text(), file_ + ": /colav/params");
      if (!p) return Error{"key yaml: " + p.error().message};
      rec_.params.push_back(p.value());
    } else if (t == "/colav/laser_geometry") {
      geometry_.angles = j["angles"].numbers();
      geometry_.max_range_m = j["max_range"].number();
      const Field mo = j["mount"];
      geometry_.mount = {mo["x"].number(), mo["y"].number(), mo["theta"].number()};
      have_geometry_ = true;
    } else if (t == "/scan") {
      if (!have_geometry_) return Error{"a scan before its laser geometry"};
      SensorFrame f;
      f.scan = geometry_;
      const Field r = j["ranges"];
      if (r.size() != geometry_.angles.size()) {
        return Error{"key ranges: a scan of " + std::to_string(r.size()) +
                     " beams, its geometry has " + std::to_string(geometry_.angles.size())};
      }
      // Unchunked recordings (colav before chunked MCAP) wrote a beam with no finite range as
      // null, with colav_nonfinite saying which; now /scan has a number there (kNotDrawn) and
      // the cycle's scan_exact the value.
      const bool legacy = j.has("colav_nonfinite");
      f.scan.ranges = r.numbers(legacy ? std::optional<double>(0.0) : std::nullopt);
      if (legacy) exact(j["colav_nonfinite"], f.scan.ranges, false);
      frame_ = std::move(f);
    } else if (t == "/colav/cycle") {
      if (!frame_) return Error{"a cycle without its scan"};
      RecordedCycle c;
      c.frame = std::move(*frame_);
      frame_.reset();
      c.frame.stamp_s = j["stamp"].number();
      if (j.has("scan_exact")) exact(j["scan_exact"], c.frame.scan.ranges, true);
      const Field p = j["pose"];
      c.frame.pose = {p["x"].number(), p["y"].number(), p["theta"].number()};
      c.frame.velocity = j["velocity"].twist();
      const Field tg = j["target"];
      c.target.pose = {tg["x"].number(), tg["y"].number(), tg["theta"].number()};
      c.target.has_heading = tg["has_heading"].boolean();
      c.command = j["command"].twist();
      c.planner_command = j["planner_command"].twist();
      c.outcome = outcomeFrom(j["outcome"].text());
      c.message = j["message"].text();
      const Field tm = j["times_us"];
      c.times = {tm["grid"].number(), tm["search"].number(), tm["smooth"].number(),
                 tm["command"].number(), tm["total"].number()};
      c.raw_path = j["raw_path"].path();
      c.smoothed_path = j["smoothed_path"].path();
      if (j.has("triangle")) {
        c.has_triangle = true;
        const Field tr = j["triangle"];
        c.triangle.robot = tr["robot"].vec();
        c.triangle.hit = tr["hit"].vec();
        c.triangle.collision = tr["collision"].vec();
        c.triangle.visible = tr["visible"].vec();
      }
      if (j.has("teleop_wanted")) c.teleop_wanted = j["teleop_wanted"].twist();
      if (rec_.params.empty()) return Error{"a cycle before the parameters (/colav/params)"};
      c.params_index = static_cast<int>(j["params_index"].index(rec_.params.size()));
      rec_.cycles.push_back(std::move(c));
    }
    return {};
  }

  /// The exact ranges of the beams /scan could not show: `list` says which were NaN, +inf and
  /// -inf, and (with `finite`) the finite ones with their values.
  static void exact(const Field& list, std::vector<double>& ranges, bool finite) {
    const auto mark = [&](const char* key, double value) {
      const Field l = list[key];
      for (size_t i = 0; i < l.size(); ++i) ranges[l[i].index(ranges.size())] = value;
    };
    mark("nan", std::numeric_limits<double>::quiet_NaN());
    mark("inf", std::numeric_limits<double>::infinity());
    mark("neg_inf", -std::numeric_limits<double>::infinity());
    if (!finite) return;
    const Field l = list["finite"];
    for (size_t i = 0; i < l.size(); ++i) {
      const Field pair = l[i];
      if (pair.size() != 2) throw BadField("scan_exact.finite", "expected [beam, range] pairs");
      ranges[pair[size_t{0}].index(ranges.size())] = pair[1].number();
    }
  }

  std::string file_;
  Recording rec_;
  bool scenario_seen_ = false;
  core::LaserScan geometry_;
  bool have_geometry_ = false;
  std::optional<SensorFrame> frame_;  // the cycle's scan and pose wait for its /colav/cycle
};

/// For each scan time (sorted or not), the index of the ODOM line nearest in time, the first
/// in file order among equally near ones: one sort and a binary search per scan.
class NearestOdometry {
 public:
  explicit NearestOdometry(const std::vector<io::CarmenOdom>& odom) {
    order_.resize(odom.size());
    for (size_t i = 0; i < odom.size(); ++i) order_[i] = {odom[i].timestamp, i};
    std::sort(order_.begin(), order_.end());  // by time, then file order
  }
  [[nodiscard]] std::optional<size_t> at(double t) const {
    if (order_.empty()) return std::nullopt;
    // The first line at or after t, and the first of the lines at the time just before t.
    const auto after = std::lower_bound(order_.begin(), order_.end(), Key{t, 0});
    std::optional<Key> best;
    if (after != order_.end()) best = *after;
    if (after != order_.begin()) {
      const Key before =
          *std::lower_bound(order_.begin(), order_.end(), Key{std::prev(after)->first, 0});
      const double db = std::abs(before.first - t);
      const double da = best ? std::abs(best->first - t) : db + 1.0;
      if (db < da || (db == da && before.second < best->second)) best = before;
    }
    return best->second;
  }

 private:
  using Key = std::pair<double, size_t>;
  std::vector<Key> order_;
};

}  // namespace

Result<Recording> readRecording(const std::filesystem::path& file) {
  try {
    RecordingReader reader(file.string());
    auto read = readMcapChunked(file, [&](const io::McapChannel& ch, const io::McapMessage& m) {
      return reader.take(ch, m);
    });
    if (!read) return read.error();
    return reader.finish(read.value());
  } catch (const std::exception& e) {  // bad_alloc and the like: an error, never an abort
    return Error{file.string() + ": cannot read the recording: " + e.what()};
  }
}

Result<Recording> importCarmen(const std::filesystem::path& log) {
  auto carmen = io::readCarmenLog(log);
  if (!carmen) return carmen.error();
  Recording rec;
  rec.scenario_name = log.filename().string();
  rec.backend = "CARMEN log";
  rec.params.push_back(core::Params{});
  const auto& odom = carmen->odometry;
  const NearestOdometry nearest(odom);
  rec.cycles.reserve(carmen->lasers.size());
  for (const io::CarmenLaser& laser : carmen->lasers) {
    RecordedCycle c;
    c.frame.stamp_s = laser.ipc_timestamp;
    c.frame.scan = io::toScan(laser);
    c.frame.pose = laser.pose;
    // The velocity of the ODOM line nearest in time.
    if (const auto near = nearest.at(laser.ipc_timestamp)) {
      c.frame.velocity = {odom[*near].tv, 0.0, odom[*near].rv};
    }
    c.target.pose = {laser.pose.x + 3.0 * std::cos(laser.pose.theta),
                     laser.pose.y + 3.0 * std::sin(laser.pose.theta), 0.0};
    rec.cycles.push_back(std::move(c));
  }
  // A log's time stamps need not be sorted: the planner needs them never decreasing.
  std::stable_sort(rec.cycles.begin(), rec.cycles.end(),
                   [](const RecordedCycle& a, const RecordedCycle& b) {
                     return a.frame.stamp_s < b.frame.stamp_s;
                   });
  return rec;
}

std::filesystem::path defaultRecordingFolder() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("COLAV_RECORD_DIR"); env != nullptr && *env != '\0') return env;
  if (!installedDataDir()) return COLAV_SOURCE_LOGS_DIR;
  if (const char* data = std::getenv("XDG_DATA_HOME"); data != nullptr && *data != '\0') {
    return fs::path(data) / "colav" / "recordings";
  }
  const char* home = std::getenv("HOME");
  return fs::path(home != nullptr ? home : "/tmp") / ".local" / "share" / "colav" / "recordings";
}

std::filesystem::path newRecordingPath(const std::filesystem::path& folder,
                                       const std::string& scenario) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  std::string name = scenario;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  std::filesystem::path p = folder / (std::string(stamp) + "-" + name + ".mcap");
  for (int k = 2; std::filesystem::exists(p); ++k) {
    p = folder / (std::string(stamp) + "-" + name + "-" + std::to_string(k) + ".mcap");
  }
  return p;
}

int enforceRecordingCap(const std::filesystem::path& folder, std::uintmax_t cap_bytes,
                        const std::filesystem::path& keep) {
  namespace fs = std::filesystem;
  std::error_code ec;
  struct Entry {
    fs::path path;
    fs::file_time_type time;
    std::uintmax_t size;
  };
  std::vector<Entry> files;
  std::uintmax_t total = 0;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (e.path().extension() != ".mcap" || !e.is_regular_file(ec)) continue;
    files.push_back({e.path(), e.last_write_time(ec), e.file_size(ec)});
    total += files.back().size;
  }
  std::sort(files.begin(), files.end(), [](const Entry& a, const Entry& b) {
    return a.time != b.time ? a.time < b.time : a.path < b.path;
  });
  int removed = 0;
  for (const Entry& f : files) {
    if (total <= cap_bytes) break;
    if (!keep.empty() && fs::equivalent(f.path, keep, ec)) continue;
    if (fs::remove(f.path, ec)) {
      total -= f.size;
      ++removed;
    }
  }
  return removed;
}

Result<Recording> readDriveLog(const std::filesystem::path& file) {
  if (Status st = io::checkRegularFile(file, "recording or CARMEN log"); !st) return st.error();
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": cannot read"};
  char head[8] = {};
  in.read(head, sizeof head);
  if (in.gcount() == 0) return Error{file.string() + ": empty file"};
  // An MCAP magic with a byte or two damaged is a damaged recording, not a CARMEN log.
  int damaged = -1;
  if (io::looksLikeMcap(std::string_view(head, static_cast<size_t>(in.gcount())), damaged)) {
    return readRecording(file);
  }
  return importCarmen(file);
}

}  // namespace colav::sim
