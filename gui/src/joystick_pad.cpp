#include "joystick_pad.hpp"

#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>

namespace colav::gui {

JoystickPad::JoystickPad(QWidget* parent) : QWidget(parent) {
  setMinimumSize(100, 100);
  // Its own size, however big the window: the Robot panel below it takes the rest.
  setMaximumSize(260, 220);
  setAccessibleName(tr("Drive stick"));
  setToolTip(tr("Drag to drive; the robot moves only while the button is held"));
}

void JoystickPad::setFrom(const QPointF& pos, bool held) {
  const QPointF c(width() / 2.0, height() / 2.0);
  const double r = std::min(width(), height()) / 2.0 - 8.0;
  double fwd = (c.y() - pos.y()) / r, left = (c.x() - pos.x()) / r;
  const double m = std::hypot(fwd, left);
  if (m > 1.0) {
    fwd /= m;
    left /= m;
  }
  input_ = held ? sim::TeleopInput{fwd, left, true} : sim::TeleopInput{};
  update();
  emit inputChanged(input_);
}

void JoystickPad::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) setFrom(e->position(), true);
}

void JoystickPad::mouseMoveEvent(QMouseEvent* e) {
  if (input_.deadman) setFrom(e->position(), true);
}

void JoystickPad::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) setFrom(e->position(), false);
}

void JoystickPad::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QPointF c(width() / 2.0, height() / 2.0);
  const double r = std::min(width(), height()) / 2.0 - 8.0;
  p.setPen(QPen(QColor(120, 120, 120), 1.5));
  p.setBrush(input_.deadman ? QColor(210, 235, 210) : QColor(235, 235, 235));
  p.drawEllipse(c, r, r);
  const QPointF knob = c + QPointF(-input_.left * r, -input_.forward * r);
  p.setBrush(input_.deadman ? QColor(40, 150, 60) : QColor(150, 150, 150));
  p.drawEllipse(knob, 10, 10);
}

}  // namespace colav::gui
