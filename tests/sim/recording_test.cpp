// Recordings of drives (chunked, indexed, zstd-compressed MCAP, JSON messages): written, read
// back bit for bit, read by the reference reader (@mcap/core) through and by its indexes, every
// message validated against the official schemas, cut short and damaged; re-planning them, and
// CARMEN logs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <limits>
#include <set>
#include <nlohmann/json.hpp>

#include "colav/sim/mcap_chunked.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/replan.hpp"
#include "colav/sim/replay_robot.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/simulated_drive.hpp"
#include "fixtures/run_program.hpp"
#include "fixtures/shared_data.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_rec_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// What a drive gave its recorder, kept to compare with what comes back.
struct Seen {
  std::vector<SensorFrame> frames;
  std::vector<core::Target> targets;
  std::vector<core::Command> sent, planned;
};

/// Drives `scenario` and records it into `file`; `change_at` >= 0 sets l_sec = 0.08 then;
/// `person` drives it with a stick (direct mode, then assisted from `change_at`) for 8 s.
Seen recordDrive(const fs::path& scenario_file, const fs::path& file, int change_at = -1,
                 bool person = false, double max_duration_s = 1e9) {
  auto s = loadScenario(scenario_file);
  EXPECT_TRUE(s.ok()) << scenario_file;
  if (!s.ok()) return {};
  if (person) s->duration_s = 8.0;
  s->duration_s = std::min(s->duration_s, max_duration_s);
  auto rec = Recorder::create(file, s->name, "text of the scenario", "simulator");
  EXPECT_TRUE(rec.ok());
  Seen seen;
  RunHooks hooks;
  hooks.on_command = [&](const CycleRecord& c) {
    seen.frames.push_back(c.frame);
    seen.targets.push_back(c.target);
    seen.sent.push_back(c.sent);
    seen.planned.push_back(c.result.command);
    rec.value()->cycle(c);
  };
  SimulatedDrive drive(s.value(), s->params, hooks);
  if (person) {
    drive.setMode(DriveMode::kDirect);
    drive.setTeleop({0.9, 0.35, true});
  }
  int n = 0;
  while (drive.cycle()) {
    if (++n == change_at) {
      core::Params p = s->params;
      p.l_sec_m = 0.08;
      EXPECT_TRUE(drive.setParams(p).ok());
      if (person) {
        drive.setMode(DriveMode::kAssisted);
        drive.setTeleop({1.0, -0.5, true});
      }
    }
  }
  const RunReport report = drive.report();
  EXPECT_TRUE(rec.value()->close(&report).ok());
  return seen;
}

void expectSameFrame(const SensorFrame& a, const SensorFrame& b, size_t i) {
  ASSERT_TRUE(sameBits(a.stamp_s, b.stamp_s)) << i;
  EXPECT_TRUE(sameBits(a.pose.x, b.pose.x) && sameBits(a.pose.y, b.pose.y) &&
              sameBits(a.pose.theta, b.pose.theta)) << i;
  EXPECT_TRUE(sameBits(a.velocity.v, b.velocity.v) && sameBits(a.velocity.omega, b.velocity.omega))
      << i;
  ASSERT_EQ(a.scan.ranges.size(), b.scan.ranges.size()) << i;
  for (size_t k = 0; k < a.scan.ranges.size(); ++k) {
    ASSERT_TRUE(sameBits(a.scan.ranges[k], b.scan.ranges[k]) ||
                (std::isnan(a.scan.ranges[k]) && std::isnan(b.scan.ranges[k])))
        << "cycle " << i << " beam " << k << ": " << a.scan.ranges[k] << " vs " << b.scan.ranges[k];
    ASSERT_TRUE(sameBits(a.scan.angles[k], b.scan.angles[k])) << i;
  }
  EXPECT_TRUE(sameBits(a.scan.max_range_m, b.scan.max_range_m));
  EXPECT_TRUE(sameBits(a.scan.mount.x, b.scan.mount.x) &&
              sameBits(a.scan.mount.theta, b.scan.mount.theta));
}

