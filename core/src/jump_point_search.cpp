#include "colav/core/jump_point_search.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace colav::core {
namespace {
constexpr double kSqrt2 = 1.4142135623730951;
// Totals this close are the same (sums of 1 and sqrt(2) in another order).
constexpr double kTie = 1e-10;
// The eight moves, straight first (as GridAStar's), and the move of a step (dx, dy).
constexpr int kDx[8] = {1, -1, 0, 0, 1, -1, 1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, 1, -1, -1};
constexpr int kMoveOf[3][3] = {{7, 3, 6}, {1, -1, 0}, {5, 2, 4}};  // [dy + 1][dx + 1]
inline int moveOf(int dx, int dy) { return kMoveOf[dy + 1][dx + 1]; }
inline int sign(int v) { return (v > 0) - (v < 0); }

// Transposes a 64 x 64 bit matrix in place: bit j of a[i] and bit i of a[j] trade places (each
// round swaps the off-diagonal blocks of every 2j x 2j block).
template <int J>
inline void transposeRound(std::uint64_t* a, std::uint64_t m) {
  for (int base = 0; base < 64; base += 2 * J) {
    for (int k = base; k < base + J; ++k) {  // contiguous runs: the compiler vectorises them
      const std::uint64_t t = ((a[k] >> J) ^ a[k + J]) & m;
      a[k] ^= t << J;
      a[k + J] ^= t;
    }
  }
}

void transpose64(std::uint64_t* a) {
  transposeRound<32>(a, 0x00000000ffffffffull);
  transposeRound<16>(a, 0x0000ffff0000ffffull);
  transposeRound<8>(a, 0x00ff00ff00ff00ffull);
  transposeRound<4>(a, 0x0f0f0f0f0f0f0f0full);
  transposeRound<2>(a, 0x3333333333333333ull);
  transposeRound<1>(a, 0x5555555555555555ull);
}

// Packs `count` bytes, each 0 or 1, into `words` words: bit b of word k is byte 64 k + b. The
// bytes are read in whole words' worth, up to 63 beyond `count`.
void packRow(const std::uint8_t* bytes, int count, std::uint64_t* bits, int words) {
  for (int k = 0; k < words; ++k) {
    const std::uint8_t* p = bytes + 64 * k;
    std::uint64_t word = 0;
#if defined(__SSE2__)
    for (int q = 0; q < 4; ++q) {  // bit 0 of each byte up to bit 7, then one bit a byte
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * q));
      const auto mask = static_cast<unsigned>(_mm_movemask_epi8(_mm_slli_epi16(v, 7)));
      word |= static_cast<std::uint64_t>(mask) << (16 * q);
    }
#else
    for (int b = 0; b < 64; ++b) word |= static_cast<std::uint64_t>(p[b] & 1u) << b;
#endif
    const int left = count - 64 * k;
    if (left < 64) word &= (1ull << left) - 1;
    bits[k] = word;
  }
}

// Along a line of bits (a row or a column, one bit a cell), from position p towards higher
// positions: the first position where the line is blocked, where one of its two side lines
// turns from blocked (one back) to passable (here), or `goal` (-1: none). The line ends in a
// blocked cell, so there always is one.
int scanUp(const std::uint64_t* line, const std::uint64_t* left, const std::uint64_t* right,
           int p, int goal) {
  int k = (p + 1) >> 6;
  std::uint64_t keep = ~0ull << ((p + 1) & 63);
  for (;; ++k, keep = ~0ull) {
    const std::uint64_t a = left[k], b = right[k];
    const std::uint64_t a_back = (a << 1) | (k > 0 ? left[k - 1] >> 63 : 0);
    const std::uint64_t b_back = (b << 1) | (k > 0 ? right[k - 1] >> 63 : 0);
    std::uint64_t events = ~line[k] | (a & ~a_back) | (b & ~b_back);
    if ((goal >> 6) == k) events |= 1ull << (goal & 63);
    events &= keep;
    if (events != 0) return k * 64 + std::countr_zero(events);
  }
}

