// Every program's numbers: NaN, infinity and -infinity given to any option that takes a number
// are refused with exit 2 and a message naming the option and the value. The options are the
// programs' own: walked in CLI11 where the command line is a library (colav-sim and each
// subcommand, colav-robot), read from --help where it is not (colav-studio, colav-bench), so a
// numeric option added tomorrow is tried too. Then every parameter's --set, empty values, and
// the other command-line refusals of issue 20, each on a minimal input.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "colav/core/params.hpp"
#include "colav/sim/resources.hpp"
#include "colav_sim_cli.hpp"
#include "fixtures/run_program.hpp"
#include "fixtures/text_lines.hpp"
#include "robot_cli.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;
using test::shellQuoted;

/// What no option that takes a number may take. 1e999 reads as infinity.
const std::vector<std::string> kNotFinite = {"nan", "inf", "-inf", "NaN", "-nan", "infinity",
                                             "1e999"};

std::string doorway() { return resourceFile("scenarios/doorway.yaml").string(); }

/// A folder of this test's own for files it writes.
fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("colav_cli_numbers_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

#ifdef COLAV_STUDIO_EXE
/// Offscreen Qt for the studio, which makes its QApplication before reading its command line.
void offscreenQt() {
  static const bool once = [] {
    setenv("QT_QPA_PLATFORM", "offscreen", 1);
    const fs::path xdg = scratch() / "xdg";
    fs::create_directories(xdg);
    chmod(xdg.c_str(), 0700);
    setenv("XDG_RUNTIME_DIR", xdg.c_str(), 1);
    return true;
  }();
  (void)once;
}
#endif

/// Runs `program args` with stderr merged, under a time limit: an option that was not refused
/// would start a robot that serves until stopped.
test::ProgramRun run(const std::string& program, const std::string& args) {
  return test::runProgram("timeout", "60 " + shellQuoted(program) + " " + args, true);
}

/// One numeric option of one program or subcommand, and the arguments the command line needs
/// besides it.
struct NumberOption {
  std::string label;    ///< "colav-robot", "colav-sim batch"
  std::string program;  ///< the executable
  std::string before;   ///< the subcommand and the required arguments, shell-quoted
  std::string option;   ///< "--watchdog"
};

/// A valid value for a required argument, so that only the tried option is wrong; nothing for
/// one this test does not know (a new required argument of a program with numbers fails the
/// test until it is added here).
std::optional<std::string> requiredValue(const std::string& name) {
  if (name == "scenario" || name == "scenarios") return shellQuoted(doorway());
  if (name == "--port") return "0";
  if (name == "--vary") return "k_v=0.1:1";  // colav-sim tune
  if (name == "family") return "dynabarn";    // colav-sim generate
  if (name == "--seed") return "1";
  if (name == "--out") return shellQuoted((scratch() / "required_out").string());
  if (name == "--csv") return shellQuoted((scratch() / "required.csv").string());
  return std::nullopt;
}

/// The numeric options of `app` (and its subcommands), with what each needs besides.
void collect(CLI::App& app, const std::string& label, const std::string& program,
             const std::string& subcommand, std::vector<NumberOption>& out) {
  std::vector<const CLI::Option*> required;
  std::vector<const CLI::Option*> numbers;
  for (const CLI::Option* option : app.get_options()) {
    if (option->get_required()) required.push_back(option);
    if (option->get_items_expected_max() != 0 && takesNumber(*option)) numbers.push_back(option);
  }
  for (const CLI::Option* number : numbers) {
    std::string before = subcommand;
    for (const CLI::Option* r : required) {
      if (r == number) continue;
      const std::string name = r->get_name();
      const std::optional<std::string> value = requiredValue(name);
      if (!value) {
        ADD_FAILURE() << label << ": no valid value known for its required " << name
                      << " (add one to requiredValue)";
        continue;
      }
      before += " " + (r->nonpositional() ? name + " " : std::string()) + *value;
    }
    out.push_back({label, program, before, number->get_name()});
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    collect(*sub, label + " " + sub->get_name(), program, subcommand + " " + sub->get_name(), out);
  }
}

/// The options a --help lists with a number type (CLI11's "  --run-for FLOAT:in [0, 3600]") or
/// a number placeholder (colav-bench's "  --benchmark_repetitions=N").
std::vector<std::string> numberOptionsInHelp(const std::string& help) {
  static const std::regex cli11(R"(^  (?:-\w,)?(--[\w-]+) (FLOAT|INT|UINT)\b.*)");
  static const std::regex placeholder(R"(^  (--\w+)=(SECONDS|N)\b.*)");
  std::vector<std::string> out;
  for (const std::string& line : test::lines(help)) {
    std::smatch m;
    if (std::regex_match(line, m, cli11) || std::regex_match(line, m, placeholder)) {
      out.push_back(m[1]);
    }
  }
  return out;
}

std::vector<NumberOption> allNumberOptions() {
  std::vector<NumberOption> out;
  auto sim = makeColavSimCli();
  collect(sim->app, "colav-sim", COLAV_SIM_EXE, "", out);
  CLI::App robot_app;
  RobotCliOptions robot_options;
  addRobotOptions(robot_app, robot_options);
  collect(robot_app, "colav-robot", COLAV_ROBOT_EXE, "", out);
#ifdef COLAV_STUDIO_EXE
  offscreenQt();
  for (const std::string& option : numberOptionsInHelp(run(COLAV_STUDIO_EXE, "--help").out)) {
    out.push_back({"colav-studio", COLAV_STUDIO_EXE, "--no-record --quit", option});
  }
#endif
#ifdef COLAV_BENCH_EXE
  // A filter that matches nothing: a number let through runs no benchmark and exits 1.
  for (const std::string& option : numberOptionsInHelp(run(COLAV_BENCH_EXE, "--help").out)) {
    out.push_back({"colav-bench", COLAV_BENCH_EXE, "--benchmark_filter=NO_SUCH_BENCHMARK", option});
  }
#endif
  return out;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

bool found(const std::vector<NumberOption>& options, const std::string& label,
           const std::string& option) {
  for (const NumberOption& o : options) {
    if (o.label == label && o.option == option) return true;
  }
  return false;
}

TEST(CliNumbers, TheWalkFindsTheKnownNumericOptions) {
  const std::vector<NumberOption> options = allNumberOptions();
  for (const char* option : {"--port", "--robot-id", "--watchdog", "--control-timeout"}) {
    EXPECT_TRUE(found(options, "colav-robot", option)) << option;
  }
  EXPECT_TRUE(found(options, "colav-sim batch", "--jobs"));
  EXPECT_TRUE(found(options, "colav-sim run", "--robot-id"));
#ifdef COLAV_STUDIO_EXE
  for (const char* option : {"--run-for", "--record-cap", "--robot-id"}) {
    EXPECT_TRUE(found(options, "colav-studio", option)) << option;
  }
#endif
#ifdef COLAV_BENCH_EXE
  EXPECT_TRUE(found(options, "colav-bench", "--benchmark_min_time"));
  EXPECT_TRUE(found(options, "colav-bench", "--benchmark_repetitions"));
#endif
}

TEST(CliNumbers, EveryNumericOptionOfEveryProgramRefusesNanAndInfinity) {
  for (const NumberOption& o : allNumberOptions()) {
    for (const std::string& value : kNotFinite) {
      // "--opt=value" always; "--opt value" too where the program's parser takes that form.
      std::vector<std::string> forms{o.option + "=" + shellQuoted(value)};
      if (o.label != "colav-bench") forms.push_back(o.option + " " + shellQuoted(value));
      for (const std::string& form : forms) {
        SCOPED_TRACE(o.label + " " + o.before + " " + form);
        const test::ProgramRun r = run(o.program, o.before + " " + form);
        EXPECT_EQ(r.exit_code, 2) << r.out;
        EXPECT_TRUE(has(r.out, o.option)) << "the message does not name the option:\n" << r.out;
        EXPECT_TRUE(has(r.out, value)) << "the message does not name the value:\n" << r.out;
      }
    }
  }
}

TEST(CliNumbers, EveryParameterRefusesNanAndInfinityFromSet) {
  int tried = 0;
  for (const core::ParamSpec& spec : core::parameterTable()) {
    if (spec.kind != core::ParamKind::kReal && spec.kind != core::ParamKind::kInt) continue;
    for (const std::string& value : {std::string("nan"), std::string("inf"), std::string("-inf")}) {
      const std::string set = std::string(spec.name) + "=" + value;
      SCOPED_TRACE("--set " + set);
      const test::ProgramRun r = run(COLAV_SIM_EXE, "params --set " + shellQuoted(set));
      EXPECT_EQ(r.exit_code, 2) << r.out;
      EXPECT_TRUE(has(r.out, "'" + std::string(spec.name) + "'")) << r.out;
      EXPECT_TRUE(has(r.out, value + " is not a finite number")) << r.out;
      ++tried;
    }
  }
  EXPECT_GT(tried, 30);
  // The sectors' bounds too, and every program that takes --set.
  EXPECT_EQ(run(COLAV_SIM_EXE, "params --set blind_sectors=nan:10").exit_code, 2);
  EXPECT_EQ(run(COLAV_SIM_EXE, "params --set blind_sectors=0:inf").exit_code, 2);
  const std::string s = shellQuoted(doorway());
  for (const std::string& args : {"run " + s, "batch " + s, "demo --scenario " + s}) {
    SCOPED_TRACE(args);
    const test::ProgramRun r = run(COLAV_SIM_EXE, args + " --set k_v=nan");
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_TRUE(has(r.out, "'k_v'") && has(r.out, "nan")) << r.out;
  }
#ifdef COLAV_STUDIO_EXE
  offscreenQt();
  const test::ProgramRun r = run(COLAV_STUDIO_EXE, "--no-record --quit --set k_v=inf");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "'k_v'") && has(r.out, "inf")) << r.out;
#endif
}

