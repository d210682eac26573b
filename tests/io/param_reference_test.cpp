// The parameter reference (Markdown) from the parameter table: every row with its default,
// range, unit and description, in its group's table; enums with their choices; sectors explained.
#include "colav/io/param_reference.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "colav/core/params.hpp"
#include "fixtures/text_lines.hpp"

namespace colav::io {
namespace {

using core::ParamKind;
using test::lines;

/// `text` as Markdown code (appended piece by piece: GCC 12's -O3 warns, falsely, of an
/// overlapping copy in "`" + s + "`").
std::string code(std::string_view text) {
  std::string out(1, '`');
  out.append(text);
  out.push_back('`');
  return out;
}

/// A table row's cells, split at the pipes Markdown reads as cell borders (not at \|).
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::string cur;
  for (size_t i = 0; i < row.size(); ++i) {
    if (row[i] == '\\' && i + 1 < row.size()) {
      cur += row[++i];  // unescaped, as a reader sees it
    } else if (row[i] == '|') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += row[i];
    }
  }
  out.push_back(cur);
  // Leading and trailing pipes give empty ends; trim the cells' padding.
  std::vector<std::string> trimmed;
  for (size_t i = 1; i + 1 < out.size(); ++i) {
    const size_t a = out[i].find_first_not_of(' '), b = out[i].find_last_not_of(' ');
    trimmed.push_back(a == std::string::npos ? "" : out[i].substr(a, b - a + 1));
  }
  return trimmed;
}

std::string tenDigits(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

TEST(ParamReference, EveryRowOfTheTableAppearsWithItsDefaultRangeUnitAndDescription) {
  const std::string md = paramReferenceMarkdown();
  const std::vector<std::string> ls = lines(md);
  ASSERT_FALSE(ls.empty());
  EXPECT_EQ(ls[0], kParamReferenceNotice);
  EXPECT_NE(ls[0].find("param-reference"), std::string::npos);

  const core::Params defaults{};
  int rows = 0;
  for (const core::ParamSpec& spec : core::parameterTable()) {
    SCOPED_TRACE(std::string(spec.name));
    // The row, and the group heading above it.
    const std::string start = "| `" + std::string(spec.name) + "` |";
    size_t at = ls.size(), found = 0;
    for (size_t i = 0; i < ls.size(); ++i) {
      if (ls[i].rfind(start, 0) == 0) {
        at = i;
        ++found;
      }
    }
    ASSERT_EQ(found, 1u) << "the row is missing or twice";
    ++rows;
    std::string heading;
    for (size_t i = at; i-- > 0;) {
      if (ls[i].rfind("## ", 0) == 0) {
        heading = ls[i].substr(3);
        break;
      }
    }
    EXPECT_EQ(heading, spec.group);

    const std::vector<std::string> c = cells(ls[at]);
    ASSERT_EQ(c.size(), 5u) << ls[at];  // name, default, range, unit, description
    EXPECT_EQ(c[3], spec.unit);
    EXPECT_EQ(c[4], spec.description);
    switch (spec.kind) {
      case ParamKind::kReal:
      case ParamKind::kInt:
        EXPECT_EQ(c[1], tenDigits(core::paramValue(defaults, spec)));
        EXPECT_NE(c[2].find(tenDigits(spec.min)), std::string::npos) << c[2];
        EXPECT_NE(c[2].find(tenDigits(spec.max)), std::string::npos) << c[2];
        EXPECT_LT(c[2].find(tenDigits(spec.min)), c[2].rfind(tenDigits(spec.max))) << c[2];
        if (spec.kind == ParamKind::kInt) {
          EXPECT_NE(c[2].find("whole"), std::string::npos);
        }
        break;
      case ParamKind::kEnum:
        EXPECT_EQ(c[1], code(core::formatParam(defaults, spec)));
        for (std::string_view choice : spec.choices) {
          EXPECT_NE(c[2].find(code(choice)), std::string::npos) << c[2];
        }
        break;
      case ParamKind::kSectors:
        EXPECT_EQ(c[1],
                  defaults.blind_sectors.empty() ? "none" : core::formatParam(defaults, spec));
        EXPECT_NE(md.find("blind_sectors: [[-100, -80], [80, 100]]"), std::string::npos);
        EXPECT_NE(md.find("--set blind_sectors=-100:-80,80:100"), std::string::npos);
        EXPECT_NE(md.find("counter-clockwise"), std::string::npos);
        break;
    }
  }
  EXPECT_EQ(rows, static_cast<int>(core::parameterTable().size()));
  // Each group's table has its header once.
  int headers = 0, groups = 0;
  for (const std::string& l : ls) {
    headers += l == "| name | default | range | unit | description |" ? 1 : 0;
    groups += l.rfind("## ", 0) == 0 && l != "## Notation" ? 1 : 0;
  }
  EXPECT_EQ(headers, groups);
  EXPECT_GE(groups, 5);
}

TEST(ParamReference, MarkupInADescriptionIsEscapedSoTheTableHoldsTogether) {
  // k_v's description has `*` and `|` ("k_v*l1*|v|"): unescaped, the row would fall apart.
  const core::ParamSpec* k_v = core::findParam("k_v");
  ASSERT_NE(k_v, nullptr);
  ASSERT_NE(k_v->description.find('|'), std::string_view::npos);
  const std::string md = paramReferenceMarkdown();
  const size_t at = md.find("| `k_v` |");
  ASSERT_NE(at, std::string::npos);
  const std::string row = md.substr(at, md.find('\n', at) - at);
  EXPECT_NE(row.find("k_v\\*l1\\*\\|v\\|"), std::string::npos) << row;
  EXPECT_EQ(cells(row).size(), 5u) << row;
}

}  // namespace
}  // namespace colav::io
