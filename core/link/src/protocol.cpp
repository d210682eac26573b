#include "colav/link/protocol.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

namespace colav::link {
namespace {

// Payload sizes (PROTOCOL.md).
constexpr std::size_t kHeartbeatBytes = 56;
constexpr std::size_t kCommandBytes = 32;
constexpr std::size_t kStopBytes = 8;
constexpr std::size_t kReleaseBytes = 24;
constexpr std::size_t kOdometryBytes = 88;
constexpr std::size_t kSegmentFixedBytes = 84;
constexpr std::size_t kNoticeBytes = 16;

/// Little-endian writer, field by field.
class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  /// A number that cannot be sent (not finite, or beyond a float's range) marks it bad.
  void f32(double v) {
    if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max()) bad_ = true;
    u32(std::bit_cast<std::uint32_t>(static_cast<float>(v)));
  }
  void f64(double v) {
    if (!std::isfinite(v)) bad_ = true;
    u64(std::bit_cast<std::uint64_t>(v));
  }
  [[nodiscard]] bool bad() const { return bad_; }
  void zeros(int n) { out_.insert(out_.end(), static_cast<std::size_t>(n), 0); }

 private:
  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& out_;
  bool bad_ = false;
};

/// Little-endian reader over a span whose size the caller has checked; a non-finite float
/// marks the read as malformed.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return in_[pos_++]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  double f32() { return finite(std::bit_cast<float>(u32())); }
  double f64() { return finite(std::bit_cast<double>(u64())); }
  /// Reserved bytes: zero, or the datagram is malformed (so a later version can give them a use).
  void reserved(int n) {
    for (int i = 0; i < n; ++i) {
      if (in_[pos_++] != 0) bad_ = true;
    }
  }
  [[nodiscard]] bool bad() const { return bad_; }
  void fail() { bad_ = true; }

 private:
  std::uint64_t le(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * i);
    return v;
  }
  double finite(double v) {
    if (!std::isfinite(v)) bad_ = true;
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool bad_ = false;
};

std::array<std::uint8_t, 32> hmac(const Key& key, std::span<const std::uint8_t> data) {
  std::array<std::uint8_t, 32> tag{};
  unsigned int len = 0;
  HMAC(EVP_sha256(), key.bytes.data(), static_cast<int>(key.bytes.size()), data.data(), data.size(),
       tag.data(), &len);
  return tag;
}

std::uint32_t crc(std::span<const std::uint8_t> data) {
  return static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), data.data(), static_cast<uInt>(data.size())));
}

// Encoders of the payloads; false when a field cannot be sent.
bool put(Writer& w, const Heartbeat& m) {
  const Limits& l = m.limits;
  w.u8(static_cast<std::uint8_t>(m.role));
  w.u8(static_cast<std::uint8_t>(m.state));
  w.u16(m.capabilities);
  w.f32(l.max_v_mps);
  w.f32(l.max_vy_mps);
  w.f32(l.max_omega_radps);
  w.f32(l.max_acc_mps2);
  w.f32(l.max_acc_rot_radps2);
  w.u32(m.watchdog_ms);
  w.u64(m.controller_session);
  w.u64(m.echo_session);
  w.u64(m.echo_stamp_ns);
  w.u8(m.flags);
  w.zeros(3);
  return true;
}
bool put(Writer& w, const VelocityCommand& m) {
  w.f32(m.v);
  w.f32(m.vy);
  w.f32(m.omega);
  w.u8(m.flags);
  w.zeros(3);
  w.u64(m.robot_session);
  w.u64(m.echo_stamp_ns);
  return true;
}
bool put(Writer& w, const EmergencyStop& m) {
  w.u64(m.robot_session);
  return true;
}
bool put(Writer& w, const EmergencyRelease& m) {
  w.u64(m.robot_session);
  w.u32(m.latch);
  w.zeros(4);
  w.u64(m.echo_stamp_ns);
  return true;
}
bool put(Writer& w, const Odometry& m) {
  w.f64(m.x);
  w.f64(m.y);
  w.f64(m.theta);
  w.f32(m.v);
  w.f32(m.vy);
  w.f32(m.omega);
  w.f32(m.applied_v);
  w.f32(m.applied_vy);
  w.f32(m.applied_omega);
  w.u8(static_cast<std::uint8_t>(m.state));
  w.u8(m.flags);
  w.u16(m.clearance_mm);
  w.u32(m.echo_sequence);
  w.u64(m.echo_stamp_ns);
  w.u64(m.controller_session);
  w.u32(m.latch);
  w.zeros(4);
  w.u64(m.latched_by);
  return true;
}
bool put(Writer& w, const ScanSegment& m) {
  const std::size_t n = m.ranges_mm.size();
  if (n > kMaxBeamsPerSegment || m.segment >= m.segments ||
      static_cast<std::size_t>(m.first_beam) + n > m.beam_count) {
    return false;
  }
  w.u32(m.scan_id);
  w.u16(m.segment);
  w.u16(m.segments);
  w.u64(m.scan_stamp_ns);
  w.f64(m.x);
  w.f64(m.y);
  w.f64(m.theta);
  w.f32(m.v);
  w.f32(m.vy);
  w.f32(m.omega);
  w.f32(m.angle_min);
  w.f32(m.angle_increment);
  w.f32(m.range_max);
  w.f32(m.mount_x);
  w.f32(m.mount_y);
  w.f32(m.mount_theta);
  w.u16(m.beam_count);
  w.u16(m.first_beam);
  w.u16(static_cast<std::uint16_t>(n));
  w.zeros(2);
  for (const std::uint16_t r : m.ranges_mm) w.u16(r);
  return true;
}
bool put(Writer& w, const Notice& m) {
  w.u8(static_cast<std::uint8_t>(m.code));
  w.zeros(7);
  w.u64(m.holder_session);
  return true;
}