TEST(CliNumbers, TheRobotsWatchdogNanIsRefusedNotServed) {
  // The safety hole of issue 20: accepted, the watchdog never fired.
  const test::ProgramRun r =
      run(COLAV_ROBOT_EXE, shellQuoted(doorway()) + " --port 0 --watchdog nan");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_FALSE(has(r.out, "port ")) << "it served:\n" << r.out;
  EXPECT_TRUE(has(r.out, "--watchdog: nan is not a number")) << r.out;
}

TEST(CliNumbers, ANegativeJobsCountSaysSoReadably) {
  const test::ProgramRun r = run(COLAV_SIM_EXE, "batch " + shellQuoted(doorway()) + " --jobs -1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "--jobs: -1 is out of range")) << r.out;
  // It printed the largest double in full: 309 digits.
  EXPECT_LT(r.out.size(), 200u) << r.out;
}

TEST(CliNumbers, EveryOptionThatTakesAValueRefusesAnEmptyOne) {
  // Empty --report, --trace, --record and --shard did nothing and said nothing.
  std::vector<std::pair<std::string, std::string>> tried;  // (program + before, option)
  auto sim = makeColavSimCli();
  for (CLI::App* sub : sim->app.get_subcommands([](CLI::App*) { return true; })) {
    std::string before = sub->get_name();
    bool known = true;
    for (const CLI::Option* option : sub->get_options()) {
      if (!option->get_required()) continue;
      const std::optional<std::string> value = requiredValue(option->get_name());
      known = known && value.has_value();
      if (value) {
        before += " " + (option->nonpositional() ? option->get_name() + " " : "") + *value;
      }
    }
    if (!known) continue;  // pathfind, replan, export: their required files are tried elsewhere
    for (const CLI::Option* option : sub->get_options()) {
      const bool flag = option->get_items_expected_max() == 0;
      if (flag || !option->nonpositional() || option->get_required()) continue;
      const std::string name = option->get_name();
      SCOPED_TRACE("colav-sim " + before + " " + name + " ''");
      const test::ProgramRun r = run(COLAV_SIM_EXE, before + " " + name + " ''");
      EXPECT_EQ(r.exit_code, 2) << r.out;
      // Ours says "an empty value"; an existing file's check, which comes first, "File does not
      // exist": both name the option.
      EXPECT_TRUE(has(r.out, name + ": ")) << r.out;
      tried.emplace_back(before, name);
    }
  }
  const auto tried_option = [&](const std::string& sub, const std::string& name) {
    for (const auto& [before, option] : tried) {
      if (before.starts_with(sub) && option == name) return true;
    }
    return false;
  };
  EXPECT_TRUE(tried_option("run", "--report"));
  EXPECT_TRUE(tried_option("run", "--trace"));
  EXPECT_TRUE(tried_option("run", "--record"));
  EXPECT_TRUE(tried_option("batch", "--shard"));
  EXPECT_TRUE(tried_option("batch", "--report"));
#ifdef COLAV_STUDIO_EXE
  offscreenQt();
  for (const char* option : {"--report", "--screenshot", "--record-dir", "--scenario"}) {
    const test::ProgramRun r = run(COLAV_STUDIO_EXE, std::string("--quit ") + option + " ''");
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.out;
    EXPECT_TRUE(has(r.out, std::string(option) + ":")) << r.out;
  }
#endif
}

TEST(CliNumbers, AShardIsTwoWholeNumbersThatFitAnInt) {
  const std::string batch = "batch " + shellQuoted(doorway()) + " --shard ";
  for (const char* shard : {"99999999999/4", "1/99999999999", "0/nan", "nan/2", "0.5/2", "1/2x",
                            "2/2", "-1/2"}) {
    const test::ProgramRun r = run(COLAV_SIM_EXE, batch + shard);
    EXPECT_EQ(r.exit_code, 2) << shard << ": " << r.out;
    EXPECT_TRUE(has(r.out, std::string("--shard '") + shard + "'")) << r.out;
  }
}

TEST(CliNumbers, SweepsAreCountedBeforeTheyAreMade) {
  // Six sweeps of 30 values: 729 million parameter sets, 3.7 GB before the first run.
  std::string values;
  for (int i = 1; i <= 30; ++i) values += (i > 1 ? "," : "") + std::to_string(0.01 * i);
  std::string args = "batch " + shellQuoted(doorway());
  for (const char* name : {"l_sec", "k_v", "reaction_time", "k_shift", "margin", "eps_max"}) {
    args += " --set " + std::string(name) + "=" + values;
  }
  const test::ProgramRun r = run(COLAV_SIM_EXE, args);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "more than 10000 parameter sets")) << r.out;
}

