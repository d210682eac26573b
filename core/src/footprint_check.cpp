#include "colav/core/footprint_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace colav::core {
namespace {

double approach(double from, double to, double max_delta) {
  return from + std::clamp(to - from, -max_delta, max_delta);
}

// Signed distance from a box of half sides (hl, hw), turned by (cos, sin) = (c, s), to a point
// (dx, dy) from its centre.
inline double boxDistance(double c, double s, double hl, double hw, double dx, double dy) {
  const double u = std::abs(c * dx + s * dy) - hl;
  const double w = std::abs(-s * dx + c * dy) - hw;
  if (u <= 0.0 && w <= 0.0) return std::max(u, w);
  const double uu = std::max(u, 0.0), ww = std::max(w, 0.0);
  return std::sqrt(uu * uu + ww * ww);
}

// Smallest signed distance from the footprint at `pose` to the points. The hot loop of the
// check: trigonometry once per pose, and points that cannot beat the best so far are skipped on
// their squared centre distance.
double clearanceAt(const Footprint& fp, const Pose2& pose, std::span<const Vec2> points) {
  double best = std::numeric_limits<double>::infinity();
  const double circ = fp.circumradius();
  if (fp.isCircle()) {
    double best2 = best;
    for (const Vec2& p : points) {
      const double dx = p.x() - pose.x, dy = p.y() - pose.y;
      best2 = std::min(best2, dx * dx + dy * dy);
    }
    return std::sqrt(best2) - fp.radius;
  }
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double hl = fp.half_length, hw = fp.half_width;
  auto visit = [&](const Vec2& p) {
    const double dx = p.x() - pose.x, dy = p.y() - pose.y;
    const double reach = circ + best;
    if (best > 0 && dx * dx + dy * dy > reach * reach) return;
    best = std::min(best, boxDistance(c, s, hl, hw, dx, dy));
  };
  size_t i = 0;
#if defined(__SSE2__)
  // Two points at a time: a pair of which neither can beat the best (the same squared distances
  // and the same test as visit's, so the same points passed over) is passed over at once; any
  // other goes through visit point by point, in order.
  const __m128d at = _mm_set_pd(pose.y, pose.x);
  for (; i + 2 <= points.size(); i += 2) {
    if (best > 0) {
      const double reach = circ + best;
      const __m128d d0 = _mm_sub_pd(_mm_loadu_pd(points[i].data()), at);
      const __m128d d1 = _mm_sub_pd(_mm_loadu_pd(points[i + 1].data()), at);
      const __m128d q0 = _mm_mul_pd(d0, d0), q1 = _mm_mul_pd(d1, d1);
      const __m128d d2 = _mm_add_pd(_mm_unpacklo_pd(q0, q1), _mm_unpackhi_pd(q0, q1));
      if (_mm_movemask_pd(_mm_cmpgt_pd(d2, _mm_set1_pd(reach * reach))) == 3) continue;
    }
    visit(points[i]);
    visit(points[i + 1]);
  }
#endif
  for (; i < points.size(); ++i) visit(points[i]);
  return best;
}

// clearanceAt over points filed in rings by their distance `from[i]` to a place the pose is
// `moved` from (ring k holds points[ring_start[k] .. ring_start[k + 1]), all at least k * width
// away): the footprint is at least from[i] - moved - circumradius from point i, so a point that
// far beyond the best so far cannot beat it, and once a whole ring is, no later one can either.
// The same value as clearanceAt's over the same points (a minimum does not depend on the order;
// the points passed over are farther than the best, by a slack above rounding).
double clearanceInRings(const Footprint& fp, const Pose2& pose, std::span<const Vec2> points,
                        std::span<const double> from, std::span<const int> ring_start,
                        double width, double moved) {
  double best = std::numeric_limits<double>::infinity();
  const double circ = fp.circumradius();
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double hl = fp.half_length, hw = fp.half_width;
  constexpr double kSlack = 1e-9;
  for (size_t k = 0; k + 1 < ring_start.size(); ++k) {
    if (static_cast<double>(k) * width - moved > circ + best + kSlack) break;
    for (int i = ring_start[k]; i < ring_start[k + 1]; ++i) {
      const auto u_i = static_cast<size_t>(i);
      if (from[u_i] - moved > circ + best + kSlack) continue;
      const double dx = points[u_i].x() - pose.x, dy = points[u_i].y() - pose.y;
      const double d = fp.isCircle() ? std::sqrt(dx * dx + dy * dy) - fp.radius
                                     : boxDistance(c, s, hl, hw, dx, dy);
      best = std::min(best, d);
    }
  }
  return best;
}

}  // namespace

