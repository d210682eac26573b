#pragma once

#include <Eigen/Core>
#include <vector>

#include "colav/core/types.hpp"

namespace colav::core {

/// An obstacle followed across scans, in the odometry frame.
struct Track {
  int id = 0;
  Vec2 position = Vec2::Zero();  ///< odometry frame, centre of the obstacle
  Vec2 velocity = Vec2::Zero();  ///< m/s, odometry frame
  Eigen::Matrix2d velocity_covariance = Eigen::Matrix2d::Identity();
  double radius = 0.0;             ///< m, the cluster's half extent (a person seen whole: ~0.9 r)
  double moving_confidence = 0.0;  ///< 0..1
  bool moving = false;             ///< confident that it moves
  double age_s = 0.0;              ///< since first seen
  int updates = 0;                 ///< scans whose cluster updated it (occluded ones do not)
  Eigen::Matrix2d position_covariance = Eigen::Matrix2d::Identity();  ///< m^2
  double coasting_s = 0.0;  ///< since the last scan that updated it (0: this scan)
  /// rad/s, counter-clockwise positive: how fast the velocity's heading turns (smoothed over
  /// the scans that updated a moving track; 0 for a still or slow one). A track on a curve.
  double turn_rate_radps = 0.0;
};

/// Parameters of the tracker. Defaults suit a 0.25-1 degree laser at 10-40 Hz among people.
struct TrackerParams {
  // Segmentation (adaptive breakpoints, Borges & Aldon): two neighbouring hits belong to one
  // cluster when they are closer than r * sin(dphi) / sin(lambda - dphi) + 3 sigma.
  double breakpoint_lambda_rad = 0.26;  ///< ~15 degrees: surfaces more oblique than this split
  double range_sigma_m = 0.03;          ///< the laser's range noise (1 sigma)
  double min_gap_m = 0.10;              ///< the breakpoint threshold is at least this
  int min_points = 3;                   ///< smaller clusters are noise
  double merge_gap_m = 0.35;            ///< two clusters this close merge (a person's legs)...
  double merge_max_diameter_m = 0.8;    ///< ...when the merged one is at most this wide
  double max_diameter_m = 1.2;        ///< wider clusters (walls) are static structure, not tracked
  double line_merge_gap_m = 1.0;      ///< collinear pieces of one surface this far apart join
  double line_merge_angle_rad = 0.3;  ///< ...when their gap lies along both (radians)
  double max_range_m = 0.0;           ///< hits beyond are ignored (0: the scan's max range)

  // Filter: constant velocity, white-noise acceleration.
  double accel_noise_mps2 = 1.5;         ///< process noise (1 sigma acceleration, m/s^2)
  double measurement_sigma_m = 0.05;     ///< a cluster centre's noise (1 sigma)
  double ambiguous_sigma_m = 0.8;        ///< a cut cluster's, holding a track's position only
  double initial_speed_sigma_mps = 1.5;  ///< a new track's velocity uncertainty
  double max_speed_mps = 3.0;            ///< no association implies a faster motion...
  double max_accel_mps2 = 2.0;           ///< ...or a harder acceleration from the track's velocity

  // Association: greedy by Mahalanobis distance inside the gate.
  double gate_chi2 = 13.8;      ///< 2 degrees of freedom, 99.9%
  double gate_margin_m = 0.15;  ///< added to the Euclidean bound of the reach

  // Lifecycle.
  int confirm_updates = 3;       ///< updates before a track is reported
  double coast_visible_s = 0.4;  ///< a track not seen where the laser looks is dropped
  double coast_hidden_s = 1.5;   ///< ...and one hidden (occluded, merged, out of view)
  int max_tracks = 256;          ///< capacities, reserved up front
  int max_clusters = 512;

  // Moving or static.
  double moving_speed_mps = 0.25;  ///< below this an obstacle stands still
  double moving_on = 0.8;          ///< confidence at which a track becomes moving...
  double moving_off = 0.4;         ///< ...and below which it stops being moving
  /// A track is moving only while its hits also lie where an earlier scan (this long ago, at
  /// most) saw free space: the piece of a wall that slides along it as the robot drives, or a
  /// cluster whose centre jumps, never does that.
  double evidence_baseline_s = 0.4;
  double evidence_hold_s = 0.6;     ///< that evidence counts for this long after it was seen
  double evidence_margin_m = 0.15;  ///< how much farther the earlier beams must have gone
  double evidence_fraction = 0.15;  ///< share of the cluster's hits (and at least 2)
};

/// Tracks obstacles from the laser alone: each scan's hits (odometry frame, with the robot's
/// pose) are cut into clusters; clusters wider than a person are static structure; the others
/// are associated with tracks (greedy by Mahalanobis distance inside a gate) and update a
/// constant-velocity Kalman filter each. Tracks not seen coast and are dropped after a while.
/// A track is `moving` only while its hits also take space an earlier scan saw free.
/// Allocates nothing once its buffers have grown to their working size; throws nothing.
/// docs/tracking.md describes each step and the figures of the tests.
class Tracker {
 public:
  explicit Tracker(const TrackerParams& params = {});
  /// Forgets every track (the next id starts again at 1).
  void reset();
  /// One scan (robot frame, as the planner gets it: core::LaserScan with mount) at `stamp`,
  /// robot at `pose` (odometry frame). A scan not newer than the last one, a stamp or a pose
  /// that is not finite, is ignored; a gap of more than a second forgets every track. The scan
  /// is read as the planner checks it (angles finite and ascending for the visibility tests).
  void update(double stamp, const LaserScan& scan, const Pose2& pose);
  /// Confirmed tracks, updated by the last scan or coasting.
  [[nodiscard]] const std::vector<Track>& tracks() const { return out_; }
  [[nodiscard]] const TrackerParams& params() const { return params_; }

