#include "live_panel.hpp"

#include <QAction>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

namespace colav::gui {

LivePanel::LivePanel(QAction* toggle, QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  toggle_ = new QToolButton(this);
  toggle_->setDefaultAction(toggle);  // checked and enabled as the action is, wherever toggled
  toggle_->setAccessibleName(tr("Serve live view"));
  toggle_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  toggle_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  // On at a glance: green while serving.
  toggle_->setStyleSheet(
      "QToolButton { padding: 4px 10px; }"
      "QToolButton:checked { background: #c8e6c9; border: 2px solid #2e7d32; font-weight: bold; }");
  layout->addWidget(toggle_);
  auto* form = new QFormLayout;
  port_ = new QSpinBox(this);
  port_->setRange(0, 65535);
  port_->setValue(kDefaultPort);
  port_->setAccessibleName(tr("Live view port"));
  port_->setToolTip(
      tr("The TCP port on 127.0.0.1 (0: any free one); applies when the live view starts"));
  form->addRow(tr("Port"), port_);
  layout->addLayout(form);
  status_ = new QLabel(this);
  status_->setAccessibleName(tr("Live view status"));
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(status_);
  auto* note = new QLabel(
      tr("Foxglove or Lichtblick: open a \"Foxglove WebSocket\" connection to the address above. "
         "Only this machine can reach it (127.0.0.1). The protocol has NO authentication: any "
         "program here can watch the drive and steer the robot (a Twist on /cmd_vel, Foxglove's "
         "Teleop panel, capped by the planner's braking checks)."),
      this);
  note->setAccessibleName(tr("Live view note"));
  note->setAccessibleDescription(note->text());
  note->setWordWrap(true);
  note->setStyleSheet("color: #8a4b00;");
  layout->addWidget(note);
  layout->addStretch(1);
  setServing(false, 0);
}

int LivePanel::port() const { return port_->value(); }

void LivePanel::setPort(int port) { port_->setValue(port); }

void LivePanel::setServing(bool serving, int port, const QString& problem) {
  QString text;
  if (serving) {
    text = tr("Serving ws://127.0.0.1:%1").arg(port);
    status_->setStyleSheet("color: #1b5e20; font-weight: bold;");
  } else if (!problem.isEmpty()) {
    text = tr("Not serving: %1").arg(problem);
    status_->setStyleSheet("color: #b71c1c;");
  } else {
    text = tr("Not serving");
    status_->setStyleSheet({});
  }
  status_->setText(text);
  status_->setAccessibleDescription(text);
  port_->setEnabled(!serving);
}

QString LivePanel::statusText() const { return status_->text(); }

}  // namespace colav::gui
