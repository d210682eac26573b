#pragma once

// The value types that cross threads in queued signals; declared before any signal uses them.
#include <QMetaType>

#include "colav/core/params.hpp"
#include "colav/sim/link_robot.hpp"
#include "colav/sim/recording.hpp"
#include "colav/sim/scenario.hpp"
#include "snapshot.hpp"
#include "thread_handover.hpp"

Q_DECLARE_METATYPE(colav::gui::SnapshotPtr)
Q_DECLARE_METATYPE(colav::sim::Scenario)
Q_DECLARE_METATYPE(colav::core::Params)
Q_DECLARE_METATYPE(colav::sim::GoalSpec)

namespace colav::gui {
/// Where the studio's robot is: the link's address, the robot's id and the key file (empty: none).
struct RobotAddress {
  std::string host = "127.0.0.1";
  int port = 5600;
  std::uint32_t robot_id = 1;
  std::string key_file;
};
using LinkRobotPtr = std::shared_ptr<sim::LinkRobot>;
using RecordingPtr = std::shared_ptr<const sim::Recording>;
// As the controller's robotConnected carries it to the window (thread_handover.hpp).
using HandedLinkRobot = handover::Handed<LinkRobotPtr>;
}  // namespace colav::gui
Q_DECLARE_METATYPE(colav::gui::RobotAddress)
Q_DECLARE_METATYPE(colav::gui::LinkRobotPtr)
Q_DECLARE_METATYPE(colav::gui::RecordingPtr)
Q_DECLARE_METATYPE(colav::gui::HandedLinkRobot)
