#include "colav/io/param_reference.hpp"

#include <charconv>
#include <cmath>

#include "colav/core/params.hpp"

namespace colav::io {
namespace {

using core::ParamKind;

/// The shortest plain decimal that reads back to exactly `v` (0.05, not 0.050000000000000003;
/// 200000, not 2e+05).
std::string shortest(double v) {
  char buf[400];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  if (ec != std::errc{}) return std::to_string(v);
  return std::string(buf, end);
}

/// Table-cell text: characters Markdown would read as markup (a `|` ends the cell, `*` turns
/// "k_v*l1*|v|" italic) are escaped.
std::string cell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|' || c == '*' || c == '\\' || c == '<' || c == '`' || c == '[' || c == ']') {
      out += '\\';
    }
    out += c;
  }
  return out;
}

std::string code(std::string_view text) {
  // Piece by piece: GCC 12 at -O3 warns, falsely, of an overlapping copy in "`" + s + "`".
  std::string out(1, '`');
  out.append(text);
  out.push_back('`');
  return out;
}

std::string defaultText(const core::Params& defaults, const core::ParamSpec& spec) {
  switch (spec.kind) {
    case ParamKind::kReal:
      return shortest(core::paramValue(defaults, spec));
    case ParamKind::kInt:
      return std::to_string(static_cast<long long>(core::paramValue(defaults, spec)));
    case ParamKind::kEnum:
      return code(core::formatParam(defaults, spec));
    case ParamKind::kSectors: {
      const std::string text = core::formatParam(defaults, spec);
      return text.empty() ? "none" : code(text);
    }
  }
  return {};
}

std::string rangeText(const core::ParamSpec& spec) {
  switch (spec.kind) {
    case ParamKind::kReal:
      return shortest(spec.min) + " to " + shortest(spec.max);
    case ParamKind::kInt:
      return shortest(spec.min) + " to " + shortest(spec.max) + ", whole";
    case ParamKind::kEnum: {
      std::string out = "one of ";
      for (size_t i = 0; i < spec.choices.size(); ++i) {
        out += (i == 0 ? "" : ", ") + code(spec.choices[i]);
      }
      return out;
    }
    case ParamKind::kSectors:
      return "from:to pairs (see below)";
  }
  return {};
}

}  // namespace

std::string paramReferenceMarkdown() {
  const core::Params defaults{};
  std::string out;
  out += kParamReferenceNotice;
  out += "\n\n# Parameter reference\n\n";
  out +=
      "Every parameter of the planner, in the order of its table (`core::parameterTable()`), "
      "grouped as there. The default is the planner's own (`core::Params{}`); a scenario's "
      "`robot:` and `params:` sections, a parameter file (`--params FILE`) and `--set "
      "name=value` change it, in that order. A parameter file is a flat YAML map `name: "
      "value` that may give any subset; `colav-sim params` prints a complete one. A value "
      "outside its range is refused with the parameter's name and range. The studio builds "
      "its sliders and tooltips from the same table.\n\n";
  out +=
      "Beyond the ranges, `l_sec_min` must not exceed `l_sec`, `escape_v` not `max_v`, and "
      "`escape_omega` not `max_omega`.\n";

  std::string_view group;
  bool sectors = false;
  std::string enums;                         // "`drive`, `heuristic`"
  const core::ParamSpec* example = nullptr;  // the first enum, for the example
  for (const core::ParamSpec& spec : core::parameterTable()) {
    if (spec.kind == ParamKind::kEnum && !spec.choices.empty()) {
      enums += (enums.empty() ? "" : ", ") + code(spec.name);
      if (example == nullptr) example = &spec;
    }
    if (spec.group != group) {
      group = spec.group;
      out += "\n## " + std::string(group) + "\n\n";
      out += "| name | default | range | unit | description |\n";
      out += "| --- | --- | --- | --- | --- |\n";
    }
    sectors = sectors || spec.kind == ParamKind::kSectors;
    out += "| " + code(spec.name) + " | " + defaultText(defaults, spec) + " | " + rangeText(spec) +
           " | " + cell(spec.unit) + " | " + cell(spec.description) + " |\n";
  }

  out += "\n## Notation\n\n";
  if (example != nullptr) {
    const std::string name(example->name), choice(example->choices.back());
    out += "- An enum (" + enums + ") takes the name of one of its choices: `" + name + ": " +
           choice + "` in a file, `--set " + name + "=" + choice + "` on a command line.\n";
  }
  out += "- A whole-number parameter (range marked *whole*) refuses a fraction.\n";
  if (sectors) {
    out +=
        "- Sectors (`blind_sectors`) are parts of the laser's field whose beams the planner "
        "skips, in degrees in the robot's frame: 0 is straight ahead, angles grow "
        "counter-clockwise (to the left), and a sector runs counter-clockwise from its first "
        "bound to its second, the first smaller (one across the back is 170:190, never 170:-170; "
        "as in a scenario's `blind_sectors_deg`). In a parameter file they are a "
        "list of [from, to] pairs, `blind_sectors: [[-100, -80], [80, 100]]`; on a command line "
        "from:to pairs separated by commas, `--set blind_sectors=-100:-80,80:100`; an empty "
        "list (`[]`, or `--set blind_sectors=`) skips no beam.\n";
  }
  return out;
}

}  // namespace colav::io
