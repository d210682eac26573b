// The robot link's codec, its filter (staleness, replays, keys) and the robot side's safety rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <zlib.h>

#include "colav/link/endpoint.hpp"
#include "colav/link/operator_link.hpp"
#include "colav/link/protocol.hpp"
#include "colav/link/robot_guard.hpp"
#include "colav/link/robot_link.hpp"

namespace colav::link {
namespace {

Key key(const char* text) { return Key{std::vector<std::uint8_t>(text, text + std::strlen(text))}; }

Message message(Payload p, std::uint32_t seq = 1) {
  Message m;
  m.header.robot_id = 7;
  m.header.session = 0x1122334455667788ull;
  m.header.sequence = seq;
  m.header.stamp_ns = 123456789;
  m.payload = std::move(p);
  return m;
}

ScanSegment segment(std::size_t beams) {
  ScanSegment s;
  s.scan_id = 9;
  s.segments = 1;
  s.scan_stamp_ns = 42;
  s.x = 1.5;
  s.theta = -0.25;
  s.angle_min = -M_PI;
  s.angle_increment = 2 * M_PI / static_cast<double>(beams);
  s.range_max = 10.0;
  s.beam_count = static_cast<std::uint16_t>(beams);
  for (std::size_t i = 0; i < beams; ++i) s.ranges_mm.push_back(static_cast<std::uint16_t>(i * 13));
  return s;
}

TEST(Protocol, HeaderIsLittleEndianFieldByField) {
  const auto bytes = encode(message(EmergencyStop{5}, 0x01020304), nullptr);
  ASSERT_EQ(bytes.size(), kHeaderBytes + 8 + kCrcBytes);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "COLV");
  EXPECT_EQ(bytes[4], kVersion);
  EXPECT_EQ(bytes[5], static_cast<std::uint8_t>(MessageType::kEmergencyStop));
  EXPECT_EQ(bytes[8], 7);                                        // robot id, low byte first
  EXPECT_EQ(bytes[12], 0x88);                                    // session, low byte first
  EXPECT_EQ(bytes[19], 0x11);
  EXPECT_EQ(bytes[20], 0x04);                                    // sequence
  EXPECT_EQ(bytes[23], 0x01);
  EXPECT_EQ(bytes[32], 8);                                       // payload length
  EXPECT_EQ(bytes[36], 5);                                       // the stop's robot session
}

TEST(Protocol, EveryMessageRoundTripsWithCrcAndWithTag) {
  const Key k = key("a sixteen+ byte secret");
  Odometry o;
  o.x = 1.25;
  o.y = -3.5;
  o.theta = 0.75;
  o.applied_v = 0.5;
  o.state = RobotState::kDriven;
  o.flags = kOdoClamped;
  o.echo_sequence = 77;
  o.echo_stamp_ns = 999;
  o.clearance_mm = 345;
  Heartbeat hb{Role::kRobot, RobotState::kWatchdogStop, kCapSimulated, {2, 0, 3, 2, 4}, 300, 55};
  const std::vector<Payload> all = {hb,
                                    VelocityCommand{0.5, -0.25, 1.0, kCmdDeadman, 99},
                                    EmergencyStop{3},
                                    EmergencyRelease{4},
                                    o,
                                    segment(500),
                                    Notice{NoticeCode::kControlHeld, 12}};
  for (const Key* with : {static_cast<const Key*>(nullptr), &k}) {
    for (const Payload& p : all) {
      const auto bytes = encode(message(p), with);
      ASSERT_FALSE(bytes.empty()) << p.index();
      EXPECT_LE(bytes.size(), kMaxDatagramBytes);
      const Decoded d = decode(bytes, with);
      ASSERT_EQ(d.error, DecodeError::kNone) << p.index() << ": " << toString(d.error);
      EXPECT_EQ(d.authenticated, with != nullptr);
      EXPECT_EQ(d.message.payload.index(), p.index());
      EXPECT_EQ(encode(d.message, with), bytes) << "decoding loses nothing: " << p.index();
    }
  }
  const Decoded d = decode(encode(message(o), nullptr), nullptr);
  const auto& back = std::get<Odometry>(d.message.payload);
  EXPECT_EQ(back.x, 1.25);  // poses travel as doubles
  EXPECT_EQ(back.echo_sequence, 77u);
  EXPECT_EQ(back.clearance_mm, 345);
}

TEST(Protocol, ScansSplitIntoSegmentsThatFitAndReassembleInAnyOrder) {
  ScanSegment proto = segment(1);
  std::vector<std::uint16_t> ranges(1440);
  for (std::size_t i = 0; i < ranges.size(); ++i) ranges[i] = static_cast<std::uint16_t>(i);
  const auto parts = splitScan(proto, ranges);
  ASSERT_EQ(parts.size(), 3u);
  const Key k = key("another secret key!");
  std::vector<std::vector<std::uint8_t>> wire;
  for (const auto& s : parts) {
    auto bytes = encode(message(s), &k);
    ASSERT_FALSE(bytes.empty());
    EXPECT_LE(bytes.size(), kMaxDatagramBytes);
    wire.push_back(bytes);
  }
  ScanAssembler a;
  std::optional<AssembledScan> whole;
  for (const int i : {2, 0, 1}) {
    EXPECT_FALSE(whole.has_value());
    whole = a.add(std::get<ScanSegment>(decode(wire[static_cast<size_t>(i)], &k).message.payload));
  }
  ASSERT_TRUE(whole.has_value());
  EXPECT_EQ(whole->ranges_mm, ranges);
  // A repeat of a delivered scan's segment delivers nothing again.
  EXPECT_FALSE(a.add(parts[1]).has_value());
  // A scan with a segment missing is dropped once a newer one completes, never given in part.
  auto next = parts;
  for (auto& s : next) s.scan_id = 11;
  EXPECT_FALSE(a.add(next[0]).has_value());
  auto newer = parts;
  for (auto& s : newer) s.scan_id = 12;
  EXPECT_FALSE(a.add(newer[0]).has_value());
  EXPECT_FALSE(a.add(newer[1]).has_value());
  EXPECT_TRUE(a.add(newer[2]).has_value());
  EXPECT_EQ(a.incomplete(), 1u);
  EXPECT_FALSE(a.add(next[1]).has_value());  // too late
}

TEST(Protocol, RangesKeepMillimetresAndTheirReservedValues) {
  EXPECT_EQ(rangeToMm(1.2344, 10), 1234);
  EXPECT_EQ(rangeToMm(std::nan(""), 10), kRangeInvalid);
  EXPECT_EQ(rangeToMm(-1, 10), kRangeInvalid);
  EXPECT_EQ(rangeToMm(INFINITY, 10), kRangeNoReturn);
  EXPECT_EQ(rangeToMm(10.5, 10), kRangeNoReturn);
  EXPECT_EQ(rangeToMm(65.533, 100), kRangeMaxMm);
  EXPECT_EQ(rangeToMm(70, 100), kRangeNoReturn);
  EXPECT_TRUE(std::isnan(rangeFromMm(kRangeInvalid)));
  EXPECT_TRUE(std::isinf(rangeFromMm(kRangeNoReturn)));
  EXPECT_DOUBLE_EQ(rangeFromMm(1234), 1.234);
}

TEST(Protocol, BadDatagramsAreRefusedWithTheirReason) {
  auto good = encode(message(VelocityCommand{1, 0, 0, kCmdDeadman, 1}), nullptr);
  EXPECT_EQ(decode(std::span(good).first(20), nullptr).error, DecodeError::kTooShort);
  auto flipped = good;
  flipped[40] ^= 0x10;
  EXPECT_EQ(decode(flipped, nullptr).error, DecodeError::kBadChecksum);
  auto magic = good;
  magic[0] = 'X';
  EXPECT_EQ(decode(magic, nullptr).error, DecodeError::kBadMagic);
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode(longer, nullptr).error, DecodeError::kBadLength);
  // A NaN is never sent, and one that arrives (with a valid checksum) is malformed.
  EXPECT_TRUE(encode(message(VelocityCommand{NAN, 0, 0, 0, 1}), nullptr).empty());
  Message m = message(VelocityCommand{1, 0, 0, 0, 1});
  auto bytes = encode(m, nullptr);
  ASSERT_GE(bytes.size(), kHeaderBytes + 4 + kCrcBytes);  // before it is written into
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bytes[kHeaderBytes], &nan, 4);  // this machine is little-endian too
  // The checksum off (erase, not resize: under ASan GCC 12 sees resize's growing branch with
  // size() - 4 wrapped round, -Wstringop-overflow, whatever the assertion above says).
  bytes.erase(bytes.end() - kCrcBytes, bytes.end());
  const std::uint32_t c =
      static_cast<std::uint32_t>(crc32(0, bytes.data(), static_cast<unsigned>(bytes.size())));
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(c >> (8 * i)));
  EXPECT_EQ(decode(bytes, nullptr).error, DecodeError::kMalformed);
  // A keyed datagram cannot be checked without the key, so it is not trusted.
  const Key k = key("0123456789abcdef");
  EXPECT_EQ(decode(encode(m, &k), nullptr).error, DecodeError::kBadTag);
  const Key wrong = key("0123456789abcdeF");
  EXPECT_EQ(decode(encode(m, &k), &wrong).error, DecodeError::kBadTag);
}

