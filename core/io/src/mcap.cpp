#include "colav/io/mcap.hpp"

#include <zlib.h>

#include <algorithm>
#include <iterator>

#include "colav/io/mcap_records.hpp"
#include "colav/io/read_file.hpp"

namespace colav::io {

using namespace mcap_records;

McapWriter::McapWriter(std::filesystem::path path, std::ofstream out)
    : path_(std::move(path)), out_(std::move(out)) {}

Result<std::unique_ptr<McapWriter>> McapWriter::create(const std::filesystem::path& path,
                                                       const std::string& library) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path.string() + ": cannot create the recording"};
  std::unique_ptr<McapWriter> w(new McapWriter(path, std::move(out)));
  w->out_.write(kMagic, sizeof kMagic);
  w->offset_ = sizeof kMagic;
  std::string header;
  str(header, "");  // profile: none of the standard ones
  str(header, library);
  w->record(kHeader, header);
  w->out_.flush();
  if (!w->out_) return Error{path.string() + ": cannot write the recording"};
  return w;
}

void McapWriter::flush() { out_.flush(); }

McapWriter::~McapWriter() {
  if (!closed_) (void)close();
}

void McapWriter::record(std::uint8_t opcode, std::string_view content, std::string_view more) {
  std::string head;
  head.push_back(static_cast<char>(opcode));
  le(head, content.size() + more.size(), 8);
  out_.write(head.data(), static_cast<std::streamsize>(head.size()));
  out_.write(content.data(), static_cast<std::streamsize>(content.size()));
  out_.write(more.data(), static_cast<std::streamsize>(more.size()));
  offset_ += head.size() + content.size() + more.size();
}

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& json_schema) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string c;
  le(c, id, 2);
  str(c, name);
  str(c, "jsonschema");
  str(c, json_schema);
  record(kSchema, c);
  schema_records_.push_back(c);
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema, const std::string& topic,
                                     const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string c;
  le(c, id, 2);
  le(c, schema, 2);
  str(c, topic);
  str(c, "json");
  std::string pairs;
  for (const auto& [k, v] : metadata) {
    str(pairs, k);
    str(pairs, v);
  }
  le(c, pairs.size(), 4);
  c += pairs;
  record(kChannel, c);
  channel_records_.push_back(c);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data) {
  std::string c;
  le(c, channel, 2);
  le(c, ++sequences_[channel], 4);
  le(c, log_time_ns, 8);
  le(c, log_time_ns, 8);  // publish time: the same
  record(kMessage, c, data);  // the data written as it is, not copied behind the fields
  if (messages_ == 0 || log_time_ns < start_ns_) start_ns_ = log_time_ns;
  if (log_time_ns > end_ns_) end_ns_ = log_time_ns;
  ++messages_;
  ++channel_counts_[channel];
}

Status McapWriter::close() {
  if (closed_) return {};
  closed_ = true;
  std::string data_end;
  le(data_end, 0, 4);  // no data section CRC
  record(kDataEnd, data_end);
  const std::uint64_t summary_start = offset_;
  for (const auto& s : schema_records_) record(kSchema, s);
  for (const auto& c : channel_records_) record(kChannel, c);
  std::string stats;
  le(stats, messages_, 8);
  le(stats, schema_records_.size(), 2);
  le(stats, channel_records_.size(), 4);
  le(stats, 0, 4);  // attachments
  le(stats, 0, 4);  // metadata
  le(stats, 0, 4);  // chunks
  le(stats, start_ns_, 8);
  le(stats, end_ns_, 8);
  std::string counts;
  for (const auto& [id, n] : channel_counts_) {
    le(counts, id, 2);
    le(counts, n, 8);
  }
  le(stats, counts.size(), 4);
  stats += counts;
  record(kStatistics, stats);
  std::string footer;
  le(footer, summary_start, 8);
  le(footer, 0, 8);  // no summary offset section
  le(footer, 0, 4);  // no summary CRC
  record(kFooter, footer);
  out_.write(kMagic, sizeof kMagic);
  out_.flush();
  if (!out_) return Error{path_.string() + ": cannot finish the recording (disk full?)"};
  return {};
}

bool looksLikeMcap(std::string_view head, int& damaged) {
  damaged = -1;
  if (head.size() < sizeof kMagic) return false;
  int wrong = 0;
  for (size_t i = 0; i < sizeof kMagic; ++i) {
    if (head[i] != kMagic[i]) {
      if (damaged < 0) damaged = static_cast<int>(i);
      ++wrong;
    }
  }
  return wrong <= 2;
}

