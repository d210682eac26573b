// The robot side of the colav link on a real base: a UDP socket, a control loop, and the
// colav::link library, which keeps the safety rules (watchdog, clamps and ramps, the latched
// emergency stop, one operator at a time) whatever the operator sends.
//
// To port it to your robot, fill in the three functions of `Base` (marked REPLACE) with your
// motor driver, your odometry and your laser, and set the limits in `baseConfig()`. Everything
// else stays. colav-robot (sim/src/robot_node.cpp in colav's sources) is the same loop around
// a simulated base.
//
//   example_robot --port 5600 [--key FILE] [--robot-id N]   serve the link on a UDP port
//   example_robot --self-test                               check the library's rules in-process
//
// Exit status: 0 on SIGINT/SIGTERM or a passed self-test, 1 a failed self-test, 2 bad usage
// or a socket or key error. Without --key it warns: anyone on the network could drive it.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <colav/link/operator_link.hpp>
#include <colav/link/robot_link.hpp>

namespace {

using colav::link::RobotLink;
using colav::link::RobotLinkConfig;
using colav::link::RobotReport;
using colav::link::RobotScan;
using colav::link::Twist;

constexpr double kControlPeriodS = 0.02;  // 50 Hz: run the guard at least this often

/// What the link needs to know of your robot: its limits, which the robot side enforces.
RobotLinkConfig baseConfig() {
  RobotLinkConfig c;
  c.robot_id = 1;
  c.guard.limits.max_v_mps = 0.5;           // REPLACE: your base's top speed, m/s
  c.guard.limits.max_vy_mps = 0.0;          // > 0, and c.omni = true, for an omnidirectional base
  c.guard.limits.max_omega_radps = 1.5;     // rad/s
  c.guard.limits.max_acc_mps2 = 1.0;        // the deceleration it can brake with, m/s^2
  c.guard.limits.max_acc_rot_radps2 = 3.0;  // rad/s^2
  c.guard.track_width_m = 0.4;              // wheel distance of a differential base (0: none)
  c.guard.watchdog_s = 0.3;                 // no valid command for this long: brake to a stop
  return c;
}

/// Your robot. This stub integrates the set-point as a perfect base would, has no laser, and
/// moves nothing: an operator will see odometry but, with no scans, will not plan a motion.
class Base {
 public:
  /// REPLACE: send the set-point to the motors (robot frame: v forward, vy left, omega CCW).
  void drive(const Twist& set, double dt_s) {
    x_ += set.v * std::cos(theta_) * dt_s - set.vy * std::sin(theta_) * dt_s;
    y_ += set.v * std::sin(theta_) * dt_s + set.vy * std::cos(theta_) * dt_s;
    theta_ += set.omega * dt_s;
    measured_ = set;
  }
  /// REPLACE: the odometry pose and the measured velocity.
  RobotReport odometry() const {
    RobotReport r;
    r.x = x_;
    r.y = y_;
    r.theta = theta_;
    r.measured = measured_;
    return r;
  }
  /// REPLACE: a new laser scan when one has come (ranges in metres, evenly spread from
  /// angle_min; NaN or a negative value for an invalid beam, +inf for no return). `ranges_m`
  /// is a view: keep the ranges it points at alive until publishScan has returned.
  std::optional<RobotScan> scan() { return std::nullopt; }

 private:
  double x_ = 0, y_ = 0, theta_ = 0;
  Twist measured_;
};

double monotonicSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// An operator's address as the link's peer id (IPv4 address and port).
std::uint64_t peerOf(const sockaddr_in& a) {
  return (std::uint64_t{ntohl(a.sin_addr.s_addr)} << 16) | ntohs(a.sin_port);
}
sockaddr_in addressOf(std::uint64_t peer) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(static_cast<std::uint32_t>(peer >> 16));
  a.sin_port = htons(static_cast<std::uint16_t>(peer & 0xFFFF));
  return a;
}

volatile std::sig_atomic_t g_stop = 0;

