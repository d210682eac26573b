#pragma once

#include "colav/sim/scenario.hpp"

namespace colav::sim::test {

/// A circle of radius r at (x, y).
inline Shape circle(double x, double y, double r) {
  Shape s;
  s.kind = Shape::Kind::kCircle;
  s.center = {x, y};
  s.radius = r;
  return s;
}

/// A box of half extents (hx, hy) at (x, y), turned by yaw.
inline Shape box(double x, double y, double yaw, double hx, double hy) {
  Shape s;
  s.kind = Shape::Kind::kBox;
  s.center = {x, y};
  s.yaw = yaw;
  s.half = {hx, hy};
  return s;
}

/// An obstacle of one shape, anchored at its centre.
inline Obstacle single(const Shape& s) {
  Obstacle o;
  o.shapes = {s};
  o.anchor = s.center;
  return o;
}

}  // namespace colav::sim::test
