// Every program's --help (colav-sim and each subcommand, colav-robot, colav-studio, colav-bench):
// it exits 0, states the exit status, gives examples that name real files, and describes every
// option; the options are walked in CLI11 itself where the program's command line is a library.
// The usage errors the help promises exit 2. And the checked-in parameter reference is current.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "colav_sim_cli.hpp"
#include "fixtures/run_program.hpp"
#include "fixtures/shared_data.hpp"
#include "fixtures/text_lines.hpp"
#include "robot_cli.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;

/// One program or subcommand and how to ask for its help.
struct HelpCase {
  std::string label;    ///< as in a test message: "colav-sim run"
  std::string program;  ///< the executable
  std::string args;     ///< before --help: the subcommand, if any
};

std::vector<HelpCase> helpCases() {
  std::vector<HelpCase> out{{"colav-sim", COLAV_SIM_EXE, ""}};
  for (const char* sub : {"pathfind", "demo", "run", "batch", "replan", "export", "params",
                          "generate"}) {
    out.push_back({std::string("colav-sim ") + sub, COLAV_SIM_EXE, sub});
  }
  out.push_back({"colav-robot", COLAV_ROBOT_EXE, ""});
#ifdef COLAV_STUDIO_EXE
  out.push_back({"colav-studio", COLAV_STUDIO_EXE, ""});
#endif
#ifdef COLAV_BENCH_EXE
  out.push_back({"colav-bench", COLAV_BENCH_EXE, ""});
#endif
  return out;
}

/// Offscreen Qt for the studio (it makes its QApplication before reading the command line).
void offscreenQt() {
  static const bool once = [] {
    setenv("QT_QPA_PLATFORM", "offscreen", 1);
    const fs::path xdg = fs::temp_directory_path() / ("colav_help_xdg_" + std::to_string(getuid()));
    fs::create_directories(xdg);
    chmod(xdg.c_str(), 0700);
    setenv("XDG_RUNTIME_DIR", xdg.c_str(), 1);
    return true;
  }();
  (void)once;
}

test::ProgramRun help(const HelpCase& c) {
  offscreenQt();
  return test::runProgram(c.program, c.args + " --help", false);
}

using test::lines;

/// The entries of a help text's option sections ("Options:", "Positionals:", "Google
/// Benchmark's options, ...:") that have no description. The layout is CLI11's: an entry starts
/// two spaces in; its description starts at column 30, on the same line or the next.
std::vector<std::string> undescribedEntries(const std::string& text) {
  constexpr size_t kColumn = 30;
  const std::vector<std::string> ls = lines(text);
  std::vector<std::string> bad;
  bool in_options = false;
  for (size_t i = 0; i < ls.size(); ++i) {
    const std::string& l = ls[i];
    if (l.empty()) {
      in_options = false;
      continue;
    }
    if (l[0] != ' ' && l.back() == ':') {
      in_options = l.find("ptions") != std::string::npos || l.starts_with("Positionals");
      continue;
    }
    if (!in_options || !l.starts_with("  ") || l[2] == ' ') continue;
    const bool same_line = l.size() > kColumn && l[kColumn - 1] == ' ' &&
                           l.find_first_not_of(' ', kColumn) != std::string::npos;
    const bool next_line = i + 1 < ls.size() && ls[i + 1].starts_with(std::string(kColumn, ' ')) &&
                           ls[i + 1].find_first_not_of(' ') == kColumn;
    if (!same_line && !next_line) bad.push_back(l);
  }
  return bad;
}

/// The example command lines: the rest of an "Example:" line, or the indented lines after
/// "Examples:".
std::vector<std::string> examples(const std::string& text) {
  const std::vector<std::string> ls = lines(text);
  std::vector<std::string> out;
  for (size_t i = 0; i < ls.size(); ++i) {
    if (ls[i].starts_with("Example: ")) out.push_back(ls[i].substr(9));
    if (ls[i] == "Examples:") {
      for (size_t j = i + 1; j < ls.size() && ls[j].starts_with("  "); ++j) {
        out.push_back(ls[j].substr(2));
      }
    }
  }
  return out;
}

/// The text after "Exit status:", to the end of its line.
std::string exitStatus(const std::string& text) {
  const size_t at = text.find("Exit status:");
  if (at == std::string::npos) return {};
  return text.substr(at, text.find('\n', at) - at);
}

