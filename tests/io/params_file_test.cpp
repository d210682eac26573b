#include "colav/io/params_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace colav::io {
namespace {

using core::ParamKind;
using core::Params;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// Every field of two Params equal, exactly.
void expectSameParams(const Params& a, const Params& b) {
  for (const auto& spec : core::parameterTable()) {
    if (spec.kind == ParamKind::kSectors) continue;
    EXPECT_EQ(core::paramValue(a, spec), core::paramValue(b, spec)) << spec.name;
  }
  ASSERT_EQ(a.blind_sectors.size(), b.blind_sectors.size());
  for (size_t i = 0; i < a.blind_sectors.size(); ++i) {
    EXPECT_EQ(a.blind_sectors[i].from_rad, b.blind_sectors[i].from_rad) << i;
    EXPECT_EQ(a.blind_sectors[i].to_rad, b.blind_sectors[i].to_rad) << i;
  }
}

/// Params with every parameter moved away from its default, to awkward (inexact) values.
Params unusualParams() {
  Params p;
  for (const auto& spec : core::parameterTable()) {
    double v = 0.0;
    switch (spec.kind) {
      case ParamKind::kReal:
        v = spec.min + (spec.max - spec.min) * 0.4137;
        break;
      case ParamKind::kInt:
        v = std::floor(spec.min + (spec.max - spec.min) * 0.4137);
        break;
      case ParamKind::kEnum:
        v = static_cast<double>(spec.choices.size() - 1);
        break;
      case ParamKind::kSectors:
        continue;
    }
    EXPECT_TRUE(core::setParamValue(p, spec, v).ok()) << spec.name;
  }
  p.blind_sectors = {{0.1, 0.2},
                     {-1.2345678901234, 3.0},
                     {-100 * M_PI / 180, -80 * M_PI / 180},
                     {2.0 / 3.0, M_PI / 3}};  // from < to, as every sector
  return p;
}

TEST(ParamsFile, DefaultsRoundTrip) {
  const Params defaults;
  const std::string text = dumpParams(defaults);
  const auto back = parseParams(text, "defaults.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message << "\n" << text;
  expectSameParams(defaults, back.value());
}

TEST(ParamsFile, EveryParameterRoundTrips) {
  const Params p = unusualParams();
  ASSERT_TRUE(core::validate(p).ok()) << core::validate(p).error().message;
  const Params defaults;
  for (const auto& spec : core::parameterTable()) {
    if (spec.kind == ParamKind::kSectors) continue;
    EXPECT_NE(core::paramValue(p, spec), core::paramValue(defaults, spec)) << spec.name;
  }
  const std::string text = dumpParams(p);
  const auto back = parseParams(text, "unusual.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message << "\n" << text;
  expectSameParams(p, back.value());
  EXPECT_EQ(dumpParams(back.value()), text);
}

TEST(ParamsFile, DumpNamesEveryParameterWithUnitAndDescription) {
  const std::string text = dumpParams(Params{});
  for (const auto& spec : core::parameterTable()) {
    const std::string name(spec.name);
    const size_t at = text.find("\n" + name + ": ");
    ASSERT_NE(at, std::string::npos) << name;
    const std::string line = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
    EXPECT_TRUE(has(line, "# " + std::string(spec.unit))) << line;
    EXPECT_TRUE(has(line, std::string(spec.description))) << line;
  }
  EXPECT_TRUE(has(text, "blind_sectors: []"));
  EXPECT_TRUE(has(text, "heuristic: octile"));
  EXPECT_TRUE(has(text, "drive: differential"));
}

TEST(ParamsFile, LoadsFileOverBase) {
  const auto path = std::filesystem::path(testing::TempDir()) / "colav_params_load.yaml";
  {
    std::ofstream out(path);
    out << "# a tuning\n"
           "l_sec: 0.08\n"
           "drive: omni\n"
           "heuristic: manhattan\n"
           "grid_width: 300\n"
           "blind_sectors: [[-100, -80], [80, 100]]\n";
  }
  Params base;
  base.max_v_mps = 1.25;
  const auto p = loadParams(path, base);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->l_sec_m, 0.08);
  EXPECT_EQ(p->drive, core::DriveType::kOmni);
  EXPECT_EQ(p->heuristic, core::Heuristic::kManhattan);
  EXPECT_EQ(p->grid_width_cells, 300);
  EXPECT_EQ(p->max_v_mps, 1.25);  // from the base
  EXPECT_EQ(p->k_v, Params{}.k_v);
  ASSERT_EQ(p->blind_sectors.size(), 2u);
  EXPECT_NEAR(p->blind_sectors[0].from_rad, -100 * M_PI / 180, 1e-12);
  EXPECT_NEAR(p->blind_sectors[1].to_rad, 100 * M_PI / 180, 1e-12);
  std::filesystem::remove(path);
}

TEST(ParamsFile, EmptyFileGivesTheBase) {
  Params base;
  base.k_v = 1.5;
  const auto p = parseParams("# nothing\n", "empty.yaml", base);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->k_v, 1.5);
  const auto q = parseParams("", "empty.yaml");
  ASSERT_TRUE(q.ok()) << q.error().message;
  const auto r = parseParams("blind_sectors:\n", "null.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->blind_sectors.empty());
}

TEST(ParamsFile, UnknownKeyNamesFileLineAndKey) {
  const auto path = std::filesystem::path(testing::TempDir()) / "colav_params_unknown.yaml";
  {
    std::ofstream out(path);
    out << "l_sec: 0.1\n\nmax_speed: 3\n";
  }
  const auto p = loadParams(path);
  ASSERT_FALSE(p.ok());
  const std::string& msg = p.error().message;
  EXPECT_TRUE(has(msg, path.string() + ":3:")) << msg;
  EXPECT_TRUE(has(msg, "unknown parameter 'max_speed'")) << msg;
  std::filesystem::remove(path);

  const auto q = parseParams("l_sec_m: 0.1\n", "typo.yaml");
  ASSERT_FALSE(q.ok());
  EXPECT_TRUE(has(q.error().message, "typo.yaml:1:")) << q.error().message;
  EXPECT_TRUE(has(q.error().message, "did you mean 'l_sec'")) << q.error().message;
}

TEST(ParamsFile, OutOfRangeNamesParameterRangeAndLine) {
  const auto p = parseParams("k_v: 0.5\nl_sec: 0.7\n", "range.yaml");
  ASSERT_FALSE(p.ok());
  const std::string& msg = p.error().message;
  // The parameter is named once, as the error's field, with its value and range.
  EXPECT_TRUE(has(msg, "range.yaml:2:8: l_sec: 0.7 is outside its range [0, 0.5] m")) << msg;
  EXPECT_FALSE(has(msg, "'l_sec'")) << msg;

  const auto q = parseParams("grid_width: 5\n", "range.yaml");
  ASSERT_FALSE(q.ok());
  EXPECT_TRUE(has(q.error().message, "[20, 1000]")) << q.error().message;
}

TEST(ParamsFile, WrongTypesAreErrors) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"max_v: fast\n", "is not a number"},
      {"max_v: [1, 2]\n", "expected a number, got a list"},
      {"max_v: {a: 1}\n", "expected a number, got a map"},
      {"max_v:\n", "expected a number, got nothing"},
      {"grid_width: 20.5\n", "not a whole number"},
      {"grid_width: [1]\n", "expected a whole number"},
      {"drive: tank\n", "not one of differential, omni"},
      {"heuristic: [octile]\n", "expected one of octile, manhattan"},
      {"blind_sectors: 5\n", "expected a list of [from_deg, to_deg] pairs"},
      {"blind_sectors: [[1, 2, 3]]\n", "of 3 items"},
      {"blind_sectors: [1, 2]\n", "expected a list of [from_deg, to_deg] pairs"},
      {"blind_sectors: [[a, 2]]\n", "expected a finite number of degrees, got 'a'"},
      {"blind_sectors: [[\"1:2\", 3]]\n", "expected a finite number of degrees"},
      {"[1, 2]: 3\n", "expected a parameter name"},
  };
  for (const auto& c : cases) {
    const auto p = parseParams(std::string("# header\n") + c.text, "types.yaml");
    ASSERT_FALSE(p.ok()) << c.text;
    EXPECT_TRUE(has(p.error().message, "types.yaml:2:")) << p.error().message;
    EXPECT_TRUE(has(p.error().message, c.expect)) << p.error().message;
  }
}

