// The robot link under attack, over real loopback UDP: a relay between the operator and the
// robot that holds datagrams back, re-sends them from fresh sockets and replays them after the
// robot restarts; floods from many source ports; strangers with the wrong key. Each test asserts
// what the robot must never do: move on a late, replayed or foreign datagram, send its data to
// someone without the key, or lose its operator to junk.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include "colav/link/endpoint.hpp"
#include "colav/link/protocol.hpp"
#include "colav/sim/link_robot.hpp"
#include "colav/sim/robot_node.hpp"
#include "colav/sim/scenario.hpp"
#include "colav/sim/transport.hpp"

namespace colav::sim {
namespace {

using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;

const std::filesystem::path kScenarios =
    std::filesystem::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

link::Key key(const char* text) {
  return link::Key{std::vector<std::uint8_t>(text, text + std::strlen(text))};
}
const link::Key kKey = key("the robot's pre-shared key, 32 b");

void sleepFor(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// A UDP socket on 127.0.0.1: what an attacker (or the relay) sends and receives with.
class Socket {
 public:
  Socket() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~Socket() { ::close(fd_); }
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  [[nodiscard]] int port() const { return port_; }
  void sendTo(int port, const Bytes& b) const {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  /// The next datagram within `wait_s`, with the port it came from.
  std::optional<std::pair<Bytes, int>> receive(double wait_s) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(wait_s * 1000.0)) <= 0) return std::nullopt;
    Bytes b(2048);
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, b.data(), b.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return std::nullopt;
    b.resize(static_cast<std::size_t>(n));
    return std::make_pair(std::move(b), static_cast<int>(ntohs(from.sin_port)));
  }
  /// Everything that comes within `wait_s`.
  std::vector<Bytes> drain(double wait_s) const {
    std::vector<Bytes> got;
    const auto end = Clock::now() + std::chrono::duration<double>(wait_s);
    while (Clock::now() < end) {
      const double left = std::chrono::duration<double>(end - Clock::now()).count();
      if (auto d = receive(std::max(0.001, left))) got.push_back(std::move(d->first));
    }
    return got;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

/// colav-robot in a thread: the scenario's simulator behind the robot's side of the link, on a
/// loopback port. Its state is read only once it has stopped.
class RobotProcess {
 public:
  RobotProcess(const Scenario& s, std::optional<link::Key> k, int port = 0) {
    auto bound = bindUdp("loopback", port);
    EXPECT_TRUE(bound.ok()) << (bound.ok() ? "" : bound.error().message);
    port_ = bound->port;
    transport_ = std::move(bound->transport);
    RobotNodeOptions o;
    o.key = std::move(k);
    node_ = std::make_unique<RobotNode>(s, o, *transport_);
    thread_ = std::thread([this] { node_->serve(stop_); });
  }
  ~RobotProcess() { stop(); }
  RobotProcess(const RobotProcess&) = delete;
  RobotProcess& operator=(const RobotProcess&) = delete;
  [[nodiscard]] int port() const { return port_; }
  /// Stops serving; the node may be read from then on.
  const RobotNode& stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    return *node_;
  }

 private:
  int port_ = 0;
  std::unique_ptr<Transport> transport_;
  std::unique_ptr<RobotNode> node_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// A relay on the network path: operator -> front socket -> back socket -> robot, and back. It
/// records both directions and, when told, holds the operator's datagrams back.
class Relay {
 public:
  explicit Relay(int robot_port) : robot_port_(robot_port) {
    thread_ = std::thread([this] { run(); });
  }
  ~Relay() {
    stop_ = true;
    thread_.join();
  }
  Relay(const Relay&) = delete;
  Relay& operator=(const Relay&) = delete;
  [[nodiscard]] int port() const { return front_.port(); }
  void setRobotPort(int port) { robot_port_ = port; }
  void hold(bool on) {
    std::lock_guard lock(mutex_);
    holding_ = on;
  }
  /// Swaps every two datagrams of the operator's: the second goes on before the first.
  void reorder(bool on) {
    std::lock_guard lock(mutex_);
    reordering_ = on;
  }
  /// The held datagrams, taken (no longer held).
  std::vector<Bytes> takeHeld() {
    std::lock_guard lock(mutex_);
    return std::exchange(held_, {});
  }
  /// Sends held datagrams on to the robot from the relay's own back socket.
  void deliver(const std::vector<Bytes>& datagrams) {
    for (const Bytes& d : datagrams) back_.sendTo(robot_port_, d);
  }
  std::vector<Bytes> fromOperator() {
    std::lock_guard lock(mutex_);
    return to_robot_;
  }
  std::vector<Bytes> fromRobot() {
    std::lock_guard lock(mutex_);
    return to_operator_;
  }
  [[nodiscard]] int operatorPort() const { return operator_port_; }

 private:
  void run() {
    while (!stop_) {
      if (auto d = front_.receive(0.005)) {
        std::lock_guard lock(mutex_);
        operator_port_ = d->second;
        to_robot_.push_back(d->first);
        if (holding_) {
          held_.push_back(std::move(d->first));
        } else if (reordering_ && !swapped_) {
          swapped_ = std::move(d->first);
        } else {
          back_.sendTo(robot_port_, d->first);
          if (swapped_) back_.sendTo(robot_port_, *std::exchange(swapped_, std::nullopt));
        }
      }
      while (auto d = back_.receive(0.0)) {
        std::lock_guard lock(mutex_);
        to_operator_.push_back(d->first);
        if (operator_port_ != 0) front_.sendTo(operator_port_, d->first);
      }
    }
  }

  Socket front_, back_;
  std::atomic<int> robot_port_;
  std::atomic<int> operator_port_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  bool holding_ = false;
  bool reordering_ = false;
  std::optional<Bytes> swapped_;
  std::vector<Bytes> held_, to_robot_, to_operator_;
  std::thread thread_;
};

Scenario load(const char* name) {
  auto s = loadScenario(kScenarios / name);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return s.value();
}

std::unique_ptr<LinkRobot> connectTo(int port, std::optional<link::Key> k) {
  auto transport = sim::connectUdp("127.0.0.1", port);
  EXPECT_TRUE(transport.ok());
  LinkRobotOptions o;
  o.key = std::move(k);
  auto robot = LinkRobot::connect(std::move(transport.value()), o);
  EXPECT_TRUE(robot.ok()) << (robot.ok() ? "" : robot.error().message);
  return robot.ok() ? std::move(robot.value()) : nullptr;
}

/// Drives `robot` at `v` for `seconds` of wall time, a command per frame; the frames it got,
/// and the fastest the robot reported going in the last `tail_s` of it.
int drive(LinkRobot& robot, double v, double seconds, double* fastest = nullptr,
          double tail_s = 0.5) {
  int frames = 0;
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  SensorFrame f;
  if (fastest != nullptr) *fastest = 0.0;
  while (Clock::now() < end) {
    if (!robot.nextFrame(f)) break;
    ++frames;
    if (fastest != nullptr && end - Clock::now() < std::chrono::duration<double>(tail_s)) {
      *fastest = std::max(*fastest, std::abs(f.velocity.v));
    }
    robot.sendCommand({v, 0.0, 0.0});
  }
  return frames;
}

/// What of `datagrams` decodes with the key, by type.
std::map<link::MessageType, int> byType(const std::vector<Bytes>& datagrams) {
  std::map<link::MessageType, int> n;
  for (const Bytes& d : datagrams) {
    const link::Decoded m = link::decode(d, &kKey);
    if (m.error == link::DecodeError::kNone) ++n[m.message.header.type];
  }
  return n;
}

double distance(const core::Pose2& a, const core::Pose2& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

TEST(Attack, CommandsHeldBackAndDeliveredFromFreshSocketsNeverMoveTheRobot) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  Relay relay(robot.port());
  auto op = connectTo(relay.port(), kKey);
  ASSERT_TRUE(op);
  drive(*op, 0.0, 0.5);  // in control, at rest
  relay.hold(true);
  drive(*op, 1.4, 1.0);  // a keyed drive's commands, all held by the relay
  op.reset();            // the operator gives up (its stand and hand-back are held too)
  sleepFor(1.5);
  const std::vector<Bytes> held = relay.takeHeld();
  ASSERT_GE(byType(held)[link::MessageType::kVelocityCommand], 20);
  // Delivered 1.5-2.5 s late: from the relay's socket, and from two fresh ones.
  relay.deliver(held);
  Socket fresh1, fresh2;
  for (const Bytes& d : held) fresh1.sendTo(robot.port(), d);
  for (const Bytes& d : held) fresh2.sendTo(robot.port(), d);
  sleepFor(0.5);
  const RobotNode& node = robot.stop();
  EXPECT_LT(distance(node.simulator().state().pose, s.robot.start), 0.001);
  EXPECT_EQ(node.simulator().state().velocity.v, 0.0);
  EXPECT_GE(node.link().lateCommands(),
            static_cast<std::uint64_t>(byType(held)[link::MessageType::kVelocityCommand]));
  std::printf("held %zu datagrams; robot refused %llu as late and %llu as stale\n", held.size(),
              static_cast<unsigned long long>(node.link().lateCommands()),
              static_cast<unsigned long long>(node.link().counters().stale));
}

TEST(Attack, ReorderedCommandsAreTakenOnlyNewestFirst) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  Relay relay(robot.port());
  auto op = connectTo(relay.port(), kKey);
  ASSERT_TRUE(op);
  relay.reorder(true);
  double fastest = 0.0;
  const int frames = drive(*op, 0.5, 2.0, &fastest);
  relay.reorder(false);
  EXPECT_GE(frames, 10) << op->error();  // the drive goes on through the swaps...
  EXPECT_GT(fastest, 0.3);
  op.reset();
  const RobotNode& node = robot.stop();
  EXPECT_GT(node.link().counters().stale, 10u);  // ... and every older one that came second is
                                                  // refused, never acted on after a newer one
}

TEST(Attack, AnEmergencyReleaseHeldBackReleasesNothing) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  Relay relay(robot.port());
  auto op = connectTo(relay.port(), kKey);
  ASSERT_TRUE(op);
  drive(*op, 0.0, 0.3);
  op->emergencyStop();
  drive(*op, 0.0, 0.5);
  ASSERT_TRUE(op->status().emergency_latched);
  relay.hold(true);
  op->releaseEmergency();
  drive(*op, 0.0, 1.0);  // everything the operator sends is held for a second
  relay.deliver(relay.takeHeld());
  drive(*op, 0.0, 0.5);
  EXPECT_TRUE(op->status().emergency_latched);
  // Not a broken release: the same, sent in time, releases.
  relay.hold(false);
  op->releaseEmergency();
  drive(*op, 0.0, 0.5);
  EXPECT_FALSE(op->status().emergency_latched);
}

TEST(EmergencyStop, AnotherOperatorsStopIsItsToReleaseAndOurPlannerWaitsForOurPerson) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  auto a = connectTo(robot.port(), kKey);
  auto b = connectTo(robot.port(), kKey);
  ASSERT_TRUE(a && b);
  // b is a studio connected but not driving: its link is kept alive, as the studio does.
  std::atomic<bool> servicing{true};
  std::thread keep_b([&] {
    while (servicing) {
      b->service();
      sleepFor(0.02);
    }
  });
  double fastest = 0.0;
  drive(*a, 0.5, 1.5, &fastest);
  ASSERT_GT(fastest, 0.3);  // a drives
  b->emergencyStop();       // a person at b stops it
  drive(*a, 0.5, 1.0, &fastest);
  EXPECT_EQ(fastest, 0.0);
  EXPECT_TRUE(a->status().emergency_latched);
  EXPECT_FALSE(a->status().latched_by_us);
  a->releaseEmergency();  // not a's stop: refused
  drive(*a, 0.5, 1.0, &fastest);
  EXPECT_TRUE(a->status().emergency_latched);
  EXPECT_EQ(fastest, 0.0);
  b->releaseEmergency();  // b's person releases; a's planner goes on asking for 0.5 m/s...
  drive(*a, 0.5, 1.0, &fastest);
  EXPECT_FALSE(a->status().emergency_latched);
  EXPECT_EQ(fastest, 0.0);  // ... and the robot stands: a's person has not released here
  EXPECT_TRUE(a->heldAfterStop());
  a->releaseEmergency();  // a's person does
  drive(*a, 0.5, 1.5, &fastest);
  EXPECT_GT(fastest, 0.3);
  EXPECT_FALSE(a->heldAfterStop());
  servicing = false;
  keep_b.join();
}