int serve(int port, const std::string& key_file, std::uint32_t robot_id) {
  RobotLinkConfig config = baseConfig();
  config.robot_id = robot_id;
  if (!key_file.empty()) {
    std::string error;
    config.key = colav::link::readKeyFile(key_file, &error);
    if (!config.key) {
      std::fprintf(stderr, "example_robot: %s\n", error.c_str());
      return 2;
    }
  } else {
    std::fprintf(stderr,
                 "example_robot: warning: no --key: the link is not authenticated (anyone who "
                 "reaches it can read, drive and lock out): listening on 127.0.0.1 only\n");
  }
  // Non-blocking: poll can call a socket readable whose datagram the kernel then drops, and a
  // blocked read would hold up the control step, and with it the watchdog.
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::fprintf(stderr, "example_robot: no UDP socket: %s\n", std::strerror(errno));
    return 2;
  }
  sockaddr_in local{};
  local.sin_family = AF_INET;
  // Unkeyed, only this machine may reach the robot; keyed, every interface.
  local.sin_addr.s_addr = htonl(config.key ? INADDR_ANY : INADDR_LOOPBACK);
  local.sin_port = htons(static_cast<std::uint16_t>(port));
  socklen_t local_len = sizeof local;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_len) != 0) {
    std::fprintf(stderr, "example_robot: cannot serve UDP port %d: %s\n", port,
                 std::strerror(errno));
    close(fd);
    return 2;
  }
  RobotLink link(config, [fd](std::uint64_t peer, std::span<const std::uint8_t> bytes) {
    const sockaddr_in to = addressOf(peer);
    sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  });
  link.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  std::signal(SIGINT, [](int) { g_stop = 1; });
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  std::printf("serving the colav link on UDP port %d\n", ntohs(local.sin_port));
  std::fflush(stdout);

  Base base;
  std::vector<std::uint8_t> buffer(2048);  // larger than any valid datagram
  double last_step = monotonicSeconds();
  double next_step = last_step + kControlPeriodS;
  while (g_stop == 0) {
    // Read datagrams until the next control step; a step is never skipped for them, so a
    // flood cannot starve the watchdog.
    const double wait_s = next_step - monotonicSeconds();
    pollfd p{fd, POLLIN, 0};
    if (wait_s > 0 && poll(&p, 1, static_cast<int>(std::ceil(wait_s * 1000))) > 0) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = recvfrom(fd, buffer.data(), buffer.size(), 0,
                                 reinterpret_cast<sockaddr*>(&from), &len);
      if (n > 0) {
        link.receive({buffer.data(), static_cast<std::size_t>(n)}, peerOf(from),
                     monotonicSeconds());
      }
    }
    const double now = monotonicSeconds();
    if (now < next_step) continue;
    // The time the set-point is for is the time that really passed (capped), so the ramps and
    // the watchdog's braking keep the base's decelerations even when this loop falls behind.
    const double dt = std::min(now - last_step, 5 * kControlPeriodS);
    last_step = now;
    const Twist set = link.control(base.odometry(), now, dt);
    base.drive(set, dt);
    if (auto s = base.scan()) link.publishScan(*s);
    next_step += kControlPeriodS;
    if (next_step < now) next_step = now + kControlPeriodS;  // we fell behind: don't catch up
  }
  // Leaving: stop the motors.
  base.drive(Twist{}, kControlPeriodS);
  close(fd);
  return 0;
}