TEST(Recording, ADriveReadsBackBitForBit) {
  const fs::path file = scratch("blind.mcap");
  const Seen seen = recordDrive(kScenarios / "blind_sectors.yaml", file);
  auto rec = readRecording(file);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_TRUE(rec->complete) << rec->problem;
  EXPECT_EQ(rec->scenario_name, "blind_sectors");
  EXPECT_EQ(rec->scenario_text, "text of the scenario");
  ASSERT_EQ(rec->cycles.size(), seen.frames.size());
  ASSERT_GT(seen.frames.size(), 20u);
  size_t no_return = 0;
  for (size_t i = 0; i < seen.frames.size(); ++i) {
    const RecordedCycle& c = rec->cycles[i];
    expectSameFrame(seen.frames[i], c.frame, i);
    EXPECT_TRUE(sameBits(c.target.pose.x, seen.targets[i].pose.x) &&
                sameBits(c.target.pose.y, seen.targets[i].pose.y));
    EXPECT_TRUE(sameBits(c.command.v, seen.sent[i].v) &&
                sameBits(c.command.omega, seen.sent[i].omega));
    EXPECT_TRUE(sameBits(c.planner_command.v, seen.planned[i].v));
    for (double r : c.frame.scan.ranges) no_return += std::isinf(r);
  }
  EXPECT_GT(no_return, 100u);  // the blind sectors' beams: +inf, which JSON cannot hold
}

TEST(Recording, InvalidRangesSurviveAlthoughJsonHasNoNaN) {
  const fs::path file = scratch("nan.mcap");
  auto rec = Recorder::create(file, "synthetic", "", "test");
  ASSERT_TRUE(rec.ok());
  SensorFrame f;
  f.stamp_s = 1.25;
  f.scan = core::LaserScan::uniform(8, M_PI, 10.0);
  f.scan.ranges = {1.0,
                   std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(),
                   0.0,
                   -1.0,
                   1e-300,
                   9.999999999999998};
  core::StepResult r;
  rec.value()->cycle(f, {}, r, {}, core::Params{}, 0);
  ASSERT_TRUE(rec.value()->close(nullptr).ok());
  auto back = readRecording(file);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->cycles.size(), 1u);
  expectSameFrame(f, back->cycles[0].frame, 0);
}

TEST(Recording, AParameterSetIsWrittenWhenThePlannersParametersChangeOnly) {
  // The recorder follows the planner's parameter version (no whole comparison each cycle): a
  // setParams with the same values writes nothing, a change and the change back one set each.
  const fs::path file = scratch("versions.mcap");
  auto s = loadScenario(kScenarios / "empty_room.yaml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  s->duration_s = 3.0;
  auto rec = Recorder::create(file, s->name, "", "simulator");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  RunHooks hooks;
  hooks.on_command = [&](const CycleRecord& c) { rec.value()->cycle(c); };
  SimulatedDrive drive(s.value(), s->params, hooks);
  core::Params changed = s->params;
  changed.l_sec_m = 0.08;
  int n = 0;
  while (drive.cycle()) {
    ++n;
    if (n == 5 || n == 6) {
      EXPECT_TRUE(drive.setParams(s->params).ok());  // the same values
    }
    if (n == 10) {
      EXPECT_TRUE(drive.setParams(changed).ok());
    }
    if (n == 15) {
      EXPECT_TRUE(drive.setParams(s->params).ok());  // and back
    }
  }
  ASSERT_GT(n, 16);
  ASSERT_TRUE(rec.value()->close(nullptr).ok());
  auto back = readRecording(file);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->params.size(), 3u);
  EXPECT_EQ(back->params[0], s->params);
  EXPECT_EQ(back->params[1], changed);
  EXPECT_EQ(back->params[2], s->params);
  EXPECT_EQ(back->cycles[6].params_index, 0);  // after the same values were set twice
  EXPECT_EQ(back->cycles[9].params_index, 0);
  EXPECT_EQ(back->cycles[10].params_index, 1);  // in force from the next cycle on
  EXPECT_EQ(back->cycles[14].params_index, 1);
  EXPECT_EQ(back->cycles[15].params_index, 2);
}