TEST(Endpoint, IgnoresAndCountsOtherRobotsStaleAndDuplicatedDatagrams) {
  Endpoint sender(7, std::nullopt), receiver(7, std::nullopt), other(8, std::nullopt);
  const auto a = sender.make(Heartbeat{}, 1), b = sender.make(Heartbeat{}, 2);
  EXPECT_TRUE(receiver.accept(b).has_value());
  EXPECT_FALSE(receiver.accept(a).has_value());  // older than b: stale
  EXPECT_FALSE(receiver.accept(b).has_value());  // a duplicate
  EXPECT_FALSE(receiver.accept(other.make(Heartbeat{}, 3)).has_value());
  // Sequences are per type: a first command after many heartbeats is new.
  EXPECT_TRUE(receiver.accept(sender.make(VelocityCommand{}, 4)).has_value());
  const LinkCounters& c = receiver.counters();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.stale, 2u);
  EXPECT_EQ(c.wrong_robot, 1u);
}

TEST(Endpoint, WithAKeyNoForgedTamperedOrReplayedDatagramIsAccepted) {
  const Key k = key("the robot's pre-shared key");
  Endpoint op(7, k), robot(7, k), attacker(7, key("a guess at the robot's key"));
  Endpoint unkeyed(7, std::nullopt);
  std::mt19937_64 rng(2026);
  std::vector<std::vector<std::uint8_t>> genuine;
  for (int i = 0; i < 2000; ++i) {
    genuine.push_back(op.make(VelocityCommand{0.5, 0, 0.1, kCmdDeadman, 1}, 1000 + i));
    ASSERT_TRUE(robot.accept(genuine.back()).has_value());
  }
  const std::uint64_t accepted_before = robot.counters().accepted;
  int tries = 0;
  for (int i = 0; i < 5000; ++i, ++tries) {  // replayed, in any order
    EXPECT_FALSE(robot.accept(genuine[rng() % genuine.size()]).has_value());
  }
  for (int i = 0; i < 5000; ++i, ++tries) {  // tampered: one bit anywhere, or a new sequence
    auto t = genuine[rng() % genuine.size()];
    if (i % 2 == 0) {
      t[rng() % t.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    } else {
      const std::uint32_t seq = 100000 + static_cast<std::uint32_t>(i);
      for (int b = 0; b < 4; ++b)
        t[20 + static_cast<size_t>(b)] = static_cast<std::uint8_t>(seq >> (8 * b));
    }
    EXPECT_FALSE(robot.accept(t).has_value());
  }
  for (int i = 0; i < 5000; ++i, ++tries) {  // forged: the wrong key, no key, random tags
    std::vector<std::uint8_t> f;
    if (i % 3 == 0) f = attacker.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);
    if (i % 3 == 1) f = unkeyed.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);
    if (i % 3 == 2) {
      f = op.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);  // a fresh one, its tag replaced
      for (size_t b = f.size() - kTagBytes; b < f.size(); ++b)
        f[b] = static_cast<std::uint8_t>(rng());
    }
    EXPECT_FALSE(robot.accept(f).has_value());
  }
  EXPECT_EQ(tries, 15000);
  EXPECT_EQ(robot.counters().accepted, accepted_before);
  // Stopping is always allowed: an unsigned emergency stop is obeyed, an unsigned release never.
  EXPECT_TRUE(robot.accept(unkeyed.make(EmergencyStop{0}, 6)).has_value());
  EXPECT_FALSE(robot.accept(unkeyed.make(EmergencyRelease{0}, 7)).has_value());
  EXPECT_TRUE(robot.accept(op.make(EmergencyRelease{0}, 8)).has_value());
}

