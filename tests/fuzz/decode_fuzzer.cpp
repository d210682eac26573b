// libFuzzer target: any bytes into the link's decoder and both ends' receivers. Nothing may
// crash or read out of bounds (ASan, UBSan), and whatever decodes must encode back to the same
// bytes. Built with clang in tests/fuzz/fuzzers; seeded with valid datagrams from link_corpus.
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include <zlib.h>

#include "colav/link/endpoint.hpp"
#include "colav/link/operator_link.hpp"
#include "colav/link/protocol.hpp"
#include "colav/link/robot_link.hpp"

namespace {

const colav::link::Key& fuzzKey() {
  static const colav::link::Key k{std::vector<std::uint8_t>(32, 0x5a)};  // link_corpus's key
  return k;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace colav::link;
  const std::span<const std::uint8_t> in(data, size);
  for (const Key* key : {static_cast<const Key*>(nullptr), &fuzzKey()}) {
    const Decoded d = decode(in, key);
    if (d.error != DecodeError::kNone) continue;
    // What decodes re-encodes to the very same bytes (the trailer's kind kept).
    const auto again = encode(d.message, d.authenticated ? key : nullptr);
    if (again.size() != size || !std::equal(again.begin(), again.end(), data)) std::abort();
  }
  // Both ends, open and keyed, as the handshake meets them (robot session 13, operators 11 and
  // 12, as in link_corpus); a clock slow enough that the seeds' stamps stay fresh for a while.
  static OperatorLink op(1, std::nullopt, 11);
  static OperatorLink keyed_op(1, fuzzKey(), 12);
  static RobotLink robot(
      RobotLinkConfig{}, [](std::uint64_t, std::span<const std::uint8_t>) {}, 13);
  static RobotLink keyed_robot(
      [] {
        RobotLinkConfig c;
        c.key = fuzzKey();
        return c;
      }(),
      [](std::uint64_t, std::span<const std::uint8_t>) {}, 13);
  static double t = 0.0;
  t += 1e-5;
  const auto toAll = [&](std::span<const std::uint8_t> bytes, bool keyed) {
    (keyed ? keyed_op : op).receive(bytes, t);
    (void)(keyed ? keyed_robot : robot).receive(bytes, 1 + (size % 3), t);
  };
  toAll(in, false);
  toAll(in, true);
  // The same bytes with their length and CRC made right, so the mutations reach the payloads'
  // field checks rather than stopping at the checksum; and signed again, so that they reach the
  // keyed ends' handshake and rules.
  if (size >= kHeaderBytes + kCrcBytes && size <= kMaxDatagramBytes) {
    std::vector<std::uint8_t> fixed(data, data + size);
    const std::size_t length = size - kHeaderBytes - kCrcBytes;
    fixed[6] &= static_cast<std::uint8_t>(~kFlagAuthenticated);
    fixed[32] = static_cast<std::uint8_t>(length);
    fixed[33] = static_cast<std::uint8_t>(length >> 8);
    const auto c =
        static_cast<std::uint32_t>(crc32(0, fixed.data(), static_cast<uInt>(size - kCrcBytes)));
    for (std::size_t i = 0; i < 4; ++i)
      fixed[size - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
    const Decoded d = decode(fixed, nullptr);
    if (d.error == DecodeError::kNone) {
      const auto again = encode(d.message, nullptr);
      if (again != fixed) std::abort();
      toAll(fixed, false);
      const auto signed_ = encode(d.message, &fuzzKey());
      if (!signed_.empty()) toAll(signed_, true);
    }
  }
  for (RobotLink* r : {&robot, &keyed_robot}) (void)r->control({}, t, 0.01);
  for (OperatorLink* o : {&op, &keyed_op}) {
    (void)o->takeScan();
    (void)o->status(t);
    if (o->heartbeatDue()) (void)o->heartbeat(t);
  }
  return 0;
}
