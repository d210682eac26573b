#pragma once

#include <QWidget>

#include "snapshot.hpp"


namespace colav::gui {

/// A replay's timeline: the cycles as a bar, the current one as a handle, the cycles where the
/// current parameters change the recorded command most as red marks; click or drag to go to a
/// cycle. Beside it, the recorded and the new command of the cycle shown.
class Timeline : public QWidget {
  Q_OBJECT

 public:
  explicit Timeline(QWidget* parent = nullptr);
  void setSnapshot(const SnapshotPtr& snapshot);
  [[nodiscard]] QString text() const;
  [[nodiscard]] QSize sizeHint() const override { return {600, 64}; }

 signals:
  void seekRequested(int cycle);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;

 private:
  [[nodiscard]] QRectF bar() const;
  void seekAt(double x, bool dragging);

  SnapshotPtr snapshot_;
  QString text_;
};

}  // namespace colav::gui
