#include "colav/core/hit_memory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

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
  m.update(0.0, 3.0, 0.0, {0, 0, 0}, nothing, fresh, {0, 0});
  EXPECT_EQ(m.hits().size(), 2u);  // the first two share a cell
  m.update(2.0, 3.0, 0.0, {0, 0, 0}, nothing, {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 2u);
  m.update(3.5, 3.0, 0.0, {0, 0, 0}, nothing, {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 0u);  // older than 3 s
}

TEST(HitMemory, ForgetsAHitANewerBeamPassesThrough) {
  HitMemory m;
  m.reset(240, 0.05);
  const std::vector<Hit> fresh{{{1.0, 0.0}, 0.0}, {{0.0, 1.0}, 0.0}};
  m.update(0.0, 5.0, 0.0, {0, 0, 0}, fan(std::nan("")), fresh, {0, 0});
  ASSERT_EQ(m.hits().size(), 2u);
  // Beams reach 3 m everywhere except around 90 degrees (blind: NaN): the hit ahead is gone,
  // the one on the left, unseen, stays.
  LaserScan s = fan(3.0);
  for (size_t i = 0; i < s.angles.size(); ++i) {
    if (std::abs(s.angles[i] - M_PI / 2) < 0.1) s.ranges[i] = std::nan("");
  }
  m.update(0.1, 5.0, 0.0, {0, 0, 0}, s, {}, {0, 0});
  ASSERT_EQ(m.hits().size(), 1u);
  EXPECT_NEAR(m.hits()[0].point.y(), 1.0, 1e-12);
  // A beam that ends at the hit does not erase it.
  m.update(0.2, 5.0, 0.0, {0, 0, 0}, fan(1.0), {}, {0, 0});
  EXPECT_EQ(m.hits().size(), 1u);
}

TEST(HitMemory, WhatTheLaserDoesNotSeeNowIsKeptForUnseenMemory) {
  // A 180 degree laser facing +x, every beam returning at 1 m but those near +45 degrees (no
  // reading). Hits: on the 1 m circle ahead (seen: a beam returns there), 2 m ahead (behind the
  // 1 m returns: what is in its way is seen), behind the robot (outside the field of view) and
  // at 1.5 m on +45 degrees (no reading).
  LaserScan s = LaserScan::uniform(181, M_PI, 10.0);
  for (size_t i = 0; i < s.angles.size(); ++i) {
    s.ranges[i] = std::abs(s.angles[i] - M_PI / 4) < 0.05 ? std::nan("") : 1.0;
  }
  const Vec2 diag{std::cos(M_PI / 4), std::sin(M_PI / 4)};
  const std::vector<Hit> fresh{{{1.0, 0.0}, 0.0}, {{-1.0, 0.0}, 0.0}, {{2.0, 0.3}, 0.0},
                               {1.5 * diag, 0.0}};
  for (const double unseen : {30.0, 0.0}) {
    SCOPED_TRACE(unseen);
    HitMemory m;
    m.reset(240, 0.05);
    m.update(0.0, 3.0, unseen, {0, 0, 0}, s, fresh, {0, 0});
    ASSERT_EQ(m.hits().size(), 4u);
    m.update(2.9, 3.0, unseen, {0, 0, 0}, s, {}, {0, 0});
    EXPECT_EQ(m.hits().size(), 4u);  // all younger than `memory`
    m.update(3.1, 3.0, unseen, {0, 0, 0}, s, {}, {0, 0});
    if (unseen == 0.0) {
      EXPECT_EQ(m.hits().size(), 0u);  // as before: all older than `memory`
      continue;
    }
    ASSERT_EQ(m.hits().size(), 2u);  // the seen ones go after `memory`, the unseen stay
    for (const Hit& h : m.hits()) EXPECT_TRUE(h.point.x() < 0.0 || h.point.y() > 1.0);
    m.update(29.9, 3.0, unseen, {0, 0, 0}, s, {}, {0, 0});
    EXPECT_EQ(m.hits().size(), 2u);
    m.update(30.1, 3.0, unseen, {0, 0, 0}, s, {}, {0, 0});
    EXPECT_EQ(m.hits().size(), 0u);  // and go after `unseen_memory`
    // Seen through, an unseen hit goes at once, however young.
    m.update(31.0, 3.0, unseen, {0, 0, 0}, s, fresh, {0, 0});
    m.update(31.1, 3.0, unseen, {0, 0, 0}, fan(5.0), {}, {0, 0});
    EXPECT_EQ(m.hits().size(), 0u);
  }
}

TEST(HitMemory, DropsHitsOutsideTheWindow) {
  HitMemory m;
  m.reset(100, 0.05);  // 5 m window
  m.update(0.0, 5.0, 0.0, {0, 0, 0}, fan(std::nan("")), std::vector<Hit>{{{1.0, 0.0}, 0.0}},
           {0, 0});
  m.update(0.1, 5.0, 0.0, {0, 0, 0}, fan(std::nan("")), {}, {4.0, 0});
  EXPECT_EQ(m.hits().size(), 0u);
}

// HitMemory as it was before it kept each held hit's key and slot (issue 19), for comparison.
class ReferenceMemory {
 public:
  explicit ReferenceMemory(int window) : window_(window) {
    slots_.assign(static_cast<size_t>(window) * static_cast<size_t>(window), Slot{});
  }
  const std::vector<Hit>& hits() const { return list_; }
  void clear(double cell_m) {
    cell_ = cell_m;
    std::fill(slots_.begin(), slots_.end(), Slot{});
    list_.clear();
  }

  // With unseen_s (HitMemory's rule since 4b66d30): a hit the scan does not look at, found by
  // the plain atan2 path alone, stays until max(duration_s, unseen_s).
  void update(double stamp, double duration_s, const Pose2& laser_pose, const LaserScan& scan,
              const std::vector<Hit>& fresh, const Vec2& window_center, double unseen_s = 0.0) {
    const size_t n = scan.angles.size();
    sorted_ = n >= 2 && std::is_sorted(scan.angles.begin(), scan.angles.end());
    uniform_ = full_circle_ = false;
    spacing_ = 0.0;
    if (sorted_) {
      spacing_ = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
      uniform_ = spacing_ > 0;
      for (size_t i = 0; i < n && uniform_; ++i) {
        uniform_ =
            std::abs(scan.angles[i] - (scan.angles.front() + i * spacing_)) < 1e-6 * spacing_;
      }
      full_circle_ = spacing_ * static_cast<double>(n) > 2.0 * M_PI - 1e-6;
    }
    const double half = 0.5 * window_ * cell_ - cell_;
    auto in_window = [&](const Vec2& p) {
      return std::abs(p.x() - window_center.x()) < half &&
             std::abs(p.y() - window_center.y()) < half;
    };
    scratch_.clear();
    for (const Hit& h : list_) {
      int slot = 0;
      (void)keyOf(h.point, &slot);
      slots_[slot] = Slot{};
      if (h.stamp < stamp - std::max(duration_s, unseen_s) || h.stamp > stamp ||
          !in_window(h.point)) {
        continue;
      }
      const Seen seen = sight(h, laser_pose, scan);
      if (seen == Seen::kThrough) continue;
      if (seen == Seen::kLooked && h.stamp < stamp - duration_s) continue;
      scratch_.push_back(h);
    }
    list_.clear();
    auto insert = [&](const Hit& h) {
      int slot = 0;
      const std::int64_t key = keyOf(h.point, &slot);
      Slot& s = slots_[slot];
      if (s.key == key) {
        if (h.stamp >= list_[s.list_index].stamp) list_[s.list_index] = h;
        return;
      }
      if (s.key != -1) {
        list_[s.list_index] = h;
        s.key = key;
        return;
      }
      s.key = key;
      s.list_index = static_cast<int>(list_.size());
      list_.push_back(h);
    };
    for (const Hit& h : scratch_) insert(h);
    for (const Hit& h : fresh) {
      if (in_window(h.point)) insert(h);
    }
  }

 private:
  struct Slot {
    std::int64_t key = -1;
    int list_index = -1;
  };
  std::int64_t keyOf(const Vec2& p, int* slot) const {
    const std::int64_t gx = static_cast<std::int64_t>(std::floor(p.x() / cell_));
    const std::int64_t gy = static_cast<std::int64_t>(std::floor(p.y() / cell_));
    const std::int64_t w = window_;
    const std::int64_t sx = ((gx % w) + w) % w, sy = ((gy % w) + w) % w;
    *slot = static_cast<int>(sy * w + sx);
    return (gx + (std::int64_t{1} << 31)) << 32 | ((gy + (std::int64_t{1} << 31)) & 0xffffffff);
  }
  enum class Seen { kThrough, kLooked, kNot };
  Seen sight(const Hit& h, const Pose2& laser_pose, const LaserScan& scan) const {
    const size_t n = scan.angles.size();
    if (!sorted_ || n < 2) return Seen::kNot;
    const double dx = h.point.x() - laser_pose.x, dy = h.point.y() - laser_pose.y;
    const double r = std::sqrt(dx * dx + dy * dy);
    const double bearing = wrapAngle(std::atan2(dy, dx) - laser_pose.theta);
    size_t i = 0;
    if (uniform_) {
      long k = std::lround((bearing - scan.angles.front()) / spacing_);
      const long count = static_cast<long>(n);
      if (full_circle_) k = ((k % count) + count) % count;
      if (k < 0 || k >= count) return Seen::kNot;
      i = static_cast<size_t>(k);
    } else {
      const auto it = std::lower_bound(scan.angles.begin(), scan.angles.end(), bearing);
      i = static_cast<size_t>(it - scan.angles.begin());
      if (i == n || (i > 0 && bearing - scan.angles[i - 1] < scan.angles[i] - bearing)) --i;
    }
    if (std::abs(wrapAngle(scan.angles[i] - bearing)) > 0.5 * spacing_ + 1e-9) return Seen::kNot;
    const double ri = scan.ranges[i];
    if (std::isnan(ri) || ri <= 0.0) return Seen::kNot;
    if (!std::isfinite(ri) || ri > scan.max_range_m) return Seen::kLooked;
    return ri > r + 2.0 * cell_ + r * spacing_ ? Seen::kThrough : Seen::kLooked;
  }

  int window_;
  double cell_ = 0.05;
  bool sorted_ = false, uniform_ = false, full_circle_ = false;
  double spacing_ = 0.0;
  std::vector<Slot> slots_;
  std::vector<Hit> list_, scratch_;
};

// A robot wandering among random points with a full-circle, a front-half, a 270-degree and an
// uneven scan, in a window small enough for cells to alias, beams with no reading (NaN) and
// with nothing in range (inf): every update must hold exactly the reference's hits.
void wanderAndCompare(double unseen_s, int steps) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec2> world;
  for (int i = 0; i < 3000; ++i) world.push_back({-12 + 24 * u(rng), -12 + 24 * u(rng)});
  LaserScan uneven = LaserScan::uniform(180, M_PI, 8.0);
  for (size_t i = 1; i + 1 < uneven.angles.size(); ++i) uneven.angles[i] += 0.004 * (u(rng) - 0.5);
  const LaserScan scans[] = {LaserScan::uniform(360, 2 * M_PI, 8.0),
                             LaserScan::uniform(181, M_PI, 8.0),
                             LaserScan::uniform(541, 1.5 * M_PI, 8.0), uneven};
  for (const LaserScan& proto : scans) {
    HitMemory m;
    m.reset(160, 0.05);
    ReferenceMemory want(160);
    Pose2 pose{0, 0, 0};
    for (int step = 0; step < steps; ++step) {
      const double stamp = 0.1 * step;
      pose = {pose.x + 0.08 * std::cos(pose.theta), pose.y + 0.08 * std::sin(pose.theta),
              pose.theta + 0.3 * (u(rng) - 0.5) + (step % 50 == 0 ? 8.0 : 0.0)};
      LaserScan scan = proto;
      std::vector<Hit> fresh;
      for (size_t i = 0; i < scan.angles.size(); ++i) {
        scan.ranges[i] = i % 17 == 0   ? std::nan("")
                         : i % 23 == 0 ? std::numeric_limits<double>::infinity()
                                       : 0.5 + 7.0 * u(rng);
        if (!std::isfinite(scan.ranges[i])) continue;
        if (u(rng) < 0.7) continue;  // most beams pass through: a moving, thinning world
        const double a = pose.theta + scan.angles[i];
        const Vec2 p = world[static_cast<size_t>(u(rng) * 2999)];
        fresh.push_back({{pose.x + scan.ranges[i] * std::cos(a) + 0.01 * p.x(),
                          pose.y + scan.ranges[i] * std::sin(a) + 0.01 * p.y()},
                         stamp});
      }
      m.update(stamp, 3.0, unseen_s, pose, scan, fresh, pose.position());
      want.update(stamp, 3.0, pose, scan, fresh, pose.position(), unseen_s);
      ASSERT_EQ(m.hits().size(), want.hits().size()) << "step " << step;
      for (size_t k = 0; k < want.hits().size(); ++k) {
        ASSERT_EQ(m.hits()[k].point, want.hits()[k].point) << "step " << step << ", hit " << k;
        ASSERT_EQ(m.hits()[k].stamp, want.hits()[k].stamp) << "step " << step << ", hit " << k;
      }
    }
  }
}