// The same towards lower positions (the line starts with a blocked cell).
int scanDown(const std::uint64_t* line, const std::uint64_t* left, const std::uint64_t* right,
             int words, int p, int goal) {
  int k = (p - 1) >> 6;
  std::uint64_t keep = ~0ull >> (63 - ((p - 1) & 63));
  for (;; --k, keep = ~0ull) {
    const std::uint64_t a = left[k], b = right[k];
    const std::uint64_t a_back = (a >> 1) | (k + 1 < words ? left[k + 1] << 63 : 0);
    const std::uint64_t b_back = (b >> 1) | (k + 1 < words ? right[k + 1] << 63 : 0);
    std::uint64_t events = ~line[k] | (a & ~a_back) | (b & ~b_back);
    if (goal >= 0 && (goal >> 6) == k) events |= 1ull << (goal & 63);
    events &= keep;
    if (events != 0) return k * 64 + 63 - std::countl_zero(events);
  }
}

// The heap's order: the node that goes first is the greater, so that std::push_heap keeps it on
// top. On equal f, the node nearer the goal goes first.
inline bool after(double fa, float ha, double fb, float hb) {
  return fa > fb || (fa == fb && ha > hb);
}
}  // namespace

void JumpPointSearch::prepare(const OccupancyGrid& grid) {
  const int w = grid.width() + 2, h = grid.height() + 2;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (w != width_ || h != height_) {
    width_ = w;
    height_ = h;
    passable_.assign(n + 64, 0);  // packRow reads up to 63 bytes beyond the last row
    state_.assign(n, 0);
    g_.assign(n, 0.0);
    parent_.assign(n, 0);
    generation_ = 0;
    heap_.reserve(n);
  }
  if (++generation_ >= (1u << (31 - kMoveBits))) {  // the stamps would wrap: start over
    std::fill(state_.begin(), state_.end(), 0u);
    generation_ = 1;
  }
  std::uint8_t* pass = passable_.data();
  copyPassablePadded(grid, pass);
  // The bits: rows packed from the bytes, columns by transposing 64 x 64 blocks of them.
  const int rw = (w + 63) / 64, cw = (h + 63) / 64;
  row_words_ = rw;
  col_words_ = cw;
  rows_.resize(static_cast<size_t>(h) * static_cast<size_t>(rw));  // each word written below
  cols_.resize(static_cast<size_t>(w) * static_cast<size_t>(cw));
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = pass + static_cast<size_t>(y) * w;
    std::uint64_t* bits = rows_.data() + static_cast<size_t>(y) * rw;
    packRow(row, w, bits, rw);
  }
  std::uint64_t block[64];
  for (int by = 0; by < cw; ++by) {
    for (int bx = 0; bx < rw; ++bx) {
      for (int i = 0; i < 64; ++i) {
        const int y = 64 * by + i;
        block[i] = y < h ? rows_[static_cast<size_t>(y) * rw + bx] : 0;
      }
      transpose64(block);
      for (int j = 0; j < 64 && 64 * bx + j < w; ++j) {
        cols_[static_cast<size_t>(64 * bx + j) * cw + by] = block[j];
      }
    }
  }
  heap_.clear();
}

void JumpPointSearch::setPassable(int cell) {
  passable_[static_cast<size_t>(cell)] = 1;
  const int y = cell / width_, x = cell - y * width_;
  rows_[static_cast<size_t>(y) * row_words_ + (x >> 6)] |= 1ull << (x & 63);
  cols_[static_cast<size_t>(x) * col_words_ + (y >> 6)] |= 1ull << (y & 63);
}

void JumpPointSearch::heapPush(Node n) {
  heap_.push_back(n);
  std::push_heap(heap_.begin(), heap_.end(),
                 [](const Node& a, const Node& b) { return after(a.f, a.h, b.f, b.h); });
}

void JumpPointSearch::heapPop() {
  std::pop_heap(heap_.begin(), heap_.end(),
                [](const Node& a, const Node& b) { return after(a.f, a.h, b.f, b.h); });
  heap_.pop_back();
}