TEST(Attack, ReplaysAfterTheRobotRestartsOpenNothingAndEarnNoData) {
  const Scenario s = load("long_hallway.yaml");
  int port = 0;
  std::vector<Bytes> to_robot, to_operator;
  {
    RobotProcess first(s, kKey);
    port = first.port();
    Relay relay(port);
    auto op = connectTo(relay.port(), kKey);
    ASSERT_TRUE(op);
    drive(*op, 0.6, 2.0);
    op.reset();
    sleepFor(0.1);
    to_robot = relay.fromOperator();
    to_operator = relay.fromRobot();
    EXPECT_GT(distance(first.stop().simulator().state().pose, s.robot.start), 0.3);
  }
  ASSERT_GE(byType(to_robot)[link::MessageType::kVelocityCommand], 20);
  // One clock for everything the robot stamps: heartbeats, odometry (also that sent at once on
  // a command) and scans never go back in time, in the order they left.
  std::uint64_t last_stamp = 0, backwards = 0;
  for (const Bytes& d : to_operator) {
    const link::Decoded m = link::decode(d, &kKey);
    if (m.error != link::DecodeError::kNone || m.message.header.session == 0) continue;
    if (m.message.header.stamp_ns < last_stamp) ++backwards;
    last_stamp = std::max(last_stamp, m.message.header.stamp_ns);
  }
  EXPECT_EQ(backwards, 0u);
  // The robot restarts on the same port; an attacker replays all it recorded, twice.
  RobotProcess second(s, kKey, port);
  Socket attacker;
  std::size_t sent_bytes = 0;
  for (int round = 0; round < 2; ++round) {
    for (const Bytes& d : to_robot) {
      attacker.sendTo(port, d);
      sent_bytes += d.size();
      sleepFor(0.002);
    }
  }
  const std::vector<Bytes> got = attacker.drain(1.5);
  std::size_t got_bytes = 0;
  for (const Bytes& d : got) got_bytes += d.size();
  const auto types = byType(got);
  EXPECT_EQ(types.count(link::MessageType::kOdometry), 0u);
  EXPECT_EQ(types.count(link::MessageType::kScanSegment), 0u);
  EXPECT_LE(got_bytes, sent_bytes);  // no amplification
  // A real operator connects to the new robot; the attacker sends it the old robot's heartbeats.
  Relay relay(port);
  auto op = connectTo(relay.port(), kKey);
  ASSERT_TRUE(op);
  ASSERT_TRUE(op->status().connected);
  const int frames_before = drive(*op, 0.0, 0.5);
  for (const Bytes& d : to_operator) attacker.sendTo(relay.operatorPort(), d);
  const int frames_after = drive(*op, 0.0, 1.0);
  EXPECT_GE(frames_after, 5) << op->error();  // the drive went on: no "the robot restarted"
  EXPECT_TRUE(op->error().empty()) << op->error();
  EXPECT_GT(frames_before, 0);
  op.reset();
  const RobotNode& node = second.stop();
  EXPECT_LT(distance(node.simulator().state().pose, s.robot.start), 0.001);
  std::printf(
      "replayed %zu datagrams (%zu bytes) to the restarted robot: %zu came back (%zu bytes), "
      "none odometry or scan; %llu refused as stale\n",
      2 * to_robot.size(), sent_bytes, got.size(), got_bytes,
      static_cast<unsigned long long>(node.link().counters().stale));
}

