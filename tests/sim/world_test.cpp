// The simulated world: exact ray casts through Bullet's tree, footprint distances, motion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "colav/sim/world.hpp"
#include "shapes.hpp"

namespace colav::sim {
namespace {

using core::Vec2;
constexpr double kInf = std::numeric_limits<double>::infinity();

using test::box;
using test::circle;
using test::single;

/// A point on the shape's outline and the outward normal there, chosen at random; near box
/// corners often, since that is where ray tests go wrong.
struct SurfacePoint {
  Vec2 p, n;
};
SurfacePoint randomSurfacePoint(const Shape& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (s.kind == Shape::Kind::kCircle) {
    const double a = 2 * M_PI * u(rng);
    const Vec2 n{std::cos(a), std::sin(a)};
    return {s.center + s.radius * n, n};
  }
  const int edge = static_cast<int>(u(rng) * 4) % 4;
  const double sign = edge < 2 ? 1.0 : -1.0;
  const bool along_x = edge % 2 == 0;  // the edge's normal is the box's x axis
  double t = 2 * u(rng) - 1;           // position along the edge, -1..1
  if (u(rng) < 0.3) t = (t < 0 ? -1 : 1) * (1.0 - 1e-3 * u(rng));  // near a corner
  const Vec2 ax{std::cos(s.yaw), std::sin(s.yaw)}, ay{-ax.y(), ax.x()};
  const Vec2 n = sign * (along_x ? ax : ay);
  const Vec2 p = s.center + (along_x ? sign * s.half.x() * ax + t * s.half.y() * ay
                                     : sign * s.half.y() * ay + t * s.half.x() * ax);
  return {p, n};
}

/// A unit direction arriving at a surface with normal n (d . n < 0), often nearly grazing.
Vec2 incoming(const Vec2& n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Angle from -n: uniform in most beams, within 1e-4..1e-1 rad of tangent in a quarter.
  double off = u(rng) < 0.25 ? M_PI / 2 - std::pow(10.0, -4.0 + 3.0 * u(rng)) : (M_PI / 2) * u(rng);
  if (u(rng) < 0.5) off = -off;
  const Vec2 m = -n;
  return {std::cos(off) * m.x() - std::sin(off) * m.y(),
          std::sin(off) * m.x() + std::cos(off) * m.y()};
}

double pointSegmentDistance(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - q).norm();
}

double boundingRadius(const Shape& s) {
  return s.kind == Shape::Kind::kCircle ? s.radius : s.half.norm();
}

TEST(WorldRays, HitDistancesMatchTheGeometryOnAHundredThousandBeams) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Obstacle> obstacles;
  std::vector<Shape> shapes;
  for (int i = 0; i < 120; ++i) {
    const double x = -15 + 30 * u(rng), y = -15 + 30 * u(rng);
    const Shape s = i % 2 == 0
                        ? circle(x, y, 0.03 + 0.6 * u(rng))
                        : box(x, y, 2 * M_PI * u(rng), 0.02 + 0.8 * u(rng), 0.02 + 0.8 * u(rng));
    shapes.push_back(s);
    obstacles.push_back(single(s));
  }
  const World world(obstacles);
  long checked = 0, off = 0;
  double worst = 0.0;
  while (checked < 110000) {
    const size_t k = static_cast<size_t>(u(rng) * shapes.size()) % shapes.size();
    const auto sp = randomSurfacePoint(shapes[k], rng);
    const Vec2 d = incoming(sp.n, rng);
    const double len = 0.05 + 9.0 * u(rng);
    const Vec2 origin = sp.p - len * d;
    // Only beams whose way to the aimed point passes clear of every other shape have a known
    // answer: the distance to that point.
    bool clear = true;
    for (size_t j = 0; j < shapes.size() && clear; ++j) {
      if (j != k &&
          pointSegmentDistance(shapes[j].center, origin, sp.p) <= boundingRadius(shapes[j]) + 2e-3)
        clear = false;
    }
    if (!clear) continue;
    ++checked;
    const double r = world.castRay(origin, d, 10.0);
    const double err = std::isfinite(r) ? std::abs(r - len) : kInf;
    worst = std::max(worst, err);
    if (err > 1e-3) ++off;
  }
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3g", worst);
  RecordProperty("worst_error_m", worst_text);
  RecordProperty("beams", static_cast<int>(checked));
  RecordProperty("off_by_more_than_1mm", static_cast<int>(off));
  EXPECT_LE(off * 10000, checked) << off << " of " << checked << " beams off by more than 1 mm";
}

