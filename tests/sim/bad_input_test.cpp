// Bad input to the simulator's readers (issue 20): scenarios, map images, recordings and CARMEN
// imports, and the world built from them; each cause with a minimal file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <nlohmann/json.hpp>

#include "colav/io/carmen_log.hpp"
#include "colav/io/mcap.hpp"
#include "colav/io/params_yaml.hpp"
#include "colav/io/read_file.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"
#include "map_image.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_bad_sim_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

fs::path write(const std::string& name, const std::string& bytes) {
  const fs::path path = scratch(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const std::string kHead = "version: 1\nrobot:\n  start: {x: 0, y: 0}\ngoal: {x: 4, y: 0}\n";

std::string scenarioError(const std::string& text) {
  const auto s = parseScenario(text, "bad.yaml", scratch(""));
  return s ? std::string("accepted") : s.error().message;
}

// --- the limits as documented --------------------------------------------------------------------

/// 1000000 as "1,000,000", as resources/guide/formats.md writes numbers.
std::string grouped(std::uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

TEST(BadInput, FormatsMdStatesEveryReadersLimit) {
  std::ifstream in(fs::path(COLAV_SOURCE_DIR) / "resources" / "guide" / "formats.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(doc.empty());
  for (const std::string& limit :
       {io::bytesText(io::kMaxScenarioBytes) + " |",
        io::bytesText(io::kMaxParamsBytes) + " |",
        io::bytesText(io::kMaxImageBytes) + " |",
        io::bytesText(io::kMaxCarmenBytes) + ", compressed",
        io::bytesText(io::kMaxRecordingBytes) + " |",
        io::bytesText(io::kMaxMovingAiBytes) + " |",
        grouped(kMaxImagePixels) + " pixels",
        "a line " + io::bytesText(io::kMaxCarmenLineBytes),
        grouped(static_cast<std::uint64_t>(io::kMaxCarmenLines)) + " lines",
        grouped(static_cast<std::uint64_t>(io::kMaxCarmenBeams)) + " beams a scan",
        grouped(io::kMaxCarmenRanges) + " beams in all",
        "nesting " + std::to_string(io::kMaxYamlDepth),
        "at most " + grouped(static_cast<std::uint64_t>(kMaxScenarioMagnitude)) + " (m",
        "at most " + grouped(static_cast<std::uint64_t>(kMaxDuration_s)) + " s",
        "at most " + grouped(static_cast<std::uint64_t>(kMaxLaserRate_hz)) + " Hz",
        "1 to " + grouped(kMaxLaserBeams),
        "at most " + grouped(kMaxBlindSectors) + " sectors",
        "at most " + grouped(kMaxObstacles) + " obstacles",
        "| at most " + grouped(kMaxWallPoints) + " |",
        "at most " + grouped(kMaxWaypoints) + " |",
        "at most " + grouped(kMaxShapes) + " circles"}) {
    EXPECT_TRUE(has(doc, limit)) << "resources/guide/formats.md does not state '" << limit << "'";
  }
}

// --- scenario limits -----------------------------------------------------------------------------

TEST(BadInput, ScenarioNumbersBeyondTheirLimitsAreRefusedNamingTheLimit) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      // Bullet's single-precision tree overflowed beyond about 1e19 m and corrupted the heap.
      {kHead + "world:\n  obstacles:\n    - {type: cylinder, x: 1e20, y: 0, radius: 1}\n",
       "bad.yaml:7:27: world.obstacles[0].x: 1e20 is beyond +-100000"},
      {kHead + "world:\n  obstacles:\n    - {type: box, x: 0, y: 0, size_x: 3e5, size_y: 1}\n",
       "world.obstacles[0].size_x: 3e5 is beyond 100000"},
      {kHead + "world:\n  obstacles:\n    - {type: wall, points: [[0, 0], [1e6, 0]]}\n",
       "world.obstacles[0].points[1][0]: 1e6 is beyond"},
      {kHead + "goal_unused: 1\n", "unknown key"},
      // rate_hz 1e308 never ended; 1e5 took 12 s for 2 m.
      {kHead + "laser: {rate_hz: 1e308}\n",
       "bad.yaml:5:18: laser.rate_hz: 1e308 is beyond 100, a laser's highest rate"},
      {kHead + "laser: {rate_hz: 101}\n", "laser.rate_hz: 101 is beyond 100"},
      // duration_s 1e9 reserved without bound.
      {kHead + "duration_s: 1e9\n", "bad.yaml:5:13: duration_s: 1e9 is beyond 86400"},
      {kHead + "stuck_after_s: 1e7\n", "stuck_after_s: 1e7 is beyond 86400"},
      {kHead + "laser: {beams: 100001}\n",
       "laser.beams: 100001 is more than the 100000 a scenario may have"},
  };
  for (const Case& c : cases) {
    const std::string e = scenarioError(c.text);
    EXPECT_TRUE(has(e, c.expected)) << c.text << "\n -> " << e;
  }
  // At the limits, accepted.
  EXPECT_EQ(scenarioError(kHead + "duration_s: 86400\nlaser: {rate_hz: 100, beams: 100000}\n"),
            "accepted");
}

TEST(BadInput, AWallWithMorePointsThanTheLimitIsRefusedBeforeItsPointsAreRead) {
  std::string points = "[";
  for (size_t i = 0; i <= kMaxWallPoints; ++i)
    points += (i ? ", [" : "[") + std::to_string(i % 1000) + ", " + std::to_string(i / 1000) + "]";
  points += "]";
  const std::string e = scenarioError(kHead + "world:\n  obstacles:\n    - {type: wall, points: " +
                                      points + "}\n");
  EXPECT_TRUE(has(e, "world.obstacles[0].points: a list of 100001 points, more than the 100000 a "
                     "scenario may have"))
      << e.substr(0, 300);
}

TEST(BadInput, AMapBeyondTheWorldsExtentIsRefused) {
  write("one.pgm", "P2 1 1 255 0\n");
  const std::string e = scenarioError(
      kHead + "world:\n  map: {image: one.pgm, resolution: 1000, origin: [99999.5, 0, 0]}\n");
  EXPECT_TRUE(has(e, "world.map.image: the map reaches")) << e;
  EXPECT_TRUE(has(e, "beyond 100000 m")) << e;
}

// --- scenario files ------------------------------------------------------------------------------

TEST(BadInput, AScenarioMustBeARegularFile) {
  const fs::path folder = scratch("scenario_folder");
  fs::create_directories(folder);
  const fs::path pipe = scratch("scenario_pipe");
  fs::remove(pipe);
  ASSERT_EQ(mkfifo(pipe.c_str(), 0600), 0);
  for (const fs::path& p : {folder, pipe, fs::path("/dev/zero"), fs::path("/dev/urandom")}) {
    const auto s = loadScenario(p);
    ASSERT_FALSE(s.ok()) << p;
    EXPECT_TRUE(has(s.error().message, p.string() + ": is a")) << s.error().message;
    EXPECT_TRUE(has(s.error().message, "expected a scenario file (a regular file)"))
        << s.error().message;
  }
}

TEST(BadInput, ScenarioYamlThatYamlCppLetsPassIsMalformed) {
  const std::string quote = scenarioError(kHead + "name: \"unterminated\n");
  EXPECT_TRUE(
      has(quote, "bad.yaml:5:7: malformed YAML: the text quoted with \" here is not closed"))
      << quote;
  const std::string second = scenarioError(kHead + "---\n" + kHead);
  EXPECT_TRUE(has(second, "bad.yaml:6:1: malformed YAML: a second YAML document")) << second;
  const std::string deep = scenarioError(kHead + "name: " + std::string(3000, '[') +
                                         std::string(3000, ']') + "\n");
  EXPECT_TRUE(has(deep, "malformed YAML: lists and maps nest too deeply")) << deep;
}

// --- map images ----------------------------------------------------------------------------------

std::string imageError(const std::string& name, const std::string& bytes) {
  const auto img = readOccupancyImage(write(name, bytes));
  return img ? std::string("accepted") : img.error().message;
}

TEST(BadInput, AnImageLargerThanThePixelLimitIsRefusedFromItsHeader) {
  // A 19-byte PGM header claiming 16384 x 16384 allocated 2.1 GB before looking at the data.
  const std::string pgm = imageError("huge.pgm", "P5 16384 16384 255\n");
  EXPECT_TRUE(has(pgm, "PGM header: the image is 16384 x 16384 pixels, more than the 16777216"))
      << pgm;
  // Within the limit, but the data holds far fewer pixels: refused before allocating them.
  const std::string short_p5 = imageError("short.pgm", "P5 4096 4096 255\n" + std::string(10, 'x'));
  EXPECT_TRUE(has(short_p5, "the pixel data ends after 10 of 16777216 pixels")) << short_p5;
  const std::string short_p2 = imageError("short2.pgm", "P2 4096 4096 255\n0 0 0\n");
  EXPECT_TRUE(has(short_p2, "the pixel data ends after 3 of 16777216 pixels")) << short_p2;

  // A PNG whose header claims 16384 x 16384 (a 57 KB file decompressed to that): refused from
  // the header, before a pixel is decompressed.
  const auto be32 = [](std::string& s, std::uint32_t v) {
    for (int i = 3; i >= 0; --i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  const auto chunk = [&](std::string& png, const std::string& type, const std::string& body) {
    be32(png, static_cast<std::uint32_t>(body.size()));
    const std::string crced = type + body;
    png += crced;
    be32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(crced.data()),
                                               static_cast<uInt>(crced.size()))));
  };
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  be32(ihdr, 16384);
  be32(ihdr, 16384);
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));
  chunk(png, "IEND", "");
  const std::string p = imageError("huge.png", png);
  EXPECT_TRUE(has(p, "PNG header: the image is 16384 x 16384 pixels, more than the 16777216")) << p;
}

