#include "colav/core/params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

namespace colav::core {
namespace {

TEST(Params, TableCoversEveryParameterTheIssueNames) {
  for (const char* name :
       {"l_sec", "l_sec_min", "k_v", "k_omega", "k_shift", "shift_max", "grid_width",
        "grid_height", "cell_size", "memory", "eps_max", "heuristic", "dt", "reaction_time",
        "max_v", "max_omega", "max_acc_v", "max_acc_omega", "escape_v", "escape_omega",
        "goal_tolerance", "goal_angle_tolerance", "drive", "length", "width", "radius",
        "track_width", "blind_sectors", "range_cutoff"}) {
    EXPECT_NE(findParam(name), nullptr) << name;
  }
}

TEST(Params, SecurityDistanceGainsAndShiftComeFirst) {
  const auto table = parameterTable();
  ASSERT_GE(table.size(), 5u);
  EXPECT_EQ(table[0].name, "l_sec");
  EXPECT_EQ(table[1].name, "k_v");
  EXPECT_EQ(table[2].name, "k_omega");
  EXPECT_EQ(table[3].name, "k_shift");
  EXPECT_EQ(table[4].name, "shift_max");
}

TEST(Params, EveryRowIsDescribedUniqueAndItsDefaultInRange) {
  std::set<std::string_view> names;
  const Params defaults;
  for (const auto& spec : parameterTable()) {
    EXPECT_TRUE(names.insert(spec.name).second) << "duplicate " << spec.name;
    EXPECT_FALSE(spec.description.empty()) << spec.name;
    EXPECT_FALSE(spec.group.empty()) << spec.name;
    if (spec.kind == ParamKind::kSectors) continue;
    const double v = paramValue(defaults, spec);
    EXPECT_GE(v, spec.min) << spec.name;
    EXPECT_LE(v, spec.max) << spec.name;
  }
  EXPECT_TRUE(validate(defaults).ok());
}

TEST(Params, OutOfRangeValueIsRejectedWithNameAndRange) {
  Params p;
  const Status s = setParamValue(p, *findParam("l_sec"), 0.9);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("l_sec"), std::string::npos);
  EXPECT_NE(s.error().message.find("[0, 0.5]"), std::string::npos) << s.error().message;
  EXPECT_EQ(p.l_sec_m, Params{}.l_sec_m);  // nothing changed
  EXPECT_FALSE(setParamValue(p, *findParam("l_sec"), std::nan("")).ok());
  EXPECT_FALSE(setParamValue(p, *findParam("grid_width"), 100.5).ok());
}

TEST(Params, TextForms) {
  Params p;
  ASSERT_TRUE(setParamFromString(p, "heuristic", "manhattan").ok());
  EXPECT_EQ(p.heuristic, Heuristic::kManhattan);
  ASSERT_TRUE(setParamFromString(p, "drive", "omni").ok());
  EXPECT_EQ(p.drive, DriveType::kOmni);
  const Status bad_enum = setParamFromString(p, "drive", "tank");
  ASSERT_FALSE(bad_enum.ok());
  EXPECT_NE(bad_enum.error().message.find("differential, omni"), std::string::npos);
  EXPECT_FALSE(setParamFromString(p, "no_such", "1").ok());
  EXPECT_FALSE(setParamFromString(p, "k_v", "fast").ok());
  ASSERT_TRUE(setParamFromString(p, "blind_sectors", "170:190,-10:10").ok());
  ASSERT_EQ(p.blind_sectors.size(), 2u);
  EXPECT_NEAR(p.blind_sectors[0].from_rad, 170 * M_PI / 180, 1e-12);
  EXPECT_NEAR(p.blind_sectors[1].to_rad, 10 * M_PI / 180, 1e-12);
  EXPECT_FALSE(setParamFromString(p, "blind_sectors", "170-190").ok());
}

TEST(Params, FormatAndParseRoundTripEveryParameter) {
  Params p;
  p.blind_sectors = {{0.5, 1.0}};
  p.heuristic = Heuristic::kManhattan;
  p.l_sec_m = 0.123;
  for (const auto& spec : parameterTable()) {
    Params q;
    ASSERT_TRUE(setParamFromString(q, spec.name, formatParam(p, spec)).ok()) << spec.name;
    EXPECT_EQ(formatParam(q, spec), formatParam(p, spec)) << spec.name;
  }
}

TEST(Params, CrossChecks) {
  Params p;
  p.l_sec_min_m = 0.2;
  p.l_sec_m = 0.1;
  EXPECT_FALSE(validate(p).ok());
  Params q;
  q.escape_v_mps = 1.0;
  q.max_v_mps = 0.5;
  EXPECT_FALSE(validate(q).ok());
}

}  // namespace
}  // namespace colav::core