// Decoders: `r` holds exactly the payload (its size checked against the type).
Heartbeat getHeartbeat(Reader& r) {
  Heartbeat m;
  const std::uint8_t role = r.u8(), state = r.u8();
  if (role < 1 || role > 2 || state > 4) r.fail();
  m.role = static_cast<Role>(role);
  m.state = static_cast<RobotState>(state);
  m.capabilities = r.u16();
  if ((m.capabilities & ~(kCapOmni | kCapSimulated | kCapKeyed)) != 0) r.fail();  // reserved bits
  m.limits.max_v_mps = r.f32();
  m.limits.max_vy_mps = r.f32();
  m.limits.max_omega_radps = r.f32();
  m.limits.max_acc_mps2 = r.f32();
  m.limits.max_acc_rot_radps2 = r.f32();
  m.watchdog_ms = r.u32();
  m.controller_session = r.u64();
  m.echo_session = r.u64();
  m.echo_stamp_ns = r.u64();
  m.flags = r.u8();
  if ((m.flags & ~kBeatChallenge) != 0) r.fail();
  r.reserved(3);
  return m;
}
VelocityCommand getCommand(Reader& r) {
  VelocityCommand m;
  m.v = r.f32();
  m.vy = r.f32();
  m.omega = r.f32();
  m.flags = r.u8();
  if ((m.flags & ~(kCmdDeadman | kCmdReleaseControl)) != 0) r.fail();
  r.reserved(3);
  m.robot_session = r.u64();
  m.echo_stamp_ns = r.u64();
  return m;
}
Odometry getOdometry(Reader& r) {
  Odometry m;
  m.x = r.f64();
  m.y = r.f64();
  m.theta = r.f64();
  m.v = r.f32();
  m.vy = r.f32();
  m.omega = r.f32();
  m.applied_v = r.f32();
  m.applied_vy = r.f32();
  m.applied_omega = r.f32();
  const std::uint8_t state = r.u8();
  if (state > 4) r.fail();
  m.state = static_cast<RobotState>(state);
  m.flags = r.u8();
  if ((m.flags & ~(kOdoCollided | kOdoEmergencyLatched | kOdoClamped)) != 0) r.fail();
  m.clearance_mm = r.u16();
  m.echo_sequence = r.u32();
  m.echo_stamp_ns = r.u64();
  m.controller_session = r.u64();
  m.latch = r.u32();
  r.reserved(4);
  m.latched_by = r.u64();
  return m;
}
ScanSegment getSegment(Reader& r, std::size_t beams) {
  ScanSegment m;
  m.scan_id = r.u32();
  m.segment = r.u16();
  m.segments = r.u16();
  m.scan_stamp_ns = r.u64();
  m.x = r.f64();
  m.y = r.f64();
  m.theta = r.f64();
  m.v = r.f32();
  m.vy = r.f32();
  m.omega = r.f32();
  m.angle_min = r.f32();
  m.angle_increment = r.f32();
  m.range_max = r.f32();
  m.mount_x = r.f32();
  m.mount_y = r.f32();
  m.mount_theta = r.f32();
  m.beam_count = r.u16();
  m.first_beam = r.u16();
  const std::uint16_t count = r.u16();
  r.reserved(2);
  if (count != beams || m.segment >= m.segments ||
      static_cast<std::size_t>(m.first_beam) + count > m.beam_count || !(m.range_max > 0.0)) {
    r.fail();
    return m;
  }
  m.ranges_mm.resize(count);
  for (auto& v : m.ranges_mm) v = r.u16();
  return m;
}
Notice getNotice(Reader& r) {
  Notice m;
  const std::uint8_t code = r.u8();
  if (code < 1 || code > 8) r.fail();
  m.code = static_cast<NoticeCode>(code);
  r.reserved(7);
  m.holder_session = r.u64();
  return m;
}

