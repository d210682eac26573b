#include "colav/core/params.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <type_traits>
#include <cmath>
#include <cstdio>
#include <string>

namespace colav::core {
namespace {

constexpr std::array<std::string_view, 2> kDriveNames{"differential", "omni"};
constexpr std::array<std::string_view, 2> kHeuristicNames{"octile", "manhattan"};

using P = Params;

// The table: name, group, unit, description, kind, min, max, field. Defaults live in Params.
const std::array kTable{
    ParamSpec{"l_sec", "grid and ellipses", "m",
              "Security distance added to both semi-axes of every obstacle ellipse",
              ParamKind::kReal, 0.0, 0.5, &P::l_sec_m, {}},
    ParamSpec{"k_v", "grid and ellipses", "s/m",
              "Velocity gain: obstacles beside the robot stretch along its heading by k_v*l1*|v|",
              ParamKind::kReal, 0.0, 3.0, &P::k_v, {}},
    ParamSpec{"k_omega", "grid and ellipses", "s/rad",
              "Turn-rate gain: obstacles ahead widen across the heading by k_omega*l2*|omega|",
              ParamKind::kReal, 0.0, 3.0, &P::k_omega, {}},
    ParamSpec{"k_shift", "grid and ellipses", "",
              "Grid shift gain: at speed v the robot sits k_shift*|v|/max_v half-grids back",
              ParamKind::kReal, 0.0, 2.0, &P::k_shift, {}},
    ParamSpec{"shift_max", "grid and ellipses", "half grid",
              "Largest grid shift, as a fraction of half the grid", ParamKind::kReal, 0.0, 0.9,
              &P::shift_max, {}},
    ParamSpec{"l_sec_min", "grid and ellipses", "m",
              "Security distance of the narrow-passage fallback search (bare robot ellipse)",
              ParamKind::kReal, 0.0, 0.2, &P::l_sec_min_m, {}},
    ParamSpec{"grid_width", "grid and ellipses", "cells", "Occupancy grid width",
              ParamKind::kInt, 20, 1000, &P::grid_width_cells, {}},
    ParamSpec{"grid_height", "grid and ellipses", "cells", "Occupancy grid height",
              ParamKind::kInt, 20, 1000, &P::grid_height_cells, {}},
    ParamSpec{"cell_size", "grid and ellipses", "m", "Edge length of one grid cell",
              ParamKind::kReal, 0.01, 0.5, &P::cell_size_m, {}},
    ParamSpec{"range_cutoff", "grid and ellipses", "m",
              "Readings farther than this are left out of the grid (the footprint check still "
              "sees them); 0 uses the grid's reach",
              ParamKind::kReal, 0.0, 100.0, &P::range_cutoff_m, {}},
    ParamSpec{"memory", "grid and ellipses", "s",
              "How long hits are remembered (dropped earlier when a newer beam passes through)",
              ParamKind::kReal, 0.0, 30.0, &P::memory_s, {}},
    ParamSpec{"unseen_memory", "grid and ellipses", "s",
              "How long the footprint check remembers hits the laser does not see now (outside "
              "its field of view, or on beams with no reading); the grid keeps them for `memory`",
              ParamKind::kReal, 0.0, 600.0, &P::unseen_memory_s, {}},
    ParamSpec{"blind_sectors", "grid and ellipses", "deg",
              "Sectors of the laser whose beams are skipped, as from:to pairs in degrees",
              ParamKind::kSectors, 0, 0, &P::blind_sectors, {}},

    ParamSpec{"drive", "robot", "", "Drive type: differential, or omni (can move sideways)",
              ParamKind::kEnum, 0, 1, &P::drive, kDriveNames},
    ParamSpec{"length", "robot", "m", "Footprint length along the heading (a rectangle)",
              ParamKind::kReal, 0.05, 3.0, &P::length_m, {}},
    ParamSpec{"width", "robot", "m", "Footprint width across the heading (a rectangle)",
              ParamKind::kReal, 0.05, 3.0, &P::width_m, {}},
    ParamSpec{"radius", "robot", "m",
              "Footprint radius; above 0 the footprint is this circle instead of the rectangle",
              ParamKind::kReal, 0.0, 1.5, &P::radius_m, {}},
    ParamSpec{"track_width", "robot", "m",
              "Wheel track b of a differential drive: |v| + |omega|*b/2 <= max_v; 0 ignores it",
              ParamKind::kReal, 0.0, 2.0, &P::track_width_m, {}},
    ParamSpec{"max_v", "robot", "m/s", "Largest forward speed", ParamKind::kReal, 0.05, 5.0,
              &P::max_v_mps, {}},
    ParamSpec{"max_vy", "robot", "m/s", "Largest sideways speed of an omni base",
              ParamKind::kReal, 0.0, 5.0, &P::max_vy_mps, {}},
    ParamSpec{"max_omega", "robot", "rad/s", "Largest turn rate", ParamKind::kReal, 0.1, 10.0,
              &P::max_omega_radps, {}},
    ParamSpec{"max_acc_v", "robot", "m/s^2", "Largest translational acceleration and braking",
              ParamKind::kReal, 0.1, 10.0, &P::max_acc_v_mps2, {}},
    ParamSpec{"max_acc_omega", "robot", "rad/s^2", "Largest rotational acceleration",
              ParamKind::kReal, 0.1, 20.0, &P::max_acc_omega_radps2, {}},
    ParamSpec{"escape_v", "robot", "m/s",
              "Speed when escaping or squeezing through a narrow passage", ParamKind::kReal, 0.01,
              1.0, &P::escape_v_mps, {}},
    ParamSpec{"escape_omega", "robot", "rad/s", "Turn rate when escaping", ParamKind::kReal,
              0.05, 3.0, &P::escape_omega_radps, {}},

    ParamSpec{"heuristic", "search", "",
              "A* heuristic: octile (admissible, optimal paths) or manhattan (the seed's)",
              ParamKind::kEnum, 0, 1, &P::heuristic, kHeuristicNames},
    ParamSpec{"target_relocation", "search", "m",
              "A target inside an obstacle moves to the nearest free cell within this distance",
              ParamKind::kReal, 0.0, 5.0, &P::target_relocation_m, {}},
    ParamSpec{"reuse_start_tolerance", "search", "m",
              "The previous path is reused only if it passes this close to the robot",
              ParamKind::kReal, 0.0, 2.0, &P::reuse_start_tolerance_m, {}},
    ParamSpec{"reuse_end_tolerance", "search", "m",
              "...and ends this close to the current local target", ParamKind::kReal, 0.0, 2.0,
              &P::reuse_end_tolerance_m, {}},
    ParamSpec{"dead_end", "search", "s",
              "Driving to the reachable cell nearest an unreachable target without progress "
              "this long counts as a dead end",
              ParamKind::kReal, 0.5, 120.0, &P::dead_end_s, {}},

    ParamSpec{"eps_max", "smoothing", "cells",
              "How far the smoother looks sideways from each way-point (epsilon_max)",
              ParamKind::kInt, 0, 50, &P::eps_max_cells, {}},
    ParamSpec{"smooth_stride", "smoothing", "cells",
              "The path is thinned to one way-point every this many cells before smoothing",
              ParamKind::kInt, 1, 20, &P::smooth_stride_cells, {}},

    ParamSpec{"dt", "velocities", "s", "Time step of the acceleration search (one cycle)",
              ParamKind::kReal, 0.01, 1.0, &P::dt_s, {}},
    ParamSpec{"reaction_time", "velocities", "s",
              "Delay beyond one cycle before a command acts: link latency plus watchdog time",
              ParamKind::kReal, 0.0, 2.0, &P::reaction_time_s, {}},
    ParamSpec{"margin", "velocities", "m",
              "Clearance kept in the braking and footprint checks (covers range noise)",
              ParamKind::kReal, 0.0, 0.5, &P::margin_m, {}},
    ParamSpec{"horizon", "velocities", "s", "Look-ahead of the acceleration searches",
              ParamKind::kReal, 0.3, 10.0, &P::horizon_s, {}},
    ParamSpec{"search_max_nodes", "velocities", "nodes",
              "Node budget of each acceleration search (bounds the cycle time)", ParamKind::kInt,
              50, 200000, &P::search_max_nodes, {}},
    ParamSpec{"escape_hold_cycles", "velocities", "cycles",
              "Cycles held still by the footprint check before escaping", ParamKind::kInt, 1,
              1000, &P::escape_hold_cycles, {}},
    ParamSpec{"backout_memory", "velocities", "s",
              "A robot whose laser does not see behind it may back up where its sweep stays "
              "inside the space its own footprint covered this recently; 0: never blind",
              ParamKind::kReal, 0.0, 600.0, &P::backout_memory_s, {}},
    ParamSpec{"narrow_lineup", "velocities", "",
              "1: in a narrow passage, head only for way-points the robot's body reaches "
              "straight past every hit (lines it up with a door before entering)",
              ParamKind::kInt, 0, 1, &P::narrow_lineup, {}},

    ParamSpec{"tracking", "people", "",
              "1: track obstacles from the laser and plan around where moving ones will be "
              "(a still world plans as with 0)",
              ParamKind::kInt, 0, 1, &P::tracking, {}},
    ParamSpec{"predict_horizon", "people", "s",
              "How far ahead a moving obstacle's way is kept clear in the grid and checked in "
              "the braking sweep",
              ParamKind::kReal, 0.0, 6.0, &P::predict_horizon_s, {}},
    ParamSpec{"predict_margin", "people", "m",
              "Added to a moving obstacle's radius (its velocity's uncertainty grows it further)",
              ParamKind::kReal, 0.0, 1.0, &P::predict_margin_m, {}},
    ParamSpec{"evade", "people", "",
              "1: when the command would leave the robot at rest where a moving obstacle is "
              "predicted to reach it, drive out of its way instead (with tracking)",
              ParamKind::kInt, 0, 1, &P::evade, {}},

    ParamSpec{"goal_tolerance", "goal", "m", "The goal is reached within this distance",
              ParamKind::kReal, 0.01, 5.0, &P::goal_tolerance_m, {}},
    ParamSpec{"goal_angle_tolerance", "goal", "rad",
              "...and, when it has a heading, within this angle of it", ParamKind::kReal, 0.005,
              1.0, &P::goal_angle_tolerance_rad, {}},
};

constexpr double kRadPerDeg = M_PI / 180.0;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Messages are built by appending: GCC 12 warns falsely (-Wrestrict) on long chains of +.
Error rangeError(const ParamSpec& spec, std::string_view got) {
  std::string m = "parameter '";
  // NaN and infinity are no numbers to a person, not numbers out of range.
  const bool finite = got != "nan" && got != "-nan" && got != "inf" && got != "-inf";
  m.append(spec.name).append("': ").append(got);
  m.append(finite ? " is outside its range [" : " is not a finite number; its range is [");
  m.append(number(spec.min)).append(", ").append(number(spec.max)).append("]");
  if (!spec.unit.empty()) m.append(" ").append(spec.unit);
  return Error{std::move(m)};
}

std::optional<double> parseNumber(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty()) return std::nullopt;
  std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

RobotLimits robotOf(const Params& p) {
  RobotLimits r;
  r.drive = p.drive;
  r.radius_m = p.radius_m;
  r.length_m = p.radius_m > 0 ? 2.0 * p.radius_m : p.length_m;
  r.width_m = p.radius_m > 0 ? 2.0 * p.radius_m : p.width_m;
  r.track_width_m = p.track_width_m;
  r.max_v_mps = std::max(p.max_v_mps, p.max_vy_mps);
  r.max_omega_radps = p.max_omega_radps;
  r.max_acc_v_mps2 = p.max_acc_v_mps2;
  r.max_acc_omega_radps2 = p.max_acc_omega_radps2;
  return r;
}

std::string_view toString(DriveType drive) { return kDriveNames[static_cast<int>(drive)]; }
std::string_view toString(Heuristic heuristic) {
  return kHeuristicNames[static_cast<int>(heuristic)];
}

std::span<const ParamSpec> parameterTable() { return kTable; }

const ParamSpec* findParam(std::string_view name) {
  for (const auto& spec : kTable) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

double paramValue(const Params& params, const ParamSpec& spec) {
  return std::visit(
      [&](auto member) -> double {
        using T = std::remove_cvref_t<decltype(params.*member)>;
        if constexpr (std::is_same_v<T, std::vector<AngleSector>>) {
          return std::nan("");
        } else {
          return static_cast<double>(params.*member);
        }
      },
      spec.field);
}

Status setParamValue(Params& params, const ParamSpec& spec, double value) {
  if (spec.kind == ParamKind::kSectors) {
    return Error{"parameter '" + std::string(spec.name) + "' is a list of sectors, not a number"};
  }
  if (!std::isfinite(value) || value < spec.min || value > spec.max) {
    return rangeError(spec, number(value));
  }
  if ((spec.kind == ParamKind::kInt || spec.kind == ParamKind::kEnum) &&
      value != std::floor(value)) {
    return Error{"parameter '" + std::string(spec.name) + "': " + number(value) +
                 " is not a whole number"};
  }
  std::visit(
      [&](auto member) {
        using T = std::remove_cvref_t<decltype(params.*member)>;
        if constexpr (!std::is_same_v<T, std::vector<AngleSector>>) {
          if constexpr (std::is_same_v<T, double>) {
            params.*member = value;
          } else {
            params.*member = static_cast<T>(static_cast<int>(value));
          }
        }
      },
      spec.field);
  return {};
}

/// A sector spans at most a whole turn (and a hair, for [-180, 180] given in radians rounded).
constexpr double kMaxSectorWidthRad = 2.0 * M_PI + 1e-9;
constexpr const char* kSectorWidth = "a sector spans at most 360 degrees";

/// What a sector's bounds must be, in the words of a scenario's blind_sectors_deg.
constexpr const char* kSectorOrder =
    "expected from < to (a sector runs counter-clockwise from 'from' to 'to'; one across the back "
    "is 170:190)";

Status setParamFromString(Params& params, std::string_view name, std::string_view text) {
  const ParamSpec* spec = findParam(name);
  if (spec == nullptr) return Error{"unknown parameter '" + std::string(name) + "'"};
  if (spec->kind == ParamKind::kEnum) {
    for (size_t i = 0; i < spec->choices.size(); ++i) {
      if (spec->choices[i] == text) return setParamValue(params, *spec, static_cast<double>(i));
    }
    std::string names;
    for (auto c : spec->choices) names += (names.empty() ? "" : ", ") + std::string(c);
    return Error{"parameter '" + std::string(name) + "': '" + std::string(text) +
                 "' is not one of " + names};
  }
  if (spec->kind == ParamKind::kSectors) {
    std::vector<AngleSector> sectors;
    std::string_view rest = text;
    while (!rest.empty()) {
      const size_t comma = rest.find(',');
      const std::string_view item = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      const size_t colon = item.find(':');
      auto from =
          colon == std::string_view::npos ? std::nullopt : parseNumber(item.substr(0, colon));
      auto to =
          colon == std::string_view::npos ? std::nullopt : parseNumber(item.substr(colon + 1));
      if (!from || !to || !std::isfinite(*from) || !std::isfinite(*to)) {
        return Error{"parameter 'blind_sectors': '" + std::string(item) +
                     "' is not a from:to pair of degrees"};
      }
      if (!(*from < *to)) {  // as a scenario's blind_sectors_deg: both say the same of [2, 1]
        return Error{"parameter 'blind_sectors': '" + std::string(item) + "': " + kSectorOrder};
      }
      sectors.push_back({*from * kRadPerDeg, *to * kRadPerDeg});
    }
    params.blind_sectors = std::move(sectors);
    return {};
  }
  const auto v = parseNumber(text);
  if (!v) {
    return Error{"parameter '" + std::string(name) + "': '" + std::string(text) +
                 "' is not a number"};
  }
  return setParamValue(params, *spec, *v);
}

std::string formatParam(const Params& params, const ParamSpec& spec) {
  if (spec.kind == ParamKind::kEnum) {
    return std::string(spec.choices[static_cast<size_t>(paramValue(params, spec))]);
  }
  if (spec.kind == ParamKind::kSectors) {
    std::string out;
    for (const auto& s : params.blind_sectors) {
      if (!out.empty()) out += ',';
      out.append(number(s.from_rad / kRadPerDeg)).append(":").append(number(s.to_rad / kRadPerDeg));
    }
    return out;
  }
  return number(paramValue(params, spec));
}

Status validate(const Params& params) {
  for (const auto& spec : kTable) {
    if (spec.kind == ParamKind::kSectors) continue;
    const double v = paramValue(params, spec);
    if (!std::isfinite(v) || v < spec.min || v > spec.max) return rangeError(spec, number(v));
  }
  if (params.l_sec_min_m > params.l_sec_m) {
    return Error{"parameter 'l_sec_min' (" + number(params.l_sec_min_m) +
                 " m) must not exceed 'l_sec' (" + number(params.l_sec_m) + " m)"};
  }
  if (params.escape_v_mps > params.max_v_mps) {
    return Error{"parameter 'escape_v' must not exceed 'max_v'"};
  }
  if (params.escape_omega_radps > params.max_omega_radps) {
    return Error{"parameter 'escape_omega' must not exceed 'max_omega'"};
  }
  for (const auto& s : params.blind_sectors) {
    if (!std::isfinite(s.from_rad) || !std::isfinite(s.to_rad)) {
      return Error{"parameter 'blind_sectors': a sector bound is not finite"};
    }
    if (!(s.from_rad < s.to_rad)) {
      return Error{"parameter 'blind_sectors': [" + number(s.from_rad / kRadPerDeg) + ", " +
                   number(s.to_rad / kRadPerDeg) + "]: " + kSectorOrder};
    }
    if (s.to_rad - s.from_rad > kMaxSectorWidthRad) {
      // The planner reads angles modulo a turn: a wider sector would be a narrow one.
      return Error{"parameter 'blind_sectors': [" + number(s.from_rad / kRadPerDeg) + ", " +
                   number(s.to_rad / kRadPerDeg) + "]: " + kSectorWidth};
    }
  }
  return {};
}

}  // namespace colav::core