TEST(Recording, ReplanningWithTheRecordedParametersGivesTheRecordedCommandsAgain) {
  const fs::path file = scratch("doorway.mcap");
  const Seen seen = recordDrive(kScenarios / "doorway.yaml", file, 30);
  auto rec = readRecording(file);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  ASSERT_EQ(rec->params.size(), 2u);  // the first set, and the change at cycle 30
  EXPECT_EQ(rec->params[1].l_sec_m, 0.08);
  EXPECT_EQ(rec->cycles[29].params_index, 0);
  EXPECT_EQ(rec->cycles[30].params_index, 1);  // in force from the next cycle on
  const ReplanResult same = replan(rec.value(), std::nullopt);
  EXPECT_EQ(same.summary.identical, same.summary.cycles);
  EXPECT_EQ(same.summary.cycles, static_cast<int>(seen.frames.size()));
  EXPECT_EQ(same.summary.bad_input, 0);
  EXPECT_TRUE(same.summary.changed_most.empty());
  // Other parameters give other commands, and say where they differ most.
  core::Params wider = rec->params[0];
  wider.l_sec_m = 0.2;
  const ReplanResult other = replan(rec.value(), wider);
  EXPECT_LT(other.summary.identical, other.summary.cycles);
  ASSERT_FALSE(other.summary.changed_most.empty());
  const auto change = [](const ReplanCycle& k) { return k.dv() + 0.5 * k.domega(); };
  double largest = 0.0;
  for (const ReplanCycle& k : other.cycles) largest = std::max(largest, change(k));
  EXPECT_EQ(change(other.cycles[static_cast<size_t>(other.summary.changed_most[0])]), largest);
}

TEST(Recording, ADriveAPersonSteeredReplansToTheSameCommandsToo) {
  const fs::path file = scratch("person.mcap");
  const Seen seen = recordDrive(kScenarios / "long_hallway.yaml", file, 40, true);
  auto rec = readRecording(file);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  ASSERT_EQ(rec->cycles.size(), seen.frames.size());
  int steered = 0;
  for (const RecordedCycle& c : rec->cycles) steered += c.teleop_wanted.has_value();
  EXPECT_EQ(steered, static_cast<int>(rec->cycles.size()));  // the person drove every cycle
  // The planner capped the person's commands, which shaped its later ones: replayed the same.
  const ReplanResult same = replan(rec.value(), std::nullopt);
  EXPECT_EQ(same.summary.identical, same.summary.cycles);
  for (size_t i = 0; i < seen.sent.size(); ++i) {
    EXPECT_TRUE(sameBits(rec->cycles[i].command.v, seen.sent[i].v)) << i;
  }
}

TEST(Recording, CutShortOrDamagedItGivesItsWholeCyclesAndNeverCrashes) {
  const fs::path file = scratch("whole.mcap");
  const Seen seen = recordDrive(kScenarios / "empty_room.yaml", file);
  std::ifstream in(file, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t previous = 0;
  // Cut at 60 points through the file (as a crash leaves it): each time the whole chunks
  // before the cut, at most the open chunk (a second of driving) lost.
  std::vector<double> fractions;
  for (int k = 1; k <= 60; ++k) fractions.push_back(k / 61.0);
  fractions.push_back(0.999);
  for (const double fraction : fractions) {
    const fs::path cut = scratch("cut.mcap");
    std::ofstream(cut, std::ios::binary)
        .write(all.data(), static_cast<std::streamsize>(all.size() * fraction));
    auto rec = readRecording(cut);
    if (!rec.ok() && previous == 0) {  // cut in the schemas, before the first message
      EXPECT_NE(rec.error().message.find("cut short"), std::string::npos) << rec.error().message;
      continue;
    }
    ASSERT_TRUE(rec.ok()) << fraction << ": " << rec.error().message;
    EXPECT_FALSE(rec->complete);
    // Cut inside a record it is "cut short"; cut exactly between two records (where the cut
    // falls depends on the file's size, so on the paths it names) nothing is cut, but the
    // footer is missing.
    EXPECT_TRUE(rec->problem.find("cut short") != std::string::npos ||
                rec->problem.find("no footer") != std::string::npos)
        << rec->problem;
    EXPECT_LE(rec->cycles.size(), seen.frames.size());
    EXPECT_GE(rec->cycles.size(), previous);
    previous = rec->cycles.size();
    for (size_t i = 0; i < rec->cycles.size(); ++i)
      expectSameFrame(seen.frames[i], rec->cycles[i].frame, i);
  }
  EXPECT_GT(previous, seen.frames.size() * 8 / 10);
  // A byte of a chunk damaged: its CRC (or zstd) says so, the chunks before it stand.
  {
    std::string flipped = all;
    flipped[all.size() / 3] ^= 0x01;
    const fs::path bad = scratch("flipped.mcap");
    std::ofstream(bad, std::ios::binary)
        .write(flipped.data(), static_cast<std::streamsize>(flipped.size()));
    auto rec = readRecording(bad);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    EXPECT_FALSE(rec->complete);
    EXPECT_NE(rec->problem.find("damaged"), std::string::npos) << rec->problem;
    EXPECT_LT(rec->cycles.size(), seen.frames.size());
    for (size_t i = 0; i < rec->cycles.size(); ++i)
      expectSameFrame(seen.frames[i], rec->cycles[i].frame, i);
  }
  // A record's length field damaged in the middle: what came before it, and where it broke.
  std::string damaged = all;
  const size_t at = damaged.find("/colav/cycle", damaged.size() / 2);
  ASSERT_NE(at, std::string::npos);
  const fs::path bad = scratch("damaged.mcap");
  damaged[damaged.size() / 2] ^= 0x5A;
  std::ofstream(bad, std::ios::binary)
      .write(damaged.data(), static_cast<std::streamsize>(damaged.size()));
  auto rec = readRecording(bad);  // an error, or the whole cycles before the damage: no crash
  if (rec.ok()) {
    EXPECT_LE(rec->cycles.size(), seen.frames.size());
  }
  const fs::path empty = scratch("empty.mcap");
  std::ofstream(empty).close();
  auto e = readRecording(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("empty"), std::string::npos);
  const fs::path text = scratch("text.mcap");
  std::ofstream(text) << "not a recording\n";
  auto t = readRecording(text);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("not an MCAP file"), std::string::npos);
}

