#include "colav/core/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace colav::core {
namespace {

TEST(Geometry, RayCircle) {
  const Vec2 o{0, 0}, x{1, 0};
  EXPECT_NEAR(*rayCircle(o, x, {5, 0}, 1.0), 4.0, 1e-12);
  EXPECT_NEAR(*rayCircle(o, x, {5, 1}, 1.0), 5.0, 1e-6);  // tangent
  EXPECT_FALSE(rayCircle(o, x, {5, 1.001}, 1.0).has_value());
  EXPECT_FALSE(rayCircle(o, x, {-5, 0}, 1.0).has_value());  // behind
  EXPECT_EQ(*rayCircle(o, x, {0.5, 0}, 1.0), 0.0);           // inside
}

TEST(Geometry, RayBoxAndSegment) {
  const Vec2 o{0, 0}, x{1, 0};
  EXPECT_NEAR(*rayBox(o, x, {3, 0}, 0.0, {1, 0.5}), 2.0, 1e-12);
  // A unit square turned by 45 degrees shows its corner at 3 - sqrt(2)/2.
  EXPECT_NEAR(*rayBox(o, x, {3, 0}, M_PI / 4, {0.5, 0.5}), 3 - std::sqrt(0.5), 1e-12);
  EXPECT_FALSE(rayBox(o, x, {3, 0.6}, 0.0, {1, 0.5}).has_value());
  EXPECT_NEAR(*raySegment(o, x, {2, -1}, {2, 1}), 2.0, 1e-12);
  EXPECT_FALSE(raySegment(o, x, {2, 0.5}, {2, 1}).has_value());
}

TEST(Geometry, FootprintDistance) {
  Footprint rect;
  rect.half_length = 0.25;
  rect.half_width = 0.2;
  EXPECT_NEAR(rect.distanceTo({0, 0, 0}, {1, 0}), 0.75, 1e-12);
  EXPECT_NEAR(rect.distanceTo({0, 0, M_PI / 2}, {1, 0}), 0.8, 1e-12);
  EXPECT_NEAR(rect.distanceTo({0, 0, 0}, {0.25 + 0.3, 0.2 + 0.4}), 0.5, 1e-12);  // off a corner
  EXPECT_LT(rect.distanceTo({0, 0, 0}, {0.1, 0.0}), 0.0);
  EXPECT_NEAR(rect.circumradius(), std::hypot(0.25, 0.2), 1e-12);
  Footprint disk;
  disk.radius = 0.3;
  EXPECT_NEAR(disk.distanceTo({1, 1, 2}, {2, 1}), 0.7, 1e-12);
}

TEST(Geometry, IntegrateArcs) {
  const Pose2 s = integrate({0, 0, 0}, {1, 0, 0}, 2.0);
  EXPECT_NEAR(s.x, 2.0, 1e-12);
  const Pose2 half = integrate({0, 0, 0}, {1, 0, 1}, M_PI);  // half a unit circle
  EXPECT_NEAR(half.x, 0.0, 1e-9);
  EXPECT_NEAR(half.y, 2.0, 1e-9);
  EXPECT_NEAR(std::abs(half.theta), M_PI, 1e-9);
  const Pose2 side = integrate({1, 1, M_PI / 2}, {0, 0.5, 0}, 2.0);  // omni, sideways
  EXPECT_NEAR(side.x, 0.0, 1e-12);
  EXPECT_NEAR(side.y, 1.0, 1e-12);
}

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5 + 4 * M_PI), 0.5, 1e-12);
}

TEST(Geometry, WrapAngleIsTheSameDoubleAsTheRemainderEverywhere) {
  // An angle inside (-pi, pi) comes back as it is, without the remainder: the same double as
  // the remainder gives, on both sides of every boundary and far beyond.
  auto byRemainder = [](double a) {
    if (!std::isfinite(a)) return a;
    a = std::remainder(a, 2.0 * M_PI);
    if (a <= -M_PI) a += 2.0 * M_PI;
    return a;
  };
  std::vector<double> angles{0.0, -0.0, 1e-300, -1e-300, 0.5, -2.0, 1e6, -1e6, 1e300};
  for (const double edge : {M_PI, -M_PI, 2 * M_PI, -2 * M_PI, 3 * M_PI, -3 * M_PI}) {
    double a = edge;
    for (int k = 0; k < 4; ++k) a = std::nextafter(a, -INFINITY);
    for (int k = 0; k < 9; ++k, a = std::nextafter(a, INFINITY)) angles.push_back(a);
  }
  for (int k = -20000; k <= 20000; ++k) angles.push_back(k * 1e-3 * M_PI);
  for (const double a : angles) {
    const double got = wrapAngle(a), want = byRemainder(a);
    EXPECT_EQ(std::signbit(got), std::signbit(want)) << a;
    EXPECT_EQ(got, want) << std::hexfloat << a;
  }
  EXPECT_TRUE(std::isnan(wrapAngle(std::nan(""))));
  EXPECT_EQ(wrapAngle(INFINITY), INFINITY);
}

}  // namespace
}  // namespace colav::core
