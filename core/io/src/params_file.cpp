#include "colav/io/params_file.hpp"

#include "colav/io/params_yaml.hpp"
#include "colav/io/read_file.hpp"
#include "colav/io/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace colav::io {
namespace {

using core::ParamKind;
using core::Params;
using core::ParamSpec;

// The factor core::setParamFromString uses to turn the degrees of blind_sectors into radians.
constexpr double kRadPerDeg = M_PI / 180.0;

/// The shortest text that reads back (strtod, from_chars) to exactly `v`.
std::string shortest(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc{}) return std::to_string(v);
  return std::string(buf, end);
}

/// A degree value that setParamFromString turns back into exactly `rad`, when one is near.
double degreesFor(double rad) {
  const double deg = rad / kRadPerDeg;
  if (!std::isfinite(deg) || deg * kRadPerDeg == rad) return deg;
  double up = deg, down = deg;
  for (int i = 0; i < 8; ++i) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    if (up * kRadPerDeg == rad) return up;
    if (down * kRadPerDeg == rad) return down;
  }
  return deg;
}

/// The schema of a parameter file: the parameter table's names, kinds and descriptions. Values
/// are read by core::setParamFromString, the table's own reading (ranges, choices, sectors), which
/// --set and the studio share, so a file and a --set refuse the same values with the same words.
const YamlSchema& paramsSchema() {
  static const std::vector<YamlField> fields = [] {
    std::vector<YamlField> out;
    for (const ParamSpec& spec : core::parameterTable()) {
      YamlField f;
      f.name = spec.name;
      f.description = spec.description;
      switch (spec.kind) {
        case ParamKind::kReal:
          f.type = YamlType::kNumber;
          break;
        case ParamKind::kInt:
          f.type = YamlType::kWholeNumber;
          break;
        case ParamKind::kEnum:
          f.type = YamlType::kChoice;
          f.choices = spec.choices;
          break;
        case ParamKind::kSectors:
          f.type = YamlType::kAny;
          break;
      }
      out.push_back(f);
    }
    return out;
  }();
  static const YamlSchema schema{
      fields, "parameter", false,
      "a name from the parameter table, e.g. 'l_sec', 'max_v', 'heuristic'", {}};
  return schema;
}

/// The names quoted in `text` ("parameter 'escape_v' must not exceed 'max_v'"), in order.
std::vector<std::string> quotedNames(std::string_view text) {
  std::vector<std::string> names;
  for (size_t at = text.find('\''); at != std::string_view::npos;) {
    const size_t end = text.find('\'', at + 1);
    if (end == std::string_view::npos) break;
    names.emplace_back(text.substr(at + 1, end - at - 1));
    at = text.find('\'', end + 1);
  }
  return names;
}

/// The table's message without its leading "parameter 'NAME': ", which the file's error already
/// gives as its field ("p.yaml:3:8: max_v: 7 is outside its range ...").
std::string withoutName(const std::string& message, const std::string& name) {
  const std::string prefix = "parameter '" + name + "': ";
  return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
}

class Parser {
 public:
  Parser(std::string_view source, std::string_view key_path)
      : source_(source), key_path_(key_path) {}

  /// The one format: "file:line:col: path: what", the path the parameter's ("params.max_v").
  [[nodiscard]] Error at(const YAML::Mark& mark, const std::string& what,
                         const std::string& name = {}) const {
    return yamlError(source_, mark, name.empty() ? key_path_ : pathOf(name), what);
  }

  [[nodiscard]] std::string pathOf(const std::string& name) const {
    return key_path_.empty() ? name : key_path_ + "." + name;
  }

