#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "colav/core/result.hpp"
#include "colav/sim/runner.hpp"

namespace colav::sim {

/// The report as one line of JSON (SCENARIO.md's fields first, then ours).
[[nodiscard]] std::string toJson(const RunReport& report);

/// The trace's CSV header row and one row per step: t,x,y,yaw,v,omega.
[[nodiscard]] std::string traceHeader();
[[nodiscard]] std::string traceRow(const SimState& state);

/// Reference path lengths of a benchmark, world index -> metres, from lines "index length"
/// (BARN's path_lengths.txt).
[[nodiscard]] Result<std::map<int, double>> readPathLengths(const std::filesystem::path& path);

/// The reference length for a scenario file named like "barn_042.yaml" from a path_lengths.txt
/// beside it, when there is one.
[[nodiscard]] std::optional<double> referenceBesideFile(const std::filesystem::path& scenario_file);

}  // namespace colav::sim