TEST(Endpoint, AFloodOfUnsignedStopsCannotMakeOldSignedDatagramsNewAgain) {
  const Key k = key("the robot's pre-shared key");
  Endpoint op(7, k), robot(7, k);
  std::vector<std::vector<std::uint8_t>> captured;
  for (int i = 0; i < 50; ++i) {
    captured.push_back(op.make(VelocityCommand{1.0, 0, 0, kCmdDeadman, 1}, 1000 + i));
    captured.push_back(op.make(EmergencyRelease{1}, 2000 + i));
    ASSERT_TRUE(robot.accept(captured[captured.size() - 2]).has_value());
    ASSERT_TRUE(robot.accept(captured.back()).has_value());
  }
  // Unsigned stops from ever new sessions, more than the robot remembers: all obeyed...
  for (std::uint64_t s = 1; s <= 3 * Endpoint::kRememberedSessions; ++s) {
    Endpoint forger(7, std::nullopt, 0x100000 + s);
    ASSERT_TRUE(robot.accept(forger.make(EmergencyStop{0}, 5)).has_value());
  }
  // ... and none of them made the real operator's session forgotten: its replays stay stale.
  for (const auto& d : captured) EXPECT_FALSE(robot.accept(d).has_value());
  EXPECT_EQ(robot.counters().stale, captured.size());
}

GuardConfig guardConfig() {
  GuardConfig g;
  g.limits = {1.5, 0.0, 2.0, 1.0, 3.0};
  g.watchdog_s = 0.3;
  g.control_timeout_s = 1.0;
  return g;
}

TEST(RobotGuard, WhenCommandsStopTheRobotIsAtRestWithinWatchdogPlusBrakingTime) {
  RobotGuard g(guardConfig());
  const double dt = 0.01;
  double t = 0.0;
  for (; t < 3.0; t += dt) {
    ASSERT_EQ(g.command(1, {1.5, 0, 1.0}, true, false, t), RobotGuard::Verdict::kAccepted);
    g.update(t, dt);
  }
  EXPECT_NEAR(g.applied().v, 1.5, 1e-9);
  const double last = t - dt;
  // Braking from 1.5 m/s at 1 m/s^2 takes 1.5 s; the turn stops sooner.
  const double at_rest_by = last + 0.3 + 1.5 + 2 * dt;
  while (t < at_rest_by + 1.0) {
    const Twist a = g.update(t, dt);
    if (t < last + 0.3 - 1e-9) {
      EXPECT_NEAR(a.v, 1.5, 1e-9) << "before the watchdog fires";
    }
    if (t >= at_rest_by) {
      EXPECT_TRUE(a.isZero()) << t;
    }
    t += dt;
  }
  EXPECT_EQ(g.state(), RobotState::kWatchdogStop);
}

TEST(RobotGuard, ClampsToTheLimitsAndRampsWithinTheAccelerations) {
  RobotGuard g(guardConfig());
  g.command(1, {5.0, 0.0, -9.0}, true, false, 0.0);
  EXPECT_TRUE(g.clamped());
  const Twist a = g.update(0.0, 0.1);
  EXPECT_NEAR(a.v, 0.1, 1e-12);       // 1 m/s^2 for 0.1 s
  EXPECT_NEAR(a.omega, -0.3, 1e-12);  // 3 rad/s^2
  for (int i = 1; i < 100; ++i) {
    g.command(1, {5.0, 0.0, -9.0}, true, false, 0.01 * i);
    g.update(0.01 * i, 0.1);
  }
  g.command(1, {5.0, 0.0, -9.0}, true, false, 1.0);
  g.update(1.0, 0.1);
  EXPECT_NEAR(g.applied().v, 1.5, 1e-12);
  EXPECT_NEAR(g.applied().omega, -2.0, 1e-12);
  g.command(1, {1.0, 0.0, 0.0}, false, false, 1.0);  // deadman released: stop
  EXPECT_FALSE(g.clamped());
  g.update(1.0, 0.1);
  EXPECT_NEAR(g.applied().v, 1.4, 1e-12);
}

TEST(RobotGuard, TheEmergencyStopStaysLatchedUntilReleased) {
  RobotGuard g(guardConfig());
  g.command(1, {1.0, 0, 0}, true, false, 0.0);
  for (int i = 0; i < 100; ++i) g.update(0.01 * i, 0.01);
  g.emergencyStop();
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(g.command(1, {1.0, 0, 0}, true, false, 1.0 + 0.01 * i),
              RobotGuard::Verdict::kEmergencyLatched);
    g.update(1.0 + 0.01 * i, 0.01);
  }
  EXPECT_TRUE(g.applied().isZero());
  EXPECT_EQ(g.state(), RobotState::kEmergencyStop);
  g.releaseEmergency();
  g.update(4.0, 0.01);
  EXPECT_TRUE(g.applied().isZero());  // at rest until asked again
  EXPECT_EQ(g.command(1, {1.0, 0, 0}, true, false, 4.0), RobotGuard::Verdict::kAccepted);
  EXPECT_GT(g.update(4.0, 0.01).v, 0.0);
}

