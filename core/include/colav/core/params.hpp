#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "colav/core/result.hpp"

namespace colav::core {

enum class DriveType { kDifferential, kOmni };
enum class Heuristic { kOctile, kManhattan };

/// A sector of the laser's field in which beams are skipped (a mounting, say), in the robot frame.
struct AngleSector {
  double from_rad = 0.0;
  double to_rad = 0.0;
  friend bool operator==(const AngleSector&, const AngleSector&) = default;
};

/// A robot's body and what it can do: the limits the planner must stay within. The defaults are
/// the seed's robot (a 0.508 m by 0.430 m box, 2 m/s, 3 rad/s), written here only: a scenario's
/// robot (sim::RobotSpec) is one of these, and the planner's robot parameters start from it.
struct RobotLimits {
  DriveType drive = DriveType::kDifferential;
  double length_m = 0.508;  ///< a round robot: its diameter
  double width_m = 0.430;   ///< a round robot: its diameter
  double radius_m = 0.0;    ///< > 0: a round robot of this radius
  double max_v_mps = 2.0;
  double max_omega_radps = 3.0;
  double max_acc_v_mps2 = 2.0;
  double max_acc_omega_radps2 = 4.0;
  double track_width_m = 0.0;  ///< > 0: wheel speed |v| + |omega| * b / 2 <= max_v
};

/// Every parameter of the planner. The in-class initialisers are the defaults, the only place
/// they are written (the robot's: RobotLimits); parameterTable() adds a range, a unit and a
/// description to each.
struct Params {
  // Security distance, velocity gains and grid shift: the ones a tuner reaches for first.
  double l_sec_m = 0.05;
  double l_sec_min_m = 0.01;
  double k_v = 0.5;
  double k_omega = 0.5;
  double k_shift = 1.0;
  double shift_max = 0.5;

  // Robot.
  DriveType drive = RobotLimits{}.drive;
  double length_m = RobotLimits{}.length_m;
  double width_m = RobotLimits{}.width_m;
  double radius_m = RobotLimits{}.radius_m;
  double track_width_m = RobotLimits{}.track_width_m;
  double max_v_mps = RobotLimits{}.max_v_mps;
  double max_vy_mps = 1.0;
  double max_omega_radps = RobotLimits{}.max_omega_radps;
  double max_acc_v_mps2 = RobotLimits{}.max_acc_v_mps2;
  double max_acc_omega_radps2 = RobotLimits{}.max_acc_omega_radps2;
  double escape_v_mps = 0.2;
  double escape_omega_radps = 0.8;

  // Grid and ellipses.
  int grid_width_cells = 200;
  int grid_height_cells = 200;
  double cell_size_m = 0.05;
  double range_cutoff_m = 0.0;
  double memory_s = 3.0;
  double unseen_memory_s = 30.0;  ///< hits the laser does not see now: for the checks, not the grid
  std::vector<AngleSector> blind_sectors;

  // Search.
  Heuristic heuristic = Heuristic::kOctile;
  double target_relocation_m = 0.6;
  double reuse_start_tolerance_m = 0.25;
  double reuse_end_tolerance_m = 0.3;
  double dead_end_s = 8.0;

  // Smoothing.
  int eps_max_cells = 15;
  int smooth_stride_cells = 4;

  // Velocities and the command search.
  double dt_s = 0.1;
  double reaction_time_s = 0.05;
  double margin_m = 0.03;
  double horizon_s = 3.0;
  int search_max_nodes = 4000;
  int escape_hold_cycles = 5;
  double backout_memory_s = 30.0;  ///< the swept track backed out along blind; 0: never blind
  int narrow_lineup = 1;           ///< 1: in a narrow passage, aim only where the body fits

  // People: tracking moving obstacles and predicting where they will be.
  int tracking = 1;                  ///< 1: track obstacles and plan around where they will be
  double predict_horizon_s = 2.0;
  double predict_margin_m = 0.1;
  int evade = 1;  ///< 1: step aside or back off when standing in a moving obstacle's way

  // Goal.
  double goal_tolerance_m = 0.1;
  double goal_angle_tolerance_rad = 0.1;

  /// Half the footprint's extent along the heading (l1) and across it (l2).
  [[nodiscard]] double halfLength() const { return radius_m > 0 ? radius_m : 0.5 * length_m; }
  [[nodiscard]] double halfWidth() const { return radius_m > 0 ? radius_m : 0.5 * width_m; }
  /// Time from a scan until the robot can act on a new command: one cycle plus the rest.
  [[nodiscard]] double reactionTime() const { return dt_s + reaction_time_s; }

  /// Every field equal (a recording notes a change of parameters by it).
  friend bool operator==(const Params&, const Params&) = default;
};

enum class ParamKind { kReal, kInt, kEnum, kSectors };

/// One row of the parameter table.
struct ParamSpec {
  std::string_view name;
  std::string_view group;
  std::string_view unit;
  std::string_view description;
  ParamKind kind = ParamKind::kReal;
  double min = 0.0;
  double max = 0.0;
  std::variant<double Params::*, int Params::*, DriveType Params::*, Heuristic Params::*,
               std::vector<AngleSector> Params::*>
      field;
  std::span<const std::string_view> choices;  ///< names of an enum's values, in order
};

/// The parameter table, in the order a person should meet them (the GUI builds from it).
[[nodiscard]] std::span<const ParamSpec> parameterTable();
/// The row named `name`, or nullptr.
[[nodiscard]] const ParamSpec* findParam(std::string_view name);

/// A numeric view of a parameter (an enum as the index of its value); sectors have none.
[[nodiscard]] double paramValue(const Params& params, const ParamSpec& spec);
/// Sets a numeric parameter, rejecting a value outside its range with its name and range.
Status setParamValue(Params& params, const ParamSpec& spec, double value);
/// Sets a parameter from text: a number, an enum's name, or for sectors "a:b,c:d" in degrees.
Status setParamFromString(Params& params, std::string_view name, std::string_view text);
/// The value as text, in the form setParamFromString reads.
[[nodiscard]] std::string formatParam(const Params& params, const ParamSpec& spec);
/// Checks every range and the rules that tie parameters together.
Status validate(const Params& params);

/// The robot a parameter set describes (a log replayed without its scenario): its drive, outline
/// (a radius: the circle, its length and width the diameter), track and limits (max_v: the larger
/// of max_v and max_vy).
[[nodiscard]] RobotLimits robotOf(const Params& params);

/// Names of the enum values, for parsing and display.
[[nodiscard]] std::string_view toString(DriveType drive);
[[nodiscard]] std::string_view toString(Heuristic heuristic);

}  // namespace colav::core
