#include "colav/sim/world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <LinearMath/btAabbUtil2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>
#include <utility>

namespace colav::sim {
namespace {

using core::Vec2;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Bullet stores the tree in single precision: every box is grown by this much so that no
// rounding can leave a grazing ray or a touching footprint out of the candidates. The exact
// geometry decides afterwards.
constexpr double kAabbPad = 1e-3;

std::array<Vec2, 4> boxCorners(const Vec2& center, double yaw, const Vec2& half) {
  const Vec2 ax{std::cos(yaw), std::sin(yaw)};
  const Vec2 ay{-ax.y(), ax.x()};
  const Vec2 u = ax * half.x(), w = ay * half.y();
  return {center + u + w, center - u + w, center - u - w, center + u - w};
}

/// Axis-aligned bounds of a shape, padded.
btDbvtVolume volumeOf(const Shape& s) {
  double ex = s.radius, ey = s.radius;
  if (s.kind == Shape::Kind::kBox) {
    const double c = std::abs(std::cos(s.yaw)), sn = std::abs(std::sin(s.yaw));
    ex = c * s.half.x() + sn * s.half.y();
    ey = sn * s.half.x() + c * s.half.y();
  }
  ex += kAabbPad + 1e-6 * std::abs(s.center.x());
  ey += kAabbPad + 1e-6 * std::abs(s.center.y());
  const btVector3 lo(static_cast<btScalar>(s.center.x() - ex),
                     static_cast<btScalar>(s.center.y() - ey), -1);
  const btVector3 hi(static_cast<btScalar>(s.center.x() + ex),
                     static_cast<btScalar>(s.center.y() + ey), 1);
  return btDbvtVolume::FromMM(lo, hi);
}

/// Signed distance between two boxes: the separation of their outlines when apart, minus the
/// smallest overlap along the four axes when they overlap.
double boxBoxDistance(const Vec2& ca, double yawa, const Vec2& ha, const Vec2& cb, double yawb,
                      const Vec2& hb) {
  const auto pa = boxCorners(ca, yawa, ha);
  const auto pb = boxCorners(cb, yawb, hb);
  const std::array<Vec2, 4> axes{Vec2{std::cos(yawa), std::sin(yawa)},
                                 Vec2{-std::sin(yawa), std::cos(yawa)},
                                 Vec2{std::cos(yawb), std::sin(yawb)},
                                 Vec2{-std::sin(yawb), std::cos(yawb)}};
  double max_gap = -kInf;
  for (const Vec2& axis : axes) {
    double a_lo = kInf, a_hi = -kInf, b_lo = kInf, b_hi = -kInf;
    for (const Vec2& p : pa) {
      const double d = p.dot(axis);
      a_lo = std::min(a_lo, d);
      a_hi = std::max(a_hi, d);
    }
    for (const Vec2& p : pb) {
      const double d = p.dot(axis);
      b_lo = std::min(b_lo, d);
      b_hi = std::max(b_hi, d);
    }
    max_gap = std::max(max_gap, std::max(b_lo - a_hi, a_lo - b_hi));
  }
  if (max_gap <= 0.0) return max_gap;
  // Apart: the closest points are a corner of one box and an edge of the other.
  const core::Footprint fa{ha.x(), ha.y(), 0.0}, fb{hb.x(), hb.y(), 0.0};
  const core::Pose2 posea{ca.x(), ca.y(), yawa}, poseb{cb.x(), cb.y(), yawb};
  double best = kInf;
  for (const Vec2& p : pa) best = std::min(best, fb.distanceTo(poseb, p));
  for (const Vec2& p : pb) best = std::min(best, fa.distanceTo(posea, p));
  return best;
}

}  // namespace

double rayShape(const Vec2& origin, const Vec2& dir, const Shape& shape) {
  const auto t = shape.kind == Shape::Kind::kCircle
                     ? core::rayCircle(origin, dir, shape.center, shape.radius)
                     : core::rayBox(origin, dir, shape.center, shape.yaw, shape.half);
  return t ? *t : kInf;
}

double footprintDistance(const core::Footprint& fp, const core::Pose2& pose, const Shape& shape) {
  if (shape.kind == Shape::Kind::kCircle) {
    return fp.distanceTo(pose, shape.center) - shape.radius;
  }
  if (fp.isCircle()) {
    const core::Footprint box{shape.half.x(), shape.half.y(), 0.0};
    return box.distanceTo({shape.center.x(), shape.center.y(), shape.yaw}, pose.position()) -
           fp.radius;
  }
  return boxBoxDistance(pose.position(), pose.theta, {fp.half_length, fp.half_width},
                        shape.center, shape.yaw, shape.half);
}

Vec2 anchorAt(const Obstacle& obstacle, double t_s) {
  if (!obstacle.motion || obstacle.motion->waypoints.empty() || t_s <= obstacle.motion->start_s ||
      obstacle.motion->speed_mps <= 0.0) {
    return obstacle.anchor;
  }
  const Motion& m = *obstacle.motion;
  double left = m.speed_mps * (t_s - m.start_s);
  Vec2 at = obstacle.anchor;
  // The first leg runs from the rest position to the first way-point; the loop, if any, then
  // runs through the way-points and back to the first.
  const auto walk = [&](const Vec2& to) {
    const double len = (to - at).norm();
    if (left <= len) {
      if (len > 0.0) at += (to - at) * (left / len);
      left = -1.0;
      return false;
    }
    left -= len;
    at = to;
    return true;
  };
  for (const Vec2& wp : m.waypoints) {
    if (!walk(wp)) return at;
  }
  if (!m.loop || m.waypoints.size() < 2) return at;
  double loop_len = 0.0;
  for (size_t i = 0; i < m.waypoints.size(); ++i) {
    loop_len += (m.waypoints[(i + 1) % m.waypoints.size()] - m.waypoints[i]).norm();
  }
  if (loop_len <= 0.0) return at;
  left = std::fmod(left, loop_len);
  for (const Vec2& wp : m.waypoints) {  // from the last way-point back to the first, and on
    if (!walk(wp)) return at;
  }
  return at;
}

Vec2 velocityAt(const Obstacle& obstacle, double t_s) {
  if (!obstacle.motion || obstacle.motion->speed_mps <= 0.0 || t_s <= obstacle.motion->start_s) {
    return Vec2::Zero();
  }
  // The path is straight legs at one speed: the difference over a millisecond is the velocity
  // exactly, but within a millisecond after a way-point (then it is the mean over the turn).
  constexpr double kDt = 1e-3;
  return (anchorAt(obstacle, t_s) - anchorAt(obstacle, t_s - kDt)) / kDt;
}

struct World::Impl {
  std::vector<Obstacle> obstacles;
  struct Item {
    Shape placed;  // where it is now
    int obstacle = 0;
    int shape = 0;
    btDbvtNode* leaf = nullptr;  // null while absent
  };
  std::vector<Item> items;
  btDbvt tree;
  double time = 0.0;
  mutable btAlignedObjectArray<const btDbvtNode*> stack;