TEST(ProgramHelp, EveryProgramAndSubcommandExitsZeroWithExitStatusExamplesAndDescribedOptions) {
  for (const HelpCase& c : helpCases()) {
    SCOPED_TRACE(c.label);
    const test::ProgramRun run = help(c);
    EXPECT_EQ(run.exit_code, 0) << run.out;
    EXPECT_NE(run.out.find("Usage: "), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("-h,--help"), std::string::npos) << run.out;
    const std::string status = exitStatus(run.out);
    ASSERT_FALSE(status.empty()) << "no \"Exit status:\" in\n" << run.out;
    EXPECT_NE(status.find(" 0"), std::string::npos) << status;
    EXPECT_NE(status.find(" 2"), std::string::npos) << "bad input's code is missing: " << status;
    const std::vector<std::string> ex = examples(run.out);
    ASSERT_FALSE(ex.empty()) << "no \"Example:\" or \"Examples:\" in\n" << run.out;
    bool invokes_itself = false;
    for (const std::string& e : ex) {
      invokes_itself = invokes_itself || e.find(c.label + " ") != std::string::npos || e == c.label;
    }
    EXPECT_TRUE(invokes_itself) << "no example runs " << c.label << ":\n" << run.out;
    for (const std::string& entry : undescribedEntries(run.out)) {
      ADD_FAILURE() << "an option without a description: '" << entry << "'";
    }
  }
}

TEST(ProgramHelp, FilesNamedInTheExamplesExist) {
  int checked = 0;
  for (const HelpCase& c : helpCases()) {
    for (const std::string& e : examples(help(c).out)) {
      std::istringstream words(e);
      std::string w;
      while (words >> w) {
        if (w.front() != '/' || w.find('*') != std::string::npos || w.starts_with("/dev/")) {
          continue;
        }
        ++checked;
        EXPECT_TRUE(fs::exists(w)) << c.label << ": the example names " << w << ": " << e;
      }
    }
  }
  EXPECT_GT(checked, 5);  // the scenario examples give the resources' real paths
}

// The checker itself: it must catch an option without a description, on either layout.
TEST(ProgramHelp, TheCheckerFindsAnUndescribedOption) {
  CLI::App app{"test"};
  std::string a, b;
  app.add_option("--described", a, "Says what it does");
  app.add_option("--bare", b);
  app.add_option("--a-very-long-option-name-indeed", b);
  const std::vector<std::string> bad = undescribedEntries(app.help());
  ASSERT_EQ(bad.size(), 2u) << app.help();
  EXPECT_NE(bad[0].find("--bare"), std::string::npos);
  EXPECT_NE(bad[1].find("--a-very-long"), std::string::npos);
  EXPECT_TRUE(examples("Example: x y\n").size() == 1);
  EXPECT_TRUE(examples("Examples:\n  x\n  y\nmore\n").size() == 2);
}

/// Every option of `app` and of its subcommands has a description and shows in its help, and
/// every (sub)command has a description and a footer with the exit status and an example.
void expectEverythingDescribed(const CLI::App& app, const std::string& label) {
  SCOPED_TRACE(label);
  EXPECT_FALSE(app.get_description().empty());
  const std::string footer = app.get_footer();
  EXPECT_NE(footer.find("Exit status:"), std::string::npos) << footer;
  EXPECT_NE(footer.find("Example"), std::string::npos) << footer;
  const std::string text = app.help();
  int options = 0;
  for (const CLI::Option* opt : app.get_options()) {
    ++options;
    EXPECT_FALSE(opt->get_description().empty()) << opt->get_name();
    EXPECT_NE(text.find(opt->get_name()), std::string::npos) << opt->get_name() << " not in\n"
                                                             << text;
  }
  EXPECT_GE(options, 2);  // --help and at least one of its own
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    expectEverythingDescribed(*sub, label + " " + sub->get_name());
  }
}

TEST(ProgramHelp, EveryCli11OptionOfColavSimAndColavRobotIsDescribed) {
  const auto cli = makeColavSimCli();
  EXPECT_EQ(cli->app.get_subcommands([](const CLI::App*) { return true; }).size(), 10u);
  expectEverythingDescribed(cli->app, "colav-sim");

  CLI::App robot;
  RobotCliOptions options;
  addRobotOptions(robot, options);
  expectEverythingDescribed(robot, "colav-robot");
  for (const char* key : {"scenario", "--port", "--key", "--robot-id", "--watchdog",
                          "--control-timeout", "--log", "--version"}) {
    EXPECT_NO_THROW((void)robot.get_option(key)) << key;
  }
}

