#pragma once

// The colav robot link: datagrams between an operator (the studio, the headless runner) and a
// robot. Plain C++ (no sockets, no Qt), so a robot's own software can link it. The layout, byte
// by byte, is in core/link/PROTOCOL.md; this file and protocol.cpp are its one implementation.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace colav::link {

inline constexpr std::uint32_t kMagic = 0x564C4F43;  ///< "COLV" on the wire
inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::size_t kHeaderBytes = 36;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kTagBytes = 16;  ///< HMAC-SHA256, truncated
inline constexpr std::size_t kMaxDatagramBytes = 1200;
/// Beams in one scan segment: the largest count that keeps a keyed segment within 1,200 bytes.
inline constexpr std::size_t kMaxBeamsPerSegment = 500;
inline constexpr std::uint16_t kRangeNoReturn = 0xFFFF;  ///< no echo within the maximum range
inline constexpr std::uint16_t kRangeInvalid = 0xFFFE;   ///< a reading the sensor flags as bad
inline constexpr std::uint16_t kRangeMaxMm = 0xFFFD;     ///< the largest range that can be sent

enum class MessageType : std::uint8_t {
  kHeartbeat = 1,
  kVelocityCommand = 2,
  kEmergencyStop = 3,
  kEmergencyRelease = 4,
  kOdometry = 5,
  kScanSegment = 6,
  kNotice = 7,
};
inline constexpr int kMessageTypes = 8;  ///< type values are below this
[[nodiscard]] const char* toString(MessageType type);

/// Header flags.
inline constexpr std::uint16_t kFlagAuthenticated = 1u << 0;  ///< an HMAC tag, not a CRC, ends it

/// Who sent a heartbeat.
enum class Role : std::uint8_t { kOperator = 1, kRobot = 2 };

/// The robot's state as it reports it.
enum class RobotState : std::uint8_t {
  kIdle = 0,          ///< at rest, nobody driving
  kDriven = 1,        ///< following an operator's commands
  kWatchdogStop = 2,  ///< commands stopped coming: braking, or at rest after it
  kEmergencyStop = 3, ///< latched until an operator releases it
  kCollided = 4,      ///< a simulated robot touched an obstacle
};
[[nodiscard]] const char* toString(RobotState state);

/// Heartbeat capability bits.
inline constexpr std::uint16_t kCapOmni = 1u << 0;       ///< takes a sideways velocity
inline constexpr std::uint16_t kCapSimulated = 1u << 1;  ///< a simulator: reports collisions
inline constexpr std::uint16_t kCapKeyed = 1u << 2;      ///< accepts only authenticated commands

/// The fields every datagram starts with.
struct Header {
  std::uint8_t version = kVersion;
  MessageType type = MessageType::kHeartbeat;
  std::uint16_t flags = 0;
  std::uint32_t robot_id = 0;
  std::uint64_t session = 0;   ///< random per process start of the sender
  std::uint32_t sequence = 0;  ///< per sender and message type, from 1
  std::uint64_t stamp_ns = 0;  ///< the sender's monotonic clock
};

/// Motion limits a robot advertises (and enforces).
struct Limits {
  double max_v_mps = 0.0;
  double max_vy_mps = 0.0;
  double max_omega_radps = 0.0;
  double max_acc_mps2 = 0.0;
  double max_acc_rot_radps2 = 0.0;
};

/// Heartbeat flags.
inline constexpr std::uint8_t kBeatChallenge = 1u << 0;  ///< robot: "echo my session to be heard"

/// The handshake rides on heartbeats (PROTOCOL.md, *Handshake*): each side echoes the other's
/// session and newest stamp, so a heartbeat recorded before either side's process started
/// echoes nothing current and opens nothing.
struct Heartbeat {
  Role role = Role::kOperator;
  RobotState state = RobotState::kIdle;
  std::uint16_t capabilities = 0;
  Limits limits;                  ///< a robot's; zero from an operator (and in a challenge)
  std::uint32_t watchdog_ms = 0;  ///< a robot's watchdog time
  std::uint64_t controller_session = 0;  ///< robot: the operator in control (0: none)
  std::uint64_t echo_session = 0;  ///< the session of the peer this answers (0: none known)
  /// The newest stamp heard from that peer's session (an operator: of any robot datagram; the
  /// robot: of the operator's heartbeat it answers).
  std::uint64_t echo_stamp_ns = 0;
  std::uint8_t flags = 0;
};

