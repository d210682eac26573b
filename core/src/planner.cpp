#include "colav/core/planner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

#include "colav/core/grid_lines.hpp"
#include "colav/core/input_check.hpp"
#include "colav/core/prediction.hpp"

namespace colav::core {
namespace {

using Clock = std::chrono::steady_clock;

double microsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

double approach(double from, double to, double max_delta) {
  return from + std::clamp(to - from, -max_delta, max_delta);
}

bool inSector(double angle, const AngleSector& s) {
  // Sectors are given from -> to counter-clockwise; both bounds wrap.
  const double span = std::remainder(s.to_rad - s.from_rad, 2.0 * M_PI);
  const double width = span < 0 ? span + 2.0 * M_PI : span;
  double rel = std::remainder(angle - s.from_rad, 2.0 * M_PI);
  if (rel < 0) rel += 2.0 * M_PI;
  return rel <= width;
}

}  // namespace

std::string_view toString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDriving: return "driving";
    case Outcome::kReached: return "reached";
    case Outcome::kNarrowPassage: return "narrow_passage";
    case Outcome::kEscaping: return "escaping";
    case Outcome::kNoPath: return "no_path";
    case Outcome::kBadInput: return "bad_input";
  }
  return "unknown";
}

namespace {
/// The source of parameter versions, shared by every planner of the process: a version names one
/// planner's set, so a recording that outlives a planner still sees the next one's as new.
std::atomic<std::uint64_t> g_params_versions{0};
}  // namespace

Planner::Planner(const Params& params) {
  if (Status s = validate(params); !s.ok()) {
    throw std::invalid_argument("colav::core::Planner: " + s.error().message);
  }
  params_ = params;
  params_version_ = ++g_params_versions;
  reset();
}

Status Planner::setParams(const Params& params) {
  if (Status s = validate(params); !s.ok()) return s;
  pending_ = params;
  params_dirty_ = true;
  return {};
}

void Planner::reset() {
  footprint_ = footprintOf(params_);
  // The memory's window, centred on the robot, must hold every hit the grid can show: the
  // grid reaches (1 + shift_max) half-grids ahead at speed, plus an ellipse's reach.
  const int reach_cells = static_cast<int>(std::ceil(1.5 / params_.cell_size_m));
  const int window = static_cast<int>(std::ceil((1.0 + params_.shift_max) *
                                                std::max(params_.grid_width_cells,
                                                         params_.grid_height_cells))) +
                     2 * reach_cells + 4;
  memory_.reset(window, params_.cell_size_m);
  previous_path_.clear();
  has_stamp_ = false;
  last_command_ = {};
  held_cycles_ = 0;
  progress_.reset();
  track_.reset(4.0);
  tracker_.reset();
  movers_.clear();
  movers_.reserve(static_cast<size_t>(std::max(tracker_.params().max_tracks, 0)));
  narrow_failed_ = {};
  // Cell offsets by distance, for moving a target out of an obstacle.
  relocation_offsets_.clear();
  const int r = static_cast<int>(std::ceil(params_.target_relocation_m / params_.cell_size_m));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy <= r * r) relocation_offsets_.push_back({dx, dy});
    }
  }
  std::stable_sort(relocation_offsets_.begin(), relocation_offsets_.end(),
                   [](Cell a, Cell b) { return a.x * a.x + a.y * a.y < b.x * b.x + b.y * b.y; });
  // Size the grids and the search's buffers now, so that the first cycle is not the slowest.
  const int w = params_.grid_width_cells, h = params_.grid_height_cells;
  result_.diagnostics.grid.reset(w, h, params_.cell_size_m, Vec2::Zero());
  narrow_grid_.reset(w, h, params_.cell_size_m, Vec2::Zero());
  (void)astar_.search(narrow_grid_, {0, 0}, {w - 1, h - 1}, params_.heuristic, cells_);
  (void)narrow_astar_.search(narrow_grid_, {0, 0}, {w - 1, h - 1}, params_.heuristic, cells_);
  cells_.clear();
}

const StepResult& Planner::fail(std::string message) {
  result_.command = {};
  result_.outcome = Outcome::kBadInput;
  result_.message = std::move(message);
  return result_;
}

MotionLimits motionLimits(const Params& params, bool narrow) {
  MotionLimits lim;
  lim.max_v = narrow ? params.escape_v_mps : params.max_v_mps;
  lim.acc_v = params.max_acc_v_mps2;
  lim.acc_omega = params.max_acc_omega_radps2;
  lim.max_omega = narrow ? params.escape_omega_radps : params.max_omega_radps;
  lim.wheel_max_v = params.max_v_mps;  // the wheels' limit is physical, narrow or not
  if (params.drive == DriveType::kDifferential && params.track_width_m > 0) {
    lim.wheel_half_track = 0.5 * params.track_width_m;
    lim.max_omega = std::min(lim.max_omega, params.max_v_mps / lim.wheel_half_track);
  }
  lim.dt = params.dt_s;
  lim.horizon = params.horizon_s;
  lim.max_nodes = params.search_max_nodes;
  return lim;
}