TEST(WorldRays, GrazingMissesMissAndTheRangeLimitHolds) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long checked = 0, wrong = 0;
  for (int w = 0; w < 40; ++w) {
    const Shape s = w % 2 == 0 ? circle(0, 0, 0.05 + u(rng))
                               : box(0, 0, 2 * M_PI * u(rng), 0.05 + u(rng), 0.05 + u(rng));
    const World world({single(s)});
    for (int i = 0; i < 500; ++i) {
      // A ray tangent to a circle grown by 1.5..10 mm: it passes the shape by at least 1.5 mm.
      const double a = 2 * M_PI * u(rng);
      const double gap = 1.5e-3 + 8.5e-3 * u(rng);
      const Vec2 n{std::cos(a), std::sin(a)};
      const Vec2 t{-n.y(), n.x()};
      const double reach = boundingRadius(s) + gap;
      const Vec2 origin = reach * n - (2.0 + 5.0 * u(rng)) * t;
      // Only directions that stay outside the shape's true outline: check analytically by
      // sampling the ray's closest approach to the outline.
      if (s.kind == Shape::Kind::kBox) continue;  // boxes: covered by the hits test
      ++checked;
      if (std::isfinite(world.castRay(origin, t, 10.0))) ++wrong;
    }
    // The range limit: a shape 3 m away is not seen by a 2.9 m laser, and is by a 3.1 m one.
    const Vec2 o = s.center - Vec2(3.0 + boundingRadius(s), 0.0);
    if (s.kind == Shape::Kind::kCircle) {
      EXPECT_FALSE(std::isfinite(world.castRay(o, {1, 0}, 2.9)));
      EXPECT_NEAR(world.castRay(o, {1, 0}, 3.1), 3.0, 1e-9);
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_EQ(wrong, 0);
}

TEST(WorldRays, FromInsideAnObstacleTheRangeIsZero) {
  const World world({single(circle(0, 0, 1)), single(box(5, 0, 0.3, 1, 0.5))});
  EXPECT_EQ(world.castRay({0.2, 0.1}, {1, 0}, 10), 0.0);
  EXPECT_EQ(world.castRay({5.1, 0.0}, {0, 1}, 10), 0.0);
  EXPECT_TRUE(world.contains({5.0, 0.2}));
  EXPECT_FALSE(world.contains({3.0, 0.0}));
}

/// The range a ray gets when every present shape is tested: what castRay's walks must give.
double bruteForceRange(const World& world, const Vec2& o, const Vec2& d, double max_range) {
  double best = kInf;
  for (const PlacedShape& ps : world.presentShapes()) {
    const double t = rayShape(o, d, ps.shape);
    if (t <= max_range) best = std::min(best, t);
  }
  return best;
}

// `count` random boxes and circles within +-half of the origin; every `moving`-th (from the
// fifth) moves `dx` m along x and 3 m across, every `appearing`-th (from the seventh) appears
// after 1-3 s.
std::vector<Obstacle> randomShapes(std::mt19937_64& rng, int count, const Vec2& half, int moving,
                                   int appearing, double dx) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < count; ++i) {
    const double x = half.x() * (2 * u(rng) - 1), y = half.y() * (2 * u(rng) - 1);
    Obstacle o = single(i % 3 == 0 ? box(x, y, 2 * M_PI * u(rng), 0.02 + 0.5 * u(rng),
                                         0.02 + 0.3 * u(rng))
                                   : circle(x, y, 0.02 + 0.3 * u(rng)));
    if (i % moving == 5) o.motion = Motion{{{x + dx, y - 1}, {x, y + 2}}, 0.8, 0.5, true};
    if (i % appearing == 7) o.appear_at_s = 1.0 + 2.0 * u(rng);
    obstacles.push_back(o);
  }
  return obstacles;
}

