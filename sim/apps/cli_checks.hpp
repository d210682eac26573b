#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <limits>
#include <string>

namespace colav::sim {

/// The largest robot id on the link (a 32-bit field of its header).
inline constexpr long long kMaxRobotId = std::numeric_limits<std::uint32_t>::max();
/// The most runs `colav-sim batch --jobs` runs at once: more threads than this on one machine
/// only wait for each other.
inline constexpr long long kMaxJobs = 1024;

/// A number in [min, max]. CLI11's own Range lets NaN through (every comparison with NaN is
/// false), so a robot's --watchdog nan was taken and its watchdog never fired; this one refuses
/// NaN and infinity, and says what it wanted in words: "--watchdog: nan is not a number (seconds
/// in [0.02, 5] wanted)".
[[nodiscard]] CLI::Validator finiteIn(double min, double max, const std::string& unit = {});

/// A whole number in [min, max] ("--jobs: -1 is not in [0, 1024]").
[[nodiscard]] CLI::Validator wholeIn(long long min, long long max);

/// A robot's address, udp://HOST:PORT, read as the programs read it (sim::parseUdpUrl), with
/// what is wrong said in words: a path after the port is no wrong port.
[[nodiscard]] CLI::Validator udpAddress();

/// Whether `option` takes a number (CLI11's FLOAT, INT or UINT).
[[nodiscard]] bool takesNumber(const CLI::Option& option);

/// Gives every option of `app` and of its subcommands that takes a value the checks every
/// option of every colav program has, so that none can miss them: one that takes a number
/// refuses NaN, infinity and text that is no number; every one refuses an empty value (an empty
/// --report, --trace or --shard did nothing and said nothing). Call it once every option is
/// added; the test of the programs' numbers (tests/io/cli_numbers_test.cpp) walks the same
/// options.
void checkEveryOption(CLI::App& app);

}  // namespace colav::sim
