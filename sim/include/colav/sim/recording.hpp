#pragma once

// Recordings of drives, in chunked, indexed, zstd-compressed MCAP with JSON messages (see
// resources/guide: recordings): what the planner was given and what it decided, each cycle,
// with the parameters whenever they changed, so that a drive can be replayed and re-planned
// with other parameters; and the same as Foxglove's messages (the official schemas of
// @foxglove/schemas), transforms and numbers to plot, for Foxglove, Lichtblick and PlotJuggler.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "colav/core/params.hpp"
#include "colav/core/planner.hpp"
#include "colav/core/result.hpp"
#include "colav/sim/mcap_chunked.hpp"
#include "colav/sim/robot_backend.hpp"

namespace colav::sim {

struct RunReport;
struct CycleRecord;

/// One cycle as recorded: the planner's inputs, what it decided, and the command sent (which a
/// person's stick or an emergency stop may have changed).
struct RecordedCycle {
  SensorFrame frame;
  core::Target target;
  core::Command command;          ///< sent to the robot
  core::Command planner_command;  ///< the planner's own
  core::Outcome outcome = core::Outcome::kDriving;
  std::string message;
  core::StageTimes times;
  std::vector<core::Vec2> raw_path, smoothed_path;
  bool has_triangle = false;
  core::CollisionTriangle triangle;
  int params_index = 0;  ///< into Recording::params: the set in force this cycle
  std::optional<core::Command> teleop_wanted;  ///< a person's command, capped by Planner::limit
};

struct Recording {
  std::string scenario_name;
  std::string scenario_text;  ///< the scenario file as it was (empty for a log import)
  std::string backend;
  std::vector<core::Params> params;  ///< the first, then each change
  std::vector<RecordedCycle> cycles;
  bool complete = true;  ///< false: the recording was cut short (the recovered prefix)
  std::string problem;   ///< what stopped the reading early
};

/// A channel of a recording: its id, topic and JSON schema (what a live view advertises).
struct RecordedChannel {
  std::uint16_t id = 0;
  std::string topic;
  std::string schema_name;
  std::string schema;  ///< JSON Schema text
};
/// Every message as it is written: its channel, log time (ns) and JSON text.
using MessageTap =
    std::function<void(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& json)>;

/// Writes a drive as it goes, a chunk at a time: a cycle is on disk within a second (or 4 MiB
/// of messages), so a program killed mid-drive loses at most its last second. With a `tap`,
/// every message also goes there (the live view serves the very messages a recording has);
/// with an empty `file`, only there.
class Recorder {
 public:
  [[nodiscard]] static Result<std::unique_ptr<Recorder>> create(
      const std::filesystem::path& file, const std::string& scenario_name,
      const std::string& scenario_text, const std::string& backend, MessageTap tap = {});
  /// One cycle, with the parameters the planner ran it with and their version
  /// (Planner::paramsVersion()): the set is recorded on the first cycle and when the version
  /// changes, so the parameters are not compared whole every cycle.
  void cycle(const SensorFrame& frame, const core::Target& target, const core::StepResult& result,
             const core::Command& sent, const core::Params& params, std::uint64_t params_version,
             const std::optional<core::Command>& teleop_wanted = std::nullopt);
  void cycle(const CycleRecord& c);
  /// The report at the end, the summary and footer.
  Status close(const RunReport* report);
  [[nodiscard]] std::uint64_t bytes() const { return writer_ ? writer_->bytesWritten() : 0; }
  /// The channels, in the order they were added.
  [[nodiscard]] const std::vector<RecordedChannel>& channels() const { return channels_; }

 private:
  Recorder(std::unique_ptr<ChunkedMcapWriter> w, MessageTap tap)
      : writer_(std::move(w)), tap_(std::move(tap)) {}
  void put(std::uint16_t channel, std::uint64_t t, const std::string& data);
  std::unique_ptr<ChunkedMcapWriter> writer_;  ///< null: no file, the tap only
  MessageTap tap_;
  std::vector<RecordedChannel> channels_;
  std::uint16_t scan_ = 0, pose_ = 0, cycle_ = 0, params_ = 0, geometry_ = 0, report_ = 0;
  std::uint16_t tf_ = 0, plot_ = 0;
  std::uint16_t grid_ = 0, scene_ = 0;
  double last_grid_s_ = -1e300;
  std::optional<std::uint64_t> last_params_version_;
  std::vector<double> last_angles_;
  core::Pose2 last_mount_;
  double last_max_range_ = -1.0;
  int params_index_ = -1;
};

/// Reads one of our recordings; a truncated or damaged file gives its whole cycles before the
/// damage (`complete` false, `problem` says where). Not a recording at all is an error.
[[nodiscard]] Result<Recording> readRecording(const std::filesystem::path& file);

/// A CARMEN log (FLASER and ODOM lines) as a recording: each scan with its odometry pose, the
/// velocity of the nearest ODOM line, and a target 3 m ahead (no goal is logged).
[[nodiscard]] Result<Recording> importCarmen(const std::filesystem::path& log);

/// Where recordings go by default: $COLAV_RECORD_DIR when set; else the source tree's logs/
/// for a program run from its build tree; else, installed, the user's data folder
/// ($XDG_DATA_HOME or ~/.local/share, then colav/recordings).
[[nodiscard]] std::filesystem::path defaultRecordingFolder();
/// A new file in `folder` for a drive of `scenario`: YYYYmmdd-HHMMSS-<scenario>.mcap (with -2,
/// -3, ... if that is taken).
[[nodiscard]] std::filesystem::path newRecordingPath(const std::filesystem::path& folder,
                                                     const std::string& scenario);
/// Removes the oldest recordings (*.mcap) in `folder`, but never `keep`, until they take at
/// most `cap_bytes` together; how many it removed.
int enforceRecordingCap(const std::filesystem::path& folder, std::uintmax_t cap_bytes,
                        const std::filesystem::path& keep = {});

/// Our recording or a CARMEN log, told apart by content (the MCAP magic).
[[nodiscard]] Result<Recording> readDriveLog(const std::filesystem::path& file);

}  // namespace colav::sim
