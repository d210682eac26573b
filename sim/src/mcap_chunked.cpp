#include "colav/sim/mcap_chunked.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>

#include "colav/io/mcap_records.hpp"
#include "colav/io/read_file.hpp"

namespace colav::sim {

using namespace io::mcap_records;

namespace {

/// No chunk of ours is this large (a chunk closes at 4 MiB; its largest message, the scenario's
/// text of at most 16 MiB, escaped), so a larger one is a damaged length or a hostile file: the
/// reader never allocates more than this for one chunk, whatever a small file declares.
constexpr std::uint64_t kMaxChunkBytes = 128ull << 20;

std::uint32_t crc(std::uint32_t crc, std::string_view bytes) {
  // zlib's CRC-32 is the one MCAP specifies (IEEE 802.3, as in zip and PNG).
  while (!bytes.empty()) {
    const auto n = static_cast<uInt>(std::min<size_t>(bytes.size(), 1u << 30));
    crc = static_cast<std::uint32_t>(
        crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), n));
    bytes.remove_prefix(n);
  }
  return crc;
}

}  // namespace

ChunkedMcapWriter::ChunkedMcapWriter(std::filesystem::path path, std::ofstream out,
                                     McapWriterOptions options)
    : path_(std::move(path)), out_(std::move(out)), options_(options) {}

Result<std::unique_ptr<ChunkedMcapWriter>> ChunkedMcapWriter::create(
    const std::filesystem::path& path, const std::string& library, McapWriterOptions options) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path.string() + ": cannot create the recording"};
  std::unique_ptr<ChunkedMcapWriter> w(new ChunkedMcapWriter(path, std::move(out), options));
  w->put(std::string_view(kMagic, sizeof kMagic));
  std::string header;
  str(header, "");  // profile: none of the standard ones
  str(header, library);
  w->record(kHeader, header);
  w->out_.flush();
  if (!w->out_) return Error{path.string() + ": cannot write the recording"};
  return w;
}

ChunkedMcapWriter::~ChunkedMcapWriter() {
  if (!closed_) (void)close();
}

void ChunkedMcapWriter::put(std::string_view bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  offset_ += bytes.size();
  if (in_summary_) {
    summary_crc_ = crc(summary_crc_, bytes);
  } else {
    data_crc_ = crc(data_crc_, bytes);
  }
}

void ChunkedMcapWriter::record(std::uint8_t opcode, std::string_view content) {
  std::string head;
  head.push_back(static_cast<char>(opcode));
  le(head, content.size(), 8);
  put(head);
  put(content);
}

std::uint16_t ChunkedMcapWriter::addSchema(const std::string& name, const std::string& data,
                                           const std::string& encoding) {
  closeChunk();  // schemas and channels stand in the data section, before their messages
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string c;
  le(c, id, 2);
  str(c, name);
  str(c, encoding);
  str(c, data);
  record(kSchema, c);
  schema_records_.push_back(std::move(c));
  return id;
}

std::uint16_t ChunkedMcapWriter::addChannel(std::uint16_t schema, const std::string& topic,
                                            const std::string& encoding,
                                            const std::map<std::string, std::string>& metadata) {
  closeChunk();
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string c;
  le(c, id, 2);
  le(c, schema, 2);
  str(c, topic);
  str(c, encoding);
  std::string pairs;
  for (const auto& [k, v] : metadata) {
    str(pairs, k);
    str(pairs, v);
  }
  str(c, pairs);
  record(kChannel, c);
  channel_records_.push_back(std::move(c));
  channel_counts_[id] = 0;
  return id;
}

void ChunkedMcapWriter::write(std::uint16_t channel, std::uint64_t log_time_ns,
                              std::string_view data) {
  const auto now = std::chrono::steady_clock::now();
  if (chunk_.empty()) {
    chunk_opened_ = now;
    chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  }
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  chunk_.push_back(static_cast<char>(kMessage));
  le(chunk_, 2 + 4 + 8 + 8 + data.size(), 8);
  le(chunk_, channel, 2);
  le(chunk_, ++sequences_[channel], 4);
  le(chunk_, log_time_ns, 8);
  le(chunk_, log_time_ns, 8);  // publish time: the same
  chunk_ += data;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  if (messages_ == 0 || log_time_ns < start_ns_) start_ns_ = log_time_ns;
  end_ns_ = std::max(end_ns_, log_time_ns);
  ++messages_;
  ++channel_counts_[channel];
  const auto span_ns = static_cast<std::uint64_t>(options_.chunk_seconds * 1e9);
  if (chunk_.size() >= options_.chunk_bytes || chunk_end_ns_ - chunk_start_ns_ >= span_ns ||
      std::chrono::duration<double>(now - chunk_opened_).count() >= options_.chunk_seconds) {
    closeChunk();
    out_.flush();
  }
}