/// The payload size a type must have (for a scan segment: with `beams` beams).
std::size_t payloadBytes(MessageType type, std::size_t beams) {
  switch (type) {
    case MessageType::kHeartbeat:
      return kHeartbeatBytes;
    case MessageType::kVelocityCommand:
      return kCommandBytes;
    case MessageType::kEmergencyStop:
      return kStopBytes;
    case MessageType::kEmergencyRelease:
      return kReleaseBytes;
    case MessageType::kOdometry:
      return kOdometryBytes;
    case MessageType::kScanSegment:
      return kSegmentFixedBytes + 2 * beams;
    case MessageType::kNotice:
      return kNoticeBytes;
  }
  return 0;
}

}  // namespace

const char* toString(MessageType type) {
  switch (type) {
    case MessageType::kHeartbeat:
      return "heartbeat";
    case MessageType::kVelocityCommand:
      return "velocity command";
    case MessageType::kEmergencyStop:
      return "emergency stop";
    case MessageType::kEmergencyRelease:
      return "emergency release";
    case MessageType::kOdometry:
      return "odometry";
    case MessageType::kScanSegment:
      return "scan segment";
    case MessageType::kNotice:
      return "notice";
  }
  return "unknown";
}

const char* toString(RobotState state) {
  switch (state) {
    case RobotState::kIdle:
      return "idle";
    case RobotState::kDriven:
      return "driven";
    case RobotState::kWatchdogStop:
      return "watchdog stop";
    case RobotState::kEmergencyStop:
      return "emergency stop";
    case RobotState::kCollided:
      return "collided";
  }
  return "unknown";
}

const char* toString(NoticeCode code) {
  switch (code) {
    case NoticeCode::kControlHeld:
      return "another operator is in control";
    case NoticeCode::kEmergencyLatched:
      return "the emergency stop is latched";
    case NoticeCode::kUnsignedRefused:
      return "the robot is keyed: unauthenticated datagram refused";
    case NoticeCode::kWrongSession:
      return "a command for another session of the robot";
    case NoticeCode::kStale:
      return "refused as stale: its sequence was not newer (a replay, or another sender using this "
             "session)";
    case NoticeCode::kLate:
      return "refused as late: older than the robot's watchdog time when it arrived";
    case NoticeCode::kNotEstablished:
      return "refused before the handshake: the robot waits for a heartbeat echoing its session";
    case NoticeCode::kNotYours:
      return "release refused: another operator latched this stop, or it names an earlier one";
  }
  return "unknown";
}

const char* toString(DecodeError error) {
  switch (error) {
    case DecodeError::kNone:
      return "ok";
    case DecodeError::kTooShort:
      return "too short";
    case DecodeError::kBadMagic:
      return "bad magic number";
    case DecodeError::kBadVersion:
      return "unsupported version";
    case DecodeError::kBadType:
      return "unknown message type";
    case DecodeError::kBadLength:
      return "payload length does not fit";
    case DecodeError::kBadChecksum:
      return "CRC-32 mismatch";
    case DecodeError::kBadTag:
      return "authentication tag does not verify";
    case DecodeError::kMalformed:
      return "malformed field";
  }
  return "unknown";
}

