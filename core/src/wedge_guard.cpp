#include "colav/core/wedge_guard.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace colav::core {
namespace {

double approachValue(double from, double to, double max_delta) {
  return from + std::clamp(to - from, -max_delta, max_delta);
}

// Whether a hit lies in the strip of `half_width` either side of the segment ab, from a (behind
// it is where the robot stands) to `beyond` past b (where its front reaches with its centre at b).
bool stripBlocked(std::span<const Vec2> points, const Vec2& a, const Vec2& b, double half_width,
                  double beyond) {
  const Vec2 ab = b - a;
  const double len = ab.norm();
  if (len < 1e-9) return false;
  const Vec2 u = ab / len;
  for (const Vec2& p : points) {
    const Vec2 q = p - a;
    const double along = q.dot(u);
    if (along <= 0.0 || along > len + beyond) continue;
    if (std::abs(u.x() * q.y() - u.y() * q.x()) <= half_width) return true;
  }
  return false;
}

// Whether a hit lies within `radius` of `c`.
bool discBlocked(std::span<const Vec2> points, const Vec2& c, double radius) {
  const double r2 = radius * radius;
  for (const Vec2& p : points) {
    if ((p - c).squaredNorm() <= r2) return true;
  }
  return false;
}

}  // namespace

bool canTurnInPlace(std::span<const Vec2> points, const Footprint& footprint, const Vec2& at,
                    double from, double to, double margin) {
  // The hits near enough to matter, then the footprint at angles no more than 0.05 rad apart.
  constexpr size_t kMaxNear = 256;
  std::array<Vec2, kMaxNear> near;
  size_t n = 0;
  const double reach = footprint.circumradius() + margin;
  for (const Vec2& p : points) {
    if ((p - at).squaredNorm() > reach * reach) continue;
    if (n == kMaxNear) return false;  // too cluttered to tell: not here
    near[n++] = p;
  }
  if (n == 0) return true;
  const double turn = wrapAngle(to - from);
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / 0.05)));
  for (int k = 0; k <= steps; ++k) {
    const Pose2 pose{at.x(), at.y(), from + turn * k / steps};
    for (size_t m = 0; m < n; ++m) {
      if (footprint.distanceTo(pose, near[m]) < margin) return false;
    }
  }
  return true;
}

size_t lastStraightReach(std::span<const Vec2> points, const Vec2& robot,
                         std::span<const Vec2> path, const Footprint& footprint, double margin) {
  if (path.size() < 2) return 1;
  const double half_width = (footprint.isCircle() ? footprint.radius : footprint.half_width) +
                            margin;
  const double half_length = footprint.isCircle() ? footprint.radius : footprint.half_length;
  const double turn_radius = footprint.circumradius() + margin;
  // The way-points the body reaches straight: from 1 up to the first it does not.
  size_t last_clear = 1;
  for (size_t i = 2; i < path.size(); ++i) {
    if (stripBlocked(points, robot, path[i], half_width, half_length)) break;
    last_clear = i;
  }
  // The farthest of them from which the robot can go on: the path's end, a place to turn in
  // place freely, or one where it can turn to the next leg and drive it straight.
  for (size_t i = last_clear; i >= 1; --i) {
    if (i + 1 == path.size() || !discBlocked(points, path[i], turn_radius)) return i;
    const Vec2 in = path[i] - robot, out = path[i + 1] - path[i];
    if (in.norm() < 1e-9 || out.norm() < 1e-9) continue;
    if (!stripBlocked(points, path[i], path[i + 1], half_width, half_length) &&
        canTurnInPlace(points, footprint, path[i], std::atan2(in.y(), in.x()),
                       std::atan2(out.y(), out.x()), margin)) {
      return i;
    }
  }
  return last_clear;
}

void SweptTrack::reset(double window_m) {
  size_ = std::max(8, static_cast<int>(std::ceil(window_m / kCell)));
  stamp_.assign(static_cast<size_t>(size_) * static_cast<size_t>(size_),
                -std::numeric_limits<float>::infinity());
  scratch_.assign(stamp_.size(), -std::numeric_limits<float>::infinity());
  span_lo_.assign(static_cast<size_t>(size_), size_);
  span_hi_.assign(static_cast<size_t>(size_), -1);
  origin_x_ = origin_y_ = 0;
  has_last_ = false;
  base_ = 0.0;
}

