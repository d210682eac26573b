#include "colav/sim/report.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

namespace colav::sim {
namespace {

/// JSON has no infinity: a clearance nothing came near is null.
nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string shortest(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace

std::string toJson(const RunReport& r) {
  nlohmann::ordered_json j;
  j["scenario"] = r.scenario;
  j["outcome"] = toString(r.outcome);
  j["reached_goal"] = r.reached_goal;
  j["collided"] = r.collided;
  j["ground_truth"] = r.ground_truth;
  j["time_s"] = r.time_s;
  j["path_length_m"] = r.path_length_m;
  j["min_clearance_m"] = finiteOrNull(r.min_clearance_m);
  j["cycles"] = r.cycles;
  j["cycle_us"] = {{"p50", r.cycle_us.p50},
                   {"p95", r.cycle_us.p95},
                   {"p99", r.cycle_us.p99},
                   {"max", r.cycle_us.max}};
  j["replans"] = r.replans;
  j["escapes"] = r.escapes;
  j["expect"] = toString(r.expected);
  j["met_expectation"] = r.metExpectation();
  j["file"] = r.file;
  j["seed"] = r.seed;
  j["wall_time_s"] = r.wall_time_s;
  j["realtime_factor"] = r.wall_time_s > 0 ? r.time_s / r.wall_time_s : 0.0;
  if (r.reference_path_length_m) {
    j["reference_path_length_m"] = *r.reference_path_length_m;
    j["barn_score"] = *r.barnScore(2.0);
    j["barn_score_2022"] = *r.barnScore(4.0);
  }
  if (!r.swept.empty()) j["params"] = r.swept;
  if (!r.message.empty()) j["message"] = r.message;
  return j.dump();
}

std::string traceHeader() { return "t,x,y,yaw,v,omega"; }

std::string traceRow(const SimState& s) {
  // Shortest round-trip text: the trace reads back to exactly the simulated numbers.
  std::string row;
  row.reserve(96);
  for (const double v : {s.t_s, s.pose.x, s.pose.y, s.pose.theta, s.velocity.v, s.velocity.omega}) {
    if (!row.empty()) row += ',';
    row += shortest(v);
  }
  return row;
}

Result<std::map<int, double>> readPathLengths(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open the reference path lengths"};
  std::map<int, double> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int index = 0;
    double length = 0.0;
    std::string rest;
    if (!(ls >> index >> length) || (ls >> rest) || !(length > 0.0) || !std::isfinite(length)) {
      return Error{path.string() + ":" + std::to_string(n) +
                   ": expected 'world_index length_m', got '" + line + "'"};
    }
    out[index] = length;
  }
  return out;
}

Result<std::optional<double>> referencePathLength(const std::filesystem::path& scenario_file,
                                                  const std::filesystem::path& lengths_file) {
  // The world's number is the one in the file's name; beside the file only BARN's names count.
  static const std::regex kAnyName(R"(\D*0*(\d+))"), kBarnName(R"(barn_0*(\d+))");
  std::smatch m;
  const std::string stem = scenario_file.stem().string();
  const bool beside = lengths_file.empty();
  if (!std::regex_match(stem, m, beside ? kBarnName : kAnyName)) return std::optional<double>{};
  auto lengths = readPathLengths(beside ? scenario_file.parent_path() / "path_lengths.txt"
                                        : lengths_file);
  if (!lengths) {
    if (beside) return std::optional<double>{};  // no benchmark data beside it: no score
    return lengths.error();
  }
  const auto it = lengths.value().find(std::stoi(m[1].str()));
  if (it == lengths.value().end()) return std::optional<double>{};
  return std::optional<double>{it->second};
}

}  // namespace colav::sim