AStarResult JumpPointSearch::search(const OccupancyGrid& grid, Cell start, Cell goal,
                                    Heuristic heuristic, std::vector<Cell>& path,
                                    double max_total) {
  path.clear();
  Run& run = run_;
  run.mode = Mode::kNone;
  if (!grid.contains(start) || grid.width() == 0) return {};
  run.grid = &grid;
  run.start_cell = start;
  run.goal_cell = goal;
  run.heuristic = heuristic;
  run.expansions = 0;
  if (heuristic != Heuristic::kOctile) return fallBack(max_total, path);
  if (grid.width() + 2 != width_ || grid.height() + 2 != height_) {
    // Size GridAStar's buffers too (a search that ends at once): a search that falls back to
    // it later allocates nothing either.
    (void)fallback_.search(grid, start, start, heuristic, path);
    path.clear();
  }
  prepare(grid);
  const int w = width_;
  auto padded = [w](Cell c) { return (c.y + 1) * w + (c.x + 1); };
  run.mode = Mode::kJumps;
  run.start = padded(start);
  run.goal = grid.contains(goal) ? padded(goal) : -1;
  run.gx = goal.x + 1;
  run.gy = goal.y + 1;
  run.has_exit = false;
  // The start is a passable cell for this search wherever the robot stands.
  const int s = run.start;
  setPassable(s);
  state_[static_cast<size_t>(s)] = ((2 * generation_) << kMoveBits) | kNoMove;
  g_[static_cast<size_t>(s)] = 0.0;
  const double hs = gridHeuristic(heuristic, start.x + 1 - run.gx, start.y + 1 - run.gy);
  heapPush({hs, static_cast<float>(hs), s});
  run.best = s;
  const std::int64_t dx = start.x + 1 - run.gx, dy = start.y + 1 - run.gy;
  run.best_dist = dx * dx + dy * dy;
  run.best_g = 0.0;
  return proceed(max_total, path);
}

AStarResult JumpPointSearch::resume(std::vector<Cell>& path, double max_total) {
  path.clear();
  switch (run_.mode) {
    case Mode::kJumps:
      return proceed(max_total, path);
    case Mode::kFallback: {
      AStarResult r = fallback_.resume(path, max_total);
      r.expansions += run_.expansions;
      if (!r.gave_up) run_.mode = Mode::kNone;
      return r;
    }
    case Mode::kNone:
      break;
  }
  return {};
}

// GridAStar's search from the start, given the bound of this call (a search resumed to a bound
// gives the same answer as one search with that bound).
AStarResult JumpPointSearch::fallBack(double max_total, std::vector<Cell>& path) {
  Run& run = run_;
  AStarResult r = fallback_.search(*run.grid, run.start_cell, run.goal_cell, run.heuristic, path,
                                   max_total);
  r.expansions += run.expansions;
  run.mode = r.gave_up ? Mode::kFallback : Mode::kNone;
  return r;
}

void JumpPointSearch::offerExit(int via, int cell, int x, int y, double g) {
  Run& run = run_;
  const double f = g + gridHeuristic(run.heuristic, x - run.gx, y - run.gy);
  // Of ways out of the same total, the one that goes further inside the grid (as GridAStar's
  // do: it follows the last successor of equal f first, a diagonal before a straight one).
  if (run.has_exit && (f > run.exit_f + kTie || (f >= run.exit_f - kTie && g <= run.exit_g))) {
    return;
  }
  run.has_exit = true;
  run.exit_f = f;
  run.exit_g = g;
  run.exit_from = run.expanding;
  run.exit_via = via;
  run.exit_cell = cell;
}

// From `o` (at x, y, reached at cost g) straight along (dx, dy), 64 cells a step on the bits:
// the first jump point, or -1 at an obstacle. A cell is one where the cell beside it, on either
// side, is passable while the one beside the cell before it is not: a way turning round the end
// of that obstacle starts here and nowhere sooner (the diagonal past the obstacle's corner is
// not a move).
int JumpPointSearch::jumpStraight(int o, int x, int y, int dx, int dy, double g) {
  const Run& run = run_;
  const bool across = dy == 0;  // along a row
  const int dir = across ? dx : dy;
  const int p = across ? x : y;     // the position along the line
  const int line = across ? y : x;  // which line
  const int words = across ? row_words_ : col_words_;
  const std::uint64_t* bits = (across ? rows_.data() : cols_.data()) + line * words;
  const int goal = run.goal >= 0 && (across ? run.gy : run.gx) == line ? (across ? run.gx : run.gy)
                                                                      : -1;
  const int e = dir > 0 ? scanUp(bits, bits - words, bits + words, p, goal)
                        : scanDown(bits, bits - words, bits + words, words, p, goal);
  const bool blocked = ((bits[e >> 6] >> (e & 63)) & 1u) == 0;
  if (run.goal < 0) {
    // The run's first border cell: its next cell on a border line, else the line's last cell.
    const int length = across ? width_ : height_, lines = across ? height_ : width_;
    const int border = line == 1 || line == lines - 2 ? p + dir : (dir > 0 ? length - 2 : 1);
    const int n = (border - p) * dir, reach = (e - p) * dir;
    if (n >= 1 && (n < reach || (n == reach && !blocked))) {
      const int bx = across ? border : x, by = across ? y : border;
      offerExit(o, by * width_ + bx, bx, by, g + n);
    }
  }
  if (blocked) return -1;
  return across ? y * width_ + e : e * width_ + x;
}

