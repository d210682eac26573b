#include "map_view.hpp"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>

#include "qt_eigen.hpp"

namespace colav::gui {
namespace {

constexpr unsigned kDefaultLayers = ~0u;

QColor cellColor(std::uint8_t v) {
  switch (v) {
    case core::kExit:
      return {255, 214, 90, 120};
    case core::kOccupied:
      return {230, 80, 70, 95};
    case core::kHit:
      return {150, 20, 20, 220};
    default:
      return {0, 0, 0, 0};
  }
}

QPolygonF footprintPolygon(const core::Footprint& fp, const core::Pose2& pose) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  QPolygonF poly;
  for (const auto& [u, w] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    const double x = u * fp.half_length, y = w * fp.half_width;
    poly << QPointF(pose.x + c * x - s * y, pose.y + s * x + c * y);
  }
  return poly;
}

QPolygonF boxPolygon(const sim::Shape& b) {
  return footprintPolygon({b.half.x(), b.half.y(), 0.0}, {b.center.x(), b.center.y(), b.yaw});
}

/// A pen `px` pixels wide whatever the zoom.
QPen cosmetic(const QColor& color, double px, Qt::PenStyle style = Qt::SolidLine) {
  QPen pen(color, px, style, Qt::RoundCap, Qt::RoundJoin);
  pen.setCosmetic(true);
  return pen;
}

}  // namespace

const std::vector<LayerInfo>& layerInfos() {
  static const std::vector<LayerInfo> infos = {
      {Layer::kWorld, "world", "obstacles (true)", QColor(90, 90, 100)},
      {Layer::kGrid, "grid", "grid: ellipses / exits / hits", QColor(230, 80, 70)},
      {Layer::kEllipses, "ellipses", "ellipse outlines", QColor(200, 60, 60)},
      {Layer::kLaser, "laser", "laser hits", QColor(30, 110, 230)},
      {Layer::kRawPath, "raw_path", "A* path", QColor(240, 150, 20)},
      {Layer::kSmoothPath, "smooth_path", "smoothed path", QColor(20, 160, 60)},
      {Layer::kTriangle, "triangle", "triangle, collision point", QColor(0, 170, 190)},
      {Layer::kTarget, "target", "local target", QColor(200, 0, 200)},
      {Layer::kRobot, "robot", "robot", QColor(20, 60, 200)},
      {Layer::kTrail, "trail", "trail", QColor(120, 120, 120)},
      {Layer::kGoal, "goal", "goal", QColor(0, 130, 0)},
      {Layer::kRecorded, "recorded", "recorded (replay): path, triangle", QColor(110, 60, 160)},
      {Layer::kLegend, "legend", "legend", QColor(0, 0, 0)},
  };
  return infos;
}

MapView::MapView(QWidget* parent) : QWidget(parent), layers_(kDefaultLayers) {
  setMouseTracking(true);
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
  setAttribute(Qt::WA_OpaquePaintEvent);
}

void MapView::setSnapshot(SnapshotPtr snapshot) {
  snapshot_ = std::move(snapshot);
  rebuildGridImage();
  if (!fitted_ && snapshot_) {
    fitToWorld();
    fitted_ = true;
  }
  update();
}

void MapView::setLayerVisible(Layer layer, bool visible) {
  const auto bit = static_cast<unsigned>(layer);
  layers_ = visible ? (layers_ | bit) : (layers_ & ~bit);
  update();
}

bool MapView::layerVisible(Layer layer) const {
  return (layers_ & static_cast<unsigned>(layer)) != 0;
}

void MapView::setView(const QPointF& world, double pixels_per_m) {
  center_ = world;
  scale_ = std::clamp(pixels_per_m, 2.0, 2000.0);
  fitted_ = true;
  user_view_ = true;
  update();
}

void MapView::fitToWorld() {
  if (!snapshot_) return;
  // Bounds by hand: QRectF::united ignores rectangles of no size, which points are.
  double x0 = snapshot_->pose.x, x1 = x0, y0 = snapshot_->pose.y, y1 = y0;
  const auto add = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  add(snapshot_->goal.position.x(), snapshot_->goal.position.y());
  for (const auto& ps : snapshot_->shapes) {
    const double r = ps.shape.kind == sim::Shape::Kind::kCircle ? ps.shape.radius : ps.shape.half.norm();
    add(ps.shape.center.x() - r, ps.shape.center.y() - r);
    add(ps.shape.center.x() + r, ps.shape.center.y() + r);
  }
  if (snapshot_->shapes.empty()) {
    // No world known (a robot, a replay): what the laser sees and where the robot went.
    for (const auto& h : snapshot_->hits) add(h.x(), h.y());
    for (const auto& p : snapshot_->trail) add(p.x(), p.y());
  }
  const QRectF box(QPointF(x0 - 1.0, y0 - 1.0), QPointF(x1 + 1.0, y1 + 1.0));
  center_ = box.center();
  scale_ = std::clamp(std::min(width() / box.width(), height() / box.height()), 2.0, 2000.0);
  update();
}