TEST(HitMemory, KeepsTheSameHitsInTheSameOrderAsBefore) { wanderAndCompare(0.0, 150); }

// The same with unseen hits kept 30 s: what the fast paths (and the cone behind a laser that
// does not see all round) call unseen, the plain atan2 path does too.
TEST(HitMemory, KeepsTheUnseenHitsThePlainPathWould) { wanderAndCompare(30.0, 400); }

TEST(HitMemory, HitsBetweenTwoBeamsAreJudgedByTheSameBeamAsBefore) {
  // Hits at bearings half-way between two beams, and a hair either side, and around +-pi, from
  // laser headings that need wrapping; beams alternate between seeing through (long) and not
  // (short), so the beam a hit is judged by decides whether it stays. The beam is found
  // without atan2 away from such points (issue 19): the held hits must be exactly the old ones.
  const double offsets[] = {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 0.25};
  const LaserScan protos[] = {LaserScan::uniform(360, 2 * M_PI, 8.0),
                              LaserScan::uniform(181, M_PI, 8.0),
                              LaserScan::uniform(1081, 1.5 * M_PI, 8.0)};
  const double headings[] = {0.0, 0.3, -2.9, 7.3, -40.1};
  size_t judged = 0, kept = 0;
  HitMemory m;
  ReferenceMemory want(320);
  for (const LaserScan& proto : protos) {
    const double spacing = proto.angles[1] - proto.angles[0];
    LaserScan scan = proto;
    for (size_t i = 0; i < scan.ranges.size(); ++i) scan.ranges[i] = i % 2 == 0 ? 7.5 : 0.5;
    for (const double heading : headings) {
      for (const double off : offsets) {
        const Pose2 laser{0.3, -0.2, heading};
        auto at = [&](double a) {
          return Hit{{laser.x + 1.5 * std::cos(a), laser.y + 1.5 * std::sin(a)}, 0.0};
        };
        std::vector<Hit> fresh;
        for (size_t i = 0; i + 1 < proto.angles.size(); i += 3) {
          fresh.push_back(at(heading + proto.angles[i] + (0.5 + off) * spacing));
        }
        fresh.push_back(at(heading + M_PI + off));  // around the wrap at +-pi
        fresh.push_back(at(heading - M_PI - off));
        m.reset(320, 0.01);  // cells small enough for every hit to keep its own
        want.clear(0.01);
        m.update(0.0, 3.0, 0.0, laser, fan(std::nan("")), fresh, laser.position());
        want.update(0.0, 3.0, laser, fan(std::nan("")), fresh, laser.position());
        ASSERT_EQ(m.hits().size(), want.hits().size());
        m.update(0.1, 3.0, 0.0, laser, scan, {}, laser.position());
        want.update(0.1, 3.0, laser, scan, {}, laser.position());
        ASSERT_EQ(m.hits().size(), want.hits().size()) << "heading " << heading << ", " << off;
        for (size_t k = 0; k < want.hits().size(); ++k) {
          ASSERT_EQ(m.hits()[k].point, want.hits()[k].point) << "heading " << heading << ", " << k;
        }
        judged += fresh.size();
        kept += want.hits().size();
      }
    }
  }
  EXPECT_GT(judged, 10000u);
  EXPECT_GT(kept, judged / 4);  // some stay, many go
  EXPECT_LT(kept, judged * 3 / 4);
}

}  // namespace
}  // namespace colav::core
