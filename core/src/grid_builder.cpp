#include "colav/core/grid_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace colav::core {

EllipseAxes ellipseAxes(const Params& params, const Inflation& inf, double beam_angle) {
  return ellipseAxes(params, inf, std::abs(std::sin(beam_angle)), std::abs(std::cos(beam_angle)));
}

EllipseAxes ellipseAxes(const Params& params, const Inflation& inf, double abs_sin,
                        double abs_cos) {
  const double l1 = params.halfLength(), l2 = params.halfWidth();
  return {l1 + inf.l_sec + inf.k_v * l1 * abs_sin * std::abs(inf.v),
          l2 + inf.l_sec + inf.k_omega * l2 * abs_cos * std::abs(inf.omega)};
}

GridPlacement placeGrid(const Params& params, const Pose2& pose, const Vec2& travel_dir,
                        double speed) {
  GridPlacement out;
  const int w = params.grid_width_cells, h = params.grid_height_cells;
  const double cs = params.cell_size_m;
  out.shift_fraction =
      std::min(params.k_shift * std::abs(speed) / params.max_v_mps, params.shift_max);
  const Vec2 dir = travel_dir.norm() > 1e-9 ? Vec2(travel_dir.normalized()) : Vec2(Vec2::Zero());
  // The robot's place in the grid, in cells from the grid's corner.
  const Vec2 g{0.5 * w * (1.0 - out.shift_fraction * dir.x()),
               0.5 * h * (1.0 - out.shift_fraction * dir.y())};
  const Vec2 corner = pose.position() - g * cs;
  out.origin = Vec2{std::floor(corner.x() / cs) * cs, std::floor(corner.y() / cs) * cs};
  out.robot = {static_cast<int>(std::floor((pose.x - out.origin.x()) / cs)),
               static_cast<int>(std::floor((pose.y - out.origin.y()) / cs))};
  out.robot.x = std::clamp(out.robot.x, 0, w - 1);
  out.robot.y = std::clamp(out.robot.y, 0, h - 1);
  return out;
}

