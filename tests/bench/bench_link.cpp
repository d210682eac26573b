// BM_Link/<what>/<trailer>: the robot link's codec on a 720-beam scan (two segments) and a
// velocity command, with a CRC-32 trailer and with an HMAC-SHA256 tag: what a robot's CPU pays
// per scan and per command, and what authentication adds.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "bench_registry.hpp"
#include "colav/link/endpoint.hpp"
#include "colav/link/protocol.hpp"
#include "colav/link/robot_link.hpp"

namespace colav::bench {
namespace {

std::vector<double> ranges720() {
  std::vector<double> r(720);
  for (size_t i = 0; i < r.size(); ++i) r[i] = 2.0 + std::sin(0.01 * static_cast<double>(i));
  return r;
}

void sendScan(benchmark::State& state, bool keyed) {
  link::RobotLinkConfig cfg;
  if (keyed) cfg.key = link::Key{std::vector<std::uint8_t>(32, 7)};
  // No operator has been heard, so nothing goes out: this is the conversion and encoding alone.
  link::RobotLink robot(cfg, [](std::uint64_t, std::span<const std::uint8_t>) {});
  const auto ranges = ranges720();
  link::RobotScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2 * M_PI / 720;
  scan.range_max = 10.0;
  scan.ranges_m = ranges;
  for (auto _ : state) {
    scan.stamp_s += 0.1;
    robot.publishScan(scan);
  }
}

void decodeScan(benchmark::State& state, bool keyed) {
  const link::Key key{std::vector<std::uint8_t>(32, 7)};
  link::Endpoint sender(1, keyed ? std::optional<link::Key>(key) : std::nullopt);
  link::ScanSegment proto;
  proto.angle_min = -M_PI;
  proto.angle_increment = 2 * M_PI / 720;
  proto.range_max = 10.0;
  std::vector<std::uint16_t> mm(720, 2000);
  const auto segments = link::splitScan(proto, mm);
  std::vector<std::vector<std::uint8_t>> wire;
  for (const auto& s : segments) wire.push_back(sender.make(s, 1));
  std::size_t ok = 0;
  for (auto _ : state) {
    link::ScanAssembler assembler;
    std::optional<link::AssembledScan> whole;
    for (const auto& d : wire) {
      const link::Decoded dec = link::decode(d, keyed ? &key : nullptr);
      if (dec.error == link::DecodeError::kNone) {
        whole = assembler.add(std::get<link::ScanSegment>(dec.message.payload));
      }
    }
    ok += whole.has_value();
    benchmark::DoNotOptimize(whole);
  }
  if (ok != static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("a scan did not decode");
  state.counters["bytes"] = static_cast<double>(wire[0].size() + wire[1].size());
}

void commandRoundTrip(benchmark::State& state, bool keyed) {
  const link::Key key{std::vector<std::uint8_t>(32, 7)};
  const std::optional<link::Key> k = keyed ? std::optional<link::Key>(key) : std::nullopt;
  link::Endpoint op(1, k), robot(1, k);
  std::uint64_t t = 0;
  for (auto _ : state) {
    const auto d = op.make(link::VelocityCommand{0.5, 0.0, 0.2, link::kCmdDeadman, 1}, ++t);
    auto got = robot.accept(d);
    benchmark::DoNotOptimize(got);
  }
}

}  // namespace

void registerLinkBenchmarks() {
  for (const bool keyed : {false, true}) {
    const std::string trailer = keyed ? "hmac" : "crc";
    benchmark::RegisterBenchmark(("BM_Link/publish_scan720/" + trailer).c_str(),
                                 [keyed](benchmark::State& s) { sendScan(s, keyed); });
    benchmark::RegisterBenchmark(("BM_Link/decode_scan720/" + trailer).c_str(),
                                 [keyed](benchmark::State& s) { decodeScan(s, keyed); });
    benchmark::RegisterBenchmark(("BM_Link/command_make_accept/" + trailer).c_str(),
                                 [keyed](benchmark::State& s) { commandRoundTrip(s, keyed); })
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace colav::bench