bool Planner::targetVisible(const Pose2& pose, const Vec2& target) const {
  // The beam nearest the bearing to the target reached at least as far as the target.
  const auto& a = sanitized_.angles;
  if (a.size() < 2) return false;
  const Vec2 to = target - pose.position();
  const double dist = to.norm();
  if (dist > sanitized_.max_range_m) return false;
  const double bearing =
      wrapAngle(std::atan2(to.y(), to.x()) - pose.theta - sanitized_.mount.theta);
  const double spacing = std::abs(a.back() - a.front()) / static_cast<double>(a.size() - 1);
  size_t best = 0;
  double best_off = 1e9;
  for (size_t i = 0; i < a.size(); ++i) {
    const double off = std::abs(wrapAngle(a[i] - bearing));
    if (off < best_off) {
      best_off = off;
      best = i;
    }
  }
  if (best_off > spacing) return false;
  const double r = sanitized_.ranges[best];
  if (std::isnan(r) || r <= 0.0) return false;  // blind or invalid: says nothing
  return !std::isfinite(r) || r > sanitized_.max_range_m || r >= dist - params_.cell_size_m;
}

bool Planner::seen(double angle) const {
  const auto& a = sanitized_.angles;
  if (a.size() < 2) return false;
  const double spacing = std::abs(a.back() - a.front()) / static_cast<double>(a.size() - 1);
  const bool full = spacing * static_cast<double>(a.size()) >= 2.0 * M_PI - 1e-6;
  const double rel = wrapAngle(angle - sanitized_.mount.theta);
  if (!full && (rel < a.front() - spacing || rel > a.back() + spacing)) return false;
  for (const auto& s : params_.blind_sectors) {
    if (inSector(angle, s)) return false;
  }
  return true;
}

void Planner::integrateScan(double stamp, const LaserScan& scan, const Pose2& pose) {
  Diagnostics& d = result_.diagnostics;
  const Pose2 laser = {
      pose.x + std::cos(pose.theta) * scan.mount.x - std::sin(pose.theta) * scan.mount.y,
      pose.y + std::sin(pose.theta) * scan.mount.x + std::cos(pose.theta) * scan.mount.y,
      pose.theta + scan.mount.theta};
  sanitized_.angles.assign(scan.angles.begin(), scan.angles.end());
  sanitized_.ranges.assign(scan.ranges.begin(), scan.ranges.end());
  sanitized_.max_range_m = scan.max_range_m;
  sanitized_.mount = scan.mount;
  fresh_.clear();
  d.beams = static_cast<int>(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    bool blind = false;
    for (const auto& s : params_.blind_sectors)
      blind = blind || inSector(scan.mount.theta + scan.angles[i], s);
    if (blind) {
      ++d.blind_beams;
      sanitized_.ranges[i] = std::nan("");
      continue;
    }
    if (!std::isfinite(r) || r <= 0.0 || r > scan.max_range_m) {
      ++d.invalid_beams;
      continue;
    }
    const double a = laser.theta + scan.angles[i];
    fresh_.push_back({{laser.x + r * std::cos(a), laser.y + r * std::sin(a)}, stamp});
  }
  d.hits = static_cast<int>(fresh_.size());
  memory_.update(stamp, params_.memory_s, params_.unseen_memory_s, laser, sanitized_, fresh_,
                 pose.position());
  // The grid is drawn from the hits of the last `memory` seconds; the footprint check and the
  // escape know also the older ones the laser has not seen since (a turn's rear corners swing
  // where a laser that does not see all round has not looked for a while).
  const auto held = memory_.hits();
  const auto older = [since = stamp - params_.memory_s](const Hit& h) { return h.stamp < since; };
  grid_hits_all_ = std::none_of(held.begin(), held.end(), older);
  grid_hits_.clear();
  if (!grid_hits_all_) {
    std::remove_copy_if(held.begin(), held.end(), std::back_inserter(grid_hits_), older);
  }

  // The footprint check works on the raw hits of this scan and the remembered older ones.
  points_.clear();
  points_robot_.clear();
  for (const Hit& h : fresh_) points_.push_back(h.point);
  for (const Hit& h : memory_.hits()) {
    if (h.stamp < stamp) points_.push_back(h.point);
  }
  d.remembered_hits = static_cast<int>(points_.size() - fresh_.size());
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const Vec2& p : points_) {
    const Vec2 q = p - pose.position();
    points_robot_.push_back({c * q.x() + s * q.y(), -s * q.x() + c * q.y()});
  }
}

