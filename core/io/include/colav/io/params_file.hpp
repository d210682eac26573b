#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"

namespace colav::io {

/// Reads a parameter file: a flat YAML map `name: value` over `base`, then validates the result.
///
/// Names are those of core::parameterTable(); enums are given by name (`drive: omni`) and
/// `blind_sectors` as a list of [from_deg, to_deg] pairs (`[[-100, -80], [80, 100]]`). Keys that
/// are absent keep their value from `base`. Errors name the file, the line and column, the
/// parameter and what was expected ("slow.yaml:3:8: max_v: parameter 'max_v': 7 is outside its
/// range [0.05, 5] m/s"), in the one format of yaml_reader.hpp.
[[nodiscard]] Result<core::Params> loadParams(const std::filesystem::path& path,
                                              core::Params base = {});

/// Parses parameter YAML text as loadParams does; `source_name` stands for the file in errors.
[[nodiscard]] Result<core::Params> parseParams(std::string_view yaml_text,
                                               std::string_view source_name,
                                               core::Params base = {});

/// `base`, then the parameter file (when given), then each `name=value` override in order, then
/// the rules that tie parameters together; the first problem is the error (the command line's
/// --params and --set, in every program).
[[nodiscard]] Result<core::Params> applyParamOverrides(core::Params base,
                                                       const std::filesystem::path& file,
                                                       const std::vector<std::string>& sets);

/// Writes every parameter, grouped as in the table, each with its unit and description as a
/// comment; loadParams/parseParams read the text back to exactly the same Params.
[[nodiscard]] std::string dumpParams(const core::Params& params);

}  // namespace colav::io