TEST(Attack, JunkFromManyPortsDoesNotCostTheOperatorItsScans) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  auto op = connectTo(robot.port(), kKey);
  ASSERT_TRUE(op);
  drive(*op, 0.0, 0.3);
  // 300 source ports, signed with the wrong key (each refused after its tag is checked).
  std::atomic<bool> flooding{true};
  std::atomic<long> flooded{0};
  std::thread flood([&] {
    std::vector<std::unique_ptr<Socket>> ports;
    for (int i = 0; i < 300; ++i) ports.push_back(std::make_unique<Socket>());
    link::Endpoint forger(1, key("a guess at the robot's key......"));
    const Bytes junk = forger.make(link::Heartbeat{}, 1);
    const auto start = Clock::now();
    while (flooding) {
      // 10,000 a second: a datagram every 100 us, from the next port.
      const auto due = start + std::chrono::microseconds(100 * flooded.load());
      if (Clock::now() < due) {
        std::this_thread::sleep_until(due);
        continue;
      }
      ports[static_cast<std::size_t>(flooded % 300)]->sendTo(robot.port(), junk);
      ++flooded;
    }
  });
  const auto start = Clock::now();
  const int frames = drive(*op, 0.3, 5.0);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  flooding = false;
  flood.join();
  const double expected = seconds * s.laser.rate_hz;
  std::printf("flood of %.0f datagrams/s from 300 ports: %d of %.0f scans reached the operator\n",
              flooded / seconds, frames, expected);
  EXPECT_GE(flooded / seconds, 5000.0);  // the flood was real
  EXPECT_GE(frames, 0.9 * expected - 1.0);
  EXPECT_TRUE(op->error().empty()) << op->error();
}

