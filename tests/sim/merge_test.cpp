// colav-sim merge: the shards of a batch put back together give the whole batch's summary and
// report; overlapping, missing, cut-short and foreign shards are refused (exit 2). And a report
// line reads back into the report it was written from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "colav/sim/report.hpp"
#include "fixtures/run_program.hpp"
#include "report_lines.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

test::ProgramRun sim(const std::string& args) {
  return test::runProgram(COLAV_SIM_EXE, args, true);
}

using test::deterministic;
using test::lines;
using test::summaryRows;
std::string readText(const fs::path& file) { return test::readText(file.string()); }

const fs::path kSuite = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

/// Three short scenarios of the suite with two values of l_sec: six runs, two summary rows.
std::string batchArgs() {
  std::string s = "batch ";
  for (const char* name : {"empty_room.yaml", "doorway.yaml", "goal_behind.yaml"}) {
    s += shellQuoted((kSuite / name).string()) + " ";
  }
  return s + "--set l_sec=0.04,0.06 --jobs 2 -q";
}

class Merge : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("colav_merge_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    whole_ = new test::ProgramRun(
        sim(batchArgs() + " --report " + shellQuoted((*dir_ / "whole.jsonl").string())));
    for (int i = 0; i < 3; ++i) {
      const fs::path part = *dir_ / ("part" + std::to_string(i) + ".jsonl");
      const auto r = sim(batchArgs() + " --shard " + std::to_string(i) + "/3 --report " +
                         shellQuoted(part.string()));
      ASSERT_EQ(r.exit_code, 0) << r.out;
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete whole_;
  }
  static fs::path part(int i) { return *dir_ / ("part" + std::to_string(i) + ".jsonl"); }
  static std::string q(const fs::path& p) { return shellQuoted(p.string()) + " "; }

  static fs::path* dir_;
  static test::ProgramRun* whole_;
};
fs::path* Merge::dir_ = nullptr;
test::ProgramRun* Merge::whole_ = nullptr;

TEST_F(Merge, ShardsMergeToTheWholeBatchsSummaryAndReport) {
  ASSERT_EQ(whole_->exit_code, 0) << whole_->out;
  const fs::path merged = *dir_ / "merged.jsonl";
  // Given in any order: the runs come back in the batch's order.
  const auto r = sim("merge " + q(part(2)) + q(part(0)) + q(part(1)) + "--report " + q(merged));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto rows = summaryRows(r.out);
  ASSERT_EQ(rows.size(), 3u) << r.out;  // the head line and one row per l_sec
  EXPECT_NE(rows[1].find("l_sec=0.04"), std::string::npos) << r.out;
  EXPECT_NE(rows[2].find("l_sec=0.06"), std::string::npos) << r.out;
  EXPECT_EQ(rows, summaryRows(whole_->out)) << r.out << "\n---\n" << whole_->out;
  EXPECT_NE(r.out.find("6 runs from 3 report(s)"), std::string::npos) << r.out;

  const auto got = lines(readText(merged));
  const auto want = lines(readText(*dir_ / "whole.jsonl"));
  ASSERT_EQ(got.size(), 6u);
  ASSERT_EQ(want.size(), 6u);
  // The unsharded batch writes its lines as runs finish; the merge in run order.
  std::vector<std::string> want_in_order(6);
  for (const auto& w : want) {
    want_in_order.at(nlohmann::json::parse(w)["run"].get<size_t>()) = deterministic(w);
  }
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(nlohmann::json::parse(got[i])["run"].get<size_t>(), i);
    EXPECT_EQ(deterministic(got[i]), want_in_order[i]);
  }
}

TEST_F(Merge, AShardGivenTwiceIsRefusedAsOverlapping) {
  const fs::path out = *dir_ / "kept.jsonl";
  std::ofstream(out) << "as it was\n";
  const auto r = sim("merge " + q(part(0)) + q(part(1)) + q(part(2)) + q(part(1)) +
                     "--report " + q(out));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("overlapping shards"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("part1.jsonl"), std::string::npos) << r.out;
  EXPECT_EQ(readText(out), "as it was\n");  // nothing written
  EXPECT_EQ(r.out.find("parameters"), std::string::npos) << r.out;  // no table either
}