void Planner::buildGrid(OccupancyGrid& grid, const Inflation& inflation, const Pose2& pose,
                        const Vec2& travel_dir, double speed, std::vector<EllipseInfo>* ellipses,
                        Cell* robot_cell) {
  const GridPlacement place = placeGrid(params_, pose, travel_dir, speed);
  grid.reset(params_.grid_width_cells, params_.grid_height_cells, params_.cell_size_m,
             place.origin);
  drawObstacles(params_, inflation, pose,
                grid_hits_all_ ? memory_.hits() : std::span<const Hit>(grid_hits_),
                params_.range_cutoff_m, grid, ellipses);
  // Where moving obstacles will be over the prediction horizon is no place to plan through.
  if (!movers_.empty()) {
    const double grow = std::max(params_.halfLength(), params_.halfWidth()) + inflation.l_sec;
    stampPredicted(movers_, grow, grid);
  }
  *robot_cell = place.robot;
  result_.diagnostics.shift_fraction = place.shift_fraction;
  if (!grid.passable(place.robot)) markExits(grid, place.robot);
}

void Planner::markExits(OccupancyGrid& grid, Cell start) {
  // The robot stands inside an ellipse: open a way out through cells each no closer to the
  // nearest hit than the one before, up to the first free cells.
  const double reach = 2.0 * std::max(params_.halfLength(), params_.halfWidth()) + 1.0;
  const Vec2 robot = grid.center(start);
  path_scratch_.clear();
  for (const Vec2& p : points_) {
    if ((p - robot).norm() < reach + 1.0) path_scratch_.push_back(p);
  }
  auto clearance = [&](Cell c) {
    const Vec2 q = grid.center(c);
    double best = 1e300;
    for (const Vec2& p : path_scratch_) best = std::min(best, (p - q).squaredNorm());
    return std::sqrt(best);
  };
  const int max_cells = 4000;
  bfs_.clear();
  if (grid.at(start) == kHit) return;
  bfs_.push_back(grid.index(start));
  grid.set(start, kExit);
  for (size_t head = 0; head < bfs_.size() && bfs_.size() < static_cast<size_t>(max_cells);
       ++head) {
    const Cell c = grid.cellOf(bfs_[head]);
    const double cc = clearance(c);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Cell n{c.x + dx, c.y + dy};
        if ((dx == 0 && dy == 0) || !grid.contains(n) || grid.at(n) != kOccupied) continue;
        if (clearance(n) + 1e-9 < cc) continue;
        grid.set(n, kExit);
        bfs_.push_back(grid.index(n));
      }
    }
  }
}

bool Planner::relocateTarget(const OccupancyGrid& grid, Vec2& target) const {
  const Cell c = grid.cellAt(target);
  for (const Cell& o : relocation_offsets_) {
    const Cell n{c.x + o.x, c.y + o.y};
    if (grid.contains(n) && grid.at(n) == kFree) {
      if (o.x != 0 || o.y != 0) target = grid.center(n);
      return true;
    }
  }
  return false;
}

Planner::PathSearch Planner::planPath(const PathQuery& q, std::vector<Vec2>& path) {
  OccupancyGrid& grid = *q.grid;
  const double bound = q.max_total_m / grid.cellSize();
  const AStarResult r = q.resume ? q.astar->resume(cells_, bound)
                                 : q.astar->search(grid, q.robot_cell, grid.cellAt(q.aim),
                                                   params_.heuristic, cells_, bound);
  PathSearch out;
  out.reached = r.reached_goal;
  out.gave_up = r.gave_up;
  out.total_m = r.total * grid.cellSize();
  out.expansions = r.expansions;
  if (r.found && r.reached_goal && q.aim_in_grid && cells_.size() == 1) {
    path.assign({q.robot, q.aim});  // the aim shares the robot's cell
    out.found = true;
    return out;
  }
  if (!r.found || cells_.size() < 2) {
    path.clear();
    return out;
  }
  cellsToPoints(grid, cells_, path);
  path.front() = q.robot;
  if (r.reached_goal && q.aim_in_grid) path.back() = q.aim;
  out.found = true;
  return out;
}

double narrowRetryAbove(double straight_m) { return 1.25 * straight_m + 1.0; }

bool wantsNarrowRetry(bool reached, double total_m, double straight_m) {
  return !reached || total_m > narrowRetryAbove(straight_m);
}

bool narrowPathBetter(bool narrow_reached, double narrow_total_m, bool reached, double total_m) {
  return narrow_reached && (!reached || narrow_total_m < total_m - 1.0);
}