TEST(RobotGuard, TheWheelLimitHoldsWhileTheSpeedsRamp) {
  GuardConfig c = guardConfig();
  c.limits = {1.5, 0.0, 5.0, 0.5, 5.0};
  c.track_width_m = 0.5;
  RobotGuard g(c);
  double t = 0.0;
  for (; t < 4.0; t += 0.01) {
    g.command(1, {1.5, 0, 0}, true, false, t);
    g.update(t, 0.01);
  }
  ASSERT_NEAR(g.applied().v, 1.5, 1e-9);
  // Asked for a slower, sharper turn: omega ramps up faster than v ramps down.
  for (; t < 8.0; t += 0.01) {
    g.command(1, {1.0, 0, 2.0}, true, false, t);
    const Twist a = g.update(t, 0.01);
    EXPECT_LE(std::abs(a.v) + std::abs(a.omega) * 0.25, 1.5 + 1e-9) << t;
  }
}

TEST(RobotGuard, TheOperatorInControlKeepsItThroughAnEmergencyStop) {
  RobotGuard g(guardConfig());
  ASSERT_EQ(g.command(1, {1, 0, 0}, true, false, 0.0), RobotGuard::Verdict::kAccepted);
  g.emergencyStop();
  for (double t = 0.1; t < 5.0; t += 0.05) {
    EXPECT_EQ(g.command(1, {1, 0, 0}, true, false, t), RobotGuard::Verdict::kEmergencyLatched);
    g.update(t, 0.05);
  }
  g.releaseEmergency();
  EXPECT_EQ(g.command(2, {-1, 0, 0}, true, false, 5.0), RobotGuard::Verdict::kControlHeld);
  EXPECT_EQ(g.controller(), 1u);
}

TEST(RobotGuard, OneOperatorAtATime) {
  RobotGuard g(guardConfig());
  EXPECT_EQ(g.command(1, {1, 0, 0}, true, false, 0.0), RobotGuard::Verdict::kAccepted);
  EXPECT_EQ(g.command(2, {-1, 0, 0}, true, false, 0.1), RobotGuard::Verdict::kControlHeld);
  EXPECT_EQ(g.controller(), 1u);
  EXPECT_EQ(g.command(1, {}, false, true, 0.2), RobotGuard::Verdict::kAccepted);  // released
  EXPECT_EQ(g.command(2, {-1, 0, 0}, true, false, 0.3), RobotGuard::Verdict::kAccepted);
  EXPECT_EQ(g.command(1, {1, 0, 0}, true, false, 0.4), RobotGuard::Verdict::kControlHeld);
  // Operator 2 goes quiet for longer than the control timeout: operator 1 may take over.
  EXPECT_EQ(g.command(1, {1, 0, 0}, true, false, 1.35), RobotGuard::Verdict::kAccepted);
}

/// A robot link and its operators on an in-memory network: what the robot sends to a peer id
/// waits for that peer until the test delivers it (or drops it, or hands it to someone else).
struct Bench {
  explicit Bench(const RobotLinkConfig& cfg)
      : robot(cfg, [this](std::uint64_t peer, std::span<const std::uint8_t> b) {
          to[peer].emplace_back(b.begin(), b.end());
        }) {}
  RobotLink robot;
  std::map<std::uint64_t, std::vector<std::vector<std::uint8_t>>> to;

  void deliver(std::uint64_t peer, OperatorLink& op, double now) {
    auto queued = std::move(to[peer]);
    to[peer].clear();
    for (const auto& d : queued) op.receive(d, now);
  }
  /// Hello, the robot's challenge, the answer that echoes it, the robot's whole heartbeat.
  void handshake(OperatorLink& op, std::uint64_t peer, double now) {
    robot.receive(op.heartbeat(now), peer, now);
    deliver(peer, op, now);
    ASSERT_TRUE(op.heartbeatDue());
    robot.receive(op.heartbeat(now), peer, now);
    deliver(peer, op, now);
  }
  /// A control step of the robot at `t`, what it sent to `peer` delivered to `op`, and `op`'s
  /// heartbeat back: an operator that hears the robot and is heard.
  void tick(OperatorLink& op, std::uint64_t peer, double t) {
    robot.control({}, t, 0.01);
    deliver(peer, op, t);
    robot.receive(op.heartbeat(t), peer, t);
    deliver(peer, op, t);
  }
  /// The types of what the robot sent to `peer` so far (decoded with `key`).
  std::map<MessageType, int> sentTo(std::uint64_t peer, const std::optional<Key>& key) {
    std::map<MessageType, int> n;
    for (const auto& d : to[peer]) {
      const Decoded m = decode(d, key ? &*key : nullptr);
      if (m.error == DecodeError::kNone) ++n[m.message.header.type];
    }
    return n;
  }
};

RobotLinkConfig robotConfig(std::optional<Key> k = std::nullopt) {
  RobotLinkConfig cfg;
  cfg.robot_id = 7;
  cfg.key = std::move(k);
  cfg.guard = guardConfig();
  return cfg;
}

TEST(Handshake, AnOperatorIsHeardOnlyAfterItsHeartbeatEchoesTheRobotsSessionAndStamp) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink op(7, k);
  b.robot.receive(op.heartbeat(0.0), 1, 0.0);
  // The answer is a challenge: the robot's session and our echo, none of its data.
  ASSERT_EQ(b.to[1].size(), 1u);
  const Decoded c = decode(b.to[1].front(), &k);
  ASSERT_EQ(c.error, DecodeError::kNone);
  const auto& challenge = std::get<Heartbeat>(c.message.payload);
  EXPECT_EQ(challenge.flags, kBeatChallenge);
  EXPECT_EQ(challenge.echo_session, op.session());
  EXPECT_EQ(challenge.limits.max_v_mps, 0.0);
  EXPECT_EQ(b.robot.establishedOperators(0.0), 0u);
  // Commands before the handshake are refused, and said so.
  b.deliver(1, op, 0.0);
  EXPECT_FALSE(op.connected());  // a challenge is not the robot's heartbeat
  ASSERT_TRUE(op.heartbeatDue());
  b.robot.receive(op.heartbeat(0.01), 1, 0.01);
  EXPECT_EQ(b.robot.establishedOperators(0.01), 1u);
  b.deliver(1, op, 0.01);
  EXPECT_TRUE(op.connected());
  EXPECT_EQ(op.robotHeartbeat().limits.max_v_mps, 1.5);  // the whole heartbeat came at once
  b.robot.receive(op.command({1, 0, 0}, true, 0.02), 1, 0.02);
  EXPECT_EQ(b.robot.guard().state(), RobotState::kDriven);
  for (double t = 0.02; t < 1.0; t += 0.01) b.robot.control({}, t, 0.01);
  EXPECT_GE(b.sentTo(1, k)[MessageType::kOdometry], 15);
}

