#pragma once

#include <QTimer>
#include <QWidget>

#include <functional>

#include "meta_types.hpp"

class QComboBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;

namespace colav::gui {

/// The robot: the simulator or a UDP robot (address, port, robot id, key file), the link's
/// status (round trip, loss, scan age, the robot's state), a warning when the link is quiet or
/// unauthenticated, and the emergency stop (the space bar anywhere in the window) and its release.
class ConnectionPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ConnectionPanel(QWidget* parent = nullptr);

  /// The link goes quiet for this long: a warning.
  static constexpr double kQuietWarningS = 1.0;

  [[nodiscard]] RobotAddress address() const;
  void setAddress(const RobotAddress& address);
  /// The robot now driven (null: the simulator), and what connecting said.
  void setRobot(LinkRobotPtr robot, const QString& message);
  [[nodiscard]] const LinkRobotPtr& robot() const { return robot_; }
  /// The status line and the warning as shown (for tests and scripts).
  [[nodiscard]] QString statusText() const;
  [[nodiscard]] QString warningText() const;
  /// Shows the latch of the simulator's emergency stop (a robot's comes over the link).
  void setEmergencyShown(bool latched);
  /// The drive has ended: the panel claims no control and warns of no quiet link.
  void setDriveOver(bool over);

 signals:
  void connectRequested(colav::gui::RobotAddress address);
  void disconnectRequested();
  void emergencyStopRequested();
  void releaseRequested();

 private:
  void refresh();

  QComboBox* backend_ = nullptr;
  QLineEdit* host_ = nullptr;
  QSpinBox* port_ = nullptr;
  QSpinBox* robot_id_ = nullptr;
  QLineEdit* key_ = nullptr;
  QPushButton* connect_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* warning_ = nullptr;
  QPushButton* stop_ = nullptr;
  QPushButton* release_ = nullptr;
  QTimer timer_;
  LinkRobotPtr robot_;
  bool sim_latched_ = false;
  bool drive_over_ = false;
  bool connecting_ = false;
  std::function<void()> enable_fields_;
};

}  // namespace colav::gui
