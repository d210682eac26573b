// Worlds that move (issue 14): colav-sim generate dynabarn, the 30 DynaBARN-style worlds of
// resources/scenarios/dynabarn, and the people and door scenarios of resources/scenarios/people
// and doors that the planner does not pass yet. These print their figures (success and
// collisions, at fault and not, per band) and assert what holds today: a ratchet, to be
// tightened as the planner learns to predict and not to wedge.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"
#include "fixtures/run_program.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

test::ProgramRun sim(const std::string& args) {
  return test::runProgram(COLAV_SIM_EXE, args, true);
}

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() /
                       ("colav_dynamic_" + std::to_string(getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> yamlIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string files(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += shellQuoted(p.string()) + " ";
  return s;
}

std::vector<nlohmann::json> readLines(const fs::path& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

// The figures of the planner with the tracker's prediction (measured 2026-12-17 on these
// files, default parameters): the tests below fail when a change does worse. Without
// prediction they were easy/medium/hard 10/6/5 reached and 9 collisions of the robot's fault
// (0.8-2.2 m/s); with it 9/10/6 and 1 (dynabarn_hard_000: its cylinder, the only thing in the
// 270 degree laser's view, was never tracked), and 4 hits while standing. With that tracker
// fixed and evasion (docs/algorithm.md 4.2): 10/10/9 and 0 at fault; dynabarn_hard_005 is hit
// standing by a cylinder on a curve. In people/, of the 7 that failed then, all at fault, 5
// passed with prediction and 1 more with evasion, and are in the suite; the one left
// (people_group_crossing) ends hit while standing. With evasion judging against a turning
// track's curve as well (the tracker's turn rate): 10/10/10 and people_group_crossing reached,
// 0 at fault, 0 hit standing. The safety review's fixes then cost one (easy_009, hit standing
// by a walker, not at fault): a way out that cannot keep the margin to a mover even by braking
// is slowed to escape_v and may come no nearer any disc than braking would. Safety first: 9/10/10.
// Tighten them as the planner passes more (the targets: every one reached, no collision of the
// robot's fault).
constexpr int kDynabarnReachedBaseline[3] = {9, 10, 10};  // easy, medium, hard; of 10 each
constexpr int kDynabarnAtFaultBaseline = 0;               // of the 30
constexpr int kPeopleReachedBaseline = 1;                 // of the 1 in people/
constexpr int kPeopleAtFaultBaseline = 0;
// hard/ is empty since doorway_oblique, lined up before the door, joined the suite (door_test.cpp).
constexpr int kHardReachedBaseline = 0;

const fs::path kScenarios = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

struct Band {
  const char* name;
  double lo, hi;
};
constexpr Band kBands[] = {{"easy", 0.2, 0.2 + 1.3 / 3}, {"medium", 0.2 + 1.3 / 3, 0.2 + 2.6 / 3},
                           {"hard", 0.2 + 2.6 / 3, 1.5}, {"all", 0.2, 1.5}};

/// Checks one generated world against what `generate dynabarn` promises.
void expectDynabarnWorld(const Scenario& s, const Band& band) {
  SCOPED_TRACE(s.name);
  EXPECT_EQ(s.duration_s, 100.0);
  EXPECT_EQ(s.robot.start.x, 11.0);
  EXPECT_EQ(s.robot.start.y, 0.0);
  EXPECT_NEAR(s.robot.start.theta, M_PI, 1e-6);  // heading -x
  EXPECT_EQ(s.robot.length_m, 0.508);
  EXPECT_EQ(s.robot.width_m, 0.430);
  EXPECT_EQ(s.laser.beams, 720);
  EXPECT_EQ(s.goal.position, Vec2(-9.0, 0.0));  // 20 m ahead
  EXPECT_EQ(s.goal.tolerance_m, 1.0);
  ASSERT_GE(s.obstacles.size(), 2u);
  ASSERT_LE(s.obstacles.size(), 6u);
  for (const Obstacle& o : s.obstacles) {
    ASSERT_EQ(o.shapes.size(), 1u);
    EXPECT_EQ(o.shapes[0].kind, Shape::Kind::kCircle);
    EXPECT_EQ(o.shapes[0].radius, 0.5);
    ASSERT_TRUE(o.motion.has_value());
    const Motion& m = *o.motion;
    EXPECT_TRUE(m.loop);
    EXPECT_GE(m.speed_mps, band.lo - 1e-3);
    EXPECT_LE(m.speed_mps, band.hi + 1e-3);
    // A smooth curve within the field, from border to border: dense way-points, each turn
    // small but at the two ends, where it turns back.
    double x_lo = 1e9, x_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
    int reversals = 0;
    Vec2 prev = o.anchor;
    std::optional<Vec2> heading;
    for (const Vec2& p : m.waypoints) {
      EXPECT_LE(std::abs(p.x()), 10.0 + 1e-9);
      EXPECT_LE(std::abs(p.y()), 10.0 + 1e-9);
      x_lo = std::min(x_lo, p.x());
      x_hi = std::max(x_hi, p.x());
      y_lo = std::min(y_lo, p.y());
      y_hi = std::max(y_hi, p.y());
      const Vec2 d = p - prev;
      EXPECT_LE(d.norm(), 0.3);
      if (d.norm() > 1e-6) {
        if (heading && heading->dot(d.normalized()) < std::cos(M_PI / 6)) {
          ++reversals;
          EXPECT_LT(heading->dot(d.normalized()), -0.9);  // only ever a turn back
        }
        heading = d.normalized();
      }
      prev = p;
    }
    EXPECT_LE(reversals, 2);
    // Both ends on the border: the loop touches the field's edge twice.
    int on_border = 0;
    for (const Vec2& p : m.waypoints) {
      on_border +=
          std::abs(std::abs(p.x()) - 10.0) < 1e-6 || std::abs(std::abs(p.y()) - 10.0) < 1e-6;
    }
    EXPECT_EQ(on_border, 2);
    // Never on the robot in the first seconds, nor on the goal at the start.
    for (double t = 0.0; t <= 3.0; t += 0.01) {
      EXPECT_GE((anchorAt(o, t) - Vec2(11.0, 0.0)).norm(), 2.0 - 1e-9) << t;
    }
    EXPECT_GE((o.anchor - Vec2(-9.0, 0.0)).norm(), 1.5);
    // It loops: one way-point list later it is back where it started.
    double loop_len = (m.waypoints.front() - o.anchor).norm();
    for (size_t i = 1; i < m.waypoints.size(); ++i) {
      loop_len += (m.waypoints[i] - m.waypoints[i - 1]).norm();
    }
    EXPECT_TRUE(m.waypoints.back().isApprox(o.anchor, 1e-9));
    EXPECT_TRUE(anchorAt(o, 2 * loop_len / m.speed_mps).isApprox(o.anchor, 1e-6));
  }
}

TEST(ColavSimGenerate, DynabarnWorldsFollowTheFamilyAndTheSeed) {
  const fs::path dir = tempDir();
  for (const Band& band : kBands) {
    const fs::path a = dir / (std::string("a_") + band.name),
                   b = dir / (std::string("b_") + band.name);
    const std::string args = std::string(" --seed 7 --count 4 --band ") + band.name + " --out ";
    ASSERT_EQ(sim("generate dynabarn" + args + shellQuoted(a.string())).exit_code, 0);
    ASSERT_EQ(sim("generate dynabarn" + args + shellQuoted(b.string())).exit_code, 0);
    const auto made = yamlIn(a);
    ASSERT_EQ(made.size(), 4u);
    EXPECT_EQ(made[0].filename(), std::string("dynabarn_") + band.name + "_000.yaml");
    std::set<std::string> texts;
    for (const fs::path& f : made) {
      EXPECT_EQ(slurp(f), slurp(b / f.filename())) << f;  // the same seed, the same bytes
      texts.insert(slurp(f));
      const Result<Scenario> s = loadScenario(f);
      ASSERT_TRUE(s.ok()) << s.error().message;
      EXPECT_EQ(s->name, f.stem().string());
      expectDynabarnWorld(s.value(), band);
    }
    EXPECT_EQ(texts.size(), 4u);  // four different worlds
  }
  // Another seed, other worlds.
  const fs::path other = dir / "other";
  ASSERT_EQ(sim("generate dynabarn --seed 8 --count 1 --band all --out " +
                shellQuoted(other.string()))
                .exit_code,
            0);
  EXPECT_NE(slurp(other / "dynabarn_all_000.yaml"), slurp(dir / "a_all" / "dynabarn_all_000.yaml"));
}

TEST(ColavSimGenerate, KeepsFilesThereUnlessForcedAndRefusesBadInput) {
  const fs::path dir = tempDir();
  const std::string out = " --out " + shellQuoted(dir.string());
  std::ofstream(dir / "dynabarn_all_001.yaml") << "mine\n";
  const auto kept = sim("generate dynabarn --seed 1 --count 3" + out);
  EXPECT_EQ(kept.exit_code, 2) << kept.out;
  EXPECT_NE(kept.out.find("dynabarn_all_001.yaml is there already"), std::string::npos)
      << kept.out;
  EXPECT_EQ(slurp(dir / "dynabarn_all_001.yaml"), "mine\n");
  EXPECT_FALSE(fs::exists(dir / "dynabarn_all_000.yaml"));  // nothing written at all
  const auto forced = sim("generate dynabarn --seed 1 --count 3 --force" + out);
  EXPECT_EQ(forced.exit_code, 0) << forced.out;
  EXPECT_NE(slurp(dir / "dynabarn_all_001.yaml"), "mine\n");
  EXPECT_EQ(yamlIn(dir).size(), 3u);  // and no temporary file left beside them
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 3);
  EXPECT_EQ(sim("generate dynabarn --seed 1 --band fast" + out).exit_code, 2);
  EXPECT_EQ(sim("generate dynabarn --seed 1 --count 0" + out).exit_code, 2);
  EXPECT_EQ(sim("generate barn --seed 1" + out).exit_code, 2);
  EXPECT_EQ(sim("generate dynabarn --count 1" + out).exit_code, 2);  // no seed
  const fs::path file = dir / "dynabarn_all_000.yaml";
  EXPECT_EQ(sim("generate dynabarn --seed 1 --out " + shellQuoted(file.string())).exit_code, 2);
}

TEST(ColavSimGenerate, TheSuitesDynabarnWorldsAreTheOnesItsReadmeCommandsMake) {
  const fs::path suite = kScenarios / "dynabarn";
  const fs::path dir = tempDir();
  for (const char* band : {"easy", "medium", "hard"}) {
    ASSERT_EQ(sim(std::string("generate dynabarn --seed 14 --count 10 --band ") + band +
                  " --out " + shellQuoted(dir.string()))
                  .exit_code,
              0);
  }
  const auto made = yamlIn(dir);
  ASSERT_EQ(made.size(), 30u);
  ASSERT_EQ(yamlIn(suite).size(), 30u);
  for (const fs::path& f : made) EXPECT_EQ(slurp(f), slurp(suite / f.filename())) << f;
}

/// Runs `scenarios` as a batch on two cores and returns the report lines.
std::vector<nlohmann::json> batch(const std::vector<fs::path>& scenarios) {
  const fs::path dir = tempDir();
  const auto run = sim("batch " + files(scenarios) + " --jobs 2 --quiet --report " +
                       shellQuoted((dir / "runs.jsonl").string()));
  EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.out;
  std::printf("%s\n", run.out.c_str());
  auto lines = readLines(dir / "runs.jsonl");
  EXPECT_EQ(lines.size(), scenarios.size());
  for (const auto& r : lines) {
    EXPECT_NE(r["outcome"], "error") << r.dump();
    EXPECT_TRUE(r.contains("at_fault_collision")) << r.dump();
    if (r["collided"].get<bool>()) {
      EXPECT_TRUE(r.contains("collision")) << r.dump();
    }
  }
  return lines;
}

struct Count {
  int runs = 0, reached = 0, at_fault = 0, hit = 0, stuck = 0;
  std::vector<std::string> failing;
  void add(const nlohmann::json& r) {
    ++runs;
    reached += r["met_expectation"].get<bool>() ? 1 : 0;
    const bool collided = r["collided"].get<bool>();
    at_fault += collided && r["at_fault_collision"].get<bool>() ? 1 : 0;
    hit += collided && !r["at_fault_collision"].get<bool>() ? 1 : 0;
    stuck += r["outcome"] == "stuck" ? 1 : 0;
    if (!r["met_expectation"].get<bool>()) {
      failing.push_back(r["scenario"].get<std::string>() + " (" + r["outcome"].get<std::string>() +
                        (collided ? r["at_fault_collision"].get<bool>() ? ", at fault" : ", hit"
                                  : "") +
                        ")");
    }
  }
  void print(const std::string& what, bool list = true) const {
    std::printf("%-10s %2d runs: %2d reached (%.0f%%), %d at-fault collisions, %d hit standing, "
                "%d stuck\n",
                what.c_str(), runs, reached, runs > 0 ? 100.0 * reached / runs : 0.0, at_fault,
                hit, stuck);
    if (!list) return;
    for (const auto& f : failing) std::printf("             not met: %s\n", f.c_str());
  }
};

// The 30 DynaBARN-style worlds (10 per speed band). Measured with the planner before issue 14's
// prediction (colav 2026-12-17): see the baseline below; the targets are no at-fault collision
// and >= 97% success on the hard band.
TEST(DynaBarnSuite, ThirtyWorldsDriveAndDoNoWorseThanTheBaseline) {
  const auto lines = batch(yamlIn(kScenarios / "dynabarn"));
  std::map<std::string, Count> bands;
  for (const auto& r : lines) {
    const std::string name = r["scenario"].get<std::string>();
    bands[name.substr(9, name.rfind('_') - 9)].add(r);  // dynabarn_BAND_NNN
  }
  Count all;
  for (const auto& r : lines) all.add(r);
  for (const char* band : {"easy", "medium", "hard"}) bands[band].print(band);
  all.print("all", false);
  // The baseline of today's planner: never worse. Tighten these as the planner improves.
  EXPECT_EQ(bands["easy"].runs, 10);
  EXPECT_EQ(bands["medium"].runs, 10);
  EXPECT_EQ(bands["hard"].runs, 10);
  EXPECT_GE(bands["easy"].reached, kDynabarnReachedBaseline[0]);
  EXPECT_GE(bands["medium"].reached, kDynabarnReachedBaseline[1]);
  EXPECT_GE(bands["hard"].reached, kDynabarnReachedBaseline[2]);
  EXPECT_LE(all.at_fault, kDynabarnAtFaultBaseline);
}

// Evasion (docs/algorithm.md 4.2) on the scenario it was built for: a person crossing from the
// right walks into the robot that braked and waits in their way; with evasion the robot drives
// out of the predicted disc's way and reaches the goal without a collision.
TEST(Evasion, ThePersonWhoWalkedIntoTheWaitingRobotIsEvaded) {
  const fs::path dir = tempDir();
  const fs::path file = kScenarios / "people_cross_right_v10_t30.yaml";
  auto drive = [&](const std::string& set, const char* name) {
    const fs::path report = dir / name;
    const auto run = sim("run " + shellQuoted(file.string()) + set + " --quiet --report " +
                         shellQuoted(report.string()));
    EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.out;
    return nlohmann::json::parse(slurp(report));
  };
  const auto waiting = drive(" --set evade=0", "waiting.json");
  EXPECT_TRUE(waiting["collided"].get<bool>()) << waiting.dump();
  EXPECT_FALSE(waiting["at_fault_collision"].get<bool>()) << waiting.dump();  // hit standing
  const auto evading = drive("", "evading.json");
  EXPECT_EQ(evading["outcome"], "reached") << evading.dump();
  EXPECT_FALSE(evading["collided"].get<bool>()) << evading.dump();
  EXPECT_TRUE(evading["met_expectation"].get<bool>()) << evading.dump();
}

// People, and the door, that today's planner does not pass (those that pass are in the suite
// itself, resources/scenarios/*.yaml): resources/scenarios/people and hard. Each file's expect:
// is the target.
TEST(PeopleAndDoors, TheScenariosStillFailingDriveAndDoNoWorseThanTheBaseline) {
  const std::vector<fs::path> people = yamlIn(kScenarios / "people");
  const std::vector<fs::path> hard =
      fs::exists(kScenarios / "hard") ? yamlIn(kScenarios / "hard") : std::vector<fs::path>{};
  ASSERT_EQ(people.size(), 1u);
  std::vector<fs::path> all = people;
  all.insert(all.end(), hard.begin(), hard.end());
  const auto lines = batch(all);
  Count p, h;
  for (const auto& r : lines) {
    const std::string file = r["file"].get<std::string>();
    (file.find("/hard/") != std::string::npos ? h : p).add(r);
  }
  p.print("people");
  h.print("hard");
  EXPECT_GE(p.reached, kPeopleReachedBaseline);
  EXPECT_LE(p.at_fault, kPeopleAtFaultBaseline);
  EXPECT_GE(h.reached, kHardReachedBaseline);
  EXPECT_EQ(h.at_fault, 0);  // stuck in a door, perhaps, but never into its post
}

}  // namespace
}  // namespace colav::sim
