#include "colav/core/hit_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace colav::core {
namespace {

LaserScan fan(double range) {
  LaserScan s = LaserScan::uniform(360, 2 * M_PI, 10.0);
  for (auto& r : s.ranges) r = range;
  return s;
}

TEST(HitMemory, OnePerCellAndExpiry) {
  HitMemory m;
  m.reset(240, 0.05);
  const std::vector<Hit> fresh{{{1.01, 0.01}, 0.0}, {{1.02, 0.02}, 0.0}, {{2.0, 0.0}, 0.0}};
  LaserScan nothing = fan(std::nan(""));
  m.update(0.0, 3.0, {0, 0, 0}, nothing, fresh, {0, 0});
  EXPECT_EQ(m.hits().size(), 2u);  // the first two share a cell
  m.update(2.0, 3.0, {0, 0, 0}, nothing, {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 2u);
  m.update(3.5, 3.0, {0, 0, 0}, nothing, {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 0u);  // older than 3 s
}

TEST(HitMemory, ForgetsAHitANewerBeamPassesThrough) {
  HitMemory m;
  m.reset(240, 0.05);
  const std::vector<Hit> fresh{{{1.0, 0.0}, 0.0}, {{0.0, 1.0}, 0.0}};
  m.update(0.0, 5.0, {0, 0, 0}, fan(std::nan("")), fresh, {0, 0});
  ASSERT_EQ(m.hits().size(), 2u);
  // Beams reach 3 m everywhere except around 90 degrees (blind: NaN): the hit ahead is gone,
  // the one on the left, unseen, stays.
  LaserScan s = fan(3.0);
  for (size_t i = 0; i < s.angles.size(); ++i) {
    if (std::abs(s.angles[i] - M_PI / 2) < 0.1) s.ranges[i] = std::nan("");
  }
  m.update(0.1, 5.0, {0, 0, 0}, s, {}, {0, 0});
  ASSERT_EQ(m.hits().size(), 1u);
  EXPECT_NEAR(m.hits()[0].point.y(), 1.0, 1e-12);
  // A beam that ends at the hit does not erase it.
  m.update(0.2, 5.0, {0, 0, 0}, fan(1.0), {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 1u);
}

TEST(HitMemory, DropsHitsOutsideTheWindow) {
  HitMemory m;
  m.reset(100, 0.05);  // 5 m window
  m.update(0.0, 5.0, {0, 0, 0}, fan(std::nan("")), std::vector<Hit>{{{1.0, 0.0}, 0.0}}, {0, 0});
  m.update(0.1, 5.0, {0, 0, 0}, fan(std::nan("")), {}, {4.0, 0});
  EXPECT_EQ(m.hits().size(), 0u);
}

}  // namespace
}  // namespace colav::core