/// Runs the reference reader (@mcap/core) on `file`; empty when Node or the package is missing.
const fs::path kNodeTests = fs::path(COLAV_SOURCE_DIR) / "tests" / "mcap";

/// Whether node and the packages of tests/mcap are there.
bool nodeReady() {
  for (const char* package : {"@mcap/core", "fzstd", "ajv", "@foxglove/schemas"}) {
    if (!fs::exists(kNodeTests / "node_modules" / package)) return false;
  }
  return test::runProgram("node", "--version", false).exit_code == 0;
}

std::optional<nlohmann::json> referenceRead(const fs::path& file,
                                            const char* script = "read_mcap.mjs") {
  const fs::path& dir = kNodeTests;
  if (!nodeReady()) return std::nullopt;
  const auto run = test::runProgram("node", test::shellQuoted((dir / script).string()) + " " +
                                                test::shellQuoted(file.string()),
                                    false);
  if (run.exit_code != 0) return std::nullopt;
  return nlohmann::json::parse(run.out);
}

#define COLAV_REQUIRE_NODE(j)                                                                  \
  if (!(j)) {                                                                                  \
    if (test::runningInCi()) FAIL() << "node or tests/mcap/node_modules missing (bash .ci/setup)"; \
    GTEST_SKIP() << "node or tests/mcap/node_modules missing (bash .ci/setup installs them)";   \
  }