#ifdef COLAV_STUDIO_EXE
TEST(ProgramHelp, TheStudioListsItsKeyOptions) {
  const std::string out = help({"colav-studio", COLAV_STUDIO_EXE, ""}).out;
  for (const char* key : {"--scenario", "--params", "--set", "--script", "--run-for",
                          "--screenshot", "--report", "--quit", "--record-dir", "--no-record",
                          "--record-cap", "--robot", "--key", "--robot-id", "--version"}) {
    EXPECT_NE(out.find(std::string("  ") + key), std::string::npos) << key << " not in\n" << out;
  }
}

TEST(ProgramHelp, TheStudioListsEveryScriptCommandItKnows) {
  // An unknown command makes the studio name every command its reader dispatches (from the one
  // table it runs them from); --help gives each its own line, with its arguments.
  offscreenQt();
  const fs::path script =
      fs::temp_directory_path() / ("colav_help_script_" + std::to_string(getpid()) + ".txt");
  std::ofstream(script) << "no_such_command\n";
  const test::ProgramRun bad = test::runProgram(
      COLAV_STUDIO_EXE, "--no-record --quit --script " + test::shellQuoted(script.string()), true);
  fs::remove(script);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  const size_t from = bad.out.find("(expected ");
  const size_t to = bad.out.find(')', from);
  ASSERT_NE(from, std::string::npos) << bad.out;
  ASSERT_NE(to, std::string::npos) << bad.out;
  std::string known = bad.out.substr(from + 10, to - from - 10);
  for (char& c : known) c = c == ',' ? ' ' : c;
  std::istringstream words(known);
  const std::vector<std::string> help_lines =
      lines(help({"colav-studio", COLAV_STUDIO_EXE, ""}).out);
  int commands = 0;
  for (std::string w; words >> w;) {
    if (w == "or") continue;
    ++commands;
    const bool listed = std::any_of(
        help_lines.begin(), help_lines.end(),
        [&](const std::string& l) { return l == "  " + w || l.starts_with("  " + w + " "); });
    EXPECT_TRUE(listed) << "the script command '" << w
                        << "' has no line of its own in colav-studio --help";
  }
  EXPECT_GE(commands, 17) << known;
}
#endif

#ifdef COLAV_BENCH_EXE
TEST(ProgramHelp, TheBenchListsItsOwnOptionsAndGoogleBenchmarksFlags) {
  const std::string out = help({"colav-bench", COLAV_BENCH_EXE, ""}).out;
  for (const char* key :
       {"--data DIR", "--version", "--benchmark_filter=", "--benchmark_list_tests=",
        "--benchmark_min_time=", "--benchmark_repetitions=", "--benchmark_format=",
        "--benchmark_out=", "--benchmark_out_format=", "--benchmark_counters_tabular=", "BM_Cycle",
        "BM_Stage", "BM_CarmenLog", "BM_AStar", "BM_Link", "BM_Sim", "BM_Gui"}) {
    EXPECT_NE(out.find(key), std::string::npos) << key << " not in\n" << out;
  }
  // Every flag it lists as passed through, Google Benchmark takes.
  for (const std::string& l : lines(out)) {
    if (!l.starts_with("  --benchmark_")) continue;
    const std::string flag = l.substr(2, l.find('=') - 2);
    if (flag == "--benchmark_format" || flag == "--benchmark_out_format" ||
        flag == "--benchmark_out" || flag == "--benchmark_filter") {
      continue;  // need a value of their own; the exit-code test covers format and filter
    }
    const std::string value = flag == "--benchmark_context"     ? "k=v"
                              : flag == "--benchmark_time_unit" ? "ms"
                              : flag == "--benchmark_color"     ? "auto"
                                                                : "1";
    const test::ProgramRun r = test::runProgram(
        COLAV_BENCH_EXE,
        flag + "=" + value + " --benchmark_list_tests=true --benchmark_filter=BM_Link/decode",
        true);
    EXPECT_EQ(r.exit_code, 0) << flag << ": " << r.out;
  }
}
#endif

