#pragma once

#include <cstdint>
#include <vector>

namespace colav::core {

/// Limits and settings shared by both acceleration searches.
struct MotionLimits {
  double max_v = 2.0;           ///< m/s
  double max_omega = 3.0;       ///< rad/s
  double acc_v = 2.0;           ///< m/s^2
  double acc_omega = 4.0;       ///< rad/s^2
  double wheel_half_track = 0;  ///< b/2 of a differential drive: |v| + |omega|*b/2 <= wheel_max_v
  double wheel_max_v = 2.0;     ///< a wheel's top speed (max_v even when a passage caps v lower)
  double dt = 0.1;              ///< s, one step
  double horizon = 3.0;         ///< s
  int max_nodes = 4000;         ///< expansions per search
};

namespace detail {
/// Storage of a search over a lattice of (covered, velocity) states, kept between searches.
struct LatticeBuffers {
  struct Node {
    std::int32_t m;  // covered angle or distance, in lattice units
    std::int32_t j;  // velocity, in lattice units
    std::int32_t depth;
    std::int32_t parent;
    double f;
    double h;
  };
  /// An open node with its keys beside it, so that the heap never looks into `nodes`.
  struct Open {
    double f;
    double h;
    std::int32_t id;
  };
  std::vector<Node> nodes;
  std::vector<Open> open;  // a binary heap, worst (f, h) deepest
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> stamps;
  std::uint32_t stamp = 0;
};
}  // namespace detail

/// A velocity sequence: `velocities[k]` is the set-point reached at (k+1)*dt, so
/// `velocities[0]` is the command to send now.
struct MotionPlan {
  std::vector<double> velocities;
  bool reached = false;  ///< the goal was met (not cut off by the horizon or the node budget)
  int expansions = 0;
  double covered = 0.0;  ///< angle or distance covered by the whole sequence
};

/// Discrete A* over turn-rate sequences omega_{k+1} = omega_k + c*acc_omega*dt, c in {-1,0,1},
/// for the sequence that turns by `alpha` in minimal time and stops turning there without ever
/// passing it (ending within half an angle step of it). The measured rate is rounded onto the
/// lattice first. Bounded by a node count, so the same input gives the same plan.
class RotationSearch {
 public:
  /// The plan stays valid until the next search.
  const MotionPlan& search(double alpha, double omega0, const MotionLimits& limits);

 private:
  detail::LatticeBuffers buffers_;
  MotionPlan plan_;
};

/// The goal and the limits of the translational search.
struct TranslationGoal {
  double distance = 0.0;        ///< d: distance to cover along the heading
  double hit_distance = 1e9;    ///< |p_r p_hit|: the obstacle ahead
  double margin = 0.0;          ///< kept before the obstacle
  double reaction_time = 0.0;   ///< T_react in the braking check
  bool arrive_at_rest = false;  ///< p_w is the final goal: stop there
  double rest_tolerance = 0.05; ///< how near d counts as covered (and a stop as arrived)
  double min_v = 0.0;           ///< lowest speed allowed (0: forward only)
};

/// Discrete A* over speed sequences v_{k+1} = v_k + c*acc_v*dt, c in {-1,-2/3,...,1}, with the
/// turn-rate sequence `omegas` fixed (0 after its end), for the sequence that covers the goal
/// distance in minimal time. Every node keeps the wheel-speed limit with the turn rate of its
/// step and can brake before the obstacle: v*T_react + v^2/(2*acc_v) <= hit - s - margin.
class TranslationSearch {
 public:
  /// The plan stays valid until the next search.
  const MotionPlan& search(const TranslationGoal& goal, double v0,
                           const std::vector<double>& omegas, const MotionLimits& limits);

 private:
  detail::LatticeBuffers buffers_;
  std::vector<double> envelope_;  // the braking envelope's table of the heuristic
  MotionPlan plan_;
};

/// Braking distance from speed v with reaction time t and deceleration a: v*t + v^2/(2a).
[[nodiscard]] double brakingDistance(double v, double reaction_time, double acc);

namespace detail {
/// The translation search's heuristic at the lattice state (m, j), in steps: covered distance
/// m * dv * dt / 2 and speed j * dv, dv = acc_v * dt / 3. Exposed for tests: it must never
/// exceed the steps the lattice needs from there to the goal (rounded up, as the search uses it).
[[nodiscard]] double translationHeuristic(const TranslationGoal& goal, const MotionLimits& limits,
                                          std::int32_t m, std::int32_t j);
}  // namespace detail

}  // namespace colav::core