template <class Visit>
bool SweptTrack::forEachCell(const Footprint& fp, const Pose2& pose, Visit&& visit) const {
  // The footprint's bounding box in cells, then each cell centre inside the footprint.
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double hl = fp.isCircle() ? fp.radius : fp.half_length;
  const double hw = fp.isCircle() ? fp.radius : fp.half_width;
  const double ex = fp.isCircle() ? fp.radius : std::abs(c) * hl + std::abs(s) * hw;
  const double ey = fp.isCircle() ? fp.radius : std::abs(s) * hl + std::abs(c) * hw;
  const int x0 = static_cast<int>(std::floor((pose.x - ex) / kCell));
  const int x1 = static_cast<int>(std::floor((pose.x + ex) / kCell));
  const int y0 = static_cast<int>(std::floor((pose.y - ey) / kCell));
  const int y1 = static_cast<int>(std::floor((pose.y + ey) / kCell));
  for (int y = y0; y <= y1; ++y) {
    const double dy = (y + 0.5) * kCell - pose.y;
    for (int x = x0; x <= x1; ++x) {
      const double dx = (x + 0.5) * kCell - pose.x;
      const bool inside = fp.isCircle()
                              ? dx * dx + dy * dy <= fp.radius * fp.radius
                              : std::abs(c * dx + s * dy) <= hl && std::abs(-s * dx + c * dy) <= hw;
      if (!inside) continue;
      const int lx = x - origin_x_, ly = y - origin_y_;
      if (lx < 0 || ly < 0 || lx >= size_ || ly >= size_) return false;
      if (!visit(static_cast<size_t>(ly) * static_cast<size_t>(size_) + static_cast<size_t>(lx),
                 lx, ly)) {
        return false;
      }
    }
  }
  return true;
}

void SweptTrack::recenter(const Vec2& robot) {
  // Keep the robot within the middle half of the window; shift it by whole cells when it leaves.
  const int cx = static_cast<int>(std::floor(robot.x() / kCell)) - origin_x_;
  const int cy = static_cast<int>(std::floor(robot.y() / kCell)) - origin_y_;
  const int lo = size_ / 4, hi = size_ - size_ / 4;
  if (has_last_ && cx >= lo && cx < hi && cy >= lo && cy < hi) return;
  const int nx = static_cast<int>(std::floor(robot.x() / kCell)) - size_ / 2;
  const int ny = static_cast<int>(std::floor(robot.y() / kCell)) - size_ / 2;
  const int dx = nx - origin_x_, dy = ny - origin_y_;  // new cell (x, y) is old (x + dx, y + dy)
  std::fill(scratch_.begin(), scratch_.end(), -std::numeric_limits<float>::infinity());
  if (has_last_) {
    // Row by row, the part of the old window that the new one overlaps.
    const int x_lo = std::max(0, -dx), x_hi = std::min(size_, size_ - dx);
    for (int y = 0; y < size_ && x_lo < x_hi; ++y) {
      const int oy = y + dy;
      if (oy < 0 || oy >= size_) continue;
      const auto from = stamp_.begin() + (static_cast<std::ptrdiff_t>(oy) * size_ + x_lo + dx);
      std::copy(from, from + (x_hi - x_lo),
                scratch_.begin() + (static_cast<std::ptrdiff_t>(y) * size_ + x_lo));
    }
  }
  stamp_.swap(scratch_);
  // The rows' spans move with their cells, in place (each row read before it is written over).
  for (int k = 0; k < size_; ++k) {
    const int y = dy >= 0 ? k : size_ - 1 - k, oy = y + dy;
    int first = size_, last = -1;
    if (has_last_ && oy >= 0 && oy < size_) {
      first = std::max(0, span_lo_[static_cast<size_t>(oy)] - dx);
      last = std::min(size_ - 1, span_hi_[static_cast<size_t>(oy)] - dx);
    }
    if (first > last) first = size_, last = -1;
    span_lo_[static_cast<size_t>(y)] = first;
    span_hi_[static_cast<size_t>(y)] = last;
  }
  origin_x_ = nx;
  origin_y_ = ny;
}