TEST(Recording, TheReferenceMcapReaderReadsEveryChannelSchemaAndMessage) {
  const fs::path file = scratch("reference.mcap");
  const Seen seen = recordDrive(kScenarios / "blind_sectors.yaml", file);
  const auto j = referenceRead(file);
  COLAV_REQUIRE_NODE(j);
  EXPECT_TRUE(j->at("error").is_null()) << j->at("error");
  EXPECT_TRUE(j->at("done").get<bool>());
  std::set<std::string> names;
  for (const auto& s : j->at("schemas")) names.insert(s.at("name").get<std::string>());
  for (const char* n : {"foxglove.LaserScan", "foxglove.PoseInFrame", "foxglove.Grid",
                        "foxglove.SceneUpdate", "foxglove.FrameTransforms", "colav.Cycle",
                        "colav.Plot", "colav.Params", "colav.Scenario", "colav.LaserGeometry",
                        "colav.RunReport"}) {
    EXPECT_EQ(names.count(n), 1u) << n;
  }
  for (const auto& c : j->at("channels")) EXPECT_EQ(c.at("messageEncoding"), "json");
  const auto& counts = j->at("counts");
  const auto n = static_cast<int>(seen.frames.size());
  EXPECT_EQ(counts.at("/scan").get<int>(), n);
  EXPECT_EQ(counts.at("/pose").get<int>(), n);
  EXPECT_EQ(counts.at("/colav/cycle").get<int>(), n);
  EXPECT_EQ(counts.at("/colav/scene").get<int>(), n);
  EXPECT_EQ(counts.at("/colav/plot").get<int>(), n);
  EXPECT_EQ(counts.at("/tf").get<int>(), n);
  EXPECT_EQ(counts.at("/colav/params").get<int>(), 1);
  EXPECT_GT(j->at("statistics").at("chunkCount").get<int>(), 1);
  const int grids = counts.at("/grid").get<int>();  // once a second of a 10 Hz laser
  EXPECT_GE(grids, n / 10);
  EXPECT_LE(grids, n / 10 + 1);
  int total = 0;
  for (const auto& [topic, count] : counts.items()) total += count.get<int>();
  EXPECT_EQ(j->at("statistics").at("messageCount").get<int>(), total);
  // The grid's cells decode from base64 into whole rows, and hold obstacles.
  const auto& grid = j->at("first_grid");
  EXPECT_EQ(grid.at("bytes").get<int>() % grid.at("column_count").get<int>(), 0);
  EXPECT_EQ(grid.at("bytes").get<int>(), 200 * 200);
  EXPECT_GT(grid.at("occupied").get<int>(), 100);
  // The decoded messages hold what was recorded: the first scan's ranges (a beam with no
  // return shown as 1e39, beyond a float: not drawn; its +inf in the cycle), the first pose.
  const auto& scan = j->at("first_scan");
  const SensorFrame& f = seen.frames.front();
  EXPECT_EQ(scan.at("frame_id"), "laser");
  ASSERT_EQ(scan.at("ranges").size(), f.scan.ranges.size());
  std::set<size_t> inf;
  for (const auto& i : j->at("first_cycle").at("scan_exact").at("inf")) inf.insert(i.get<size_t>());
  size_t not_drawn = 0;
  for (size_t k = 0; k < f.scan.ranges.size(); ++k) {
    if (std::isfinite(f.scan.ranges[k])) {
      EXPECT_EQ(scan.at("ranges")[k].get<double>(), f.scan.ranges[k]) << k;
    } else {
      EXPECT_EQ(scan.at("ranges")[k].get<double>(), 1e39) << k;
      EXPECT_EQ(inf.count(k), 1u) << k;
      ++not_drawn;
    }
  }
  EXPECT_GT(not_drawn, 0u);
  EXPECT_EQ(inf.size(), not_drawn);
  EXPECT_EQ(j->at("first_pose").at("pose").at("position").at("x").get<double>(), f.pose.x);
  EXPECT_EQ(j->at("first_pose").at("frame_id"), "odom");
  // The frames: odom -> base_link at the pose, base_link -> laser at the mount.
  const auto& tf = j->at("first_tf").at("transforms");
  ASSERT_EQ(tf.size(), 2u);
  EXPECT_EQ(tf[0].at("parent_frame_id"), "odom");
  EXPECT_EQ(tf[0].at("child_frame_id"), "base_link");
  EXPECT_EQ(tf[0].at("translation").at("x").get<double>(), f.pose.x);
  EXPECT_NEAR(tf[0].at("rotation").at("z").get<double>(), std::sin(f.pose.theta / 2), 1e-15);
  EXPECT_EQ(tf[1].at("parent_frame_id"), "base_link");
  EXPECT_EQ(tf[1].at("child_frame_id"), "laser");
  EXPECT_EQ(tf[1].at("translation").at("x").get<double>(), f.scan.mount.x);
  // Cut short, as a killed program leaves it: the reader still gives the whole messages.
  std::ifstream in(file, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path cut = scratch("reference_cut.mcap");
  std::ofstream(cut, std::ios::binary)
      .write(all.data(), static_cast<std::streamsize>(all.size() / 2));
  const auto k = referenceRead(cut);
  ASSERT_TRUE(k.has_value());
  EXPECT_FALSE(k->at("done").get<bool>());
  auto ours = readRecording(cut);
  ASSERT_TRUE(ours.ok());
  EXPECT_EQ(k->at("counts").at("/colav/cycle").get<size_t>(), ours->cycles.size());
}

TEST(Recording, EveryMessageOfTheSuiteIsValidByTheOfficialSchemasAndTheIndexedReaderSeeks) {
  // Every scenario of resources/scenarios, its first 6 s recorded: every message validated
  // against its channel's schema (ajv), the foxglove.* schemas the official ones of the pinned
  // @foxglove/schemas, and @mcap/core's McapIndexedReader (Foxglove's and Lichtblick's way of
  // opening a file) reads every message through the indexes and seeks by time.
  std::map<std::string, size_t> scans;
  std::string files;
  for (const auto& e : fs::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    const fs::path file = scratch("suite_" + e.path().stem().string() + ".mcap");
    scans[file.string()] = recordDrive(e.path(), file, -1, false, 6.0).frames.size();
    files += " " + test::shellQuoted(file.string());
  }
  ASSERT_GE(scans.size(), 15u);
  COLAV_REQUIRE_NODE(nodeReady());
  const auto run = test::runProgram(
      "node", test::shellQuoted((kNodeTests / "check_mcap.mjs").string()) + files, false);
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::istringstream lines(run.out);
  int checked = 0, messages = 0;
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    const std::string name = j.at("file").get<std::string>();
    ASSERT_TRUE(j.at("error").is_null()) << name << ": " << j.at("error");
    EXPECT_TRUE(j.at("stream_done").get<bool>()) << name;
    const int n = j.at("messages").get<int>();
    EXPECT_EQ(j.at("invalid_count").get<int>(), 0) << name << ": " << j.at("invalid").dump(1);
    EXPECT_EQ(j.at("valid").get<int>(), n) << name;
    EXPECT_EQ(j.at("counts").at("/scan").get<size_t>(), scans.at(name)) << name;
    for (const char* official : {"foxglove.LaserScan", "foxglove.FrameTransforms",
                                 "foxglove.PoseInFrame", "foxglove.Grid", "foxglove.SceneUpdate"}) {
      EXPECT_TRUE(j.at("schemas_official").value(official, false)) << name << ": " << official;
    }
    for (const auto& [schema, encoding] : j.at("schemas").items())
      EXPECT_EQ(encoding, "jsonschema") << schema;
    const auto& ix = j.at("indexed");
    EXPECT_EQ(ix.at("messages").get<int>(), n) << name;
    EXPECT_TRUE(ix.at("ordered").get<bool>()) << name;
    EXPECT_EQ(ix.at("counts"), j.at("counts")) << name;
    EXPECT_EQ(ix.at("statistics_messages").get<int>(), n) << name;
    EXPECT_EQ(ix.at("statistics_channel_sum").get<int>(), n) << name;
    EXPECT_EQ(ix.at("statistics_chunks"), ix.at("chunk_indexes")) << name;
    EXPECT_GE(ix.at("chunk_indexes").get<int>(), 2) << name;
    const auto& seek = j.at("seek");
    EXPECT_EQ(seek.at("messages"), seek.at("expected")) << name;
    EXPECT_EQ(seek.at("scans"), seek.at("expected_scans")) << name;
    EXPECT_GT(seek.at("scans").get<int>(), 0) << name;
    ++checked;
    messages += n;
  }
  EXPECT_EQ(checked, static_cast<int>(scans.size()));
  std::cout << "validated " << messages << " messages of " << checked << " recordings, all valid\n";
}

