// Writes the fuzzer's seed corpus: one valid datagram of every message type, with a CRC and with
// an HMAC tag (the fuzzer's key), and a scan split in segments. Usage: link_corpus DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "colav/link/endpoint.hpp"
#include "colav/link/protocol.hpp"

int main(int argc, char** argv) {
  using namespace colav::link;
  if (argc != 2) {
    std::fprintf(stderr, "usage: link_corpus DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  const Key key{std::vector<std::uint8_t>(32, 0x5a)};
  ScanSegment proto;
  proto.angle_min = -3.14159;
  proto.angle_increment = 0.00873;
  proto.range_max = 10.0;
  std::vector<std::uint16_t> ranges(720);
  for (std::size_t i = 0; i < ranges.size(); ++i)
    ranges[i] = static_cast<std::uint16_t>(500 + 7 * i);
  ranges[3] = kRangeNoReturn;
  ranges[4] = kRangeInvalid;
  std::vector<Payload> payloads = {
      // The handshake, between robot session 13 and the fuzzer's operators 11 and 12: a robot's
      // challenge and whole heartbeat answering them, and an operator's echo of the robot.
      Heartbeat{
          Role::kRobot, RobotState::kIdle, kCapSimulated, {2, 0, 3, 2, 4}, 300, 0, 11, 1000000, 0},
      Heartbeat{Role::kRobot, RobotState::kIdle, kCapKeyed, {}, 0, 0, 12, 1000000, kBeatChallenge},
      Heartbeat{Role::kOperator, RobotState::kIdle, 0, {}, 0, 0, 13, 2000000, 0},
      Heartbeat{Role::kOperator, RobotState::kIdle, 0, {}, 0, 0, 0, 0, 0},
      VelocityCommand{0.5, 0.0, 0.3, kCmdDeadman, 13},
      VelocityCommand{0, 0, 0, kCmdReleaseControl, 13},
      EmergencyStop{0},
      EmergencyRelease{13, 1},
      Odometry{1, 2, 0.5, 0.4, 0, 0.1, 0.4, 0, 0.1, RobotState::kDriven, kOdoClamped, 7, 99, 11,
               250, 1, 11},
      Notice{NoticeCode::kControlHeld, 11},
      Notice{NoticeCode::kStale, 0}};
  for (const auto& s : splitScan(proto, ranges)) payloads.push_back(s);
  int n = 0;
  for (const bool keyed : {false, true}) {
    Endpoint e(1, keyed ? std::optional<Key>(key) : std::nullopt, 13);
    for (const Payload& p : payloads) {
      const auto bytes = e.make(p, 1000000u * static_cast<unsigned>(n + 1));
      if (bytes.empty()) {
        std::fprintf(stderr, "link_corpus: payload %zu does not encode\n", p.index());
        return 1;
      }
      std::ofstream(dir / ("seed_" + std::to_string(n++)), std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()),
                 static_cast<std::streamsize>(bytes.size()));
    }
  }
  // An anonymous refusal (session 0).
  const auto refusal = Endpoint::refusal(NoticeCode::kUnsignedRefused, 1);
  std::ofstream(dir / ("seed_" + std::to_string(n++)), std::ios::binary)
      .write(reinterpret_cast<const char*>(refusal.data()),
             static_cast<std::streamsize>(refusal.size()));
  std::printf("link_corpus: %d datagrams in %s\n", n, dir.c_str());
  return 0;
}