// From `o` diagonally along (dx, dy): the first cell whose straight runs along dx or dy find a
// jump point (or the goal), or -1 where the next diagonal step is not a move.
int JumpPointSearch::jumpDiagonal(int o, int x, int y, int dx, int dy, double g) {
  const std::uint8_t* pass = passable_.data();
  const int w = width_;
  const int t = run_.goal;
  bool exits = t < 0;
  for (int v = o, n = 1;; ++n) {
    if (!pass[v + dx] || !pass[v + dy * w] || !pass[v + dx + dy * w]) return -1;
    v += dx + dy * w;
    x += dx;
    y += dy;
    const double gv = g + n * kSqrt2;
    if (exits && isBorder(x, y)) {
      offerExit(v, v, x, y, gv);
      exits = false;
    }
    if (v == t) return v;
    if (jumpStraight(v, x, y, dx, 0, gv) >= 0 || jumpStraight(v, x, y, 0, dy, gv) >= 0) return v;
  }
}

void JumpPointSearch::relax(int u, int v, int move, double gv) {
  const std::uint32_t open = (2 * generation_) << kMoveBits, closed = open + (1u << kMoveBits);
  const size_t k = static_cast<size_t>(v);
  const std::uint32_t sv = state_[k];
  if (sv >= closed) return;
  if (sv >= open && g_[k] <= gv) return;
  state_[k] = open | static_cast<std::uint32_t>(move);
  g_[k] = gv;
  parent_[k] = u;
  const int vy = v / width_, vx = v - vy * width_;
  const double hv = gridHeuristic(run_.heuristic, vx - run_.gx, vy - run_.gy);
  heapPush({gv + hv, static_cast<float>(hv), v});
}

// Scans from jump point u along its natural and forced moves and pushes what the scans find.
void JumpPointSearch::expand(int u) {
  const std::uint8_t* pass = passable_.data();
  const int w = width_;
  const std::uint32_t move = state_[static_cast<size_t>(u)] & kMoveMask;
  unsigned moves = 0;
  if (move == kNoMove) {
    moves = 0xffu;  // the start: every way
  } else {
    const int dx = kDx[move], dy = kDy[move];
    moves = 1u << move;
    if (dx != 0 && dy != 0) {  // diagonal: on, and its two straight parts; nothing is forced
      moves |= (1u << moveOf(dx, 0)) | (1u << moveOf(0, dy));
    } else {
      // Straight: the side cell passable where the one beside the cell behind is not forces
      // the turn towards it and the diagonal beyond (the diagonal is scanned only where it is
      // a move).
      const int step = dx + dy * w, side = dy == 0 ? w : 1;
      for (int s = -1; s <= 1; s += 2) {
        if (pass[u + s * side] && !pass[u + s * side - step]) {
          const int sx = dy == 0 ? 0 : s, sy = dy == 0 ? s : 0;
          moves |= (1u << moveOf(sx, sy)) | (1u << moveOf(dx + sx, dy + sy));
        }
      }
    }
  }
  run_.expanding = u;
  const int uy = u / w, ux = u - uy * w;
  const double gu = g_[static_cast<size_t>(u)];
  for (int k = 0; k < 8; ++k) {
    if ((moves & (1u << k)) == 0) continue;
    const int dx = kDx[k], dy = kDy[k];
    const int v = k < 4 ? jumpStraight(u, ux, uy, dx, dy, gu) : jumpDiagonal(u, ux, uy, dx, dy, gu);
    if (v < 0) continue;
    const int vy = v / w, vx = v - vy * w;
    const int n = std::max(std::abs(vx - ux), std::abs(vy - uy));
    relax(u, v, k, gu + n * (k < 4 ? 1.0 : kSqrt2));
  }
}