QTransform MapView::worldTransform(const QSize& size) const {
  QTransform t;
  t.translate(size.width() / 2.0, size.height() / 2.0);
  t.scale(scale_, -scale_);
  t.translate(-center_.x(), -center_.y());
  return t;
}

QPointF MapView::toWorld(const QPointF& widget) const {
  return worldTransform(size()).inverted().map(widget);
}

QPointF MapView::toWidget(const QPointF& world) const { return worldTransform(size()).map(world); }

void MapView::rebuildGridImage() {
  if (!snapshot_ || !snapshot_->has_cycle) {
    grid_image_ = {};
    return;
  }
  const core::OccupancyGrid& g = snapshot_->diagnostics.grid;
  if (g.width() <= 0 || g.height() <= 0) {
    grid_image_ = {};
    return;
  }
  // One pixel a cell, drawn scaled: a 200 x 200 grid costs one image, not 40,000 rectangles.
  if (grid_image_.width() != g.width() || grid_image_.height() != g.height()) {
    grid_image_ = QImage(g.width(), g.height(), QImage::Format_ARGB32_Premultiplied);
  }
  QRgb lut[4];
  for (int v = 0; v < 4; ++v) lut[v] = qPremultiply(cellColor(static_cast<std::uint8_t>(v)).rgba());
  const std::uint8_t* cells = g.data();
  for (int y = 0; y < g.height(); ++y) {
    auto* row = reinterpret_cast<QRgb*>(grid_image_.scanLine(y));
    const std::uint8_t* src = cells + static_cast<size_t>(y) * g.width();
    for (int x = 0; x < g.width(); ++x) row[x] = lut[std::min<int>(src[x], 3)];
  }
}

void MapView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  render(painter, size());
}