Footprint footprintOf(const Params& params) {
  Footprint fp;
  fp.half_length = 0.5 * params.length_m;
  fp.half_width = 0.5 * params.width_m;
  fp.radius = params.radius_m;
  return fp;
}

// Smallest signed distance from the footprint at `pose` to the movers at time `t`.
double clearanceToMovers(const Footprint& fp, const Pose2& pose, double t,
                         std::span<const MovingDisc> movers) {
  double best = std::numeric_limits<double>::infinity();
  for (const MovingDisc& m : movers)
    best = std::min(best, fp.distanceTo(pose, m.at(t)) - m.radiusAt(t));
  return best;
}

void FootprintChecker::fileInRings(const Vec2& center, std::span<const Vec2> points,
                                   double reach) {
  // A counting sort by distance into kRings rings of equal width out to `reach` (farther, and
  // NaN, points are not filed: clearanceAt passes NaN over, and none lies beyond `reach`).
  constexpr int kRings = 32;
  ring_width_ = std::max(reach, 1e-9) / kRings;
  ring_start_.assign(kRings + 1, 0);
  ring_of_.clear();
  from_.clear();
  for (const Vec2& p : points) {
    const double r = (p - center).norm();
    const int k = std::isfinite(r) ? std::min(static_cast<int>(r / ring_width_), kRings - 1) : -1;
    ring_of_.push_back(k);
    from_.push_back(r);
    if (k >= 0) ++ring_start_[static_cast<size_t>(k) + 1];
  }
  for (int k = 0; k < kRings; ++k) ring_start_[k + 1] += ring_start_[k];
  ringed_.resize(static_cast<size_t>(ring_start_[kRings]));
  ringed_from_.resize(ringed_.size());
  fill_ = ring_start_;
  for (size_t i = 0; i < points.size(); ++i) {
    if (ring_of_[i] < 0) continue;
    const auto at = static_cast<size_t>(fill_[static_cast<size_t>(ring_of_[i])]++);
    ringed_[at] = points[i];
    ringed_from_[at] = from_[i];
  }
}

