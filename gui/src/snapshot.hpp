#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "colav/core/planner.hpp"
#include "colav/sim/runner.hpp"
#include "colav/sim/world.hpp"

namespace colav::gui {

/// One cycle's numbers, for the plots.
struct Sample {
  double t_s = 0.0;
  core::Command command;
  core::Velocity velocity;
  double clearance_m = 0.0;
  core::StageTimes times;
  /// In a replay: the command the recorded planner chose at this cycle (beside `command`, the
  /// one chosen now with the current parameters).
  std::optional<core::Command> recorded_command;
};

/// In a replay: what the recorded cycle held, to show beside what the planner does now.
struct RecordedView {
  std::vector<core::Vec2> raw_path, smoothed_path;
  bool has_triangle = false;
  core::CollisionTriangle triangle;
  core::Command command;  ///< the planner's then
  core::Outcome outcome = core::Outcome::kDriving;
  int index = 0;           ///< the cycle, from 0
  int cycles = 0;          ///< in the recording
  std::vector<int> marks;  ///< the cycles where the command changed most with these parameters
};

/// Everything the views show of one cycle, copied out of the drive: immutable once made, so the
/// simulation thread hands it to the GUI thread without locks.
struct Snapshot {
  double t_s = 0.0;
  core::Pose2 pose;
  core::Velocity velocity;
  core::Command command;
  core::Footprint footprint;
  /// Footprint to the nearest obstacle (+inf: none near): the simulator's where there is one,
  /// else the nearest laser hit's.
  double clearance_m = 0.0;
  std::vector<sim::PlacedShape> shapes;  ///< the world's, where the backend knows them
  std::string backend;                   ///< the robot backend's name
  bool emergency = false;                ///< the emergency stop is latched
  std::string recording;                 ///< the file this drive is recorded into (empty: none)
  std::optional<RecordedView> recorded;  ///< set in a replay
  std::vector<core::Vec2> hits;   ///< this scan's hits, world frame
  std::vector<core::Vec2> trail;  ///< where the robot has been
  std::vector<Sample> history;    ///< the last seconds, a sample a cycle, oldest first
  sim::GoalSpec goal;
  bool has_cycle = false;         ///< false before the first cycle: no diagnostics yet
  core::Outcome outcome = core::Outcome::kDriving;
  core::Command planner_command;  ///< what the planner chose this cycle (or in the re-plan)
  std::string message;
  core::Diagnostics diagnostics;
  sim::RunReport report;
  bool ended = false;
  bool playing = false;  ///< the drive runs (not paused, not ended)
  /// The cycle shown is the last frame planned again with parameters changed while paused.
  bool preview = false;
  std::string scenario_name;
  core::Params params;  ///< what the planner ran this cycle with
  sim::DriveMode mode = sim::DriveMode::kAutonomous;
};

using SnapshotPtr = std::shared_ptr<const Snapshot>;

}  // namespace colav::gui