void MapView::render(QPainter& painter, const QSize& size) const {
  painter.fillRect(QRect(QPoint(0, 0), size), QColor(250, 250, 247));
  if (!snapshot_) {
    painter.drawText(QRect(QPoint(0, 0), size), Qt::AlignCenter, tr("Open a scenario"));
    return;
  }
  const Snapshot& s = *snapshot_;
  const core::Diagnostics& d = s.diagnostics;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  painter.setTransform(worldTransform(size));
  const auto on = [this](Layer l) { return layerVisible(l); };
  const auto color = [](Layer l) {
    for (const auto& i : layerInfos()) {
      if (i.layer == l) return i.color;
    }
    return QColor(Qt::black);
  };

  if (on(Layer::kGrid) && !grid_image_.isNull()) {
    const core::OccupancyGrid& g = d.grid;
    painter.setRenderHint(QPainter::SmoothPixmapTransform, false);
    painter.drawImage(QRectF(g.origin().x(), g.origin().y(), g.width() * g.cellSize(),
                             g.height() * g.cellSize()),
                      grid_image_);
    painter.setPen(cosmetic(QColor(180, 180, 180), 1.0, Qt::DashLine));
    painter.setBrush(Qt::NoBrush);
    painter.drawRect(QRectF(g.origin().x(), g.origin().y(), g.width() * g.cellSize(),
                            g.height() * g.cellSize()));
  }
  if (on(Layer::kWorld)) {
    painter.setPen(cosmetic(color(Layer::kWorld).darker(130), 1.0));
    painter.setBrush(QColor(120, 120, 130, 170));
    for (const auto& ps : s.shapes) {
      if (ps.shape.kind == sim::Shape::Kind::kCircle) {
        painter.drawEllipse(toQt(ps.shape.center), ps.shape.radius, ps.shape.radius);
      } else {
        painter.drawPolygon(boxPolygon(ps.shape));
      }
    }
  }
  if (on(Layer::kEllipses) && d.ellipses.size() < 3000) {
    painter.setPen(cosmetic(color(Layer::kEllipses), 0.6));
    painter.setBrush(Qt::NoBrush);
    for (const auto& e : d.ellipses) {
      painter.save();
      painter.translate(toQt(e.center));
      painter.rotate(e.heading * 180.0 / M_PI);
      painter.drawEllipse(QPointF(0, 0), e.axes.along, e.axes.across);
      painter.restore();
    }
  }
  if (on(Layer::kTrail) && s.trail.size() > 1) {
    QPolygonF trail;
    for (const auto& p : s.trail) trail << toQt(p);
    painter.setPen(cosmetic(color(Layer::kTrail), 1.5, Qt::DotLine));
    painter.drawPolyline(trail);
  }
  if (on(Layer::kLaser)) {
    painter.setPen(cosmetic(color(Layer::kLaser), 2.5));
    QPolygonF pts;
    for (const auto& h : s.hits) pts << toQt(h);
    painter.drawPoints(pts);
  }
  const auto polyline = [&](const std::vector<core::Vec2>& path, const QPen& pen) {
    if (path.size() < 2) return;
    QPolygonF line;
    for (const auto& p : path) line << toQt(p);
    painter.setPen(pen);
    painter.setBrush(Qt::NoBrush);
    painter.drawPolyline(line);
  };
  if (on(Layer::kRawPath)) polyline(d.raw_path, cosmetic(color(Layer::kRawPath), 1.5));
  if (on(Layer::kSmoothPath)) polyline(d.smoothed_path, cosmetic(color(Layer::kSmoothPath), 2.5));
  if (on(Layer::kTriangle) && d.has_triangle) {
    const auto& t = d.triangle;
    QColor fill = color(Layer::kTriangle);
    fill.setAlpha(60);
    painter.setPen(cosmetic(color(Layer::kTriangle), 1.5));
    painter.setBrush(fill);
    painter.drawPolygon(QPolygonF{toQt(t.robot), toQt(t.collision), toQt(t.visible)});
    const double r = 4.0 / scale_;
    painter.setPen(cosmetic(QColor(220, 0, 0), 2.0));
    painter.drawLine(toQt(t.collision) + QPointF(-r, -r), toQt(t.collision) + QPointF(r, r));
    painter.drawLine(toQt(t.collision) + QPointF(-r, r), toQt(t.collision) + QPointF(r, -r));
    painter.setBrush(color(Layer::kTriangle));
    painter.drawEllipse(toQt(t.visible), r, r);
  }
  if (on(Layer::kRecorded) && s.recorded) {
    // What the planner did then, dashed, beside what it does now with these parameters.
    const RecordedView& r = *s.recorded;
    polyline(r.raw_path, cosmetic(color(Layer::kRecorded), 1.2, Qt::DotLine));
    polyline(r.smoothed_path, cosmetic(color(Layer::kRecorded), 2.0, Qt::DashLine));
    if (r.has_triangle) {
      painter.setPen(cosmetic(color(Layer::kRecorded), 1.5, Qt::DashLine));
      painter.setBrush(Qt::NoBrush);
      painter.drawPolygon(QPolygonF{toQt(r.triangle.robot), toQt(r.triangle.collision), toQt(r.triangle.visible)});
    }
  }
  if (on(Layer::kTarget) && s.has_cycle) {
    const double r = 5.0 / scale_;
    painter.setPen(cosmetic(color(Layer::kTarget), 2.0));
    painter.setBrush(Qt::NoBrush);
    painter.drawRect(QRectF(toQt(d.local_target) - QPointF(r, r), QSizeF(2 * r, 2 * r)));
  }
  if (on(Layer::kGoal)) {
    const QPointF g = toQt(s.goal.position);
    QColor fill = color(Layer::kGoal);
    fill.setAlpha(40);
    painter.setPen(cosmetic(color(Layer::kGoal), 2.0));
    painter.setBrush(fill);
    painter.drawEllipse(g, s.goal.tolerance_m, s.goal.tolerance_m);
    if (s.goal.yaw) {
      const double L = std::max(s.goal.tolerance_m, 0.3);
      painter.drawLine(g, g + L * QPointF(std::cos(*s.goal.yaw), std::sin(*s.goal.yaw)));
    }
  }
  if (on(Layer::kRobot)) {
    painter.setPen(cosmetic(color(Layer::kRobot), 2.0));
    painter.setBrush(QColor(60, 110, 230, 90));
    painter.drawPolygon(footprintPolygon(s.footprint, s.pose));
    const QPointF c = toQt(s.pose.position());
    painter.drawLine(c, c + s.footprint.half_length * 1.4 *
                                QPointF(std::cos(s.pose.theta), std::sin(s.pose.theta)));
  }
  painter.restore();

  if (on(Layer::kLegend)) {
    painter.setRenderHint(QPainter::Antialiasing, false);
    const QFontMetrics fm(painter.font());
    const int line = fm.height() + 2;
    const auto& infos = layerInfos();
    const int w = 200, h = line * static_cast<int>(infos.size() - 1) + 8;
    painter.setPen(QColor(160, 160, 160));
    painter.setBrush(QColor(255, 255, 255, 215));
    painter.drawRect(8, 8, w, h);
    int y = 12;
    for (const auto& i : infos) {
      if (i.layer == Layer::kLegend) continue;
      painter.fillRect(14, y + 3, 18, line - 8, i.color);
      // Greyed when off, or with nothing to show (only a simulator knows the true obstacles).
      const bool shown = layerVisible(i.layer) && (i.layer != Layer::kWorld || !s.shapes.empty()) &&
                         (i.layer != Layer::kRecorded || s.recorded.has_value());
      painter.setPen(shown ? QColor(20, 20, 20) : QColor(170, 170, 170));
      painter.drawText(38, y + fm.ascent(), QString::fromUtf8(i.name));
      y += line;
    }
    // What is happening, bottom left.
    const QString status = QString("t = %1 s   %2   v = %3 m/s   omega = %4 rad/s%5")
                               .arg(s.t_s, 0, 'f', 1)
                               .arg(s.has_cycle ? QString::fromUtf8(core::toString(s.outcome).data())
                                                : QStringLiteral("ready"))
                               .arg(s.velocity.v, 0, 'f', 2)
                               .arg(s.velocity.omega, 0, 'f', 2)
                               .arg(s.ended ? QString("   drive ended: %1")
                                                  .arg(QString::fromUtf8(sim::toString(s.report.outcome).data()))
                                            : QString());
    painter.setPen(QColor(30, 30, 30));
    painter.drawText(12, size.height() - 10, status);
  }
}