TEST(Attack, ARobotReportingANonsensePoseEndsTheDriveAsAnError) {
  // A robot side of our own on a socket, its odometry broken: x = 1e300 (finite, so it decodes).
  Socket socket;
  std::atomic<bool> running{true};
  std::thread liar([&] {
    link::RobotLinkConfig cfg;
    cfg.guard.limits = {1.0, 0.0, 1.0, 1.0, 1.0};
    link::RobotLink robot(cfg, [&](std::uint64_t peer, std::span<const std::uint8_t> b) {
      socket.sendTo(static_cast<int>(peer), Bytes(b.begin(), b.end()));
    });
    const auto start = Clock::now();
    const auto now = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
    std::vector<double> ranges(360, 5.0);
    double next_scan = 0.0;
    while (running) {
      if (auto d = socket.receive(0.01))
        robot.receive(d->first, static_cast<std::uint64_t>(d->second), now());
      link::RobotReport r;
      r.x = 1e300;
      robot.control(r, now(), 0.01);
      if (now() >= next_scan) {
        next_scan += 0.1;
        link::RobotScan scan;
        scan.stamp_s = now();
        scan.pose = r;
        scan.angle_min = -M_PI;
        scan.angle_increment = 2 * M_PI / 360;
        scan.range_max = 10.0;
        scan.ranges_m = ranges;
        robot.publishScan(scan);
      }
    }
  });
  auto op = connectTo(socket.port(), std::nullopt);
  ASSERT_TRUE(op);
  SensorFrame f;
  EXPECT_FALSE(op->nextFrame(f));
  EXPECT_NE(op->error().find("reports a pose"), std::string::npos) << op->error();
  op.reset();
  running = false;
  liar.join();
}