TEST(ParamsFile, MalformedYamlIsAnError) {
  const auto p = parseParams("l_sec: 0.1\nk_v: [0.5\nk_omega: 1\n", "bad.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "bad.yaml:")) << p.error().message;
  EXPECT_TRUE(has(p.error().message, "malformed YAML")) << p.error().message;

  const auto q = parseParams("l_sec: 0.1\n  k_v: 0.2\n k_omega: 3\n", "indent.yaml");
  ASSERT_FALSE(q.ok());
  EXPECT_TRUE(has(q.error().message, "indent.yaml:")) << q.error().message;

  const auto r = parseParams("- l_sec\n- k_v\n", "list.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(has(r.error().message, "list.yaml:1:")) << r.error().message;
  EXPECT_TRUE(has(r.error().message, "expected a map")) << r.error().message;
}

TEST(ParamsFile, DuplicateKeyIsAnError) {
  const auto p = parseParams("l_sec: 0.1\nk_v: 1\nl_sec: 0.2\n", "dup.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "dup.yaml:3:")) << p.error().message;
  EXPECT_TRUE(has(p.error().message, "first on line 1")) << p.error().message;
}

TEST(ParamsFile, ValidationRunsLast) {
  // Each value is in its range, but l_sec_min must not exceed l_sec.
  const auto p = parseParams("l_sec: 0.02\nl_sec_min: 0.03\n", "rules.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "rules.yaml")) << p.error().message;
  EXPECT_TRUE(has(p.error().message, "l_sec_min")) << p.error().message;
  // The order of the keys does not matter: both set before the check.
  const auto q = parseParams("l_sec_min: 0.1\nl_sec: 0.2\n", "rules.yaml");
  EXPECT_TRUE(q.ok()) << q.error().message;
}

TEST(ParamsFile, MissingFileIsAnError) {
  const auto p = loadParams("/nonexistent/colav/params.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_TRUE(has(p.error().message, "/nonexistent/colav/params.yaml")) << p.error().message;
}

}  // namespace
}  // namespace colav::io
