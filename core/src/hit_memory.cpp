#include "colav/core/hit_memory.hpp"

#include <algorithm>
#include <cmath>

#include "colav/core/fast_atan2.hpp"

namespace colav::core {
namespace {

// wrapAngle(a), without std::remainder when `a` already lies in (-pi, pi] (where wrapAngle
// returns it as it is): the same double either way.
inline double wrapNear(double a) { return a > -M_PI && a <= M_PI ? a : wrapAngle(a); }

// std::lround(x): half-way cases away from zero. Exact, since x - trunc(x) is.
inline long roundHalfAway(double x) {
  if (!(std::abs(x) < 0x1p52)) return std::lround(x);
  long k = static_cast<long>(x);  // towards zero
  const double frac = x - static_cast<double>(k);
  if (frac >= 0.5) ++k;
  if (frac <= -0.5) --k;
  return k;
}

}  // namespace

void HitMemory::reset(int window_cells, double cell_m) {
  window_ = std::max(window_cells, 1);
  cell_ = cell_m;
  slots_.assign(static_cast<size_t>(window_) * static_cast<size_t>(window_), Slot{});
  list_.clear();
  places_.clear();
  scratch_.clear();
  scratch_places_.clear();
}

std::int64_t HitMemory::keyOf(const Vec2& p, int* slot) const {
  const std::int64_t gx = static_cast<std::int64_t>(std::floor(p.x() / cell_));
  const std::int64_t gy = static_cast<std::int64_t>(std::floor(p.y() / cell_));
  const std::int64_t w = window_;
  std::int64_t sx = gx % w, sy = gy % w;  // the floored remainders, in [0, w)
  if (sx < 0) sx += w;
  if (sy < 0) sy += w;
  *slot = static_cast<int>(sy * w + sx);
  return (gx + (std::int64_t{1} << 31)) << 32 | ((gy + (std::int64_t{1} << 31)) & 0xffffffff);
}

HitMemory::Sight HitMemory::sight(const Hit& h, const Pose2& laser_pose, const LaserScan& scan,
                                  const BeamIndex& beams) const {
  const size_t n = scan.angles.size();
  if (!beams.sorted || n < 2) return Sight::kUnseen;
  const double dx = h.point.x() - laser_pose.x, dy = h.point.y() - laser_pose.y;
  const double r = std::sqrt(dx * dx + dy * dy);
  if (beams.cone && dx * beams.back_x + dy * beams.back_y > r * beams.cos_half) {
    return Sight::kUnseen;  // behind the laser, well outside its field of view
  }
  if (beams.fast && r > 1e-6 && r < 1e6) {
    // The beam found without std::atan2 wherever that gives the exact path's beam. The bearing
    // here is within 1e-13 rad of the exact one (atan2Near's error and a few roundings of
    // values below 70), so within 2e-9 spacings (spacing >= 1e-4 rad; the product with
    // 1 / spacing adds 2e-10 at most) of the exact index.
    // Farther than kMargin from a half-way point between beams, and from the wrap at +-pi, it
    // rounds to the same beam, and that beam lies within 0.5 - kMargin + 2e-9 + 1e-6 spacings
    // of the bearing (a uniform scan's beams are within 1e-6 spacings of their places): inside
    // the half spacing the exact path checks. Elsewhere the exact path decides.
    constexpr double kMargin = 1e-5;
    double raw = atan2Near(dy, dx) - laser_pose.theta;
    if (!(std::abs(raw) < M_PI)) raw -= 2.0 * M_PI * std::floor(raw * (0.5 / M_PI) + 0.5);
    const double x = (raw - scan.angles.front()) * beams.inv_spacing;
    const double k = std::floor(x + 0.5);
    if (std::abs(raw) < M_PI - 1e-9 && std::abs(x - k) < 0.5 - kMargin) {
      if (k >= 0.0 && k < static_cast<double>(n)) {
        return sightOnBeam(static_cast<size_t>(k), r, scan, beams);
      }
      if (!beams.full_circle) return Sight::kUnseen;  // outside the field of view
    }
  }
  const double bearing = wrapNear(std::atan2(dy, dx) - laser_pose.theta);
  size_t i = 0;
  if (beams.uniform) {
    // Evenly spread beams: the index is arithmetic (a full circle wraps around).
    long k = roundHalfAway((bearing - scan.angles.front()) / beams.spacing);
    const long count = static_cast<long>(n);
    if (beams.full_circle) k = ((k % count) + count) % count;
    if (k < 0 || k >= count) return Sight::kUnseen;
    i = static_cast<size_t>(k);
  } else {
    const auto it = std::lower_bound(scan.angles.begin(), scan.angles.end(), bearing);
    i = static_cast<size_t>(it - scan.angles.begin());
    if (i == n || (i > 0 && bearing - scan.angles[i - 1] < scan.angles[i] - bearing)) --i;
  }
  if (std::abs(wrapNear(scan.angles[i] - bearing)) > 0.5 * beams.spacing + 1e-9) {
    return Sight::kUnseen;
  }
  return sightOnBeam(i, r, scan, beams);
}

HitMemory::Sight HitMemory::sightOnBeam(size_t i, double r, const LaserScan& scan,
                                        const BeamIndex& beams) const {
  const double ri = scan.ranges[i];
  // Only a valid return farther away proves the space free; NaN, inf and blind beams do not.
  // Infinity and "beyond range" say the laser looks there and met nothing: seen, as a return.
  if (std::isnan(ri) || ri <= 0.0) return Sight::kUnseen;
  if (!std::isfinite(ri) || ri > scan.max_range_m) return Sight::kSeen;
  // A return before the hit sees something nearer in its way: the hit's place is not seen, but
  // what is nearer in that direction is, and it is what a footprint turning there meets first
  // (a laser that sees all round keeps nothing longer).
  const double tolerance = 2.0 * cell_ + r * beams.spacing;
  return ri > r + tolerance ? Sight::kThrough : Sight::kSeen;
}

void HitMemory::update(double stamp, double duration_s, double unseen_s, const Pose2& laser_pose,
                       const LaserScan& scan, std::span<const Hit> fresh,
                       const Vec2& window_center) {
  if (slots_.empty()) reset(window_, cell_);
  BeamIndex beams;
  const size_t n = scan.angles.size();
  beams.sorted = n >= 2 && std::is_sorted(scan.angles.begin(), scan.angles.end());
  if (beams.sorted) {
    beams.spacing = (scan.angles.back() - scan.angles.front()) / static_cast<double>(n - 1);
    beams.uniform = beams.spacing > 0;
    for (size_t i = 0; i < n && beams.uniform; ++i) {
      beams.uniform = std::abs(scan.angles[i] - (scan.angles.front() + i * beams.spacing)) <
                      1e-6 * beams.spacing;
    }
    beams.full_circle = beams.spacing * static_cast<double>(n) > 2.0 * M_PI - 1e-6;
    beams.fast = beams.uniform && beams.spacing >= 1e-4 && beams.spacing <= 1.0 &&
                 std::abs(laser_pose.theta) < 64.0 && std::abs(scan.angles.front()) < 64.0;
    beams.inv_spacing = beams.fast ? 1.0 / beams.spacing : 0.0;
    // The field of view, half a spacing beyond the end beams, within (-pi, pi] as sight's
    // bearings are: outside it, sight's every path finds no beam.
    const double lo = scan.angles.front() - 0.5 * beams.spacing;
    const double hi = scan.angles.back() + 0.5 * beams.spacing;
    const double half_angle = M_PI - 0.5 * (hi - lo) - 1e-6;
    if (beams.fast && !beams.full_circle && lo > -M_PI && hi < M_PI && half_angle > 0.0) {
      const double back = laser_pose.theta + 0.5 * (lo + hi) + M_PI;
      beams.cone = true;
      beams.back_x = std::cos(back);
      beams.back_y = std::sin(back);
      beams.cos_half = std::cos(half_angle);
    }
  }
  const double half = 0.5 * window_ * cell_ - cell_;
  auto in_window = [&](const Vec2& p) {
    return std::abs(p.x() - window_center.x()) < half && std::abs(p.y() - window_center.y()) < half;
  };
  const double longest = std::max(duration_s, unseen_s);
  // The hits kept, in their order. Each held hit has a slot of its own, so the kept ones go
  // back into the slots they had (their keys are those they were filed under).
  scratch_.clear();
  scratch_places_.clear();
  for (size_t i = 0; i < list_.size(); ++i) {
    const Hit& h = list_[i];
    slots_[places_[i].slot] = Slot{};
    if (h.stamp < stamp - longest || h.stamp > stamp || !in_window(h.point)) continue;
    const Sight seen = sight(h, laser_pose, scan, beams);
    if (seen == Sight::kThrough) continue;
    if (seen == Sight::kSeen && h.stamp < stamp - duration_s) continue;
    scratch_.push_back(h);
    scratch_places_.push_back(places_[i]);
  }
  list_.swap(scratch_);
  places_.swap(scratch_places_);
  for (size_t i = 0; i < list_.size(); ++i) {
    slots_[places_[i].slot] = Slot{places_[i].key, static_cast<int>(i)};
  }
  auto insert = [&](const Hit& h) {
    int slot = 0;
    const std::int64_t key = keyOf(h.point, &slot);
    Slot& s = slots_[slot];
    if (s.key == key) {
      if (h.stamp >= list_[s.list_index].stamp) list_[s.list_index] = h;
      return;
    }
    if (s.key != -1) {
      list_[s.list_index] = h;  // a toroidal alias of a cell outside the window: replace it
      places_[s.list_index].key = key;
      s.key = key;
      return;
    }
    s.key = key;
    s.list_index = static_cast<int>(list_.size());
    list_.push_back(h);
    places_.push_back({key, slot});
  };
  for (const Hit& h : fresh) {
    if (in_window(h.point)) insert(h);
  }
}

}  // namespace colav::core
