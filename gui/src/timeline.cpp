#include "timeline.hpp"

#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>

namespace colav::gui {

Timeline::Timeline(QWidget* parent) : QWidget(parent) {
  setMinimumHeight(56);
  setToolTip(tr("The replay's cycles: click or drag to go to one; red marks are where the "
                "current parameters change the recorded command most"));
}

void Timeline::setSnapshot(const SnapshotPtr& snapshot) {
  snapshot_ = snapshot;
  text_.clear();
  if (snapshot_ && snapshot_->recorded) {
    const RecordedView& r = *snapshot_->recorded;
    const Snapshot& s = *snapshot_;
    text_ =
        tr("cycle %1 / %2   recorded: v %3 m/s, ω %4 rad/s (%5)   now: v %6 m/s, ω %7 rad/s (%8)")
            .arg(r.index + 1)
            .arg(r.cycles)
            .arg(r.command.v, 0, 'f', 2)
            .arg(r.command.omega, 0, 'f', 2)
            .arg(QString::fromUtf8(core::toString(r.outcome).data()))
            .arg(s.planner_command.v, 0, 'f', 2)
            .arg(s.planner_command.omega, 0, 'f', 2)
            .arg(QString::fromUtf8(core::toString(s.outcome).data()));
  }
  update();
}

QString Timeline::text() const { return text_; }

QRectF Timeline::bar() const { return QRectF(10, 30, width() - 20, 14); }

void Timeline::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.drawText(QRectF(10, 4, width() - 20, 22), Qt::AlignLeft | Qt::AlignVCenter,
             text_.isEmpty() ? tr("no replay: File > Open recording…") : text_);
  const QRectF b = bar();
  p.setPen(QColor(160, 160, 160));
  p.setBrush(QColor(235, 235, 235));
  p.drawRect(b);
  if (!snapshot_ || !snapshot_->recorded || snapshot_->recorded->cycles <= 0) return;
  const RecordedView& r = *snapshot_->recorded;
  const auto x = [&](int i) {
    return b.left() + b.width() * (r.cycles > 1 ? static_cast<double>(i) / (r.cycles - 1) : 0.0);
  };
  p.setPen(QPen(QColor(210, 30, 30), 2));
  for (int m : r.marks) p.drawLine(QPointF(x(m), b.top()), QPointF(x(m), b.bottom()));
  p.setPen(QColor(40, 40, 120));
  p.setBrush(QColor(90, 90, 200));
  p.drawRect(QRectF(x(r.index) - 3, b.top() - 4, 6, b.height() + 8));
}

void Timeline::seekAt(double px, bool dragging) {
  if (!snapshot_ || !snapshot_->recorded || snapshot_->recorded->cycles <= 0) return;
  const QRectF b = bar();
  const double f = std::clamp((px - b.left()) / b.width(), 0.0, 1.0);
  const int cycle = static_cast<int>(std::lround(f * (snapshot_->recorded->cycles - 1)));
  // A drag moves over many pixels of one cycle, and a seek re-plans up to it: a drag asks only
  // for a new cycle (a click always seeks, so it also re-plans the cycle shown).
  if (!dragging || cycle != snapshot_->recorded->index) emit seekRequested(cycle);
}

void Timeline::mousePressEvent(QMouseEvent* e) { seekAt(e->position().x(), false); }
void Timeline::mouseMoveEvent(QMouseEvent* e) {
  if (e->buttons() & Qt::LeftButton) seekAt(e->position().x(), true);
}

}  // namespace colav::gui