bool partialPathWorthDriving(const Params& params, const Vec2& robot, const Vec2& goal,
                             const Vec2& path_end) {
  const double progress = (goal - robot).norm() - (goal - path_end).norm();
  return progress >= std::max(2.0 * params.cell_size_m, 0.5 * params.halfLength());
}

Planner::PathChoice Planner::selectPath(double stamp, const Pose2& pose, const Vec2& travel,
                                        const Vec2& aim, bool in_grid) {
  Diagnostics& d = result_.diagnostics;
  const Vec2 robot = pose.position();
  PathChoice out;
  d.raw_path = previous_path_;
  d.reuse = reusePath(d.grid, robot, aim, in_grid, params_, d.raw_path);
  Cell narrow_cell;
  const Inflation bare{0.0, 0.0, params_.l_sec_min_m, 0.0, 0.0};
  bool narrow_built = false;
  // Plan on the bare-ellipse grid from here on: it and its path become the cycle's.
  auto adopt_narrow = [&] {
    std::swap(d.grid, narrow_grid_);
    d.robot_cell = narrow_cell;
    d.raw_path.swap(path_scratch_);
    out.narrow = true;
  };
  const bool free_again = d.grid.at(d.robot_cell) == kFree;
  if ((d.reuse != ReuseVerdict::kReused || !free_again) && previous_narrow_ &&
      !previous_path_.empty()) {
    // Stay in a narrow passage while its path holds on the bare-ellipse grid, until the robot
    // stands on free cells of the full grid again with a valid path there.
    buildGrid(narrow_grid_, bare, pose, travel, 0.0, nullptr, &narrow_cell);
    narrow_built = true;
    path_scratch_ = previous_path_;
    if (reusePath(narrow_grid_, robot, aim, in_grid, params_, path_scratch_) ==
        ReuseVerdict::kReused) {
      adopt_narrow();
      d.reuse = ReuseVerdict::kReused;
    }
  }
  if (d.reuse == ReuseVerdict::kReused) {
    d.path_reused = true;
    d.target_reachable = true;
    out.have_path = true;
    return out;
  }
  // Narrow passages close under the speed-grown ellipses: try the bare robot ellipse when
  // there is no way, or only a long detour (out of the grid the wrong way, say).
  const double straight =
      gridHeuristic(params_.heuristic, d.grid.cellAt(aim).x - d.robot_cell.x,
                    d.grid.cellAt(aim).y - d.robot_cell.y) * params_.cell_size_m;
  // A retry that failed a moment ago from about here, for about this aim, fails again: it is
  // made again only after a second (or once the robot or the aim has moved on).
  const bool retried_lately = narrow_failed_.valid && stamp - narrow_failed_.stamp < 1.0 &&
                              (robot - narrow_failed_.robot).norm() < 0.25 &&
                              (aim - narrow_failed_.aim).norm() < 0.25;
  // The first search stops where a longer way would call for the retry (a hair beyond, so that
  // giving up proves it longer). Then the two go on by turns, each bounded by what the other
  // has shown: the retry's way is taken only when shorter by 1 m (narrowPathBetter), so once
  // it finds one that short of every way left on the full grid, the first need not go on (on
  // the Intel log, the whole office behind a shut door). The choice, the paths and the retry's
  // memory are those of running the first to its end and then the retry.
  const double eps = 1e-6 * params_.cell_size_m;
  double longer = narrowRetryAbove(straight);  // once the first gave up, its way is longer
  PathQuery first_q{&d.grid, d.robot_cell, robot, aim, in_grid, longer + eps, &astar_};
  PathSearch first = planPath(first_q, d.raw_path);
  first_q.resume = true;
  const bool retry =
      (first.gave_up || wantsNarrowRetry(first.reached, first.total_m, straight)) &&
      !retried_lately;
  PathSearch second;
  bool better = false;
  if (retry) {
    if (!narrow_built) buildGrid(narrow_grid_, bare, pose, travel, 0.0, nullptr, &narrow_cell);
    PathQuery second_q{&narrow_grid_, narrow_cell, robot, aim, in_grid, 0.0, &narrow_astar_};
    const double step = 10.0 * params_.cell_size_m;
    while (first.gave_up) {
      second_q.max_total_m = longer - 1.0 - eps;
      second = planPath(second_q, path_scratch_);
      second_q.resume = true;
      if (!second.gave_up) break;  // the bare grid's best way, or that it has none
      longer += step;
      first_q.max_total_m = longer + eps;
      first = planPath(first_q, d.raw_path);
    }
    better = first.gave_up && second.found &&
             narrowPathBetter(second.reached, second.total_m, true, longer);
    if (!better) {
      if (first.gave_up) {
        first_q.max_total_m = std::numeric_limits<double>::infinity();
        first = planPath(first_q, d.raw_path);
      }
      if (!second_q.resume || second.gave_up) {
        // Only a way shorter by a metre than the first is taken: the search gives up once none
        // is left, which is the same answer without the full grid's work.
        second_q.max_total_m = first.reached ? first.total_m - 1.0 + eps
                                             : std::numeric_limits<double>::infinity();
        second = planPath(second_q, path_scratch_);
      }
      better = second.found && narrowPathBetter(second.reached, second.total_m, first.reached,
                                                first.total_m);
    }
    narrow_failed_ = {!better, stamp, robot, aim};
  } else if (first.gave_up) {  // no retry for now: the first goes on to its end
    first_q.max_total_m = std::numeric_limits<double>::infinity();
    first = planPath(first_q, d.raw_path);
  }
  d.astar_expansions += first.expansions + second.expansions;
  out.have_path = first.found;
  d.target_reachable = first.reached;
  if (better) {
    adopt_narrow();
    d.target_reachable = true;
    out.have_path = true;
  }
  return out;
}