TEST(Attack, StrangersLearnOnlyThatTheyAreRefused) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, kKey);
  Socket stranger;
  link::Endpoint wrong_key(1, key("a guess at the robot's key......"));
  link::Endpoint wrong_id(42, key("a guess at the robot's key......"));
  link::Endpoint unsigned_(1, std::nullopt);
  for (int i = 0; i < 100; ++i) {
    stranger.sendTo(robot.port(), wrong_key.make(link::Heartbeat{}, 1));
    stranger.sendTo(robot.port(), wrong_id.make(link::Heartbeat{}, 1));
    stranger.sendTo(robot.port(), unsigned_.make(link::VelocityCommand{1, 0, 0, 1, 0}, 1));
  }
  const std::vector<Bytes> got = stranger.drain(0.6);
  ASSERT_GE(got.size(), 1u);
  EXPECT_LE(got.size(), 6u);  // a fixed trickle for 300 datagrams
  for (const Bytes& d : got) {
    const link::Decoded m = link::decode(d, nullptr);
    ASSERT_EQ(m.error, link::DecodeError::kNone);
    EXPECT_EQ(m.message.header.session, 0u);  // not the robot's session
    EXPECT_EQ(m.message.header.stamp_ns, 0u); // nor its uptime
    EXPECT_TRUE(m.message.header.robot_id == 1 || m.message.header.robot_id == 42);
    const auto& n = std::get<link::Notice>(m.message.payload);
    EXPECT_EQ(n.code, link::NoticeCode::kUnsignedRefused);
    EXPECT_EQ(n.holder_session, 0u);
  }
}

