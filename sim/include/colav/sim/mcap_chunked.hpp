#pragma once

// Chunked, indexed, zstd-compressed MCAP (https://mcap.dev/spec): the container of colav's
// recordings. Messages gather in a chunk, which is compressed and written, with a message index
// per channel, when it holds a second of messages (by their log time), when a second has passed
// on the clock since it was opened, or when it reaches `chunk_bytes`, whichever comes first; a
// program killed mid-drive therefore loses at most the open chunk. close() writes the data end
// (with the data section's CRC), the summary (schemas, channels, statistics, chunk indexes),
// the summary offsets and the footer (with the summary's CRC), so that readers that seek (the
// indexed readers of Foxglove, Lichtblick and @mcap/core) find any time without reading the
// file through. The reader reads such files, and the unchunked ones colav wrote before, and
// recovers the whole chunks of a file cut short.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "colav/core/result.hpp"
#include "colav/io/mcap.hpp"

namespace colav::sim {

struct McapWriterOptions {
  std::uint64_t chunk_bytes = 4u << 20;  ///< a chunk is closed when its records reach this size
  double chunk_seconds = 1.0;  ///< ... or span this much log time, or have been open this long
  int zstd_level = 1;          ///< zstd's fast level (3 cost about twice as much here); 0: stored
};

class ChunkedMcapWriter {
 public:
  /// Creates (or truncates) `path` and writes the magic and the header.
  [[nodiscard]] static Result<std::unique_ptr<ChunkedMcapWriter>> create(
      const std::filesystem::path& path, const std::string& library,
      McapWriterOptions options = {});
  ~ChunkedMcapWriter();
  ChunkedMcapWriter(const ChunkedMcapWriter&) = delete;
  ChunkedMcapWriter& operator=(const ChunkedMcapWriter&) = delete;

  /// A schema ("jsonschema" encoding: `data` is the JSON Schema's text); ids from 1.
  std::uint16_t addSchema(const std::string& name, const std::string& data,
                          const std::string& encoding = "jsonschema");
  /// A channel on `topic` with `schema`; messages in `encoding`.
  std::uint16_t addChannel(std::uint16_t schema, const std::string& topic,
                           const std::string& encoding = "json",
                           const std::map<std::string, std::string>& metadata = {});
  /// One message into the open chunk; `log_time_ns` never decreasing is what readers expect.
  void write(std::uint16_t channel, std::uint64_t log_time_ns, std::string_view data);
  /// Closes the open chunk (if any) and puts everything written on disk.
  void flush();
  /// The open chunk, the data end, the summary and the footer; an error when the disk refused.
  /// Called by the destructor when not called before.
  Status close();

  /// Bytes on disk (the open chunk not counted).
  [[nodiscard]] std::uint64_t bytesWritten() const { return offset_; }
  [[nodiscard]] std::uint64_t chunks() const { return chunk_indexes_.size(); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  ChunkedMcapWriter(std::filesystem::path path, std::ofstream out, McapWriterOptions options);
  void put(std::string_view bytes);  ///< to the file, counted and into the data CRC
  void record(std::uint8_t opcode, std::string_view content);
  void closeChunk();

  std::filesystem::path path_;
  std::ofstream out_;
  McapWriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0, summary_crc_ = 0;
  bool in_summary_ = false, closed_ = false;
  std::vector<std::string> schema_records_, channel_records_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  std::uint64_t messages_ = 0, start_ns_ = 0, end_ns_ = 0;
  // The open chunk: its records, their index, its time span and when it was opened.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_;
  std::string compressed_;
  /// zstd's compression context, kept from chunk to chunk (one per chunk costs its tables).
  std::unique_ptr<void, void (*)(void*)> zstd_{nullptr, [](void*) {}};
  std::vector<std::string> chunk_indexes_;  ///< ChunkIndex records' content, for the summary
};

/// What readMcapChunked found besides the messages it gave.
using McapReadSummary = io::McapReadSummary;

/// Reads `path`, chunked (zstd or stored) or not, from disk a record at a time, through colav's
/// one MCAP record loop (io::readMcapRecords): each message in file order to `on_message` (its
/// channel known; `offset` is the byte where its record, or its chunk, starts). Not an MCAP
/// file (empty, no magic, a damaged magic) is an error; so is an error `on_message` returns.
/// A file cut short or damaged gives the messages of its whole, intact records and chunks, and
/// `problem` says where it stopped. No record or chunk over 128 MiB is read (damaged).
[[nodiscard]] Result<McapReadSummary> readMcapChunked(
    const std::filesystem::path& path,
    const std::function<Status(const io::McapChannel&, const io::McapMessage&)>& on_message);

}  // namespace colav::sim