Command Planner::alignCommand(const Pose2& pose, const Velocity& vel, double alpha) {
  Diagnostics& d = result_.diagnostics;
  const MotionLimits lim = motionLimits(params_, false);
  const MotionPlan& rot = rotation_.search(alpha, vel.omega, lim);
  d.rotation_sequence = rot.velocities;
  d.rotation_expansions = rot.expansions;
  Command cmd;
  cmd.v = approach(vel.v, 0.0, lim.acc_v * lim.dt);
  cmd.omega = rot.velocities.empty()
                  ? (rot.reached ? 0.0 : approach(vel.omega, 0.0, lim.acc_omega * lim.dt))
                  : rot.velocities.front();
  (void)pose;
  return cmd;
}

Command Planner::driveCommand(const OccupancyGrid& grid, const Pose2& pose, const Velocity& vel,
                              bool final_goal, bool narrow) {
  Diagnostics& d = result_.diagnostics;
  const MotionLimits lim = motionLimits(params_, narrow);
  const std::vector<Vec2>& path = d.smoothed_path;
  const Vec2 robot = pose.position();
  const bool omni = params_.drive == DriveType::kOmni;
  Command cmd;

  double heading = pose.theta;
  if (omni) {
    // An omni base translates straight at the last visible point; its heading follows.
    CollisionTriangle probe;
    buildTriangle(grid, robot, pose.theta, path, probe);
    const Vec2 to_w = probe.visible - robot;
    if (to_w.norm() > 1e-6) heading = std::atan2(to_w.y(), to_w.x());
  }
  // In a narrow passage, head only where the body fits straight: a door is lined up first.
  const size_t reach = narrow && params_.narrow_lineup != 0
                           ? lastStraightReach(points_, robot, path, footprint_, params_.margin_m)
                           : static_cast<size_t>(-1);
  d.has_triangle = buildTriangle(grid, robot, heading, path, d.triangle, reach);
  const CollisionTriangle& tri = d.triangle;

  // Rotation: towards p_w (differential), or to face the direction of travel (omni).
  const double alpha = omni ? wrapAngle(heading - pose.theta) : tri.alpha;
  const MotionPlan& rot = rotation_.search(alpha, vel.omega, lim);
  d.rotation_sequence = rot.velocities;
  d.rotation_expansions = rot.expansions;
  cmd.omega = rot.velocities.empty()
                  ? (rot.reached ? 0.0 : approach(vel.omega, 0.0, lim.acc_omega * lim.dt))
                  : rot.velocities.front();

  // Translation along the heading line (along the line to p_w for an omni base).
  MotionLimits tl = lim;
  const double beta = wrapAngle(heading - pose.theta);  // direction of travel, robot frame
  if (omni) {
    const double c = std::abs(std::cos(beta)), s = std::abs(std::sin(beta));
    double vmax = lim.max_v;
    if (c > 1e-6) vmax = std::min(vmax, lim.max_v / c);
    if (s > 1e-6) vmax = std::min(vmax, params_.max_vy_mps / s);
    tl.max_v = std::min(vmax, lim.max_v);
    tl.wheel_half_track = 0.0;
  }
  const double v0 = omni ? vel.v * std::cos(beta) + vel.vy * std::sin(beta) : vel.v;
  TranslationGoal goal;
  const bool ends_at_goal = final_goal && tri.visible_index + 1 == static_cast<int>(path.size());
  goal.distance = std::min(tri.d_p, tri.d_c - params_.margin_m);
  goal.hit_distance = tri.hit_distance;
  goal.margin = params_.margin_m;
  goal.reaction_time = params_.reactionTime();
  goal.arrive_at_rest = ends_at_goal;
  // Only the final goal may count as covered from afar: with a wide goal tolerance (BARN's is
  // 1 m) every nearer way-point would otherwise count as reached and stop the robot short of it.
  goal.rest_tolerance = ends_at_goal ? std::max(0.5 * params_.goal_tolerance_m, 0.02) : 0.02;
  const MotionPlan& tr = translation_.search(goal, std::max(v0, 0.0), rot.velocities, tl);
  d.translation_sequence = tr.velocities;
  d.translation_expansions = tr.expansions;
  // No sequence (nothing to cover, or none that can still brake in time): a zero set-point,
  // which the robot meets at its full deceleration.
  const double speed = tr.velocities.empty() ? 0.0 : tr.velocities.front();
  if (omni) {
    cmd.v = speed * std::cos(beta);
    cmd.vy = speed * std::sin(beta);
  } else {
    cmd.v = speed;
  }
  return cmd;
}

