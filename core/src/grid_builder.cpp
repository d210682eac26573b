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
  double inv_A2;  // 1 / A2, for the quick row ends (drawRowsQuickly)
  double ex, ey;     // half extents
  double y_at_left;  // dy of the leftmost point; of the rightmost: -it
  // For the quick row ends: whether they hold for the shape (quickShape), 4 A C - B B (their
  // discriminant is 4 A - D dy^2), -B and 1 / A2 in single precision, and 1/2 less the
  // distance from a cell boundary they need (quickTolerance).
  bool quick;
  double D;
  float nB_f, inv_A2_f, limit;
};

// The x-extent [lo, hi] of the ellipse at height dy from its centre (grid units).
inline void span(const EllipseShape& e, double dy, double* lo, double* hi) {
  const double disc = std::max(0.0, e.BB * dy * dy - e.A4 * (e.C * dy * dy - 1.0));
  const double root = std::sqrt(disc);
  *lo = (e.nB * dy - root) / e.A2;
  *hi = (e.nB * dy + root) / e.A2;
}

// span() at n heights, exactly: two at a time where SSE2 is there (the same IEEE operations, so
// the same doubles: sqrt and division are correctly rounded in both, and nothing is fused).
inline void spans(const EllipseShape& e, const double* dy, int n, double* lo, double* hi) {
  int i = 0;
#if defined(__SSE2__)
  const __m128d bb = _mm_set1_pd(e.BB), a4 = _mm_set1_pd(e.A4), cc = _mm_set1_pd(e.C);
  const __m128d nb = _mm_set1_pd(e.nB), a2 = _mm_set1_pd(e.A2), one = _mm_set1_pd(1.0);
  const __m128d zero = _mm_setzero_pd();
  for (; i + 2 <= n; i += 2) {
    const __m128d d = _mm_loadu_pd(dy + i);
    const __m128d q = _mm_mul_pd(a4, _mm_sub_pd(_mm_mul_pd(_mm_mul_pd(cc, d), d), one));
    // std::max(0.0, x) is x when 0 < x, else 0 (NaN too): MAXPD(x, 0) exactly.
    const __m128d disc = _mm_max_pd(_mm_sub_pd(_mm_mul_pd(_mm_mul_pd(bb, d), d), q), zero);
    const __m128d root = _mm_sqrt_pd(disc);
    const __m128d m = _mm_mul_pd(nb, d);
    _mm_storeu_pd(lo + i, _mm_div_pd(_mm_sub_pd(m, root), a2));
    _mm_storeu_pd(hi + i, _mm_div_pd(_mm_add_pd(m, root), a2));
  }
#endif
  for (; i < n; ++i) span(e, dy[i], lo + i, hi + i);
}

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

// How far from a cell boundary a quick row end must lie (cells) for the exact code to give the
// same cell; see drawRowsQuickly.
inline double quickTolerance(const EllipseShape& e) {
  return 1e-6 * (e.ex + 1.0) + 1e-7 * e.ey * (0.5 + e.C * e.inv_A2);
}

// Whether the quick row ends hold for a shape: extents within 1000 cells and discriminants far
// inside single precision's range (root <= A2 ex). Its centre must lie within 1000 cells of a
// grid at most 4096 cells wide and high (quickHolds).
inline bool quickShape(const EllipseShape& e) {
  return e.ex < 1000.0 && e.ey < 1000.0 && e.A2 * (e.ex + 1.0) < 1e12;
}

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
#if defined(__SSE2__)
  // 1 / A2 and B ex / (2 C) in one division (the same doubles).
  const __m128d q = _mm_div_pd(_mm_set_pd(B * e->ex, 1.0), _mm_set_pd(2.0 * C, e->A2));
  e->inv_A2 = _mm_cvtsd_f64(q);
  e->y_at_left = _mm_cvtsd_f64(_mm_unpackhi_pd(q, q));
#else
  e->inv_A2 = 1.0 / e->A2;
  e->y_at_left = B * e->ex / (2.0 * C);