TEST_F(Merge, AMissingShardIsNamed) {
  const auto r = sim("merge " + q(part(0)) + q(part(2)));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shard 1/3 is missing"), std::string::npos) << r.out;
}

TEST_F(Merge, AShardCutShortIsNamedWithItsMissingRun) {
  const fs::path cut = *dir_ / "cut.jsonl";
  const auto two = lines(readText(part(1)));
  ASSERT_EQ(two.size(), 2u);
  std::ofstream(cut) << two[0] << "\n";
  const std::string lost = std::to_string(nlohmann::json::parse(two[1])["run"].get<int>());
  const auto r = sim("merge " + q(part(0)) + q(cut) + q(part(2)));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shard 1/3 (" + cut.string() + ") lacks run " + lost + ":"),
            std::string::npos)
      << r.out;
}

TEST_F(Merge, ShardsOfAnotherSplitAreRefused) {
  const fs::path half = *dir_ / "half.jsonl";
  ASSERT_EQ(sim(batchArgs() + " --shard 0/2 --report " + q(half)).exit_code, 0);
  const auto r = sim("merge " + q(half) + q(part(1)) + q(part(2)));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not the shards of one batch"), std::string::npos) << r.out;
}

TEST_F(Merge, ALineThatIsNoBatchReportIsNamedByFileAndLine) {
  const fs::path bad = *dir_ / "bad.jsonl";
  std::ofstream(bad) << readText(part(1)) << "{\"scenario\": \"x\"}\n";
  const auto r = sim("merge " + q(part(0)) + q(bad) + q(part(2)));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(bad.string() + ":3: no run, runs, shard and shards"), std::string::npos)
      << r.out;
  std::ofstream(bad) << "not json\n";
  EXPECT_NE(sim("merge " + q(bad)).out.find(bad.string() + ":1: not a line of JSON"),
            std::string::npos);
}

TEST_F(Merge, AnUnshardedReportMergesToItself) {
  const auto r = sim("merge " + q(*dir_ / "whole.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(summaryRows(r.out), summaryRows(whole_->out));
}

TEST_F(Merge, EveryReportLineReadsBackToItself) {
  // Every field toJson writes is read back: a field added to the report and not to
  // runReportFromJson fails here (and would be lost by merge's summary).
  for (int i = 0; i < 3; ++i) {
    for (const auto& line : lines(readText(part(i)))) {
      auto report = runReportFromJson(line);
      ASSERT_TRUE(report) << report.error().message << ": " << line;
      nlohmann::ordered_json j = nlohmann::ordered_json::parse(line);
      for (const char* key : {"run", "runs", "shard", "shards"}) j.erase(key);
      EXPECT_EQ(toJson(report.value()), j.dump());
    }
  }
  EXPECT_FALSE(runReportFromJson("[1, 2]"));
  const auto no_outcome = runReportFromJson(R"({"scenario": "a"})");
  ASSERT_FALSE(no_outcome);
  EXPECT_NE(no_outcome.error().message.find("'outcome'"), std::string::npos)
      << no_outcome.error().message;
}

}  // namespace
}  // namespace colav::sim

namespace colav::sim {
namespace {

TEST(RunReportJson, ACollisionReadsBackWithItsContact) {
  RunReport r;
  r.scenario = "crash";
  r.file = "crash.yaml";
  r.outcome = RunOutcome::kCollision;
  r.collided = true;
  r.at_fault_collision = true;
  r.time_s = 3.25;
  r.min_clearance_m = 0.0;
  r.contact = Contact{3.25, 0.8, 2, false, true};
  r.contact_obstacle = "crash.yaml:12";
  r.reference_path_length_m = 7.5;
  r.swept = {"k_v=0.3"};
  r.message = "collided";
  const std::string line = toJson(r);
  auto back = runReportFromJson(line);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(toJson(back.value()), line);
  EXPECT_TRUE(back->at_fault_collision);
  ASSERT_TRUE(back->contact);
  EXPECT_DOUBLE_EQ(back->contact->robot_speed_mps, 0.8);
  r.min_clearance_m = std::numeric_limits<double>::infinity();  // written as null
  EXPECT_EQ(toJson(runReportFromJson(toJson(r)).value()), toJson(r));
}

}  // namespace
}  // namespace colav::sim