SafetyInput Planner::safetyInput(const Pose2& pose, const Velocity& vel) const {
  SafetyInput in;
  in.params = &params_;
  in.footprint = footprint_;
  in.pose = pose;
  in.velocity = vel;
  in.in_flight = last_command_;
  in.points = points_;
  in.points_robot = points_robot_;
  in.back_seen = seen(M_PI);
  in.sees = [](const void* self, double a) { return static_cast<const Planner*>(self)->seen(a); };
  in.sees_context = this;
  in.narrow = previous_narrow_;
  in.movers = movers_;
  if (params_.backout_memory_s > 0.0 && !track_.empty()) {
    in.track = &track_;
    in.track_since = last_stamp_ - params_.backout_memory_s;
  }
  return in;
}

Command Planner::limit(const Pose2& pose, const Velocity& vel, const Command& wanted) {
  Command cmd;
  if (has_stamp_ && wanted.finite()) {
    Command w = wanted;
    w.v = std::clamp(w.v, -params_.max_v_mps, params_.max_v_mps);
    w.vy = params_.drive == DriveType::kOmni
               ? std::clamp(w.vy, -params_.max_vy_mps, params_.max_vy_mps)
               : 0.0;
    w.omega = std::clamp(w.omega, -params_.max_omega_radps, params_.max_omega_radps);
    // Backwards only where the laser sees, or along the space the robot came through: the checks
    // know nothing of an unseen sector.
    const SafetyInput in = safetyInput(pose, vel);
    if (!in.back_seen) w.v = std::max(w.v, -params_.escape_v_mps);  // blind: slowly only
    if (!SafetyFilter::backAllowed(in, w)) w.v = 0.0;
    SafetyVerdict v;
    if (safety_.limit(in, w, &v)) result_.diagnostics.sweep = v.sweep;
    cmd = v.command;
  }
  last_command_ = cmd;
  result_.command = cmd;
  return cmd;
}

SafetyVerdict Planner::escapeNow(const SafetyInput& in) {
  Diagnostics& d = result_.diagnostics;
  d.escape = chooseEscape(params_, points_robot_, sanitized_.max_range_m,
                          [this](double a) { return seen(a); });
  const double ev = params_.escape_v_mps, we = params_.escape_omega_radps;
  // Closer than the margin to something, every turn swings a corner nearer to it: first creep
  // straight away from it, the way that leaves more room.
  SafetyVerdict away;
  if (params_.drive != DriveType::kOmni && safety_.creepAway(in, true, &away)) return away;
  const SafetyVerdict v = safety_.check(in, d.escape.command);
  if (!v.command.isZero() || params_.drive == DriveType::kOmni) return v;
  // Wedged: every turn towards the escape swings a corner into something. Creep on arcs that
  // bend that way, and straight, the escape's way (forwards or backwards) first; backwards only
  // where the laser sees.
  const double bend = d.escape.command.omega >= 0.0 ? 1.0 : -1.0;
  const double ways[2] = {d.escape.backward ? -1.0 : 1.0, d.escape.backward ? 1.0 : -1.0};
  SafetyVerdict creep;
  for (const double way : ways) {
    for (const double frac : {0.5, 0.25, 0.0}) {
      creep.command = {way * ev, 0.0, bend * frac * we};
      if (safety_.creepFits(in, creep.command.v) &&
          SafetyFilter::backAllowed(in, creep.command) &&
          safety_.passes(in, creep.command, &creep.sweep)) {
        return creep;
      }
    }
  }
  return v;
}

void Planner::applyPendingParams() {
  if (!params_dirty_) return;
  const bool geometry = pending_.cell_size_m != params_.cell_size_m ||
                        pending_.grid_width_cells != params_.grid_width_cells ||
                        pending_.grid_height_cells != params_.grid_height_cells ||
                        pending_.target_relocation_m != params_.target_relocation_m ||
                        pending_.shift_max != params_.shift_max;
  // Compared when a change is pending only, never each cycle; the same values count nothing.
  if (!(pending_ == params_)) params_version_ = ++g_params_versions;
  params_ = pending_;
  params_dirty_ = false;
  footprint_ = footprintOf(params_);
  if (geometry) {
    const double last = last_stamp_;
    const bool had = has_stamp_;
    reset();
    last_stamp_ = last;
    has_stamp_ = had;
  }
}

