#include "colav/io/carmen_log.hpp"

#include <zlib.h>

#include <charconv>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace colav::io {
namespace {

constexpr int kMaxBeams = 100000;  // a sanity bound on FLASER's n

struct GzCloser {
  void operator()(gzFile_s* f) const { gzclose(f); }
};
using GzFile = std::unique_ptr<gzFile_s, GzCloser>;

/// Reads whole lines of any length from a gzip or plain file.
class LineReader {
 public:
  explicit LineReader(gzFile file) : file_(file) {}

  /// The next line without its end-of-line characters, or nullopt at the end of the file or on
  /// a read error (see error()).
  std::optional<std::string_view> next() {
    line_.clear();
    bool any = false;
    while (gzgets(file_, buf_, sizeof buf_) != nullptr) {
      any = true;
      line_ += buf_;
      if (!line_.empty() && line_.back() == '\n') break;
    }
    int err = Z_OK;
    const char* msg = gzerror(file_, &err);
    if (err != Z_OK && err != Z_STREAM_END) {
      error_ = msg != nullptr ? msg : "read error";
      return std::nullopt;
    }
    if (!any) return std::nullopt;
    std::string_view view(line_);
    while (!view.empty() && (view.back() == '\n' || view.back() == '\r')) view.remove_suffix(1);
    return view;
  }

  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  gzFile file_;
  char buf_[16384];
  std::string line_;
  std::string error_;
};

/// Splits on blanks (spaces, tabs) into `out`.
void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

bool isMessageName(std::string_view token) {
  if (token.empty() || token[0] < 'A' || token[0] > 'Z') return false;
  for (const char c : token) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::optional<double> toDouble(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<int> toInt(std::string_view t) {
  int v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

class LineParser {
 public:
  LineParser(std::string file, int line, const std::vector<std::string_view>& tokens)
      : file_(std::move(file)), line_(line), tokens_(tokens) {}

  [[nodiscard]] Error error(const std::string& what) const {
    return Error{file_ + ":" + std::to_string(line_) + ": " + std::string(tokens_[0]) + ": " +
                 what};
  }

  /// Field `i` (0 is the message name) as a number; `finite` rejects nan and inf.
  Status number(size_t i, std::string_view name, bool finite, double& out) const {
    const auto v = toDouble(tokens_[i]);
    if (!v || (finite && !std::isfinite(*v))) {
      return error("field " + std::to_string(i + 1) + " (" + std::string(name) + ") is '" +
                   std::string(tokens_[i]) + "', expected " +
                   (finite ? "a finite number" : "a number"));
    }
    out = *v;
    return {};
  }

  Status fieldCount(size_t expected, const std::string& layout) const {
    if (tokens_.size() == expected) return {};
    return error("expected " + std::to_string(expected) + " fields (" + layout + "), found " +
                 std::to_string(tokens_.size()));
  }

  Result<CarmenLaser> laser() const {
    const std::string layout =
        "FLASER n r_1 ... r_n x y theta odom_x odom_y odom_theta ipc_timestamp host "
        "logger_timestamp";
    if (tokens_.size() < 2) return error("expected " + layout + ", found no beam count");
    const auto n = toInt(tokens_[1]);
    if (!n || *n < 0 || *n > kMaxBeams) {
      return error("the beam count is '" + std::string(tokens_[1]) +
                   "', expected a whole number in [0, " + std::to_string(kMaxBeams) + "]");
    }
    const size_t beams = static_cast<size_t>(*n);
    if (Status st = fieldCount(beams + 11, layout); !st) return st.error();
    CarmenLaser out;
    out.line = line_;
    out.ranges.resize(beams);
    for (size_t i = 0; i < beams; ++i) {
      if (Status st = number(2 + i, "range " + std::to_string(i + 1), false, out.ranges[i]); !st) {
        return st.error();
      }
    }
    const size_t p = 2 + beams;
    double* const fields[] = {&out.pose.x, &out.pose.y,     &out.pose.theta,   &out.odom.x,
                              &out.odom.y, &out.odom.theta, &out.ipc_timestamp};
    const std::string_view names[] = {"x",      "y",          "theta",        "odom_x",
                                      "odom_y", "odom_theta", "ipc_timestamp"};
    for (size_t k = 0; k < 7; ++k) {
      if (Status st = number(p + k, names[k], true, *fields[k]); !st) return st.error();
    }
    if (Status st = number(p + 8, "logger_timestamp", true, out.logger_timestamp); !st) {
      return st.error();
    }
    return out;
  }

  Result<CarmenOdom> odom() const {
    if (Status st = fieldCount(10, "ODOM x y theta tv rv accel timestamp host logger_timestamp");
        !st) {
      return st.error();
    }
    CarmenOdom out;
    out.line = line_;
    double logger = 0.0;
    double* const fields[] = {&out.pose.x, &out.pose.y, &out.pose.theta, &out.tv,
                              &out.rv,     &out.accel,  &out.timestamp};
    const std::string_view names[] = {"x", "y", "theta", "tv", "rv", "accel", "timestamp"};
    for (size_t k = 0; k < 7; ++k) {
      if (Status st = number(1 + k, names[k], true, *fields[k]); !st) return st.error();
    }
    if (Status st = number(9, "logger_timestamp", true, logger); !st) return st.error();
    return out;
  }

 private:
  std::string file_;
  int line_;
  const std::vector<std::string_view>& tokens_;
};

}  // namespace

Result<CarmenLog> readCarmenLog(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return Error{name + ": is a directory, expected a CARMEN log file"};
  }
  GzFile file(gzopen(name.c_str(), "rb"));
  if (!file) return Error{name + ": cannot open the CARMEN log"};
  gzbuffer(file.get(), 1 << 17);

  CarmenLog log;
  LineReader reader(file.get());
  std::vector<std::string_view> tokens;
  int line_no = 0;
  while (const auto line = reader.next()) {
    ++line_no;
    tokenize(*line, tokens);
    if (tokens.empty() || tokens[0].front() == '#') {
      ++log.skipped_lines;
      continue;
    }
    if (!isMessageName(tokens[0])) {
      return Error{name + ":" + std::to_string(line_no) + ": expected a message name (FLASER, " +
                   "ODOM, PARAM, NEFF, ...) or a '#' comment, found '" + std::string(tokens[0]) +
                   "'"};
    }
    const LineParser parser(name, line_no, tokens);
    if (tokens[0] == "FLASER") {
      auto laser = parser.laser();
      if (!laser) return laser.error();
      log.lasers.push_back(std::move(laser).value());
    } else if (tokens[0] == "ODOM") {
      auto odom = parser.odom();
      if (!odom) return odom.error();
      log.odometry.push_back(std::move(odom).value());
    } else {
      ++log.skipped_lines;  // PARAM, NEFF, SYNC, RLASER, TRUEPOS, ROBOTLASER1, ...
    }
  }
  if (!reader.error().empty()) {
    return Error{name + ":" + std::to_string(line_no + 1) +
                 ": cannot read the log (corrupt or truncated gzip data?): " + reader.error()};
  }
  return log;
}

core::LaserScan toScan(const CarmenLaser& laser, double fov_rad, double max_range) {
  core::LaserScan scan;
  scan.ranges = laser.ranges;
  scan.max_range_m = max_range;
  const size_t n = laser.ranges.size();
  scan.angles.resize(n);
  const double step = n > 0 ? fov_rad / static_cast<double>(n) : 0.0;
  for (size_t i = 0; i < n; ++i) {
    scan.angles[i] = -0.5 * fov_rad + (static_cast<double>(i) + 0.5) * step;
  }
  return scan;
}

}  // namespace colav::io
