#include "colav/io/yaml_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "colav/io/params_yaml.hpp"

namespace colav::io {
namespace {

/// A number as messages show it: short, and as a person would write it.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string expectedNumber(YamlSign sign) {
  switch (sign) {
    case YamlSign::kPositive:
      return "a positive number";
    case YamlSign::kNonNegative:
      return "a number >= 0";
    case YamlSign::kAny:
      break;
  }
  return "a finite number";
}

/// "a, b or c".
std::string alternatives(std::span<const std::string_view> choices) {
  std::string names;
  for (size_t i = 0; i < choices.size(); ++i) {
    names += (i == 0 ? "" : (i + 1 == choices.size() ? " or " : ", ")) + std::string(choices[i]);
  }
  return names;
}

}  // namespace

Error yamlError(std::string_view source, const YAML::Mark& mark, std::string_view path,
                std::string_view what) {
  std::string msg(source);
  const bool placed = !mark.is_null() && mark.line >= 0 && mark.column >= 0;
  msg += ':';
  msg += std::to_string(placed ? mark.line + 1 : 1);
  msg += ':';
  msg += std::to_string(placed ? mark.column + 1 : 1);
  msg += ": ";
  if (!path.empty()) {
    msg += path;
    msg += ": ";
  }
  msg += what;
  return Error{std::move(msg)};
}

