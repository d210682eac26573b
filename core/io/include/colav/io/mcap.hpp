#pragma once

// MCAP (https://mcap.dev/spec), the container other robotics tools open (Foxglove, PlotJuggler):
// a small writer and reader of our own, unchunked and uncompressed, from the public
// specification. What was written before a flush() is on disk, so a program killed mid-drive
// leaves a file whose whole records can still be read.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/result.hpp"

namespace colav::io {

class McapWriter {
 public:
  /// Creates (or truncates) `path` and writes the magic and the header.
  [[nodiscard]] static Result<std::unique_ptr<McapWriter>> create(const std::filesystem::path& path,
                                                                 const std::string& library);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A JSON schema (encoding "jsonschema"); ids from 1.
  std::uint16_t addSchema(const std::string& name, const std::string& json_schema);
  /// A channel of JSON messages on `topic` with `schema`.
  std::uint16_t addChannel(std::uint16_t schema, const std::string& topic,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message; `log_time_ns` is when it was recorded.
  void write(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data);
  /// Puts everything written so far on disk (a writer flushes once per whole unit of its data:
  /// a recorder, once a cycle).
  void flush();
  /// Writes the summary (schemas, channels, statistics) and the footer; false when the disk
  /// refused. Called by the destructor when not called before.
  Status close();
  [[nodiscard]] std::uint64_t bytesWritten() const { return offset_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  McapWriter(std::filesystem::path path, std::ofstream out);
  /// One record: its opcode, then `content` and `more` as one body.
  void record(std::uint8_t opcode, std::string_view content, std::string_view more = {});

  std::filesystem::path path_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  bool closed_ = false;
  std::vector<std::string> schema_records_, channel_records_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::uint64_t messages_ = 0, start_ns_ = 0, end_ns_ = 0;
};

struct McapSchema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct McapChannel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string data;
  std::uint64_t offset = 0;  ///< where its record starts in the file, for messages
};

/// What a file held: its records up to the first one that is not whole or not valid.
struct McapFile {
  std::map<std::uint16_t, McapSchema> schemas;
  std::map<std::uint16_t, McapChannel> channels;
  std::vector<McapMessage> messages;
  bool complete = false;  ///< a footer and the closing magic: the file was closed
  std::string problem;    ///< why reading stopped early (a truncated or corrupted file)
};

/// What a read of a file's records found besides the messages it gave.
struct McapReadSummary {
  bool complete = false;  ///< a footer and the closing magic: the file was closed
  std::string problem;    ///< why reading stopped early (cut short, damaged)
  std::uint64_t messages = 0, chunks = 0;
  std::map<std::uint16_t, McapSchema> schemas;    ///< every one it met
  std::map<std::uint16_t, McapChannel> channels;  ///< every one it met
};

/// The bytes of a file being read, in memory or on disk.
class McapBytes {
 public:
  virtual ~McapBytes() = default;
  [[nodiscard]] virtual std::uint64_t size() const = 0;
  /// `n` bytes from `pos` (within size()), valid until the next call; none when unreadable.
  virtual std::optional<std::string_view> read(std::uint64_t pos, std::uint64_t n) = 0;
};

/// Unpacks a compressed chunk: `stored` bytes, compressed with `compression`, into `plain`
/// (`size` bytes); an error says why not (damaged, or a compression it does not know).
using McapChunkOpener =
    std::function<Status(const std::string& compression, std::string_view stored,
                         std::uint64_t size, std::string& plain)>;

struct McapReadOptions {
  /// A record (or a chunk's records) longer than this is damaged, and nothing is allocated
  /// for it.
  std::uint64_t max_record_bytes = std::numeric_limits<std::uint64_t>::max();
  /// Chunks: none, skipped (the unchunked reader); else read, their CRC checked, compressed
  /// ones through this.
  McapChunkOpener open_chunk;
};

/// The record loop of every MCAP reader of colav's (readMcap, parseMcap and the simulator's
/// readMcapChunked): the magic, then record by record to the footer, keeping the schemas and
/// channels it met and giving each message in file order to `on_message` (its channel known;
/// `offset` the byte where its record, or its chunk, starts). A chunk is checked whole (size,
/// CRC, every record inside) before any of its messages is given. Not an MCAP file (empty, no
/// magic, a damaged magic) is an error; so is an error `on_message` returns. A file cut short or
/// damaged gives the messages of its whole, intact records and chunks, and `problem` says where
/// it stopped ("NAME: at byte N: why").
[[nodiscard]] Result<McapReadSummary> readMcapRecords(
    McapBytes& bytes, const std::string& name,
    const std::function<Status(const McapChannel&, const McapMessage&)>& on_message,
    const McapReadOptions& options = {});

/// Reads `path` (a regular file of at most io::kMaxRecordingBytes). Not an MCAP file at all (no
/// magic, empty) is an error, and so is a magic with a damaged byte (named with its offset); a
/// truncated or corrupted one gives what came before the damage, with `problem` saying where
/// and what.
[[nodiscard]] Result<McapFile> readMcap(const std::filesystem::path& path);

/// The same for a file's bytes; `name` stands for the file in messages.
[[nodiscard]] Result<McapFile> parseMcap(std::string_view data, const std::string& name);

/// Whether `head` (a file's first bytes) is the MCAP magic with at most two bytes damaged, so
/// that a damaged recording is not taken for another kind of file. Sets `damaged` to the first
/// damaged byte's offset, or -1 when the magic is whole.
[[nodiscard]] bool looksLikeMcap(std::string_view head, int& damaged);

}  // namespace colav::io