TEST(Attack, OnAnOpenLinkALockoutIsShownToTheOperator) {
  const Scenario s = load("long_hallway.yaml");
  RobotProcess robot(s, std::nullopt);
  Relay relay(robot.port());
  auto op = connectTo(relay.port(), std::nullopt);
  ASSERT_TRUE(op);
  drive(*op, 0.0, 0.5);
  EXPECT_EQ(op->status().refused_by_robot, 0u);
  // An eavesdropper copies the operator's session and jumps its sequence far ahead.
  const auto heard = relay.fromOperator();
  ASSERT_FALSE(heard.empty());
  link::Message m = link::decode(heard.back(), nullptr).message;
  link::Message forged;
  forged.header = m.header;
  forged.header.type = link::MessageType::kVelocityCommand;
  forged.header.sequence = 4000000000u;
  forged.payload = link::VelocityCommand{0, 0, 0, 0, 0};
  Socket eavesdropper;
  eavesdropper.sendTo(robot.port(), link::encode(forged, nullptr));
  drive(*op, 0.0, 1.0);
  const link::LinkStatus st = op->status();
  EXPECT_GT(st.refused_by_robot, 0u);  // the operator knows, and can say so
  std::printf("locked out: %llu refused by the robot; notice '%s'\n",
              static_cast<unsigned long long>(st.refused_by_robot), st.notice.c_str());
}

TEST(UdpAddress, SaysWhatIsWrongWithAnAddress) {
  EXPECT_TRUE(parseUdpUrl("udp://127.0.0.1:5600").ok());
  EXPECT_EQ(parseUdpUrl("udp://[::1]:5600")->host, "::1");
  const auto with_path = parseUdpUrl("udp://127.0.0.1:5600/path");
  ASSERT_FALSE(with_path.ok());
  EXPECT_NE(with_path.error().message.find("'/path' after the port"), std::string::npos)
      << with_path.error().message;
  EXPECT_NE(parseUdpUrl("udp://[::1]:5600?x").error().message.find("'?x' after the port"),
            std::string::npos);
  EXPECT_NE(parseUdpUrl("udp://robot:99999").error().message.find("port must be 1-65535"),
            std::string::npos);
}

}  // namespace
}  // namespace colav::sim
