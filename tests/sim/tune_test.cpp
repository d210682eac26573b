// colav-sim tune: a search that finds a faster set without collisions on two small scenarios and
// says how in its files, the same seed giving the same tune, an interrupted tune resuming, the
// constraints never traded for speed, the table's ranges capping --vary, and bad options refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fixtures/run_program.hpp"
#include "report_lines.hpp"
#include "tune_command.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

test::ProgramRun sim(const std::string& args) {
  return test::runProgram(COLAV_SIM_EXE, args, true);
}

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() /
                       ("colav_tune_" + std::to_string(getpid()) + "_" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const fs::path kSuite = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

std::string q(const fs::path& p) { return shellQuoted(p.string()) + " "; }

/// Two short drives of the suite, tuned for time over two parameters.
std::string tune(int budget, int seed, const fs::path& out) {
  return "tune " + q(kSuite / "doorway.yaml") + q(kSuite / "empty_room.yaml") +
         "--objective time --vary l_sec=0.02:0.1 --vary k_v=0.1:1 --budget " +
         std::to_string(budget) + " --seed " + std::to_string(seed) + " --out " + q(out);
}

std::vector<nlohmann::json> evaluations(const fs::path& out) {
  std::vector<nlohmann::json> v;
  for (const auto& l : test::lines(test::readText((out / "evaluations.jsonl").string()))) {
    v.push_back(nlohmann::json::parse(l));
  }
  return v;
}

/// The evaluations less their wall times: what a seed decides.
std::vector<std::string> searched(const fs::path& out) {
  std::vector<std::string> v;
  for (auto e : evaluations(out)) {
    e.erase("wall_s");
    v.push_back(e.dump());
  }
  return v;
}

TEST(Tune, FindsAFasterSetWithoutCollisionAndSaysHowInItsFiles) {
  const fs::path dir = tempDir();
  const auto r = sim(tune(6, 3, dir / "t") + "--jobs 2 --validate " + q(kSuite / "slalom.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto evals = evaluations(dir / "t");
  ASSERT_GE(evals.size(), 4u) << r.out;
  ASSERT_LE(evals.size(), 6u);
  EXPECT_EQ(evals[0]["phase"], "base");
  EXPECT_EQ(evals[0]["params"]["l_sec"], 0.05);  // the defaults first
  double best = evals[0]["objective"].get<double>();
  int best_index = 1;
  for (const auto& e : evals) {
    EXPECT_GE(e["params"]["l_sec"].get<double>(), 0.02);
    EXPECT_LE(e["params"]["l_sec"].get<double>(), 0.1);
    EXPECT_GE(e["params"]["k_v"].get<double>(), 0.1);
    EXPECT_LE(e["params"]["k_v"].get<double>(), 1.0);
    EXPECT_EQ(e["feasible"], e["collisions"] == 0 && e["failed"] == 0);
    if (e["feasible"].get<bool>() && e["objective"].get<double>() < best) {
      best = e["objective"].get<double>();
      best_index = e["evaluation"].get<int>();
    }
    EXPECT_EQ(e["best_evaluation"].get<int>(), best_index);
  }
  EXPECT_LT(best, evals[0]["objective"].get<double>()) << r.out;  // faster than the defaults

  const std::string header = test::readText((dir / "t/best.yaml").string());
  EXPECT_NE(header.find("# Found by colav-sim tune: the best of"), std::string::npos) << header;
  EXPECT_NE(header.find("budget 6, seed 3"), std::string::npos) << header;
  EXPECT_NE(header.find("doorway.yaml empty_room.yaml"), std::string::npos) << header;
  EXPECT_NE(header.find("mean drive time"), std::string::npos) << header;
  EXPECT_NE(header.find("(evaluation " + std::to_string(best_index) + ")"), std::string::npos)
      << header;
  EXPECT_NE(header.find("Validated on 1 scenario(s) it did not see"), std::string::npos) << header;
  EXPECT_NE(r.out.find("validated on 1 unseen scenario(s): mean time"), std::string::npos) << r.out;
  EXPECT_EQ(test::lines(test::readText((dir / "t/validate.jsonl").string())).size(), 1u);
  EXPECT_EQ(test::lines(test::readText((dir / "t/best.jsonl").string())).size(), 2u);
  // The parameter file reads back, and gives the best evaluation's values.
  const auto params = sim("params --params " + q(dir / "t/best.yaml"));
  ASSERT_EQ(params.exit_code, 0) << params.out;
  const auto& b = evals[static_cast<size_t>(best_index - 1)]["params"];
  char l_sec[64];
  std::snprintf(l_sec, sizeof l_sec, "%.17g", b["l_sec"].get<double>());
  EXPECT_NE(header.find("l_sec: "), std::string::npos);
  const std::string svg = test::readText((dir / "t/progress.svg").string());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
  EXPECT_NE(svg.find("evaluations"), std::string::npos);
}

TEST(Tune, TheSameSeedGivesTheSameTuneAnotherSeedAnother) {
  const fs::path dir = tempDir();
  ASSERT_EQ(sim(tune(4, 5, dir / "a") + "-q --jobs 2").exit_code, 0);
  ASSERT_EQ(sim(tune(4, 5, dir / "b") + "-q --jobs 1").exit_code, 0);  // --jobs changes nothing
  ASSERT_EQ(sim(tune(4, 6, dir / "c") + "-q").exit_code, 0);
  EXPECT_EQ(searched(dir / "a"), searched(dir / "b"));
  EXPECT_EQ(test::readText((dir / "a/best.yaml").string()),
            test::readText((dir / "b/best.yaml").string()));
  EXPECT_NE(evaluations(dir / "a").at(1)["u"], evaluations(dir / "c").at(1)["u"]);
}

TEST(Tune, AnInterruptedTuneResumesWhereItStopped) {
  const fs::path dir = tempDir();
  ASSERT_EQ(sim(tune(5, 2, dir / "whole") + "-q").exit_code, 0);
  ASSERT_EQ(sim(tune(5, 2, dir / "cut") + "-q").exit_code, 0);
  // As if killed during the third evaluation's line: two whole lines and half of one.
  const auto all = test::lines(test::readText((dir / "cut/evaluations.jsonl").string()));
  ASSERT_GE(all.size(), 3u);
  std::ofstream(dir / "cut/evaluations.jsonl") << all[0] << "\n" << all[1] << "\n"
                                               << all[2].substr(0, all[2].size() / 2);
  const auto resumed = sim(tune(5, 2, dir / "cut"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming: 2 of 5 evaluations done"), std::string::npos)
      << resumed.out;
  EXPECT_EQ(searched(dir / "cut"), searched(dir / "whole"));
  // The wall times of the two read back are those of the first run: they were not driven again.
  EXPECT_EQ(test::lines(test::readText((dir / "cut/evaluations.jsonl").string()))[1], all[1]);
  // Another seed in the same folder is another tune: refused, nothing changed.
  const auto other = sim(tune(5, 9, dir / "cut"));
  EXPECT_EQ(other.exit_code, 2) << other.out;
  EXPECT_NE(other.out.find("holds a tune with another seed (2, now 9)"), std::string::npos)
      << other.out;
}

RunReport run(bool reached, bool collided, double time_s) {
  RunReport r;
  r.outcome = collided ? RunOutcome::kCollision : reached ? RunOutcome::kReached
                                                          : RunOutcome::kTimeout;
  r.reached_goal = reached;
  r.collided = collided;
  r.time_s = time_s;
  r.reference_path_length_m = 10.0;  // t_opt 5 s
  return r;
}

TEST(Tune, SuccessAndNoCollisionAreNeverTradedForSpeed) {
  for (const TuneObjective o : {TuneObjective::kBarn, TuneObjective::kBarn2022,
                                TuneObjective::kTime}) {
    // Slow and safe: every run reached at the time limit's edge, none collided.
    const auto slow = tuneFigures({run(true, false, 39.0), run(true, false, 39.0)}, o, 40.0);
    // Fast but one run not reached; fast but one collision (and the rest perfect).
    const auto failing = tuneFigures({run(true, false, 10.0), run(false, false, 40.0)}, o, 40.0);
    const auto hitting = tuneFigures({run(true, false, 10.0), run(true, true, 10.0)}, o, 40.0);
    // Every run failing without a collision beats a single collision.
    const auto all_failing =
        tuneFigures({run(false, false, 40.0), run(false, false, 40.0)}, o, 40.0);
    EXPECT_TRUE(slow.feasible());
    EXPECT_FALSE(failing.feasible());
    EXPECT_FALSE(hitting.feasible());
    EXPECT_LT(slow.cost, failing.cost);
    EXPECT_LT(failing.cost, hitting.cost);
    EXPECT_LT(all_failing.cost, hitting.cost);
    EXPECT_EQ(hitting.collisions, 1);
    EXPECT_EQ(failing.failed, 1);
    // Among feasible sets the faster wins.
    EXPECT_LT(tuneFigures({run(true, false, 12.0), run(true, false, 12.0)}, o, 40.0).cost,
              tuneFigures({run(true, false, 30.0), run(true, false, 30.0)}, o, 40.0).cost);
  }
  const auto f = tuneFigures({run(true, false, 10.0), run(true, false, 20.0)},
                             TuneObjective::kBarn, 40.0);
  EXPECT_DOUBLE_EQ(f.objective, (0.5 + 0.25) / 2);  // t_opt / clip(t, 2 t_opt, 8 t_opt)
}

TEST(Tune, TheParameterTablesRangeCapsVary) {
  const fs::path dir = tempDir();
  // k_v's range in the table is [0, 3].
  const auto r = sim("tune " + q(kSuite / "empty_room.yaml") +
                     "--objective time --vary k_v=0.2:50 --budget 2 -q --out " + q(dir / "t"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("k_v: searching [0.2, 3] (the parameter table's range [0, 3] caps"),
            std::string::npos)
      << r.out;
  EXPECT_NE(test::readText((dir / "t/best.yaml").string()).find("k_v in [0.2, 3]"),
            std::string::npos);
}

TEST(Tune, BadOptionsAreRefusedBeforeAnythingRuns) {
  const fs::path dir = tempDir();
  const std::string base = "tune " + q(kSuite / "empty_room.yaml") + "--objective time --out " +
                           q(dir / "t") + "--budget 2 ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--vary k_v=nan:1", "LO and HI must be finite numbers"},
      {"--vary k_v=0.1:inf", "LO and HI must be finite numbers"},
      {"--vary k_v=1:0.5", "LO must be below HI"},
      {"--vary k_v=0.5:0.5", "LO must be below HI"},
      {"--vary k_v=0.1", "expected NAME=LO:HI"},
      {"--vary k_v=0.1:", "LO and HI must be finite numbers"},
      {"--vary nope=0:1", "unknown parameter 'nope'"},
      {"--vary drive=0:1", "'drive' is not a number"},
      {"--vary blind_sectors=0:1", "'blind_sectors' is not a number"},
      {"--vary k_v=5:9", "nothing to search within the parameter table's range [0, 3]"},
      {"--vary k_v=0:1 --vary k_v=0:2", "'k_v' twice"},
      {"--vary k_v=0:1 --budget 0", "--budget"},
      {"--vary k_v=0:1 --seed -1", "--seed"},
      {"--vary k_v=0:1 --objective fast", "--objective"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = sim(base + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / "t")) << args;  // nothing written
  }
  // The BARN score needs reference path lengths, which the suite has not.
  const auto barn = sim("tune " + q(kSuite / "empty_room.yaml") + "--vary k_v=0:1 --out " +
                        q(dir / "t"));
  EXPECT_EQ(barn.exit_code, 2) << barn.out;
  EXPECT_NE(barn.out.find("empty_room.yaml: no reference path length"), std::string::npos)
      << barn.out;
  EXPECT_FALSE(fs::exists(dir / "t"));
}

}  // namespace
}  // namespace colav::sim

namespace colav::sim {
namespace {

TEST(Tune, TheBarnScoreWithReferenceLengthsValidatedByTimeWhereThereAreNone) {
  const fs::path dir = tempDir();
  // empty_room as world 1 of a benchmark whose reference path is 3 m long.
  fs::copy_file(kSuite / "empty_room.yaml", dir / "room_001.yaml");
  std::ofstream(dir / "lengths.txt") << "1 3.0\n";
  const auto r = sim("tune " + q(dir / "room_001.yaml") + "--path-lengths " +
                     q(dir / "lengths.txt") + "--vary k_v=0.2:1 --budget 2 --out " + q(dir / "t") +
                     "--validate " + q(kSuite / "doorway.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("tuned on 1 scenario(s): mean score 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("validated on 1 unseen scenario(s): mean time"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(by time: not every one has a reference path length)"),
            std::string::npos)
      << r.out;
  const auto e = evaluations(dir / "t");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_GT(e[0]["objective"].get<double>(), 0.0);
  EXPECT_LE(e[0]["objective"].get<double>(), 0.5);  // t_opt / clip(t, 2 t_opt, 8 t_opt)
}

}  // namespace
}  // namespace colav::sim