namespace {

// An ellipse in grid units around its centre: Q(dx, dy) = A dx^2 + B dx dy + C dy^2 <= 1, with
// the constants of its row spans precomputed in the order the formulas below evaluate them (so
// that every span is the same double, whichever way it is computed).
struct EllipseShape {
  double BB;  // B * B
  double A4;  // 4 * A
  double C;
  double nB;  // -B
  double A2;  // 2 * A
  double inv_A2;  // 1 / A2, for the quick spans (spans' `quick`)
  double ex, ey;     // half extents
  double y_at_left;  // dy of the leftmost point; of the rightmost: -it
};

// The x-extent [lo, hi] of the ellipse at height dy from its centre (grid units).
inline void span(const EllipseShape& e, double dy, double* lo, double* hi) {
  const double disc = std::max(0.0, e.BB * dy * dy - e.A4 * (e.C * dy * dy - 1.0));
  const double root = std::sqrt(disc);
  *lo = (e.nB * dy - root) / e.A2;
  *hi = (e.nB * dy + root) / e.A2;
}

// span() at n heights: two at a time where SSE2 is there (the same IEEE operations, so the same
// doubles: sqrt and division are correctly rounded in both, and nothing is fused).
//
// `quick` spans are near the exact ones, for rowEnds to use where a row's end cannot floor to
// another cell: the root of four discriminants at once in single precision (each within 1.2e-7
// of the exact root, relatively, with the conversions), and a product with 1 / A2 instead of
// the division (3 units in the last place). As root / A2 is at most the half extent ex, a quick
// span lies within 1.2e-7 ex + 1e-12 cells of the exact one (quickTolerance allows 3x that).
inline void spans(const EllipseShape& e, const double* dy, int n, double* lo, double* hi,
                  bool quick) {
  int i = 0;
#if defined(__SSE2__)
  const __m128d bb = _mm_set1_pd(e.BB), a4 = _mm_set1_pd(e.A4), cc = _mm_set1_pd(e.C);
  const __m128d nb = _mm_set1_pd(e.nB), a2 = _mm_set1_pd(e.A2), one = _mm_set1_pd(1.0);
  const __m128d zero = _mm_setzero_pd(), inv_a2 = _mm_set1_pd(e.inv_A2);
  auto discriminant = [&](__m128d d) {
    const __m128d q = _mm_mul_pd(a4, _mm_sub_pd(_mm_mul_pd(_mm_mul_pd(cc, d), d), one));
    // std::max(0.0, x) is x when 0 < x, else 0 (NaN too): MAXPD(x, 0) exactly.
    return _mm_max_pd(_mm_sub_pd(_mm_mul_pd(_mm_mul_pd(bb, d), d), q), zero);
  };
  if (quick) {
    auto store = [&](int at, __m128d d, __m128d root) {
      const __m128d m = _mm_mul_pd(nb, d);
      _mm_storeu_pd(lo + at, _mm_mul_pd(_mm_sub_pd(m, root), inv_a2));
      _mm_storeu_pd(hi + at, _mm_mul_pd(_mm_add_pd(m, root), inv_a2));
    };
    for (; i + 4 <= n; i += 4) {
      const __m128d d0 = _mm_loadu_pd(dy + i), d1 = _mm_loadu_pd(dy + i + 2);
      const __m128 root4 = _mm_sqrt_ps(
          _mm_movelh_ps(_mm_cvtpd_ps(discriminant(d0)), _mm_cvtpd_ps(discriminant(d1))));
      store(i, d0, _mm_cvtps_pd(root4));
      store(i + 2, d1, _mm_cvtps_pd(_mm_movehl_ps(root4, root4)));
    }
    for (; i + 2 <= n; i += 2) {
      const __m128d d = _mm_loadu_pd(dy + i);
      store(i, d, _mm_sqrt_pd(discriminant(d)));
    }
  } else {
    for (; i + 2 <= n; i += 2) {
      const __m128d d = _mm_loadu_pd(dy + i);
      const __m128d root = _mm_sqrt_pd(discriminant(d));
      const __m128d m = _mm_mul_pd(nb, d);
      _mm_storeu_pd(lo + i, _mm_div_pd(_mm_sub_pd(m, root), a2));
      _mm_storeu_pd(hi + i, _mm_div_pd(_mm_add_pd(m, root), a2));
    }
  }
#endif
  for (; i < n; ++i) span(e, dy[i], lo + i, hi + i);  // exact
}

// How near a quick span's row end may come to a cell boundary before the exact spans decide.
inline double quickTolerance(const EllipseShape& e) { return 4e-7 * (e.ex + 1.0) + 1e-9; }

// floor(v) as an int, for |v| well inside int's range (a cell index near the grid).
inline int floorToInt(double v) {
  const int t = static_cast<int>(v);  // towards zero
  return v < t ? t - 1 : t;
}

#if defined(__SSE2__)
// floorToInt of two doubles, in the low two ints.
inline __m128i floorToInt2(__m128d v) {
  const __m128i t = _mm_cvttpd_epi32(v);  // towards zero
  const __m128i below = _mm_castpd_si128(_mm_cmplt_pd(v, _mm_cvtepi32_pd(t)));
  return _mm_add_epi32(t, _mm_shuffle_epi32(below, _MM_SHUFFLE(3, 1, 2, 0)));  // t - 1 there
}
#endif

// Raises the n >= 1 cells from p on to at least kOccupied (a kHit stays one).
inline void occupy(std::uint8_t* p, int n) {
#if defined(__SSE2__)
  // Rows of an ellipse are a few to a few tens of cells. Up to 16 in one 16-byte block whose
  // cells past the row's last are raised by nothing (they may lie in the next row, or in the
  // grid's padding: OccupancyGrid::kPadding); more in whole blocks, the last one overlapping
  // the one before (raising a cell twice is harmless) and read before the others are written,
  // which keeps it right and spares a load that a store just before overlaps.
  alignas(16) static constexpr std::uint8_t kFirstN[32] = {
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const __m128i occ = _mm_set1_epi8(static_cast<char>(kOccupied));
  if (n <= 16) {
    const __m128i mask = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kFirstN + 16 - n));
    auto* q = reinterpret_cast<__m128i*>(p);
    _mm_storeu_si128(q, _mm_max_epu8(_mm_loadu_si128(q), _mm_and_si128(occ, mask)));
    return;
  }
  auto* last = reinterpret_cast<__m128i*>(p + n - 16);
  const __m128i tail = _mm_max_epu8(_mm_loadu_si128(last), occ);
  for (int i = 0; i + 16 < n; i += 16) {
    auto* q = reinterpret_cast<__m128i*>(p + i);
    _mm_storeu_si128(q, _mm_max_epu8(_mm_loadu_si128(q), occ));
  }
  _mm_storeu_si128(last, tail);
#else
  for (int i = 0; i < n; ++i) p[i] = std::max<std::uint8_t>(p[i], kOccupied);
#endif
}