SweepResult FootprintChecker::sweep(const Footprint& fp, const Pose2& start,
                                   const Velocity& velocity, const Command& command,
                                   const SweepSettings& s, std::span<const Vec2> points,
                                   std::span<const MovingDisc> movers) {
  SweepResult out;
  const double circ = fp.circumradius();
  out.clearance_now = clearanceAt(fp, start, points);
  // Movers close in on the robot on their own: the clearance to them changes by up to their
  // speed besides the robot's.
  double mover_speed = 0.0;
  if (!movers.empty()) {
    for (const MovingDisc& m : movers) mover_speed = std::max(mover_speed, m.edgeSpeed());
    out.clearance_now = std::min(out.clearance_now, clearanceToMovers(fp, start, 0.0, movers));
  }
  double worst = out.clearance_now;
  // A point farther from the start than clearance_now + travel + circ cannot lower the minimum:
  // keep only the others. Travel is bounded by the fastest speed held (now, in flight or
  // commanded) over the latency and the hold, then braked from.
  const double v_peak = std::max({std::hypot(velocity.v, velocity.vy),
                                  std::hypot(command.v, command.vy),
                                  std::hypot(s.previous.v, s.previous.vy)});
  const double travel = v_peak * (s.latency_s + s.hold_s) + v_peak * v_peak / (2 * s.acc_v) +
                        s.max_leap_m;
  const double keep = std::max(out.clearance_now, 0.0) + travel + circ;
  near_.clear();
  for (const Vec2& p : points) {
    if ((p - start.position()).squaredNorm() <= keep * keep) near_.push_back(p);
  }
  const std::span<const Vec2> near = near_;
  const double target = std::min(s.margin_m, out.clearance_now);
  double last_clearance = out.clearance_now;
  Pose2 pose = start;
  Velocity vel = velocity;
  double t = 0.0;
  // Integrate until at rest after the hold, in steps short enough that no point of the
  // footprint moves more than max_step_m near obstacles. First the command in flight acts for
  // the latency, then the new one for the hold, then the robot brakes.
  const double hold_end = s.latency_s + s.hold_s;
  bool finished = false;
  for (int guard = 0; guard < 100000; ++guard) {
    const bool in_flight = t < s.latency_s;
    const bool holding = t < hold_end;
    const Velocity want = in_flight ? s.previous : (holding ? command : Velocity{});
    const double spin = fp.isCircle() ? 0.0 : circ;  // a turning disk sweeps nothing new
    const double speed = std::hypot(vel.v, vel.vy) + std::abs(vel.omega) * spin;
    const double speed_want = std::hypot(want.v, want.vy) + std::abs(want.omega) * spin;
    const double fastest = std::max(speed, speed_want) + mover_speed;
    if (!holding && std::hypot(vel.v, vel.vy) < 1e-12 && std::abs(vel.omega) < 1e-12) {
      finished = true;
      break;
    }
    const double t_stop = std::max({std::abs(vel.v) / s.acc_v, std::abs(vel.vy) / s.acc_v,
                                    std::abs(vel.omega) / s.acc_omega});
    // Conservative advancement: with clearance c at the last sample, the footprint may move
    // c - target before it could fall below the target, so far from obstacles the samples
    // can be sparse; near them they are max_step_m apart.
    const double room = last_clearance - target;
    const double step_m =
        room < 0.02 ? s.fine_step_m : std::clamp(room, s.max_step_m, s.max_leap_m);
    double dt = fastest > 1e-9 ? step_m / fastest : 1e9;
    // End each phase exactly, and the last braking step exactly at rest.
    dt = std::min(dt, in_flight ? s.latency_s - t : (holding ? hold_end - t : t_stop));
    dt = std::max(dt, 1e-4);
    const double dvmax = s.acc_v * dt, dwmax = s.acc_omega * dt;
    Velocity next{approach(vel.v, want.v, dvmax), approach(vel.vy, want.vy, dvmax),
                  approach(vel.omega, want.omega, dwmax)};
    const Velocity mean{0.5 * (vel.v + next.v), 0.5 * (vel.vy + next.vy),
                        0.5 * (vel.omega + next.omega)};
    const Pose2 next_pose = integrate(pose, mean, dt);
    // Clearance changes no faster than the footprint moves: between samples at c0 and c1, with
    // no point moving more than `moved`, it stays at least (c0 + c1 - moved) / 2.
    const double moved =
        std::hypot(next_pose.x - pose.x, next_pose.y - pose.y) +
        (fp.isCircle() ? 0.0 : std::abs(wrapAngle(next_pose.theta - pose.theta)) * circ) +
        mover_speed * dt;
    pose = next_pose;
    vel = next;
    t += dt;
    ++out.samples;
    // A long sweep (fine steps near an obstacle, a turn on the spot) visits the points nearest
    // the start first and stops where the rest are too far to matter.
    if (out.samples == sort_after_) fileInRings(start.position(), near, keep);
    double c1 = out.samples >= sort_after_
                    ? clearanceInRings(fp, pose, ringed_, ringed_from_, ring_start_, ring_width_,
                                       std::hypot(pose.x - start.x, pose.y - start.y))
                    : clearanceAt(fp, pose, near);
    if (!movers.empty()) c1 = std::min(c1, clearanceToMovers(fp, pose, t, movers));
    worst = std::min({worst, c1, 0.5 * (last_clearance + c1 - moved)});
    last_clearance = c1;
  }
  if (!finished) worst = -std::numeric_limits<double>::infinity();  // not swept to the end
  out.min_clearance = worst;
  out.stop_pose = pose;
  out.stop_time_s = t;
  out.final_clearance = last_clearance;
  return out;
}

}  // namespace colav::core