TEST(ProgramHelp, UsageErrorsExitTwoAsTheHelpSays) {
  const auto code = [](const std::string& program, const std::string& args) {
    offscreenQt();
    return test::runProgram(program, args, false).exit_code;
  };
  EXPECT_EQ(code(COLAV_SIM_EXE, ""), 2);  // no subcommand
  EXPECT_EQ(code(COLAV_SIM_EXE, "fly"), 2);
  EXPECT_EQ(code(COLAV_SIM_EXE, "run --no-such-option x.yaml"), 2);
  EXPECT_EQ(code(COLAV_SIM_EXE, "run /no/such/scenario.yaml"), 2);
  EXPECT_EQ(code(COLAV_SIM_EXE, "params --reference --set l_sec=0.1"), 2);
  EXPECT_EQ(code(COLAV_SIM_EXE, "params --output /no/such/folder/p.yaml"), 2);
  EXPECT_EQ(code(COLAV_SIM_EXE, "--version"), 0);
  EXPECT_EQ(code(COLAV_ROBOT_EXE, ""), 2);  // no scenario, no port
  EXPECT_EQ(code(COLAV_ROBOT_EXE, "--port 70000 x.yaml"), 2);
  EXPECT_EQ(code(COLAV_ROBOT_EXE, "--version"), 0);
#ifdef COLAV_STUDIO_EXE
  EXPECT_EQ(code(COLAV_STUDIO_EXE, "--no-such-option"), 2);
  EXPECT_EQ(code(COLAV_STUDIO_EXE, "--scenario /no/such/scenario.yaml --quit"), 2);
#endif
#ifdef COLAV_BENCH_EXE
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--no-such-option"), 2);
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--data /no/such/folder"), 2);
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--data"), 2);
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--benchmark_format=xml"), 2);
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--benchmark_filter=NoSuchBenchmark"), 1);
  EXPECT_EQ(code(COLAV_BENCH_EXE, "--version"), 0);
#endif
}

#ifdef COLAV_BENCH_EXE
// The installed colav-bench finds the shared data by --data or $COLAV_SHARED_DIR; without it the
// benchmarks that need it say which folder they looked in, and the others still run.
TEST(ColavBench, FindsTheDataByDataOrTheEnvironmentAndNamesTheFolderWhenMissing) {
  const fs::path empty =
      fs::temp_directory_path() / ("colav_bench_nodata_" + std::to_string(getpid()));
  fs::create_directories(empty);
  struct RemoveAtEnd {
    fs::path path;
    ~RemoveAtEnd() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } remove_at_end{empty};
  const std::string filter =
      " --benchmark_filter='BM_AStar/colav/arena|BM_Link/decode_scan720/crc'"
      " --benchmark_min_time=0.01";
  const std::string env = "COLAV_SHARED_DIR=" + test::shellQuoted(empty.string()) + " ";

  const test::ProgramRun missing = test::runProgram("env", env + COLAV_BENCH_EXE + filter, true);
  EXPECT_EQ(missing.exit_code, 0) << missing.out;
  EXPECT_NE(missing.out.find((empty / "benchmarks").string()), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("$COLAV_SHARED_DIR"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("ERROR OCCURRED"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("--data DIR"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("BM_Link/decode_scan720/crc"), std::string::npos) << missing.out;

  // --data wins over the environment.
  COLAV_REQUIRE_SHARED_DATA(benchmarks);
  const std::string shared = benchmarks.parent_path().string();
  const test::ProgramRun found = test::runProgram(
      "env", env + COLAV_BENCH_EXE + " --data " + test::shellQuoted(shared) + filter, true);
  EXPECT_EQ(found.exit_code, 0) << found.out;
  EXPECT_EQ(found.out.find("ERROR OCCURRED"), std::string::npos) << found.out;
  EXPECT_NE(found.out.find("BM_AStar/colav/arena"), std::string::npos) << found.out;
}
#endif

// resources/guide/parameters.md is generated: it must be what colav-sim prints now.
TEST(ParamReference, TheCheckedInFileIsWhatColavSimPrintsNow) {
  const fs::path file = fs::path(COLAV_SOURCE_DIR) / "resources" / "guide" / "parameters.md";
  std::ifstream in(file, std::ios::binary);
  ASSERT_TRUE(in) << file << " is missing: run `cmake --build build --target param-reference`";
  const std::string checked_in((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
  const test::ProgramRun now = test::runProgram(COLAV_SIM_EXE, "params --reference", false);
  ASSERT_EQ(now.exit_code, 0);
  if (checked_in == now.out) return;
  const std::vector<std::string> a = lines(checked_in), b = lines(now.out);
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  FAIL() << file << " is stale (the parameter table changed): run "
         << "`cmake --build build --target param-reference` and commit the file.\n"
         << "First difference, line " << i + 1
         << ":\n  checked in: " << (i < a.size() ? a[i] : "(end of file)")
         << "\n  generated:  " << (i < b.size() ? b[i] : "(end of file)");
}

}  // namespace
}  // namespace colav::sim