namespace {

std::uint32_t crc32Of(std::string_view bytes) {
  // zlib's CRC-32 is the one MCAP specifies (IEEE 802.3, as in zip and PNG).
  std::uint32_t c = 0;
  while (!bytes.empty()) {
    const auto n = static_cast<uInt>(std::min<size_t>(bytes.size(), 1u << 30));
    c = static_cast<std::uint32_t>(crc32(c, reinterpret_cast<const Bytef*>(bytes.data()), n));
    bytes.remove_prefix(n);
  }
  return c;
}

/// Reads a file record by record, keeping the schemas and channels it met.
class RecordLoop {
 public:
  using OnMessage = std::function<Status(const McapChannel&, const McapMessage&)>;
  RecordLoop(McapBytes& bytes, const std::string& name, const OnMessage& on,
             const McapReadOptions& options)
      : bytes_(bytes), size_(bytes.size()), name_(name), on_(on), options_(options) {}

  Result<McapReadSummary> read() {
    std::uint64_t pos = sizeof kMagic;
    while (pos < size_) {
      at_ = pos;
      if (size_ - pos < 9) return stop("a record's header cut short (the recording was cut short)");
      const auto head = bytes_.read(pos, 9);
      if (!head) return stop("cannot read the file");
      Fields h(*head);
      const auto op = static_cast<std::uint8_t>(h.uint(1));
      const std::uint64_t len = h.uint(8);
      if (len > size_ - pos - 9) {
        return stop(op == kChunk ? "a chunk cut short (the recording was cut short; the chunk "
                                   "open when it stopped is lost)"
                                 : "a record cut short (the recording was cut short)");
      }
      if (len > options_.max_record_bytes) {
        return stop("a record of " + std::to_string(len) + " bytes (damaged)");
      }
      pos += 9 + len;
      // Message indexes are rebuilt from the chunks, a chunk skipped without a chunk reader:
      // neither is read.
      if (op == kMessageIndex || (op == kChunk && !options_.open_chunk)) continue;
      const auto content = bytes_.read(at_ + 9, len);
      if (!content) return stop("cannot read the file");
      if (op == kFooter) {
        const auto magic =
            size_ - pos == sizeof kMagic ? bytes_.read(pos, sizeof kMagic) : std::nullopt;
        if (magic && magic->compare(0, sizeof kMagic, kMagic, sizeof kMagic) == 0) {
          summary_.complete = true;
          return std::move(summary_);
        }
        return stop("no closing magic after the footer");
      }
      if (op == kHeader && at_ != sizeof kMagic) return stop("a second header");
      if (op == kDataEnd) {
        in_summary_ = true;  // the summary repeats schemas and channels: nothing new in it
        continue;
      }
      if (in_summary_) continue;
      if (Status st = record(op, *content, at_); !st) {
        if (error_) return Error{st.error().message};
        return stop(st.error().message);
      }
    }
    return stop("no footer (the recording was not closed)");
  }

 private:
  /// Stops reading early: what came before stands, `why` says where it stopped.
  Result<McapReadSummary> stop(const std::string& why) {
    summary_.problem = name_ + ": at byte " + std::to_string(at_) + ": " + why;
    return std::move(summary_);
  }

  Status schema(std::string_view content) {
    Fields r(content);
    McapSchema s;
    s.id = static_cast<std::uint16_t>(r.uint(2));
    s.name = r.string();
    s.encoding = r.string();
    s.data = r.string();
    if (r.bad() || s.id == 0) return Error{"a malformed schema record"};
    summary_.schemas[s.id] = std::move(s);
    return {};
  }

  Status channel(std::string_view content) {
    Fields r(content);
    McapChannel c;
    c.id = static_cast<std::uint16_t>(r.uint(2));
    c.schema_id = static_cast<std::uint16_t>(r.uint(2));
    c.topic = r.string();
    c.message_encoding = r.string();
    Fields m(r.view(r.uint(4)));
    while (!r.bad() && !m.bad() && !m.done()) {
      std::string k = m.string();
      c.metadata[k] = m.string();
    }
    if (r.bad() || m.bad() || (c.schema_id != 0 && summary_.schemas.count(c.schema_id) == 0)) {
      return Error{"a malformed channel record"};
    }
    summary_.channels[c.id] = std::move(c);
    return {};
  }

  /// A message record's content as a message; false when malformed or on an unknown channel.
  bool message(std::string_view content, std::uint64_t at, McapMessage& m) const {
    Fields r(content);
    m.channel_id = static_cast<std::uint16_t>(r.uint(2));
    m.sequence = static_cast<std::uint32_t>(r.uint(4));
    m.log_time_ns = r.uint(8);
    m.publish_time_ns = r.uint(8);
    m.data = std::string(r.rest());
    m.offset = at;
    return !r.bad() && summary_.channels.count(m.channel_id) != 0;
  }

  Status give(const McapMessage& m) {
    ++summary_.messages;
    if (Status st = on_(summary_.channels.at(m.channel_id), m); !st) {
      error_ = true;
      return st;
    }
    return {};
  }