// Rows of an ellipse handled in one pass: their band edges' spans are computed together.
constexpr int kChunkRows = 48;

// The shape of an ellipse of semi-axes `along` x `across` (metres) whose along axis has the
// direction (c, s), in grid units of `cs`; false when it has no area.
bool makeShape(const EllipseAxes& axes, double cs, double c, double s, EllipseShape* e) {
#if defined(__SSE2__)
  // The formulas below with the along and across terms side by side in SSE2 (the same IEEE
  // operations on the same doubles, so the same shape): half the divisions' and roots' latency.
  const __m128d ab = _mm_div_pd(_mm_set_pd(axes.across, axes.along), _mm_set1_pd(cs));
  const double a = _mm_cvtsd_f64(ab), b = _mm_cvtsd_f64(_mm_unpackhi_pd(ab, ab));
  if (!(a > 0.0) || !(b > 0.0)) return false;
  const __m128d ab2 = _mm_mul_pd(ab, ab);
  const __m128d iab = _mm_div_pd(_mm_set1_pd(1.0), ab2);  // ia, ib
  const double ia = _mm_cvtsd_f64(iab), ib = _mm_cvtsd_f64(_mm_unpackhi_pd(iab, iab));
  const __m128d cs2 = _mm_set_pd(s * s, c * c);  // c c, s s
  const __m128d sc2 = _mm_shuffle_pd(cs2, cs2, 1);
  const __m128d a_terms = _mm_mul_pd(cs2, iab), c_terms = _mm_mul_pd(sc2, iab);
  const double A = _mm_cvtsd_f64(a_terms) + _mm_cvtsd_f64(_mm_unpackhi_pd(a_terms, a_terms));
  const double C = _mm_cvtsd_f64(c_terms) + _mm_cvtsd_f64(_mm_unpackhi_pd(c_terms, c_terms));
  const __m128d vcs = _mm_set_pd(s, c), vsc = _mm_set_pd(c, s);
  const __m128d x_terms = _mm_mul_pd(_mm_mul_pd(ab2, vcs), vcs);  // a a c c, b b s s
  const __m128d y_terms = _mm_mul_pd(_mm_mul_pd(ab2, vsc), vsc);  // a a s s, b b c c
  const __m128d extent2 = _mm_add_pd(_mm_unpacklo_pd(x_terms, y_terms),
                                     _mm_unpackhi_pd(x_terms, y_terms));
  const __m128d extent = _mm_sqrt_pd(extent2);
  e->ex = _mm_cvtsd_f64(extent);
  e->ey = _mm_cvtsd_f64(_mm_unpackhi_pd(extent, extent));
#else
  const double a = axes.along / cs, b = axes.across / cs;  // grid units
  if (!(a > 0.0) || !(b > 0.0)) return false;
  const double ia = 1.0 / (a * a), ib = 1.0 / (b * b);
  const double A = c * c * ia + s * s * ib;
  const double C = s * s * ia + c * c * ib;
  e->ex = std::sqrt(a * a * c * c + b * b * s * s);
  e->ey = std::sqrt(a * a * s * s + b * b * c * c);
#endif
  const double B = 2.0 * c * s * (ia - ib);
  e->BB = B * B;
  e->A4 = 4.0 * A;
  e->C = C;
  e->nB = -B;
  e->A2 = 2.0 * A;
  e->inv_A2 = 1.0 / e->A2;
  e->y_at_left = B * e->ex / (2.0 * C);
  return true;
}