void Planner::clearDiagnostics(double stamp) {
  Diagnostics& d = result_.diagnostics;
  d.stamp = stamp;
  d.ellipses.clear();
  d.raw_path.clear();
  d.smoothed_path.clear();
  d.rotation_sequence.clear();
  d.translation_sequence.clear();
  d.beams = d.invalid_beams = d.blind_beams = d.hits = d.remembered_hits = 0;
  d.moving_tracks = 0;
  d.astar_expansions = d.rotation_expansions = d.translation_expansions = 0;
  d.has_triangle = d.path_reused = d.command_replaced = d.evading = false;
  d.target_in_grid = d.target_relocated = d.target_reachable = false;
  d.reuse = ReuseVerdict::kNoPath;
  d.planned = {};
  d.sweep = {};
  d.escape = {};
  d.times = {};
  result_.message.clear();
}

const StepResult& Planner::step(double stamp, const LaserScan& scan, const Pose2& pose,
                                const Velocity& vel, const Target& target) {
  const auto t_start = Clock::now();
  applyPendingParams();
  StepResult& r = result_;
  Diagnostics& d = r.diagnostics;
  clearDiagnostics(stamp);

  // Bad input: a zero command and a reason, never a guess.
  const std::optional<double> last = has_stamp_ ? std::optional<double>(last_stamp_) : std::nullopt;
  if (std::string problem = inputProblem(params_, last, stamp, scan, pose, vel, target);
      !problem.empty()) {
    return fail(std::move(problem));
  }
  has_stamp_ = true;
  last_stamp_ = stamp;

  // 1. The grid, with ellipses grown by the speed the robot may keep (not blindly the measured
  // one: that damps the brake-open-accelerate oscillation).
  auto t0 = Clock::now();
  integrateScan(stamp, scan, pose);
  // Tracking: which obstacles move, and where they will be (nothing in a still world).
  if (params_.tracking != 0 && params_.predict_horizon_s > 0.0) {
    tracker_.update(stamp, scan, pose);
    movingDiscs(params_, tracker_.tracks(), movers_);
  } else {
    movers_.clear();
  }
  // The free space the robot came through, for backing out where the laser does not see; less
  // whatever it has since seen there (hits, movers), then where it stands now.
  if (params_.backout_memory_s > 0.0) {
    track_.forgetSeen(points_, movers_);
    if (!seen(M_PI)) track_.add(footprint_, pose, stamp);
  }
  d.moving_tracks = static_cast<int>(movers_.size());
  d.inflation = {std::min(std::hypot(vel.v, vel.vy), std::hypot(last_command_.v, last_command_.vy)),
                 std::min(std::abs(vel.omega), std::abs(last_command_.omega)), params_.l_sec_m,
                 params_.k_v, params_.k_omega};
  Vec2 travel{std::cos(pose.theta), std::sin(pose.theta)};
  if (params_.drive == DriveType::kOmni && std::hypot(vel.v, vel.vy) > 1e-6) {
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    travel = Vec2{c * vel.v - s * vel.vy, s * vel.v + c * vel.vy}.normalized();
  } else if (vel.v < 0) {
    travel = -travel;
  }
  const double speed = std::hypot(vel.v, vel.vy);
  buildGrid(d.grid, d.inflation, pose, travel, speed, &d.ellipses, &d.robot_cell);
  d.times.grid_us = microsSince(t0);

  // Every command leaves through the safety filter; its sweep is the diagnostics'.
  const SafetyInput safety = safetyInput(pose, vel);
  const Vec2 goal_now = target.pose.position();
  auto finish = [&](Outcome outcome, SafetyVerdict v) -> const StepResult& {
    // Out of a moving obstacle's way rather than waiting in it (§4.2).
    if (params_.evade != 0 && !movers_.empty()) {
      SafetyVerdict away;
      if (evasion_.evade(safety, safety_, goal_now, v, &away)) {
        v = away;
        d.evading = true;
      }
    }
    r.outcome = outcome;
    r.command = v.command;
    d.sweep = v.sweep;
    last_command_ = v.command;
    d.times.total_us = microsSince(t_start);
    return r;
  };
  auto stop = [&](Outcome outcome, const char* message) -> const StepResult& {
    previous_path_.clear();
    r.message = message;
    return finish(outcome, safety_.check(safety, {}));
  };

  // atGoal: within the tolerance, then turn to the goal's heading.
  const Vec2 robot = pose.position();
  const Vec2 goal = target.pose.position();
  if ((goal - robot).norm() <= params_.goal_tolerance_m) {
    const double alpha = wrapAngle(target.pose.theta - pose.theta);
    if (!target.has_heading || std::abs(alpha) <= params_.goal_angle_tolerance_rad) {
      return stop(Outcome::kReached, "");
    }
    previous_path_.clear();
    t0 = Clock::now();
    d.planned = alignCommand(pose, vel, alpha);
    const SafetyVerdict v = safety_.check(safety, d.planned);
    d.command_replaced = v.replaced;
    d.times.command_us = microsSince(t0);
    return finish(Outcome::kDriving, v);
  }

  // 2. The local target, and the path to it: the previous one while it is valid, else A*.
  // A goal outside the grid is searched for through the grid's best border exit towards it.
  t0 = Clock::now();
  bool in_grid = false;
  Vec2 local = projectTarget(d.grid, robot, goal, &in_grid);
  d.target_in_grid = in_grid;
  if (in_grid && !d.grid.passable(d.grid.cellAt(local))) {
    d.target_relocated = relocateTarget(d.grid, local);
  }
  d.local_target = local;
  if (d.target_relocated && (local - robot).norm() <= params_.goal_tolerance_m) {
    return stop(Outcome::kNoPath,
                "the target lies inside an obstacle; stopped at the nearest free place");
  }
  // What A* aims at: the local target, or a point towards a goal outside the grid that is near
  // enough for cell arithmetic (a goal at 1e300 m has no cell).
  const Vec2 aim = [&] {
    if (in_grid) return local;
    const Vec2 dir = goal - robot;
    const double len = std::hypot(dir.x(), dir.y());
    const double reach = 2.0 * (d.grid.width() + d.grid.height()) * d.grid.cellSize();
    return Vec2(robot + dir / len * std::min(len, reach));
  }();
  PathChoice path = selectPath(stamp, pose, travel, aim, in_grid);
  const bool narrow = path.narrow;
  if (path.have_path && !in_grid) d.local_target = d.raw_path.back();
  // A path to the reachable cell nearest an unreachable target is worth driving only when it
  // gets meaningfully nearer; otherwise the robot is boxed in.
  if (path.have_path && !d.target_reachable &&
      !partialPathWorthDriving(params_, robot, goal, d.raw_path.back())) {
    path.have_path = false;
  }
  d.times.search_us = microsSince(t0);

  // Dead ends: no progress towards an unreachable (or unseen) target for a while.
  const ProgressInput progress{stamp, robot, goal, d.target_reachable, d.target_in_grid,
                               targetVisible(pose, goal)};
  if (progress_.update(progress, params_.dead_end_s) == Progress::kDeadEnd) {
    return stop(Outcome::kNoPath, "dead end: no progress towards an unreachable target");
  }

  if (!path.have_path) {
    previous_path_.clear();
    t0 = Clock::now();
    const SafetyVerdict v = escapeNow(safety);
    d.times.command_us = microsSince(t0);
    r.message = "no path, even with the bare robot ellipse: escaping";
    return finish(Outcome::kEscaping, v);
  }

  // 3. Smoothing a thinned copy of the path.
  t0 = Clock::now();
  d.smoothed_path = d.raw_path;
  if (!d.path_reused)
    thinPath(d.grid, d.smoothed_path, params_.smooth_stride_cells * params_.cell_size_m);
  smoothPath(d.grid, params_.eps_max_cells, d.smoothed_path);
  previous_path_ = d.smoothed_path;
  previous_narrow_ = narrow;
  d.times.smooth_us = microsSince(t0);

  // 4. The motor command, through the safety filter.
  t0 = Clock::now();
  const bool final_goal = in_grid && d.target_reachable && !d.target_relocated;
  d.planned = driveCommand(d.grid, pose, vel, final_goal, narrow);
  SafetyVerdict v = safety_.check(safety, d.planned);
  d.command_replaced = v.replaced;
  // Held still, not at the goal: by the footprint check, or with no way to move in the triangle.
  const bool moving = std::hypot(vel.v, vel.vy) > 0.02 || std::abs(vel.omega) > 0.05;
  if (v.command.isZero() && !moving) {
    ++held_cycles_;
  } else if (!v.command.isZero()) {
    held_cycles_ = 0;
  }
  Outcome outcome = narrow ? Outcome::kNarrowPassage : Outcome::kDriving;
  if (held_cycles_ >= params_.escape_hold_cycles) {
    v = escapeNow(safety);
    r.message = "held still: escaping";
    outcome = Outcome::kEscaping;
  }
  d.times.command_us = microsSince(t0);
  return finish(outcome, v);
}

}  // namespace colav::core
