#include "colav/core/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>

#include "colav/core/motion_search.hpp"

namespace colav::core {
namespace {

// Whether candidates[i] equals one of those before it.
template <size_t N>
bool triedBefore(const Command (&candidates)[N], size_t i) {
  for (size_t k = 0; k < i; ++k) {
    const Command& a = candidates[k];
    const Command& b = candidates[i];
    if (a.v == b.v && a.vy == b.vy && a.omega == b.omega) return true;
  }
  return false;
}

}  // namespace

SweepSettings sweepSettings(const SafetyInput& in, double hold_s) {
  const Params& p = *in.params;
  SweepSettings s;
  s.hold_s = hold_s;
  s.acc_v = p.max_acc_v_mps2;
  s.acc_omega = p.max_acc_omega_radps2;
  s.margin_m = p.margin_m;
  // reaction_time covers link latency and a remote robot's watchdog: the command in flight may
  // act that long first, and the new one that long beyond its cycle (both, to be safe).
  s.previous = in.in_flight;
  s.latency_s = p.reaction_time_s;
  return s;
}

bool SafetyFilter::backAllowed(const SafetyInput& in, const Command& c) {
  if (c.v >= 0.0 || in.back_seen) return true;
  // Blind, slowly only: the track is a memory, not a sight (docs/algorithm.md §12.4).
  if (c.v < -in.params->escape_v_mps - 1e-9) return false;
  return in.track != nullptr &&
         in.track->coversSweep(in.footprint, in.pose, in.velocity, c,
                               sweepSettings(in, in.params->reactionTime()), in.track_since);
}

bool SafetyFilter::passes(const SafetyInput& in, const Command& c, SweepResult* sweep) {
  const Params& p = *in.params;
  const SweepSettings s = sweepSettings(in, in.params->reactionTime());
  *sweep = checker_.sweep(in.footprint, in.pose, in.velocity, c, s, in.points, in.movers);
  if (c.isZero()) return true;
  // Every backward candidate of every path (the planner's, a person's, the creeps, the escape,
  // an evasion) keeps the swept-track rule where the laser does not see behind.
  return sweepPasses(*sweep, p.margin_m) && backAllowed(in, c);
}

bool SafetyFilter::creepFits(const SafetyInput& in, double v) const {
  // The creep keeps the rule of every forward command: it can brake before the first hit in
  // the band the footprint and l_sec sweep straight ahead (behind, for a backward creep).
  const Params& p = *in.params;
  const double band = p.halfWidth() + p.l_sec_m;
  double free = 1e9;
  for (const Vec2& q : in.points_robot) {
    const double along = v > 0 ? q.x() : -q.x();
    if (along > 0.0 && std::abs(q.y()) <= band) free = std::min(free, along - p.halfLength());
  }
  return brakingDistance(std::abs(v), p.reactionTime(), p.max_acc_v_mps2) <= free - p.margin_m;
}

bool SafetyFilter::creepAway(const SafetyInput& in, bool only_when_wedged, SafetyVerdict* out) {
  const double ev = in.params->escape_v_mps;
  double best = -1.0;
  SweepResult r;
  // Forwards, or backwards where the laser sees or along the remembered track.
  for (const double way : {1.0, -1.0}) {
    const Command c{way * ev, 0.0, 0.0};
    if (!creepFits(in, c.v) || !backAllowed(in, c) || !passes(in, c, &r)) continue;
    if (only_when_wedged && r.clearance_now >= in.params->margin_m) return false;
    if (r.final_clearance > r.clearance_now + 1e-3 && r.final_clearance > best) {
      best = r.final_clearance;
      out->command = c;
      out->sweep = r;
    }
  }
  return best > 0.0;
}

SafetyVerdict SafetyFilter::check(const SafetyInput& in, const Command& wanted) {
  // Wedged beside an obstacle, a turn on the spot can swing a corner into it while the same
  // turn on a slow arc clears it: creep forwards, or backwards where the laser sees, while
  // turning, before giving up and standing still.
  const Params& p = *in.params;
  const double ev = p.escape_v_mps;
  const double w = wanted.omega;
  const Command candidates[] = {wanted,
                                {wanted.v * 2.0 / 3.0, wanted.vy * 2.0 / 3.0, w},
                                {wanted.v / 3.0, wanted.vy / 3.0, w},
                                {0.0, 0.0, w},
                                {wanted.v, wanted.vy, 0.0},
                                {ev, 0.0, w},
                                {ev, 0.0, 0.5 * w},
                                {-ev, 0.0, w},
                                {-ev, 0.0, 0.5 * w},
                                {}};
  // Both quirks of docs/algorithm.md §18 are kept on purpose: a command at exactly escape_v
  // is taken for a creep (so two thirds of it goes out), and a differential robot's failed
  // turn on the spot stops at the zero candidate before the creeps while turning. Fixing
  // either left BARN fields stuck with barn.yaml (288 and 294; 192).
  SafetyVerdict out;
  const bool turn_only = w != 0.0 && wanted.v == 0.0 && wanted.vy == 0.0;
  for (size_t i = 0; i < std::size(candidates); ++i) {
    const Command& c = candidates[i];
    const bool creep = c.v == ev || c.v == -ev;
    if (creep && (!turn_only || !creepFits(in, c.v) || !backAllowed(in, c))) continue;
    if (c.isZero() && turn_only && p.drive != DriveType::kOmni) break;
    // A candidate the same as one swept before fails again (a turn on the spot is the first
    // four): sweeping it again is the same answer at the cost of a fine sweep near obstacles.
    if (triedBefore(candidates, i)) continue;
    if (passes(in, c, &out.sweep)) {
      out.command = c;
      return out;
    }
    out.replaced = true;
  }
  // No turn passes at all: creep straight the way that opens the most room, so that the turn
  // fits next cycle.
  if (turn_only && p.drive != DriveType::kOmni) {
    SafetyVerdict away;
    if (creepAway(in, false, &away)) {
      away.replaced = out.replaced;
      return away;
    }
  }
  out.command = {};
  passes(in, {}, &out.sweep);  // standing still always passes: its sweep is the one kept
  return out;
}

bool SafetyFilter::limit(const SafetyInput& in, const Command& c0, SafetyVerdict* out) {
  const double f = 1.0 / 3.0;
  const Command candidates[] = {c0,
                                {c0.v * 2 * f, c0.vy * 2 * f, c0.omega},
                                {c0.v * f, c0.vy * f, c0.omega},
                                {0.0, 0.0, c0.omega},
                                {c0.v, c0.vy, 0.0},
                                {c0.v * f, c0.vy * f, 0.0}};
  *out = {};
  SweepResult sweep;
  for (size_t i = 0; i < std::size(candidates); ++i) {
    const Command& c = candidates[i];
    if (triedBefore(candidates, i)) continue;  // failed already
    if (passes(in, c, &sweep)) {
      out->command = c;
      out->sweep = sweep;
      return true;
    }
    out->replaced = true;
  }
  return false;
}

}  // namespace colav::core