// The first and last cell of each of `rows` rows, from the spans at their band edges (edge[k],
// edge[k + 1]); with `check`, false (and the ends not to be used) when an end lies within
// `near_cells` of a cell boundary (quick spans' error cannot cross it farther away).
inline bool rowEnds(const EllipseShape& e, double gx, const double* edge, const double* lo,
                    const double* hi, int rows, int* first, int* last, bool check,
                    double near_cells) {
  const double kNear = near_cells;
  int k = 0;
  bool near = false;
#if defined(__SSE2__)
  // Two rows at a time: the same operations as below (std::min(a, b) is b < a ? b : a, so
  // MINPD(b, a); std::max(a, b) likewise MAXPD(b, a)), so the same cells.
  const __m128d vgx = _mm_set1_pd(gx);
  const __m128d y_left = _mm_set1_pd(e.y_at_left), y_right = _mm_set1_pd(-e.y_at_left);
  const __m128d x_left = _mm_set1_pd(-e.ex), x_right = _mm_set1_pd(e.ex);
  const __m128d near_lo = _mm_set1_pd(kNear), near_hi = _mm_set1_pd(1.0 - kNear);
  __m128d near2 = _mm_setzero_pd();
  auto nearBoundary = [&](__m128d v, __m128i f) {
    const __m128d frac = _mm_sub_pd(v, _mm_cvtepi32_pd(f));
    return _mm_or_pd(_mm_cmplt_pd(frac, near_lo), _mm_cmpgt_pd(frac, near_hi));
  };
  for (; k + 2 <= rows; k += 2) {
    const __m128d b0 = _mm_loadu_pd(edge + k), b1 = _mm_loadu_pd(edge + k + 1);
    __m128d l = _mm_min_pd(_mm_loadu_pd(lo + k + 1), _mm_loadu_pd(lo + k));
    __m128d h = _mm_max_pd(_mm_loadu_pd(hi + k + 1), _mm_loadu_pd(hi + k));
    const __m128d at_left = _mm_and_pd(_mm_cmple_pd(b0, y_left), _mm_cmple_pd(y_left, b1));
    const __m128d at_right = _mm_and_pd(_mm_cmple_pd(b0, y_right), _mm_cmple_pd(y_right, b1));
    l = _mm_add_pd(vgx, _mm_or_pd(_mm_and_pd(at_left, x_left), _mm_andnot_pd(at_left, l)));
    h = _mm_add_pd(vgx, _mm_or_pd(_mm_and_pd(at_right, x_right), _mm_andnot_pd(at_right, h)));
    const __m128i fl = floorToInt2(l), fh = floorToInt2(h);
    near2 = _mm_or_pd(near2, _mm_or_pd(nearBoundary(l, fl), nearBoundary(h, fh)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(first + k), fl);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(last + k), fh);
  }
  near = _mm_movemask_pd(near2) != 0;
#endif
  auto nearBoundary1 = [&](double v, int f) {
    const double frac = v - f;
    return frac < kNear || frac > 1.0 - kNear;
  };
  for (; k < rows; ++k) {
    const double b0 = edge[k], b1 = edge[k + 1];
    double l = std::min(lo[k], lo[k + 1]), h = std::max(hi[k], hi[k + 1]);
    l = e.y_at_left >= b0 && e.y_at_left <= b1 ? -e.ex : l;
    h = -e.y_at_left >= b0 && -e.y_at_left <= b1 ? e.ex : h;
    first[k] = floorToInt(gx + l);
    last[k] = floorToInt(gx + h);
    near = near || nearBoundary1(gx + l, first[k]) || nearBoundary1(gx + h, last[k]);
  }
  return !(check && near);
}

