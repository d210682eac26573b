#include "colav/core/tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

namespace colav::core {

namespace {

// Wraps an angle within a turn of (-pi, pi] (cheaper than wrapAngle's remainder).
double wrapNear(double a) {
  if (a > M_PI) a -= 2 * M_PI;
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

bool validRange(double r, double max_range) {
  return std::isfinite(r) && r > 0.0 && r <= max_range;
}

// Combined extent of two clusters, from their end hits (a lower bound of the true diameter that
// is exact for arcs and segments).
double joinedExtent(const Tracker::Cluster& a, const Tracker::Cluster& b) {
  return std::max({2.0 * a.radius, 2.0 * b.radius, (b.last - a.first).norm(),
                   (b.first - a.first).norm(), (b.last - a.last).norm(),
                   (b.first - a.last).norm()});
}

// |cos| of the angle between two directions (0 when either is too short to have one).
double alignment(const Vec2& u, const Vec2& v) {
  const double nu = u.norm(), nv = v.norm();
  if (nu < 1e-6 || nv < 1e-6) return 0.0;
  return std::abs(u.dot(v)) / (nu * nv);
}

}  // namespace

Tracker::Tracker(const TrackerParams& params) : params_(params) {
  const auto tracks = static_cast<size_t>(std::max(params_.max_tracks, 1));
  const auto clusters = static_cast<size_t>(std::max(params_.max_clusters, 1));
  states_.reserve(tracks);
  out_.reserve(tracks);
  clusters_.reserve(clusters);
  cluster_track_.reserve(clusters);
  track_cluster_.reserve(tracks);
  pairs_.reserve(8 * tracks);
  past_.resize(12);
  reset();
}

void Tracker::reset() {
  states_.clear();
  out_.clear();
  clusters_.clear();
  pairs_.clear();
  for (auto& p : past_) p.stamp = -1e300;
  started_ = false;
  last_stamp_ = 0.0;
  next_id_ = 1;
}

// ---------------------------------------------------------------------------------------------
// Segmentation: valid hits in scan order, cut where neighbours are farther apart than the
// adaptive breakpoint distance; the pieces of one straight surface are joined again, clusters a
// person's legs apart are merged, and clusters wider than max_diameter_m are static structure.

void Tracker::segment(const LaserScan& scan, const Pose2& laser) {
  clusters_.clear();
  beams_.clear();
  const size_t n = std::min(scan.ranges.size(), scan.angles.size());
  if (beams_.capacity() < n) beams_.reserve(n);
  const double max_range = params_.max_range_m > 0.0
                               ? std::min(params_.max_range_m, scan.max_range_m)
                               : scan.max_range_m;
  const double c = std::cos(laser.theta), s = std::sin(laser.theta);
  const double lambda = params_.breakpoint_lambda_rad;
  // The angle between two beams (joined's), at most one dropped beam apart.
  auto gapAngle = [](double a, double b) {
    double dphi = std::abs(b - a);
    if (dphi > M_PI) dphi = std::abs(wrapAngle(dphi));
    return dphi;
  };
  // A laser's beam angles are the same scan after scan: their trigonometry is computed when
  // they change (the same functions of the same doubles: the same values).
  if (trig_angles_.size() != n || trig_lambda_ != lambda ||
      std::memcmp(trig_angles_.data(), scan.angles.data(), n * sizeof(double)) != 0) {
    trig_angles_.assign(scan.angles.begin(), scan.angles.begin() + static_cast<std::ptrdiff_t>(n));
    trig_lambda_ = lambda;
    beam_cos_.resize(n);
    beam_sin_.resize(n);
    gap_sin_.resize(2 * n);
    gap_rest_sin_.resize(2 * n);
    for (size_t i = 0; i < n; ++i) {
      beam_cos_[i] = std::cos(trig_angles_[i]);
      beam_sin_[i] = std::sin(trig_angles_[i]);
      for (size_t skip = 0; skip < 2; ++skip) {
        const double dphi = gapAngle(trig_angles_[i], trig_angles_[(i + 1 + skip) % n]);
        gap_sin_[2 * i + skip] = std::sin(dphi);
        gap_rest_sin_[2 * i + skip] = std::sin(lambda - dphi);
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const double r = scan.ranges[i];
    if (!validRange(r, max_range) || !std::isfinite(scan.angles[i])) continue;
    const double a = scan.angles[i];
    const Vec2 local{r * beam_cos_[i], r * beam_sin_[i]};
    beams_.push_back(
        {Vec2{laser.x + c * local.x() - s * local.y(), laser.y + s * local.x() + c * local.y()}, r,
         a, static_cast<int>(i)});
  }
  const int m = static_cast<int>(beams_.size());
  if (m == 0) return;
  // A full circle's last beam neighbours its first.
  const bool full =
      n >= 3 &&
      std::abs(wrapAngle(scan.angles[n - 1] + (scan.angles[1] - scan.angles[0]) - scan.angles[0])) <
          1e-6;
  auto joined = [&](const Beam& p, const Beam& q) {
    // At most one dropped beam between two neighbours of a cluster (dark clothing, say).
    int skipped = q.index - p.index - 1;
    if (skipped < 0) skipped += static_cast<int>(n);
    if (skipped > 1) return false;
    const double dphi = gapAngle(p.angle, q.angle);
    if (dphi >= lambda) return false;
    // q is beam p.index + 1 + skipped (around the circle): the sines of this dphi, computed.
    const size_t gap = 2 * static_cast<size_t>(p.index) + static_cast<size_t>(skipped);
    const double limit = std::max(params_.min_gap_m,
                                  std::min(p.range, q.range) * gap_sin_[gap] / gap_rest_sin_[gap] +
                                      3.0 * params_.range_sigma_m);
    return (q.point - p.point).squaredNorm() <= limit * limit;
  };
  // Start after a break so that no cluster straddles the scan's ends (unless none breaks).
  int start = 0;
  if (full) {
    start = -1;
    for (int k = 0; k < m; ++k) {
      if (!joined(beams_[static_cast<size_t>((k + m - 1) % m)], beams_[static_cast<size_t>(k)])) {
        start = k;
        break;
      }
    }
    if (start < 0) start = 0;
  }
  const auto cap = static_cast<size_t>(std::max(params_.max_clusters, 1));
  const double cos_line = std::cos(params_.line_merge_angle_rad);
  auto close = [&](int first, int count) {
    if (clusters_.size() >= cap) return;
    Cluster cl;
    cl.begin = first;
    cl.end = first + count;  // indices modulo m
    cl.points = count;
    const Beam& b0 = beams_[static_cast<size_t>(first % m)];
    const Beam& b1 = beams_[static_cast<size_t>((first + count - 1) % m)];
    cl.first = b0.point;
    cl.last = b1.point;
    Vec2 sum = Vec2::Zero();
    double ext = 0.0;
    for (int k = 0, at = first % m; k < count; ++k, at = at + 1 == m ? 0 : at + 1) {
      const Vec2& p = beams_[static_cast<size_t>(at)].point;  // (first + k) % m
      sum += p;
      ext = std::max({ext, (p - cl.first).squaredNorm(), (p - cl.last).squaredNorm()});
    }
    cl.centroid = sum / count;
    cl.radius = 0.5 * std::sqrt(ext);
    // Occluded, or cut short: the neighbouring hit across a break is nearer (something in front),
    // or lies along the cluster's line (a surface that goes on, seen too obliquely to be
    // sampled densely), or the field of view ends here. Either way the cluster's end is not the
    // obstacle's end and slides as the robot or the occluder moves.
    auto cut = [&](const Beam& edge, const Vec2& outward, int neighbour, bool at_scan_edge) {
      if (at_scan_edge) return true;
      const Beam& nb = beams_[static_cast<size_t>((neighbour % m + m) % m)];
      int gap = std::abs(nb.index - edge.index);
      gap = std::min(gap, static_cast<int>(n) - gap);
      if (gap > 2 || &nb == &edge) return false;
      if (nb.range < edge.range - 0.1) return true;
      const Vec2 step = nb.point - edge.point;
      return outward.norm() > 0.1 && step.norm() <= params_.line_merge_gap_m &&
             step.dot(outward) > 0.0 && alignment(step, outward) >= cos_line;
    };
    const bool wraps = full;
    cl.cut_first = cut(b0, b0.point - b1.point, first - 1, !wraps && b0.index == 0);
    cl.cut_last =
        cut(b1, b1.point - b0.point, first + count, !wraps && b1.index == static_cast<int>(n) - 1);
    // A cluster of every hit of a full turn closes on itself: it has no ends. One of every hit
    // of a partial scan has its own (the only thing in view, say), cut only where they touch
    // the field of view's edges, as above.
    if (count == m && full) cl.cut_first = cl.cut_last = false;
    cl.occluded = cl.cut_first || cl.cut_last;
    clusters_.push_back(cl);
  };
  int first = start, count = 1;
  for (int k = 1; k < m; ++k) {
    // (start + k - 1) % m and (start + k) % m, without a division per beam (both below 2m).
    const int prev = start + k - 1 < m ? start + k - 1 : start + k - 1 - m;
    const int cur = start + k < m ? start + k : start + k - m;
    const bool linked = (full || cur > prev) &&
                        joined(beams_[static_cast<size_t>(prev)], beams_[static_cast<size_t>(cur)]);
    if (linked) {
      ++count;
    } else {
      close(first, count);
      first = start + k;
      count = 1;
    }
  }
  close(first, count);

  // Pieces of one straight surface (a wall seen at a grazing angle splits at every beam pair)
  // join again when the gap between them runs along both.
  auto absorb = [&](Cluster& a, const Cluster& b) {  // b follows a in scan order
    const double ext = joinedExtent(a, b);
    a.centroid = (a.centroid * a.points + b.centroid * b.points) / (a.points + b.points);
    a.points += b.points;
    a.last = b.last;
    a.end = b.end;
    a.radius = 0.5 * ext;
    a.cut_last = b.cut_last;
    a.occluded = a.cut_first || a.cut_last;
  };
  size_t w = 0;
  for (size_t k = 0; k < clusters_.size(); ++k) {
    Cluster& cur = clusters_[k];
    if (w > 0) {
      Cluster& prev = clusters_[w - 1];
      const Vec2 gap = cur.first - prev.last;
      if (gap.norm() <= params_.line_merge_gap_m && prev.radius > 0.05 && cur.radius > 0.05 &&
          alignment(gap, prev.last - prev.first) >= cos_line &&
          alignment(gap, cur.last - cur.first) >= cos_line) {
        absorb(prev, cur);
        continue;
      }
    }
    if (w != k) clusters_[w] = cur;
    ++w;
  }
  clusters_.resize(w);
  for (auto& cl : clusters_) cl.structure = 2.0 * cl.radius > params_.max_diameter_m;

  // A person's legs: two small clusters a step apart, with the background seen between them (so
  // not neighbours in scan order: look a few clusters ahead).
  for (size_t k = 0; k < clusters_.size(); ++k) {
    Cluster& a = clusters_[k];
    if (a.structure || a.points == 0) continue;
    for (size_t j = k + 1; j < clusters_.size() && j <= k + 4; ++j) {
      Cluster& b = clusters_[j];
      if (b.structure || b.points == 0) continue;
      const double gap = std::min(
          {(b.first - a.last).norm(), (b.centroid - a.centroid).norm() - a.radius - b.radius});
      if (gap > params_.merge_gap_m || joinedExtent(a, b) > params_.merge_max_diameter_m) continue;
      absorb(a, b);
      b.points = 0;  // absorbed
    }
  }
  w = 0;
  for (size_t k = 0; k < clusters_.size(); ++k) {
    if (clusters_[k].points < params_.min_points) continue;
    if (w != k) clusters_[w] = clusters_[k];
    ++w;
  }
  clusters_.resize(w);
  // The hits lie on the near side: the centre is behind their mean, pi/4 of the radius for an
  // arc seen whole from afar.
  const Vec2 origin{laser.x, laser.y};
  for (auto& cl : clusters_) {
    const Vec2 ray = cl.centroid - origin;
    const double d = ray.norm();
    cl.center = d > 1e-6 ? Vec2(cl.centroid + ray * (0.25 * M_PI * cl.radius / d)) : cl.centroid;
  }
}

// ---------------------------------------------------------------------------------------------
// Filter.

void Tracker::predict(State& s, double dt) const {
  if (dt <= 0.0) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt;
  F(1, 3) = dt;
  s.x = F * s.x;
  // Discrete white-noise acceleration.
  const double q = params_.accel_noise_mps2 * params_.accel_noise_mps2;
  const double dt2 = dt * dt, dt3 = dt2 * dt / 2.0, dt4 = dt2 * dt2 / 4.0;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = dt4 * q;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = dt3 * q;
  Q(2, 2) = Q(3, 3) = dt2 * q;
  s.P = F * s.P * F.transpose() + Q;
  // No obstacle we track is faster than a running person: the velocity's uncertainty stops
  // growing at a new track's (so that a coasting track's gate grows linearly, not cubically).
  const double cap = 2.0 * params_.initial_speed_sigma_mps * params_.initial_speed_sigma_mps;
  const double trace = s.P(2, 2) + s.P(3, 3);
  if (trace > cap) {
    const double f = std::sqrt(cap / trace);
    s.P.row(2) *= f;
    s.P.row(3) *= f;
    s.P.col(2) *= f;
    s.P.col(3) *= f;
  }
}

void Tracker::correct(State& s, const Vec2& z, double sigma, bool position_only) const {
  const Eigen::Matrix2d S =
      s.P.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * (sigma * sigma);
  Eigen::Matrix<double, 4, 2> K = s.P.leftCols<2>() * S.inverse();
  if (position_only) K.bottomRows<2>().setZero();  // a suboptimal gain: Joseph's form keeps P true
  s.x += K * (z - s.x.head<2>());
  // Joseph form: stays symmetric and positive.
  Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity();
  IKH.leftCols<2>() -= K;
  s.P = IKH * s.P * IKH.transpose() + K * K.transpose() * (sigma * sigma);
}

void Tracker::turnRate(State& s, double stamp) const {
  // The heading's change between updates, smoothed lightly (time constant kTauS: the filter's
  // velocity already lags a curve, a slower average lags it more), on a track that moves fast
  // enough for its heading to mean something; no turn harder than the lateral acceleration
  // max_accel_mps2 allows at its speed. A track that slows forgets it; one that coasts keeps it.
  constexpr double kTauS = 0.1;
  Track& t = s.track;
  const double speed = t.velocity.norm();
  if (!t.moving || speed < 2.0 * params_.moving_speed_mps) {
    t.turn_rate_radps = 0.0;
    s.heading_stamp = -1e300;
    return;
  }
  if (s.last_update != stamp) return;  // coasting: the heading is the prediction's
  const double heading = std::atan2(t.velocity.y(), t.velocity.x());
  const double dt = stamp - s.heading_stamp;
  if (dt > 0.0 && dt < 0.5) {
    const double cap = params_.max_accel_mps2 / speed;
    const double raw = std::clamp(wrapAngle(heading - s.heading) / dt, -cap, cap);
    t.turn_rate_radps += dt / (dt + kTauS) * (raw - t.turn_rate_radps);
  } else {
    t.turn_rate_radps = 0.0;
  }
  s.heading = heading;
  s.heading_stamp = stamp;
}

void Tracker::classify(State& s) const {
  Track& t = s.track;
  const Vec2 v = s.x.tail<2>();
  const Eigen::Matrix2d Pv = s.P.bottomRightCorner<2, 2>();
  const double speed = v.norm();
  // How far the velocity is from zero in its own uncertainty (chi-square, 2 dof), times how far
  // the speed is above the threshold.
  const double m2 = v.dot(Pv.ldlt().solve(v));
  const double evidence = std::isfinite(m2) ? 1.0 - std::exp(-0.5 * m2) : 0.0;
  const double thr = params_.moving_speed_mps;
  const double fast = std::clamp((speed - 0.5 * thr) / thr, 0.0, 1.0);
  // Free space taken recently, and a velocity measured recently: a track that only coasts (or
  // is held in place by slivers of itself) for longer than coast_hidden_s is not moving any more.
  const bool seen_moving = s.last_evidence >= s.last_update - params_.evidence_hold_s - 1e-9 &&
                           last_stamp_ - s.last_update <= params_.coast_hidden_s + 1e-9;
  const double confidence = s.confirmed ? evidence * fast * (seen_moving ? 1.0 : 0.5) : 0.0;
  t.moving_confidence = confidence;
  if (t.moving) {
    t.moving = seen_moving && confidence > params_.moving_off;
  } else {
    t.moving = seen_moving && confidence >= params_.moving_on;
  }
}

int Tracker::freeSpaceHits(const Cluster& cl, const PastScan& past) const {
  const size_t n = std::min(past.ranges.size(), past.angles.size());
  if (!past.sorted || n < 2 || beams_.empty()) return 0;
  auto free = [&](size_t i, double d) {
    const double r = past.ranges[i];
    if (std::isnan(r) || r <= 0.0) return false;  // an error proves nothing
    if (!std::isfinite(r) || r > past.max_range) return d < past.max_range;  // no return in range
    return r > d + params_.evidence_margin_m;
  };
  const int m = static_cast<int>(beams_.size());
  int count = 0;
  for (int k = cl.begin, at = cl.begin % m; k < cl.end; ++k, at = at + 1 == m ? 0 : at + 1) {
    const Vec2 rel = beams_[static_cast<size_t>(at)].point - Vec2(past.laser.x, past.laser.y);
    const double d = rel.norm();
    const double bearing = wrapNear(std::atan2(rel.y(), rel.x()) - past.laser.theta);
    const auto it =
        std::lower_bound(past.angles.begin(), past.angles.begin() + static_cast<long>(n), bearing);
    size_t i = static_cast<size_t>(it - past.angles.begin());
    if (i == n || (i > 0 && bearing - past.angles[i - 1] < past.angles[i] - bearing)) --i;
    const double spacing =
        std::abs(past.angles[std::min(i + 1, n - 1)] - past.angles[i > 0 ? i - 1 : 0]) * 0.5;
    if (std::abs(past.angles[i] - bearing) > 1.5 * spacing + 1e-9) continue;  // not in view
    // The beam and both its neighbours went past: an edge grazed by one beam is not enough.
    bool all = free(i, d);
    if (i > 0) all = all && free(i - 1, d);
    if (i + 1 < n) all = all && free(i + 1, d);
    count += all;
  }
  return count;
}

Tracker::Visibility Tracker::visibility(const State& s, const LaserScan& scan,
                                        const Pose2& laser) const {
  const size_t n = std::min(scan.ranges.size(), scan.angles.size());
  if (n < 2) return Visibility::kHidden;
  const Vec2 rel = s.x.head<2>() - Vec2(laser.x, laser.y);
  const double d = rel.norm();
  const double radius = std::max(s.track.radius, 0.05);
  if (d <= radius || d + radius > scan.max_range_m) return Visibility::kHidden;
  const double bearing = wrapNear(std::atan2(rel.y(), rel.x()) - laser.theta);
  const double half = std::asin(std::min(1.0, radius / d));
  bool in_view = false, blocked = false, occupied = false, through = false;
  auto look = [&](size_t i) {
    in_view = true;
    const double r = scan.ranges[i];
    if (!validRange(r, scan.max_range_m)) return;  // no return proves nothing
    if (r < d - radius - 0.1) {
      blocked = true;
    } else if (r <= d + radius + 0.15) {
      occupied = true;
    } else {
      through = true;
    }
  };
  if (scan_sorted_) {
    // The beams within [bearing - half, bearing + half], the interval wrapped into (-pi, pi].
    auto span = [&](double lo, double hi) {
      const auto first =
          std::lower_bound(scan.angles.begin(), scan.angles.begin() + static_cast<long>(n), lo);
      for (auto it = first; it != scan.angles.begin() + static_cast<long>(n) && *it <= hi; ++it) {
        look(static_cast<size_t>(it - scan.angles.begin()));
      }
    };
    span(bearing - half, bearing + half);
    if (bearing - half < -M_PI) span(bearing - half + 2 * M_PI, M_PI);
    if (bearing + half > M_PI) span(-M_PI - 1e-12, bearing + half - 2 * M_PI);
  } else {
    for (size_t i = 0; i < n; ++i) {
      if (std::abs(wrapAngle(scan.angles[i] - bearing)) <= half) look(i);
    }
  }
  if (!in_view || blocked || occupied)
    return occupied && !blocked ? Visibility::kOccupied : Visibility::kHidden;
  return through ? Visibility::kSeenThrough : Visibility::kHidden;
}

Vec2 Tracker::measurement(const Cluster& cl, double* sigma) const {
  // Occluded or cut short, a cluster's hits are a part of the obstacle: its centre is off by up
  // to the part's size. (Wider than that, the gate would let a coasting track take a pillar's
  // sliver rather than its own cluster.)
  *sigma = cl.occluded ? std::max(params_.measurement_sigma_m, 0.5 * cl.radius)
                       : params_.measurement_sigma_m;
  return cl.center;
}

// ---------------------------------------------------------------------------------------------

void Tracker::update(double stamp, const LaserScan& scan, const Pose2& pose) {
  if (!std::isfinite(stamp) || !pose.finite() || !scan.mount.finite()) return;
  if (started_ && stamp <= last_stamp_) return;
  if (started_ && stamp - last_stamp_ > 1.0) {  // a gap: what was seen is stale
    states_.clear();
    out_.clear();
    for (auto& p : past_) p.stamp = -1e300;
  }
  const double dt = started_ ? stamp - last_stamp_ : 0.0;
  started_ = true;
  last_stamp_ = stamp;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Pose2 laser{pose.x + c * scan.mount.x - s * scan.mount.y,
                    pose.y + s * scan.mount.x + c * scan.mount.y,
                    wrapAngle(pose.theta + scan.mount.theta)};

  {
    const size_t n = std::min(scan.ranges.size(), scan.angles.size());
    scan_sorted_ = std::is_sorted(scan.angles.begin(), scan.angles.begin() + static_cast<long>(n));
  }
  segment(scan, laser);
  for (auto& st : states_) predict(st, dt);
  // The earliest kept scan within the evidence baseline.
  const PastScan* past = nullptr;
  for (const auto& p : past_) {
    if (p.stamp < stamp && p.stamp >= stamp - params_.evidence_baseline_s - 1e-6 &&
        (past == nullptr || p.stamp < past->stamp)) {
      past = &p;
    }
  }

  // Gate and cost every track-cluster pair; assign greedily by increasing Mahalanobis distance.
  const int nt = static_cast<int>(states_.size()), nc = static_cast<int>(clusters_.size());
  track_cluster_.assign(static_cast<size_t>(nt), -1);
  cluster_track_.assign(static_cast<size_t>(nc), -1);
  pairs_.clear();
  for (int i = 0; i < nt; ++i) {
    const State& st = states_[static_cast<size_t>(i)];
    // How far it can have gone since it was last corrected: on at its speed, accelerating at
    // most max_accel_mps2, never faster than max_speed_mps.
    const double since = stamp - st.last_anchor;
    const double reach =
        std::min(params_.max_speed_mps * since,
                 st.x.tail<2>().norm() * since + 0.5 * params_.max_accel_mps2 * since * since) +
        params_.gate_margin_m;
    const Vec2 p = st.x.head<2>();
    for (int j = 0; j < nc; ++j) {
      const Cluster& cl = clusters_[static_cast<size_t>(j)];
      if (cl.structure) continue;
      double sigma = 0.0;
      const Vec2 dz = measurement(cl, &sigma) - p;
      const double bound = reach + cl.radius;
      if (dz.squaredNorm() > bound * bound) continue;
      const Eigen::Matrix2d S =
          st.P.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * (sigma * sigma);
      const double m2 = dz.dot(S.ldlt().solve(dz));
      if (!(m2 <= params_.gate_chi2)) continue;
      pairs_.push_back({m2, i, j});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    return a.cost < b.cost || (a.cost == b.cost && (a.track < b.track ||
                                                    (a.track == b.track && a.cluster < b.cluster)));
  });
  for (const Pair& pr : pairs_) {
    if (track_cluster_[static_cast<size_t>(pr.track)] >= 0 ||
        cluster_track_[static_cast<size_t>(pr.cluster)] >= 0)
      continue;
    track_cluster_[static_cast<size_t>(pr.track)] = pr.cluster;
    cluster_track_[static_cast<size_t>(pr.cluster)] = pr.track;
  }

  // Update the associated tracks; coast or drop the others.
  for (int i = 0; i < nt; ++i) {
    State& st = states_[static_cast<size_t>(i)];
    Track& t = st.track;
    const int j = track_cluster_[static_cast<size_t>(i)];
    if (j >= 0) {
      const Cluster& cl = clusters_[static_cast<size_t>(j)];
      // An occluded cluster shows part of the obstacle (or a piece of wall beside a nearer
      // thing's shadow, sliding as the shadow moves), a cluster much wider than the track is the
      // track merged with something else: neither says where the centre is. The track is seen
      // (it lives on) but coasts.
      const bool merged = st.confirmed && cl.radius > 1.5 * t.radius + 0.1;
      st.last_seen = stamp;
      if (!merged && !cl.occluded) {
        // (Only where the filter sees some speed: a still pillar need not be checked.)
        if (past != nullptr && st.x.tail<2>().norm() >= 0.5 * params_.moving_speed_mps) {
          const int free = freeSpaceHits(cl, *past);
          if (free >= 2 && free >= params_.evidence_fraction * cl.points) st.last_evidence = stamp;
        }
        double sigma = 0.0;
        const Vec2 z = measurement(cl, &sigma);
        correct(st, z, sigma);
        t.radius = t.updates == 0 ? cl.radius : 0.7 * t.radius + 0.3 * cl.radius;
        ++t.updates;
        st.last_update = st.last_anchor = stamp;
        if (t.updates >= params_.confirm_updates) st.confirmed = true;
      } else if (!merged) {
        // Still, it is about there: the position is held (loosely), the velocity coasts.
        correct(st, cl.center, params_.ambiguous_sigma_m, /*position_only=*/true);
        st.last_anchor = stamp;
      }
    } else {
      const double since = stamp - st.last_seen;
      const Visibility vis = visibility(st, scan, laser);
      const double limit = vis == Visibility::kSeenThrough || !st.confirmed
                               ? params_.coast_visible_s
                               : params_.coast_hidden_s;
      if (since > limit + 1e-9 || (!st.confirmed && vis == Visibility::kSeenThrough))
        t.updates = -1;  // drop
    }
    // Merged with something else for too long, scan after scan: it is lost as well.
    if (stamp - st.last_anchor > params_.coast_hidden_s + 1e-9) t.updates = -1;
  }
  // Two tracks on one obstacle (a split that healed): the younger goes.
  for (int i = 0; i < nt; ++i) {
    State& a = states_[static_cast<size_t>(i)];
    if (a.track.updates < 0) continue;
    for (int k = i + 1; k < nt; ++k) {
      State& b = states_[static_cast<size_t>(k)];
      if (b.track.updates < 0) continue;
      const double near = std::max(0.15, 0.5 * std::max(a.track.radius, b.track.radius));
      if ((a.x.head<2>() - b.x.head<2>()).squaredNorm() > near * near) continue;
      if ((a.x.tail<2>() - b.x.tail<2>()).squaredNorm() > 0.25) continue;
      (a.first_stamp <= b.first_stamp ? b : a).track.updates = -1;
    }
  }
  states_.erase(std::remove_if(states_.begin(), states_.end(),
                               [](const State& st) { return st.track.updates < 0; }),
                states_.end());

  // New tracks from the clusters no track took.
  const auto cap = static_cast<size_t>(std::max(params_.max_tracks, 1));
  for (int j = 0; j < nc && states_.size() < cap; ++j) {
    const Cluster& cl = clusters_[static_cast<size_t>(j)];
    if (cl.structure || cluster_track_[static_cast<size_t>(j)] >= 0) continue;
    State st;
    st.x << cl.center.x(), cl.center.y(), 0.0, 0.0;
    const double sp = cl.occluded ? params_.ambiguous_sigma_m : params_.measurement_sigma_m;
    const double sv = params_.initial_speed_sigma_mps;
    st.P = Eigen::Vector4d(sp * sp, sp * sp, sv * sv, sv * sv).asDiagonal();
    st.first_stamp = stamp;
    st.last_update = stamp;
    st.last_anchor = stamp;
    st.last_seen = stamp;
    st.track.id = next_id_++;
    st.track.radius = cl.radius;
    st.track.updates = cl.occluded ? 0 : 1;
    st.confirmed = params_.confirm_updates <= 1;
    states_.push_back(st);
  }

  // Keep this scan (at most one each 45 ms) for the free-space evidence of the next ones.
  double newest = -1e300;
  PastScan* slot = &past_[0];
  for (auto& p : past_) {
    newest = std::max(newest, p.stamp);
    if (p.stamp < slot->stamp) slot = &p;
  }
  if (stamp - newest >= 0.045) {
    slot->stamp = stamp;
    slot->laser = laser;
    slot->max_range = scan.max_range_m;
    slot->ranges.assign(scan.ranges.begin(), scan.ranges.end());
    slot->angles.assign(scan.angles.begin(), scan.angles.end());
    slot->sorted = std::is_sorted(slot->angles.begin(), slot->angles.end());
  }

  out_.clear();
  for (auto& st : states_) {
    classify(st);
    Track& t = st.track;
    t.position = st.x.head<2>();
    t.velocity = st.x.tail<2>();
    t.position_covariance = st.P.topLeftCorner<2, 2>();
    t.velocity_covariance = st.P.bottomRightCorner<2, 2>();
    t.age_s = stamp - st.first_stamp;
    t.coasting_s = stamp - st.last_update;
    turnRate(st, stamp);
    if (st.confirmed) out_.push_back(t);
  }
}

}  // namespace colav::core