  Status setSectors(Params& params, const std::string& name, const YAML::Node& value,
                    const YAML::Mark& where) const {
    const std::string expected = "expected a list of [from_deg, to_deg] pairs";
    std::string text;  // the "a:b,c:d" form setParamFromString reads
    if (!value.IsNull()) {
      if (!value.IsSequence()) {
        return at(where, "parameter '" + name + "': " + expected + ", got " + describeYaml(value),
                  name);
      }
      for (const auto& item : value) {
        if (!item.IsSequence() || item.size() != 2) {
          return at(item.Mark(),
                    "parameter '" + name + "': " + expected + ", got " + describeYaml(item),
                    name);
        }
        std::string pair;
        for (const auto& bound : item) {
          const auto v = bound.IsScalar() ? parseNumber(bound.Scalar()) : std::nullopt;
          if (!v || !std::isfinite(*v)) {
            return at(bound.Mark(), "parameter '" + name +
                                        "': expected a finite number of degrees, got " +
                                        describeYaml(bound),
                      name);
          }
          if (!pair.empty()) pair += ':';  // appended: GCC 12 warns wrongly (-Wrestrict) on +
          pair += shortest(*v);
        }
        if (!text.empty()) text += ',';
        text += pair;
      }
    }
    const Status st = core::setParamFromString(params, name, text);
    if (!st) return at(where, withoutName(st.error().message, name), name);
    return {};
  }

  /// Sets one parameter; `where` is the value's position (the key's when the value is empty).
  Status setOne(Params& params, const ParamSpec& spec, const std::string& name,
                const YAML::Node& value, const YAML::Mark& where) const {
    if (spec.kind == ParamKind::kSectors) return setSectors(params, name, value, where);
    if (!value.IsScalar()) {
      std::string expected = "a number";
      if (spec.kind == ParamKind::kInt) expected = "a whole number";
      if (spec.kind == ParamKind::kEnum) {
        expected = "one of";
        for (size_t i = 0; i < spec.choices.size(); ++i) {
          expected += (i == 0 ? " " : ", ") + std::string(spec.choices[i]);
        }
      }
      return at(where, "expected " + expected + ", got " + describeYaml(value), name);
    }
    const Status st = core::setParamFromString(params, name, value.Scalar());
    if (!st) return at(where, withoutName(st.error().message, name), name);
    return {};
  }

  Result<Params> parse(std::string_view text, Params params) const {
    Result<YAML::Node> doc = parseYamlDocument(text, source_);
    if (!doc) return doc.error();
    const YAML::Node& root = doc.value();
    if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
      return at(root.Mark(), "expected a map of 'parameter: value' entries at the top level, got " +
                                 describeYaml(root));
    }
    Result<YamlMap> map = read(root);
    if (!map) return map.error();
    Result<Params> applied = apply(map.value(), std::move(params));
    if (!applied) return applied.error();
    return finish(map.value(), root, applied.value());
  }

  /// The map `node` (null: empty): its keys parameter names, each given once.
  [[nodiscard]] Result<YamlMap> read(const YAML::Node& node) const {
    try {
      return YamlMap::read(source_, node, node.Mark(), key_path_, &paramsSchema());
    } catch (const YAML::Exception& e) {  // not expected: the accessors do not throw
      return at(e.mark, std::string("YAML error: ") + e.what());
    }
  }

  /// Applies `map`'s values over `params`, in the file's order, without validating.
  Result<Params> apply(const YamlMap& map, Params params) const {
    try {
      for (const auto& [name, e] : map.entries()) {
        const ParamSpec* spec = core::findParam(name);
        if (Status st = setOne(params, *spec, name, e.value, e.mark()); !st) return st.error();
      }
    } catch (const YAML::Exception& e) {  // not expected: the accessors above do not throw
      return at(e.mark, std::string("YAML error: ") + e.what());
    }
    return params;
  }

 private:
  /// The rules that tie parameters together; a broken one is placed at the first parameter it
  /// names that the file gives ("parameter 'escape_v' must not exceed 'max_v'"), else the file.
  Result<Params> finish(const YamlMap& map, const YAML::Node& root, const Params& params) const {
    if (Status st = core::validate(params); !st) {
      const std::string& what = st.error().message;
      for (const std::string& name : quotedNames(what)) {
        if (const YamlEntry* e = map.find(name)) return at(e->key.Mark(), what, name);
      }
      return at(root.IsDefined() ? root.Mark() : YAML::Mark::null_mark(), what);
    }
    return params;
  }

  std::string source_;
  std::string key_path_;
};

}  // namespace