// Marks the cells the ellipse `e` centred at `g` (grid units) covers.
void drawShape(OccupancyGrid& grid, const Vec2& g, const EllipseShape& e) {
  if (!(std::abs(g.y()) + e.ey < 1e9)) return;  // far off any grid (or not a number)
  const int y0 = std::max(0, floorToInt(g.y() - e.ey));
  const int y1 = std::min(grid.height() - 1, floorToInt(g.y() + e.ey));
  if (y0 > y1) return;
  std::uint8_t* cells = grid.data();
  const int w = grid.width();
  // The ellipse's x-extent over a row's band [y, y + 1]: a convex shape's extremes lie on the
  // band's edges, or at its leftmost / rightmost point when that falls in the band. A row's
  // top edge is the next row's bottom edge: each edge's span is computed once.
  double edge[kChunkRows + 1], lo[kChunkRows + 1], hi[kChunkRows + 1];
  int first[kChunkRows], last[kChunkRows];
  // The quick spans' error bound holds for ellipses and centres within 1000 cells of the grid,
  // with discriminants far inside single precision's range (root <= A2 ex).
  const bool quick = std::abs(g.x()) < 1000.0 && std::abs(g.y()) < 1000.0 && e.ex < 1000.0 &&
                     e.ey < 1000.0 && e.A2 * (e.ex + 1.0) < 1e12;
  const double tolerance = quickTolerance(e);
  edge[0] = std::max(y0 - g.y(), -e.ey);
  for (int ya = y0; ya <= y1; ya += kChunkRows) {
    const int rows = std::min(kChunkRows, y1 - ya + 1);
    for (int k = 1; k <= rows; ++k) edge[k] = std::min((ya + k) - g.y(), e.ey);
    if (ya == y0) {
      spans(e, edge, rows + 1, lo, hi, quick);
    } else {
      spans(e, edge + 1, rows, lo + 1, hi + 1, quick);  // edge 0 is the last chunk's top edge
    }
    // Each row's first and last cell: from the quick spans where no cell boundary lies near
    // an end, else from the exact ones (edge 0's included).
    if (!rowEnds(e, g.x(), edge, lo, hi, rows, first, last, quick, tolerance)) {
      spans(e, edge, rows + 1, lo, hi, false);
      rowEnds(e, g.x(), edge, lo, hi, rows, first, last, false, tolerance);
    }
    for (int k = 0; k < rows; ++k) {
      if (edge[k] > edge[k + 1]) continue;
      const int x0 = std::max(0, first[k]), x1 = std::min(w - 1, last[k]);
      if (x0 <= x1) occupy(cells + static_cast<size_t>(ya + k) * w + x0, x1 - x0 + 1);
    }
    edge[0] = edge[rows];
    lo[0] = lo[rows];
    hi[0] = hi[rows];
  }
}

}  // namespace

void drawEllipse(OccupancyGrid& grid, const Vec2& center, const EllipseAxes& axes,
                 double heading) {
  EllipseShape e;
  if (makeShape(axes, grid.cellSize(), std::cos(heading), std::sin(heading), &e)) {
    drawShape(grid, grid.toGrid(center), e);
  }
}

