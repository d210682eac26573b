// Our MCAP writer and reader: a channel's metadata comes back (the reader once viewed freed
// memory there), and what was flushed is what a file copied mid-write holds.
#include "colav/io/mcap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace colav::io {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_mcap_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Mcap, AChannelsMetadataAndMessagesReadBack) {
  const fs::path file = scratch("metadata.mcap");
  {
    auto w = McapWriter::create(file, "colav test");
    ASSERT_TRUE(w.ok()) << w.error().message;
    const auto schema = w.value()->addSchema("test.Thing", R"({"type":"object"})");
    const auto channel = w.value()->addChannel(
        schema, "/thing",
        {{"frame", "base_link"}, {"a longer key than fits inline", std::string(300, 'x')}});
    w.value()->write(channel, 5, R"({"n":1})");
    w.value()->write(channel, 7, R"({"n":2})");
    ASSERT_TRUE(w.value()->close().ok());
  }
  const auto f = readMcap(file);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_TRUE(f->complete) << f->problem;
  ASSERT_EQ(f->channels.size(), 1u);
  const McapChannel& c = f->channels.begin()->second;
  EXPECT_EQ(c.topic, "/thing");
  ASSERT_EQ(c.metadata.size(), 2u);
  EXPECT_EQ(c.metadata.at("frame"), "base_link");
  EXPECT_EQ(c.metadata.at("a longer key than fits inline"), std::string(300, 'x'));
  ASSERT_EQ(f->messages.size(), 2u);
  EXPECT_EQ(f->messages[1].data, R"({"n":2})");
  EXPECT_EQ(f->messages[1].log_time_ns, 7u);
  fs::remove_all(file.parent_path());
}

TEST(Mcap, WhatWasFlushedIsInTheFileWhileItIsStillBeingWritten) {
  const fs::path file = scratch("flushed.mcap");
  auto w = McapWriter::create(file, "colav test");
  ASSERT_TRUE(w.ok()) << w.error().message;
  const auto channel = w.value()->addChannel(w.value()->addSchema("test.Thing", "{}"), "/thing");
  w.value()->write(channel, 1, R"({"n":1})");
  w.value()->write(channel, 2, R"({"n":2})");
  w.value()->flush();
  // A copy now is what a program killed at this point leaves.
  const fs::path copy = scratch("copy.mcap");
  std::ofstream(copy, std::ios::binary) << contents(file);
  const auto f = readMcap(copy);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_FALSE(f->complete);
  ASSERT_EQ(f->messages.size(), 2u);
  EXPECT_EQ(f->messages[0].data, R"({"n":1})");
  ASSERT_TRUE(w.value()->close().ok());
  fs::remove_all(file.parent_path());
}

}  // namespace
}  // namespace colav::io