#endif
  e->quick = quickShape(*e);
  e->D = e->A4 * e->C - e->BB;
  e->nB_f = static_cast<float>(e->nB);
  e->inv_A2_f = static_cast<float>(e->inv_A2);
  e->limit = static_cast<float>(0.5 - quickTolerance(*e));
  return true;
}

// An ellipse centred at (gx, gy) (grid units) over its rows y0..y1 of a grid `w` cells wide.
struct Placed {
  const EllipseShape& e;
  double gx, gy;
  int y0, y1, w;
  // The height of band edge j (the bottom of row y0 + j) from the centre: the spans' heights.
  [[nodiscard]] double edge(int j) const {
    return j == 0 ? std::max(y0 - gy, -e.ey) : std::min((y0 + j) - gy, e.ey);
  }
};

// The first and last cell of each of `rows` rows, from the spans at their band edges (edge[k],
// edge[k + 1]).
inline void rowEnds(const EllipseShape& e, double gx, const double* edge, const double* lo,
                    const double* hi, int rows, int* first, int* last) {
  int k = 0;
#if defined(__SSE2__)
  // Two rows at a time: the same operations as below (std::min(a, b) is b < a ? b : a, so
  // MINPD(b, a); std::max(a, b) likewise MAXPD(b, a)), so the same cells.
  const __m128d vgx = _mm_set1_pd(gx);
  const __m128d y_left = _mm_set1_pd(e.y_at_left), y_right = _mm_set1_pd(-e.y_at_left);
  const __m128d x_left = _mm_set1_pd(-e.ex), x_right = _mm_set1_pd(e.ex);
  for (; k + 2 <= rows; k += 2) {
    const __m128d b0 = _mm_loadu_pd(edge + k), b1 = _mm_loadu_pd(edge + k + 1);
    __m128d l = _mm_min_pd(_mm_loadu_pd(lo + k + 1), _mm_loadu_pd(lo + k));
    __m128d h = _mm_max_pd(_mm_loadu_pd(hi + k + 1), _mm_loadu_pd(hi + k));
    const __m128d at_left = _mm_and_pd(_mm_cmple_pd(b0, y_left), _mm_cmple_pd(y_left, b1));
    const __m128d at_right = _mm_and_pd(_mm_cmple_pd(b0, y_right), _mm_cmple_pd(y_right, b1));
    l = _mm_add_pd(vgx, _mm_or_pd(_mm_and_pd(at_left, x_left), _mm_andnot_pd(at_left, l)));
    h = _mm_add_pd(vgx, _mm_or_pd(_mm_and_pd(at_right, x_right), _mm_andnot_pd(at_right, h)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(first + k), floorToInt2(l));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(last + k), floorToInt2(h));
  }
#endif
  for (; k < rows; ++k) {
    const double b0 = edge[k], b1 = edge[k + 1];
    double l = std::min(lo[k], lo[k + 1]), h = std::max(hi[k], hi[k + 1]);
    l = e.y_at_left >= b0 && e.y_at_left <= b1 ? -e.ex : l;
    h = -e.y_at_left >= b0 && -e.y_at_left <= b1 ? e.ex : h;
    first[k] = floorToInt(gx + l);
    last[k] = floorToInt(gx + h);
  }
}

// Raises the cells x0[k]..x1[k] of rows ya + k, k < rows (none where x0[k] > x1[k]).
template <typename Index>
inline void drawRows(OccupancyGrid& grid, int ya, int rows, const Index* x0, const Index* x1) {
  std::uint8_t* row = grid.data() + static_cast<size_t>(ya) * grid.width();
  for (int k = 0; k < rows; ++k, row += grid.width()) {
    if (x0[k] <= x1[k]) occupy(row + x0[k], x1[k] - x0[k] + 1);
  }
}

