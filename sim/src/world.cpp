#include "colav/sim/world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <LinearMath/btAabbUtil2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>
#include <utility>

#include "colav/core/fast_atan2.hpp"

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

/// Whether `s`, grown by `pad`, may overlap the rectangle [lo, hi]: exact for circles, and for
/// boxes the separating-axis test on the box's two axes (the rectangle's axes are the caller's
/// range of cells).
bool mayOverlapCell(const Shape& s, const Vec2& lo, const Vec2& hi, double pad) {
  const Vec2 mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  if (s.kind == Shape::Kind::kCircle) {
    const Vec2 nearest = s.center.cwiseMax(lo).cwiseMin(hi);
    return (nearest - s.center).norm() <= s.radius + pad;
  }
  const Vec2 ax{std::cos(s.yaw), std::sin(s.yaw)};
  const Vec2 ay{-ax.y(), ax.x()};
  const Vec2 off = mid - s.center;
  const double rx = half.x() * std::abs(ax.x()) + half.y() * std::abs(ax.y());
  const double ry = half.x() * std::abs(ay.x()) + half.y() * std::abs(ay.y());
  return std::abs(off.dot(ax)) <= s.half.x() + pad + rx &&
         std::abs(off.dot(ay)) <= s.half.y() + pad + ry;
}

/// Axis-aligned bounds of a shape in double precision, grown by `pad`.
std::pair<Vec2, Vec2> boundsOf(const Shape& s, double pad) {
  double ex = s.radius, ey = s.radius;
  if (s.kind == Shape::Kind::kBox) {
    const double c = std::abs(std::cos(s.yaw)), sn = std::abs(std::sin(s.yaw));
    ex = c * s.half.x() + sn * s.half.y();
    ey = sn * s.half.x() + c * s.half.y();
  }
  const Vec2 e{ex + pad, ey + pad};
  return {s.center - e, s.center + e};
}

/// The shapes that never move nor appear, filed by the cells of a uniform grid they may
/// overlap: a ray walks the cells it crosses in order (Amanatides and Woo's traversal) and
/// stops at the first cell that ends beyond its nearest hit, opening only the shapes on its way.
/// Every shape is filed with a margin of kCellPad, so no rounding of the walk can pass a cell
/// that holds a nearer hit; the exact ray tests decide, so a ray's range is the same as a test
/// of every shape would give, to the bit.
struct RayGrid {
  static constexpr double kCellPad = 1e-3;
  /// About this many cells per shape (measured on BARN's fields: finer costs more cells per
  /// ray, coarser more shapes per cell).
  static constexpr double kCellsPerShape = 2.0;
  static constexpr double kMostTypicalShapesPerCell = 8.0;
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 22;
  /// A shape filed in more cells than this (a long wall across a fine grid) is left to the
  /// tree, so that the grid's index stays about as large as its cells.
  static constexpr std::int64_t kMaxCellsPerShape = 4096;

  Vec2 origin = Vec2::Zero();
  double cell = 1.0, inv_cell = 1.0;
  int nx = 0, ny = 0;
  std::vector<std::uint32_t> first;  // cell c's shapes are shapes[first[c] .. first[c + 1])
  std::vector<std::uint32_t> shapes;  // item indices

  [[nodiscard]] bool empty() const { return nx == 0; }