TEST(BadInput, PgmPixelsMustBeWholeNumbersWithNothingAfterThem) {
  EXPECT_EQ(imageError("ok.pgm", "P2 2 1 255\n0 255\n# a comment\n\n"), "accepted");
  EXPECT_EQ(imageError("ok5.pgm", std::string("P5 2 1 255\n\x00\xff\n", 14)), "accepted");
  const std::string fraction = imageError("frac.pgm", "P2 2 1 255\n0 1.5\n");
  EXPECT_TRUE(has(fraction, "at byte 13: pixel 1: expected a whole number, got '1.5'")) << fraction;
  const std::string after = imageError("after.pgm", "P2 2 1 255\n0 1 2\n");
  EXPECT_TRUE(has(after, "at byte 15: 2 bytes after the 2 pixels")) << after;
  const std::string after5 = imageError("after5.pgm", std::string("P5 2 1 255\n\x00\xffxyz", 16));
  EXPECT_TRUE(has(after5, "at byte 13: 3 bytes after the 2 pixels")) << after5;
}

TEST(BadInput, AFolderOrDeviceAsAMapImageSaysWhatItIs) {
  const fs::path folder = scratch("map_folder");
  fs::create_directories(folder);
  const auto img = readOccupancyImage(folder);
  ASSERT_FALSE(img.ok());
  EXPECT_TRUE(has(img.error().message, "is a folder, expected a map image")) << img.error().message;
  const auto zero = readOccupancyImage("/dev/zero");
  ASSERT_FALSE(zero.ok());
  EXPECT_TRUE(has(zero.error().message, "is a character device")) << zero.error().message;
}