QString MapView::describe(const QPointF& world) const {
  QString text = QString("x %1 m, y %2 m").arg(world.x(), 0, 'f', 2).arg(world.y(), 0, 'f', 2);
  if (snapshot_ && snapshot_->has_cycle) {
    const core::OccupancyGrid& g = snapshot_->diagnostics.grid;
    const core::Cell c = g.cellAt(toEigen(world));
    if (g.contains(c)) {
      static const char* names[] = {"free", "exit", "occupied (ellipse)", "laser hit"};
      text += QString("   cell (%1, %2): %3").arg(c.x).arg(c.y).arg(names[std::min<int>(g.at(c), 3)]);
    } else {
      text += "   outside the grid";
    }
  }
  return text;
}

void MapView::wheelEvent(QWheelEvent* event) {
  const QPointF before = toWorld(event->position());
  const double factor = std::pow(1.0015, event->angleDelta().y());
  scale_ = std::clamp(scale_ * factor, 2.0, 2000.0);
  // Keep the point under the cursor where it is.
  const QPointF after = toWorld(event->position());
  center_ += before - after;
  fitted_ = true;
  user_view_ = true;
  update();
  event->accept();
}

void MapView::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    pan_from_ = event->position();
  } else if (event->button() == Qt::LeftButton) {
    goal_press_ = toWorld(event->position());
  }
  event->accept();
}

void MapView::mouseMoveEvent(QMouseEvent* event) {
  if (pan_from_) {
    const QPointF delta = event->position() - *pan_from_;
    center_ -= QPointF(delta.x() / scale_, -delta.y() / scale_);
    pan_from_ = event->position();
    user_view_ = true;
    update();
  }
  emit hovered(describe(toWorld(event->position())));
}

void MapView::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && goal_press_) {
    const QPointF release = toWorld(event->position());
    const QPointF drag = release - *goal_press_;
    std::optional<double> yaw;
    // A drag of more than a few pixels gives the goal a heading.
    if (std::hypot(drag.x(), drag.y()) * scale_ > 8.0) yaw = std::atan2(drag.y(), drag.x());
    emit goalChosen(*goal_press_, yaw);
    goal_press_.reset();
  } else if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    pan_from_.reset();
  }
  event->accept();
}

void MapView::resizeEvent(QResizeEvent*) {
  // Until the user zooms or pans, the view keeps the whole world in sight.
  if (!user_view_) fitToWorld();
  update();
}

}  // namespace colav::gui