std::optional<Key> readKeyFile(const std::string& path, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<Key> {
    if (error) *error = path + ": " + why;
    return std::nullopt;
  };
  // Only a regular file, opened without blocking (a named pipe would wait for a writer) and
  // read no further than a key can be long: /dev/zero is no key.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(std::string("cannot read the key file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("the key file is not a regular file");
  }
  if (st.st_size > static_cast<off_t>(kMaxKeyFileBytes)) {
    ::close(fd);
    return fail("a key file holds at most " + std::to_string(kMaxKeyFileBytes) +
                " bytes, this one " + std::to_string(st.st_size));
  }
  Key key;
  key.bytes.resize(kMaxKeyFileBytes + 1);
  std::size_t got = 0;
  for (;;) {
    const ssize_t n = ::read(fd, key.bytes.data() + got, key.bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return fail("cannot read the key file: " + why);
    }
    if (n == 0 || (got += static_cast<std::size_t>(n)) == key.bytes.size()) break;
  }
  ::close(fd);
  if (got > kMaxKeyFileBytes)
    return fail("the key file grew past " + std::to_string(kMaxKeyFileBytes) + " bytes");
  key.bytes.resize(got);
  // One trailing newline (LF, or CR LF) is not part of the key.
  if (!key.bytes.empty() && key.bytes.back() == '\n') {
    key.bytes.pop_back();
    if (!key.bytes.empty() && key.bytes.back() == '\r') key.bytes.pop_back();
  }
  if (key.bytes.size() < 16) {
    return fail("a key needs at least 16 bytes, this one has " + std::to_string(key.bytes.size()));
  }
  return key;
}

std::vector<std::uint8_t> encode(const Message& message, const Key* key) {
  std::vector<std::uint8_t> out;
  out.reserve(kMaxDatagramBytes);
  Writer w(out);
  const Header& h = message.header;
  w.u32(kMagic);
  w.u8(h.version);
  w.u8(static_cast<std::uint8_t>(typeOf(message.payload)));
  const std::uint16_t flags =
      key ? (h.flags | kFlagAuthenticated) : (h.flags & ~kFlagAuthenticated);
  w.u16(flags);
  w.u32(h.robot_id);
  w.u64(h.session);
  w.u32(h.sequence);
  w.u64(h.stamp_ns);
  w.zeros(4);  // the payload length, filled in below; reserved
  const bool ok = std::visit([&w](const auto& p) { return put(w, p); }, message.payload);
  if (!ok || w.bad()) return {};
  const std::size_t length = out.size() - kHeaderBytes;
  out[32] = static_cast<std::uint8_t>(length);
  out[33] = static_cast<std::uint8_t>(length >> 8);
  if (key) {
    const auto tag = hmac(*key, out);
    out.insert(out.end(), tag.begin(), tag.begin() + kTagBytes);
  } else {
    const std::uint32_t c = crc(out);
    Writer(out).u32(c);
  }
  if (out.size() > kMaxDatagramBytes) return {};
  return out;
}