// --- the map as boxes, the world built in bulk ---------------------------------------------------

Obstacle obstacleOf(std::vector<Shape> shapes) {
  Obstacle o;
  o.shapes = std::move(shapes);
  return o;
}

TEST(BadInput, MapBoxesAreMergedRunsThatCoverExactlyTheOccupiedPixels) {
  // Random pictures: the merged boxes cover every occupied pixel centre and no free one, and
  // rays hit them where they hit one box per pixel.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    OccupancyImage img;
    img.width = 1 + static_cast<int>(rng() % 30);
    img.height = 1 + static_cast<int>(rng() % 30);
    const bool blocky = trial % 2 == 0;  // large same-column runs, or noise
    for (int r = 0; r < img.height; ++r) {
      for (int c = 0; c < img.width; ++c) {
        const bool occupied =
            blocky ? ((c / 4 + r / 5) % 2 == 0 && rng() % 20 != 0) : rng() % 2 == 0;
        img.occupancy.push_back(occupied ? 1.0 : 0.0);
      }
    }
    MapPlacement placement;
    placement.resolution_m = 0.1;
    placement.origin = {1.0, -2.0, 0.3};
    const auto boxes = occupiedBoxes(img, placement, kMaxShapes);
    ASSERT_TRUE(boxes.ok());
    std::vector<Shape> pixels;
    for (int r = 0; r < img.height; ++r) {
      for (int c = 0; c < img.width; ++c) {
        if (img.at(c, r) < 0.5) continue;
        OccupancyImage one;
        one.width = one.height = 1;
        one.occupancy = {1.0};
        MapPlacement at = placement;
        const double x = c * 0.1, y = (img.height - 1 - r) * 0.1;
        at.origin.x += std::cos(0.3) * x - std::sin(0.3) * y;
        at.origin.y += std::sin(0.3) * x + std::cos(0.3) * y;
        pixels.push_back(occupiedBoxes(one, at, 1).value().at(0));
      }
    }
    EXPECT_LE(boxes->size(), pixels.size());
    const World merged({obstacleOf(boxes.value())});
    const World single({obstacleOf(pixels)});
    for (int r = 0; r < img.height; ++r) {
      for (int c = 0; c < img.width; ++c) {
        const double x = (c + 0.5) * 0.1, y = (img.height - 1 - r + 0.5) * 0.1;
        const core::Vec2 centre(1.0 + std::cos(0.3) * x - std::sin(0.3) * y,
                                -2.0 + std::sin(0.3) * x + std::cos(0.3) * y);
        EXPECT_EQ(merged.contains(centre), img.at(c, r) > 0.5) << trial << " " << c << "," << r;
      }
    }
    for (int k = 0; k < 200; ++k) {
      const double a = 2.0 * M_PI * k / 200.0;
      const core::Vec2 o(0.5, -3.0);
      const core::Vec2 d(std::cos(a), std::sin(a));
      const double a_hit = merged.castRay(o, d, 20.0), b_hit = single.castRay(o, d, 20.0);
      EXPECT_TRUE(a_hit == b_hit || std::abs(a_hit - b_hit) < 1e-9)
          << trial << " " << k << ": " << a_hit << " vs " << b_hit;
    }
  }
}

