// Bad input to the file readers of colav_io (issue 20): each cause of a crash, a hang, a large
// allocation from a small file, a wrong acceptance or an unhelpful message, with a minimal file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "colav/io/carmen_log.hpp"
#include "colav/io/mcap.hpp"
#include "colav/io/movingai.hpp"
#include "colav/io/params_file.hpp"
#include "colav/io/params_yaml.hpp"
#include "colav/io/read_file.hpp"

namespace colav::io {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_bad_io_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path path = scratch(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

fs::path fifo(const std::string& name) {
  const fs::path path = scratch(name);
  fs::remove(path);
  EXPECT_EQ(mkfifo(path.c_str(), 0600), 0);
  return path;
}

// --- only regular files -----------------------------------------------------------------------

TEST(BadInput, ReadersRefuseFoldersPipesAndDevicesWithoutReading) {
  const fs::path folder = scratch("a_folder");
  fs::create_directories(folder);
  const fs::path pipe = fifo("a_pipe");  // no writer: opening or reading it would block
  for (const fs::path& p : {folder, pipe, fs::path("/dev/zero"), fs::path("/dev/urandom")}) {
    const std::string kind = p == folder ? "is a folder"
                             : p == pipe ? "is a named pipe"
                                         : "is a character device";
    const auto params = loadParams(p);
    ASSERT_FALSE(params.ok()) << p;
    EXPECT_TRUE(has(params.error().message, p.string() + ": " + kind)) << params.error().message;
    EXPECT_TRUE(has(params.error().message, "expected a parameter file"))
        << params.error().message;
    const auto carmen = readCarmenLog(p);
    ASSERT_FALSE(carmen.ok());
    EXPECT_TRUE(has(carmen.error().message, kind)) << carmen.error().message;
    const auto map = readMovingAiMap(p);
    ASSERT_FALSE(map.ok());
    EXPECT_TRUE(has(map.error().message, kind)) << map.error().message;
    EXPECT_FALSE(has(map.error().message, "line 0")) << map.error().message;
    const auto scen = readMovingAiScen(p);
    ASSERT_FALSE(scen.ok());
    EXPECT_TRUE(has(scen.error().message, kind)) << scen.error().message;
    const auto mcap = readMcap(p);
    ASSERT_FALSE(mcap.ok());
    EXPECT_TRUE(has(mcap.error().message, kind)) << mcap.error().message;
  }
}

TEST(BadInput, AFileOverItsKindsSizeLimitIsRefusedNamingTheLimit) {
  const fs::path big = write("big.yaml", std::string(kMaxParamsBytes + 1, '#'));
  const auto p = loadParams(big);
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "more than the 1 MiB a parameter file may have"))
      << p.error().message;
  const auto r = readRegularFile(big, "test file", 100);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has(r.error().message, "is 1048577 bytes, more than the 100 bytes a test file"))
      << r.error().message;
  const auto empty = readRegularFile("", "test file", 100);
  ASSERT_FALSE(empty.ok());
  EXPECT_TRUE(has(empty.error().message, "an empty path")) << empty.error().message;
}

// --- YAML ---------------------------------------------------------------------------------------

TEST(BadInput, AQuoteTheFileEndsInsideIsMalformed) {
  // yaml-cpp takes "abc up to the end of the file as the whole text when a line end follows.
  for (const std::string text : {"max_v: 1\ndrive: \"omni\n", "max_v: 1\ndrive: 'omni\n"}) {
    const auto p = parseParams(text, "q.yaml");
    ASSERT_FALSE(p.ok()) << text;
    EXPECT_TRUE(has(p.error().message, "q.yaml:2:8: malformed YAML: the text quoted with"))
        << p.error().message;
    EXPECT_TRUE(has(p.error().message, "not closed before the end of the file"))
        << p.error().message;
  }
  // Quotes that close are fine, with escapes and doubled single quotes inside.
  EXPECT_TRUE(parseParams("drive: \"omni\"\n# \"\n", "ok.yaml").ok());
  EXPECT_TRUE(parseParams("drive: 'omni'\n", "ok.yaml").ok());
  EXPECT_FALSE(parseParams("drive: \"om\\\"ni\n", "esc.yaml").ok());
}