AStarResult JumpPointSearch::proceed(double max_total, std::vector<Cell>& path) {
  AStarResult result;
  Run& run = run_;
  const int w = width_;
  const std::uint32_t open = (2 * generation_) << kMoveBits, closed = open + (1u << kMoveBits);
  bool exited = false;
  while (true) {
    // The least of the open list and the best way out so far (h 0: first on equal f).
    const bool have_node = !heap_.empty();
    if (!have_node && !run.has_exit) {
      // The jump points ran out: the goal is unreachable (or a bound would have stopped at a
      // cell between jump points). GridAStar knows the nearest reachable cell.
      return fallBack(max_total, path);
    }
    // Nodes of the best way out's total are expanded first: they may offer one of the same
    // total further in.
    const bool take_exit = run.has_exit && (!have_node || run.exit_f < heap_.front().f - kTie);
    const double f = take_exit ? run.exit_f : heap_.front().f;
    if (f > max_total && !(run.has_exit && run.exit_f <= max_total)) {
      result.gave_up = true;  // every way left costs more (f never falls)
      break;
    }
    if (f > max_total) {  // only nodes of about the way out's total and above the bound are left
      exited = true;
      result.reached_goal = true;
      break;
    }
    if (take_exit) {
      exited = true;
      result.reached_goal = true;
      break;
    }
    const int u = heap_.front().index;
    heapPop();
    const size_t ku = static_cast<size_t>(u);
    if (state_[ku] >= closed) continue;  // stamps of earlier searches are all below `open`
    state_[ku] += 1u << kMoveBits;
    ++run.expansions;
    if (u == run.goal) {
      run.best = u;
      result.reached_goal = true;
      break;
    }
    const int uy = u / w, ux = u - uy * w;
    const double gu = g_[ku];
    const std::int64_t dx = ux - run.gx, dy = uy - run.gy;
    const std::int64_t dist = dx * dx + dy * dy;
    if (dist < run.best_dist || (dist == run.best_dist && gu < run.best_g)) {
      run.best = u;
      run.best_dist = dist;
      run.best_g = gu;
    }
    if (run.goal < 0 && isBorder(ux, uy)) {
      run.expanding = u;
      offerExit(u, u, ux, uy, gu);
    }
    expand(u);
  }
  if (!result.gave_up) run.mode = Mode::kNone;

  result.expansions = run.expansions;
  result.found = true;
  result.left_grid = exited;
  int from = run.best;
  if (exited) {
    result.cost = run.exit_g;
    result.total = run.exit_f;
    trace(run.exit_cell, run.exit_via, path);
    path.pop_back();
    trace(run.exit_via, run.exit_from, path);
    path.pop_back();
    from = run.exit_from;
  } else {
    result.cost = g_[static_cast<size_t>(from)];
    result.total = result.cost;
  }
  for (int v = from;;) {
    const std::uint32_t move = state_[static_cast<size_t>(v)] & kMoveMask;
    if (move == kNoMove) {
      path.push_back({v % w - 1, v / w - 1});
      break;
    }
    const int p = parent_[static_cast<size_t>(v)];
    trace(v, p, path);
    path.pop_back();
    v = p;
  }
  std::reverse(path.begin(), path.end());
  result.end = path.back();
  return result;
}

// Appends the cells from `from` to `to` (both included), a straight or diagonal run.
void JumpPointSearch::trace(int from, int to, std::vector<Cell>& path) const {
  const int w = width_;
  int x = from % w, y = from / w;
  const int tx = to % w, ty = to / w;
  const int sx = sign(tx - x), sy = sign(ty - y);
  path.push_back({x - 1, y - 1});
  while (x != tx || y != ty) {
    x += sx;
    y += sy;
    path.push_back({x - 1, y - 1});
  }
}

}  // namespace colav::core
