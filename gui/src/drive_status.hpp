#pragma once

#include <QColor>
#include <QString>

#include "snapshot.hpp"

namespace colav::gui {

/// What the drive is doing, said once for every place that shows it (the map's overlay, the
/// status bar, the tool bar and the Robot panel), so they never disagree.
enum class DriveState { kPaused, kDriving, kTeleop, kEmergency, kEnded };

struct DriveStatus {
  DriveState state = DriveState::kPaused;
  /// "paused", "driving", "teleop (direct): …", "EMERGENCY STOP latched", "ended: stuck — …".
  QString headline;
  QColor color;
};

/// The status of the drive a snapshot shows; `deadman`: a person holds a drive key or the stick.
[[nodiscard]] DriveStatus driveStatus(const Snapshot& snapshot, bool deadman);

/// The status bar's line: the headline, the time, the scenario and robot, the planner's word and
/// the recording.
[[nodiscard]] QString statusLine(const Snapshot& snapshot, const DriveStatus& status);

}  // namespace colav::gui
