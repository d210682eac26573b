#pragma once

#include <QWidget>

#include "colav/sim/runner.hpp"

namespace colav::gui {

/// An on-screen stick: press and drag from the centre to drive (up: ahead, left: left); holding
/// the mouse button is the deadman, letting go stops the robot.
class JoystickPad : public QWidget {
  Q_OBJECT

 public:
  explicit JoystickPad(QWidget* parent = nullptr);
  [[nodiscard]] QSize sizeHint() const override { return {140, 140}; }
  [[nodiscard]] const sim::TeleopInput& input() const { return input_; }

 signals:
  void inputChanged(colav::sim::TeleopInput input);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;

 private:
  void setFrom(const QPointF& pos, bool held);
  sim::TeleopInput input_;
};

}  // namespace colav::gui