// Rows ya .. ya + rows - 1 (rows <= kChunkRows) the exact way: each edge's span as span()
// computes it, each row's ends as the formulas above.
void drawRowsExactly(OccupancyGrid& grid, const Placed& p, int ya, int rows) {
  double edge[kChunkRows + 1], lo[kChunkRows + 1], hi[kChunkRows + 1];
  int first[kChunkRows], last[kChunkRows];
  for (int k = 0; k <= rows; ++k) edge[k] = p.edge(ya - p.y0 + k);
  spans(p.e, edge, rows + 1, lo, hi);
  rowEnds(p.e, p.gx, edge, lo, hi, rows, first, last);
  for (int k = 0; k < rows; ++k) {
    // A row whose band is empty (edge k above edge k + 1) has no cell. Clamped to [0, w] and
    // [-1, w - 1], x0 <= x1 holds just where it held before, and both are small.
    const bool empty = edge[k] > edge[k + 1];
    first[k] = empty ? p.w : std::clamp(first[k], 0, p.w);
    last[k] = empty ? -1 : std::clamp(last[k], -1, p.w - 1);
  }
  drawRows(grid, ya, rows, first, last);
}

#if defined(__SSE2__)
// Raises n[k] cells from x0[k] on (none where n[k] <= 0) in rows ya + k, k < rows, with
// 0 <= x0[k] <= w; skip_a[k] and skip_b[k] are 16 less the first and second 16-byte block's
// share of them, longest the greatest n[k]. Rows of up to 32 cells take two blocks (one where no
// row is longer than 16) whose cells past the row's last are raised by nothing (they may lie in
// the next row, or in the grid's padding: OccupancyGrid::kPadding), so that no row branches on
// its length; longer ones are done by occupy(), and so is the grid's last row where a second
// block would pass the padding.
void drawRowsByBlocks(OccupancyGrid& grid, int ya, int rows, const std::int16_t* x0,
                      const std::int16_t* n, const std::int16_t* skip_a,
                      const std::int16_t* skip_b, int longest) {
  static_assert(OccupancyGrid::kPadding >= 16);
  if (longest > 16 && ya + rows == grid.height()) {
    --rows;
    const int k = rows;
    if (n[k] > 0) occupy(grid.data() + static_cast<size_t>(ya + k) * grid.width() + x0[k], n[k]);
  }
  // kOccupied in the first 16 bytes: from byte 16 - n on, n cells of kOccupied, then none.
  alignas(16) static constexpr std::uint8_t kCells[48] = {
      kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied,
      kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied, kOccupied};
  auto block = [](std::uint8_t* p, int skip) {
    auto* q = reinterpret_cast<__m128i*>(p);
    const __m128i cells = _mm_loadu_si128(reinterpret_cast<const __m128i*>(kCells + skip));
    _mm_storeu_si128(q, _mm_max_epu8(_mm_loadu_si128(q), cells));
  };
  const int w = grid.width();
  std::uint8_t* cells = grid.data() + static_cast<size_t>(ya) * w;
  if (longest <= 16) {
    for (int k = 0; k < rows; ++k, cells += w) block(cells + x0[k], skip_a[k]);
  } else if (longest <= 32) {
    for (int k = 0; k < rows; ++k, cells += w) {
      block(cells + x0[k], skip_a[k]);
      block(cells + x0[k] + 16, skip_b[k]);
    }
  } else {
    for (int k = 0; k < rows; ++k, cells += w) {
      if (n[k] > 0) occupy(cells + x0[k], n[k]);
    }
  }
}

// The rows (at most two: bands meet only at their edges; -1 for none) whose band
// [edge(r - y0), edge(r - y0 + 1)] holds height `at`, as the exact code finds them, given
// t = at + gy and j = floor(t). Only rows j - 1 .. j + 1 can (the edges are within 3e-13 of
// their heights r - gy). Where `at` lies farther than 1e-6 from the clamped heights +-ey, and
// t from an integer, that is row j alone; within 1e-6 of j (j + 1), row j and the one below
// (above) are told apart by their common edge, which no clamp reaches. Elsewhere the three are
// tested; edge(0) may be max(min(y0 - gy, ey), -ey) there, which differs only for an empty band.
inline void rowsHolding(const Placed& p, double at, double t, int j, int* held) {
  held[0] = held[1] = -1;
  auto add = [&](int r) {
    if (r >= p.y0 && r <= p.y1) held[held[0] < 0 ? 0 : 1] = r;
  };
  const double f = t - j;
  if (std::abs(at) < p.e.ey - 1e-6) {
    if (f > 1e-6 && f < 1.0 - 1e-6) {
      add(j);
    } else if (f <= 1e-6) {  // about edge j - gy
      const double edge = j - p.gy;
      if (at <= edge) add(j - 1);
      if (at >= edge) add(j);
    } else {  // about edge j + 1 - gy
      const double edge = (j + 1) - p.gy;
      if (at <= edge) add(j);
      if (at >= edge) add(j + 1);
    }
    return;
  }
  auto edge = [&](int r) { return std::max(std::min(r - p.gy, p.e.ey), -p.e.ey); };
  for (int r = j - 1; r <= j + 1; ++r) {
    if (at >= edge(r) && at <= edge(r + 1)) add(r);
  }
}

