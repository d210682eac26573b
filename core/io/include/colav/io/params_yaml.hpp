#pragma once

#include <optional>
#include <string_view>

#include "colav/core/params.hpp"
#include "colav/core/result.hpp"

namespace YAML {
class Node;  // yaml-cpp's; callers that hold a node include <yaml-cpp/yaml.h> themselves
}  // namespace YAML

namespace colav::io {

/// Applies a YAML map of parameter overrides (`name: value`, as in a parameter file) to `base`,
/// as parseParams does, with the same errors; lines come from the node's marks, so a map inside
/// a larger file (a scenario's `params:`) reports that file's lines. A null node changes nothing.
///
/// With `key_path` set (say "params") each message names the key as a field path after the
/// position (the one format of colav_io's yaml_reader.hpp):
/// `file:12:3: params.max_speed: unknown parameter 'max_speed' (did you mean 'max_v'?)`; without
/// it, the parameter's name alone (`file:12:1: max_speed: ...`).
/// The result is NOT validated: call core::validate() when every other change is made.
[[nodiscard]] Result<core::Params> parseParamsNode(const YAML::Node& map,
                                                   std::string_view source_name,
                                                   core::Params base = {},
                                                   std::string_view key_path = {});

/// Parses `text` as exactly one YAML document, the reader every YAML file of colav goes through.
/// Errors are "source:LINE:COL: malformed YAML: what": yaml-cpp's own, and what it lets pass: a
/// second document (`---`), a quoted text the file ends inside, nesting deeper than
/// kMaxYamlDepth levels (yaml-cpp stops at some thousands with "bad file").
[[nodiscard]] Result<YAML::Node> parseYamlDocument(std::string_view text,
                                                   std::string_view source_name);

/// How deeply lists and maps may nest in colav's YAML files (a scenario needs 5).
inline constexpr int kMaxYamlDepth = 64;

/// A YAML scalar's text as a number, strictly: the whole text as std::from_chars reads it (an
/// optional leading '+'; no spaces, no hex). "inf" and "nan" are read, so check isfinite.
[[nodiscard]] std::optional<double> parseNumber(std::string_view text);

}  // namespace colav::io
