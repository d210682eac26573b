#include "colav/link/endpoint.hpp"

#include <openssl/rand.h>

#include <random>

namespace colav::link {

std::uint64_t randomSession() {
  std::uint64_t s = 0;
  while (s == 0) {
    std::array<unsigned char, 8> b{};
    if (RAND_bytes(b.data(), static_cast<int>(b.size())) != 1) {
      std::random_device rd;  // OpenSSL's generator failed: the system's
      for (auto& c : b) c = static_cast<unsigned char>(rd());
    }
    for (int i = 0; i < 8; ++i)
      s |= static_cast<std::uint64_t>(b[static_cast<size_t>(i)]) << (8 * i);
  }
  return s;
}

Endpoint::Endpoint(std::uint32_t robot_id, std::optional<Key> key, std::uint64_t session)
    : robot_id_(robot_id), key_(std::move(key)), session_(session) {}

std::vector<std::uint8_t> Endpoint::make(const Payload& payload, std::uint64_t stamp_ns) {
  Message m;
  m.header.type = typeOf(payload);
  m.header.robot_id = robot_id_;
  m.header.session = session_;
  m.header.sequence = ++next_sequence_[static_cast<std::size_t>(m.header.type)];
  m.header.stamp_ns = stamp_ns;
  m.payload = payload;
  return encode(m, key_ ? &*key_ : nullptr);
}

std::vector<std::uint8_t> Endpoint::refusal(NoticeCode code, std::uint32_t robot_id) {
  Message m;
  m.header.type = MessageType::kNotice;
  m.header.robot_id = robot_id;
  m.payload = Notice{code, 0};
  return encode(m, nullptr);
}

std::optional<Accepted> Endpoint::refuse(Refused::Why why, const Header& h) {
  refused_ = {why, h.robot_id, h.type};
  return std::nullopt;
}

std::optional<Accepted> Endpoint::accept(std::span<const std::uint8_t> datagram) {
  const Decoded d = decode(datagram, key_ ? &*key_ : nullptr);
  const Header& h = d.message.header;
  switch (d.error) {
    case DecodeError::kNone:
      break;
    case DecodeError::kTooShort:
      ++counters_.too_short;
      return refuse(Refused::Why::kUndecodable, {});
    case DecodeError::kBadChecksum:
      ++counters_.bad_checksum;
      return refuse(Refused::Why::kUndecodable, {});
    case DecodeError::kBadTag:
      // The header was read (its tag covers it, so it may be forged): enough to answer.
      ++counters_.bad_tag;
      return refuse(Refused::Why::kUnauthenticated, h);
    default:
      ++counters_.malformed;
      return refuse(Refused::Why::kUndecodable, {});
  }
  if (h.robot_id != robot_id_) {
    ++counters_.wrong_robot;
    return refuse(Refused::Why::kWrongRobot, h);
  }
  if (h.session == 0) {
    // Session 0 is no sender's: only an anonymous refusal goes out with it. It changes nothing
    // but the count (a forged one can only make the person look at the key).
    if (h.type == MessageType::kNotice && !d.authenticated) {
      ++counters_.refusals_heard;
      return Accepted{d.message, false};
    }
    ++counters_.malformed;
    return refuse(Refused::Why::kUndecodable, {});
  }
  // On a keyed link only an emergency stop may come unsigned: stopping is always safe.
  if (key_ && !d.authenticated && h.type != MessageType::kEmergencyStop) {
    ++counters_.unsigned_refused;
    return refuse(Refused::Why::kUnauthenticated, h);
  }
  // What counts as trusted: everything on an open link, only what verified on a keyed one. An
  // unsigned stop is obeyed but leaves no trace here: it must not push a real operator's
  // session out of memory (its old datagrams would then look new) nor set what signed ones
  // must beat.
  const bool trusted = d.authenticated || !key_;
  auto it = seen_.find(h.session);
  if (it == seen_.end()) {
    if (!trusted) {
      ++counters_.accepted;
      return Accepted{d.message, false};
    }
    if (seen_.size() >= kRememberedSessions) {
      // Forget the session verified longest ago (an active operator's is never that one).
      auto oldest = seen_.begin();
      for (auto s = seen_.begin(); s != seen_.end(); ++s) {
        if (s->second.used < oldest->second.used) oldest = s;
      }
      seen_.erase(oldest);
    }
    it = seen_.emplace(h.session, Seen{}).first;
  }
  std::uint32_t& last = it->second.last[static_cast<std::size_t>(h.type)];
  if (h.sequence <= last) {
    ++counters_.stale;
    return refuse(Refused::Why::kStale, h);
  }
  if (trusted) {
    last = h.sequence;
    it->second.used = ++use_clock_;
  }
  ++counters_.accepted;
  return Accepted{d.message, d.authenticated};
}

void ClockOffset::add(double now_s, double stamp_s) {
  const double sample = now_s - stamp_s;
  offset_ = known_ ? std::min(value(now_s), sample) : sample;
  at_s_ = std::max(at_s_, now_s);
  known_ = true;
}

std::optional<AssembledScan> ScanAssembler::add(const ScanSegment& s) {
  if (last_complete_ && s.scan_id <= *last_complete_) return std::nullopt;  // late or repeated
  auto [it, fresh] = partial_.try_emplace(s.scan_id);
  Partial& p = it->second;
  if (fresh) {
    p.scan.scan_id = s.scan_id;
    p.scan.stamp_ns = s.scan_stamp_ns;
    p.scan.ranges_mm.assign(s.beam_count, kRangeInvalid);
    p.have.assign(s.segments, false);
    p.missing = s.segments;
  }
  // Every segment of a scan must agree on its shape; one that does not is dropped.
  if (s.segments != p.have.size() || s.beam_count != p.scan.ranges_mm.size() ||
      s.scan_stamp_ns != p.scan.stamp_ns || p.have[s.segment]) {
    return std::nullopt;
  }
  p.have[s.segment] = true;
  --p.missing;
  std::copy(s.ranges_mm.begin(), s.ranges_mm.end(),
            p.scan.ranges_mm.begin() + static_cast<std::ptrdiff_t>(s.first_beam));
  if (s.segment == 0) p.scan.first = s;
  if (p.missing > 0) {
    // Bound the memory: only a few scans may be in flight at once.
    while (partial_.size() > 4) {
      partial_.erase(partial_.begin());
      ++incomplete_;
    }
    return std::nullopt;
  }
  AssembledScan done = std::move(p.scan);
  done.first.ranges_mm.clear();
  last_complete_ = done.scan_id;
  // Older scans can no longer complete usefully.
  for (auto i = partial_.begin(); i != partial_.end() && i->first <= done.scan_id;) {
    if (i->first != done.scan_id) ++incomplete_;
    i = partial_.erase(i);
  }
  return done;
}

}  // namespace colav::link