/// Command flags.
inline constexpr std::uint8_t kCmdDeadman = 1u << 0;         ///< a person (or the planner) holds it
inline constexpr std::uint8_t kCmdReleaseControl = 1u << 1;  ///< this operator hands back control

struct VelocityCommand {
  double v = 0.0, vy = 0.0, omega = 0.0;
  std::uint8_t flags = 0;
  std::uint64_t robot_session = 0;  ///< the robot session the command is meant for
  /// The stamp of the newest datagram the operator had from that robot session when it made
  /// this: the robot times the command by its own clock, no offset to estimate.
  std::uint64_t echo_stamp_ns = 0;
};

struct EmergencyStop {
  std::uint64_t robot_session = 0;  ///< 0: whichever
};
struct EmergencyRelease {
  std::uint64_t robot_session = 0;  ///< must be the robot's current session
  std::uint32_t latch = 0;          ///< the latch it releases (odometry's latch counter)
  std::uint64_t echo_stamp_ns = 0;  ///< as a command's
};

/// Odometry flags.
inline constexpr std::uint8_t kOdoCollided = 1u << 0;
inline constexpr std::uint8_t kOdoEmergencyLatched = 1u << 1;
/// The applied command differs from the asked.
inline constexpr std::uint8_t kOdoClamped = 1u << 2;

struct Odometry {
  double x = 0.0, y = 0.0, theta = 0.0;
  double v = 0.0, vy = 0.0, omega = 0.0;                        ///< measured
  double applied_v = 0.0, applied_vy = 0.0, applied_omega = 0.0;  ///< the set-point in force
  RobotState state = RobotState::kIdle;
  std::uint8_t flags = 0;
  std::uint32_t echo_sequence = 0;  ///< the last accepted command's sequence (0: none)
  std::uint64_t echo_stamp_ns = 0;  ///< and its sender's stamp, for the round-trip time
  std::uint64_t controller_session = 0;  ///< the operator in control (0: none)
  std::uint16_t clearance_mm = kRangeNoReturn;  ///< a simulator's true clearance (0xFFFF: none)
  std::uint32_t latch = 0;  ///< emergency stops latched since the robot started (the current one)
  std::uint64_t latched_by = 0;  ///< the operator session that latched it (0: unsigned or none)
};

/// One segment of a laser scan: beams [first_beam, first_beam + ranges.size()) of beam_count.
struct ScanSegment {
  std::uint32_t scan_id = 0;
  std::uint16_t segment = 0;
  std::uint16_t segments = 1;
  std::uint64_t scan_stamp_ns = 0;  ///< the robot's clock when the scan was taken
  double x = 0.0, y = 0.0, theta = 0.0;  ///< odometry pose then
  double v = 0.0, vy = 0.0, omega = 0.0;  ///< measured velocity then
  double angle_min = 0.0, angle_increment = 0.0, range_max = 0.0;  ///< robot frame, rad / m
  double mount_x = 0.0, mount_y = 0.0, mount_theta = 0.0;
  std::uint16_t beam_count = 0;
  std::uint16_t first_beam = 0;
  std::vector<std::uint16_t> ranges_mm;
};

/// Why a robot did not do what an operator asked.
enum class NoticeCode : std::uint8_t {
  kControlHeld = 1,          ///< another operator is in control
  kEmergencyLatched = 2,     ///< commands wait for the emergency stop's release
  kUnsignedRefused = 3,      ///< the robot is keyed; an unauthenticated datagram was refused
  kWrongSession = 4,         ///< a command for an earlier session of the robot
  kStale = 5,                ///< its sequence was not newer than one already taken (a replay,
                             ///< or someone else sending as this session)
  kLate = 6,                 ///< older than the robot's watchdog time when it came
  kNotEstablished = 7,       ///< a command or release before the handshake (echo the session)
  kNotYours = 8,             ///< a release of a stop another operator latched, or a past latch
};
[[nodiscard]] const char* toString(NoticeCode code);