// What the quick row ends take of an ellipse besides its shape, once for all its rows.
struct Quick {
  explicit Quick(const Placed& p) {
    const EllipseShape& e = p.e;
    cx = floorToInt(p.gx);
    frac = static_cast<float>((p.gx - cx) - 0.5);
    // Both extreme points' cells (gx - ex, gx + ex) and rows (their heights +-y_at_left).
    const __m128d gx = _mm_set1_pd(p.gx), gy = _mm_set1_pd(p.gy);
    const __m128i cells = floorToInt2(_mm_add_pd(gx, _mm_set_pd(e.ex, -e.ex)));
    left_cell = static_cast<std::int16_t>(std::clamp(_mm_cvtsi128_si32(cells), 0, p.w));
    right_cell = static_cast<std::int16_t>(
        std::clamp(_mm_cvtsi128_si32(_mm_shuffle_epi32(cells, 1)), -1, p.w - 1));
    const __m128d t = _mm_add_pd(_mm_set_pd(-e.y_at_left, e.y_at_left), gy);
    const __m128i j = floorToInt2(t);
    rowsHolding(p, e.y_at_left, _mm_cvtsd_f64(t), _mm_cvtsi128_si32(j), left_rows);
    rowsHolding(p, -e.y_at_left, _mm_cvtsd_f64(_mm_unpackhi_pd(t, t)),
                _mm_cvtsi128_si32(_mm_shuffle_epi32(j, 1)), right_rows);
    // Row y0's band is empty only where y0 - gy > ey (else edge(0) <= edge(1)).
    first_empty = p.y0 - p.gy > e.ey && p.edge(0) > p.edge(1);
  }
  int cx;                              // the centre's column, floor(gx)
  float frac;                          // gx - cx - 1/2
  std::int16_t left_cell, right_cell;  // the leftmost and rightmost point's cells, clamped
  int left_rows[2], right_rows[2];     // the rows that hold them (rowsHolding)
  bool first_empty;                    // row y0's band is empty
};

// Whether the quick row ends hold for an ellipse placed so: see quickShape.
inline bool quickHolds(const Placed& p, const OccupancyGrid& grid) {
  return p.e.quick && std::abs(p.gx) < 1000.0 && std::abs(p.gy) < 1000.0 && grid.width() <= 4096 &&
         grid.height() <= 4096;
}

