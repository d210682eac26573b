#include "connection_panel.hpp"

#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

namespace colav::gui {

ConnectionPanel::ConnectionPanel(QWidget* parent) : QWidget(parent), timer_(this) {
  auto* form = new QFormLayout;
  backend_ = new QComboBox;
  backend_->addItem(tr("simulator"));
  backend_->addItem(tr("UDP robot"));
  backend_->setToolTip(tr("Who is driven: the scenario's simulator, or a robot over the colav "
                          "link (colav-robot, or a real base)"));
  backend_->setAccessibleName(tr("Robot backend"));
  backend_->setAccessibleDescription(tr("Robot backend"));  // a combo's name is its item here
  form->addRow(tr("Robot"), backend_);
  host_ = new QLineEdit("127.0.0.1");
  host_->setToolTip(tr("The robot's address: a name, an IPv4 or an IPv6 address"));
  host_->setAccessibleName(tr("Robot address"));
  form->addRow(tr("Address"), host_);
  port_ = new QSpinBox;
  port_->setRange(1, 65535);
  port_->setValue(5600);
  port_->setAccessibleName(tr("Robot port"));
  form->addRow(tr("Port"), port_);
  robot_id_ = new QSpinBox;
  robot_id_->setRange(0, 1 << 30);
  robot_id_->setValue(1);
  robot_id_->setAccessibleName(tr("Robot id"));
  form->addRow(tr("Robot id"), robot_id_);
  key_ = new QLineEdit;
  key_->setPlaceholderText(tr("none: unauthenticated"));
  key_->setAccessibleName(tr("Key file"));
  key_->setToolTip(tr("Pre-shared key file: the link is authenticated with HMAC-SHA256"));
  auto* browse = new QPushButton(tr("…"));
  browse->setFixedWidth(30);
  browse->setAccessibleName(tr("Choose the key file"));
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, tr("The link's key file"));
    if (!f.isEmpty()) key_->setText(f);
  });
  auto* key_row = new QHBoxLayout;
  key_row->addWidget(key_);
  key_row->addWidget(browse);
  form->addRow(tr("Key file"), key_row);
  connect_ = new QPushButton(tr("Connect"));
  connect_->setAccessibleName(tr("Connect"));
  form->addRow(QString(), connect_);

  status_ = new QLabel(tr("simulator"));
  status_->setWordWrap(true);
  status_->setAccessibleName(tr("Robot status"));
  warning_ = new QLabel;
  warning_->setWordWrap(true);
  warning_->setAccessibleName(tr("Robot warning"));
  warning_->setStyleSheet("color: #b00000; font-weight: bold;");
  stop_ = new QPushButton(tr("EMERGENCY STOP  (space)"));
  stop_->setObjectName("emergency_stop");
  stop_->setAccessibleName(tr("Emergency stop (Robot panel)"));
  stop_->setMinimumHeight(44);
  stop_->setStyleSheet("QPushButton { background: #c62828; color: white; font-weight: bold; }");
  stop_->setToolTip(tr("Stops the robot at full deceleration and keeps it stopped until "
                       "released; the space bar does it too, anywhere in the window"));
  release_ = new QPushButton(tr("Release the emergency stop"));
  release_->setObjectName("release_emergency");
  release_->setAccessibleName(tr("Release emergency stop (Robot panel)"));
  release_->setEnabled(false);

  auto* column = new QVBoxLayout(this);
  column->addLayout(form);
  column->addWidget(status_);
  column->addWidget(warning_);
  column->addWidget(stop_);
  column->addWidget(release_);
  column->addStretch(1);

  const auto udp = [this] { return backend_->currentIndex() == 1; };
  const auto enableFields = [this, udp] {
    for (QWidget* w : std::initializer_list<QWidget*>{host_, port_, robot_id_, key_}) {
      w->setEnabled(udp() && !robot_);
    }
    connect_->setEnabled(udp() && !connecting_);
    connect_->setText(robot_ ? tr("Disconnect") : tr("Connect"));
    connect_->setAccessibleName(connect_->text());
  };
  connect(backend_, &QComboBox::currentIndexChanged, this, [this, enableFields](int i) {
    if (i == 0 && robot_) emit disconnectRequested();
    enableFields();
  });
  connect(connect_, &QPushButton::clicked, this, [this, enableFields] {
    if (robot_) {
      emit disconnectRequested();
      return;
    }
    connecting_ = true;
    status_->setText(tr("connecting to %1:%2 …").arg(host_->text()).arg(port_->value()));
    enableFields();
    emit connectRequested(address());
  });
  connect(stop_, &QPushButton::clicked, this, &ConnectionPanel::emergencyStopRequested);
  connect(release_, &QPushButton::clicked, this, &ConnectionPanel::releaseRequested);
  connect(&timer_, &QTimer::timeout, this, &ConnectionPanel::refresh);
  timer_.start(100);
  enableFields();
  // Keep the field states in step with the connection.
  connect(this, &ConnectionPanel::disconnectRequested, this, enableFields, Qt::QueuedConnection);
  enable_fields_ = enableFields;
}

