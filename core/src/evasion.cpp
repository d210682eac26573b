#include "colav/core/evasion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "colav/core/planner.hpp"

namespace colav::core {
namespace {

double approach(double from, double to, double max_delta) {
  return from + std::clamp(to - from, -max_delta, max_delta);
}

// The clearance to a mover at `t`: to where it will be on its straight way, and, when it
// turns, also to where it will be if it keeps turning (whichever is nearer: a mover on a curve
// may straighten or keep to it).
double discClearance(const Footprint& fp, const Pose2& pose, double t, const MovingDisc& m) {
  const double r = m.radiusAt(t);
  double d = fp.distanceTo(pose, m.at(t)) - r;
  if (m.turn_radps != 0.0) d = std::min(d, fp.distanceTo(pose, m.curvedAt(t)) - r);
  return d;
}

// The clearance to the movers where each will be at `t`.
double moverClearance(const Footprint& fp, const Pose2& pose, double t,
                      std::span<const MovingDisc> movers) {
  double best = std::numeric_limits<double>::infinity();
  for (const MovingDisc& m : movers) best = std::min(best, discClearance(fp, pose, t, m));
  return best;
}

}  // namespace

double restingClearance(const Footprint& footprint, const Pose2& pose, double from_s,
                        std::span<const MovingDisc> movers, double step_s, double to_s) {
  double best = std::numeric_limits<double>::infinity();
  // Guarded: a step that is not positive or too small to advance, or ends that are not finite
  // (sampled then as far as kMaxSamples steps reach), end the loop.
  const double step = step_s > 1e-6 ? step_s : 0.05;
  constexpr int kMaxSamples = 10000;
  for (const MovingDisc& m : movers) {
    const double from = std::isfinite(from_s) ? from_s : 0.0;
    double end = std::min(m.horizon_s, to_s);
    if (!std::isfinite(end)) end = from + kMaxSamples * step;  // as far as the samples reach
    end = std::max(from, end);
    double t = from;
    for (int k = 0; k < kMaxSamples; ++k) {
      const double c = discClearance(footprint, pose, t, m);
      best = std::isnan(c) ? -std::numeric_limits<double>::infinity() : std::min(best, c);
      if (t >= end) break;
      t = std::min(t + step, end);
    }
  }
  return best;
}

bool Evasion::threatened(const SafetyInput& in, const SweepResult& chosen, double need_m) {
  if (in.movers.empty()) return false;
  return restingClearance(in.footprint, chosen.stop_pose, chosen.stop_time_s, in.movers) < need_m;
}

EvasionOption Evasion::judge(const SafetyInput& in, const Command& command, double hold_s,
                             const Vec2& goal) {
  // A judgement, not the proof (the exact sweeps in evade are): the command in flight for the
  // latency, `command` for `hold_s`, then braking, in steps of 50 ms, against the movers only,
  // then resting where it stops until their horizon.
  const Params& p = *in.params;
  constexpr double kStep = 0.05;
  const double latency = p.reaction_time_s, hold_end = latency + hold_s;
  Pose2 pose = in.pose;
  Velocity vel = in.velocity;
  double worst = moverClearance(in.footprint, pose, 0.0, in.movers);
  double t = 0.0;
  for (int guard = 0; guard < 1000; ++guard) {
    const bool holding = t < hold_end;
    if (!holding && vel.isZero()) break;
    const Velocity want = t < latency ? in.in_flight : (holding ? command : Velocity{});
    double dt = kStep;
    if (t < latency) dt = std::min(dt, latency - t);
    else if (holding) dt = std::min(dt, hold_end - t);
    const double dv = p.max_acc_v_mps2 * dt, dw = p.max_acc_omega_radps2 * dt;
    const Velocity next{approach(vel.v, want.v, dv), approach(vel.vy, want.vy, dv),
                        approach(vel.omega, want.omega, dw)};
    pose = integrate(pose, {0.5 * (vel.v + next.v), 0.5 * (vel.vy + next.vy),
                            0.5 * (vel.omega + next.omega)}, dt);
    vel = next;
    t += dt;
    worst = std::min(worst, moverClearance(in.footprint, pose, t, in.movers));
  }
  // At rest from then on, to the movers' horizon.
  worst = std::min(worst, restingClearance(in.footprint, pose, t, in.movers, kStep));
  EvasionOption o;
  o.command = command;
  o.score = worst;
  o.to_goal_m = (goal - pose.position()).norm();
  return o;
}

SweepResult Evasion::sweep(const SafetyInput& in, const Command& c, double hold_s,
                           bool with_movers) {
  const SweepSettings s = sweepSettings(in, hold_s);
  return checker_.sweep(in.footprint, in.pose, in.velocity, c, s, in.points,
                        with_movers ? in.movers : std::span<const MovingDisc>{});
}

bool Evasion::perDiscNoNearer(const SafetyInput& in, const Command& c, const Command& braking) {
  const Params& p = *in.params;
  const SweepSettings s = sweepSettings(in, p.reactionTime());
  for (const MovingDisc& m : in.movers) {
    const std::span<const MovingDisc> one(&m, 1);
    const SweepResult mine = checker_.sweep(in.footprint, in.pose, in.velocity, c, s, {}, one);
    const SweepResult base =
        checker_.sweep(in.footprint, in.pose, in.velocity, braking, s, {}, one);
    if (mine.min_clearance < base.min_clearance) return false;
    if (base.clearance_now < p.margin_m && mine.min_clearance < base.clearance_now) return false;
  }
  return true;
}

bool Evasion::evade(const SafetyInput& in, SafetyFilter& filter, const Vec2& goal,
                    const SafetyVerdict& chosen, SafetyVerdict* out) {
  if (in.movers.empty() || !threatened(in, chosen.sweep, kNeedM)) return false;
  const Params& p = *in.params;
  const double base = judge(in, chosen.command, kHoldS, goal).score;
  // Drives forwards (backwards where the laser sees) at a quarter and three quarters of the
  // top speed (an evasion at full speed takes longest to brake from when the mover turns), each
  // straight and on arcs bending either way; an omni base also sideways. The planner's limits
  // (a narrow passage's speeds, the wheels' top speed), and only where the laser sees: the
  // bearings from here of the places it drives through over the whole hold (an arc's chord
  // turns by half its heading's turn).
  const MotionLimits lim = motionLimits(p, in.narrow);
  const double vy_max = in.narrow ? std::min(p.max_vy_mps, p.escape_v_mps) : p.max_vy_mps;
  const double hold_end = p.reaction_time_s + kHoldS;
  const auto seen_along = [&](double bearing, double omega) {
    const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(omega) * hold_end / 0.1)));
    for (int k = 0; k <= steps; ++k) {
      if (!in.seesBearing(bearing + 0.5 * omega * hold_end * k / steps)) return false;
    }
    return true;
  };
  constexpr std::array<double, 2> kSpeeds{0.25, 0.75};
  constexpr std::array<double, 7> kTurns{0.0, 0.25, -0.25, 0.5, -0.5, 1.0, -1.0};
  static_assert(kMaxOptions >= 2 * kSpeeds.size() * kTurns.size() + 2 * kSpeeds.size());
  size_t n = 0;
  for (const double way : {1.0, -1.0}) {
    if (way < 0.0 && !in.back_seen) continue;
    for (const double sv : kSpeeds) {
      for (const double sw : kTurns) {
        const double v = sv * lim.max_v;
        double w = sw * lim.max_omega;
        if (lim.wheel_half_track > 0.0) {  // a wheel at most at its top speed: a wider arc
          w = std::clamp(w, -(lim.wheel_max_v - v) / lim.wheel_half_track,
                         (lim.wheel_max_v - v) / lim.wheel_half_track);
        }
        if (!seen_along(way > 0.0 ? 0.0 : M_PI, w)) continue;
        options_[n++] = judge(in, {way * v, 0.0, w}, kHoldS, goal);
      }
    }
  }
  if (p.drive == DriveType::kOmni) {
    for (const double sv : kSpeeds) {
      for (const double side : {1.0, -1.0}) {
        if (!in.seesBearing(side * M_PI_2)) continue;
        options_[n++] = judge(in, {0.0, side * sv * vy_max, 0.0}, kHoldS, goal);
      }
    }
  }
  // The most room first (in bins of 2 cm); within a bin, the one nearer the goal.
  std::sort(options_.begin(), options_.begin() + static_cast<long>(n),
            [](const EvasionOption& a, const EvasionOption& b) {
              // A NaN score ranks last (as -inf): std::sort needs a strict weak ordering.
              const auto bin = [](double score) {
                return std::isnan(score) ? -std::numeric_limits<double>::infinity()
                                         : std::floor(score / 0.02);
              };
              const double ba = bin(a.score), bb = bin(b.score);
              if (ba != bb) return ba > bb;
              return a.to_goal_m < b.to_goal_m;
            });
  int tried = 0;
  for (size_t i = 0; i < n && tried < kMaxTried; ++i) {
    const EvasionOption& o = options_[i];
    if (!(o.score > base + kGainM)) break;
    ++tried;
    // Held as judged, it must not drive into a hit (it is judged again each cycle, but a way
    // out that ends in a wall is none).
    if (!sweepPasses(sweep(in, o.command, kHoldS, false), p.margin_m)) continue;
    // This cycle's command: it passes the safety filter as any command does, or, when even
    // braking cannot keep the margin to a mover (one comes at the robot), it keeps the margin
    // to every hit and comes no nearer to the movers than braking would.
    SweepResult one;
    Command c = o.command;
    if (!filter.passes(in, c, &one)) {
      // Then slowly only (at escape_v at most: the robot may still move when it meets the
      // mover), keeping the margin to every hit, and no disc nearer than braking brings it nor,
      // one already within the margin, nearer than now.
      const double speed = std::max(std::abs(c.v), std::abs(c.vy));
      if (speed > p.escape_v_mps) {
        const double f = p.escape_v_mps / speed;
        c = {c.v * f, c.vy * f, c.omega * f};
      }
      if (!SafetyFilter::backAllowed(in, c)) continue;
      if (!sweepPasses(sweep(in, c, p.reactionTime(), false), p.margin_m)) continue;
      if (!perDiscNoNearer(in, c, chosen.command)) continue;
      one = sweep(in, c, p.reactionTime(), true);
    }
    out->command = c;
    out->sweep = one;
    out->replaced = true;
    return true;
  }
  return false;
}

}  // namespace colav::core