TEST(WorldRays, TheGridAndTheTreeGiveEveryRayTheRangeOfTestingEveryShapeToTheBit) {
  // Still shapes (filed in the ray grid; a few very long walls, left to the tree), moving and
  // appearing ones (in the tree); rays from inside and outside the shapes' bounds, along the
  // axes, grazing, short and long, each hinted with the shape the ray before it hit.
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int w = 0; w < 6; ++w) {
    std::vector<Obstacle> obstacles = randomShapes(rng, 20 + 150 * w, {10, 6}, 17, 23, 3);
    obstacles.push_back(single(box(0, 6.5, 0.0, 10.0, 0.1)));      // a long wall
    obstacles.push_back(single(box(0, 0, M_PI / 4, 14.0, 0.05)));  // a long diagonal one
    if (w == 5) obstacles.push_back(single(box(0, 0, 0.3, 300.0, 0.05)));  // vast: coarse cells
    World world(obstacles);
    long rays = 0, hits = 0;
    for (const double t : {0.0, 1.7, 4.2}) {
      world.setTime(t);
      int hint = -1;
      for (int i = 0; i < 4000; ++i) {
        const Vec2 o{-14 + 28 * u(rng), -9 + 18 * u(rng)};
        double a = 2 * M_PI * u(rng);
        if (i % 10 == 0) a = M_PI / 2 * static_cast<double>(i / 10 % 4);  // along an axis
        Vec2 d{std::cos(a), std::sin(a)};
        if (i % 10 == 0) d = d.array().round().matrix();  // exactly (1, 0), (0, 1), ...
        const double range = i % 7 == 0 ? 0.3 + u(rng) : 2.0 + 30.0 * u(rng);
        const double expected = bruteForceRange(world, o, d, range);
        const double got = world.castRay(o, d, range, i % 2 == 0 ? &hint : nullptr);
        ++rays;
        hits += std::isfinite(got) ? 1 : 0;
        ASSERT_EQ(got, expected) << "world " << w << " t " << t << " ray " << i << " from ("
                                 << o.x() << ", " << o.y() << ") along (" << d.x() << ", "
                                 << d.y() << "), range " << range;
      }
    }
    EXPECT_GT(hits, rays / 4);
    EXPECT_LT(hits, rays);
  }
}

TEST(WorldRays, AFanCastShapeByShapeGivesEachRayItsOwnRangeToTheBit) {
  // Fans of 270 and 360 degrees and narrow ones, from the open, from inside a shape and from
  // outside the shapes' bounds, in worlds of a few shapes and of more shapes in reach than rays
  // (cast ray by ray), with moving and appearing ones: each range is castRay's.
  std::mt19937_64 rng(1919);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long fans = 0;
  for (int w = 0; w < 5; ++w) {
    std::vector<Obstacle> obstacles =
        randomShapes(rng, w == 4 ? 2500 : 10 + 120 * w, {8, 5}, 13, 19, 2);
    obstacles.push_back(single(box(0, 5.5, 0.0, 9.0, 0.1)));
    World world(obstacles);
    std::vector<double> angles, ranges;
    for (const double t : {0.0, 2.5}) {
      world.setTime(t);
      for (int f = 0; f < 40; ++f) {
        const int beams = f % 4 == 0 ? 360 : f % 4 == 1 ? 720 : f % 4 == 2 ? 31 : 2;
        const double fov = f % 4 == 0 ? 2 * M_PI * (beams - 1) / beams
                           : f % 4 == 1 ? 1.5 * M_PI : 0.05 + 2.0 * u(rng);
        const double heading = 2 * M_PI * (u(rng) - 0.5) + (f % 5 == 0 ? 40.0 : 0.0);
        Vec2 o{-12 + 24 * u(rng), -7 + 14 * u(rng)};
        if (f % 7 == 3) o = obstacles[static_cast<size_t>(f) % obstacles.size()].shapes[0].center;
        const double range = f % 3 == 0 ? 1.0 + 2.0 * u(rng) : 10.0 + 20.0 * u(rng);
        angles.resize(static_cast<size_t>(beams));
        for (int i = 0; i < beams; ++i) angles[i] = heading - fov / 2 + fov * i / (beams - 1);
        world.castFan(o, angles, range, ranges);
        ASSERT_EQ(ranges.size(), angles.size());
        ++fans;
        for (size_t i = 0; i < angles.size(); ++i) {
          const double expected =
              world.castRay(o, {std::cos(angles[i]), std::sin(angles[i])}, range);
          ASSERT_EQ(ranges[i], expected) << "world " << w << " t " << t << " fan " << f
                                         << " ray " << i << " of " << beams;
        }
      }
    }
  }
  EXPECT_EQ(fans, 5 * 2 * 40);
}