TEST(CliNumbers, ABlindSectorFromTwoToOneIsRefusedByParametersAsByScenarios) {
  // --set took [2, 1] while a scenario refused it: both refuse it now, in the same words.
  const test::ProgramRun set = run(COLAV_SIM_EXE, "params --set blind_sectors=2:1");
  EXPECT_EQ(set.exit_code, 2) << set.out;
  EXPECT_TRUE(has(set.out, "expected from < to")) << set.out;
  const fs::path params = scratch() / "sectors.yaml";
  std::ofstream(params) << "k_v: 1.0\nblind_sectors: [[2, 1]]\n";
  const test::ProgramRun file =
      run(COLAV_SIM_EXE, "params --params " + shellQuoted(params.string()));
  EXPECT_EQ(file.exit_code, 2) << file.out;
  EXPECT_TRUE(has(file.out, params.string() + ":2")) << file.out;
  EXPECT_TRUE(has(file.out, "expected from < to")) << file.out;
  // (A scenario's blind_sectors_deg: [[2, 1]] is refused with the same words: scenario_test.cpp.)
  // And a sector the right way round is taken by both.
  EXPECT_EQ(run(COLAV_SIM_EXE, "params --set blind_sectors=170:190").exit_code, 0);
}

TEST(CliNumbers, ABlindSectorWiderThanATurnIsRefusedByParametersAndScenarios) {
  // The planner reads angles modulo a turn: [0, 400] would have been a 40-degree sector.
  const test::ProgramRun set = run(COLAV_SIM_EXE, "params --set blind_sectors=0:400");
  EXPECT_EQ(set.exit_code, 2) << set.out;
  EXPECT_TRUE(has(set.out, "at most 360 degrees")) << set.out;
  std::ifstream in(resourceFile("scenarios/blind_sectors.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string sectors = "blind_sectors_deg: [[-100, -80], [80, 100]]";
  ASSERT_NE(text.find(sectors), std::string::npos);
  text.replace(text.find(sectors), sectors.size(), "blind_sectors_deg: [[0, 400]]");
  const fs::path scenario = scratch() / "wide_sector.yaml";
  std::ofstream(scenario) << text;
  const test::ProgramRun file = run(COLAV_SIM_EXE, "run " + shellQuoted(scenario.string()) + " -q");
  EXPECT_EQ(file.exit_code, 2) << file.out;
  EXPECT_TRUE(has(file.out, "wide_sector.yaml:41")) << file.out;
  EXPECT_TRUE(has(file.out, "at most 360 degrees")) << file.out;
  // A whole turn is still a sector.
  EXPECT_EQ(run(COLAV_SIM_EXE, "params --set blind_sectors=-180:180").exit_code, 0);
}

TEST(CliNumbers, AnAddressWithAPathSaysWhatIsWrong) {
  const test::ProgramRun r = run(COLAV_SIM_EXE, "run " + shellQuoted(doorway()) +
                                                    " --robot udp://127.0.0.1:5600/path");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "'/path' after the port")) << r.out;
  EXPECT_FALSE(has(r.out, "port must be")) << "the port is not what is wrong:\n" << r.out;
#ifdef COLAV_STUDIO_EXE
  offscreenQt();
  const test::ProgramRun studio =
      run(COLAV_STUDIO_EXE, "--no-record --quit --robot udp://127.0.0.1:5600/path");
  EXPECT_EQ(studio.exit_code, 2) << studio.out;
  EXPECT_TRUE(has(studio.out, "'/path' after the port")) << studio.out;
#endif
}

