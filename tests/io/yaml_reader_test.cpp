// The one YAML reader of colav_io (yaml_reader.hpp): a map read against a small schema, every
// error in the one format FILE:LINE:COL: path: what.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "colav/io/yaml_reader.hpp"

namespace colav::io {
namespace {

YamlField number(std::string_view name, YamlSign sign, bool required = false) {
  YamlField f;
  f.name = name;
  f.type = YamlType::kNumber;
  f.sign = sign;
  f.required = required;
  return f;
}

constexpr std::array<std::string_view, 2> kModes{"fast", "slow"};

/// A small schema: a required positive speed, a count in [1, 10], a mode and a flag.
struct Fixture {
  std::array<YamlField, 4> fields;
  YamlSchema schema;
  Fixture() {
    fields[0] = number("speed", YamlSign::kPositive, true);
    fields[1].name = "count";
    fields[1].type = YamlType::kWholeNumber;
    fields[1].description = "a whole number of tries >= 1";
    fields[1].min_whole = 1;
    fields[1].max_whole = 10;
    fields[2].name = "mode";
    fields[2].type = YamlType::kChoice;
    fields[2].choices = kModes;
    fields[3].name = "loop";
    fields[3].type = YamlType::kBool;
    schema.fields = fields;
    schema.bound = {100.0, "the test's limit"};
  }
};

/// The first error reading `text` as the fixture's map "cfg" (each value read in schema order).
std::string errorOf(const std::string& text) {
  const Fixture fx;
  const YAML::Node root = YAML::Load(text);
  Result<YamlMap> m =
      YamlMap::read("t.yaml", root["cfg"], root.Mark(), "cfg", &fx.schema, "in cfg");
  if (!m) return m.error().message;
  double speed = 0.0;
  std::uint64_t count = 0;
  int mode = 0;
  bool loop = false;
  if (Status st = m->number("speed", speed); !st) return st.error().message;
  if (Status st = m->wholeNumber("count", count); !st) return st.error().message;
  if (Status st = m->choice("mode", mode); !st) return st.error().message;
  if (Status st = m->boolean("loop", loop); !st) return st.error().message;
  return "accepted";
}

TEST(YamlReader, EveryErrorIsFileLineColumnPathWhat) {
  EXPECT_EQ(errorOf("cfg:\n  speed: -1\n"),
            "t.yaml:2:10: cfg.speed: expected a positive number, got -1");
  EXPECT_EQ(errorOf("cfg:\n  speed: nan\n"),
            "t.yaml:2:10: cfg.speed: expected a positive number, got nan");
  EXPECT_EQ(errorOf("cfg:\n  speed: 1e3\n"),
            "t.yaml:2:10: cfg.speed: 1e3 is beyond 100, the test's limit");
  EXPECT_EQ(errorOf("cfg:\n  speed: [1]\n"),
            "t.yaml:2:10: cfg.speed: expected a positive number, got a list of 1 item");
  EXPECT_EQ(errorOf("cfg:\n  speed: 1\n  count: 0\n"),
            "t.yaml:3:10: cfg.count: expected a whole number of tries >= 1, got 0");
  EXPECT_EQ(errorOf("cfg:\n  speed: 1\n  count: 11\n"),
            "t.yaml:3:10: cfg.count: 11 is more than the 10");
  EXPECT_EQ(errorOf("cfg: {speed: 1, mode: quick}\n"),
            "t.yaml:1:23: cfg.mode: expected fast or slow, got 'quick'");
  EXPECT_EQ(errorOf("cfg: {speed: 1, loop: yes}\n"),
            "t.yaml:1:23: cfg.loop: expected true or false, got 'yes'");
  EXPECT_EQ(errorOf("cfg: {speed: 1, count: 3, mode: slow, loop: true}\n"), "accepted");
}

TEST(YamlReader, KeysAreCheckedAgainstTheSchema) {
  EXPECT_EQ(errorOf("cfg:\n  count: 2\n"),
            "t.yaml:1:1: cfg.speed: required key missing (expected a positive number)");
  EXPECT_EQ(errorOf("cfg:\n  speed: 1\n  sped: 2\n"),
            "t.yaml:3:3: cfg.sped: unknown key 'sped' in cfg (expected one of: speed, count, mode, "
            "loop)");
  EXPECT_EQ(errorOf("cfg:\n  speed: 1\n  speed: 2\n"),
            "t.yaml:3:3: cfg.speed: key 'speed' is given twice (first on line 2)");
  EXPECT_EQ(errorOf("cfg:\n  [1]: 2\n"),
            "t.yaml:2:3: cfg: expected a key name, got a list of 1 item");
  EXPECT_EQ(errorOf("cfg: [1, 2]\n"),
            "t.yaml:1:1: cfg: expected a map of 'key: value' entries, got a list of 2 items");
}

TEST(YamlReader, ATableOfNamesSuggestsTheNearestInsteadOfListingThem) {
  Fixture fx;
  fx.schema.noun = "parameter";
  fx.schema.list_keys = false;
  fx.schema.hint = "a name from the table";
  const YAML::Node root = YAML::Load("spede: 1\nwhatever: 2\n");
  Result<YamlMap> m = YamlMap::read("p.yaml", root, root.Mark(), "", nullptr);
  ASSERT_TRUE(m.ok());
  const Status near = m->checkKeys(fx.schema, {});
  ASSERT_FALSE(near.ok());
  EXPECT_EQ(near.error().message,
            "p.yaml:1:1: spede: unknown parameter 'spede' (did you mean 'speed'?)");
  const YAML::Node far = YAML::Load("whatever: 2\n");
  Result<YamlMap> f = YamlMap::read("p.yaml", far, far.Mark(), "", &fx.schema);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message,
            "p.yaml:1:1: whatever: unknown parameter 'whatever' (expected a name from the table)");
}

TEST(YamlReader, AnErrorWithoutAPlaceIsAtTheFilesStart) {
  EXPECT_EQ(yamlError("f.yaml", YAML::Mark::null_mark(), "", "the file is empty").message,
            "f.yaml:1:1: the file is empty");
  EXPECT_EQ(editDistance("l_secc", "l_sec"), 1u);
  EXPECT_EQ(editDistance("", "abc"), 3u);
}

}  // namespace
}  // namespace colav::io
