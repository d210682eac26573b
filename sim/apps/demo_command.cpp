#include "demo_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "colav/core/planner.hpp"

namespace colav::sim {
namespace {

using core::Vec2;

// The built-in situation: a 2.4 m hallway, a wall with a 1 m door, a few boxes and posts.
// A stand-in world with an exact laser until the Bullet simulator exists (issue 3).
struct DemoWorld {
  struct Box {
    Vec2 center, half;
    double yaw;
  };
  struct Post {
    Vec2 center;
    double radius;
  };
  std::vector<Box> boxes;
  std::vector<Post> posts;

  void wall(const Vec2& a, const Vec2& b) {
    const Vec2 d = b - a;
    boxes.push_back({0.5 * (a + b), {0.5 * d.norm(), 0.05}, std::atan2(d.y(), d.x())});
  }
  static DemoWorld office() {
    DemoWorld w;
    w.wall({-1, -1.2}, {16, -1.2});
    w.wall({-1, 1.2}, {16, 1.2});
    w.wall({-1, -1.2}, {-1, 1.2});
    w.wall({16, -1.2}, {16, 1.2});
    w.wall({7, -1.2}, {7, -0.5});  // the door: 1 m wide, off-centre
    w.wall({7, 0.5}, {7, 1.2});
    w.boxes.push_back({{3.5, 0.55}, {0.3, 0.3}, 0.4});
    w.posts.push_back({{5.0, -0.5}, 0.12});
    w.posts.push_back({{10.5, 0.3}, 0.2});
    w.boxes.push_back({{12.5, -0.6}, {0.5, 0.25}, 0.0});
    return w;
  }
  [[nodiscard]] double cast(const Vec2& o, double angle, double max_range) const {
    const Vec2 dir{std::cos(angle), std::sin(angle)};
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : boxes) {
      if (auto t = core::rayBox(o, dir, b.center, b.yaw, b.half)) best = std::min(best, *t);
    }
    for (const auto& p : posts) {
      if (auto t = core::rayCircle(o, dir, p.center, p.radius)) best = std::min(best, *t);
    }
    return best <= max_range ? best : std::numeric_limits<double>::infinity();
  }
};

double approach(double from, double to, double d) {
  return from + std::clamp(to - from, -d, d);
}

}  // namespace

CLI::App* addDemoCommand(CLI::App& app, DemoOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "demo", "Drive the planner through a built-in corridor with a door and print its decisions");
  addParamOptions(*cmd, o.params);
  cmd->add_option("--duration", o.duration_s, "Simulated seconds before giving up")
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_flag("--quiet", o.quiet, "Print only the summary");
  cmd->add_flag("--verbose", o.verbose, "Also print how much each search did");
  cmd->footer(
      "Exit status: 0 goal reached without a collision, 1 not reached or collided, 2 bad input.\n"
      "Example: colav-sim demo --set l_sec=0.1 --set k_v=1.0");
  return cmd;
}