Decoded decode(std::span<const std::uint8_t> datagram, const Key* key) {
  Decoded d;
  if (datagram.size() < kHeaderBytes + kCrcBytes) {
    d.error = DecodeError::kTooShort;
    return d;
  }
  Reader r(datagram);
  if (r.u32() != kMagic) {
    d.error = DecodeError::kBadMagic;
    return d;
  }
  Header& h = d.message.header;
  h.version = r.u8();
  const std::uint8_t type = r.u8();
  h.flags = r.u16();
  h.robot_id = r.u32();
  h.session = r.u64();
  h.sequence = r.u32();
  h.stamp_ns = r.u64();
  const std::size_t length = r.u16();
  const std::uint16_t reserved = r.u16();
  if (h.version != kVersion) {
    d.error = DecodeError::kBadVersion;
    return d;
  }
  if (type < 1 || type >= kMessageTypes) {
    d.error = DecodeError::kBadType;
    return d;
  }
  h.type = static_cast<MessageType>(type);
  const bool signed_ = (h.flags & kFlagAuthenticated) != 0;
  const std::size_t trailer = signed_ ? kTagBytes : kCrcBytes;
  if (datagram.size() < kHeaderBytes + length + trailer) {
    d.error = DecodeError::kTooShort;
    return d;
  }
  if (datagram.size() != kHeaderBytes + length + trailer || datagram.size() > kMaxDatagramBytes) {
    d.error = DecodeError::kBadLength;
    return d;
  }
  // The trailer first: nothing of an unverified datagram is read beyond its header.
  const auto body = datagram.first(kHeaderBytes + length);
  const auto trail = datagram.subspan(kHeaderBytes + length);
  if (signed_) {
    if (key == nullptr) {
      d.error = DecodeError::kBadTag;  // we cannot check it, so we cannot trust it
      return d;
    }
    const auto tag = hmac(*key, body);
    if (CRYPTO_memcmp(tag.data(), trail.data(), kTagBytes) != 0) {
      d.error = DecodeError::kBadTag;
      return d;
    }
    d.authenticated = true;
  } else {
    Reader t(trail);
    if (t.u32() != crc(body)) {
      d.error = DecodeError::kBadChecksum;
      return d;
    }
  }
  if (reserved != 0 || (h.flags & ~kFlagAuthenticated) != 0) {
    d.error = DecodeError::kMalformed;
    return d;
  }
  // Scan segments carry their beam count at a fixed place: size the payload by it.
  std::size_t beams = 0;
  if (h.type == MessageType::kScanSegment) {
    if (length < kSegmentFixedBytes) {
      d.error = DecodeError::kBadLength;
      return d;
    }
    const std::size_t at = kHeaderBytes + kSegmentFixedBytes - 4;
    beams = static_cast<std::size_t>(datagram[at]) |
            static_cast<std::size_t>(datagram[at + 1]) << 8;
    if (beams > kMaxBeamsPerSegment) {
      d.error = DecodeError::kMalformed;
      return d;
    }
  }
  if (length != payloadBytes(h.type, beams)) {
    d.error = DecodeError::kBadLength;
    return d;
  }
  Reader p(datagram.subspan(kHeaderBytes, length));
  switch (h.type) {
    case MessageType::kHeartbeat:
      d.message.payload = getHeartbeat(p);
      break;
    case MessageType::kVelocityCommand:
      d.message.payload = getCommand(p);
      break;
    case MessageType::kEmergencyStop:
      d.message.payload = EmergencyStop{p.u64()};
      break;
    case MessageType::kEmergencyRelease: {
      EmergencyRelease release;
      release.robot_session = p.u64();
      release.latch = p.u32();
      p.reserved(4);
      release.echo_stamp_ns = p.u64();
      d.message.payload = release;
      break;
    }
    case MessageType::kOdometry:
      d.message.payload = getOdometry(p);
      break;
    case MessageType::kScanSegment:
      d.message.payload = getSegment(p, beams);
      break;
    case MessageType::kNotice:
      d.message.payload = getNotice(p);
      break;
  }
  if (p.bad()) d.error = DecodeError::kMalformed;
  return d;
}

std::vector<ScanSegment> splitScan(const ScanSegment& proto,
                                   std::span<const std::uint16_t> ranges_mm) {
  std::vector<ScanSegment> out;
  const std::size_t n = ranges_mm.size();
  if (n > 0xFFFF) return out;
  const std::size_t parts =
      std::max<std::size_t>(1, (n + kMaxBeamsPerSegment - 1) / kMaxBeamsPerSegment);
  // Equal shares, so no segment is a small remainder.
  const std::size_t share = (n + parts - 1) / parts;
  for (std::size_t k = 0; k < parts; ++k) {
    ScanSegment s = proto;
    s.segment = static_cast<std::uint16_t>(k);
    s.segments = static_cast<std::uint16_t>(parts);
    s.beam_count = static_cast<std::uint16_t>(n);
    const std::size_t first = std::min(n, k * share);
    const std::size_t last = std::min(n, first + share);
    s.first_beam = static_cast<std::uint16_t>(first);
    s.ranges_mm.assign(ranges_mm.begin() + static_cast<std::ptrdiff_t>(first),
                       ranges_mm.begin() + static_cast<std::ptrdiff_t>(last));
    out.push_back(std::move(s));
  }
  return out;
}

std::uint16_t rangeToMm(double range_m, double range_max_m) {
  if (std::isnan(range_m) || range_m <= 0.0) return kRangeInvalid;
  if (range_m > range_max_m || std::isinf(range_m)) return kRangeNoReturn;
  const double mm = std::round(range_m * 1000.0);
  return mm > kRangeMaxMm ? kRangeNoReturn : static_cast<std::uint16_t>(mm);
}

std::uint64_t toNanoseconds(double s) {
  return s > 0.0 && std::isfinite(s) ? static_cast<std::uint64_t>(std::llround(s * 1e9)) : 0;
}

double rangeFromMm(std::uint16_t mm) {
  if (mm == kRangeInvalid) return std::numeric_limits<double>::quiet_NaN();
  if (mm == kRangeNoReturn) return std::numeric_limits<double>::infinity();
  return static_cast<double>(mm) / 1000.0;
}

}  // namespace colav::link