  void place(double t) {
    time = t;
    std::vector<size_t> appearing;
    for (size_t i = 0; i < items.size(); ++i) {
      Item& it = items[i];
      const Obstacle& ob = obstacles[it.obstacle];
      const bool present = !ob.appear_at_s || *ob.appear_at_s <= t;
      const Shape& rest = ob.shapes[it.shape];
      const bool moves = ob.motion.has_value();
      if (moves) it.placed.center = rest.center + (anchorAt(ob, t) - ob.anchor);
      if (present && it.leaf == nullptr) {
        appearing.push_back(i);
      } else if (!present && it.leaf != nullptr) {
        tree.remove(it.leaf);
        it.leaf = nullptr;
      } else if (present && moves) {
        btDbvtVolume v = volumeOf(it.placed);
        tree.update(it.leaf, v);
      }
    }
    // Bullet inserts a leaf beside the nearest one: in file order, the boxes of a long wall or a
    // map's rows make a chain as deep as they are many, and building it quadratic (a wall of
    // 50,000 points took 92 s). In a shuffled order the tree stays about log n deep; the order
    // (a fixed seed) changes only the tree's shape, never what a ray or footprint finds.
    if (appearing.empty()) return;
    std::mt19937 shuffle_rng(12345);
    std::shuffle(appearing.begin(), appearing.end(), shuffle_rng);
    for (const size_t i : appearing) {
      items[i].leaf = tree.insert(volumeOf(items[i].placed), reinterpret_cast<void*>(i));
    }
  }