struct Notice {
  NoticeCode code = NoticeCode::kControlHeld;
  std::uint64_t holder_session = 0;  ///< for kControlHeld: who holds control (established
                                     ///< operators only; a refusal says nothing more)
};

using Payload = std::variant<Heartbeat, VelocityCommand, EmergencyStop, EmergencyRelease, Odometry,
                             ScanSegment, Notice>;

struct Message {
  Header header;
  Payload payload;
};

/// A pre-shared key (any length, 16 bytes or more), as read from a key file.
struct Key {
  std::vector<std::uint8_t> bytes;
};

/// The longest key file read (a key longer than a hash block gains nothing).
inline constexpr std::size_t kMaxKeyFileBytes = 4096;

/// Reads a key file (a regular file of at most kMaxKeyFileBytes): its bytes, less one trailing
/// newline; an error names the file and why.
[[nodiscard]] std::optional<Key> readKeyFile(const std::string& path, std::string* error);

/// Why a datagram was not decoded.
enum class DecodeError {
  kNone,
  kTooShort,     ///< shorter than a header and trailer, or than its payload length says
  kBadMagic,
  kBadVersion,
  kBadType,
  kBadLength,    ///< the payload length does not fit the type, or the datagram's size
  kBadChecksum,  ///< the CRC-32 does not match
  kBadTag,       ///< the HMAC tag does not verify (or a keyed datagram without a key)
  kMalformed,    ///< a field out of its range (a NaN, a segment index past the count, ...)
};
[[nodiscard]] const char* toString(DecodeError error);

/// The type number a payload goes on the wire with (the variant follows the type numbers).
[[nodiscard]] inline MessageType typeOf(const Payload& p) {
  return static_cast<MessageType>(p.index() + 1);
}

/// Encodes `message` into at most kMaxDatagramBytes: with an HMAC tag when `key` is given (and
/// the authenticated flag set), else a CRC-32. Empty when the payload does not fit (a segment
/// of more than kMaxBeamsPerSegment beams) or holds a non-finite number.
[[nodiscard]] std::vector<std::uint8_t> encode(const Message& message, const Key* key);

struct Decoded {
  DecodeError error = DecodeError::kNone;
  Message message;
  bool authenticated = false;  ///< the tag verified with the key
};

/// Decodes one datagram. With `key`, an authenticated datagram must verify; an unauthenticated
/// one decodes (authenticated = false) and the caller decides what it may do.
[[nodiscard]] Decoded decode(std::span<const std::uint8_t> datagram, const Key* key);

/// Splits the beams of a scan into segments of at most kMaxBeamsPerSegment (`proto` gives every
/// field but the beams and segment numbers).
[[nodiscard]] std::vector<ScanSegment> splitScan(const ScanSegment& proto,
                                                 std::span<const std::uint16_t> ranges_mm);

/// A range in metres on the wire: NaN and negative as invalid, +inf or beyond `range_max` as no
/// return.
[[nodiscard]] std::uint16_t rangeToMm(double range_m, double range_max_m);
/// And back: invalid as NaN, no return as +inf.
[[nodiscard]] double rangeFromMm(std::uint16_t mm);

/// Seconds to the nanoseconds of a stamp (0 below zero, or not finite).
[[nodiscard]] std::uint64_t toNanoseconds(double s);
/// A stamp's nanoseconds as seconds.
[[nodiscard]] inline double toSeconds(std::uint64_t ns) { return static_cast<double>(ns) * 1e-9; }
/// Whether a stamp of our own clock, echoed back by the peer, is at most `max_age_s` old at our
/// time `now_s` (and not ahead of it): what the peer sent was made within that time.
[[nodiscard]] inline bool echoFresh(std::uint64_t echo_ns, double now_s, double max_age_s) {
  const double age = now_s - toSeconds(echo_ns);
  return age >= -1e-6 && age <= max_age_s;
}

}  // namespace colav::link
