#include "cli_checks.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string_view>

#include "colav/sim/transport.hpp"

namespace colav::sim {
namespace {

/// `text` read as CLI11 reads a double (strtold over the whole text, then narrowed: 1e400 is
/// infinity), or nothing when it is no number.
std::optional<double> readReal(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const long double v = std::strtold(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return static_cast<double>(v);
}

/// `text` as a whole number in base 10, or nothing.
std::optional<long long> readWhole(const std::string& text) {
  long long v = 0;
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, v);
  if (error != std::errc{} || end != last || first == last) return std::nullopt;
  return v;
}

/// The shortest text that reads back as `v` (0.02, not 0.020000).
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// Why `text` is no finite number; empty when it is one.
std::string notFinite(const std::string& text, const std::optional<double>& v) {
  if (!v || std::isnan(*v)) return text + " is not a number";
  if (!std::isfinite(*v)) return text + " is not a finite number";
  return {};
}

}  // namespace

CLI::Validator finiteIn(double min, double max, const std::string& unit) {
  const std::string range = "[" + shortest(min) + ", " + shortest(max) + "]";
  const std::string wanted = (unit.empty() ? "a number" : unit) + " in " + range;
  return CLI::Validator(
      [min, max, wanted](std::string& text) -> std::string {
        const std::optional<double> v = readReal(text);
        if (std::string why = notFinite(text, v); !why.empty()) {
          return why + " (" + wanted + " wanted)";
        }
        if (*v < min || *v > max) return text + " is out of range (" + wanted + " wanted)";
        return {};
      },
      "in " + range);
}

CLI::Validator wholeIn(long long min, long long max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        const std::optional<long long> v = readWhole(text);
        if (!v) return text + " is not a whole number (one in " + range + " wanted)";
        if (*v < min || *v > max) return text + " is out of range (one in " + range + " wanted)";
        return {};
      },
      "in " + range);
}

CLI::Validator udpAddress() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        constexpr std::string_view kScheme = "udp://";
        if (text.starts_with(kScheme)) {
          // The port's digits end at the first '/', '?' or '#': what follows is a URL's path,
          // query or fragment, which a UDP address has none of.
          const size_t host_end = text[kScheme.size()] == '[' ? text.find(']') : kScheme.size();
          const size_t extra = text.find_first_of("/?#", host_end == std::string::npos
                                                             ? kScheme.size()
                                                             : host_end);
          if (extra != std::string::npos) {
            return "'" + text + "' has '" + text.substr(extra) +
                   "' after the port; a robot's address is udp://HOST:PORT and nothing more";
          }
        }
        const auto address = parseUdpUrl(text);
        return address ? std::string() : address.error().message;
      },
      "udp://HOST:PORT");
}

bool takesNumber(const CLI::Option& option) {
  const std::string type = option.get_type_name();
  const std::string base = type.substr(0, type.find(':'));
  return base == "FLOAT" || base == "INT" || base == "UINT";
}

void checkEveryOption(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_items_expected_max() == 0) continue;  // a flag: no value
    if (takesNumber(*option)) {
      const std::string type = option->get_type_name();
      const bool whole = !type.starts_with("FLOAT");
      option->check(CLI::Validator(
          [whole](std::string& text) -> std::string {
            if (whole) {
              if (!readWhole(text)) return text + " is not a whole number";
              return {};
            }
            return notFinite(text, readReal(text));
          },
          ""));
    } else {
      option->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return text.empty() ? "an empty value (a name or a value is wanted)" : "";
          },
          ""));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) checkEveryOption(*sub);
}

}  // namespace colav::sim