int runDemoCommand(const DemoOptions& o) {
  const auto resolved = resolveParams(o.params);
  if (!resolved) {
    std::fprintf(stderr, "colav-sim demo: %s\n", resolved.error().message.c_str());
    return 2;
  }
  const core::Params params = resolved.value();

  const DemoWorld world = DemoWorld::office();
  core::Planner planner(params);
  core::LaserScan scan = core::LaserScan::uniform(360, 2 * M_PI, 10.0);
  const core::Target goal{{14.5, 0.0, 0.0}, true};
  core::Pose2 pose{0.0, -0.3, 0.3};
  core::Velocity vel;
  const core::Footprint fp = core::footprintOf(params);
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_speed = 0.0, path_length = 0.0;
  int cycles = 0;
  std::vector<double> cycle_us;
  bool reached = false;
  double t = 0.0;
  if (!o.quiet) {
    std::printf(
        "colav-sim demo: a %.3f x %.3f m robot, 360-beam laser, from (%.1f, %.1f) to (%.1f, "
        "%.1f)\n",
        params.length_m, params.width_m, pose.x, pose.y, goal.pose.x, goal.pose.y);
    std::printf("%6s %22s %6s %6s %15s %6s %5s %8s  %s\n", "t [s]", "pose x y theta", "v", "omega",
                "outcome", "path", "reuse", "cycle us", "grid/search/smooth/command us");
  }
  for (; t < o.duration_s; t += params.dt_s) {
    for (size_t i = 0; i < scan.angles.size(); ++i) {
      scan.ranges[i] = world.cast(pose.position(), pose.theta + scan.angles[i], scan.max_range_m);
    }
    const core::StepResult& r = planner.step(t, scan, pose, vel, goal);
    ++cycles;
    cycle_us.push_back(r.diagnostics.times.total_us);
    if (!o.quiet && cycles % 5 == 1) {
      const core::StageTimes& st = r.diagnostics.times;
      std::printf("%6.1f %7.2f %6.2f %7.2f %6.2f %6.2f %15s %5.1fm %5s %8.0f  %.0f/%.0f/%.0f/%.0f\n", t,
                  pose.x, pose.y, pose.theta, r.command.v, r.command.omega,
                  std::string(core::toString(r.outcome)).c_str(),
                  core::pathLength(r.diagnostics.smoothed_path),
                  r.diagnostics.path_reused ? "yes" : "no", st.total_us, st.grid_us, st.search_us,
                  st.smooth_us, st.command_us);
      if (o.verbose) {
        const core::Diagnostics& d = r.diagnostics;
        std::printf("       searched: A* %d cells, rotation %d and translation %d nodes; "
                    "d = %.2f m, obstacle ahead %.2f m\n",
                    d.astar_expansions, d.rotation_expansions, d.translation_expansions,
                    std::min(d.triangle.d_p, d.triangle.d_c - params.margin_m),
                    d.triangle.hit_distance);
      }
    }
    if (r.outcome == core::Outcome::kReached) {
      reached = true;
      break;
    }
    // Ideal kinematics at 10 ms steps; the clearance is measured on the true geometry.
    for (int k = 0; k < 10; ++k) {
      const double h = params.dt_s / 10;
      vel = {approach(vel.v, r.command.v, params.max_acc_v_mps2 * h),
             approach(vel.vy, r.command.vy, params.max_acc_v_mps2 * h),
             approach(vel.omega, r.command.omega, params.max_acc_omega_radps2 * h)};
      const core::Pose2 next = core::integrate(pose, vel, h);
      path_length += std::hypot(next.x - pose.x, next.y - pose.y);
      pose = next;
      for (int b = 0; b < 72; ++b) {  // clearance from the footprint's outline outwards
        const double a = pose.theta + b * M_PI / 36;
        const double range = world.cast(pose.position(), a, 2.0);
        if (!std::isfinite(range)) continue;
        const Vec2 hit = pose.position() + range * Vec2(std::cos(a), std::sin(a));
        min_clearance = std::min(min_clearance, fp.distanceTo(pose, hit));
      }
    }
    max_speed = std::max(max_speed, std::abs(vel.v));
  }
  std::sort(cycle_us.begin(), cycle_us.end());
  const double p50 = cycle_us.empty() ? 0 : cycle_us[cycle_us.size() / 2];
  const double p99 =
      cycle_us.empty() ? 0 : cycle_us[std::min(cycle_us.size() - 1, cycle_us.size() * 99 / 100)];
  const bool collided = min_clearance <= 0.0;
  std::printf(
      "%s after %.1f s: %d cycles, %.1f m driven, top speed %.2f m/s, min clearance %.3f m, "
      "cycle p50 %.0f us, p99 %.0f us\n",
      reached ? "reached the goal" : "did not reach the goal", t, cycles, path_length, max_speed,
      min_clearance, p50, p99);
  return reached && !collided ? 0 : 1;
}

}  // namespace colav::sim