TEST(Handshake, AHeartbeatEchoingAStaleStampOrAnotherSessionOpensNothing) {
  Bench b(robotConfig());
  Endpoint forger(7, std::nullopt);
  Heartbeat hb;
  hb.echo_session = b.robot.session();
  hb.echo_stamp_ns = toNanoseconds(1.0);  // our heartbeat of 1 s, echoed at 3 s: held up
  b.robot.receive(forger.make(hb, toNanoseconds(3.0)), 1, 3.0);
  hb.echo_session = b.robot.session() + 1;  // another robot's (or process's) session
  hb.echo_stamp_ns = toNanoseconds(3.0);
  b.robot.receive(forger.make(hb, toNanoseconds(3.05)), 1, 3.05);
  EXPECT_EQ(b.robot.establishedOperators(3.1), 0u);
  // A command from that session: verified (an open link), but nothing is kept for it.
  EXPECT_FALSE(b.robot.receive(
      forger.make(VelocityCommand{1, 0, 0, kCmdDeadman, b.robot.session(), toNanoseconds(3.0)},
                  toNanoseconds(3.1)),
      1, 3.1));
  EXPECT_EQ(b.robot.guard().state(), RobotState::kIdle);
  EXPECT_EQ(b.robot.unestablished(), 1u);
}

TEST(RobotLink, RefusesASecondOperatorAndTellsItSo) {
  Bench b(robotConfig());
  OperatorLink a(7, std::nullopt), c(7, std::nullopt);
  b.handshake(a, 1, 0.0);
  b.handshake(c, 2, 0.0);
  ASSERT_TRUE(a.connected());
  ASSERT_TRUE(c.connected());
  b.robot.receive(a.command({1, 0, 0}, true, 0.1), 1, 0.1);
  b.robot.receive(c.command({-1, 0, 0}, true, 0.1), 2, 0.1);
  b.deliver(1, a, 0.11);
  b.deliver(2, c, 0.11);
  EXPECT_TRUE(a.status(0.11).in_control);
  EXPECT_FALSE(c.status(0.11).in_control);
  EXPECT_EQ(c.status(0.11).notice, toString(NoticeCode::kControlHeld));
  EXPECT_GT(c.status(0.11).refused_by_robot, 0u);
  EXPECT_GT(a.status(0.11).rtt_s, -1.0);  // the odometry echoed a's command at once
}

TEST(RobotLink, RefusesCommandsThatArriveLaterThanTheWatchdogTime) {
  Bench b(robotConfig());
  OperatorLink op(7, std::nullopt);
  b.handshake(op, 1, 10.0);
  ASSERT_TRUE(op.connected());
  b.tick(op, 1, 10.45);
  const auto fresh = op.command({1, 0, 0}, true, 10.5);
  b.tick(op, 1, 10.95);
  const auto stalled = op.command({1, 0, 0}, true, 11.0);  // sent at 11.0, held up in the network
  b.robot.receive(fresh, 1, 10.51);
  EXPECT_EQ(b.robot.guard().state(), RobotState::kDriven);
  b.robot.receive(stalled, 1, 12.0);  // a second late: the watchdog (0.3 s) has long fired
  EXPECT_EQ(b.robot.lateCommands(), 1u);
}

TEST(RobotLink, NoDelayHeldLongerThanTheWatchdogIsEverTakenForTheNetwork) {
  // Everything the operator sends is held 12 s, for 40 s, while it hears the robot at once:
  // beyond any window a clock estimate could have followed.
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink op(7, k);
  b.handshake(op, 1, 0.0);
  std::vector<std::pair<double, std::vector<std::uint8_t>>> in_flight;
  for (double t = 0.05; t < 40.0; t += 0.05) {
    b.robot.control({}, t, 0.05);
    b.deliver(1, op, t);
    in_flight.emplace_back(t + 12.0, op.command({1.0, 0, 0}, true, t));
    if (std::fmod(t, 1.0) < 0.05) in_flight.emplace_back(t + 12.0, op.heartbeat(t));
    while (!in_flight.empty() && in_flight.front().first <= t) {
      b.robot.receive(in_flight.front().second, 1, t);
      in_flight.erase(in_flight.begin());
    }
    ASSERT_TRUE(b.robot.guard().applied().isZero()) << t;
  }
  EXPECT_GT(b.robot.lateCommands(), 500u);
}

TEST(RobotLink, ADelayThatGrowsSlowlyIsRefusedOnceItPassesTheWatchdog) {
  // A relay adds 12 ms of delay every second (the operator's side hears the robot at once).
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink op(7, k);
  b.handshake(op, 1, 0.0);
  std::vector<std::pair<double, std::vector<std::uint8_t>>> in_flight;
  double oldest_taken = 0.0;
  std::uint32_t last_echo = 0;
  for (double t = 0.05; t < 60.0; t += 0.01) {
    b.robot.control({}, t, 0.01);
    for (const auto& d : b.to[1]) {
      const Decoded m = decode(d, &k);
      if (const auto* o = std::get_if<Odometry>(&m.message.payload);
          o && o->echo_sequence != last_echo) {
        last_echo = o->echo_sequence;  // sent at once on a command taken: how old it was
        oldest_taken = std::max(oldest_taken, t - toSeconds(o->echo_stamp_ns));
      }
    }
    b.deliver(1, op, t);
    if (std::fmod(t, 0.05) < 0.01) {
      in_flight.emplace_back(t + 0.012 * t, op.command({0.5, 0, 0}, true, t));
      if (std::fmod(t, 1.0) < 0.01) in_flight.emplace_back(t + 0.012 * t, op.heartbeat(t));
    }
    while (!in_flight.empty() && in_flight.front().first <= t) {
      b.robot.receive(in_flight.front().second, 1, t);
      in_flight.erase(in_flight.begin());
    }
  }
  EXPECT_GT(b.robot.lateCommands(), 100u);  // after about 30 s, all of them
  // No command taken was older than the watchdog time, one odometry period and a step.
  EXPECT_LE(oldest_taken, 0.3 + 0.05 + 0.011);
}