TEST(CliNumbers, AParameterFileThatLoosensTheRobotsLimitIsNamedWithItsLine) {
  // It blamed the scenario, with no line.
  const fs::path params = scratch() / "fast.yaml";
  std::ofstream(params) << "# faster than the robot\nk_v: 1.0\nmax_v: 4\n";
  const test::ProgramRun r = run(COLAV_SIM_EXE, "run " + shellQuoted(doorway()) + " --params " +
                                                    shellQuoted(params.string()));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, params.string() + ":3:1: max_v: parameter 'max_v'")) << r.out;
  // A --set that does it is named itself.
  const test::ProgramRun set =
      run(COLAV_SIM_EXE, "run " + shellQuoted(doorway()) + " --set max_v=4");
  EXPECT_EQ(set.exit_code, 2) << set.out;
  EXPECT_TRUE(has(set.out, "--set max_v=4: parameter 'max_v'")) << set.out;
}

#ifdef COLAV_STUDIO_EXE
TEST(CliNumbers, TheStudiosRecordingFolderMustBeAFolder) {
  // A file there recorded nothing and said nothing.
  offscreenQt();
  const fs::path file = scratch() / "not_a_folder";
  std::ofstream(file) << "x";
  const test::ProgramRun r =
      run(COLAV_STUDIO_EXE, "--quit --record-dir " + shellQuoted(file.string()));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(has(r.out, "is not a folder")) << r.out;
}
#endif

}  // namespace
}  // namespace colav::sim