void SweptTrack::mark(const Footprint& fp, const Pose2& pose, float stamp) {
  (void)forEachCell(fp, pose, [&](size_t i, int x, int y) {
    stamp_[i] = stamp;
    int& lo = span_lo_[static_cast<size_t>(y)];
    int& hi = span_hi_[static_cast<size_t>(y)];
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    return true;
  });
}

void SweptTrack::add(const Footprint& fp, const Pose2& pose, double stamp) {
  if (size_ == 0) reset();
  if (has_last_) {
    const double gap = stamp - last_stamp_;
    const double jump = (pose.position() - last_.position()).norm() +
                        std::abs(wrapAngle(pose.theta - last_.theta)) * fp.circumradius();
    if (!(gap >= 0.0 && gap <= kMaxGapS) || !(jump <= 0.5)) reset(size_ * kCell);
  }
  if (!has_last_) base_ = stamp;
  recenter(pose.position());
  const float t = static_cast<float>(stamp - base_);
  // The motion since the last pose, in steps that translate the footprint by no more than half
  // its smaller side (footprints so placed overlap: their union covers all but slivers at the
  // corners of a sideways or turning motion, which stay unmarked, the safe way) and turn no
  // point of it more than half a cell. A jump (a teleport, a reset odometry) is not filled in:
  // only its end is marked.
  if (has_last_) {
    const double dist = (pose.position() - last_.position()).norm();
    const double turn = wrapAngle(pose.theta - last_.theta);
    const double side = fp.isCircle() ? fp.radius : std::min(fp.half_length, fp.half_width);
    if (dist + std::abs(turn) * fp.circumradius() <= 0.5) {
      const int steps = static_cast<int>(std::max(
          std::ceil(dist / side), std::ceil(std::abs(turn) * fp.circumradius() / (0.5 * kCell))));
      for (int k = 1; k < steps; ++k) {
        const double f = static_cast<double>(k) / steps;
        const Pose2 p{last_.x + f * (pose.x - last_.x), last_.y + f * (pose.y - last_.y),
                      last_.theta + f * turn};
        mark(fp, p, t);
      }
    }
  }
  mark(fp, pose, t);
  last_ = pose;
  last_stamp_ = stamp;
  has_last_ = true;
}

void SweptTrack::clearDisc(const Vec2& centre, double radius) {
  if (!has_last_ || !(radius >= 0.0) || !centre.allFinite()) return;
  const auto cell = [](double v) { return static_cast<int>(std::floor(v / kCell)); };
  const int x0 = std::max(0, cell(centre.x() - radius) - origin_x_);
  const int x1 = std::min(size_ - 1, cell(centre.x() + radius) - origin_x_);
  const int y0 = std::max(0, cell(centre.y() - radius) - origin_y_);
  const int y1 = std::min(size_ - 1, cell(centre.y() + radius) - origin_y_);
  const double r2 = radius * radius;
  for (int y = y0; y <= y1; ++y) {
    // Outside the row's span every cell is unswept already.
    const int lo = std::max(x0, span_lo_[static_cast<size_t>(y)]);
    const int hi = std::min(x1, span_hi_[static_cast<size_t>(y)]);
    if (lo > hi) continue;
    const double dy = (y + origin_y_ + 0.5) * kCell - centre.y();
    for (int x = lo; x <= hi; ++x) {
      const double dx = (x + origin_x_ + 0.5) * kCell - centre.x();
      if (dx * dx + dy * dy > r2) continue;
      stamp_[static_cast<size_t>(y) * static_cast<size_t>(size_) + static_cast<size_t>(x)] =
          -std::numeric_limits<float>::infinity();
    }
  }
}