// The library's rules, checked without a network: an operator takes control, the robot speeds
// up no faster than its acceleration and never beyond its top speed, and stops by itself when
// the operator falls silent.
int selfTest() {
  std::vector<std::vector<std::uint8_t>> to_operator;
  RobotLinkConfig config = baseConfig();
  RobotLink robot(config, [&](std::uint64_t, std::span<const std::uint8_t> b) {
    to_operator.emplace_back(b.begin(), b.end());
  });
  colav::link::OperatorLink op(config.robot_id, std::nullopt);
  Base base;
  const std::uint64_t kOperator = 1;
  double t = 0;
  robot.receive(op.heartbeat(t), kOperator, t);
  const auto step = [&] {
    const Twist set = robot.control(base.odometry(), t, kControlPeriodS);
    base.drive(set, kControlPeriodS);
    for (const auto& d : to_operator) op.receive(d, t);
    to_operator.clear();
    t += kControlPeriodS;
    return set;
  };
  step();  // the robot's challenge: echo its session
  if (op.heartbeatDue()) robot.receive(op.heartbeat(t), kOperator, t);
  step();  // the robot's whole heartbeat: the handshake is done
  if (!op.connected()) {
    std::fprintf(stderr, "self-test: the operator never heard the robot's heartbeat\n");
    return 1;
  }
  double fastest = 0, previous = 0, steepest = 0;
  for (int i = 0; i < 50; ++i) {  // 1 s of commands asking for 10 m/s
    robot.receive(op.command({10.0, 0.0, 0.0}, true, t), kOperator, t);
    const double v = step().v;
    steepest = std::max(steepest, (v - previous) / kControlPeriodS);
    previous = v;
    fastest = std::max(fastest, v);
  }
  if (steepest > config.guard.limits.max_acc_mps2 + 1e-6) {
    std::fprintf(stderr, "self-test: sped up at %.3f m/s^2 (limit %.3f)\n", steepest,
                 config.guard.limits.max_acc_mps2);
    return 1;
  }
  if (fastest <= 0 || fastest > config.guard.limits.max_v_mps + 1e-9) {
    std::fprintf(stderr, "self-test: commanded 10 m/s, applied %.3f m/s (limit %.3f)\n", fastest,
                 config.guard.limits.max_v_mps);
    return 1;
  }
  const double silent_from = t;
  double stopped_after = -1;
  for (int i = 0; i < 100 && stopped_after < 0; ++i) {  // the operator falls silent
    if (step().isZero()) stopped_after = t - silent_from;
  }
  const double bound = config.guard.watchdog_s +
                       config.guard.limits.max_v_mps / config.guard.limits.max_acc_mps2 +
                       2 * kControlPeriodS;
  if (stopped_after < 0 || stopped_after > bound) {
    std::fprintf(stderr, "self-test: silent operator, robot stopped after %.3f s (bound %.3f s)\n",
                 stopped_after, bound);
    return 1;
  }
  std::printf("self-test passed: top speed %.3f m/s (limit %.3f), acceleration at most %.3f "
              "m/s^2 (limit %.3f), stopped %.3f s after the operator fell silent (bound %.3f s)\n",
              fastest, config.guard.limits.max_v_mps, steepest, config.guard.limits.max_acc_mps2,
              stopped_after, bound);
  return 0;
}

/// `text` as a whole number in [lo, hi], or nothing.
std::optional<long> wholeNumber(const char* text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) return std::nullopt;
  return v;
}

int usage(const char* problem) {
  if (problem != nullptr) std::fprintf(stderr, "example_robot: %s\n", problem);
  std::fprintf(stderr,
               "usage: example_robot --port PORT [--key FILE] [--robot-id N] | --self-test\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<long> port;
  std::string key_file;
  std::uint32_t robot_id = baseConfig().robot_id;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--self-test") return selfTest();
    if (i + 1 >= argc) return usage(("unknown option or missing value: " + a).c_str());
    const char* value = argv[++i];
    if (a == "--port") {
      port = wholeNumber(value, 0, 65535);
      if (!port) return usage("--port takes a number from 0 (any free port) to 65535");
    } else if (a == "--key") {
      key_file = value;
    } else if (a == "--robot-id") {
      const auto id = wholeNumber(value, 0, 0xFFFFFFFFL);
      if (!id) return usage("--robot-id takes a number from 0 to 4294967295");
      robot_id = static_cast<std::uint32_t>(*id);
    } else {
      return usage(("unknown option: " + a).c_str());
    }
  }
  if (!port) return usage(nullptr);
  return serve(static_cast<int>(*port), key_file, robot_id);
}