// Rows ya .. ya + rows - 1 (rows <= kChunkRows) from quick spans; false, with nothing drawn,
// when a row's end may lie in another cell than the exact code puts it in.
//
// Single precision, four band edges at once, relative to the centre's cell cx = floor(gx): at
// each edge, U = (gx - cx - 1/2) + lo approximates V = gx - cx - 1/2 + lo, lo being the exact
// span's end. Its error, with u = 2^-24 and u' = 2^-53:
// - The discriminant 4 A - D dy^2 (in double) is within 15 u' 4 A C ey^2 of span()'s (|dy| <= ey,
//   the terms' roundings), so its root within the square root of that, which over 2 A is
//   4.1e-8 ey sqrt(C / A) <= 4.1e-8 ey (1 + C / A) / 2 cells; the root's conversion and single
//   precision sqrt add 1.5 u relatively.
// - -B dy is within 3 u relatively. The chord's centre -B dy / A2 and half length root / A2 are
//   at most the half extent ex, so the difference, its product with 1 / A2 and the sum with the
//   centre's fraction (|U| <= ex + 1) leave 8.5 u ex + 2 u.
// A row's first cell is that of the lesser of its two edges' ends (floor(fl(gx + lo)) grows with
// lo) and min(U, U') is as near min(V, V'); the last likewise. Where that U lies within 1/2 - E of
// an integer n, V + 1/2 lies in (n, n + 1) by more than fl(gx + lo)'s rounding (2^-53 (|gx| + ex)
// < 4e-13), so the exact cell is cx + n. quickTolerance (E) allows twice the error. Rows that hold
// the leftmost or rightmost point, or whose band is empty, end as the exact code ends them.
bool drawRowsQuickly(OccupancyGrid& grid, const Placed& p, const Quick& q, int ya, int rows) {
  const EllipseShape& e = p.e;
  alignas(16) float u_lo[kChunkRows + 16], u_hi[kChunkRows + 16];
  const __m128d a4 = _mm_set1_pd(e.A4), dd = _mm_set1_pd(e.D), zero = _mm_setzero_pd();
  const __m128d vgy = _mm_set1_pd(p.gy), vey = _mm_set1_pd(e.ey), vney = _mm_set1_pd(-e.ey);
  const __m128 nb = _mm_set1_ps(e.nB_f), inv_a2 = _mm_set1_ps(e.inv_A2_f);
  const __m128 frac = _mm_set1_ps(q.frac);
  auto discriminant = [&](__m128d d) {
    return _mm_max_pd(_mm_sub_pd(a4, _mm_mul_pd(_mm_mul_pd(dd, d), d)), zero);
  };
  __m128i y = _mm_add_epi32(_mm_set1_epi32(ya), _mm_setr_epi32(0, 1, 2, 3));
  for (int k = 0; k <= rows; k += 4) {  // edges k .. k + 3
    // Edge k's height min(y - gy, ey), but max(y0 - gy, -ey) for the first: the same as
    // max(min(y - gy, ey), -ey) for every edge but one whose row's band is empty (not drawn).
    const __m128d d01 = _mm_max_pd(_mm_min_pd(_mm_sub_pd(_mm_cvtepi32_pd(y), vgy), vey), vney);
    const __m128d d23 = _mm_max_pd(
        _mm_min_pd(
            _mm_sub_pd(_mm_cvtepi32_pd(_mm_shuffle_epi32(y, _MM_SHUFFLE(3, 2, 3, 2))), vgy), vey),
        vney);
    y = _mm_add_epi32(y, _mm_set1_epi32(4));
    const __m128 disc = _mm_movelh_ps(_mm_cvtpd_ps(discriminant(d01)),
                                      _mm_cvtpd_ps(discriminant(d23)));
    const __m128 root = _mm_sqrt_ps(disc);
    const __m128 m = _mm_mul_ps(nb, _mm_movelh_ps(_mm_cvtpd_ps(d01), _mm_cvtpd_ps(d23)));
    _mm_store_ps(u_lo + k, _mm_add_ps(frac, _mm_mul_ps(_mm_sub_ps(m, root), inv_a2)));
    _mm_store_ps(u_hi + k, _mm_add_ps(frac, _mm_mul_ps(_mm_add_ps(m, root), inv_a2)));
  }
  // The edges past the last one, read for rows that are not drawn: ends far from any boundary
  // that a row's min / max then takes (an edge past the last may repeat its end).
  const __m128 far_left = _mm_set1_ps(-1e6f), far_right = _mm_set1_ps(1e6f);
  _mm_storeu_ps(u_lo + rows + 1, far_left);
  _mm_storeu_ps(u_lo + rows + 5, far_left);
  _mm_storeu_ps(u_hi + rows + 1, far_right);
  _mm_storeu_ps(u_hi + rows + 5, far_right);
  // Each row's ends' nearest integers, and the largest |U - n| (exact by Sterbenz's lemma; U is
  // finite here).
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  __m128 worst = _mm_setzero_ps();
  auto nearest = [&](__m128 v) {
    const __m128i n = _mm_cvtps_epi32(v);
    worst = _mm_max_ps(worst, _mm_and_ps(_mm_sub_ps(v, _mm_cvtepi32_ps(n)), abs_mask));
    return n;
  };
  // Rows r .. r + 7 at a time: their cells, those of the rows that hold the leftmost or
  // rightmost point (q.left_rows, q.right_rows; -1 is no row) put in, clamped to [0, w] and
  // [-1, w - 1]; the cells raised (none in an empty band), the longest row.
  alignas(16) std::int16_t x0[kChunkRows + 8], n[kChunkRows + 8];
  alignas(16) std::int16_t skip_a[kChunkRows + 8], skip_b[kChunkRows + 8];
  auto set16 = [](int v) { return _mm_set1_epi16(static_cast<std::int16_t>(v)); };
  const __m128i vcx = set16(q.cx), width = set16(p.w), right = set16(p.w - 1);
  const __m128i left_row0 = set16(q.left_rows[0]), left_row1 = set16(q.left_rows[1]);
  const __m128i right_row0 = set16(q.right_rows[0]), right_row1 = set16(q.right_rows[1]);
  const __m128i left_cell = set16(q.left_cell), right_cell = set16(q.right_cell);
  const __m128i empty_row = set16(q.first_empty ? p.y0 : -1), end = set16(ya + rows);
  const __m128i one = set16(1), sixteen = set16(16), none = _mm_setzero_si128();
  __m128i row = _mm_add_epi16(set16(ya), _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
  __m128i widest = none;
  auto put = [](__m128i where, __m128i value, __m128i v) {
    return _mm_or_si128(_mm_and_si128(where, value), _mm_andnot_si128(where, v));
  };
  for (int r = 0; r < rows; r += 8) {
    const float* lo = u_lo + r;
    const float* hi = u_hi + r;
    __m128i first = _mm_adds_epi16(
        _mm_packs_epi32(nearest(_mm_min_ps(_mm_load_ps(lo), _mm_loadu_ps(lo + 1))),
                        nearest(_mm_min_ps(_mm_load_ps(lo + 4), _mm_loadu_ps(lo + 5)))),
        vcx);
    __m128i last = _mm_adds_epi16(
        _mm_packs_epi32(nearest(_mm_max_ps(_mm_load_ps(hi), _mm_loadu_ps(hi + 1))),
                        nearest(_mm_max_ps(_mm_load_ps(hi + 4), _mm_loadu_ps(hi + 5)))),
        vcx);
    first = put(_mm_or_si128(_mm_cmpeq_epi16(row, left_row0), _mm_cmpeq_epi16(row, left_row1)),
                left_cell, first);
    last = put(_mm_or_si128(_mm_cmpeq_epi16(row, right_row0), _mm_cmpeq_epi16(row, right_row1)),
               right_cell, last);
    first = _mm_min_epi16(_mm_max_epi16(first, none), width);
    last = _mm_min_epi16(last, right);
    const __m128i count = _mm_andnot_si128(_mm_cmpeq_epi16(row, empty_row),
                                           _mm_subs_epi16(_mm_adds_epi16(last, one), first));
    widest = _mm_max_epi16(widest, _mm_and_si128(count, _mm_cmplt_epi16(row, end)));
    const __m128i n_a = _mm_min_epi16(_mm_max_epi16(count, none), sixteen);
    const __m128i n_b =
        _mm_min_epi16(_mm_max_epi16(_mm_subs_epi16(count, sixteen), none), sixteen);
    _mm_store_si128(reinterpret_cast<__m128i*>(x0 + r), first);
    _mm_store_si128(reinterpret_cast<__m128i*>(n + r), count);
    _mm_store_si128(reinterpret_cast<__m128i*>(skip_a + r), _mm_sub_epi16(sixteen, n_a));
    _mm_store_si128(reinterpret_cast<__m128i*>(skip_b + r), _mm_sub_epi16(sixteen, n_b));
    row = _mm_add_epi16(row, set16(8));
  }
  if (_mm_movemask_ps(_mm_cmpgt_ps(worst, _mm_set1_ps(e.limit))) != 0) return false;
  widest = _mm_max_epi16(widest, _mm_srli_si128(widest, 8));
  widest = _mm_max_epi16(widest, _mm_srli_si128(widest, 4));
  widest = _mm_max_epi16(widest, _mm_srli_si128(widest, 2));
  const int longest = static_cast<std::int16_t>(_mm_cvtsi128_si32(widest));
  drawRowsByBlocks(grid, ya, rows, x0, n, skip_a, skip_b, longest);
  return true;
}
#endif

// Marks the cells the ellipse `e` centred at `g` (grid units) covers.
void drawShape(OccupancyGrid& grid, const Vec2& g, const EllipseShape& e) {
  if (!(std::abs(g.y()) + e.ey < 1e9)) return;  // far off any grid (or not a number)
#if defined(__SSE2__)
  // floorToInt(gy - ey), floorToInt(gy + ey) side by side
  const __m128i ends = floorToInt2(_mm_add_pd(_mm_set1_pd(g.y()), _mm_set_pd(e.ey, -e.ey)));
  const int y0 = std::max(0, _mm_cvtsi128_si32(ends));
  const int y1 = std::min(grid.height() - 1, _mm_cvtsi128_si32(_mm_shuffle_epi32(ends, 1)));
#else
  const int y0 = std::max(0, floorToInt(g.y() - e.ey));
  const int y1 = std::min(grid.height() - 1, floorToInt(g.y() + e.ey));
#endif
  if (y0 > y1) return;
  const Placed p{e, g.x(), g.y(), y0, y1, grid.width()};
#if defined(__SSE2__)
  if (quickHolds(p, grid)) {
    const Quick q(p);
    for (int ya = y0; ya <= y1; ya += kChunkRows) {
      const int rows = std::min(kChunkRows, y1 - ya + 1);
      if (!drawRowsQuickly(grid, p, q, ya, rows)) drawRowsExactly(grid, p, ya, rows);
    }
    return;
  }
#endif
  for (int ya = y0; ya <= y1; ya += kChunkRows) {
    drawRowsExactly(grid, p, ya, std::min(kChunkRows, y1 - ya + 1));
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
  // depend on one another, so the processor overlaps them), then the drawing, in hit order. Every
  // cell is raised to the greatest value written to it, so the hits' own cells (kHit) can be
  // marked before the ellipses are drawn.
  constexpr int kBatch = 32;
  struct Pending {
    Vec2 g;     // the hit in grid units
    int shape;  // in `shapes`
  };
  Pending batch[kBatch];
  EllipseShape shapes[kBatch + 1];  // the last batch's last one, then one for each hit at most
  bool has_area[kBatch + 1];
  EllipseAxes shape_axes{-1.0, -1.0};  // the axes the last shape was made for (none yet)
  int shape = -1;                      // the last shape
  for (size_t start = 0; start < hits.size(); start += kBatch) {
    const size_t end = std::min(hits.size(), start + kBatch);
    int n = 0, made = 0;
    if (shape >= 0) {  // the last batch's last shape, for hits with the same axes
      shapes[0] = shapes[shape];
      has_area[0] = has_area[shape];
      shape = 0;
      made = 1;
    }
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
      const EllipseAxes axes = ellipseAxes(params, inflation, sin_beam, cos_beam);
      // All ellipses share the heading; at rest, or turning without driving, their axes too.
      if (axes.along != shape_axes.along || axes.across != shape_axes.across) {
        shape_axes = axes;
        shape = made++;
        has_area[shape] = makeShape(axes, cs, c, s, &shapes[shape]);
      }
      const Vec2 g = grid.toGrid(p);  // grid.cellAt(p) is its floor
      batch[n++] = {g, shape};
      if (ellipses != nullptr) ellipses->push_back({p, axes, robot.theta});
#if defined(__SSE2__)
      const __m128i cell = floorToInt2(_mm_loadu_pd(g.data()));
      const Cell hit_cell{_mm_cvtsi128_si32(cell), _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 1))};
#else
      const Cell hit_cell{static_cast<int>(std::floor(g.x())),
                          static_cast<int>(std::floor(g.y()))};
#endif
      if (grid.contains(hit_cell)) grid.set(hit_cell, kHit);
    }
    for (int k = 0; k < n; ++k) {
      if (has_area[batch[k].shape]) drawShape(grid, batch[k].g, shapes[batch[k].shape]);
    }
  }
}

}  // namespace colav::core