void drawObstacles(const Params& params, const Inflation& inflation, const Pose2& robot,
                   std::span<const Hit> hits, double cutoff_m, OccupancyGrid& grid,
                   std::vector<EllipseInfo>* ellipses) {
  if (ellipses != nullptr) ellipses->clear();
  const double cs = grid.cellSize();
  const double reach_margin = std::max(params.halfLength(), params.halfWidth()) + inflation.l_sec +
                              (inflation.k_v + inflation.k_omega) *
                                  std::max(params.halfLength(), params.halfWidth()) *
                                  std::max(std::abs(inflation.v), std::abs(inflation.omega)) +
                              cs;
  const Vec2 lo = grid.origin() - Vec2::Constant(reach_margin);
  const Vec2 hi =
      grid.origin() + Vec2(grid.width() * cs, grid.height() * cs) + Vec2::Constant(reach_margin);
  const double cutoff2 = cutoff_m > 0 ? cutoff_m * cutoff_m : 1e300;
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  // Hits in batches: first each one's ellipse shape (chains of divisions and roots that do not
  // depend on one another, so the processor overlaps them), then the drawing, in hit order.
  constexpr size_t kBatch = 32;
  struct Pending {
    const Vec2* point;
    EllipseAxes axes;
    bool has_area;
    EllipseShape shape;
  };
  Pending batch[kBatch];
  EllipseAxes shape_axes{-1.0, -1.0};  // the axes `shape` was made for (none yet)
  EllipseShape shape{};
  bool has_area = false;
  for (size_t start = 0; start < hits.size(); start += kBatch) {
    const size_t end = std::min(hits.size(), start + kBatch);
    size_t n = 0;
    for (size_t i = start; i < end; ++i) {
      const Vec2& p = hits[i].point;
      if (p.x() < lo.x() || p.y() < lo.y() || p.x() > hi.x() || p.y() > hi.y()) continue;
      const double dx = p.x() - robot.x, dy = p.y() - robot.y;
      const double r2 = dx * dx + dy * dy;
      if (r2 > cutoff2) continue;
      // |sin| and |cos| of the beam angle in the robot frame, without trigonometry.
      const double r = std::sqrt(r2);
#if defined(__SSE2__)
      // Both divisions in one (the same doubles).
      const __m128d q = _mm_div_pd(
          _mm_set_pd(std::abs(c * dx + s * dy), std::abs(c * dy - s * dx)), _mm_set1_pd(r));
      const double sin_beam = r > 0 ? _mm_cvtsd_f64(q) : 0.0;
      const double cos_beam = r > 0 ? _mm_cvtsd_f64(_mm_unpackhi_pd(q, q)) : 1.0;
#else
      const double sin_beam = r > 0 ? std::abs(c * dy - s * dx) / r : 0.0;
      const double cos_beam = r > 0 ? std::abs(c * dx + s * dy) / r : 1.0;
#endif
      Pending& pending = batch[n++];
      pending.point = &p;
      pending.axes = ellipseAxes(params, inflation, sin_beam, cos_beam);
      // All ellipses share the heading; at rest, or turning without driving, their axes too.
      if (pending.axes.along != shape_axes.along || pending.axes.across != shape_axes.across) {
        shape_axes = pending.axes;
        has_area = makeShape(pending.axes, cs, c, s, &shape);
      }
      pending.has_area = has_area;
      pending.shape = shape;
    }
    for (size_t k = 0; k < n; ++k) {
      const Pending& pending = batch[k];
      const Vec2 g = grid.toGrid(*pending.point);  // grid.cellAt(p) is its floor
      if (pending.has_area) drawShape(grid, g, pending.shape);
      if (ellipses != nullptr) ellipses->push_back({*pending.point, pending.axes, robot.theta});
      const Cell hit_cell{static_cast<int>(std::floor(g.x())),
                          static_cast<int>(std::floor(g.y()))};
      if (grid.contains(hit_cell)) grid.set(hit_cell, kHit);  // later ellipses never lower it
    }
  }
}

}  // namespace colav::core