  Status record(std::uint8_t op, std::string_view content, std::uint64_t at) {
    if (op == kSchema) return schema(content);
    if (op == kChannel) return channel(content);
    if (op == kMessage) {
      McapMessage m;
      if (!message(content, at, m))
        return Error{"a malformed message record (or one on an unknown channel)"};
      return give(m);
    }
    if (op == kChunk) return chunk(content, at);
    return {};  // other records (statistics, attachments, metadata, ...) are skipped
  }

  /// A chunk: checked whole (its CRC) before any of its messages is given.
  Status chunk(std::string_view content, std::uint64_t at) {
    Fields r(content);
    (void)r.uint(8);  // start time
    (void)r.uint(8);  // end time
    const std::uint64_t size = r.uint(8);
    const auto want_crc = static_cast<std::uint32_t>(r.uint(4));
    const std::string compression = r.string();
    const std::string_view stored = r.view(r.uint(8));
    if (r.bad()) return Error{"a malformed chunk record"};
    if (size > options_.max_record_bytes)
      return Error{"a chunk of " + std::to_string(size) + " bytes (damaged)"};
    std::string_view records;
    if (compression.empty()) {
      if (stored.size() != size) return Error{"a chunk whose size does not match (damaged)"};
      records = stored;
    } else {
      if (Status st = options_.open_chunk(compression, stored, size, plain_); !st) return st;
      records = plain_;
    }
    if (want_crc != 0 && crc32Of(records) != want_crc)
      return Error{"a chunk whose CRC does not match (damaged)"};
    ++summary_.chunks;
    // The records inside: whole, or the chunk is damaged. The messages are given after the
    // whole chunk was parsed, so that a damaged chunk gives none.
    std::vector<McapMessage> messages;
    size_t pos = 0;
    while (pos < records.size()) {
      if (records.size() - pos < 9) return Error{"a chunk's record cut short (damaged)"};
      Fields h(records.substr(pos, 9));
      const auto op = static_cast<std::uint8_t>(h.uint(1));
      const std::uint64_t len = h.uint(8);
      if (len > records.size() - pos - 9) return Error{"a chunk's record cut short (damaged)"};
      const std::string_view inner = records.substr(pos + 9, len);
      pos += 9 + len;
      if (op == kSchema) {
        if (Status st = schema(inner); !st) return st;
      } else if (op == kChannel) {
        if (Status st = channel(inner); !st) return st;
      } else if (op == kMessage) {
        McapMessage m;
        if (!message(inner, at, m)) {
          return Error{"a malformed message record in a chunk (or one on an unknown channel)"};
        }
        messages.push_back(std::move(m));
      } else {
        return Error{"a record of type " + std::to_string(op) + " in a chunk"};
      }
    }
    for (const McapMessage& m : messages) {
      if (Status st = give(m); !st) return st;
    }
    return {};
  }

  McapBytes& bytes_;
  std::uint64_t size_;
  const std::string& name_;
  const OnMessage& on_;
  const McapReadOptions& options_;
  McapReadSummary summary_;
  std::string plain_;
  std::uint64_t at_ = 0;
  bool in_summary_ = false, error_ = false;
};

/// A file's bytes in memory.
class MemoryBytes final : public McapBytes {
 public:
  explicit MemoryBytes(std::string_view all) : all_(all) {}
  [[nodiscard]] std::uint64_t size() const override { return all_.size(); }
  std::optional<std::string_view> read(std::uint64_t pos, std::uint64_t n) override {
    return all_.substr(pos, n);
  }

 private:
  std::string_view all_;
};

}  // namespace

Result<McapReadSummary> readMcapRecords(
    McapBytes& bytes, const std::string& name,
    const std::function<Status(const McapChannel&, const McapMessage&)>& on_message,
    const McapReadOptions& options) {
  const auto head = bytes.read(0, std::min<std::uint64_t>(bytes.size(), sizeof kMagic));
  int damaged = -1;
  if (!head || !looksLikeMcap(*head, damaged)) {
    return Error{name + (bytes.size() == 0 ? ": empty file" : ": not an MCAP file (no magic)")};
  }
  if (damaged >= 0) {
    return Error{name + ": at byte " + std::to_string(damaged) +
                 ": the MCAP magic is damaged (a damaged recording)"};
  }
  return RecordLoop(bytes, name, on_message, options).read();
}

Result<McapFile> readMcap(const std::filesystem::path& path) {
  Result<std::string> all = readRegularFile(path, "recording", kMaxRecordingBytes);
  if (!all) return all.error();
  return parseMcap(all.value(), path.string());
}

Result<McapFile> parseMcap(std::string_view all, const std::string& name) {
  McapFile f;
  MemoryBytes bytes(all);
  auto read =
      readMcapRecords(bytes, name, [&f](const McapChannel&, const McapMessage& m) -> Status {
        f.messages.push_back(m);
        return {};
      });
  if (!read) return read.error();
  f.schemas = std::move(read->schemas);
  f.channels = std::move(read->channels);
  f.complete = read->complete;
  f.problem = std::move(read->problem);
  return f;
}

}  // namespace colav::io