  template <class F>
  void overlapping(const Vec2& lo, const Vec2& hi, F&& f) const {
    struct Collector : btDbvt::ICollide {
      const Impl* self;
      F* fn;
      void Process(const btDbvtNode* leaf) override {
        (*fn)(self->items[reinterpret_cast<size_t>(leaf->data)]);
      }
    } collector;
    collector.self = this;
    collector.fn = &f;
    const btVector3 blo(static_cast<btScalar>(lo.x()), static_cast<btScalar>(lo.y()), -1);
    const btVector3 bhi(static_cast<btScalar>(hi.x()), static_cast<btScalar>(hi.y()), 1);
    tree.collideTV(tree.m_root, btDbvtVolume::FromMM(blo, bhi), collector);
  }
};

World::World(std::vector<Obstacle> obstacles) : impl_(std::make_unique<Impl>()) {
  impl_->obstacles = std::move(obstacles);
  for (size_t o = 0; o < impl_->obstacles.size(); ++o) {
    const auto& shapes = impl_->obstacles[o].shapes;
    for (size_t s = 0; s < shapes.size(); ++s) {
      impl_->items.push_back({shapes[s], static_cast<int>(o), static_cast<int>(s), nullptr});
    }
  }
  impl_->stack.resize(128);
  impl_->place(0.0);
  // Built one insertion at a time the tree is lopsided; rebuilt top-down it is balanced, which
  // halves the boxes a ray opens. Obstacles that move or appear later join it incrementally.
  // Top-down down to groups of 8 leaves: Bullet joins a group bottom-up in cubic time (groups
  // of its default 128 took seconds for a map of a million boxes).
  impl_->tree.optimizeTopDown(8);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::setTime(double t_s) { impl_->place(t_s); }
double World::time() const { return impl_->time; }
const std::vector<Obstacle>& World::obstacles() const { return impl_->obstacles; }

double World::castRay(const Vec2& origin, const Vec2& dir, double max_range, int* hint) const {
  const Impl& w = *impl_;
  if (w.tree.m_root == nullptr) return kInf;
  double best = max_range;
  bool hit = false;
  int best_item = -1;
  // Neighbouring beams mostly hit the same shape: trying it first shortens the ray at once,
  // and the traversal then opens only the boxes in front of that hit.
  if (hint != nullptr && *hint >= 0 && static_cast<size_t>(*hint) < w.items.size() &&
      w.items[static_cast<size_t>(*hint)].leaf != nullptr) {
    const double t = rayShape(origin, dir, w.items[static_cast<size_t>(*hint)].placed);
    if (t <= best) {
      best = t;
      hit = true;
      best_item = *hint;
    }
  }
  // Bullet's tree traversal with a ray that shortens at every exact hit, so that boxes beyond the
  // nearest hit are never opened (btDbvt::rayTest keeps the full length).
  const btVector3 from(static_cast<btScalar>(origin.x()), static_cast<btScalar>(origin.y()), 0);
  btVector3 inv;
  for (int i = 0; i < 2; ++i) {
    const double d = dir[i];
    inv[i] = d == 0.0 ? btScalar(BT_LARGE_FLOAT) : static_cast<btScalar>(1.0 / d);
  }
  inv[2] = btScalar(BT_LARGE_FLOAT);
  unsigned int signs[3] = {inv[0] < 0, inv[1] < 0, 0};
  auto& stack = w.stack;
  int depth = 1;
  stack[0] = w.tree.m_root;
  btVector3 bounds[2];
  while (depth > 0) {
    const btDbvtNode* node = stack[--depth];
    bounds[0] = node->volume.Mins();
    bounds[1] = node->volume.Maxs();
    btScalar tmin = 1;
    // Slack for the single-precision slab test; the exact test below decides.
    const auto lambda_max = static_cast<btScalar>(best + kAabbPad);
    if (!btRayAabb2(from, inv, signs, bounds, tmin, 0, lambda_max)) continue;
    if (node->isinternal()) {
      if (depth + 2 > stack.size()) stack.resize(stack.size() * 2);
      // (Opening the nearer child first was measured slower: the hint already gives a short ray.)
      stack[depth++] = node->childs[0];
      stack[depth++] = node->childs[1];
    } else {
      const auto item = reinterpret_cast<size_t>(node->data);
      const double t = rayShape(origin, dir, w.items[item].placed);
      if (t <= best) {
        best = t;
        hit = true;
        best_item = static_cast<int>(item);
      }
    }
  }
  if (hint != nullptr) *hint = best_item;
  return hit ? best : kInf;
}

double World::clearance(const core::Footprint& fp, const core::Pose2& pose, double within) const {
  const double reach = fp.circumradius() + within;
  double best = kInf;
  impl_->overlapping(pose.position() - Vec2(reach, reach), pose.position() + Vec2(reach, reach),
                     [&](const Impl::Item& it) {
                       const double d = footprintDistance(fp, pose, it.placed);
                       if (d <= within) best = std::min(best, d);
                     });
  return best;
}

std::vector<int> World::touching(const core::Footprint& fp, const core::Pose2& pose) const {
  std::vector<int> out;
  const double reach = fp.circumradius();
  impl_->overlapping(pose.position() - Vec2(reach, reach), pose.position() + Vec2(reach, reach),
                     [&](const Impl::Item& it) {
                       if (footprintDistance(fp, pose, it.placed) <= 0.0) {
                         out.push_back(it.obstacle);
                       }
                     });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool World::movingNow(int index, double since_s) const {
  if (index < 0 || static_cast<size_t>(index) >= impl_->obstacles.size()) return false;
  const Obstacle& ob = impl_->obstacles[static_cast<size_t>(index)];
  const double t = impl_->time;
  if (ob.appear_at_s && *ob.appear_at_s <= t && t - *ob.appear_at_s <= since_s) return true;
  // Faster than a millimetre a second is moving (a stopped motion's rounding is far below).
  return velocityAt(ob, t).norm() > 1e-3;
}

bool World::contains(const Vec2& point) const {
  bool inside = false;
  impl_->overlapping(point, point, [&](const Impl::Item& it) {
    const Shape& s = it.placed;
    if (s.kind == Shape::Kind::kCircle) {
      inside = inside || (point - s.center).norm() <= s.radius;
    } else {
      const core::Footprint box{s.half.x(), s.half.y(), 0.0};
      inside = inside || box.distanceTo({s.center.x(), s.center.y(), s.yaw}, point) <= 0.0;
    }
  });
  return inside;
}

std::vector<PlacedShape> World::presentShapes() const {
  std::vector<PlacedShape> out;
  for (const auto& it : impl_->items) {
    if (it.leaf != nullptr) out.push_back({it.placed, it.obstacle});
  }
  return out;
}

}  // namespace colav::sim