void SweptTrack::clearNear(std::span<const Vec2> points, double radius) {
  if (!has_last_ || !(radius >= 0.0)) return;
  // The box of the rows' spans, grown by the radius and a cell more than rounding could ever
  // need: a point outside it is farther than `radius` from every swept cell's centre.
  int x_lo = size_, x_hi = -1, y_lo = size_, y_hi = -1;
  for (int y = 0; y < size_; ++y) {
    const int lo = span_lo_[static_cast<size_t>(y)], hi = span_hi_[static_cast<size_t>(y)];
    if (lo > hi) continue;
    y_lo = std::min(y_lo, y);
    y_hi = y;
    x_lo = std::min(x_lo, lo);
    x_hi = std::max(x_hi, hi);
  }
  if (y_hi < 0) return;  // nothing swept
  const double reach = radius + kCell;
  const double wx0 = (origin_x_ + x_lo) * kCell - reach;
  const double wx1 = (origin_x_ + x_hi + 1) * kCell + reach;
  const double wy0 = (origin_y_ + y_lo) * kCell - reach;
  const double wy1 = (origin_y_ + y_hi + 1) * kCell + reach;
  for (const Vec2& p : points) {
    // (NaN fails too, as in clearDisc.)
    if (p.x() >= wx0 && p.x() <= wx1 && p.y() >= wy0 && p.y() <= wy1) clearDisc(p, radius);
  }
}

void SweptTrack::forgetSeen(std::span<const Vec2> points, std::span<const MovingDisc> movers) {
  if (!has_last_) return;
  clearNear(points, kHitClear);
  for (const MovingDisc& m : movers) {
    const double end = std::isfinite(m.horizon_s) ? std::clamp(m.horizon_s, 0.0, 10.0) : 0.0;
    for (double t = 0.0;; t = std::min(t + 0.25, end)) {
      clearDisc(m.at(t), m.radiusAt(t) + kHitClear);
      if (t >= end) break;
    }
  }
}

bool SweptTrack::covers(const Footprint& fp, const Pose2& pose, double since) const {
  if (!has_last_) return false;
  const float t = static_cast<float>(since - base_);
  return forEachCell(fp, pose, [&](size_t i, int, int) { return stamp_[i] >= t; });
}

bool SweptTrack::coversSweep(const Footprint& fp, const Pose2& start, const Velocity& velocity,
                             const Command& command, const SweepSettings& s,
                             double since) const {
  // The footprint check's motion (footprint_check.cpp), sampled so that no point of the
  // footprint moves more than half a cell between samples.
  if (!covers(fp, start, since)) return false;
  const double spin = fp.isCircle() ? 0.0 : fp.circumradius();  // a turning disk sweeps nothing
  const double hold_end = s.latency_s + s.hold_s;
  Pose2 pose = start;
  Velocity vel = velocity;
  double t = 0.0;
  for (int guard = 0; guard < 100000; ++guard) {
    const bool in_flight = t < s.latency_s;
    const bool holding = t < hold_end;
    const Velocity want = in_flight ? s.previous : (holding ? command : Velocity{});
    if (!holding && std::hypot(vel.v, vel.vy) < 1e-12 && std::abs(vel.omega) < 1e-12) {
      return true;
    }
    const double speed = std::hypot(vel.v, vel.vy) + std::abs(vel.omega) * spin;
    const double speed_want = std::hypot(want.v, want.vy) + std::abs(want.omega) * spin;
    const double fastest = std::max(speed, speed_want);
    const double t_stop = std::max({std::abs(vel.v) / s.acc_v, std::abs(vel.vy) / s.acc_v,
                                    std::abs(vel.omega) / s.acc_omega});
    double dt = fastest > 1e-9 ? 0.5 * kCell / fastest : 1e9;
    dt = std::min(dt, in_flight ? s.latency_s - t : (holding ? hold_end - t : t_stop));
    dt = std::max(dt, 1e-4);
    const double dvmax = s.acc_v * dt, dwmax = s.acc_omega * dt;
    const Velocity next{approachValue(vel.v, want.v, dvmax),
                        approachValue(vel.vy, want.vy, dvmax),
                        approachValue(vel.omega, want.omega, dwmax)};
    const Velocity mean{0.5 * (vel.v + next.v), 0.5 * (vel.vy + next.vy),
                        0.5 * (vel.omega + next.omega)};
    pose = integrate(pose, mean, dt);
    vel = next;
    t += dt;
    if (!covers(fp, pose, since)) return false;
  }
  return false;  // not swept to the end
}

}  // namespace colav::core
