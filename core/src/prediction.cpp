#include "colav/core/prediction.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace colav::core {

void movingDiscs(const Params& params, std::span<const Track> tracks,
                 std::vector<MovingDisc>& out) {
  out.clear();
  for (const Track& t : tracks) {
    if (!t.moving || !t.position.allFinite() || !t.velocity.allFinite()) continue;
    // The larger axis of the velocity's covariance (closed form for a symmetric 2x2).
    const Eigen::Matrix2d& c = t.velocity_covariance;
    const double mean = 0.5 * (c(0, 0) + c(1, 1));
    const double dev = std::hypot(0.5 * (c(0, 0) - c(1, 1)), c(0, 1));
    const double sigma = std::sqrt(std::max(mean + dev, 0.0));
    MovingDisc d;
    d.position = t.position;
    d.velocity = t.velocity;
    d.radius = std::max(t.radius, 0.0) + params.predict_margin_m;
    d.growth_mps = std::isfinite(sigma) ? std::min(sigma, 1.0) : 1.0;
    d.horizon_s = params.predict_horizon_s;
    d.turn_radps = std::isfinite(t.turn_rate_radps) ? t.turn_rate_radps : 0.0;
    out.push_back(d);
  }
}

void stampPredicted(std::span<const MovingDisc> discs, double grow, OccupancyGrid& grid) {
  const double cell = grid.cellSize();
  const double half_diagonal = 0.5 * std::sqrt(2.0) * cell;  // a cell counts when touched
  for (const MovingDisc& d : discs) {
    const Vec2 a = d.position;
    const Vec2 b = d.at(d.horizon_s);
    const double reach = d.radiusAt(d.horizon_s) + grow + half_diagonal;
    const Cell lo = grid.cellAt({std::min(a.x(), b.x()) - reach, std::min(a.y(), b.y()) - reach});
    const Cell hi = grid.cellAt({std::max(a.x(), b.x()) + reach, std::max(a.y(), b.y()) + reach});
    const int x0 = std::max(lo.x, 0), y0 = std::max(lo.y, 0);
    const int x1 = std::min(hi.x, grid.width() - 1), y1 = std::min(hi.y, grid.height() - 1);
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (grid.at(x, y) >= kOccupied) continue;
        const Vec2 q = grid.center({x, y});
        // The time the disc passes nearest the cell; the radius it has then (it grows with
        // time, so the cell is also tested against the far end's).
        const double s = len2 > 1e-12 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const double t = s * d.horizon_s;
        const double near = (q - (a + s * ab)).norm() - d.radiusAt(t);
        const double far = (q - b).norm() - d.radiusAt(d.horizon_s);
        if (std::min(near, far) <= grow + half_diagonal) grid.set(x, y, kOccupied);
      }
    }
  }
}

}  // namespace colav::core
