#include "colav/io/carmen_log.hpp"

#include <zlib.h>

#include "colav/io/read_file.hpp"

#include <charconv>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace colav::io {
namespace {


struct GzCloser {
  void operator()(gzFile_s* f) const { gzclose(f); }
};
using GzFile = std::unique_ptr<gzFile_s, GzCloser>;

/// Reads whole lines of at most kMaxCarmenLineBytes from a gzip or plain file, and at most
/// kMaxCarmenBytes in all.
class LineReader {
 public:
  explicit LineReader(gzFile file) : file_(file) {}

  /// The next line without its end-of-line characters, or nullopt at the end of the file or on
  /// a read error or a limit (see error()).
  std::optional<std::string_view> next() {
    line_.clear();
    while (true) {
      if (pos_ == len_) {
        if (end_) break;
        const int n = gzread(file_, buf_, sizeof buf_);
        int err = Z_OK;
        const char* msg = gzerror(file_, &err);
        if (n < 0 || (err != Z_OK && err != Z_STREAM_END)) {  // Z_BUF_ERROR: cut short
          error_ = std::string("corrupt or truncated gzip data? ") +
                   (msg != nullptr ? msg : "read error");
          return std::nullopt;
        }
        pos_ = 0;
        len_ = static_cast<size_t>(n);
        end_ = n == 0;
        total_ += len_;
        if (total_ > kMaxCarmenBytes) {
          error_ = "the log is longer than " + bytesText(kMaxCarmenBytes) +
                   " (decompressed), the limit of a CARMEN log";
          return std::nullopt;
        }
        continue;
      }
      const char* start = buf_ + pos_;
      const auto* newline = static_cast<const char*>(std::memchr(start, '\n', len_ - pos_));
      const size_t take =
          newline != nullptr ? static_cast<size_t>(newline - start) + 1 : len_ - pos_;
      if (std::memchr(start, '\0', take) != nullptr) {
        error_ = "a NUL byte (binary data, not a text log)";
        return std::nullopt;
      }
      line_.append(start, take);
      pos_ += take;
      if (line_.size() > kMaxCarmenLineBytes) {
        error_ = "the line is longer than " + bytesText(kMaxCarmenLineBytes) +
                 ", the limit of a CARMEN log's lines";
        return std::nullopt;
      }
      if (newline != nullptr) break;
    }
    if (line_.empty()) return std::nullopt;  // the end (a blank line still holds its '\n')
    std::string_view view(line_);
    while (!view.empty() && (view.back() == '\n' || view.back() == '\r')) view.remove_suffix(1);
    return view;
  }

  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  gzFile file_;
  char buf_[1 << 16];
  size_t pos_ = 0, len_ = 0;
  bool end_ = false;
  std::string line_;
  std::string error_;
  std::uintmax_t total_ = 0;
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
    if (!n || *n < 0 || *n > kMaxCarmenBeams) {
      return error("the beam count is '" + std::string(tokens_[1]) +
                   "', expected a whole number in [0, " + std::to_string(kMaxCarmenBeams) + "]");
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

Result<CarmenLog> readLog(const std::filesystem::path& path);

}  // namespace

Result<CarmenLog> readCarmenLog(const std::filesystem::path& path) {
  try {
    return readLog(path);
  } catch (const std::exception& e) {  // bad_alloc and the like: an error, never an abort
    return Error{path.string() + ": cannot read the CARMEN log: " + e.what()};
  }
}

namespace {

Result<CarmenLog> readLog(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (Status st = checkRegularFile(path, "CARMEN log"); !st) return st.error();
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxCarmenBytes) {
    return Error{name + ": is larger than " + bytesText(kMaxCarmenBytes) +
                 ", the limit of a CARMEN log"};
  }
  GzFile file(gzopen(name.c_str(), "rb"));
  if (!file) return Error{name + ": cannot open the CARMEN log"};
  // Large buffers speed up a large log; for a small one their 384 KB cost more than the
  // reading (the fuzzer ran 4 times faster without them).
  if (!ec && size > (std::uintmax_t{1} << 20)) gzbuffer(file.get(), 1 << 17);

  CarmenLog log;
  LineReader reader(file.get());
  std::vector<std::string_view> tokens;
  long long line_no = 0;
  std::size_t ranges = 0;
  while (const auto line = reader.next()) {
    if (++line_no > kMaxCarmenLines) {
      return Error{name + ":" + std::to_string(line_no) + ": more than " +
                   std::to_string(kMaxCarmenLines) + " lines, the limit of a CARMEN log"};
    }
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
    const LineParser parser(name, static_cast<int>(line_no), tokens);
    if (tokens[0] == "FLASER") {
      auto laser = parser.laser();
      if (!laser) return laser.error();
      ranges += laser->ranges.size();
      if (ranges > kMaxCarmenRanges) {
        return parser.error("the log's scans hold more than " + std::to_string(kMaxCarmenRanges) +
                            " beams, the limit of a CARMEN log");
      }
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
    return Error{name + ":" + std::to_string(line_no + 1) + ": cannot read the log: " +
                 reader.error()};
  }
  if (log.lasers.empty()) {
    return Error{name + ": no FLASER line in " + std::to_string(line_no) +
                 " lines: not a CARMEN log of laser scans"};
  }
  return log;
}

}  // namespace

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
