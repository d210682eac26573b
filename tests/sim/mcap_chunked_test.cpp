// The chunked MCAP writer and reader of recordings (sim/src/mcap_chunked.cpp): chunks of a
// second, their CRCs, the data section's and the summary's CRCs, zstd, the unchunked files of
// older colav, and a file cut at every few bytes read back to its whole chunks.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "colav/io/mcap.hpp"
#include "colav/sim/mcap_chunked.hpp"

namespace colav::sim {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_mcap_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}
std::string bytesOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeBytes(const fs::path& file, std::string_view bytes) {
  std::ofstream(file, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
std::uint64_t le(std::string_view s, size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}
std::uint32_t crcOf(std::string_view s) {
  return static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}
std::string payload(int i) {
  return "{\"i\":" + std::to_string(i) + ",\"pad\":\"" +
         std::string(200 + (i * 37) % 300, 'a' + i % 26) + "\"}";
}

struct Written {
  std::string bytes;
  std::vector<std::pair<std::uint64_t, int>> on_disk;  ///< after each chunk: bytes, messages
};

/// 300 messages, one every 0.1 s, on two channels.
Written writeFile(const fs::path& file, McapWriterOptions options) {
  auto w = ChunkedMcapWriter::create(file, "colav test", options);
  EXPECT_TRUE(w.ok());
  ChunkedMcapWriter& m = *w.value();
  const auto a = m.addChannel(m.addSchema("test.A", "{\"type\":\"object\"}"), "/a");
  const auto b = m.addChannel(m.addSchema("test.B", "{\"type\":\"object\"}"), "/b");
  Written out;
  for (int i = 0; i < 300; ++i) {
    const std::uint64_t before = m.bytesWritten();
    m.write(i % 3 == 0 ? b : a, 1'000'000'000ull + static_cast<std::uint64_t>(i) * 100'000'000ull,
            payload(i));
    if (m.bytesWritten() != before) out.on_disk.emplace_back(m.bytesWritten(), i + 1);
  }
  EXPECT_TRUE(m.close().ok());
  out.bytes = bytesOf(file);
  return out;
}

std::vector<std::string> readAll(const fs::path& file, McapReadSummary& summary, bool& ok) {
  std::vector<std::string> got;
  auto r = readMcapChunked(file, [&](const io::McapChannel&, const io::McapMessage& m) {
    got.push_back(m.data);
    return Status{};
  });
  ok = r.ok();
  if (ok) summary = r.value();
  return got;
}

TEST(ChunkedMcap, ChunksOfASecondCompressedWithEveryCrcRight) {
  const fs::path file = scratch("whole.mcap");
  const Written w = writeFile(file, {});
  // 30 s of messages: a chunk a second (by log time: 11 messages from t to t + 1 s), each on
  // disk when it closes.
  EXPECT_GE(w.on_disk.size(), 27u);
  EXPECT_LE(w.on_disk.size(), 31u);
  for (size_t k = 1; k < w.on_disk.size(); ++k) {
    EXPECT_LE(w.on_disk[k].second - w.on_disk[k - 1].second, 11);  // at most a second lost
  }
  McapReadSummary s;
  bool ok = false;
  const auto got = readAll(file, s, ok);
  ASSERT_TRUE(ok);
  EXPECT_TRUE(s.complete) << s.problem;
  ASSERT_EQ(got.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(got[static_cast<size_t>(i)], payload(i));
  EXPECT_EQ(s.chunks, w.on_disk.size() + 1);  // the last, open one closed by close()
  size_t raw = 0;
  for (int i = 0; i < 300; ++i) raw += payload(i).size();
  EXPECT_LT(w.bytes.size(), raw / 4);  // zstd
  // The footer: summary start, summary offsets start, the summary's CRC; the data end before
  // the summary with the CRC of every byte before it.
  const std::string& f = w.bytes;
  ASSERT_EQ(f.compare(f.size() - 8, 8, "\x89MCAP0\r\n"), 0);
  const size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], '\x02');
  const std::uint64_t summary_start = le(f, footer + 9, 8);
  const std::uint64_t offsets_start = le(f, footer + 17, 8);
  EXPECT_GT(offsets_start, summary_start);
  EXPECT_EQ(le(f, f.size() - 12, 4),
            crcOf(std::string_view(f).substr(summary_start, f.size() - 12 - summary_start)));
  const size_t data_end = summary_start - 13;
  ASSERT_EQ(f[data_end], '\x0F');
  EXPECT_EQ(le(f, data_end + 9, 4), crcOf(std::string_view(f).substr(0, data_end)));
  // Uncompressed chunks read the same.
  const fs::path plain = scratch("plain.mcap");
  (void)writeFile(plain, {.zstd_level = 0});
  const auto again = readAll(plain, s, ok);
  ASSERT_TRUE(ok);
  EXPECT_EQ(again, got);
}

TEST(ChunkedMcap, AChunkThatDeclaresAHugeSizeIsDamagedAndNothingIsAllocatedForIt) {
  // A small file whose third chunk says it holds 1 TiB (or 129 MiB, just over any chunk of
  // ours): the reader stops there as at a damaged chunk, with the chunks before it, and never
  // allocates what the size declares (ASan's allocator would abort on 1 TiB).
  const fs::path file = scratch("huge.mcap");
  const Written w = writeFile(file, {});
  for (const std::uint64_t declared : {1ull << 40, (128ull << 20) + 1}) {
    std::string f = w.bytes;
    size_t pos = 8, chunks = 0;
    while (pos + 9 <= f.size() && !(f[pos] == '\x06' && ++chunks == 3))
      pos += 9 + le(f, pos + 1, 8);
    ASSERT_LT(pos + 9 + 24, f.size());
    for (int i = 0; i < 8; ++i) f[pos + 9 + 16 + i] = static_cast<char>(declared >> (8 * i));
    const fs::path bad = scratch("huge_bad.mcap");
    writeBytes(bad, f);
    McapReadSummary s;
    bool ok = false;
    const auto got = readAll(bad, s, ok);
    ASSERT_TRUE(ok);
    EXPECT_FALSE(s.complete);
    EXPECT_NE(s.problem.find("damaged"), std::string::npos) << s.problem;
    EXPECT_EQ(s.chunks, 2u) << s.problem;  // the two whole chunks before it stand
    EXPECT_GT(got.size(), 0u);
    EXPECT_LT(got.size(), 300u);
  }
}

TEST(ChunkedMcap, AFileCutAnywhereGivesItsWholeChunks) {
  const fs::path file = scratch("tocut.mcap");
  const Written w = writeFile(file, {});
  const fs::path cut = scratch("cut.mcap");
  int cuts = 0;
  for (size_t at = 8; at < w.bytes.size(); at += 41) {
    writeBytes(cut, std::string_view(w.bytes).substr(0, at));
    McapReadSummary s;
    bool ok = false;
    const auto got = readAll(cut, s, ok);
    ASSERT_TRUE(ok) << at;
    EXPECT_FALSE(s.complete) << at;
    EXPECT_FALSE(s.problem.empty()) << at;
    // The messages of the chunks wholly before the cut: those on disk by then, or with the
    // chunk whose message indexes were cut, one more chunk.
    int lo = 0, hi = 300;
    for (const auto& [bytes, n] : w.on_disk) {
      if (bytes <= at) lo = n;
      if (bytes > at) {
        hi = n;
        break;
      }
    }
    EXPECT_GE(static_cast<int>(got.size()), lo) << at;
    EXPECT_LE(static_cast<int>(got.size()), hi) << at;
    for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], payload(static_cast<int>(i))) << at;
    ++cuts;
  }
  EXPECT_GT(cuts, 100);
  // An empty file and one that is not MCAP are errors, not recordings cut short.
  writeBytes(cut, "");
  EXPECT_FALSE(readMcapChunked(cut, [](const io::McapChannel&, const io::McapMessage&) {
                 return Status{};
               }).ok());
  writeBytes(cut, "FLASER 3 1 2 3\n");
  EXPECT_FALSE(readMcapChunked(cut, [](const io::McapChannel&, const io::McapMessage&) {
                 return Status{};
               }).ok());
}

TEST(ChunkedMcap, TheUnchunkedFilesOfOlderColavStillRead) {
  const fs::path file = scratch("old.mcap");
  {
    auto w = io::McapWriter::create(file, "colav old");
    ASSERT_TRUE(w.ok());
    const auto c = w.value()->addChannel(w.value()->addSchema("test.A", "{}"), "/a");
    for (int i = 0; i < 5; ++i) w.value()->write(c, static_cast<std::uint64_t>(i), payload(i));
    ASSERT_TRUE(w.value()->close().ok());
  }
  McapReadSummary s;
  bool ok = false;
  const auto got = readAll(file, s, ok);
  ASSERT_TRUE(ok);
  EXPECT_TRUE(s.complete) << s.problem;
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[4], payload(4));
  EXPECT_EQ(s.chunks, 0u);
}

}  // namespace
}  // namespace colav::sim
