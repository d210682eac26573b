// Nothing lost: a program's outputs reach their targets only at the end, whole, and only when
// the run succeeded; a failed run leaves every existing output byte for byte as it was; every
// write is checked (a full disk, /dev/full, is exit 2); devices and pipes are written directly.
// OutputTarget and OutputFile themselves, then colav-sim run, replan, export, params and batch,
// and the studio's --report and script.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "colav/sim/output_file.hpp"
#include "colav/sim/resources.hpp"
#include "fixtures/run_program.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

std::string doorway() { return resourceFile("scenarios/doorway.yaml").string(); }

/// A fresh folder for one test.
fs::path freshFolder(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("colav_outputs_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

/// Every file in `dir` with its contents.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    out[entry.path().filename().string()] = contents(entry.path());
  }
  return out;
}

/// Old outputs in `dir`: t.csv, r.json, x.mcap, c.csv, each with text of its own.
void oldOutputs(const fs::path& dir) {
  for (const char* name : {"t.csv", "r.json", "x.mcap", "c.csv"}) {
    write(dir / name, std::string("the old ") + name + "\n");
  }
}

test::ProgramRun sim(const std::string& args) {
  return test::runProgram(COLAV_SIM_EXE, args, true);
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(OutputTarget, WritesBesideTheTargetAndReplacesItOnlyOnCommit) {
  const fs::path dir = freshFolder("target");
  write(dir / "out.txt", "old");
  {
    auto target = OutputTarget::prepare(dir / "out.txt", "the output");
    ASSERT_TRUE(target.ok()) << target.error().message;
    EXPECT_EQ(target->writePath().parent_path(), dir);
    EXPECT_NE(target->writePath(), dir / "out.txt");
    write(target->writePath(), "new");
    EXPECT_EQ(contents(dir / "out.txt"), "old");
    ASSERT_TRUE(target->commit().ok());
  }
  EXPECT_EQ(contents(dir / "out.txt"), "new");
  EXPECT_EQ(snapshot(dir).size(), 1u) << "a temporary file was left behind";
  {
    auto target = OutputTarget::prepare(dir / "out.txt", "the output");
    ASSERT_TRUE(target.ok());
    write(target->writePath(), "never committed");
  }  // dropped: the target stays, the temporary file goes
  EXPECT_EQ(contents(dir / "out.txt"), "new");
  EXPECT_EQ(snapshot(dir).size(), 1u);
}

TEST(OutputTarget, ANewRecordingIsWrittenInPlaceAndAnOldOneReplacedAtTheEnd) {
  // A runner killed mid-drive leaves a new recording that reads (ColavRobot's test of it), and
  // never cuts an old one.
  const fs::path dir = freshFolder("in_place");
  const auto killed = OutputTarget::WhenKilled::kWhatWasWritten;
  {
    auto target = OutputTarget::prepare(dir / "new.mcap", "the recording", killed);
    ASSERT_TRUE(target.ok()) << target.error().message;
    EXPECT_EQ(target->writePath(), dir / "new.mcap");
  }  // dropped, as by a run that failed: what it wrote goes
  EXPECT_FALSE(fs::exists(dir / "new.mcap"));
  write(dir / "old.mcap", "old");
  {
    auto target = OutputTarget::prepare(dir / "old.mcap", "the recording", killed);
    ASSERT_TRUE(target.ok());
    EXPECT_NE(target->writePath(), dir / "old.mcap");
    write(target->writePath(), "new");
    EXPECT_EQ(contents(dir / "old.mcap"), "old");
    ASSERT_TRUE(target->commit().ok());
  }
  EXPECT_EQ(contents(dir / "old.mcap"), "new");
  EXPECT_EQ(snapshot(dir).size(), 1u);
}

TEST(OutputTarget, RefusesAnEmptyNameAFolderAndAMissingFolder) {
  const fs::path dir = freshFolder("refusals");
  auto empty = OutputTarget::prepare("", "the trace");
  ASSERT_FALSE(empty.ok());
  EXPECT_TRUE(has(empty.error().message, "the trace: an empty file name")) << empty.error().message;
  auto folder = OutputTarget::prepare(dir, "the report");
  ASSERT_FALSE(folder.ok());
  EXPECT_TRUE(has(folder.error().message, "it is a folder")) << folder.error().message;
  auto missing = OutputTarget::prepare(dir / "no" / "such" / "r.json", "the report");
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(has(missing.error().message, (dir / "no" / "such" / "r.json").string()))
      << missing.error().message;
}

TEST(OutputTarget, WritesDevicesDirectlyAndFollowsALink) {
  auto full = OutputTarget::prepare("/dev/full", "the report");
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(full->writePath(), fs::path("/dev/full"));  // never renamed over
  EXPECT_EQ(OutputTarget::prepare("/dev/stdout", "the report")->writePath(),
            fs::path("/dev/stdout"));
  const fs::path dir = freshFolder("link");
  write(dir / "real.txt", "old");
  fs::create_symlink(dir / "real.txt", dir / "link.txt");
  ASSERT_TRUE(writeOutput(dir / "link.txt", "new").ok());
  EXPECT_TRUE(fs::is_symlink(dir / "link.txt")) << "the link was replaced by a file";
  EXPECT_EQ(contents(dir / "real.txt"), "new");
}

TEST(OutputTarget, KeepsTheReplacedFilesPermissions) {
  const fs::path dir = freshFolder("permissions");
  write(dir / "out.txt", "old");
  fs::permissions(dir / "out.txt", fs::perms::owner_read | fs::perms::owner_write);
  ASSERT_TRUE(writeOutput(dir / "out.txt", "new").ok());
  EXPECT_EQ(fs::status(dir / "out.txt").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

TEST(OutputFile, AFullDiskIsAnErrorAndNothingIsReplaced) {
  EXPECT_FALSE(writeOutput("/dev/full", "a report\n", "the report").ok());
  const Status st = writeOutput("/dev/full", std::string(1 << 20, 'x'), "the report");
  ASSERT_FALSE(st.ok());
  EXPECT_TRUE(has(st.error().message, "/dev/full")) << st.error().message;
}

TEST(Outputs, AFailedRunLeavesEveryOutputAsItWas) {
  // A bad --record or --report path cut an existing --trace to its header.
  const fs::path dir = freshFolder("failed_run");
  const std::string s = shellQuoted(doorway());
  const std::string t = shellQuoted((dir / "t.csv").string());
  const std::string r = shellQuoted((dir / "r.json").string());
  const std::string x = shellQuoted((dir / "x.mcap").string());
  const std::string nowhere = shellQuoted((dir / "no" / "such" / "folder").string());
  oldOutputs(dir);
  const auto before = snapshot(dir);
  for (const std::string& args :
       {"run " + s + " -q --trace " + t + " --report " + r + " --record " + nowhere + "/x.mcap",
        "run " + s + " -q --trace " + t + " --record " + x + " --report " + nowhere + "/r.json",
        "run " + s + " -q --trace " + t + " --record " + x + " --report /dev/full",
        "run " + s + " -q --trace " + t + " --record " + x + " --report " + r + " --set l_sec=-1",
        "run " + s + " -q --trace " + t + " --report " + r + " --robot udp://127.0.0.1:1/x",
        "run " + s + " -q --trace " + t + " --report " + r + " --record " +
            shellQuoted(dir.string())}) {
    SCOPED_TRACE(args);
    const test::ProgramRun run = sim(args);
    EXPECT_EQ(run.exit_code, 2) << run.out;
    EXPECT_EQ(snapshot(dir), before) << run.out;
  }
}

TEST(Outputs, AFailedRunLeavesNoNewOutputBehind) {
  const fs::path dir = freshFolder("failed_new");
  const test::ProgramRun run = sim("run " + shellQuoted(doorway()) + " -q --record " +
                                   shellQuoted((dir / "x.mcap").string()) + " --trace " +
                                   shellQuoted((dir / "t.csv").string()) + " --report /dev/full");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_TRUE(snapshot(dir).empty()) << "left behind: " << snapshot(dir).begin()->first;
}

TEST(Outputs, ASuccessfulRunReplacesItsOutputsWholeAndLeavesNoTemporaryFile) {
  const fs::path dir = freshFolder("good_run");
  oldOutputs(dir);
  const test::ProgramRun run =
      sim("run " + shellQuoted(doorway()) + " -q --trace " + shellQuoted((dir / "t.csv").string()) +
          " --report " + shellQuoted((dir / "r.json").string()) + " --record " +
          shellQuoted((dir / "x.mcap").string()));
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const auto after = snapshot(dir);
  EXPECT_EQ(after.size(), 4u) << "a temporary file was left behind";
  EXPECT_TRUE(after.at("t.csv").starts_with("t,x,y,yaw,v,omega\n"));
  EXPECT_GT(after.at("t.csv").size(), 1000u);
  EXPECT_TRUE(after.at("r.json").starts_with("{\"scenario\":\"doorway\""));
  EXPECT_TRUE(after.at("x.mcap").starts_with("\x89MCAP0\r\n"));
}

TEST(Outputs, EveryWriteIsCheckedAFullDiskIsExitTwo) {
  // --trace /dev/full exited 0.
  const std::string s = shellQuoted(doorway());
  const fs::path dir = freshFolder("full");
  const fs::path recording = dir / "d.mcap";
  ASSERT_EQ(sim("run " + s + " -q --record " + shellQuoted(recording.string())).exit_code, 0);
  const std::string log = shellQuoted(recording.string());
  for (const std::string& args :
       {"run " + s + " -q --trace /dev/full", "run " + s + " -q --report /dev/full",
        "run " + s + " -q --record /dev/full", "replan " + log + " -q --csv /dev/full",
        "replan " + log + " -q --report /dev/full", "export " + log + " --csv /dev/full",
        std::string("params -o /dev/full"), std::string("params --reference -o /dev/full"),
        "batch " + s + " -q --no-progress --report /dev/full"}) {
    SCOPED_TRACE(args);
    const test::ProgramRun run = sim(args);
    EXPECT_EQ(run.exit_code, 2) << run.out;
    EXPECT_TRUE(has(run.out, "/dev/full")) << run.out;
  }
}

TEST(Outputs, ADeviceIsWrittenDirectly) {
  // /dev/stdout cannot be renamed over: written as it is, and the output arrives.
  const test::ProgramRun run = test::runProgram(
      COLAV_SIM_EXE, "run " + shellQuoted(doorway()) + " -q --report /dev/stdout", false);
  EXPECT_EQ(run.exit_code, 0) << run.out;
  EXPECT_TRUE(has(run.out, "\"scenario\":\"doorway\"")) << run.out;
}

TEST(Outputs, ABatchWritesANewReportAsItGoesAndReplacesAnOldOneAtTheEnd) {
  const fs::path dir = freshFolder("batch_report");
  const std::string s = shellQuoted(doorway());
  const fs::path report = dir / "runs.jsonl";
  const test::ProgramRun first =
      sim("batch " + s + " " + s + " -q --no-progress --report " + shellQuoted(report.string()));
  EXPECT_EQ(first.exit_code, 0) << first.out;
  const std::string lines = contents(report);
  EXPECT_EQ(std::count(lines.begin(), lines.end(), '\n'), 2) << lines;
  const test::ProgramRun second =
      sim("batch " + s + " -q --no-progress --report " + shellQuoted(report.string()));
  EXPECT_EQ(second.exit_code, 0) << second.out;
  const std::string text = contents(report);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(snapshot(dir).size(), 1u);
}

TEST(Outputs, FailedReplanAndBatchLeaveTheirOutputsAsTheyWere) {
  const fs::path dir = freshFolder("replan_batch");
  const std::string s = shellQuoted(doorway());
  const fs::path recording = dir / "d.mcap";
  ASSERT_EQ(sim("run " + s + " -q --record " + shellQuoted(recording.string())).exit_code, 0);
  oldOutputs(dir);
  const auto before = snapshot(dir);
  const std::string c = shellQuoted((dir / "c.csv").string());
  const std::string r = shellQuoted((dir / "r.json").string());
  const std::string log = shellQuoted(recording.string());
  for (const std::string& args :
       {"replan " + log + " -q --csv " + c + " --report /dev/full",
        "replan " + log + " -q --csv " + c + " --report " + shellQuoted(dir.string()),
        "replan " + log + " -q --csv " + c + " --report " + r + " --set k_v=nan",
        "batch " + s + " -q --no-progress --report " + r + " --set k_v=nan",
        "batch " + s + " -q --no-progress --report " + r + " --shard 3/2"}) {
    SCOPED_TRACE(args);
    const test::ProgramRun run = sim(args);
    EXPECT_EQ(run.exit_code, 2) << run.out;
    EXPECT_EQ(snapshot(dir), before) << run.out;
  }
}

#ifdef COLAV_STUDIO_EXE
TEST(Outputs, TheStudiosReportChecksEveryWrite) {
  // The script's `report /dev/full` exited 0.
  const fs::path dir = freshFolder("studio");
  setenv("QT_QPA_PLATFORM", "offscreen", 1);
  fs::create_directories(dir / "xdg");
  chmod((dir / "xdg").c_str(), 0700);
  setenv("XDG_RUNTIME_DIR", (dir / "xdg").c_str(), 1);
  write(dir / "full.txt", "run 0.3\nreport /dev/full\n");
  const test::ProgramRun script = test::runProgram(
      COLAV_STUDIO_EXE, "--no-record --quit --script " + shellQuoted((dir / "full.txt").string()),
      true);
  EXPECT_EQ(script.exit_code, 2) << script.out;
  EXPECT_TRUE(has(script.out, "full.txt:2:")) << script.out;
  const test::ProgramRun option = test::runProgram(
      COLAV_STUDIO_EXE, "--no-record --quit --run-for 0.3 --report /dev/full", true);
  EXPECT_EQ(option.exit_code, 2) << option.out;
  // A report it cannot write leaves an earlier screenshot as it was (it was replaced first).
  write(dir / "shot.png", "the old screenshot");
  const test::ProgramRun shot = test::runProgram(
      COLAV_STUDIO_EXE,
      "--no-record --quit --screenshot " + shellQuoted((dir / "shot.png").string()) +
          " --report /dev/full",
      true);
  EXPECT_EQ(shot.exit_code, 2) << shot.out;
  EXPECT_EQ(contents(dir / "shot.png"), "the old screenshot");
  // And a good one is put in place whole.
  write(dir / "good.txt", "run 0.3\nreport " + (dir / "r.json").string() + "\n");
  const test::ProgramRun good = test::runProgram(
      COLAV_STUDIO_EXE, "--no-record --quit --script " + shellQuoted((dir / "good.txt").string()),
      true);
  EXPECT_EQ(good.exit_code, 0) << good.out;
  EXPECT_TRUE(contents(dir / "r.json").starts_with("{\"scenario\":")) << contents(dir / "r.json");
}
#endif

}  // namespace
}  // namespace colav::sim