void ChunkedMcapWriter::closeChunk() {
  if (chunk_.empty()) return;
  std::string_view stored = chunk_;
  std::string compression;
  if (options_.zstd_level > 0) {
    if (!zstd_) {
      zstd_ = {ZSTD_createCCtx(), [](void* c) { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(c)); }};
    }
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = zstd_ ? ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_.get()),
                                               compressed_.data(), compressed_.size(),
                                               chunk_.data(), chunk_.size(), options_.zstd_level)
                           : ZSTD_compress(compressed_.data(), compressed_.size(), chunk_.data(),
                                           chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) == 0) {
      stored = std::string_view(compressed_.data(), n);
      compression = "zstd";
    }
  }
  const std::uint64_t chunk_start = offset_;
  std::string c;
  le(c, chunk_start_ns_, 8);
  le(c, chunk_end_ns_, 8);
  le(c, chunk_.size(), 8);
  le(c, crc(0, chunk_), 4);
  str(c, compression);
  le(c, stored.size(), 8);
  std::string head;
  head.push_back(static_cast<char>(kChunk));
  le(head, c.size() + stored.size(), 8);
  put(head);
  put(c);
  put(stored);
  const std::uint64_t chunk_length = offset_ - chunk_start;
  // A message index per channel of the chunk, in channel order, right after it.
  std::string offsets;
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    le(offsets, channel, 2);
    le(offsets, offset_, 8);
    std::string m;
    le(m, channel, 2);
    le(m, entries.size() * 16, 4);
    for (const auto& [time, at] : entries) {
      le(m, time, 8);
      le(m, at, 8);
    }
    record(kMessageIndex, m);
  }
  std::string index;
  le(index, chunk_start_ns_, 8);
  le(index, chunk_end_ns_, 8);
  le(index, chunk_start, 8);
  le(index, chunk_length, 8);
  str(index, offsets);
  le(index, offset_ - indexes_start, 8);
  str(index, compression);
  le(index, stored.size(), 8);
  le(index, chunk_.size(), 8);
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
}

void ChunkedMcapWriter::flush() {
  closeChunk();
  out_.flush();
}

Status ChunkedMcapWriter::close() {
  if (closed_) return {};
  closeChunk();
  closed_ = true;
  std::string data_end;
  le(data_end, data_crc_, 4);  // every byte before the data end record
  record(kDataEnd, data_end);
  in_summary_ = true;
  const std::uint64_t summary_start = offset_;
  std::string summary_offsets;
  const auto group = [&](std::uint8_t opcode, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) record(opcode, r);
    summary_offsets.push_back(static_cast<char>(opcode));
    le(summary_offsets, start, 8);
    le(summary_offsets, offset_ - start, 8);
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::string stats;
  le(stats, messages_, 8);
  le(stats, schema_records_.size(), 2);
  le(stats, channel_records_.size(), 4);
  le(stats, 0, 4);  // attachments
  le(stats, 0, 4);  // metadata
  le(stats, chunk_indexes_.size(), 4);
  le(stats, start_ns_, 8);
  le(stats, end_ns_, 8);
  std::string counts;
  for (const auto& [id, n] : channel_counts_) {
    le(counts, id, 2);
    le(counts, n, 8);
  }
  str(stats, counts);
  group(kStatistics, {stats});
  group(kChunkIndex, chunk_indexes_);
  const std::uint64_t summary_offset_start = offset_;
  for (size_t i = 0; i < summary_offsets.size(); i += 17) {
    record(kSummaryOffset, std::string_view(summary_offsets).substr(i, 17));
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
  std::string footer;
  footer.push_back(static_cast<char>(kFooter));
  le(footer, 8 + 8 + 4, 8);
  le(footer, summary_start, 8);
  le(footer, summary_offset_start, 8);
  put(footer);
  std::string tail;
  le(tail, summary_crc_, 4);
  tail.append(kMagic, sizeof kMagic);
  put(tail);
  out_.flush();
  if (!out_) return Error{path_.string() + ": cannot finish the recording (disk full?)"};
  return {};
}

namespace {

/// A file's bytes on disk, read as the record loop asks for them (a record at a time).
class FileBytes final : public io::McapBytes {
 public:
  FileBytes(std::ifstream& in, std::uint64_t size) : in_(in), size_(size) {}
  [[nodiscard]] std::uint64_t size() const override { return size_; }
  std::optional<std::string_view> read(std::uint64_t pos, std::uint64_t n) override {
    buffer_.resize(n);
    in_.clear();
    if (!in_.seekg(static_cast<std::streamoff>(pos)) ||
        !in_.read(buffer_.data(), static_cast<std::streamsize>(n))) {
      return std::nullopt;
    }
    return std::string_view(buffer_);
  }

 private:
  std::ifstream& in_;
  std::uint64_t size_;
  std::string buffer_;
};

Status openChunk(const std::string& compression, std::string_view stored, std::uint64_t size,
                 std::string& plain) {
  if (compression != "zstd") {
    return Error{"a chunk compressed with \"" + compression + "\", which colav does not read"};
  }
  plain.resize(size);
  const size_t n = ZSTD_decompress(plain.data(), plain.size(), stored.data(), stored.size());
  if (ZSTD_isError(n) != 0 || n != size) {
    return Error{"a chunk that does not decompress (damaged): " +
                 std::string(ZSTD_isError(n) != 0 ? ZSTD_getErrorName(n) : "wrong size")};
  }
  return {};
}

}  // namespace

Result<McapReadSummary> readMcapChunked(
    const std::filesystem::path& path,
    const std::function<Status(const io::McapChannel&, const io::McapMessage&)>& on_message) {
  if (Status st = io::checkRegularFile(path, "recording"); !st) return st.error();
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return Error{path.string() + ": cannot read: " + ec.message()};
  if (size > io::kMaxRecordingBytes) {
    return Error{path.string() + ": is " + std::to_string(size) + " bytes, more than the " +
                 io::bytesText(io::kMaxRecordingBytes) + " a recording may have"};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot read"};
  FileBytes bytes(in, size);
  io::McapReadOptions options;
  options.max_record_bytes = kMaxChunkBytes;
  options.open_chunk = openChunk;
  return io::readMcapRecords(bytes, path.string(), on_message, options);
}

}  // namespace colav::sim
