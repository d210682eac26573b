#include "colav/sim/replay_robot.hpp"

#include <algorithm>
#include <cmath>

namespace colav::sim {

ReplayRobot::ReplayRobot(std::shared_ptr<const Recording> recording, std::string name)
    : recording_(std::move(recording)), name_(std::move(name)) {}

bool ReplayRobot::nextFrame(SensorFrame& frame) {
  if (next_ >= static_cast<int>(recording_->cycles.size())) return false;
  frame = recording_->cycles[static_cast<size_t>(next_)].frame;
  ++next_;
  return true;
}

std::string ReplayRobot::error() const {
  return next_ >= static_cast<int>(recording_->cycles.size()) ? "the recording ended" : "";
}

const RecordedCycle* ReplayRobot::current() const {
  if (next_ <= 0) return nullptr;
  return &recording_->cycles[static_cast<size_t>(next_ - 1)];
}

Scenario replayScenario(const Recording& rec) {
  Scenario s;
  if (!rec.scenario_text.empty()) {
    if (auto parsed = parseScenario(rec.scenario_text, rec.scenario_name + " (recorded)"))
      s = parsed.value();
  }
  if (s.name.empty()) s.name = rec.scenario_name;
  const core::Params p = rec.params.empty() ? core::Params{} : rec.params.front();
  if (rec.scenario_text.empty()) {
    // The body the parameters describe: the circle of a round robot, else the parameters' box.
    static_cast<core::RobotLimits&>(s.robot) = core::robotOf(p);
    s.params = p;
    if (!rec.cycles.empty()) {
      const core::Target& t = rec.cycles.back().target;
      s.goal.position = t.pose.position();
      s.robot.start = rec.cycles.front().frame.pose;
    }
  }
  // The recording, not a clock, decides when the replay ends.
  if (!rec.cycles.empty()) {
    s.duration_s = std::max(s.duration_s, rec.cycles.back().frame.stamp_s -
                                              rec.cycles.front().frame.stamp_s + 10.0);
  }
  s.stuck_after_s = 1e9;
  return s;
}

}  // namespace colav::sim