TEST(RobotLink, ABacklogDeliveredFromANewAddressIsAsLateAsItWas) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink op(7, k);
  b.handshake(op, 1, 0.0);
  std::vector<std::vector<std::uint8_t>> held;
  for (double t = 0.05; t < 1.0; t += 0.05) held.push_back(op.command({1.4, 0, 0}, true, t));
  for (double t = 0.5; t < 10.0; t += 0.5) b.tick(op, 1, t);  // the operator goes on being heard
  // Ten seconds later, from a fresh socket (a NAT rebinding, or a relay): none is obeyed.
  for (const auto& d : held) b.robot.receive(d, 9, 10.0);
  EXPECT_EQ(b.robot.lateCommands(), held.size());
  EXPECT_EQ(b.robot.guard().state(), RobotState::kIdle);
  EXPECT_TRUE(b.robot.guard().applied().isZero());
  // Stamps of nonsense from the same session: 1 ns, and 2^63 ns (far in the future).
  b.robot.receive(op.command({1.4, 0, 0}, true, 1e-9), 9, 10.1);
  b.robot.receive(op.command({1.4, 0, 0}, true, toSeconds(std::uint64_t{1} << 63)), 9, 10.2);
  EXPECT_EQ(b.robot.lateCommands(), held.size() + 2);
  EXPECT_EQ(b.robot.guard().state(), RobotState::kIdle);
  // The future stamp taught the clock nothing: the operator's timely command still drives, and
  // the robot still answers at the operator's own address.
  b.tick(op, 1, 10.25);
  b.to.clear();
  b.robot.receive(op.command({0.5, 0, 0}, true, 10.3), 1, 10.3);
  EXPECT_EQ(b.robot.guard().state(), RobotState::kDriven);
  EXPECT_EQ(b.sentTo(1, k)[MessageType::kOdometry], 1);
  EXPECT_TRUE(b.to[9].empty() || b.sentTo(9, k)[MessageType::kOdometry] == 0);
}

TEST(RobotLink, ASessionWhoseFirstDatagramCameLateIsPutRightByTheHandshake) {
  Bench b(robotConfig());
  OperatorLink op(7, std::nullopt);
  // The hello was held up 2 s (a network waking up): the clock learnt an offset 2 s too high,
  // and everything timely after it looks 2 s ahead.
  b.robot.receive(op.heartbeat(0.0), 1, 2.0);
  b.deliver(1, op, 2.0);  // its challenge echoes a stamp 2 s old: the operator takes nothing up
  EXPECT_FALSE(op.heartbeatDue());
  b.robot.receive(op.heartbeat(3.0), 1, 3.0);  // the next hello, on time, looks 2 s ahead...
  b.deliver(1, op, 3.0);                        // ... and is challenged all the same
  ASSERT_TRUE(op.heartbeatDue());
  b.robot.receive(op.heartbeat(3.0), 1, 3.0);  // echoes it: proven fresh, and learnt from
  EXPECT_EQ(b.robot.establishedOperators(3.0), 1u);
  b.deliver(1, op, 3.0);
  ASSERT_TRUE(op.connected());
  b.robot.receive(op.command({0.5, 0, 0}, true, 3.05), 1, 3.05);
  EXPECT_EQ(b.robot.guard().state(), RobotState::kDriven);
  // And a command held up as long as that hello is late by the corrected clock.
  b.robot.receive(op.heartbeat(3.2), 1, 3.2);
  b.robot.receive(op.command({0.5, 0, 0}, true, 3.3), 1, 5.3);
  EXPECT_EQ(b.robot.lateCommands(), 1u);
}

TEST(RobotLink, AReleaseHeldBackOrForAnEarlierStopReleasesNothing) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink op(7, k);
  b.handshake(op, 1, 0.0);
  b.robot.receive(op.emergencyStop(0.1), 1, 0.1);
  b.deliver(1, op, 0.1);
  ASSERT_TRUE(b.robot.guard().emergencyLatched());
  EXPECT_EQ(op.status(0.1).latch, 1u);
  EXPECT_TRUE(op.status(0.1).latched_by_us);
  const auto held = op.releaseEmergency(0.2);
  for (double t = 0.3; t < 10.5; t += 0.5) b.tick(op, 1, t);
  b.robot.receive(held, 1, 10.5);  // 10.3 s late
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
  // Released in time, then a second stop: the first stop's release, replayed or held, fails.
  b.tick(op, 1, 10.55);
  const auto first = op.releaseEmergency(10.6);
  b.robot.receive(first, 1, 10.6);
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
  b.robot.receive(op.emergencyStop(10.7), 1, 10.7);
  EXPECT_EQ(b.robot.latch(), 2u);
  Endpoint twin(7, k, op.session());
  for (int i = 0; i < 200; ++i) (void)twin.make(EmergencyRelease{}, 1);
  b.robot.receive(twin.make(EmergencyRelease{b.robot.session(), 1, toNanoseconds(10.7)},
                            toNanoseconds(10.8)),
                  1, 10.8);
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
}