TEST(Recording, ARoundRobotsLogWithoutAScenarioReplaysOnItsCircle) {
  // A log without its scenario (an import) gives the robot's body from the parameters: a round
  // robot's is its circle, which passes the scenario's own check of the parameters against it.
  for (const double radius : {0.05, 0.25, 0.3, 1.0 / 3.0, 0.7}) {
    Recording rec;
    rec.scenario_name = "round";
    core::Params p;
    p.radius_m = radius;
    rec.params.push_back(p);
    const Scenario s = replayScenario(rec);
    EXPECT_TRUE(checkParamsAgainstRobot(p, s.robot).ok()) << "radius " << radius;
    EXPECT_EQ(s.robot.radius_m, radius);
    EXPECT_EQ(s.robot.footprint().radius, radius);
    EXPECT_EQ(s.robot.length_m, 2.0 * radius);
  }
  // A box robot's log keeps its box.
  Recording rec;
  rec.params.push_back(core::Params{});
  const Scenario s = replayScenario(rec);
  EXPECT_EQ(s.robot.radius_m, 0.0);
  EXPECT_EQ(s.robot.length_m, core::Params{}.length_m);
  EXPECT_EQ(s.robot.width_m, core::Params{}.width_m);
}

TEST(Recording, TheIntelCarmenLogImportsWithAllItsScansAndReplans) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  const fs::path log = shared / "carmen" / "intel-corrected.log.gz";
  auto rec = readDriveLog(log);  // told from a recording by its content
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_EQ(rec->cycles.size(), 910u);
  EXPECT_EQ(rec->backend, "CARMEN log");
  const ReplanResult r = replan(rec.value(), core::Params{});
  EXPECT_EQ(r.summary.cycles, 910);
  EXPECT_EQ(r.summary.bad_input, 0);
}

}  // namespace
}  // namespace colav::sim