RobotAddress ConnectionPanel::address() const {
  RobotAddress a;
  a.host = host_->text().trimmed().toStdString();
  a.port = port_->value();
  a.robot_id = static_cast<std::uint32_t>(robot_id_->value());
  a.key_file = key_->text().trimmed().toStdString();
  return a;
}

void ConnectionPanel::setAddress(const RobotAddress& a) {
  host_->setText(QString::fromStdString(a.host));
  port_->setValue(a.port);
  robot_id_->setValue(static_cast<int>(a.robot_id));
  key_->setText(QString::fromStdString(a.key_file));
}

void ConnectionPanel::setRobot(LinkRobotPtr robot, const QString& message) {
  robot_ = std::move(robot);
  connecting_ = false;
  if (robot_) {
    const QSignalBlocker block(backend_);
    backend_->setCurrentIndex(1);
  }
  status_->setText(robot_ ? tr("connected: %1").arg(message) : message);
  enable_fields_();
  refresh();
}

void ConnectionPanel::setDriveOver(bool over) {
  if (over == drive_over_) return;
  drive_over_ = over;
  refresh();
}

void ConnectionPanel::setEmergencyShown(bool latched) {
  if (latched == sim_latched_) return;  // told every snapshot; the timer refreshes the rest
  sim_latched_ = latched;
  refresh();
}

QString ConnectionPanel::statusText() const { return status_->text(); }
QString ConnectionPanel::warningText() const { return warning_->text(); }

void ConnectionPanel::refresh() {
  QStringList warnings;
  bool latched = sim_latched_;
  if (robot_) {
    const link::LinkStatus st = robot_->status();
    latched = latched || st.emergency_latched;
    QStringList parts;
    parts << QString::fromStdString(std::string(robot_->name()));
    parts << (st.rtt_s >= 0 ? tr("rtt %1 ms").arg(1e3 * st.rtt_s, 0, 'f', 1) : tr("rtt —"));
    parts << tr("loss %1 %").arg(100.0 * st.loss, 0, 'f', 1);
    parts << (st.scan_age_s >= 0 ? tr("scan %1 s old").arg(st.scan_age_s, 0, 'f', 2)
                                 : tr("no scan yet"));
    parts << QString::fromUtf8(link::toString(st.state));
    // Once the drive is over the robot is handed back: no claim of control, and a quiet link
    // is no longer a drive in danger.
    if (st.in_control && !drive_over_) parts << tr("in control");
    if (drive_over_) parts << tr("drive over");
    // Over, a quiet link is no danger to a drive, but the numbers above are old: say so.
    if (drive_over_ && st.quiet_s > kQuietWarningS) {
      parts << tr("nothing heard for %1 s").arg(st.quiet_s, 0, 'f', 0);
    }
    // What the robot would not take of ours, as it told us: a key mismatch, or someone else
    // sending as us (then our commands are refused as stale).
    if (st.refused_by_robot > 0) {
      parts << tr("%1 refused by the robot").arg(static_cast<qulonglong>(st.refused_by_robot));
    }
    status_->setText(parts.join(QStringLiteral(" · ")));
    if (st.quiet_s > kQuietWarningS && !drive_over_) {
      warnings << tr("link quiet for %1 s: the robot brakes by itself").arg(st.quiet_s, 0, 'f', 1);
    }
    if (!st.keyed) {
      warnings << tr("not authenticated: whoever reaches the robot can read its data, drive it "
                     "by copying our session, lock us out, and send us false scans");
    }
    if (!st.notice.empty()) warnings << tr("robot: %1").arg(QString::fromStdString(st.notice));
    if (robot_->heldAfterStop() && !latched) {
      warnings << tr("the robot's stop was released elsewhere: release here to drive on");
    }
    if (st.collided) warnings << tr("the robot reports a collision");
  }
  if (latched) warnings.prepend(tr("EMERGENCY STOP latched"));
  warning_->setText(warnings.join('\n'));
  status_->setAccessibleDescription(status_->text());  // named labels' texts, over AT-SPI
  warning_->setAccessibleDescription(warning_->text());
  release_->setEnabled(latched);
}

}  // namespace colav::gui