  template <class Visit>
  void forEachCell(const Shape& s, Visit&& visit) const {
    const auto [lo, hi] = boundsOf(s, kCellPad);
    const int x0 = std::clamp(static_cast<int>(std::floor((lo.x() - origin.x()) * inv_cell)), 0,
                              nx - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((hi.x() - origin.x()) * inv_cell)), 0,
                              nx - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((lo.y() - origin.y()) * inv_cell)), 0,
                              ny - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((hi.y() - origin.y()) * inv_cell)), 0,
                              ny - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2 clo = origin + cell * Vec2(x, y);
        if (mayOverlapCell(s, clo, clo + Vec2(cell, cell), kCellPad)) {
          visit(static_cast<size_t>(y) * static_cast<size_t>(nx) + static_cast<size_t>(x));
        }
      }
    }
  }

  /// Files the shapes `placed[i]` for i in `candidates`; returns those it did not take.
  std::vector<size_t> build(const std::vector<const Shape*>& placed,
                            const std::vector<size_t>& candidates) {
    if (candidates.empty()) return {};
    Vec2 lo = Vec2::Constant(kInf), hi = Vec2::Constant(-kInf);
    for (const size_t i : candidates) {
      const auto [a, b] = boundsOf(*placed[i], kCellPad);
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(b);
    }
    const Vec2 size = hi - lo;
    const double area = std::max(size.x() * size.y(), 1e-12);
    cell = std::sqrt(area / (kCellsPerShape * static_cast<double>(candidates.size())));
    // No coarser than a few typical shapes: one vast shape (a floor, a wall round a map) among
    // small ones must not make cells that hold all the others.
    std::vector<double> extents;
    extents.reserve(candidates.size());
    for (const size_t i : candidates) {
      const auto [a, b] = boundsOf(*placed[i], kCellPad);
      extents.push_back((b - a).maxCoeff());
    }
    const auto middle = extents.begin() + static_cast<std::ptrdiff_t>(extents.size() / 2);
    std::nth_element(extents.begin(), middle, extents.end());
    cell = std::min(cell, kMostTypicalShapesPerCell * *middle);
    cell = std::max({cell, size.x() / 65536.0, size.y() / 65536.0, 1e-6});
    const auto cellsAlong = [&](double extent) {
      return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent / cell)));
    };
    while (cellsAlong(size.x()) * cellsAlong(size.y()) > kMaxCells) cell *= 1.25;
    origin = lo;
    inv_cell = 1.0 / cell;
    nx = static_cast<int>(cellsAlong(size.x()));
    ny = static_cast<int>(cellsAlong(size.y()));
    const size_t cells = static_cast<size_t>(nx) * static_cast<size_t>(ny);
    // Counted, then filed (compressed rows): one array for all cells.
    std::vector<std::uint32_t> count(cells + 1, 0);
    std::vector<size_t> taken, left;
    for (const size_t i : candidates) {
      std::int64_t n = 0;
      forEachCell(*placed[i], [&](size_t) { ++n; });
      if (n > kMaxCellsPerShape) {
        left.push_back(i);
        continue;
      }
      taken.push_back(i);
      forEachCell(*placed[i], [&](size_t c) { ++count[c + 1]; });
    }
    for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    first = count;
    shapes.resize(count[cells]);
    for (const size_t i : taken) {
      forEachCell(*placed[i],
                  [&](size_t c) { shapes[count[c]++] = static_cast<std::uint32_t>(i); });
    }
    if (taken.empty()) *this = RayGrid{};
    return left;
  }
};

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
    btDbvtNode* leaf = nullptr;      // in `tree`; null while absent
    btDbvtNode* ray_leaf = nullptr;  // in `ray_tree`; null while absent or in the grid
    bool in_grid = false;
  };
  std::vector<Item> items;
  btDbvt tree;  // every present shape: what a footprint or a point meets
  // Rays: the shapes that never move nor appear are in the grid, the others in ray_tree.
  RayGrid grid;
  btDbvt ray_tree;
  std::vector<size_t> changing;  // the items that move or appear: the only ones place() moves
  double time = 0.0;
  mutable btAlignedObjectArray<const btDbvtNode*> stack;
  mutable std::vector<std::uint32_t> tested;  // per item: the last ray that tested it
  // castFan's scratch: the rays' directions, the nearest hit so far and whether there is one,
  // and the shapes in reach with the least distance at which a ray can meet each.
  mutable std::vector<Vec2> fan_dirs;
  mutable std::vector<double> fan_angles;  // the angles fan_dirs, fan_spacing, fan_even are of
  mutable double fan_spacing = 0.0;
  mutable bool fan_even = false;
  mutable std::vector<double> fan_best;
  mutable std::vector<char> fan_hit;
  mutable std::vector<std::pair<double, size_t>> fan_shapes;
  mutable std::uint32_t ray = 0;

  void place(double t, bool all = false) {
    time = t;
    std::vector<size_t> appearing;
    const size_t n = all ? items.size() : changing.size();
    for (size_t k = 0; k < n; ++k) {
      const size_t i = all ? k : changing[k];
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
        if (it.ray_leaf != nullptr) ray_tree.remove(it.ray_leaf);
        it.ray_leaf = nullptr;
      } else if (present && moves) {
        btDbvtVolume v = volumeOf(it.placed);
        tree.update(it.leaf, v);
        if (it.ray_leaf != nullptr) {
          v = volumeOf(it.placed);
          ray_tree.update(it.ray_leaf, v);
        }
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
      Item& it = items[i];
      it.leaf = tree.insert(volumeOf(it.placed), reinterpret_cast<void*>(i));
      if (!it.in_grid) {
        it.ray_leaf = ray_tree.insert(volumeOf(it.placed), reinterpret_cast<void*>(i));
      }
    }
  }

  /// Walks the grid's cells along the ray from `origin` in the unit direction `dir`, in order,
  /// calling `test(item)` once for each shape filed in them, until a cell ends beyond `best`
  /// (which the tests shorten) or the ray leaves the grid.
  template <class Test>
  void walkGrid(const Vec2& o, const Vec2& d, const double& best, Test&& test) const {
    const RayGrid& g = grid;
    // The part of the ray within the grid's bounds (slabs; a direction along an axis never
    // leaves its slab).
    // (The walk's own distances need not be exact: the filing margin covers their rounding.)
    const Vec2 inv{d.x() == 0.0 ? kInf : 1.0 / d.x(), d.y() == 0.0 ? kInf : 1.0 / d.y()};
    double t_in = 0.0, t_out = best;
    for (int a = 0; a < 2; ++a) {
      const double lo = g.origin[a];
      const double hi = lo + g.cell * (a == 0 ? g.nx : g.ny);
      if (d[a] == 0.0) {
        if (o[a] < lo || o[a] > hi) return;
        continue;
      }
      double t0 = (lo - o[a]) * inv[a], t1 = (hi - o[a]) * inv[a];
      if (t0 > t1) std::swap(t0, t1);
      t_in = std::max(t_in, t0);
      t_out = std::min(t_out, t1);
    }
    if (t_in > t_out) return;
    const Vec2 p = o + t_in * d;
    int ix = std::clamp(static_cast<int>(std::floor((p.x() - g.origin.x()) * g.inv_cell)), 0,
                        g.nx - 1);
    int iy = std::clamp(static_cast<int>(std::floor((p.y() - g.origin.y()) * g.inv_cell)), 0,
                        g.ny - 1);
    const int step_x = d.x() > 0.0 ? 1 : -1, step_y = d.y() > 0.0 ? 1 : -1;
    // The ray's distance to the next cell boundary in x and in y, and between boundaries.
    const auto boundary = [&](int a, int i) {
      if (d[a] == 0.0) return kInf;
      return (g.origin[a] + g.cell * (d[a] > 0.0 ? i + 1 : i) - o[a]) * inv[a];
    };
    double next_x = boundary(0, ix), next_y = boundary(1, iy);
    const double delta_x = g.cell * std::abs(inv.x()), delta_y = g.cell * std::abs(inv.y());
    const std::uint32_t mark = nextRay();
    while (true) {
      const size_t c = static_cast<size_t>(iy) * static_cast<size_t>(g.nx) +
                       static_cast<size_t>(ix);
      for (std::uint32_t k = g.first[c]; k < g.first[c + 1]; ++k) {
        const std::uint32_t item = g.shapes[k];
        if (tested[item] == mark) continue;  // filed in a cell walked before
        tested[item] = mark;
        test(item);
      }
      // A shape met further on is hit no nearer than where its first cell begins (within the
      // filing margin): once a hit is found inside this cell, none beyond can be nearer.
      const double cell_end = std::min(next_x, next_y);
      if (best <= cell_end || cell_end >= t_out) return;
      if (next_x < next_y) {
        ix += step_x;
        if (ix < 0 || ix >= g.nx) return;
        next_x += delta_x;
      } else {
        iy += step_y;
        if (iy < 0 || iy >= g.ny) return;
        next_y += delta_y;
      }
    }
  }

  /// The next ray's number for `tested` (all marks cleared when it wraps).
  std::uint32_t nextRay() const {
    if (++ray == 0) {
      std::fill(tested.begin(), tested.end(), 0u);
      ray = 1;
    }
    return ray;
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
  Impl& w = *impl_;
  std::vector<const Shape*> placed;
  std::vector<size_t> still;
  for (size_t i = 0; i < w.items.size(); ++i) {
    const Obstacle& ob = w.obstacles[w.items[i].obstacle];
    placed.push_back(&w.items[i].placed);
    if (ob.motion || ob.appear_at_s) {
      w.changing.push_back(i);
    } else {
      still.push_back(i);
    }
  }
  for (const size_t i : still) w.items[i].in_grid = true;
  for (const size_t i : w.grid.build(placed, still)) w.items[i].in_grid = false;
  w.tested.assign(w.items.size(), 0u);
  w.stack.resize(128);
  w.place(0.0, true);
  // Built one insertion at a time the tree is lopsided; rebuilt top-down it is balanced, which
  // halves the boxes a ray opens. Obstacles that move or appear later join it incrementally.
  // Top-down down to groups of 8 leaves: Bullet joins a group bottom-up in cubic time (groups
  // of its default 128 took seconds for a map of a million boxes).
  w.tree.optimizeTopDown(8);
  w.ray_tree.optimizeTopDown(8);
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
  const auto test = [&](size_t item) {
    const double t = rayShape(origin, dir, w.items[item].placed);
    if (t <= best) {
      best = t;
      hit = true;
      best_item = static_cast<int>(item);
    }
  };
  // Neighbouring beams mostly hit the same shape: trying it first shortens the ray at once, so
  // that the walks below open only what lies in front of that hit.
  if (hint != nullptr && *hint >= 0 && static_cast<size_t>(*hint) < w.items.size() &&
      w.items[static_cast<size_t>(*hint)].leaf != nullptr) {
    test(static_cast<size_t>(*hint));
  }
  if (w.ray_tree.m_root != nullptr) {
    // Bullet's tree traversal with a ray that shortens at every exact hit, so that boxes beyond
    // the nearest hit are never opened (btDbvt::rayTest keeps the full length).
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
    stack[0] = w.ray_tree.m_root;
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
        stack[depth++] = node->childs[0];
        stack[depth++] = node->childs[1];
      } else {
        test(reinterpret_cast<size_t>(node->data));
      }
    }
  }
  if (!w.grid.empty()) w.walkGrid(origin, dir, best, test);
  if (hint != nullptr) *hint = best_item;
  return hit ? best : kInf;
}