TEST(BadInput, ASecondYamlDocumentIsMalformed) {
  const auto p = parseParams("max_v: 1\n---\nmax_v: 2\n", "two.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "two.yaml:3:1: malformed YAML: a second YAML document"))
      << p.error().message;
}

TEST(BadInput, AStrayCommaIsMalformedAndEnds) {
  // YAML::LoadAll reads empty documents from "," forever (found by io.fuzz_params).
  for (const std::string text : {",", ",x\n", "# c\n,"}) {
    const auto p = parseParams(text, "comma.yaml");
    ASSERT_FALSE(p.ok()) << text;
    EXPECT_TRUE(has(p.error().message, "comma.yaml")) << p.error().message;
    EXPECT_TRUE(has(p.error().message, "malformed YAML")) << p.error().message;
  }
}

TEST(BadInput, DeepYamlSaysItNestsTooDeeply) {
  const auto nested = [](int depth) {
    return "blind_sectors: " + std::string(static_cast<size_t>(depth), '[') +
           std::string(static_cast<size_t>(depth), ']') + "\n";
  };
  for (const int depth : {kMaxYamlDepth + 1, 5000}) {
    const auto p = parseParams(nested(depth), "deep.yaml");
    ASSERT_FALSE(p.ok());
    EXPECT_TRUE(has(p.error().message, "deep.yaml:1:")) << p.error().message;  // the column varies
    EXPECT_TRUE(has(p.error().message, ": malformed YAML: lists and maps nest"))
        << p.error().message;
    EXPECT_FALSE(has(p.error().message, "bad file")) << p.error().message;
  }
}

// --- CARMEN logs --------------------------------------------------------------------------------

TEST(BadInput, ACarmenLogWithoutAScanIsAnError) {
  const auto log =
      readCarmenLog(write("no_scan.log", "# nothing\nODOM 1 2 0.5 0.1 0.2 0.3 10.5 h 10.6\n"));
  ASSERT_FALSE(log.ok());
  EXPECT_TRUE(has(log.error().message, "no FLASER line in 2 lines")) << log.error().message;
}

TEST(BadInput, ACarmenLineOverTheLimitStopsTheReadingAtThatLine) {
  // A gzip of a few kilobytes holding a line of 2 MiB: read up to the limit, not whole.
  const fs::path path = scratch("long_line.log.gz");
  gzFile f = gzopen(path.c_str(), "wb9");
  ASSERT_NE(f, nullptr);
  const std::string head = "# a log\nFLASER ";
  gzwrite(f, head.data(), static_cast<unsigned>(head.size()));
  const std::string chunk(1 << 16, '1');
  for (int i = 0; i < 32; ++i) gzwrite(f, chunk.data(), static_cast<unsigned>(chunk.size()));
  gzclose(f);
  EXPECT_LT(fs::file_size(path), 100000u);
  const auto log = readCarmenLog(path);
  ASSERT_FALSE(log.ok());
  EXPECT_TRUE(has(log.error().message, path.string() + ":2: cannot read the log: the line is "
                                                       "longer than 1 MiB"))
      << log.error().message;
}

TEST(BadInput, BinaryDataIsNoCarmenLog) {
  const auto log = readCarmenLog(write("nul.log", std::string("FLASER\0\0\0\n", 10)));
  ASSERT_FALSE(log.ok());
  EXPECT_TRUE(has(log.error().message, "NUL byte")) << log.error().message;
}

// --- MovingAI -----------------------------------------------------------------------------------

TEST(BadInput, AMovingAiHeaderLargerThanItsFileIsRefusedBeforeAllocating) {
  const fs::path path = write("huge.map", "type octile\nheight 100000\nwidth 100000\nmap\n");
  EXPECT_LE(fs::file_size(path), 45u);
  const auto map = readMovingAiMap(path);
  ASSERT_FALSE(map.ok());
  // Rows are allocated as they are read: nothing for the 10^10 cells the header claims.
  EXPECT_TRUE(has(map.error().message, "huge.map:4: the file ends after 0 of the 100000 map rows"))
      << map.error().message;
}

// --- MCAP ---------------------------------------------------------------------------------------

TEST(BadInput, AnMcapMagicWithOneDamagedByteIsADamagedRecording) {
  std::string bytes("\x89MCAP0\r\n", 8);
  bytes += std::string(40, '\0');
  for (size_t i = 0; i < 8; ++i) {
    std::string damaged = bytes;
    damaged[i] = 'x';
    int at = -1;
    EXPECT_TRUE(looksLikeMcap(damaged, at));
    EXPECT_EQ(at, static_cast<int>(i));
    const auto m = parseMcap(damaged, "d.mcap");
    ASSERT_FALSE(m.ok());
    EXPECT_TRUE(has(m.error().message, "d.mcap: at byte " + std::to_string(i) +
                                           ": the MCAP magic is damaged"))
        << m.error().message;
  }
  int at = -1;
  EXPECT_FALSE(looksLikeMcap("FLASER 3", at));
  EXPECT_FALSE(looksLikeMcap("\x89MC", at));
}

}  // namespace
}  // namespace colav::io