TEST(BadInput, TooManyMapBoxesAreRefusedNamingTheLimit) {
  OccupancyImage img;
  img.width = 8;
  img.height = 8;
  for (int i = 0; i < 64; ++i) img.occupancy.push_back((i + i / 8) % 2 == 0 ? 1.0 : 0.0);
  const auto boxes = occupiedBoxes(img, {}, 10);
  ASSERT_FALSE(boxes.ok());
  EXPECT_TRUE(has(boxes.error().message, "make more than 10 boxes")) << boxes.error().message;
  EXPECT_EQ(occupiedBoxes(img, {}, 32).value().size(), 32u);
}

TEST(BadInput, ALongWallBuildsAWorldThatRaysFind) {
  // One wall of 50,000 points took 92 s to build (a chain-deep tree); the shuffled inserts
  // and top-down rebuild keep it near-linear. What the rays find is the same either way.
  std::string points = "[";
  for (int i = 0; i < 50000; ++i) points += (i ? ", [" : "[") + std::to_string(i * 0.1) + ", 2]";
  points += "]";
  const auto s = parseScenario(kHead + "world:\n  obstacles:\n    - {type: wall, points: " +
                                   points + ", thickness: 0.2}\n",
                               "wall.yaml", "");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const World world(s->obstacles);
  EXPECT_EQ(world.presentShapes().size(), 49999u);
  EXPECT_NEAR(world.castRay({100.05, 0.0}, {0.0, 1.0}, 10.0), 1.9, 1e-9);
  EXPECT_NEAR(world.castRay({4999.0, 4.0}, {0.0, -1.0}, 10.0), 1.9, 1e-9);
  EXPECT_TRUE(std::isinf(world.castRay({-1.0, 0.0}, {-1.0, 0.0}, 10.0)));
}

// --- recordings ----------------------------------------------------------------------------------

/// A recording of one scan written by hand: the messages readRecording needs, `scan` as the /scan
/// message's JSON.
fs::path handRecording(const std::string& name, const std::string& scan) {
  const fs::path path = scratch(name);
  auto w = io::McapWriter::create(path, "test");
  EXPECT_TRUE(w.ok());
  io::McapWriter& m = *w.value();
  const auto schema = m.addSchema("s", "{}");
  const auto scenario = m.addChannel(schema, "/colav/scenario");
  const auto geometry = m.addChannel(schema, "/colav/laser_geometry");
  const auto scans = m.addChannel(schema, "/scan");
  m.write(scenario, 0, R"({"name": "hand", "text": ""})");
  m.write(geometry, 0,
          R"({"angles": [0, 1, 2], "max_range": 10, "mount": {"x": 0, "y": 0, "theta": 0}})");
  m.write(scans, 0, scan);
  EXPECT_TRUE(m.close().ok());
  return path;
}