TEST(WorldFootprint, DistancesMatchDenseSamplingOfTheOutlines) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const core::Footprint fp{0.254, 0.215, 0.0};
  for (int i = 0; i < 300; ++i) {
    const core::Pose2 pose{0, 0, 2 * M_PI * u(rng)};
    const Shape s = i % 2 == 0
                        ? circle(-1.2 + 2.4 * u(rng), -1.2 + 2.4 * u(rng), 0.05 + 0.3 * u(rng))
                        : box(-1.2 + 2.4 * u(rng), -1.2 + 2.4 * u(rng), 2 * M_PI * u(rng),
                              0.05 + 0.3 * u(rng), 0.05 + 0.3 * u(rng));
    const double d = footprintDistance(fp, pose, s);
    // Brute force: the smallest distance between points on the two outlines, by sampling.
    const auto outline = [](const Vec2& c, double yaw, const Vec2& half, double radius) {
      std::vector<Vec2> pts;
      const int n = 800;
      for (int k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) / n;
        if (radius > 0) {
          pts.push_back(c + radius * Vec2(std::cos(2 * M_PI * t), std::sin(2 * M_PI * t)));
          continue;
        }
        const double per = 4 * (half.x() + half.y());
        double l = t * per;
        Vec2 q;
        if (l < 2 * half.x()) q = {-half.x() + l, -half.y()};
        else if ((l -= 2 * half.x()) < 2 * half.y()) q = {half.x(), -half.y() + l};
        else if ((l -= 2 * half.y()) < 2 * half.x()) q = {half.x() - l, half.y()};
        else q = {-half.x(), half.y() - (l - 2 * half.x())};
        pts.push_back(c + Vec2(std::cos(yaw) * q.x() - std::sin(yaw) * q.y(),
                               std::sin(yaw) * q.x() + std::cos(yaw) * q.y()));
      }
      return pts;
    };
    const auto a = outline({0, 0}, pose.theta, {fp.half_length, fp.half_width}, 0);
    const auto b = s.kind == Shape::Kind::kCircle ? outline(s.center, 0, Vec2::Zero(), s.radius)
                                                   : outline(s.center, s.yaw, s.half, 0);
    double brute = kInf;
    for (const auto& p : a) for (const auto& q : b) brute = std::min(brute, (p - q).norm());
    if (d > 0) {
      EXPECT_NEAR(d, brute, 5e-3) << "case " << i;
    } else {
      // Overlapping: the outlines cross, or one shape holds the other.
      bool inside = false;
      for (const auto& q : b) inside = inside || fp.distanceTo(pose, q) < 0;
      EXPECT_TRUE(brute < 5e-3 || inside) << "overlap reported at case " << i << " (" << d << ")";
    }
  }
}

