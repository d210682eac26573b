#include "colav/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace colav::core {

std::optional<double> rayCircle(const Vec2& origin, const Vec2& dir, const Vec2& center,
                                double radius) {
  const Vec2 oc = origin - center;
  const double c = oc.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;
  const double b = oc.dot(dir);
  if (b >= 0.0) return std::nullopt;  // moving away from a circle we are outside of
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  // c / (-b + sqrt(disc)) is the near root without the cancellation of -b - sqrt(disc).
  return c / (-b + std::sqrt(disc));
}

std::optional<double> raySegment(const Vec2& origin, const Vec2& dir, const Vec2& a,
                                 const Vec2& b) {
  const Vec2 e = b - a;
  const double denom = dir.x() * e.y() - dir.y() * e.x();
  const Vec2 ao = a - origin;
  if (std::abs(denom) < 1e-15) return std::nullopt;  // parallel: a grazing ray touches no area
  const double t = (ao.x() * e.y() - ao.y() * e.x()) / denom;
  const double u = (ao.x() * dir.y() - ao.y() * dir.x()) / denom;
  if (t < 0.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

std::optional<double> rayBox(const Vec2& origin, const Vec2& dir, const Vec2& center, double yaw,
                             const Vec2& half) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec2 d = origin - center;
  const Vec2 o{c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  const Vec2 r{c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y()};
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 2; ++i) {
    if (std::abs(r[i]) < 1e-15) {
      if (o[i] < -half[i] || o[i] > half[i]) return std::nullopt;
      continue;
    }
    double t1 = (-half[i] - o[i]) / r[i];
    double t2 = (half[i] - o[i]) / r[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return std::nullopt;
  }
  if (t_far < 0.0) return std::nullopt;
  return std::max(t_near, 0.0);
}

double Footprint::circumradius() const {
  return isCircle() ? radius : std::hypot(half_length, half_width);
}

double Footprint::distanceTo(const Pose2& pose, const Vec2& point) const {
  const double dx = point.x() - pose.x, dy = point.y() - pose.y;
  if (isCircle()) return std::hypot(dx, dy) - radius;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double u = std::abs(c * dx + s * dy) - half_length;
  const double w = std::abs(-s * dx + c * dy) - half_width;
  if (u <= 0.0 && w <= 0.0) return std::max(u, w);
  return std::hypot(std::max(u, 0.0), std::max(w, 0.0));
}

Pose2 integrate(const Pose2& start, const Velocity& vel, double t) {
  const double dth = vel.omega * t;
  const double c = std::cos(start.theta), s = std::sin(start.theta);
  double fx, fy;  // displacement in the start frame
  if (std::abs(dth) < 1e-9) {
    fx = vel.v * t - 0.5 * vel.vy * vel.omega * t * t;
    fy = vel.vy * t + 0.5 * vel.v * vel.omega * t * t;
  } else {
    const double sd = std::sin(dth), cd = 1.0 - std::cos(dth);
    fx = (vel.v * sd - vel.vy * cd) / vel.omega;
    fy = (vel.v * cd + vel.vy * sd) / vel.omega;
  }
  return {start.x + c * fx - s * fy, start.y + s * fx + c * fy, wrapAngle(start.theta + dth)};
}

}  // namespace colav::core