std::optional<double> parseNumber(std::string_view text) {
  if (text.empty()) return std::nullopt;
  double v = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc{} || ptr != last) return std::nullopt;
  return v;
}

Result<core::Params> parseParamsNode(const YAML::Node& map, std::string_view source_name,
                                     core::Params base, std::string_view key_path) {
  const Parser parser(source_name, key_path);
  Result<YamlMap> fields = parser.read(map);
  if (!fields) return fields.error();
  return parser.apply(fields.value(), std::move(base));
}

Result<core::Params> parseParams(std::string_view yaml_text, std::string_view source_name,
                                 core::Params base) {
  return Parser(source_name, {}).parse(yaml_text, std::move(base));
}

Result<core::Params> loadParams(const std::filesystem::path& path, core::Params base) {
  Result<std::string> text = readRegularFile(path, "parameter file", kMaxParamsBytes);
  if (!text) return text.error();
  return parseParams(text.value(), path.string(), std::move(base));
}

std::string dumpParams(const core::Params& params) {
  std::string out =
      "# colav planner parameters. Every parameter is listed; a file may give any subset.\n"
      "# Each comment gives the unit, the allowed range and what the parameter does.\n";
  std::string_view group;
  for (const auto& spec : core::parameterTable()) {
    if (spec.group != group) {
      group = spec.group;
      out += "\n# --- " + std::string(group) + " ---\n";
    }
    std::string value;
    std::string info;
    switch (spec.kind) {
      case ParamKind::kReal:
        value = shortest(core::paramValue(params, spec));
        info = (spec.unit.empty() ? "" : std::string(spec.unit) + ", ") + "in [" +
               shortest(spec.min) + ", " + shortest(spec.max) + "]";
        break;
      case ParamKind::kInt:
        value = std::to_string(static_cast<long long>(core::paramValue(params, spec)));
        info = (spec.unit.empty() ? "" : std::string(spec.unit) + ", ") + "whole number in [" +
               shortest(spec.min) + ", " + shortest(spec.max) + "]";
        break;
      case ParamKind::kEnum:
        value = core::formatParam(params, spec);
        info = "one of";
        for (size_t i = 0; i < spec.choices.size(); ++i) {
          info += (i == 0 ? " " : ", ") + std::string(spec.choices[i]);
        }
        break;
      case ParamKind::kSectors:
        value = "[";
        for (size_t i = 0; i < params.blind_sectors.size(); ++i) {
          const auto& s = params.blind_sectors[i];
          value += (i == 0 ? "[" : ", [") + shortest(degreesFor(s.from_rad)) + ", " +
                   shortest(degreesFor(s.to_rad)) + "]";
        }
        value += "]";
        info = std::string(spec.unit) + ", a list of [from, to] pairs";
        break;
    }
    std::string line = std::string(spec.name) + ": " + value;
    if (line.size() < 32) line.resize(32, ' ');
    out += line + "  # " + info + ". " + std::string(spec.description) + "\n";
  }
  return out;
}

Result<core::Params> applyParamOverrides(core::Params base, const std::filesystem::path& file,
                                         const std::vector<std::string>& sets) {
  core::Params params = std::move(base);
  if (!file.empty()) {
    auto loaded = loadParams(file, params);
    if (!loaded) return loaded.error();
    params = loaded.value();
  }
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos) return Error{"--set '" + s + "' is not name=value"};
    if (Status st = core::setParamFromString(params, s.substr(0, eq), s.substr(eq + 1)); !st) {
      return Error{"--set " + st.error().message};
    }
  }
  if (Status st = core::validate(params); !st) return st.error();
  return params;
}

}  // namespace colav::io