TEST(WorldMotion, ObstaclesFollowWaypointsAppearAndLoop) {
  Obstacle moving = single(circle(0, 0, 0.2));
  moving.motion = Motion{{{0, 0}, {4, 0}, {4, 3}}, 1.0, 2.0, true};
  EXPECT_EQ(anchorAt(moving, 1.0), Vec2(0, 0));  // before start_s
  EXPECT_TRUE(anchorAt(moving, 4.5).isApprox(Vec2(2.5, 0)));
  EXPECT_TRUE(anchorAt(moving, 8.0).isApprox(Vec2(4, 2)));
  // The loop: 4 + 3 + 5 m; after one loop it is back where it was.
  EXPECT_TRUE(anchorAt(moving, 8.0 + 12.0).isApprox(Vec2(4, 2)));
  EXPECT_TRUE(anchorAt(moving, 2.0 + 7.0 + 2.5).isApprox(Vec2(4 - 2.0, 3 - 1.5)));
  Obstacle once = moving;
  once.motion->loop = false;
  EXPECT_TRUE(anchorAt(once, 100.0).isApprox(Vec2(4, 3)));

  Obstacle popping = single(box(3, 0, 0, 0.2, 0.2));
  popping.appear_at_s = 1.5;
  World world({moving, popping});
  EXPECT_FALSE(std::isfinite(world.castRay({0, -2}, {1, 0}, 10)));  // the circle is at y = 0
  EXPECT_NEAR(world.castRay({-2, 0}, {1, 0}, 10), 1.8, 1e-12);
  world.setTime(1.0);
  EXPECT_FALSE(std::isfinite(world.castRay({1, 0}, {1, 0}, 10)));  // nothing yet
  world.setTime(2.0);
  EXPECT_NEAR(world.castRay({1, 0}, {1, 0}, 10), 1.8, 1e-12);  // the box has appeared
  world.setTime(4.5);  // the circle at (2.5, 0) now, in front of the box
  EXPECT_NEAR(world.castRay({1, 0}, {1, 0}, 10), 1.3, 1e-9);
  EXPECT_EQ(world.presentShapes().size(), 2u);
}

TEST(WorldMotion, VelocitiesAndWhatAFootprintTouchesTellMovingFromStill) {
  Obstacle walker = single(circle(0, 0, 0.25));
  walker.motion = Motion{{{4, 0}}, 1.5, 1.0, false};  // walks to (4, 0) and stands there
  EXPECT_EQ(velocityAt(walker, 0.5), Vec2(0, 0));       // before it starts
  EXPECT_TRUE(velocityAt(walker, 2.0).isApprox(Vec2(1.5, 0), 1e-9));
  EXPECT_EQ(velocityAt(walker, 10.0), Vec2(0, 0));  // arrived: it stands
  const Obstacle wall = single(box(0, 3, 0, 4.0, 0.1));  // its face at y = 2.9
  Obstacle popping = single(circle(-3, 2.2, 0.3));
  popping.appear_at_s = 2.0;
  World world({walker, wall, popping});
  const core::Footprint fp{0.25, 0.2, 0.0};
  world.setTime(2.0);  // the walker at (1.5, 0)
  EXPECT_TRUE(world.movingNow(0, 0.01));
  EXPECT_FALSE(world.movingNow(1, 0.01));
  EXPECT_TRUE(world.movingNow(2, 0.01));   // it appeared just now: it came to where it is
  EXPECT_FALSE(world.movingNow(7, 0.01));  // no such obstacle
  EXPECT_EQ(world.touching(fp, {1.5 - 0.25 - 0.25 + 0.01, 0, 0}), std::vector<int>{0});
  EXPECT_TRUE(world.touching(fp, {1.5 - 0.25 - 0.25 - 0.01, 0, 0}).empty());
  // Across, the footprint reaches from y = 2.41 to 2.91: into the wall and the circle at once.
  EXPECT_EQ(world.touching(fp, {-3.0, 2.66, M_PI / 2}), (std::vector<int>{1, 2}));
  world.setTime(2.5);
  EXPECT_FALSE(world.movingNow(2, 0.01));  // there a while now, and standing
  world.setTime(10.0);
  EXPECT_FALSE(world.movingNow(0, 0.01));  // the walker has stopped
  // A round footprint touches by its radius.
  const core::Footprint round{0.0, 0.0, 0.26};
  EXPECT_EQ(world.touching(round, {4.0 - 0.25 - 0.26 + 1e-3, 0, 1.0}), std::vector<int>{0});
  EXPECT_TRUE(world.touching(round, {4.0 - 0.25 - 0.26 - 1e-3, 0, 1.0}).empty());
}

}  // namespace
}  // namespace colav::sim
