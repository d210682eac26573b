#pragma once

// The one reader of colav's YAML maps (a scenario file, its `params:`, a parameter file): a map's
// keys are checked against a small schema (each field's name, type, range or choices, whether it
// is required, and a description of what its value must be), and every error has one format:
//
//   FILE:LINE:COL: field.path: what is wrong
//
// (LINE and COL count from 1; the path is left out for a problem of the file as a whole.)

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "colav/core/result.hpp"

namespace colav::io {

/// "FILE:LINE:COL: path: what", the one error format of colav's YAML files. A null `mark`
/// (yaml-cpp's for "nowhere") is the file's first line and column; an empty `path` is left out.
[[nodiscard]] Error yamlError(std::string_view source, const YAML::Mark& mark,
                              std::string_view path, std::string_view what);

/// What a node is, for "got ...": a number as written, other text quoted, else its kind ("a map",
/// "a list of 3 items", "an empty list", "nothing").
[[nodiscard]] std::string describeYaml(const YAML::Node& node);

/// The sign a number must have.
enum class YamlSign { kAny, kPositive, kNonNegative };

/// The largest magnitude a number may have, and why (for the message).
struct YamlBound {
  double max = std::numeric_limits<double>::infinity();
  std::string_view why;
};

enum class YamlType {
  kAny,          ///< read by the caller (a list, a map of its own, an [x, y] pair)
  kNumber,       ///< a finite number of `sign`, |value| <= bound.max
  kWholeNumber,  ///< digits only, in [min_whole, max_whole]
  kText,         ///< a non-empty text
  kBool,         ///< true or false
  kChoice,       ///< one of `choices`
};

/// One field of a schema.
struct YamlField {
  std::string_view name;
  YamlType type = YamlType::kAny;
  bool required = false;
  /// What the value must be, as messages say it after "expected" ("a whole number of beams >=
  /// 1"); empty: said from the type and sign ("a positive number").
  std::string_view description;
  YamlSign sign = YamlSign::kAny;             ///< kNumber
  std::optional<YamlBound> bound;             ///< kNumber: the schema's own when unset
  std::uint64_t min_whole = 0;                ///< kWholeNumber
  std::uint64_t max_whole = UINT64_MAX;       ///< kWholeNumber
  std::span<const std::string_view> choices;  ///< kChoice, in the order of their indices
};

/// The fields a map may have, and how its messages name a key.
struct YamlSchema {
  std::span<const YamlField> fields;
  std::string_view noun = "key";  ///< "parameter" in a parameter file
  /// An unknown key's message lists the keys; else it says `hint` (a long table).
  bool list_keys = true;
  std::string_view hint;
  YamlBound bound;  ///< the bound of a number field that names none

  [[nodiscard]] const YamlField* find(std::string_view name) const;
};

/// `what` for "expected ...": the field's description, else one said from its type and sign.
[[nodiscard]] std::string expectedText(const YamlField& field);

/// One `key: value` of a map.
struct YamlEntry {
  YAML::Node key;
  YAML::Node value;
  /// Where the value is, or the key when the value is empty.
  [[nodiscard]] YAML::Mark mark() const { return value.IsNull() ? key.Mark() : value.Mark(); }
};

/// A YAML map read against its schema: each key a name, given once, known to the schema. An absent
/// map (no node, or null) has no entries and stands at the mark it is given (its key's, or its
/// parent's), where a missing required key is reported. Values are read by name, each checked as
/// its field says; the first problem is the error.
class YamlMap {
 public:
  /// `path` names the map in messages ("robot", "world.obstacles[3]"; empty at the top level);
  /// `context` says where it is in an unknown key's message ("in robot", "at the top level").
  /// Without a schema, keys are not checked (the caller does: checkKeys).
  [[nodiscard]] static Result<YamlMap> read(std::string_view source, const YAML::Node& node,
                                            const YAML::Mark& mark, std::string path,
                                            const YamlSchema* schema = nullptr,
                                            std::string_view context = {});

  /// Every key must be a field of `schema` (which the map then reads with).
  Status checkKeys(const YamlSchema& schema, std::string_view context);
  /// Reads values with `schema` without checking the keys (yet): a map whose schema depends on
  /// one of its values (an obstacle's `type`).
  void readWith(const YamlSchema& schema) { schema_ = &schema; }

  [[nodiscard]] const YamlEntry* find(std::string_view name) const;
  [[nodiscard]] bool has(std::string_view name) const { return find(name) != nullptr; }
  [[nodiscard]] const std::vector<std::pair<std::string, YamlEntry>>& entries() const {
    return entries_;
  }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const YAML::Mark& mark() const { return mark_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] std::string pathOf(std::string_view name) const;

  /// An error at `mark`, about `path` (the one format).
  [[nodiscard]] Error fail(const YAML::Mark& mark, std::string_view path,
                           std::string_view what) const {
    return yamlError(source_, mark, path, what);
  }
  /// An error about the value of `name` (at its value, or its key when empty).
  [[nodiscard]] Error failAt(std::string_view name, std::string_view what) const;
  /// "required key missing (expected ...)", at the map.
  [[nodiscard]] Error missing(std::string_view name, std::string_view expected) const;
  /// The required key missing, as its field describes it.
  [[nodiscard]] Status require(std::string_view name) const;

  /// Values by their fields. Absent, each leaves `out` as it was (an error when required).
  Status number(std::string_view name, double& out) const;
  Status number(std::string_view name, std::optional<double>& out) const;
  Status wholeNumber(std::string_view name, std::uint64_t& out) const;
  Status text(std::string_view name, std::string& out) const;
  Status boolean(std::string_view name, bool& out) const;
  /// The index of the value among the field's choices.
  Status choice(std::string_view name, int& out) const;

  /// A number as `field` says, from any node (a list's item): `mark` and `path` place it.
  [[nodiscard]] Result<double> toNumber(const YAML::Node& node, const YAML::Mark& mark,
                                        std::string_view path, const YamlField& field) const;

 private:
  [[nodiscard]] const YamlField& field(std::string_view name) const;

  std::string source_;
  std::string path_;
  YAML::Mark mark_;
  const YamlSchema* schema_ = nullptr;
  std::vector<std::pair<std::string, YamlEntry>> entries_;
};

/// The edit distance (Levenshtein) of two names, for "did you mean".
[[nodiscard]] std::size_t editDistance(std::string_view a, std::string_view b);

}  // namespace colav::io