TEST(BadInput, ANonFiniteIndexOutsideTheScanIsAnErrorNamingTopicKeyAndOffset) {
  // Threw std::out_of_range through replan, export and the studio's replay.
  const fs::path path = handRecording(
      "nonfinite.mcap",
      R"({"ranges": [1, null, 3], "colav_nonfinite": {"nan": [1], "inf": [7], "neg_inf": []}})");
  const auto rec = readDriveLog(path);
  ASSERT_FALSE(rec.ok());
  EXPECT_TRUE(has(rec.error().message, ": /scan: key colav_nonfinite.inf[0]: expected a whole "
                                       "number in [0, 3), got 7"))
      << rec.error().message;
  EXPECT_TRUE(has(rec.error().message, path.string() + ": at byte ")) << rec.error().message;
  const std::string nan_indices[] = {
      R"({"ranges": [1, null, 3], "colav_nonfinite": {"nan": [-1], "inf": [], "neg_inf": []}})",
      R"({"ranges": [1, null, 3], "colav_nonfinite": {"nan": [1e300], "inf": [], "neg_inf": []}})"};
  for (const std::string& bad : nan_indices) {
    const auto r = readDriveLog(handRecording("nonfinite2.mcap", bad));
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(has(r.error().message, "key colav_nonfinite.nan[0]")) << r.error().message;
  }
}

TEST(BadInput, RecordingJsonErrorsNameTopicKeyAndOffset) {
  const auto wrong_type = readDriveLog(handRecording(
      "type.mcap",
      R"({"ranges": [1, "x", 3], "colav_nonfinite": {"nan": [], "inf": [], "neg_inf": []}})"));
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_TRUE(
      has(wrong_type.error().message, "/scan: key ranges[1]: expected a number, got string"))
      << wrong_type.error().message;
  const auto missing = readDriveLog(handRecording("missing.mcap", R"({"intensities": []})"));
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(has(missing.error().message, "/scan: key ranges: missing"))
      << missing.error().message;
  const auto not_json = readDriveLog(handRecording("notjson.mcap", R"({"ranges": [1, 2,)"));
  ASSERT_FALSE(not_json.ok());
  EXPECT_TRUE(has(not_json.error().message, "/scan: [json.exception.parse_error"))
      << not_json.error().message;
}

TEST(BadInput, ARecordingWithADamagedMagicIsNotReadAsACarmenLog) {
  const fs::path good = handRecording(
      "good.mcap",
      R"({"ranges": [1, 2, 3], "colav_nonfinite": {"nan": [], "inf": [], "neg_inf": []}})");
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes[2] = 'X';
  const auto rec = readDriveLog(write("damaged.mcap", bytes));
  ASSERT_FALSE(rec.ok());
  EXPECT_TRUE(has(rec.error().message, "at byte 2: the MCAP magic is damaged"))
      << rec.error().message;
  EXPECT_FALSE(has(rec.error().message, "FLASER")) << rec.error().message;
}

// --- CARMEN import -------------------------------------------------------------------------------

TEST(BadInput, CarmenOdometryIsMatchedToEachScanAsTheNearestInTime) {
  // The merge (a sort and a binary search) against the search per scan it replaced, with ties:
  // the nearest ODOM line, the first in file order among equally near ones.
  std::mt19937 rng(3);
  std::string log;
  std::vector<std::pair<double, double>> odom;  // timestamp, tv
  std::vector<double> scans;
  for (int i = 0; i < 400; ++i) {
    const double t = static_cast<double>(rng() % 200) / 4.0;  // many equal times
    if (rng() % 2 == 0) {
      const double tv = static_cast<double>(i) / 100.0;
      odom.emplace_back(t, tv);
      log += "ODOM 0 0 0 " + std::to_string(tv) + " 0 0 " + std::to_string(t) + " h 0\n";
    } else {
      scans.push_back(t + 0.125 * static_cast<double>(rng() % 3));
      log += "FLASER 1 1 0 0 0 0 0 0 " + std::to_string(scans.back()) + " h 0\n";
    }
  }
  const auto rec = importCarmen(write("odom.log", log));
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  std::stable_sort(scans.begin(), scans.end());
  ASSERT_EQ(rec->cycles.size(), scans.size());
  for (size_t k = 0; k < scans.size(); ++k) {
    const std::pair<double, double>* near = nullptr;
    for (const auto& o : odom) {
      if (near == nullptr || std::abs(o.first - scans[k]) < std::abs(near->first - scans[k]))
        near = &o;
    }
    ASSERT_NE(near, nullptr);
    EXPECT_EQ(rec->cycles[k].frame.stamp_s, scans[k]);
    EXPECT_DOUBLE_EQ(rec->cycles[k].frame.velocity.v, near->second) << k << " at " << scans[k];
  }
}

}  // namespace
}  // namespace colav::sim
