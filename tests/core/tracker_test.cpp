// The laser tracker on simulated tracks: people (circles) walking among walls and pillars, seen
// by a still or a moving and turning robot through a noisy laser at 10 Hz. Each case prints its
// figures (velocity error, time to the first reliable estimate, time to "moving", false-moving
// rate) and asserts the bounds that matter to a planner predicting motion.
// To look closer: COLAV_TRACKER_SEED=N shifts every case's noise, COLAV_TRACE_ID=N prints track
// N each scan, COLAV_TRACE_TRACKER=1 prints every track on a still thing that is moving or
// faster than 0.5 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "colav/core/tracker.hpp"
#include "fixtures/synthetic_world.hpp"

// This file is its own test binary: a global operator new that counts while armed, as in
// alloc_test.cpp, shows that a warm Tracker::update allocates nothing.
namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
void* counted(std::size_t n) noexcept {
  if (g_armed.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
}  // namespace
void* operator new(std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace colav::core {
namespace {

constexpr double kDt = 0.1;  // 10 Hz

/// A walker: a circle moving at constant velocity from `start`, standing still after `stop_s`.
/// Or, with `turn` (rad/s) not zero, on a circle: starting at `start` with `velocity`, turning
/// left.
struct Walker {
  Vec2 start;
  Vec2 velocity;
  double radius = 0.25;
  double stop_s = std::numeric_limits<double>::infinity();
  double turn = 0.0;
  [[nodiscard]] Vec2 at(double t) const {
    t = std::min(t, stop_s);
    if (turn == 0.0) return start + velocity * t;
    const Vec2 left(-velocity.y(), velocity.x());
    return start + (velocity * std::sin(turn * t) + left * (1.0 - std::cos(turn * t))) / turn;
  }
  [[nodiscard]] Vec2 velocityAt(double t) const {
    if (t >= stop_s) return Vec2::Zero();
    const Vec2 left(-velocity.y(), velocity.x());
    return velocity * std::cos(turn * t) + left * std::sin(turn * t);
  }
};

struct Scene {
  test::SyntheticWorld world;  // the still part: walls (boxes) and pillars (circles)
  std::vector<Walker> walkers;
  std::function<Pose2(double)> robot = [](double) { return Pose2{}; };
  int beams = 720;
  double fov = 2 * M_PI;
  double max_range = 10.0;
  double noise_m = 0.02;
  double duration_s = 5.0;
  unsigned seed = 1;
  Pose2 mount;  // of the laser on the robot
};

/// A robot driving at `v` and turning at `omega` from `start`.
std::function<Pose2(double)> driving(Pose2 start, double v, double omega) {
  return [=](double t) {
    if (std::abs(omega) < 1e-9) {
      return Pose2{start.x + v * t * std::cos(start.theta), start.y + v * t * std::sin(start.theta),
                   start.theta};
    }
    const double th = start.theta + omega * t;
    return Pose2{start.x + v / omega * (std::sin(th) - std::sin(start.theta)),
                 start.y - v / omega * (std::cos(th) - std::cos(start.theta)), th};
  };
}

/// A robot weaving: driving at `v` with its heading swinging by `amplitude` either side of
/// `start.theta` once every 2 pi seconds (turn rates up to `amplitude` rad/s), integrated finely.
std::function<Pose2(double)> weaving(Pose2 start, double v, double amplitude, double phase) {
  auto heading = [=](double t) { return start.theta + amplitude * std::sin(t + phase); };
  return [=](double t) {
    Pose2 p = start;
    const int n = static_cast<int>(std::ceil(t / 0.005));
    const double h = n > 0 ? t / n : 0.0;
    for (int i = 0; i < n; ++i) {
      const double th = heading((i + 0.5) * h);
      p.x += v * h * std::cos(th);
      p.y += v * h * std::sin(th);
    }
    p.theta = heading(t);
    return p;
  };
}

/// What one walker's track did.
struct WalkerFigures {
  std::vector<double> errors;  // m/s, from 1 s after first seen, while tracked
  double first_seen = -1;      // s, first scan with a track on it
  double reliable_s = -1;      // s from the first scan, from which the error stays below 0.15 m/s
  double moving_s = -1;        // s from the first scan, first reported moving
  double stopped_s = -1;       // s after it stopped, from which it is static and slow
  std::vector<int> ids;        // track ids that followed it, in order
  int samples = 0, tracked = 0;
  [[nodiscard]] double median() const {
    if (errors.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::vector<double> e = errors;
    std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
    return e[e.size() / 2];
  }
  [[nodiscard]] double max() const {
    return errors.empty() ? std::numeric_limits<double>::quiet_NaN()
                          : *std::max_element(errors.begin(), errors.end());
  }
};

struct Figures {
  std::vector<WalkerFigures> walkers;
  long track_scans = 0;          // confirmed track reports on still things
  long false_moving = 0;         // ...of which moving
  double max_phantom_speed = 0;  // fastest track on a still thing (m/s)
  double max_speed = 0;          // fastest track of all
  [[nodiscard]] double falseMovingRate() const {
    return track_scans == 0 ? 0.0
                            : static_cast<double>(false_moving) / static_cast<double>(track_scans);
  }
};

/// Runs the scene, matching each walker to the nearest track within its radius + 0.35 m.
Figures run(const Scene& sc, const TrackerParams& params = {}) {
  Tracker tracker(params);
  LaserScan scan = LaserScan::uniform(sc.beams, sc.fov, sc.max_range);
  scan.mount = sc.mount;
  // COLAV_TRACKER_SEED shifts every case's noise, to see that the bounds hold for other draws.
  const char* shift = std::getenv("COLAV_TRACKER_SEED");
  std::mt19937 rng(sc.seed + (shift ? static_cast<unsigned>(std::atoi(shift)) : 0u));
  std::normal_distribution<double> noise(0.0, sc.noise_m);
  Figures f;
  f.walkers.resize(sc.walkers.size());
  std::vector<std::vector<double>> error_at(sc.walkers.size());  // error per scan, NaN untracked
  const int steps = static_cast<int>(std::lround(sc.duration_s / kDt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kDt;
    test::SyntheticWorld w = sc.world;
    for (const auto& wk : sc.walkers) w.circles.push_back({wk.at(t), wk.radius});
    const Pose2 pose = sc.robot(t);
    w.scan(pose, scan);
    for (double& r : scan.ranges) {
      if (std::isfinite(r)) r += noise(rng);
    }
    tracker.update(100.0 + t, scan, pose);
    const auto& tracks = tracker.tracks();
    std::vector<bool> on_walker(tracks.size(), false);
    for (size_t i = 0; i < sc.walkers.size(); ++i) {
      const Walker& wk = sc.walkers[i];
      WalkerFigures& wf = f.walkers[i];
      const Vec2 p = wk.at(t);
      int best = -1;
      double best_d = wk.radius + 0.35;
      for (size_t j = 0; j < tracks.size(); ++j) {
        const double d = (tracks[j].position - p).norm();
        if (d < wk.radius + 0.5) on_walker[j] = true;
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(j);
        }
      }
      ++wf.samples;
      if (best < 0) {
        error_at[i].push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const Track& tr = tracks[static_cast<size_t>(best)];
      ++wf.tracked;
      if (wf.first_seen < 0) wf.first_seen = t;
      if (wf.ids.empty() || wf.ids.back() != tr.id) wf.ids.push_back(tr.id);
      const double err = (tr.velocity - wk.velocityAt(t)).norm();
      error_at[i].push_back(err);
      if (t >= wf.first_seen + 1.0 - 1e-9) wf.errors.push_back(err);
      if (tr.moving && wf.moving_s < 0 && t < wk.stop_s) wf.moving_s = t;
    }
    if (const char* id = std::getenv("COLAV_TRACE_ID")) {
      for (const auto& x : tracks) {
        if (x.id == std::atoi(id)) {
          std::printf(
              "  t=%.1f id %d at (%.3f %.3f) v=(%.2f %.2f) r=%.2f conf=%.2f upd=%d coast=%.1f\n", t,
              x.id, x.position.x(), x.position.y(), x.velocity.x(), x.velocity.y(), x.radius,
              x.moving_confidence, x.updates, x.coasting_s);
        }
      }
    }
    for (size_t j = 0; j < tracks.size(); ++j) {
      f.max_speed = std::max(f.max_speed, tracks[j].velocity.norm());
      if (on_walker[j]) continue;
      ++f.track_scans;
      if (tracks[j].moving) ++f.false_moving;
      if ((tracks[j].moving || tracks[j].velocity.norm() > 0.5) &&
          std::getenv("COLAV_TRACE_TRACKER")) {
        const Track& x = tracks[j];
        std::printf(
            "  t=%.1f phantom id %d at (%.2f %.2f) v=(%.2f %.2f) r=%.2f conf=%.2f upd=%d age=%.1f "
            "coast=%.1f robot (%.2f %.2f %.2f)\n",
            t, x.id, x.position.x(), x.position.y(), x.velocity.x(), x.velocity.y(), x.radius,
            x.moving_confidence, x.updates, x.age_s, x.coasting_s, pose.x, pose.y, pose.theta);
      }
      f.max_phantom_speed = std::max(f.max_phantom_speed, tracks[j].velocity.norm());
    }
  }
  for (size_t i = 0; i < sc.walkers.size(); ++i) {
    WalkerFigures& wf = f.walkers[i];
    if (wf.first_seen < 0) continue;
    // Reliable from the first scan after which every tracked scan's error is below 0.15 m/s.
    int from = -1;
    for (int k = static_cast<int>(error_at[i].size()) - 1; k >= 0; --k) {
      const double e = error_at[i][static_cast<size_t>(k)];
      if (std::isnan(e)) continue;
      if (e >= 0.15) break;
      from = k;
    }
    if (from >= 0) wf.reliable_s = from * kDt;
  }
  return f;
}

void print(const std::string& name, const Figures& f) {
  for (size_t i = 0; i < f.walkers.size(); ++i) {
    const WalkerFigures& w = f.walkers[i];
    std::printf(
        "[tracker] %-34s walker %zu: velocity error median %.3f max %.3f m/s (after 1 s), "
        "reliable after %.1f s, moving after %.1f s, tracked %d/%d scans, %zu track id(s)\n",
        name.c_str(), i, w.median(), w.max(), w.reliable_s, w.moving_s, w.tracked, w.samples,
        w.ids.size());
  }
  std::printf(
      "[tracker] %-34s still things: %ld track-scans, %ld moving (false-moving rate %.4f), "
      "fastest %.2f m/s\n",
      name.c_str(), f.track_scans, f.false_moving, f.falseMovingRate(), f.max_phantom_speed);
}

/// A room around the origin with a few pillars and boxes: the still background of most cases.
void addRoom(test::SyntheticWorld& w, double half_x = 7.0, double half_y = 6.0) {
  w.addWall({-half_x, -half_y}, {half_x, -half_y});
  w.addWall({half_x, -half_y}, {half_x, half_y});
  w.addWall({half_x, half_y}, {-half_x, half_y});
  w.addWall({-half_x, half_y}, {-half_x, -half_y});
}

void addClutter(test::SyntheticWorld& w) {
  w.circles.push_back({{-3.0, 2.5}, 0.2});
  w.circles.push_back({{6.0, -3.5}, 0.3});
  w.boxes.push_back({{-4.0, -3.0}, {0.4, 0.3}, 0.4});
  w.boxes.push_back({{2.0, 4.5}, {0.8, 0.25}, 0.0});
  w.addWall({-6.0, 0.5}, {-4.5, 0.5});  // a short wall, wider than a person
}

// Crossing 4 m ahead, from the right, at three speeds, the robot still and then driving and
// turning: the velocity is right within a second and the walker is moving within 0.6 s.
void expectCrossing(const Scene& sc, const std::string& name, double speed) {
  const Figures f = run(sc);
  print(name, f);
  ASSERT_EQ(f.walkers.size(), 1u);
  const WalkerFigures& w = f.walkers[0];
  EXPECT_GE(w.tracked, w.samples - 5) << name;
  EXPECT_LT(w.max(), 0.15) << name << ": velocity error after 1 s";
  EXPECT_GE(w.reliable_s, 0.0) << name;
  EXPECT_LE(w.reliable_s, 1.0) << name;
  if (speed >= 0.6) {
    EXPECT_GE(w.moving_s, 0.0) << name << ": never reported moving";
    EXPECT_LE(w.moving_s, 0.6 + 1e-9) << name << ": moving reported late";
  }
  EXPECT_EQ(w.ids.size(), 1u) << name << ": identity lost";
  EXPECT_EQ(f.false_moving, 0) << name;
}

TEST(Tracker, PersonCrossingInFrontOfAStillRobot) {
  for (double speed : {0.6, 1.0, 1.5}) {
    Scene sc;
    addRoom(sc.world);
    addClutter(sc.world);
    sc.walkers.push_back({{4.0, -4.0}, {0.0, speed}});
    sc.duration_s = std::min(5.0, 7.5 / speed);
    expectCrossing(sc, "crossing still robot " + std::to_string(speed).substr(0, 3), speed);
  }
}

TEST(Tracker, PersonCrossingInFrontOfAMovingTurningRobot) {
  for (double speed : {0.6, 1.0, 1.5}) {
    Scene sc;
    addRoom(sc.world);
    addClutter(sc.world);
    sc.robot = driving({-2.0, 0.0, 0.0}, 0.8, 0.25);
    sc.walkers.push_back({{3.0, -4.0}, {0.0, speed}});
    sc.duration_s = std::min(5.0, 7.5 / speed);
    sc.seed = 2;
    expectCrossing(sc, "crossing moving robot " + std::to_string(speed).substr(0, 3), speed);
  }
}

TEST(Tracker, LaserMountedOffCentreOnATurningRobot) {
  Scene sc;
  addRoom(sc.world);
  addClutter(sc.world);
  sc.mount = {0.25, 0.1, 0.2};  // ahead, to the left, turned: the tracker must apply it
  sc.robot = driving({-2.0, 0.0, 0.0}, 0.6, 0.35);
  sc.walkers.push_back({{3.5, -4.0}, {0.0, 1.0}});
  sc.duration_s = 5.0;
  expectCrossing(sc, "laser mounted off centre", 1.0);
}

// DynaBARN's movers: cylinders of radius 0.5 m on smooth curves, in an open field (no wall
// behind them: the beams past them return nothing), the robot driving at 0.6 m/s.
TEST(Tracker, CylindersOnCurvesInAnOpenField) {
  Scene sc;
  sc.robot = driving({-2.0, -1.5, 0.0}, 0.6, 0.0);
  sc.walkers.push_back(
      {{7.0, -4.0}, {-0.3, 1.5}, 0.5, std::numeric_limits<double>::infinity(), 0.25});
  sc.walkers.push_back(
      {{2.0, 4.5}, {1.0, -0.3}, 0.5, std::numeric_limits<double>::infinity(), -0.3});
  sc.world.circles.push_back({{1.0, -4.0}, 0.5});  // a still one
  sc.duration_s = 5.0;
  const Figures f = run(sc);
  print("cylinders on curves", f);
  for (const auto& w : f.walkers) {
    EXPECT_GE(w.tracked, w.samples - 5);
    EXPECT_LT(w.median(), 0.12);
    // A turn of 0.25-0.3 rad/s lags a constant-velocity filter a little, and more while one
    // hides the other (0.9 s near t = 4 s): the coasted velocity is the one before the turn.
    EXPECT_LT(w.max(), 0.35);
    EXPECT_GE(w.moving_s, 0.0);
    EXPECT_LE(w.moving_s, 0.6 + 1e-9);
    EXPECT_EQ(w.ids.size(), 1u);
  }
  EXPECT_EQ(f.false_moving, 0);
}

// The turn rate (Track::turn_rate_radps) of a cylinder on a circle, beside one going straight,
// seen by a still robot: from 1 s after the first scan, the turning one's is near its turn and
// the straight one's near zero. The evasion predicts a curving mover along it.
TEST(Tracker, TurnRateOfACylinderOnACircleAndOfOneGoingStraight) {
  for (const double turn : {0.6, 1.2, -1.2}) {
    Scene sc;
    sc.noise_m = 0.01;
    sc.walkers.push_back({{4.0, -1.0}, {0.0, 1.3}, 0.5, std::numeric_limits<double>::infinity(),
                          turn});
    sc.walkers.push_back({{-4.0, 3.0}, {0.2, -1.3}, 0.5});
    Tracker tracker;
    LaserScan scan = LaserScan::uniform(sc.beams, sc.fov, sc.max_range);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, sc.noise_m);
    std::vector<double> err_turning, err_straight;
    for (int k = 0; k <= 40; ++k) {
      const double t = k * kDt;
      test::SyntheticWorld w = sc.world;
      for (const auto& wk : sc.walkers) w.circles.push_back({wk.at(t), wk.radius});
      w.scan(Pose2{}, scan);
      for (double& r : scan.ranges) {
        if (std::isfinite(r)) r += noise(rng);
      }
      tracker.update(100.0 + t, scan, Pose2{});
      if (t < 1.0) continue;
      for (const Track& tr : tracker.tracks()) {
        for (size_t i = 0; i < sc.walkers.size(); ++i) {
          if ((tr.position - sc.walkers[i].at(t)).norm() > 0.5) continue;
          (i == 0 ? err_turning : err_straight)
              .push_back(std::abs(tr.turn_rate_radps - sc.walkers[i].turn));
        }
      }
    }
    ASSERT_GE(err_turning.size(), 25u);
    ASSERT_GE(err_straight.size(), 25u);
    auto median = [](std::vector<double> e) {
      std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
      return e[e.size() / 2];
    };
    const double mt = median(err_turning), ms = median(err_straight);
    std::printf("turn rate %.1f rad/s: error median %.3f max %.3f; straight %.3f max %.3f\n",
                turn, mt, *std::max_element(err_turning.begin(), err_turning.end()), ms,
                *std::max_element(err_straight.begin(), err_straight.end()));
    EXPECT_LT(mt, 0.25 * std::abs(turn) + 0.1);
    EXPECT_LT(ms, 0.15);
  }
}

// The only thing in view of a 270 degree laser (dynabarn_hard_000: a cylinder coming head-on
// across an open field): its cluster holds every hit of the scan, yet its ends are its own, not
// the field of view's. It was once taken for cut at both ends, never confirmed, and driven into.
TEST(Tracker, TheOnlyThingInViewOfAPartialLaserIsTracked) {
  for (const double speed : {0.6, 1.1, 1.5}) {
    Scene sc;
    sc.beams = 720;
    sc.fov = 1.5 * M_PI;
    sc.robot = driving({0.0, 0.0, 0.0}, 1.0, 0.0);
    sc.walkers.push_back({{8.0, -0.8}, {-speed, 0.1}, 0.5});
    sc.duration_s = 2.4;  // until 2 m apart at the fastest
    sc.noise_m = 0.01;
    expectCrossing(sc, "alone in view " + std::to_string(speed).substr(0, 3), speed);
  }
}

TEST(Tracker, HeadOn) {
  Scene sc;
  addRoom(sc.world);
  sc.robot = driving({-3.0, 0.0, 0.0}, 0.6, 0.0);
  sc.walkers.push_back({{5.0, 0.1}, {-1.0, 0.0}});
  sc.duration_s = 4.0;
  expectCrossing(sc, "head-on", 1.0);
}

TEST(Tracker, LasersOf180And270Degrees) {
  for (const auto& [fov, beams] : {std::pair{M_PI, 361}, std::pair{1.5 * M_PI, 541}}) {
    Scene sc;
    addRoom(sc.world);
    addClutter(sc.world);
    sc.beams = beams;
    sc.fov = fov;
    sc.robot = driving({-1.0, 0.0, 0.0}, 0.5, 0.1);
    sc.walkers.push_back({{4.0, -3.0}, {-0.3, 1.0}});
    sc.duration_s = 5.0;
    sc.noise_m = 0.03;
    expectCrossing(
        sc, std::to_string(static_cast<int>(std::lround(fov * 180 / M_PI))) + " degree laser", 1.0);
  }
}

TEST(Tracker, WalkerWhoStopsIsStillWithinASecondAndAHalf) {
  Scene sc;
  addRoom(sc.world);
  sc.walkers.push_back({{4.0, -3.0}, {0.0, 1.0}, 0.25, 2.5});
  sc.duration_s = 5.0;
  Tracker tracker;
  LaserScan scan = LaserScan::uniform(sc.beams, sc.fov, sc.max_range);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sc.noise_m);
  double still_from = -1;  // after the stop, from when on the track is slow and not moving
  bool was_moving = false;
  for (int k = 0; k <= 50; ++k) {
    const double t = k * kDt;
    test::SyntheticWorld w = sc.world;
    w.circles.push_back({sc.walkers[0].at(t), 0.25});
    w.scan(Pose2{}, scan);
    for (double& r : scan.ranges) {
      if (std::isfinite(r)) r += noise(rng);
    }
    tracker.update(t, scan, Pose2{});
    const Track* tr = nullptr;
    for (const auto& x : tracker.tracks()) {
      if ((x.position - sc.walkers[0].at(t)).norm() < 0.5) tr = &x;
    }
    if (t < 0.3) continue;  // confirmed after three scans
    ASSERT_NE(tr, nullptr) << "t=" << t;
    if (t < 2.5) {
      was_moving = was_moving || tr->moving;
      continue;
    }
    const bool still = !tr->moving && tr->velocity.norm() < 0.15;
    if (!still) still_from = -1;
    if (still && still_from < 0) still_from = t - 2.5;
  }
  std::printf("[tracker] %-34s static and below 0.15 m/s %.1f s after the stop\n",
              "walker who stops", still_from);
  EXPECT_TRUE(was_moving);
  EXPECT_GE(still_from, 0.0);
  EXPECT_LE(still_from, 1.5);
}

TEST(Tracker, TwoPeopleCrossingKeepTheirVelocities) {
  Scene sc;
  addRoom(sc.world);
  // Their ways cross at right angles at (4, 0), the first there at t = 2.5 s, the second 0.8 s
  // later: 0.56 m apart at the closest, shoulder to shoulder, one hiding the other for a while.
  sc.walkers.push_back({{4.0 - 2.5 * 0.7, -2.5 * 0.7}, {0.7, 0.7}});
  sc.walkers.push_back({{4.0 + 3.3 * 0.7, -3.3 * 0.7}, {-0.7, 0.7}});
  sc.duration_s = 5.0;
  const Figures f = run(sc);
  print("two people crossing", f);
  for (const auto& w : f.walkers) {
    EXPECT_GE(w.tracked, w.samples - 8);
    EXPECT_LT(w.median(), 0.15);
    EXPECT_LT(w.max(), 0.6) << "phantom velocity while they overlap";
    EXPECT_LE(w.ids.size(), 2u);
  }
  EXPECT_LT(f.max_speed, 1.0 * std::sqrt(2.0) + 0.5);
  EXPECT_EQ(f.false_moving, 0);
}

TEST(Tracker, OcclusionBehindAPillarCoastsAndReassociates) {
  Scene sc;
  addRoom(sc.world);
  sc.world.circles.push_back({{2.0, 0.0}, 0.3});
  sc.walkers.push_back({{4.5, -3.0}, {0.0, 1.0}});
  sc.duration_s = 5.0;
  const Figures f = run(sc);
  print("occlusion behind a pillar", f);
  const WalkerFigures& w = f.walkers[0];
  EXPECT_EQ(w.ids.size(), 1u) << "re-associated after the pillar";
  EXPECT_GE(w.tracked, w.samples - 2) << "coasts while hidden";
  EXPECT_LT(w.max(), 0.2);
  EXPECT_EQ(f.false_moving, 0);
}

TEST(Tracker, WalkerAlongAWallLeavesTheWallStill) {
  Scene sc;
  addRoom(sc.world);
  sc.world.addWall({-3.0, 1.0}, {9.0, 1.0});
  sc.walkers.push_back({{0.5, 0.6}, {1.0, 0.0}});  // 10 cm from the wall's face
  sc.robot = [](double t) { return Pose2{-2.0 + 0.3 * t, -0.8, 0.0}; };
  sc.duration_s = 5.0;
  const Figures f = run(sc);
  print("walker along a wall", f);
  EXPECT_EQ(f.false_moving, 0);
  EXPECT_LT(f.max_phantom_speed, 0.3);
  EXPECT_GE(f.walkers[0].moving_s, 0.0);
  EXPECT_LT(f.walkers[0].median(), 0.2);
}

TEST(Tracker, StillScenesFromAMovingTurningRobotHaveNoMovingTracks) {
  long scans = 0, moving = 0;
  double fastest = 0;
  int k = 0;
  for (const auto& [fov, beams] :
       {std::pair{2 * M_PI, 720}, std::pair{1.5 * M_PI, 541}, std::pair{M_PI, 361}}) {
    for (double noise : {0.01, 0.03}) {
      Scene sc;
      addRoom(sc.world, 6.0, 4.0);
      addClutter(sc.world);
      // A corridor with a door and a pillar row: long walls seen at grazing angles, wall ends.
      sc.world.addWall({-5.0, -1.2}, {1.0, -1.2});
      sc.world.addWall({1.9, -1.2}, {5.0, -1.2});
      for (int p = 0; p < 4; ++p) sc.world.circles.push_back({{-3.0 + 2.0 * p, 1.5}, 0.15});
      sc.beams = beams;
      sc.fov = fov;
      sc.noise_m = noise;
      // Along the lane between the corridor's wall and the pillars, weaving; or turning on the
      // spot while creeping.
      sc.robot = k % 3 == 2 ? driving({-1.0, 0.15, 0.0}, 0.1, 1.2)
                            : weaving({-4.0, 0.15, 0.0}, 1.0, 0.3 + 0.1 * k, 0.5 * k);
      sc.duration_s = 6.0;
      sc.seed = 10 + static_cast<unsigned>(k++);
      const Figures f = run(sc);
      print("still room, robot driving " + std::to_string(k), f);
      scans += f.track_scans;
      moving += f.false_moving;
      fastest = std::max(fastest, f.max_phantom_speed);
    }
  }
  std::printf(
      "[tracker] %-34s %ld track-scans, %ld moving: false-moving rate %.4f, fastest %.2f m/s\n",
      "all still scenes", scans, moving, scans ? static_cast<double>(moving) / scans : 0.0,
      fastest);
  EXPECT_GT(scans, 1000);
  EXPECT_EQ(moving, 0);
}

// A BARN-like clutter: 60 pillars in a room, seen from a robot circling among them at 1.26 m/s
// and 0.63 rad/s, every pillar partly hidden by others now and then.
TEST(Tracker, PillarFieldFromACirclingRobotHasNoMovingTracks) {
  Scene sc;
  addRoom(sc.world);
  for (int i = 0; i < 60; ++i) {
    const double x = -6.0 + 12.0 * ((i * 37) % 60) / 60.0 + 0.2 * std::sin(i);
    const double y = -5.0 + 10.0 * ((i * 11) % 60) / 60.0;
    if (std::abs(std::hypot(x, y) - 2.0) < 0.6) continue;  // off the robot's way
    sc.world.circles.push_back({{x, y}, 0.1 + 0.05 * (i % 3)});
  }
  sc.robot = [](double t) {
    const double th = 0.63 * t;
    return Pose2{2.0 * std::cos(th), 2.0 * std::sin(th), th + M_PI / 2};
  };
  sc.duration_s = 10.0;
  sc.noise_m = 0.02;
  const Figures f = run(sc);
  print("pillar field, robot circling", f);
  EXPECT_GT(f.track_scans, 4000);
  EXPECT_EQ(f.false_moving, 0);
}

// A walker who vanishes (a door closes behind them): seen through, the track goes within
// coast_visible_s; vanishing where the laser cannot look (behind a pillar), within coast_hidden_s.
TEST(Tracker, ATrackThatIsGoneIsDropped) {
  for (const bool behind_pillar : {false, true}) {
    test::SyntheticWorld w;
    addRoom(w);
    if (behind_pillar) w.circles.push_back({{2.0, 0.0}, 0.4});
    Tracker tracker;
    LaserScan scan = LaserScan::uniform(720, 2 * M_PI, 10.0);
    const Walker walker{{4.0, behind_pillar ? -1.5 : 0.0}, {0.0, 1.0}};
    // Behind the pillar wholly from 0.93 s; the predicted walker leaves its shadow at 2.3 s.
    const double gone_at = behind_pillar ? 1.5 : 1.0;
    int id = -1;
    double dropped_after = -1;
    for (int k = 0; k <= 40; ++k) {
      const double t = k * kDt;
      test::SyntheticWorld s = w;
      if (t < gone_at) s.circles.push_back({walker.at(t), 0.25});
      s.scan(Pose2{}, scan);
      tracker.update(t, scan, Pose2{});
      bool present = false;
      for (const auto& x : tracker.tracks()) {
        if (id < 0 && (x.position - walker.at(t)).norm() < 0.4) id = x.id;
        present = present || x.id == id;
      }
      if (t >= gone_at && !present && dropped_after < 0) dropped_after = t - gone_at;
    }
    std::printf("[tracker] %-34s dropped %.1f s after it vanished\n",
                behind_pillar ? "vanishing behind a pillar" : "vanishing in the open",
                dropped_after);
    ASSERT_GE(id, 0);
    EXPECT_GE(dropped_after, 0.0);
    EXPECT_LE(dropped_after, (behind_pillar ? tracker.params().coast_hidden_s
                                            : tracker.params().coast_visible_s) + 0.1 + 1e-9);
  }
}

TEST(Tracker, LongWallIsStructureNotATrack) {
  test::SyntheticWorld w;
  w.addWall({2.0, -5.0}, {2.0, 5.0});
  LaserScan scan = LaserScan::uniform(720, 2 * M_PI, 10.0);
  Tracker tracker;
  for (int k = 0; k < 20; ++k) {
    const Pose2 pose{0.0, -2.0 + 0.15 * k, 0.0};
    w.scan(pose, scan);
    tracker.update(k * kDt, scan, pose);
  }
  EXPECT_TRUE(tracker.tracks().empty());
  ASSERT_FALSE(tracker.clusters().empty());
  EXPECT_TRUE(tracker.clusters().front().structure);
}

TEST(Tracker, LegsMergeIntoOnePerson) {
  // Two legs 0.3 m apart, the background seen between them.
  Tracker tracker;
  LaserScan scan = LaserScan::uniform(720, 2 * M_PI, 10.0);
  test::SyntheticWorld w;
  w.addWall({6.0, -3.0}, {6.0, 3.0});
  for (int k = 0; k < 20; ++k) {
    const double t = k * kDt;
    test::SyntheticWorld s = w;
    const double swing = 0.1 * std::sin(2 * M_PI * t);  // legs swing along the walk
    s.circles.push_back({{3.0 + swing, -2.0 + 1.0 * t + 0.15}, 0.07});
    s.circles.push_back({{3.0 - swing, -2.0 + 1.0 * t - 0.15}, 0.07});
    s.scan(Pose2{}, scan);
    tracker.update(t, scan, Pose2{});
  }
  int near = 0;
  for (const auto& t : tracker.tracks()) {
    if ((t.position - Vec2(3.0, -0.1)).norm() < 0.6) {
      ++near;
      EXPECT_NEAR(t.velocity.y(), 1.0, 0.25);
      EXPECT_TRUE(t.moving);
    }
  }
  EXPECT_EQ(near, 1);
}

TEST(Tracker, BadInputIsIgnored) {
  Tracker tracker;
  LaserScan scan = LaserScan::uniform(360, 2 * M_PI, 10.0);
  test::SyntheticWorld w;
  w.circles.push_back({{2.0, 0.0}, 0.25});
  w.scan(Pose2{}, scan);
  for (int k = 0; k < 5; ++k) tracker.update(k * kDt, scan, Pose2{});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track before = tracker.tracks()[0];
  tracker.update(0.2, scan, Pose2{});  // older stamp
  tracker.update(std::numeric_limits<double>::quiet_NaN(), scan, Pose2{});
  tracker.update(0.5, scan, Pose2{std::numeric_limits<double>::infinity(), 0.0, 0.0});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].updates, before.updates);
  // Invalid beams of every kind: no cluster from them.
  LaserScan bad = scan;
  for (size_t i = 0; i < bad.ranges.size(); ++i) {
    const double v[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(), 0.0, -1.0, 11.0};
    bad.ranges[i] = v[i % 5];
  }
  Tracker fresh;
  for (int k = 0; k < 5; ++k) fresh.update(k * kDt, bad, Pose2{});
  EXPECT_TRUE(fresh.clusters().empty());
  EXPECT_TRUE(fresh.tracks().empty());
  tracker.reset();
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(Tracker, WarmUpdateAllocatesNothing) {
  test::SyntheticWorld w;
  addRoom(w);
  addClutter(w);
  Tracker tracker;
  LaserScan scan = LaserScan::uniform(720, 2 * M_PI, 10.0);
  const auto robot = driving({-2.0, 0.0, 0.0}, 0.8, 0.25);
  auto cycle = [&](int k, bool counted) {
    const double t = k * kDt;
    test::SyntheticWorld s = w;
    s.circles.push_back({{3.0, -4.0 + 1.0 * std::fmod(t, 8.0)}, 0.25});
    s.circles.push_back({{-1.0 + 0.8 * std::fmod(t, 6.0), 2.0}, 0.25});
    s.scan(robot(t), scan);
    g_armed = counted;
    tracker.update(t, scan, robot(t));
    g_armed = false;
  };
  for (int k = 0; k < 30; ++k) cycle(k, false);  // warm-up
  g_allocations = 0;
  for (int k = 30; k < 80; ++k) cycle(k, true);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_FALSE(tracker.tracks().empty());
}

}  // namespace
}  // namespace colav::core
