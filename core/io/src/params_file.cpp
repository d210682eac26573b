#include "colav/io/params_file.hpp"

#include "colav/io/params_yaml.hpp"
#include "colav/io/read_file.hpp"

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

/// Levenshtein distance, for "did you mean" on unknown keys.
size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string unknownKeyMessage(const std::string& name) {
  std::string msg = "unknown parameter '" + name + "'";
  const ParamSpec* best = nullptr;
  size_t best_d = 3;  // suggest only names within two edits
  for (const auto& spec : core::parameterTable()) {
    const size_t d = editDistance(name, spec.name);
    if (d < best_d) {
      best_d = d;
      best = &spec;
    }
  }
  if (best != nullptr) {
    msg += " (did you mean '" + std::string(best->name) + "'?)";
  } else {
    msg += " (expected a name from the parameter table, e.g. 'l_sec', 'max_v', 'heuristic')";
  }
  return msg;
}

class Parser {
 public:
  Parser(std::string_view source, std::string_view key_path)
      : source_(source), key_path_(key_path) {}

  /// "file:line: what", with the key path ("params.max_v: ") after the line when one is set.
  [[nodiscard]] Error at(const YAML::Mark& mark, const std::string& what,
                         const std::string& name = {}) const {
    std::string msg = source_;
    if (!mark.is_null()) msg += ":" + std::to_string(mark.line + 1);
    msg += ": ";
    if (!key_path_.empty()) msg += key_path_ + (name.empty() ? "" : "." + name) + ": ";
    return Error{msg + what};
  }

  static std::string kindOf(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Null:
        return "nothing";
      case YAML::NodeType::Scalar:
        return "'" + node.Scalar() + "'";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Undefined:
        break;
    }
    return "nothing";
  }

  Status setSectors(Params& params, const std::string& name, const YAML::Node& value,
                    const YAML::Mark& where) const {
    const std::string expected = "expected a list of [from_deg, to_deg] pairs";
    std::string text;  // the "a:b,c:d" form setParamFromString reads
    if (!value.IsNull()) {
      if (!value.IsSequence()) {
        return at(where, "parameter '" + name + "': " + expected + ", got " + kindOf(value),
                  name);
      }
      for (const auto& item : value) {
        if (!item.IsSequence() || item.size() != 2) {
          return at(item.Mark(),
                    "parameter '" + name + "': " + expected + ", got " + kindOf(item) +
                        (item.IsSequence() ? " of " + std::to_string(item.size()) + " items" : ""),
                    name);
        }
        std::string pair;
        for (const auto& bound : item) {
          const auto v = bound.IsScalar() ? parseNumber(bound.Scalar()) : std::nullopt;
          if (!v || !std::isfinite(*v)) {
            return at(bound.Mark(), "parameter '" + name +
                                        "': expected a finite number of degrees, got " +
                                        kindOf(bound),
                      name);
          }
          pair += (pair.empty() ? "" : ":") + shortest(*v);
        }
        text += (text.empty() ? "" : ",") + pair;
      }
    }
    const Status st = core::setParamFromString(params, name, text);
    if (!st) return at(where, st.error().message, name);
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
      return at(where, "parameter '" + name + "': expected " + expected + ", got " + kindOf(value),
                name);
    }
    const Status st = core::setParamFromString(params, name, value.Scalar());
    if (!st) return at(where, st.error().message, name);
    return {};
  }

  Result<Params> parse(std::string_view text, Params params) const {
    Result<YAML::Node> doc = parseYamlDocument(text, source_);
    if (!doc) return doc.error();
    const YAML::Node& root = doc.value();
    if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
      return at(root.Mark(),
                "expected a map of 'name: value' lines at the top level, got " + kindOf(root));
    }
    Result<Params> applied = apply(root, std::move(params));
    if (!applied) return applied.error();
    return finish(applied.value());
  }

  /// Applies the map `node` (null: nothing) over `params`, without validating.
  Result<Params> apply(const YAML::Node& node, Params params) const {
    if (!node.IsDefined() || node.IsNull()) return params;  // an empty map changes nothing
    if (!node.IsMap()) {
      return at(node.Mark(), "expected a map of 'name: value' lines, got " + kindOf(node));
    }
    std::map<std::string, int> seen;  // name -> line of its first occurrence
    try {
      for (const auto& kv : node) {
        const YAML::Node& key = kv.first;
        const YAML::Node& value = kv.second;
        if (!key.IsScalar()) {
          return at(key.Mark(), "expected a parameter name as key, got " + kindOf(key));
        }
        const std::string name = key.Scalar();
        const int line = key.Mark().line + 1;
        if (const auto it = seen.find(name); it != seen.end()) {
          return at(key.Mark(),
                    "parameter '" + name + "' is given twice (first on line " +
                        std::to_string(it->second) + ")",
                    name);
        }
        seen.emplace(name, line);
        const ParamSpec* spec = core::findParam(name);
        if (spec == nullptr) return at(key.Mark(), unknownKeyMessage(name), name);
        const YAML::Mark where = value.IsNull() ? key.Mark() : value.Mark();
        if (Status st = setOne(params, *spec, name, value, where); !st) return st.error();
      }
    } catch (const YAML::Exception& e) {  // not expected: the accessors above do not throw
      return at(e.mark, std::string("YAML error: ") + e.what());
    }
    return params;
  }

 private:
  Result<Params> finish(const Params& params) const {
    if (Status st = core::validate(params); !st) {
      return Error{source_ + ": " + st.error().message};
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
  return Parser(source_name, key_path).apply(map, std::move(base));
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
