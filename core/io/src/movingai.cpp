#include "colav/io/movingai.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <system_error>

#include "colav/io/read_file.hpp"

namespace colav::io {
namespace {

constexpr int kMaxSide = 100000;  // a sanity bound on a map's width and height

std::string_view trimEnd(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return s;
}

std::string_view trim(std::string_view s) {
  s = trimEnd(s);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

std::optional<int> toInt(std::string_view t) {
  t = trim(t);
  int v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<double> toDouble(std::string_view t) {
  t = trim(t);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

/// Half a unit in the last digit `t` (a number as written) prints: "988.535" 0.0005, "8" 0.5,
/// "1.5e+03" 50. What a length printed that way may be off by.
double halfLastDigit(std::string_view t) {
  t = trim(t);
  int exponent = 0;
  if (const size_t e = t.find_first_of("eE"); e != std::string_view::npos) {
    std::string_view ex = t.substr(e + 1);
    if (!ex.empty() && ex.front() == '+') ex.remove_prefix(1);
    std::from_chars(ex.data(), ex.data() + ex.size(), exponent);
    t = t.substr(0, e);
  }
  const size_t dot = t.find('.');
  const int decimals = dot == std::string_view::npos ? 0 : static_cast<int>(t.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t at = s.find(sep, start);
    out.push_back(
        s.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return out;
}

std::vector<std::string_view> splitBlanks(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

/// The lines of a file read whole (at most kMaxMovingAiBytes, a regular file).
class Source {
 public:
  Source(const std::filesystem::path& path, std::string_view what) : name_(path.string()) {
    Result<std::string> text = readRegularFile(path, what, kMaxMovingAiBytes);
    if (text) {
      text_ = std::move(text).value();
    } else {
      error_ = text.error();
    }
  }

  /// Why the file cannot be read, if it cannot.
  [[nodiscard]] const std::optional<Error>& openError() const { return error_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] int line() const { return line_; }
  /// The bytes after the current line.
  [[nodiscard]] size_t left() const { return text_.size() - pos_; }

  /// The next line without its end-of-line characters, or nullopt at the end.
  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string_view v(text_.data() + pos_, end - pos_);
    pos_ = end + 1 > text_.size() ? text_.size() : end + 1;
    ++line_;
    while (!v.empty() && v.back() == '\r') v.remove_suffix(1);
    return v;
  }

  [[nodiscard]] Error error(const std::string& what) const {
    return Error{name_ + ":" + std::to_string(line_) + ": " + what};
  }

 private:
  std::string name_;
  std::string text_;
  std::optional<Error> error_;
  size_t pos_ = 0;
  int line_ = 0;
};

Result<MovingAiMap> readMap(const std::filesystem::path& path);
Result<std::vector<MovingAiProblem>> readScen(const std::filesystem::path& path);

}  // namespace

Result<MovingAiMap> readMovingAiMap(const std::filesystem::path& path) {
  try {
    return readMap(path);
  } catch (const std::exception& e) {  // bad_alloc and the like: an error, never an abort
    return Error{path.string() + ": cannot read the map: " + e.what()};
  }
}

Result<std::vector<MovingAiProblem>> readMovingAiScen(const std::filesystem::path& path) {
  try {
    return readScen(path);
  } catch (const std::exception& e) {
    return Error{path.string() + ": cannot read the scenario: " + e.what()};
  }
}

namespace {

Result<MovingAiMap> readMap(const std::filesystem::path& path) {
  Source src(path, "MovingAI map (.map)");
  if (src.openError()) return *src.openError();

  MovingAiMap map;
  bool have_type = false;
  std::optional<int> width, height;
  bool in_map = false;
  while (!in_map) {
    const auto line = src.next();
    if (!line) {
      return src.error(
          "the file ends in its header: expected 'type octile', 'height H', "
          "'width W', then 'map'");
    }
    const auto words = splitBlanks(*line);
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "map" && words.size() == 1) {
      if (!have_type || !width || !height) {
        return src.error(std::string("'map' before the header's ") +
                         (!have_type ? "'type octile'"
                          : !height  ? "'height H'"
                                     : "'width W'") +
                         " line");
      }
      in_map = true;
    } else if (key == "type") {
      if (words.size() != 2 || words[1] != "octile") {
        return src.error("expected 'type octile', found '" + std::string(trim(*line)) + "'");
      }
      have_type = true;
    } else if (key == "height" || key == "width") {
      const auto v = words.size() == 2 ? toInt(words[1]) : std::nullopt;
      if (!v || *v < 1 || *v > kMaxSide) {
        return src.error("expected '" + std::string(key) + " N' with N a whole number in [1, " +
                         std::to_string(kMaxSide) + "], found '" + std::string(trim(*line)) + "'");
      }
      (key == "height" ? height : width) = *v;
    } else {
      return src.error(
          "expected a header line ('type octile', 'height H', 'width W' or 'map'), "
          "found '" +
          std::string(trim(*line)) + "'");
    }
  }

  map.width = *width;
  map.height = *height;
  // Rows are stored as they are read, so a header larger than its file allocates no more than
  // the file holds.
  const auto cells = static_cast<std::uint64_t>(map.width) * static_cast<std::uint64_t>(map.height);
  map.blocked.reserve(static_cast<size_t>(std::min<std::uint64_t>(cells, src.left())));
  for (int r = 0; r < map.height; ++r) {
    const auto line = src.next();
    if (!line) {
      return src.error("the file ends after " + std::to_string(r) + " of the " +
                       std::to_string(map.height) + " map rows");
    }
    if (static_cast<int>(line->size()) != map.width) {
      return src.error("map row " + std::to_string(r) + " has " + std::to_string(line->size()) +
                       " characters, expected " + std::to_string(map.width));
    }
    map.blocked.resize(map.blocked.size() + static_cast<size_t>(map.width));
    std::uint8_t* row = &map.blocked[static_cast<size_t>(r) * static_cast<size_t>(map.width)];
    for (int x = 0; x < map.width; ++x) {
      switch ((*line)[static_cast<size_t>(x)]) {
        case '.':
        case 'G':
          row[x] = 0;
          break;
        case '@':
        case 'O':
        case 'T':
        case 'W':
          row[x] = 1;
          break;
        default: {
          const char c = (*line)[static_cast<size_t>(x)];
          return src.error("column " + std::to_string(x + 1) + ": unsupported map character '" +
                           std::string(1, c) + "', expected one of . G (free) @ O T W (blocked)");
        }
      }
    }
  }
  while (const auto line = src.next()) {
    if (!trim(*line).empty()) {
      return src.error("unexpected text after the " + std::to_string(map.height) + " map rows");
    }
  }
  return map;
}

Result<std::vector<MovingAiProblem>> readScen(const std::filesystem::path& path) {
  Source src(path, "MovingAI scenario (.scen)");
  if (src.openError()) return *src.openError();

  std::vector<MovingAiProblem> problems;
  bool have_version = false;
  while (const auto line = src.next()) {
    if (trim(*line).empty()) continue;
    if (!have_version) {
      const auto words = splitBlanks(*line);
      if (words.size() != 2 || words[0] != "version" || !toDouble(words[1])) {
        return src.error("expected 'version 1' on the first line, found '" +
                         std::string(trim(*line)) + "'");
      }
      have_version = true;
      continue;
    }
    auto fields = split(trimEnd(*line), '\t');
    if (fields.size() == 1) fields = splitBlanks(*line);  // tolerate space-separated files
    if (fields.size() != 9) {
      return src.error(
          "expected 9 tab-separated fields (bucket map width height start_x "
          "start_y goal_x goal_y optimal_length), found " +
          std::to_string(fields.size()));
    }
    static constexpr const char* kNames[] = {"bucket",  "map",     "width",  "height",
                                             "start_x", "start_y", "goal_x", "goal_y"};
    int ints[8] = {};
    for (size_t i = 0; i < 8; ++i) {
      if (i == 1) continue;
      const auto v = toInt(fields[i]);
      if (!v) {
        return src.error("field " + std::to_string(i + 1) + " (" + kNames[i] + ") is '" +
                         std::string(fields[i]) + "', expected a whole number");
      }
      ints[i] = *v;
    }
    const auto length = toDouble(fields[8]);
    if (!length || !std::isfinite(*length) || *length < 0.0) {
      return src.error("field 9 (optimal_length) is '" + std::string(fields[8]) +
                       "', expected a number >= 0");
    }
    MovingAiProblem p;
    p.bucket = ints[0];
    p.map_name = std::string(trim(fields[1]));
    p.map_width = ints[2];
    p.map_height = ints[3];
    p.start_x = ints[4];
    p.start_y = ints[5];
    p.goal_x = ints[6];
    p.goal_y = ints[7];
    p.optimal_length = *length;
    p.length_precision = halfLastDigit(fields[8]);
    // GPPC's files write 0 for a problem with no path between different cells.
    p.no_path = *length == 0.0 && (p.start_x != p.goal_x || p.start_y != p.goal_y);
    p.line = src.line();
    if (p.map_width < 1 || p.map_height < 1) {
      return src.error("the map size " + std::to_string(p.map_width) + "x" +
                       std::to_string(p.map_height) + " is not positive");
    }
    const auto inside = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < p.map_width && y < p.map_height;
    };
    if (!inside(p.start_x, p.start_y) || !inside(p.goal_x, p.goal_y)) {
      return src.error("start (" + std::to_string(p.start_x) + ", " + std::to_string(p.start_y) +
                       ") or goal (" + std::to_string(p.goal_x) + ", " + std::to_string(p.goal_y) +
                       ") lies outside the stated " + std::to_string(p.map_width) + "x" +
                       std::to_string(p.map_height) + " map");
    }
    problems.push_back(std::move(p));
  }
  if (!have_version) return Error{src.name() + ": empty scenario file, expected 'version 1'"};
  return problems;
}

}  // namespace

core::OccupancyGrid toGrid(const MovingAiMap& map) {
  core::OccupancyGrid grid(map.width, map.height, 1.0);
  for (int r = 0; r < map.height; ++r) {
    const int y = map.height - 1 - r;
    for (int x = 0; x < map.width; ++x) {
      grid.set(x, y, map.isBlocked(x, r) ? core::kOccupied : core::kFree);
    }
  }
  return grid;
}

core::Cell toCell(const MovingAiMap& map, int x, int y) {
  return {x, map.height - 1 - y};
}

}  // namespace colav::io