std::string describeYaml(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      if (parseNumber(text)) return text;
      return "'" + text + "'";
    }
    case YAML::NodeType::Sequence:
      return node.size() == 0 ? "an empty list"
                              : "a list of " + std::to_string(node.size()) +
                                    (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::size_t editDistance(std::string_view a, std::string_view b) {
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

const YamlField* YamlSchema::find(std::string_view name) const {
  for (const YamlField& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string expectedText(const YamlField& field) {
  if (!field.description.empty()) return std::string(field.description);
  switch (field.type) {
    case YamlType::kNumber:
      return expectedNumber(field.sign);
    case YamlType::kWholeNumber:
      return "a whole number >= " + std::to_string(field.min_whole);
    case YamlType::kText:
      return "a text";
    case YamlType::kBool:
      return "true or false";
    case YamlType::kChoice:
      return alternatives(field.choices);
    case YamlType::kAny:
      break;
  }
  return "a value";
}

Result<YamlMap> YamlMap::read(std::string_view source, const YAML::Node& node,
                              const YAML::Mark& mark, std::string path, const YamlSchema* schema,
                              std::string_view context) {
  YamlMap m;
  m.source_ = std::string(source);
  m.path_ = std::move(path);
  m.mark_ = mark;
  m.schema_ = schema;
  if (!node.IsDefined() || node.IsNull()) return m;
  const std::string_view noun = schema != nullptr ? schema->noun : "key";
  if (!node.IsMap()) {
    return m.fail(
        mark, m.path_,
        "expected a map of '" + std::string(noun) + ": value' entries, got " + describeYaml(node));
  }
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      return m.fail(kv.first.Mark(), m.path_,
                    "expected a " + std::string(noun) + " name, got " + describeYaml(kv.first));
    }
    const std::string name = kv.first.Scalar();
    if (const YamlEntry* first = m.find(name); first != nullptr) {
      return m.fail(kv.first.Mark(), m.pathOf(name),
                    std::string(noun) + " '" + name + "' is given twice (first on line " +
                        std::to_string(first->key.Mark().line + 1) + ")");
    }
    m.entries_.emplace_back(name, YamlEntry{kv.first, kv.second});
  }
  if (schema != nullptr) {
    if (Status st = m.checkKeys(*schema, context); !st) return st.error();
  }
  return m;
}

Status YamlMap::checkKeys(const YamlSchema& schema, std::string_view context) {
  schema_ = &schema;
  for (const auto& [name, e] : entries_) {
    if (schema.find(name) != nullptr) continue;
    std::string msg = "unknown " + std::string(schema.noun) + " '" + name + "'";
    if (!context.empty()) msg += " " + std::string(context);
    if (schema.list_keys) {
      std::string keys;
      for (const YamlField& f : schema.fields)
        keys += (keys.empty() ? "" : ", ") + std::string(f.name);
      msg += " (expected one of: " + keys + ")";
    } else {
      const YamlField* best = nullptr;
      size_t best_d = 3;  // suggest only names within two edits
      for (const YamlField& f : schema.fields) {
        const size_t d = editDistance(name, f.name);
        if (d < best_d) {
          best_d = d;
          best = &f;
        }
      }
      if (best != nullptr) {
        msg += " (did you mean '" + std::string(best->name) + "'?)";
      } else {
        msg += " (expected " + std::string(schema.hint) + ")";
      }
    }
    return fail(e.key.Mark(), pathOf(name), msg);
  }
  return {};
}

const YamlEntry* YamlMap::find(std::string_view name) const {
  for (const auto& [k, e] : entries_) {
    if (k == name) return &e;
  }
  return nullptr;
}

std::string YamlMap::pathOf(std::string_view name) const {
  return path_.empty() ? std::string(name) : path_ + "." + std::string(name);
}

Error YamlMap::failAt(std::string_view name, std::string_view what) const {
  const YamlEntry* e = find(name);
  return fail(e != nullptr ? e->mark() : mark_, pathOf(name), what);
}

Error YamlMap::missing(std::string_view name, std::string_view expected) const {
  return fail(mark_, pathOf(name), "required key missing (expected " + std::string(expected) + ")");
}

Status YamlMap::require(std::string_view name) const {
  if (has(name)) return {};
  return missing(name, expectedText(field(name)));
}

const YamlField& YamlMap::field(std::string_view name) const {
  static const YamlField kUnknown{};
  const YamlField* f = schema_ != nullptr ? schema_->find(name) : nullptr;
  return f != nullptr ? *f : kUnknown;
}

Result<double> YamlMap::toNumber(const YAML::Node& v, const YAML::Mark& mark, std::string_view path,
                                 const YamlField& f) const {
  const auto d = v.IsScalar() ? parseNumber(v.Scalar()) : std::nullopt;
  const bool ok = d && std::isfinite(*d) && (f.sign != YamlSign::kPositive || *d > 0.0) &&
                  (f.sign != YamlSign::kNonNegative || *d >= 0.0);
  if (!ok)
    return fail(mark, path, "expected " + expectedNumber(f.sign) + ", got " + describeYaml(v));
  const YamlBound bound = f.bound ? *f.bound : (schema_ != nullptr ? schema_->bound : YamlBound{});
  if (std::abs(*d) > bound.max) {
    return fail(mark, path,
                describeYaml(v) + " is beyond " + (f.sign == YamlSign::kAny ? "+-" : "") +
                    num(bound.max) + ", " + std::string(bound.why));
  }
  return *d;
}

Status YamlMap::number(std::string_view name, double& out) const {
  const YamlEntry* e = find(name);
  if (e == nullptr) return field(name).required ? require(name) : Status{};
  Result<double> d = toNumber(e->value, e->mark(), pathOf(name), field(name));
  if (!d) return d.error();
  out = d.value();
  return {};
}

Status YamlMap::number(std::string_view name, std::optional<double>& out) const {
  if (!has(name) && !field(name).required) return {};
  double v = 0.0;
  if (Status st = number(name, v); !st) return st;
  out = v;
  return {};
}

Status YamlMap::wholeNumber(std::string_view name, std::uint64_t& out) const {
  const YamlField& f = field(name);
  const YamlEntry* e = find(name);
  if (e == nullptr) return f.required ? require(name) : Status{};
  std::uint64_t v = 0;
  bool ok = e->value.IsScalar();
  if (ok) {
    std::string_view text = e->value.Scalar();
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    ok = !text.empty() && ec == std::errc{} && ptr == text.data() + text.size() && v >= f.min_whole;
  }
  if (ok && v > f.max_whole) {
    std::string what = describeYaml(e->value) + " is more than the " + std::to_string(f.max_whole);
    if (f.bound && !f.bound->why.empty()) what += " " + std::string(f.bound->why);
    return fail(e->mark(), pathOf(name), what);
  }
  if (!ok) {
    return fail(e->mark(), pathOf(name),
                "expected " + expectedText(f) + ", got " + describeYaml(e->value));
  }
  out = v;
  return {};
}

Status YamlMap::text(std::string_view name, std::string& out) const {
  const YamlField& f = field(name);
  const YamlEntry* e = find(name);
  if (e == nullptr) return f.required ? require(name) : Status{};
  if (!e->value.IsScalar() || e->value.Scalar().empty()) {
    return fail(e->mark(), pathOf(name),
                "expected " + expectedText(f) + ", got " + describeYaml(e->value));
  }
  out = e->value.Scalar();
  return {};
}

Status YamlMap::choice(std::string_view name, int& out) const {
  const YamlField& f = field(name);
  const YamlEntry* e = find(name);
  if (e == nullptr) return f.required ? require(name) : Status{};
  if (e->value.IsScalar()) {
    for (size_t i = 0; i < f.choices.size(); ++i) {
      if (f.choices[i] == e->value.Scalar()) {
        out = static_cast<int>(i);
        return {};
      }
    }
  }
  return fail(e->mark(), pathOf(name),
              "expected " + alternatives(f.choices) + ", got " + describeYaml(e->value));
}

Status YamlMap::boolean(std::string_view name, bool& out) const {
  const YamlField& f = field(name);
  const YamlEntry* e = find(name);
  if (e == nullptr) return f.required ? require(name) : Status{};
  static constexpr std::array<std::string_view, 3> kTrue{"true", "True", "TRUE"};
  static constexpr std::array<std::string_view, 3> kFalse{"false", "False", "FALSE"};
  if (e->value.IsScalar()) {
    const std::string& s = e->value.Scalar();
    if (std::find(kTrue.begin(), kTrue.end(), s) != kTrue.end()) {
      out = true;
      return {};
    }
    if (std::find(kFalse.begin(), kFalse.end(), s) != kFalse.end()) {
      out = false;
      return {};
    }
  }
  return fail(e->mark(), pathOf(name), "expected true or false, got " + describeYaml(e->value));
}

}  // namespace colav::io