TEST(RobotLink, OnlyTheOperatorThatLatchedAStopReleasesItUnlessItCameUnsignedOrItsOperatorIsGone) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink a(7, k), c(7, k);
  b.handshake(a, 1, 0.0);
  b.handshake(c, 2, 0.0);
  b.robot.receive(a.command({1, 0, 0}, true, 0.05), 1, 0.05);
  b.robot.receive(c.emergencyStop(0.1), 2, 0.1);  // a person at another operator stops it
  b.deliver(1, a, 0.1);
  b.deliver(2, c, 0.1);
  EXPECT_EQ(b.robot.latchedBy(), c.session());
  EXPECT_FALSE(a.status(0.1).latched_by_us);
  b.robot.receive(a.releaseEmergency(0.2), 1, 0.2);  // not a's to release
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
  b.deliver(1, a, 0.2);
  EXPECT_EQ(a.status(0.2).notice, toString(NoticeCode::kNotYours));
  b.robot.receive(c.releaseEmergency(0.3), 2, 0.3);
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
  // An unsigned stop (a person without the key) is anyone's to release.
  Endpoint keyless(7, std::nullopt);
  b.robot.receive(keyless.make(EmergencyStop{0}, 1), 5, 0.4);
  ASSERT_TRUE(b.robot.guard().emergencyLatched());
  EXPECT_EQ(b.robot.latchedBy(), 0u);
  b.tick(a, 1, 0.45);
  b.robot.receive(a.command({}, false, 0.45), 1, 0.45);
  b.deliver(1, a, 0.46);
  b.robot.receive(a.releaseEmergency(0.5), 1, 0.5);
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
  // c stops and hands back control (it leaves): a may release.
  b.robot.receive(c.emergencyStop(0.55), 2, 0.55);
  b.deliver(2, c, 0.55);
  b.robot.receive(c.releaseControl(0.56), 2, 0.56);
  EXPECT_EQ(b.robot.latchedBy(), 0u);
  b.deliver(1, a, 0.57);
  b.robot.receive(a.releaseEmergency(0.58), 1, 0.58);
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
  // c stops, then goes quiet for longer than the peer timeout: a may release.
  b.robot.receive(c.emergencyStop(0.6), 2, 0.6);
  for (double t = 0.7; t < 5.0; t += 0.5) b.tick(a, 1, t);
  b.robot.receive(a.releaseEmergency(4.7), 1, 4.7);
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
}

TEST(RobotLink, EveryStopLatchesAndASignedOneOwnsAnUnsignedLatch) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink a(7, k), c(7, k);
  b.handshake(a, 1, 0.0);
  b.handshake(c, 2, 0.0);
  // A stop naming another session of the robot (an operator talking to a substitute) latches.
  Endpoint other(7, k);
  b.robot.receive(other.make(EmergencyStop{b.robot.session() + 1}, 1), 3, 0.1);
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
  b.tick(a, 1, 0.15);
  b.robot.receive(a.releaseEmergency(0.2), 1, 0.2);  // other has gone: anyone's
  EXPECT_FALSE(b.robot.guard().emergencyLatched());
  // A stranger's unsigned stop comes just before a's: the latch is a's, not anyone's.
  Endpoint keyless(7, std::nullopt);
  b.robot.receive(keyless.make(EmergencyStop{0}, 1), 5, 0.3);
  b.robot.receive(a.emergencyStop(0.31), 1, 0.31);
  EXPECT_EQ(b.robot.latchedBy(), a.session());
  b.tick(c, 2, 0.35);
  b.robot.receive(c.releaseEmergency(0.4), 2, 0.4);
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
}

TEST(RobotLink, ReplaysAfterARestartKeepNothingAndARealOperatorStillConnects) {
  const Key k = key("the robot's pre-shared key");
  std::vector<std::vector<std::uint8_t>> recorded;
  {
    Bench first(robotConfig(k));
    for (int i = 0; i < 100; ++i) {  // 100 operator sessions, recorded with their handshakes
      const double t = 0.3 * i;
      OperatorLink op(7, k);
      recorded.push_back(op.heartbeat(t));
      first.handshake(op, 1, t);
      recorded.push_back(op.heartbeat(t));
      recorded.push_back(op.command({1, 0, 0}, true, t + 0.01));
    }
  }
  Bench second(robotConfig(k));  // the robot restarted
  for (const auto& d : recorded) EXPECT_FALSE(second.robot.receive(d, 9, 0.5));
  EXPECT_EQ(second.robot.establishedOperators(0.5), 0u);
  EXPECT_LE(second.to[9].size(), recorded.size());  // at most an answer a datagram
  EXPECT_EQ(second.robot.guard().state(), RobotState::kIdle);
  EXPECT_EQ(second.sentTo(9, k).count(MessageType::kOdometry), 0u);
  OperatorLink real(7, k);
  second.handshake(real, 1, 1.0);
  EXPECT_TRUE(real.connected());
}

TEST(RobotLink, AReplayerOfRecordedHeartbeatsCannotStarveANewOperatorsChallenge) {
  const Key k = key("the robot's pre-shared key");
  std::vector<std::vector<std::uint8_t>> recorded;
  for (int s = 0; s < 3; ++s) {  // three operator sessions of an earlier robot process
    OperatorLink old(7, k);
    for (int i = 0; i < 400; ++i) recorded.push_back(old.heartbeat(i));
  }
  Bench b(robotConfig(k));
  OperatorLink fresh(7, k);
  // 2,000 replayed heartbeats a second; the new operator says hello every 0.25 s among them.
  bool connected_at_all = false;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const double t = 1.0 + 0.0005 * static_cast<double>(i);
    b.robot.receive(recorded[i], 9, t);
    if (i % 500 == 0) {
      b.robot.receive(fresh.heartbeat(t), 1, t);
      b.deliver(1, fresh, t);
      if (fresh.heartbeatDue()) {
        b.robot.receive(fresh.heartbeat(t), 1, t);
        b.deliver(1, fresh, t);
      }
      connected_at_all = connected_at_all || fresh.connected();
    }
  }
  EXPECT_TRUE(connected_at_all);
  EXPECT_LE(b.to[9].size(),
            3 * static_cast<std::size_t>(0.6 / RobotLink::kChallengesPerSessionS + 2));
}

TEST(Protocol, AKeyFileIsARegularFileOfAtMostFourKilobytes) {
  std::string why;
  EXPECT_FALSE(readKeyFile("/dev/zero", &why).has_value());
  EXPECT_NE(why.find("not a regular file"), std::string::npos) << why;
  const std::string big = testing::TempDir() + "/big.key";
  std::ofstream(big) << std::string(kMaxKeyFileBytes + 1, 'k');
  EXPECT_FALSE(readKeyFile(big, &why).has_value());
  EXPECT_NE(why.find("at most 4096 bytes"), std::string::npos) << why;
  const std::string good = testing::TempDir() + "/good.key";
  std::ofstream(good) << "correct horse battery staple\r\n";
  const auto k = readKeyFile(good, &why);
  ASSERT_TRUE(k.has_value()) << why;
  EXPECT_EQ(k->bytes.size(), std::strlen("correct horse battery staple"));
}

