#include "colav/io/carmen_log.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "fixtures/shared_data.hpp"

namespace colav::io {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

fs::path tempFile(const std::string& name) {
  return fs::path(testing::TempDir()) / name;
}

fs::path writePlain(const std::string& name, const std::string& text) {
  const fs::path path = tempFile(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

fs::path writeGzip(const std::string& name, const std::string& text) {
  const fs::path path = tempFile(name);
  gzFile f = gzopen(path.string().c_str(), "wb");
  EXPECT_NE(f, nullptr);
  EXPECT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())),
            static_cast<int>(text.size()));
  gzclose(f);
  return path;
}

const std::string kSmallLog =
    "# message formats defined: PARAM SYNC ODOM FLASER\n"              // 1
    "PARAM robot_frontlaser_offset 0.0 nohost 0\n"                     // 2
    "\n"                                                               // 3
    "ODOM 1 2 0.5 0.1 0.2 0.3 10.5 pippo 10.6\n"                       // 4
    "FLASER 3 1.5 2.25 81.83 1 2 0.5 1.1 2.1 0.6 10.7 pippo 10.8\r\n"  // 5
    "NEFF 15\n"                                                        // 6
    "SYNC something 12\n"                                              // 7
    "ODOM -1.5e-3 2 -3.1 0 0 0 10.4 pippo 10.9\n"                      // 8: time goes back
    "\tFLASER 0 0 0 0 0 0 0 9.5 pippo 11.1";                           // 9: no final newline

void expectSmallLog(const Result<CarmenLog>& log) {
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->skipped_lines, 5);
  ASSERT_EQ(log->odometry.size(), 2u);
  ASSERT_EQ(log->lasers.size(), 2u);

  const CarmenOdom& o = log->odometry[0];
  EXPECT_EQ(o.pose.x, 1.0);
  EXPECT_EQ(o.pose.y, 2.0);
  EXPECT_EQ(o.pose.theta, 0.5);
  EXPECT_EQ(o.tv, 0.1);
  EXPECT_EQ(o.rv, 0.2);
  EXPECT_EQ(o.accel, 0.3);
  EXPECT_EQ(o.timestamp, 10.5);
  EXPECT_EQ(o.line, 4);
  EXPECT_EQ(log->odometry[1].pose.x, -1.5e-3);
  EXPECT_EQ(log->odometry[1].pose.theta, -3.1);
  EXPECT_EQ(log->odometry[1].timestamp, 10.4);  // kept in file order, not sorted
  EXPECT_EQ(log->odometry[1].line, 8);

  const CarmenLaser& l = log->lasers[0];
  EXPECT_EQ(l.ranges, (std::vector<double>{1.5, 2.25, 81.83}));
  EXPECT_EQ(l.pose.x, 1.0);
  EXPECT_EQ(l.pose.y, 2.0);
  EXPECT_EQ(l.pose.theta, 0.5);
  EXPECT_EQ(l.odom.x, 1.1);
  EXPECT_EQ(l.odom.y, 2.1);
  EXPECT_EQ(l.odom.theta, 0.6);
  EXPECT_EQ(l.ipc_timestamp, 10.7);
  EXPECT_EQ(l.logger_timestamp, 10.8);
  EXPECT_EQ(l.line, 5);
  EXPECT_TRUE(log->lasers[1].ranges.empty());
  EXPECT_EQ(log->lasers[1].ipc_timestamp, 9.5);
  EXPECT_EQ(log->lasers[1].logger_timestamp, 11.1);
  EXPECT_EQ(log->lasers[1].line, 9);
}

TEST(CarmenLog, ParsesAHandWrittenLog) {
  const fs::path path = writePlain("colav_small.log", kSmallLog);
  expectSmallLog(readCarmenLog(path));
  fs::remove(path);
}

TEST(CarmenLog, ParsesTheSameLogGzipped) {
  const fs::path path = writeGzip("colav_small.log.gz", kSmallLog);
  expectSmallLog(readCarmenLog(path));
  fs::remove(path);
}

TEST(CarmenLog, ReadsLinesLongerThanTheBuffer) {
  const int n = 5000;  // about 30 000 characters
  std::string line = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) {
    line += ' ';  // appended, not "" + s: GCC 12 warns wrongly (-Wrestrict) on that at -O2
    line += std::to_string(1.0 + i * 1e-3);
  }
  line += " 1 2 3 4 5 6 7.5 host 7.6\nODOM 0 0 0 0 0 0 8 host 8\n";
  const fs::path path = writeGzip("colav_long.log.gz", line);
  const auto log = readCarmenLog(path);
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->lasers.size(), 1u);
  ASSERT_EQ(log->lasers[0].ranges.size(), static_cast<size_t>(n));
  EXPECT_DOUBLE_EQ(log->lasers[0].ranges[n - 1], 1.0 + (n - 1) * 1e-3);
  EXPECT_EQ(log->lasers[0].ipc_timestamp, 7.5);
  ASSERT_EQ(log->odometry.size(), 1u);
  EXPECT_EQ(log->odometry[0].line, 2);
  fs::remove(path);
}

