#pragma once

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <vector>

#include "colav/core/result.hpp"
#include "colav/core/types.hpp"

namespace colav::io {

/// One FLASER message: a front laser scan with the robot's pose when it was taken.
struct CarmenLaser {
  std::vector<double> ranges;     ///< metres, beam 0 on the right (as logged)
  core::Pose2 pose;               ///< x y theta: the (corrected) pose of the robot
  core::Pose2 odom;               ///< odom_x odom_y odom_theta: raw odometry
  double ipc_timestamp = 0.0;     ///< s
  double logger_timestamp = 0.0;  ///< s
  int line = 0;                   ///< 1-based line in the log file
};

/// One ODOM message.
struct CarmenOdom {
  core::Pose2 pose;
  double tv = 0.0;         ///< m/s, translational velocity as logged
  double rv = 0.0;         ///< rad/s, rotational velocity as logged
  double accel = 0.0;      ///< m/s^2
  double timestamp = 0.0;  ///< s, the IPC time stamp (the 7th field)
  int line = 0;            ///< 1-based line in the log file
};

/// The FLASER and ODOM messages of a log, each in file order (time stamps are not sorted).
struct CarmenLog {
  std::vector<CarmenLaser> lasers;
  std::vector<CarmenOdom> odometry;
  int skipped_lines = 0;  ///< blank, comment, PARAM, NEFF and other messages not read
};

/// Readings at or above this are a SICK laser's "no return" codes (81.83 m in the Intel log).
inline constexpr double kCarmenMaxRange = 80.0;

/// The limits of a CARMEN log (resources/guide/formats.md): beyond them the log is refused with
/// the limit, the file and the line named, before the rest is read.
inline constexpr std::size_t kMaxCarmenLineBytes = std::size_t{1} << 20;  ///< one line, 1 MiB
inline constexpr long long kMaxCarmenLines = 20'000'000;
inline constexpr std::size_t kMaxCarmenRanges = 50'000'000;  ///< beams of all FLASER lines
inline constexpr int kMaxCarmenBeams = 100000;               ///< beams of one FLASER line

/// Reads a CARMEN log, plain or gzip-compressed (at most io::kMaxCarmenBytes, compressed and
/// decompressed), a regular file only. A log without a single FLASER line is an error. FLASER and
/// ODOM lines are parsed; blank lines, `#` comments and lines of any other message (PARAM, NEFF,
/// SYNC, RLASER, ...) are skipped.
/// A malformed FLASER or ODOM line, or a line that does not start with a message name, is an
/// error naming the file and the line.
[[nodiscard]] Result<CarmenLog> readCarmenLog(const std::filesystem::path& path);

/// The scan of a FLASER message in the robot frame: n beams `fov_rad / n` apart, centred on the
/// heading, beam i at `-fov/2 + (i + 0.5) * fov/n` (180 beams over pi: -89.5 deg to +89.5 deg,
/// 1 deg apart). CARMEN itself puts beam i at -90 + i deg; the two differ by half a beam. The
/// mount is at the robot's origin; readings above `max_range` (no-return codes) are invalid.
[[nodiscard]] core::LaserScan toScan(const CarmenLaser& laser, double fov_rad = M_PI,
                                     double max_range = kCarmenMaxRange);

}  // namespace colav::io