TEST(RobotLink, AKeyedRobotAnswersEveryRobotIdAlike) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  for (std::uint32_t id = 1; id <= 12; ++id) {
    Endpoint prober(id, std::nullopt);
    b.robot.receive(prober.make(Heartbeat{}, 1), 100 + id, id * 1.0);  // a second apart
  }
  for (std::uint32_t id = 1; id <= 12; ++id) EXPECT_EQ(b.to[100 + id].size(), 1u) << id;
}

TEST(OperatorLink, RefusalsForAnotherRobotIdCountForNothingAndNoLossIsSeenBesideAnotherOperator) {
  Bench b(robotConfig());
  OperatorLink a(7, std::nullopt), c(7, std::nullopt);
  b.handshake(a, 1, 0.0);
  b.handshake(c, 2, 0.0);
  for (int i = 0; i < 50; ++i) a.receive(Endpoint::refusal(NoticeCode::kUnsignedRefused, 999), 0.1);
  EXPECT_EQ(a.status(0.1).refused_by_robot, 0u);
  for (double t = 0.0; t < 12.0; t += 0.05) {  // heartbeats to both: each sees its own only
    b.tick(a, 1, t);
    b.tick(c, 2, t);
  }
  EXPECT_EQ(a.status(12.0).loss, 0.0);
}

TEST(RobotLink, AKeyedRobotSendsItsDataOnlyToAuthenticatedOperators) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  OperatorLink real(7, k), stranger(7, std::nullopt);
  b.handshake(real, 1, 0.0);
  b.robot.receive(stranger.emergencyStop(0.0), 2, 0.0);  // obeyed, but earns no data
  EXPECT_TRUE(b.robot.guard().emergencyLatched());
  b.robot.receive(stranger.heartbeat(0.0), 2, 0.0);  // refused anonymously
  for (double t = 0.0; t < 2.0; t += 0.01) b.robot.control({}, t, 0.01);
  EXPECT_GT(b.sentTo(1, k)[MessageType::kOdometry], 30);
  ASSERT_EQ(b.to[2].size(), 1u);
  // The refusal says that, and nothing about the robot: no session, no clock, its own id back.
  const Decoded d = decode(b.to[2].front(), nullptr);
  ASSERT_EQ(d.error, DecodeError::kNone);
  EXPECT_EQ(d.message.header.session, 0u);
  EXPECT_EQ(d.message.header.stamp_ns, 0u);
  EXPECT_EQ(std::get<Notice>(d.message.payload).code, NoticeCode::kUnsignedRefused);
  EXPECT_EQ(std::get<Notice>(d.message.payload).holder_session, 0u);
  stranger.receive(b.to[2].front(), 0.1);
  EXPECT_EQ(stranger.status(0.1).refused_by_robot, 1u);
  EXPECT_FALSE(stranger.connected());
}

TEST(RobotLink, UnverifiedTrafficEarnsAFixedTrickleOfRefusalsAndNoPlace) {
  const Key k = key("the robot's pre-shared key");
  Bench b(robotConfig(k));
  Endpoint wrong(9, key("not the robot's key at all"));
  std::size_t replies = 0;
  for (int i = 0; i < 10000; ++i) {
    const double t = i * 1e-4;  // 10,000 datagrams a second from 10,000 addresses
    EXPECT_FALSE(
        b.robot.receive(wrong.make(Heartbeat{}, 1), 100 + static_cast<std::uint64_t>(i), t));
  }
  for (const auto& [peer, out] : b.to) {
    replies += out.size();
    for (const auto& d : out) {
      const Decoded m = decode(d, nullptr);
      EXPECT_EQ(m.message.header.robot_id, 9u);  // the id it was sent with, never ours
    }
  }
  EXPECT_LE(replies, 1 + static_cast<std::size_t>(RobotLink::kRefusalsPerS) * 2);
  EXPECT_EQ(b.robot.establishedOperators(1.0), 0u);
}

TEST(RobotLink, TheWatchdogTimeTravelsWithoutWrapping) {
  RobotLinkConfig cfg = robotConfig();
  cfg.guard.watchdog_s = 70.0;  // beyond 16 bits of milliseconds
  Bench b(cfg);
  OperatorLink op(7, std::nullopt);
  b.handshake(op, 1, 0.0);
  EXPECT_EQ(op.robotHeartbeat().watchdog_ms, 70000u);
}

TEST(OperatorLink, ARobotsNewSessionCountsAsARestartOnlyWhenItAnswersUs) {
  OperatorLink op(7, std::nullopt);
  Endpoint first(7, std::nullopt), second(7, std::nullopt), before(7, std::nullopt);
  Heartbeat hb;
  hb.role = Role::kRobot;
  hb.echo_session = op.session();
  const auto answer = [&](Endpoint& robot, double t) {
    hb.echo_stamp_ns = toNanoseconds(t - 0.01);
    op.receive(robot.make(hb, toNanoseconds(t)), t);
  };
  // A robot heartbeat from before we started answers another operator session: nothing opens.
  Heartbeat old = hb;
  old.echo_session = op.session() ^ 1;
  old.echo_stamp_ns = 1;
  op.receive(before.make(old, 5), 0.5);
  EXPECT_EQ(op.robotSession(), 0u);
  answer(first, 1.0);
  const auto recorded = first.make(hb, toNanoseconds(1.1));
  answer(first, 1.5);
  EXPECT_TRUE(op.connected());
  EXPECT_EQ(op.robotRestarts(), 0);
  answer(second, 2.0);
  EXPECT_EQ(op.robotRestarts(), 1);
  EXPECT_EQ(op.robotSession(), second.session());
  // The first session's heartbeats, replayed, never take us back to it.
  op.receive(recorded, 2.5);
  answer(first, 3.0);
  EXPECT_EQ(op.robotSession(), second.session());
  EXPECT_EQ(op.robotRestarts(), 1);
}

}  // namespace
}  // namespace colav::link