TEST(CarmenLog, MalformedLinesNameFileAndLine) {
  struct Case {
    const char* line;
    const char* expect;
  };
  const Case cases[] = {
      {"FLASER 3 1 2 3 0 0 0 0 0 0 1 host\n", "expected 14 fields"},
      {"FLASER 3 1 2 3 0 0 0 0 0 0 1 host 2 extra\n", "found 15"},
      {"FLASER three 1 2 3\n", "beam count is 'three'"},
      {"FLASER -1 0 0 0 0 0 0 1 host 1\n", "beam count is '-1'"},
      {"FLASER\n", "no beam count"},
      {"FLASER 2 1 x 0 0 0 0 0 0 1 host 2\n", "field 4 (range 2) is 'x'"},
      {"FLASER 1 1 0 nan 0 0 0 0 1 host 2\n", "(y) is 'nan', expected a finite number"},
      {"ODOM 1 2 3 0 0 0 5 host\n", "expected 10 fields"},
      {"ODOM 1 2 z 0 0 0 5 host 5\n", "field 4 (theta) is 'z'"},
      {"ODOM 1 2 3 0 0 0 5 host later\n", "logger_timestamp"},
      {"1.0 2.0 3.0\n", "expected a message name"},
  };
  for (const auto& c : cases) {
    const fs::path path =
        writePlain("colav_bad.log", std::string("# ok\nODOM 0 0 0 0 0 0 1 host 1\n") + c.line +
                                        "ODOM 0 0 0 0 0 0 2 host 2\n");
    const auto log = readCarmenLog(path);
    ASSERT_FALSE(log.ok()) << c.line;
    EXPECT_TRUE(has(log.error().message, path.string() + ":3:")) << log.error().message;
    EXPECT_TRUE(has(log.error().message, c.expect)) << log.error().message;
    fs::remove(path);
  }
}

TEST(CarmenLog, MissingAndCorruptFilesAreErrors) {
  const auto missing = readCarmenLog("/nonexistent/colav/intel.log");
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(has(missing.error().message, "/nonexistent/colav/intel.log"))
      << missing.error().message;

  // A gzip file cut in half.
  std::string text;
  for (int i = 0; i < 2000; ++i) {
    text += "ODOM " + std::to_string(i) + " 0 0 0 0 0 " + std::to_string(i) + " host 0\n";
  }
  const fs::path gz = writeGzip("colav_cut.log.gz", text);
  const auto size = fs::file_size(gz);
  fs::resize_file(gz, size / 2);
  const auto cut = readCarmenLog(gz);
  ASSERT_FALSE(cut.ok());
  EXPECT_TRUE(has(cut.error().message, gz.string() + ":")) << cut.error().message;
  EXPECT_TRUE(has(cut.error().message, "gzip")) << cut.error().message;
  fs::remove(gz);
}

TEST(CarmenLog, ToScanSpreadsBeamsOneDegreeApart) {
  CarmenLaser laser;
  laser.ranges.assign(180, 2.0);
  laser.ranges[7] = 81.83;
  const core::LaserScan scan = toScan(laser);
  ASSERT_EQ(scan.ranges.size(), 180u);
  ASSERT_EQ(scan.angles.size(), 180u);
  constexpr double kDeg = M_PI / 180.0;
  EXPECT_NEAR(scan.angles.front(), -89.5 * kDeg, 1e-12);
  EXPECT_NEAR(scan.angles.back(), 89.5 * kDeg, 1e-12);
  for (size_t i = 1; i < scan.angles.size(); ++i) {
    EXPECT_NEAR(scan.angles[i] - scan.angles[i - 1], kDeg, 1e-12);
  }
  EXPECT_EQ(scan.max_range_m, kCarmenMaxRange);
  EXPECT_GT(scan.ranges[7], scan.max_range_m);  // a no-return reading is an invalid beam
  EXPECT_EQ(scan.mount.x, 0.0);

  const core::LaserScan narrow = toScan(laser, M_PI / 2, 30.0);
  EXPECT_NEAR(narrow.angles.front(), -45 * kDeg + 0.25 * kDeg, 1e-12);
  EXPECT_EQ(narrow.max_range_m, 30.0);
  EXPECT_TRUE(toScan(CarmenLaser{}).angles.empty());
}

TEST(CarmenLog, ReadsTheIntelLog) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  const auto log = readCarmenLog(shared / "carmen" / "intel-corrected.log.gz");
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->lasers.size(), 910u);
  EXPECT_EQ(log->odometry.size(), 14541u);
  EXPECT_EQ(log->skipped_lines, 2 + 2 + 910);  // comments, PARAM, NEFF

  int backwards_ipc = 0;
  int backwards_logger = 0;
  int last_line = 0;
  double max_range = 0.0;
  for (size_t i = 0; i < log->lasers.size(); ++i) {
    const CarmenLaser& l = log->lasers[i];
    EXPECT_EQ(l.ranges.size(), 180u) << "line " << l.line;
    EXPECT_GT(l.line, last_line);  // file order
    last_line = l.line;
    for (const double r : l.ranges) max_range = std::max(max_range, r);
    if (i > 0 && l.ipc_timestamp < log->lasers[i - 1].ipc_timestamp) ++backwards_ipc;
    if (i > 0 && l.logger_timestamp < log->lasers[i - 1].logger_timestamp) ++backwards_logger;
  }
  EXPECT_EQ(backwards_ipc, 4);
  EXPECT_EQ(backwards_logger, 4);
  EXPECT_DOUBLE_EQ(max_range, 81.83);  // the no-return code, above kCarmenMaxRange

  const CarmenLaser& first = log->lasers.front();
  EXPECT_EQ(first.line, 175);
  EXPECT_EQ(first.ranges[0], 1.09);
  for (const auto& o : log->odometry) {
    EXPECT_EQ(o.tv, 0.0);  // the README: logged velocities are all zero
    EXPECT_EQ(o.rv, 0.0);
  }
  const core::LaserScan scan = toScan(first);
  EXPECT_EQ(scan.ranges.size(), 180u);
}

}  // namespace
}  // namespace colav::io
