// The robot link's codec, its filter (staleness, replays, keys) and the robot side's safety rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bytes[kHeaderBytes], &nan, 4);  // this machine is little-endian too
  bytes.resize(bytes.size() - kCrcBytes);
  const std::uint32_t c = static_cast<std::uint32_t>(crc32(0, bytes.data(), static_cast<unsigned>(bytes.size())));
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
      for (int b = 0; b < 4; ++b) t[20 + static_cast<size_t>(b)] = static_cast<std::uint8_t>(seq >> (8 * b));
    }
    EXPECT_FALSE(robot.accept(t).has_value());
  }
  for (int i = 0; i < 5000; ++i, ++tries) {  // forged: the wrong key, no key, random tags
    std::vector<std::uint8_t> f;
    if (i % 3 == 0) f = attacker.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);
    if (i % 3 == 1) f = unkeyed.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);
    if (i % 3 == 2) {
      f = op.make(VelocityCommand{2, 0, 0, kCmdDeadman, 1}, 5);  // a fresh one, its tag replaced
      for (size_t b = f.size() - kTagBytes; b < f.size(); ++b) f[b] = static_cast<std::uint8_t>(rng());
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

TEST(RobotLink, RefusesASecondOperatorAndTellsItSo) {
  RobotLinkConfig cfg;
  cfg.robot_id = 7;
  cfg.guard = guardConfig();
  std::vector<std::pair<std::uint64_t, std::vector<std::uint8_t>>> sent;
  RobotLink robot(cfg, [&](std::uint64_t peer, std::span<const std::uint8_t> b) {
    sent.emplace_back(peer, std::vector<std::uint8_t>(b.begin(), b.end()));
  });
  OperatorLink a(7, std::nullopt), b(7, std::nullopt);
  const auto deliver = [&](double now) {
    for (auto& [peer, bytes] : sent) (peer == 1 ? a : b).receive(bytes, now);
    sent.clear();
  };
  robot.receive(a.heartbeat(0.0), 1, 0.0);
  robot.receive(b.heartbeat(0.0), 2, 0.0);
  robot.control({}, 0.0, 0.01);  // the robot's heartbeat goes out to both
  deliver(0.0);
  ASSERT_TRUE(a.connected());
  ASSERT_TRUE(b.connected());
  robot.receive(a.command({1, 0, 0}, true, 0.1), 1, 0.1);
  robot.receive(b.command({-1, 0, 0}, true, 0.1), 2, 0.1);
  deliver(0.11);
  EXPECT_TRUE(a.status(0.11).in_control);
  EXPECT_FALSE(b.status(0.11).in_control);
  EXPECT_EQ(b.status(0.11).notice, toString(NoticeCode::kControlHeld));
  EXPECT_GT(a.status(0.11).rtt_s, -1.0);  // the odometry echoed a's command at once
}

TEST(RobotLink, RefusesCommandsThatArriveLaterThanTheWatchdogTime) {
  RobotLinkConfig cfg;
  cfg.robot_id = 7;
  cfg.guard = guardConfig();
  std::vector<std::vector<std::uint8_t>> out;
  RobotLink robot(cfg, [&](std::uint64_t, std::span<const std::uint8_t> b) {
    out.emplace_back(b.begin(), b.end());
  });
  OperatorLink op(7, std::nullopt);
  robot.receive(op.heartbeat(10.0), 1, 10.0);  // the operator's clock and the robot's agree
  robot.control({}, 10.0, 0.01);
  for (const auto& d : out) op.receive(d, 10.0);
  ASSERT_TRUE(op.connected());
  const auto fresh = op.command({1, 0, 0}, true, 10.5);
  const auto stalled = op.command({1, 0, 0}, true, 11.0);  // sent at 11.0, held up in the network
  robot.receive(fresh, 1, 10.51);
  EXPECT_EQ(robot.guard().state(), RobotState::kDriven);
  robot.receive(stalled, 1, 12.0);  // a second late: the watchdog (0.3 s) has long fired
  EXPECT_EQ(robot.lateCommands(), 1u);
}

TEST(RobotLink, AKeyedRobotSendsItsDataOnlyToAuthenticatedOperators) {
  RobotLinkConfig cfg;
  cfg.robot_id = 7;
  cfg.key = key("the robot's pre-shared key");
  cfg.guard = guardConfig();
  std::map<std::uint64_t, int> sent;
  RobotLink robot(cfg, [&](std::uint64_t peer, std::span<const std::uint8_t>) { ++sent[peer]; });
  OperatorLink real(7, cfg.key), stranger(7, std::nullopt);
  robot.receive(real.heartbeat(0.0), 1, 0.0);
  robot.receive(stranger.emergencyStop(0.0), 2, 0.0);  // obeyed, but earns no data
  EXPECT_TRUE(robot.guard().emergencyLatched());
  const int to_stranger = sent[2];
  for (double t = 0.0; t < 2.0; t += 0.01) robot.control({}, t, 0.01);
  EXPECT_GT(sent[1], 30);  // heartbeats and 20 Hz odometry
  EXPECT_EQ(sent[2], to_stranger);
}

TEST(OperatorLink, ARobotsNewSessionCountsAsARestart) {
  OperatorLink op(7, std::nullopt);
  Endpoint first(7, std::nullopt), second(7, std::nullopt);
  Heartbeat hb;
  hb.role = Role::kRobot;
  op.receive(first.make(hb, 1), 0.0);
  op.receive(first.make(hb, 2), 0.5);
  EXPECT_EQ(op.robotRestarts(), 0);
  op.receive(second.make(hb, 1), 1.0);
  EXPECT_EQ(op.robotRestarts(), 1);
  EXPECT_EQ(op.robotSession(), second.session());
}

}  // namespace
}  // namespace colav::link