  /// A cluster of the last scan (for views and tests).
  struct Cluster {
    Vec2 centroid = Vec2::Zero();  ///< mean of the hits
    Vec2 center = Vec2::Zero();    ///< estimated centre of the obstacle (pushed back by the radius)
    Vec2 first = Vec2::Zero(), last = Vec2::Zero();  ///< end hits (scan order)
    double radius = 0.0;                             ///< half the extent
    int begin = 0, end = 0;  ///< hits [begin, end) of the scan's valid hits (modulo their count)
    int points = 0;
    bool cut_first = false, cut_last = false;  ///< that end is not the obstacle's own
    bool occluded = false;   ///< an end touches something nearer, a surface goes on past
                             ///< it, or the field of view ends there
    bool structure = false;  ///< wider than max_diameter_m: static, not tracked
  };
  [[nodiscard]] const std::vector<Cluster>& clusters() const { return clusters_; }

 private:
  struct State {
    Track track;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();  // x, y, vx, vy
    Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
    double first_stamp = 0.0;
    double last_update = 0.0;       // the last scan that corrected it
    double last_anchor = 0.0;       // ...or that held its position (an occluded cluster)
    double last_seen = 0.0;         // ...or that associated a cluster with it (merged too)
    double last_evidence = -1e300;  // the last scan whose cluster lay where a past scan saw free
    bool confirmed = false;
    double heading = 0.0;  // the velocity's, at heading_stamp (for the turn rate)
    double heading_stamp = -1e300;
  };
  struct PastScan {  // an earlier scan, to tell where the laser saw free space
    double stamp = 0.0;
    Pose2 laser;
    double max_range = 0.0;
    bool sorted = false;  // angles ascending (else no free space is read from it)
    std::vector<double> ranges, angles;
  };
  struct Pair {
    double cost;
    int track;
    int cluster;
  };
  struct Beam {  // a valid hit, in scan order
    Vec2 point;
    double range;
    double angle;  // laser frame
    int index;     // index in the scan
  };
  void segment(const LaserScan& scan, const Pose2& laser);
  void predict(State& s, double dt) const;
  void correct(State& s, const Vec2& z, double sigma, bool position_only = false) const;
  void classify(State& s) const;
  void turnRate(State& s, double stamp) const;
  /// Where `cl` puts the centre of its obstacle, and how noisily (for gating).
  [[nodiscard]] Vec2 measurement(const Cluster& cl, double* sigma) const;
  /// Hits of `cl` that lie where `past` saw free space (its beams went farther, or returned
  /// nothing within its range): the obstacle came there since.
  [[nodiscard]] int freeSpaceHits(const Cluster& cl, const PastScan& past) const;
  enum class Visibility { kSeenThrough, kOccupied, kHidden };
  [[nodiscard]] Visibility visibility(const State& s, const LaserScan& scan,
                                      const Pose2& laser) const;

  TrackerParams params_;
  std::vector<State> states_;
  std::vector<Track> out_;
  std::vector<Beam> beams_;
  // The cos and sin of each beam angle of the last scan layout (segment), kept while the
  // angles (and the breakpoint angle) stay the same bit for bit; and for each beam i and
  // skip = 0, 1 the sines of the breakpoint test between it and beam i + 1 + skip, at 2 i + skip.
  std::vector<double> trig_angles_, beam_cos_, beam_sin_, gap_sin_, gap_rest_sin_;
  double trig_lambda_ = 0.0;
  std::vector<Cluster> clusters_;
  std::vector<Pair> pairs_;
  std::vector<int> cluster_track_;
  std::vector<int> track_cluster_;
  std::vector<PastScan> past_;  // a ring of the last scans
  double last_stamp_ = 0.0;
  bool scan_sorted_ = false;  // this scan's angles ascend
  bool started_ = false;
  int next_id_ = 1;
};

}  // namespace colav::core