void World::castFan(const Vec2& origin, const std::vector<double>& angles, double max_range,
                    std::vector<double>& ranges) const {
  const Impl& w = *impl_;
  const size_t n = angles.size();
  ranges.resize(n);
  auto& dirs = w.fan_dirs;
  // A laser's fan repeats its angles while the robot's heading holds (at rest, or driving
  // straight): their directions and spacing are kept, worked out again when an angle differs
  // in a bit.
  if (w.fan_angles.size() != n ||
      (n > 0 && std::memcmp(w.fan_angles.data(), angles.data(), n * sizeof(double)) != 0)) {
    w.fan_angles.assign(angles.begin(), angles.end());
    dirs.resize(n);
    for (size_t i = 0; i < n; ++i) dirs[i] = {std::cos(angles[i]), std::sin(angles[i])};
    // Evenly spread: ray i is at angles[0] + i * spacing (to far within the margins below).
    const double step = n >= 2 ? (angles[n - 1] - angles[0]) / static_cast<double>(n - 1) : 0.0;
    bool evenly = n >= 2 && step > 0.0 && step * static_cast<double>(n - 1) <= 2.0 * M_PI;
    for (size_t i = 0; i < n && evenly; ++i) {
      evenly = std::abs(angles[i] - (angles[0] + step * static_cast<double>(i))) <= 1e-3 * step;
    }
    w.fan_spacing = step;
    w.fan_even = evenly;
  }
  const double spacing = w.fan_spacing;
  const bool even = w.fan_even;
  // The shapes in reach, each with the least distance at which a ray meets it: that of its
  // bounding circle, grown so that no rounding makes it larger than a ray's exact hit.
  auto& shapes = w.fan_shapes;
  shapes.clear();
  const Vec2 reach = Vec2::Constant(max_range + kAabbPad);
  if (even && w.tree.m_root != nullptr) {
    w.overlapping(origin - reach, origin + reach, [&](const Impl::Item& it) {
      const Shape& sh = it.placed;
      const double bound = (sh.kind == Shape::Kind::kCircle ? sh.radius : sh.half.norm());
      const double grown = bound * (1.0 + 1e-9) + 1e-9;
      const double least = std::max(0.0, (sh.center - origin).norm() - grown);
      if (least <= max_range) shapes.push_back({least, static_cast<size_t>(&it - w.items.data())});
    });
  }
  // Shape by shape pays where the shapes in reach are few beside the rays (a field of a few
  // hundred cylinders); a map of thousands of boxes in reach goes ray by ray through the grid.
  if (!even || shapes.size() > 2 * n) {
    int hint = -1;
    for (size_t i = 0; i < n; ++i) ranges[i] = castRay(origin, dirs[i], max_range, &hint);
    return;
  }
  auto& best = w.fan_best;
  auto& hit = w.fan_hit;
  best.assign(n, max_range);
  hit.assign(n, 0);
  // Nearest first: the rays a near shape stops skip every shape behind it at one comparison.
  std::sort(shapes.begin(), shapes.end());
  const double last = static_cast<double>(n - 1);
  for (const auto& [least, item] : shapes) {
    const Shape& sh = w.items[item].placed;
    const Vec2 to = sh.center - origin;
    const double dist = to.norm();
    const double bound = (sh.kind == Shape::Kind::kCircle ? sh.radius : sh.half.norm());
    const double grown = bound * (1.0 + 1e-9) + 1e-9;
    // The rays that can meet its bounding circle: within asin(grown / dist) of its bearing (all
    // from inside it), one ray more each side; the bearing's turns before and after the fan's
    // first ray both, so that a fan of a full turn wraps.
    double lo = 0.0, hi = last;
    double centre = 0.0, half = 0.0;
    const bool all = dist <= grown;
    if (!all) {
      // The bearing within 1e-14 rad (atan2Near), brought to within about half a turn of the
      // first ray by whole turns: a ray's worth off would still do, for the range takes a ray
      // more each side, and the turns before and after.
      const double rel = core::atan2Near(to.y(), to.x()) - angles[0];
      centre = (rel - 2.0 * M_PI * std::nearbyint(rel * (0.5 / M_PI))) / spacing;
      half = std::asin(std::min(1.0, grown / dist)) / spacing;
    }
    for (int turn = -1; turn <= 1; ++turn) {
      if (all && turn != 0) continue;
      if (!all) {
        const double c = centre + turn * (2.0 * M_PI / spacing);
        lo = std::max(0.0, std::floor(c - half) - 1.0);
        hi = std::min(last, std::ceil(c + half) + 1.0);
        if (lo > hi) continue;
      }
      for (auto i = static_cast<size_t>(lo); i <= static_cast<size_t>(hi); ++i) {
        if (least > best[i]) continue;  // this ray has met something nearer already
        const double t = rayShape(origin, dirs[i], sh);
        if (t <= best[i]) {
          best[i] = t;
          hit[i] = 1;
        }
      }
    }
  }
  constexpr double kNone = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) ranges[i] = hit[i] != 0 ? best[i] : kNone;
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
