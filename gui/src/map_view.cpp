#include "map_view.hpp"

#include <QFontMetrics>
#include <QMouseEvent>
#include <QPaintEngine>
#include <QPainter>
#include <QPainterPath>
#include <QPixmap>
#include <QSet>
#include <QWheelEvent>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>

#include "qt_eigen.hpp"

namespace colav::gui {
namespace {

// A cycle's glide lasts as long as the cycle took to come, within these bounds: a drive as fast
// as the machine allows still glides, and one resumed after a long wait does not crawl.
constexpr double kMinGlideS = 0.005;
constexpr double kMaxGlideS = 0.5;
// Farther than this from where the robot is shown is a jump (a reset, a seek), not a motion.
constexpr double kMaxGlideM = 2.0;

/// A digest of the obstacles as placed: the same shapes give the same number.
std::size_t worldHash(const std::vector<sim::PlacedShape>& shapes) {
  std::size_t h = qHash(shapes.size());
  for (const auto& ps : shapes) {
    const sim::Shape& sh = ps.shape;
    h = qHashMulti(h, static_cast<int>(sh.kind), sh.center.x(), sh.center.y(), sh.yaw, sh.radius,
                   sh.half.x(), sh.half.y());
  }
  return h;
}

/// The pose a fraction `f` of the way from `a` to `b`, turning the short way.
core::Pose2 between(const core::Pose2& a, const core::Pose2& b, double f) {
  const double turn = std::remainder(b.theta - a.theta, 2.0 * M_PI);
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), a.theta + f * turn};
}

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Every layer on, the legend too: on screen it is never painted (the layer list says what is
// what), and an export explains itself with it unless a script turns it off.
constexpr unsigned kDefaultLayers = ~0u;

QColor cellColor(std::uint8_t v) {
  switch (v) {
    case core::kExit:
      return {255, 214, 90, 120};
    case core::kOccupied:
      return {230, 80, 70, 80};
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

QColor withAlpha(QColor c, int alpha) {
  c.setAlpha(alpha);
  return c;
}

// How the layers are drawn, shared by the map and its swatches.
QPen rawPathPen() {
  QPen pen = cosmetic(layerInfo(Layer::kRawPath).color, 1.6, Qt::CustomDashLine);
  pen.setCapStyle(Qt::FlatCap);
  pen.setDashPattern({5.0, 3.0});
  return pen;
}
// Lines a few pixels wide have square caps, not round ones: Qt draws the segments of such a line
// straight from their ends (strokeSegments), and a square cap fills the joint between two of them.
QPen squareCapped(QPen pen) {
  pen.setCapStyle(Qt::SquareCap);
  return pen;
}
QPen smoothPathPen() {
  return squareCapped(cosmetic(withAlpha(layerInfo(Layer::kSmoothPath).color, 200), 3.5));
}
QPen ellipsePen() { return cosmetic(withAlpha(layerInfo(Layer::kEllipses).color, 120), 1.0); }
QPen trailPen() {
  // Dots: dashes of two widths with gaps of one, as round-capped dots of one width look.
  QPen pen = cosmetic(layerInfo(Layer::kTrail).color, 1.5, Qt::CustomDashLine);
  pen.setCapStyle(Qt::FlatCap);
  pen.setDashPattern({2.0, 1.0});
  return pen;
}
QColor triangleFill() { return withAlpha(layerInfo(Layer::kTriangle).color, 70); }
QPen trianglePen() {
  return squareCapped(cosmetic(layerInfo(Layer::kTriangle).color.darker(115), 1.5));
}

/// Strokes the polyline `line`, closed back to its start when `closed`, with the painter's pen.
/// On a raster device as separate segments when the pen has no round caps: Qt rasterizes the
/// segments of drawLines() straight from their ends, where it widens a polyline or polygon into
/// an outline of joins and caps first and then fills that, three to six times the work for a
/// pen a few pixels wide (a 1-pixel pen is as fast either way). drawLines() starts a dashed
/// pen's pattern again at every segment, so for those the dashes are cut here, the pattern
/// going on from segment to segment as along a polyline, and drawn as solid segments.
void strokeSegments(QPainter& painter, const QPolygonF& line, bool closed, bool raster) {
  if (line.size() < 2) return;
  const QPen pen = painter.pen();
  if (!raster || pen.capStyle() == Qt::RoundCap) {
    if (closed) {
      painter.save();
      painter.setBrush(Qt::NoBrush);
      painter.drawPolygon(line);
      painter.restore();
    } else {
      painter.drawPolyline(line);
    }
    return;
  }
  thread_local std::vector<QLineF> segments;
  segments.clear();
  const bool dashed = pen.style() != Qt::SolidLine;
  // A dashed pen's pattern is in pen widths on the device: the line is cut there.
  const QTransform to_device = dashed ? painter.worldTransform() : QTransform();
  std::vector<qreal> pattern;
  if (dashed) {
    const qreal width = pen.widthF() > 0 ? pen.widthF() : 1.0;
    for (const qreal d : pen.dashPattern()) pattern.push_back(std::max(d * width, 0.01));
  }
  std::size_t dash = 0;
  qreal left = pattern.empty() ? 0.0 : pattern[0];  // of the current dash or gap
  for (qsizetype i = 1; i <= line.size(); ++i) {
    if (i == line.size() && !closed) break;
    const QPointF a = to_device.map(line[i - 1]), b = to_device.map(line[i % line.size()]);
    if (a == b) continue;
    if (!dashed) {
      segments.emplace_back(a, b);
      continue;
    }
    const QLineF side(a, b);
    const qreal length = side.length();
    for (qreal at = 0.0; at < length;) {
      const qreal step = std::min(left, length - at);
      if (dash % 2 == 0) segments.emplace_back(side.pointAt(at / length),
                                               side.pointAt((at + step) / length));
      at += step;
      left -= step;
      if (left <= 0.0) {
        dash = (dash + 1) % pattern.size();
        left = pattern[dash];
      }
    }
  }
  if (dashed) {
    painter.save();
    painter.resetTransform();
    QPen solid = pen;
    solid.setStyle(Qt::SolidLine);
    painter.setPen(solid);
  }
  painter.drawLines(segments.data(), static_cast<int>(segments.size()));
  if (dashed) painter.restore();
}

/// An arrow from `a` to `b` (world), its head `head_px` pixels long at `scale` pixels a metre.
void drawArrow(QPainter& painter, const QPointF& a, const QPointF& b, double scale,
               double head_px) {
  const QPointF d = b - a;
  const double len = std::hypot(d.x(), d.y());
  if (len <= 0.0) return;
  painter.drawLine(a, b);
  const double head = std::min(head_px / scale, 0.45 * len);
  const double angle = std::atan2(d.y(), d.x());
  for (const double side : {+1.0, -1.0}) {
    const double t = angle + M_PI - side * 0.45;
    painter.drawLine(b, b + head * QPointF(std::cos(t), std::sin(t)));
  }
}

/// `cells` (an ARGB32 premultiplied image) scaled to `target` (device pixels) the way a plain
/// scaled drawImage() does it, the nearest cell for each pixel centre, cut to `bounds`: written
/// into `out`, whose pixels go to the returned rectangle (empty: none). Qt's scaled copy blends
/// every pixel through a general loop (1.9 ms for a 200 x 200 grid over 650 x 650 pixels); this
/// writes each distinct row once and copies the rows repeated, and the unscaled blend of the
/// result skips its transparent (free) pixels four at a time.
QRect scaleNearest(const QImage& cells, const QRectF& target, const QRect& bounds, QImage& out) {
  const auto first = [](double edge) { return static_cast<int>(std::ceil(edge - 0.5)); };
  const QRect covered(QPoint(first(target.left()), first(target.top())),
                      QPoint(first(target.right()) - 1, first(target.bottom()) - 1));
  const QRect pixels = covered & bounds;
  if (pixels.isEmpty() || cells.isNull()) return {};
  if (out.width() < pixels.width() || out.height() < pixels.height()) {
    out = QImage(pixels.size().expandedTo(out.size()), QImage::Format_ARGB32_Premultiplied);
  }
  const double sx = cells.width() / target.width(), sy = cells.height() / target.height();
  const auto source = [](double at, int n) {
    return std::clamp(static_cast<int>(std::floor(at)), 0, n - 1);
  };
  thread_local std::vector<int> column;
  column.resize(static_cast<size_t>(pixels.width()));
  for (int i = 0; i < pixels.width(); ++i) {
    column[i] = source((pixels.left() + i + 0.5 - target.left()) * sx, cells.width());
  }
  int last_row = -1;
  for (int j = 0; j < pixels.height(); ++j) {
    const int row = source((pixels.top() + j + 0.5 - target.top()) * sy, cells.height());
    auto* dst = reinterpret_cast<QRgb*>(out.scanLine(j));
    if (row == last_row) {
      std::memcpy(dst, out.constScanLine(j - 1), 4 * static_cast<size_t>(pixels.width()));
      continue;
    }
    const auto* src = reinterpret_cast<const QRgb*>(cells.constScanLine(row));
    for (int i = 0; i < pixels.width(); ++i) dst[i] = src[column[i]];
    last_row = row;
  }
  return pixels;
}

/// The pixels a painter paints when its engine is Qt's raster engine (on an image, a pixmap or
/// a widget's backing store), and their ratio to its coordinates; nothing for other engines
/// (an SVG keeps its vectors).
struct RasterDevice {
  QRect pixels;
  qreal dpr = 1.0;
};
std::optional<RasterDevice> rasterDevice(const QPainter& painter) {
  const QPaintEngine* engine = painter.paintEngine();
  if (engine == nullptr || engine->type() != QPaintEngine::Raster) return std::nullopt;
  const QPaintDevice* device = painter.device();
  QSizeF size;  // in the painter's coordinates
  switch (device->devType()) {
    case QInternal::Image:
      size = static_cast<const QImage*>(device)->deviceIndependentSize();
      break;
    case QInternal::Pixmap:
      size = static_cast<const QPixmap*>(device)->deviceIndependentSize();
      break;
    case QInternal::Widget:
      size = static_cast<const QWidget*>(device)->size();
      break;
    default:
      return std::nullopt;
  }
  const qreal dpr = device->devicePixelRatioF();
  return RasterDevice{QRectF(QPointF(0, 0), size * dpr).toAlignedRect(), dpr};
}

/// The device's pixels that `box` (world coordinates under `world`, grown by `pad` pixels)
/// covers.
QRect deviceBox(const RasterDevice& device, const QTransform& world, const QRectF& box,
                double pad) {
  const QRectF logical = world.mapRect(box).adjusted(-pad, -pad, pad, pad);
  return QRectF(logical.topLeft() * device.dpr, logical.size() * device.dpr).toAlignedRect() &
         device.pixels;
}

/// The first half of paintTranslucent(): where on `painter`'s device a shape within `box`
/// (world coordinates under `world`, `pad` pixels more) paints, with `layer` cleared there;
/// nothing when the painter is not a raster one (the shape is painted directly then), an empty
/// rectangle when the shape is out of sight.
std::optional<QRect> openLayer(const QPainter& painter, QImage& layer, const QTransform& world,
                               const QRectF& box, double pad) {
  const std::optional<RasterDevice> device = rasterDevice(painter);
  if (!device) return std::nullopt;
  const QRect pixels = deviceBox(*device, world, box, pad);
  if (pixels.isEmpty()) return QRect();
  if (layer.size() != device->pixels.size() || layer.devicePixelRatio() != device->dpr) {
    layer = QImage(device->pixels.size(), QImage::Format_ARGB32_Premultiplied);
    layer.setDevicePixelRatio(device->dpr);
  }
  for (int y = pixels.top(); y <= pixels.bottom(); ++y) {
    std::memset(layer.scanLine(y) + 4 * static_cast<size_t>(pixels.left()), 0,
                4 * static_cast<size_t>(pixels.width()));
  }
  return pixels;
}

/// The second half: `layer`'s `pixels` copied over `painter`'s image at `alpha`.
void closeLayer(QPainter& painter, const QImage& layer, const QRect& pixels, int alpha) {
  const qreal dpr = layer.devicePixelRatio();
  painter.save();
  painter.resetTransform();
  painter.setOpacity(painter.opacity() * alpha / 255.0);
  painter.drawImage(QRectF(QPointF(pixels.topLeft()) / dpr, QSizeF(pixels.size()) / dpr), layer,
                    QRectF(pixels));
  painter.restore();
}

/// Paints a translucent shape, `draw(painter, alpha)`, the way Qt would at `alpha` but without
/// its thread pool. On a raster device Qt 6.4 splits every translucent fill of more than about a
/// hundred spans (a path a few pixels wide, a polygon a hundred rows high) into four tasks for
/// QThreadPool and waits for them (QT_THREAD_PARALLEL_FILLS in qdrawhelper.cpp), and takes the
/// pool's lock for every batch of spans even when it does not; on a loaded machine the
/// hand-offs cost more than the fill (a frame of the office waited on them for half its time).
/// Opaque fills it does in place. So on a raster device the shape is painted opaque (alpha 255)
/// into `layer`, cleared over the shape's box first, and the box is copied over at `alpha`: the
/// same coverage times alpha a pixel, within a rounding step (only where parts of one shape
/// cross, each drawn on its own, are they no darker). `box` is where the shape paints, in world
/// coordinates under `world`, `pad` pixels more for pens.
template <typename Draw>
void paintTranslucent(QPainter& painter, QImage& layer, const QTransform& world, const QRectF& box,
                      double pad, int alpha, Draw&& draw) {
  const std::optional<QRect> pixels =
      alpha >= 255 ? std::nullopt : openLayer(painter, layer, world, box, pad);
  if (!pixels) {
    draw(painter, alpha);  // opaque, or a vector device, which keeps the alpha
    return;
  }
  if (pixels->isEmpty()) return;
  {
    QPainter p(&layer);
    p.setRenderHints(painter.renderHints());
    p.setTransform(world);
    draw(p, 255);
  }
  closeLayer(painter, layer, *pixels, alpha);
}

/// Strokes closed polygons one pixel wide, antialiased, into `layer` within `clip`: `points`
/// (device pixels) holds them one after the other, `ends` where each ends. Each side is a
/// Xiaolin Wu line (every column, or row for a steep side, gives its two nearest pixels the
/// line's share of them), as Qt's own one-pixel pens draw, and a pixel keeps the most coverage a
/// side gives it, so where outlines cross they are no darker. A pixel gets `color` (its alpha
/// times the coverage, premultiplied): the layer is copied over as it is. Qt takes about 400 ns
/// a side for the same (QCosmeticStroker: a clip and a flush of spans per side); this takes a
/// few nanoseconds a pixel.
void strokeRings(QImage& layer, const QRect& clip, const std::vector<QPointF>& points,
                 const std::vector<size_t>& ends, QColor color) {
  std::array<QRgb, 256> shade;
  for (int a = 0; a < 256; ++a) {
    shade[a] = qPremultiply(withAlpha(color, (a * color.alpha() + 127) / 255).rgba());
  }
  uchar* bits = layer.bits();
  const qsizetype stride = layer.bytesPerLine();
  const auto x0 = static_cast<unsigned>(clip.left()), y0 = static_cast<unsigned>(clip.top());
  const auto w = static_cast<unsigned>(clip.width()), h = static_cast<unsigned>(clip.height());
  const auto plot = [&](int x, int y, double coverage) {
    if (static_cast<unsigned>(x) - x0 >= w || static_cast<unsigned>(y) - y0 >= h) return;
    const int a = static_cast<int>(coverage * 255.0 + 0.5);
    auto& pixel = reinterpret_cast<QRgb*>(bits + y * stride)[x];
    if (a > qAlpha(pixel)) pixel = shade[a];
  };
  // Along the major axis u (x, or y when swapped), a pixel centre at each step.
  const auto side = [&](QPointF a, QPointF b) {
    const bool steep = std::abs(b.y() - a.y()) > std::abs(b.x() - a.x());
    if (steep) {
      a = a.transposed();
      b = b.transposed();
    }
    if (a.x() > b.x()) std::swap(a, b);
    if (b.x() - a.x() <= 0.0) return;
    const double slope = (b.y() - a.y()) / (b.x() - a.x());
    const int u1 = static_cast<int>(std::ceil(b.x() - 0.5));
    for (int u = static_cast<int>(std::ceil(a.x() - 0.5)); u < u1; ++u) {
      const double v = a.y() + (u + 0.5 - a.x()) * slope - 0.5;
      const double v0 = std::floor(v);
      const auto j = static_cast<int>(v0);
      const double f = v - v0;
      if (steep) {
        plot(j, u, 1.0 - f);
        plot(j + 1, u, f);
      } else {
        plot(u, j, 1.0 - f);
        plot(u, j + 1, f);
      }
    }
  };
  size_t begin = 0;
  for (const size_t end : ends) {
    for (size_t i = begin; i + 1 < end; ++i) side(points[i], points[i + 1]);
    if (end - begin > 2) side(points[end - 1], points[begin]);
    begin = end;
  }
}

}  // namespace

const std::vector<LayerInfo>& layerInfos() {
  static const std::vector<LayerInfo> infos = {
      {Layer::kWorld, "world", "obstacles (true)", QColor(90, 90, 100)},
      {Layer::kGrid, "grid", "grid (ellipses, exits, hits)", QColor(230, 80, 70)},
      {Layer::kEllipses, "ellipses", "ellipse outlines", QColor(190, 50, 50)},
      {Layer::kLaser, "laser", "laser hits", QColor(30, 110, 230)},
      {Layer::kRawPath, "raw_path", "A* path", QColor(225, 115, 0)},
      {Layer::kSmoothPath, "smooth_path", "smoothed path", QColor(20, 150, 60)},
      {Layer::kTriangle, "triangle", "triangle", QColor(0, 170, 190)},
      {Layer::kTarget, "target", "local target", QColor(200, 0, 200)},
      {Layer::kRobot, "robot", "robot", QColor(20, 60, 200)},
      {Layer::kTrail, "trail", "trail", QColor(120, 120, 120)},
      {Layer::kGoal, "goal", "goal", QColor(0, 130, 0)},
      {Layer::kRecorded, "recorded", "recorded (replay)", QColor(110, 60, 160)},
      {Layer::kLegend, "legend", "legend in exports", QColor(0, 0, 0)},
  };
  return infos;
}

const LayerInfo& layerInfo(Layer layer) {
  for (const auto& i : layerInfos()) {
    if (i.layer == layer) return i;
  }
  return layerInfos().back();
}

void paintLayerSwatch(QPainter& painter, const QRectF& box, Layer layer) {
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  const QColor c = layerInfo(layer).color;
  const QPointF l(box.left() + 1, box.center().y()), r(box.right() - 1, box.center().y());
  const QRectF inner = box.adjusted(1, 1, -1, -1);
  const auto line = [&](const QPen& pen) {
    painter.setPen(pen);
    painter.drawLine(l, r);
  };
  switch (layer) {
    case Layer::kRawPath:
      line(rawPathPen());
      break;
    case Layer::kSmoothPath:
      line(smoothPathPen());
      break;
    case Layer::kTrail:
      line(trailPen());
      break;
    case Layer::kRecorded:
      line(cosmetic(c, 2.0, Qt::DashLine));
      break;
    case Layer::kEllipses:
      painter.setPen(cosmetic(c, 1.2));
      painter.setBrush(Qt::NoBrush);
      painter.drawEllipse(inner);
      break;
    case Layer::kLaser:
      painter.setPen(cosmetic(c, 3.0));
      for (int i = 0; i < 3; ++i) {
        painter.drawPoint(QPointF(inner.left() + inner.width() * (0.2 + 0.3 * i),
                                  inner.center().y() + (i == 1 ? -2 : 2)));
      }
      break;
    case Layer::kTriangle:
      painter.setPen(trianglePen());
      painter.setBrush(triangleFill());
      painter.drawPolygon(QPolygonF{inner.bottomLeft(), inner.topRight(), inner.bottomRight()});
      break;
    case Layer::kTarget:
      painter.setPen(cosmetic(c, 2.0));
      painter.setBrush(Qt::NoBrush);
      painter.drawRect(QRectF(box.center() - QPointF(3.5, 3.5), QSizeF(7, 7)));
      break;
    case Layer::kGoal:
      painter.setPen(cosmetic(c, 1.8));
      painter.setBrush(withAlpha(c, 50));
      painter.drawEllipse(box.center(), inner.height() / 2, inner.height() / 2);
      break;
    case Layer::kRobot:
      painter.setPen(cosmetic(c, 1.8));
      painter.setBrush(QColor(60, 110, 230, 90));
      painter.drawRect(inner);
      break;
    case Layer::kGrid:
      painter.setPen(Qt::NoPen);
      painter.setBrush(withAlpha(c, 110));
      painter.drawRect(inner);
      painter.setBrush(QColor(150, 20, 20, 220));
      painter.drawRect(QRectF(inner.center() - QPointF(2, 2), QSizeF(4, 4)));
      break;
    case Layer::kLegend:
      painter.setPen(cosmetic(QColor(120, 120, 120), 1.0));
      painter.setBrush(QColor(255, 255, 255));
      painter.drawRect(inner);
      painter.drawLine(QPointF(inner.left() + 3, inner.center().y()),
                       QPointF(inner.right() - 3, inner.center().y()));
      break;
    case Layer::kWorld:
    default:
      painter.setPen(cosmetic(c.darker(130), 1.0));
      painter.setBrush(QColor(120, 120, 130, 170));
      painter.drawRect(inner);
      break;
  }
  painter.restore();
}

bool layerHasContent(const Snapshot& s, Layer layer) {
  const core::Diagnostics& d = s.diagnostics;
  switch (layer) {
    case Layer::kWorld:
      return !s.shapes.empty();
    case Layer::kGrid:
    case Layer::kTarget:
      return s.has_cycle;
    case Layer::kEllipses:
      return s.has_cycle && !d.ellipses.empty();
    case Layer::kLaser:
      return !s.hits.empty();
    case Layer::kRawPath:
      return s.has_cycle && d.raw_path.size() > 1;
    case Layer::kSmoothPath:
      return s.has_cycle && d.smoothed_path.size() > 1;
    case Layer::kTriangle:
      return s.has_cycle && d.has_triangle;
    case Layer::kTrail:
      return s.trail.size() > 1;
    case Layer::kRecorded:
      return s.recorded.has_value();
    default:
      return true;
  }
}

MapView::MapView(QWidget* parent)
    : QWidget(parent), clock_(steadySeconds), frames_(this), layers_(kDefaultLayers) {
  frames_.setTimerType(Qt::PreciseTimer);
  frames_.setInterval(kFrameMs);
  connect(&frames_, &QTimer::timeout, this, &MapView::frame);
  setMouseTracking(true);
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setAccessibleName(tr("Map"));
  setAccessibleDescription(tr("The live map. Wheel: zoom; right or middle drag: pan; left click: "
                              "set the goal, left drag: the goal with a heading."));
}

void MapView::setSnapshot(SnapshotPtr snapshot) {
  const double now = clock_();
  const core::Pose2 shown = shownPose();
  // A cycle of a drive that plays on: glide there from where the robot is shown now, over as
  // long as this cycle took to come after the last (the next one should come as the glide ends).
  const bool glide = snapshot && snapshot->playing && snapshot_ && snapshot_->playing &&
                     arrived_s_ >= 0.0 && snapshot->t_s > snapshot_->t_s &&
                     (snapshot->pose.position() - shown.position()).norm() < kMaxGlideM;
  if (glide) {
    glide_from_ = shown;
    glide_start_s_ = now;
    glide_s_ = std::clamp(now - arrived_s_, kMinGlideS, kMaxGlideS);
    if (!frames_.isActive()) frames_.start();
  } else {
    glide_s_ = 0.0;
    frames_.stop();
  }
  arrived_s_ = now;
  snapshot_ = std::move(snapshot);
  ++snapshots_;
  rebuildGridImage();
  if (!fitted_ && snapshot_) {
    fit();
    fitted_ = true;
  }
  if (following_) recentre();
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
  setFollow(false);
  center_ = world;
  scale_ = std::clamp(pixels_per_m, 2.0, 2000.0);
  fitted_ = true;
  user_view_ = true;
  update();
}

void MapView::fitToWorld() {
  setFollow(false);
  fit();
}

void MapView::setFollow(bool follow) {
  if (follow == following_) return;
  following_ = follow;
  if (following_) {
    user_view_ = true;  // the person's view now: no automatic fitting when it ends
    fitted_ = true;
    recentre();
    update();
  }
  emit followChanged(following_);
}

void MapView::recentre() {
  if (snapshot_) center_ = toQt(shownPose().position());
}

void MapView::setClock(std::function<double()> seconds) { clock_ = std::move(seconds); }

bool MapView::gliding(double now) const {
  return snapshot_ && glide_s_ > 0.0 && now < glide_start_s_ + glide_s_;
}

core::Pose2 MapView::shownPose() const {
  if (!snapshot_) return {};
  if (glide_s_ <= 0.0) return snapshot_->pose;
  const double f = std::clamp((clock_() - glide_start_s_) / glide_s_, 0.0, 1.0);
  return between(glide_from_, snapshot_->pose, f);
}

void MapView::frame() {
  if (following_) recentre();
  update();
  // The glide's last frame is drawn; the next cycle starts the clock again.
  if (!gliding(clock_())) frames_.stop();
}

void MapView::setOverlay(const QString& text, const QColor& color) {
  if (text == overlay_text_ && color == overlay_color_) return;
  overlay_text_ = text;
  overlay_color_ = color;
  update();
}

void MapView::fit() {
  if (!snapshot_) return;
  const Snapshot& s = *snapshot_;
  // Bounds by hand: QRectF::united ignores rectangles of no size, which points are.
  double x0 = s.pose.x, x1 = x0, y0 = s.pose.y, y1 = y0;
  const auto add = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  const auto addBox = [&](double cx, double cy, double hx, double hy) {
    add(cx - hx, cy - hy);
    add(cx + hx, cy + hy);
  };
  const double robot_r = s.footprint.isCircle()
                             ? s.footprint.radius
                             : std::hypot(s.footprint.half_length, s.footprint.half_width);
  addBox(s.pose.x, s.pose.y, robot_r, robot_r);
  addBox(s.goal.position.x(), s.goal.position.y(), s.goal.tolerance_m, s.goal.tolerance_m);
  for (const auto& ps : s.shapes) {
    const sim::Shape& sh = ps.shape;
    if (sh.kind == sim::Shape::Kind::kCircle) {
      addBox(sh.center.x(), sh.center.y(), sh.radius, sh.radius);
    } else {
      // The rotated box's own axis-aligned bounds: its corners' extents.
      const double c = std::abs(std::cos(sh.yaw)), sn = std::abs(std::sin(sh.yaw));
      addBox(sh.center.x(), sh.center.y(), c * sh.half.x() + sn * sh.half.y(),
             sn * sh.half.x() + c * sh.half.y());
    }
  }
  if (s.shapes.empty()) {
    // No world known (a robot, a replay): what the laser sees and where the robot went.
    for (const auto& h : s.hits) add(h.x(), h.y());
    for (const auto& p : s.trail) add(p.x(), p.y());
  }
  // A small margin: a few per cent of the extent, and some room for tiny worlds.
  const double margin = 0.2 + 0.02 * std::max(x1 - x0, y1 - y0);
  const QRectF box(QPointF(x0 - margin, y0 - margin), QPointF(x1 + margin, y1 + margin));
  center_ = box.center();
  scale_ = std::clamp(std::min(width() / box.width(), height() / box.height()), 2.0, 2000.0);
  if (following_) recentre();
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
    // Row 0 on top, as the screen shows it: the grid's last row (y up). Drawn upright it is a
    // plain scaled blit, where a flipped one goes through the general (and slow) path.
    auto* row = reinterpret_cast<QRgb*>(grid_image_.scanLine(g.height() - 1 - y));
    const std::uint8_t* src = cells + static_cast<size_t>(y) * g.width();
    for (int x = 0; x < g.width(); ++x) row[x] = lut[std::min<int>(src[x], 3)];
  }
}

void MapView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  // All but the robot changes only with the cycle and the view: painted once into an image,
  // which the frames between cycles copy before they paint the robot where it glides.
  const qreal dpr = devicePixelRatioF();
  const SceneKey key{snapshots_, size(), dpr, center_, scale_, layers_};
  if (!(key == scene_key_) || scene_.isNull()) {
    scene_ = QImage(size() * dpr, QImage::Format_ARGB32_Premultiplied);
    scene_.setDevicePixelRatio(dpr);
    QPainter scene(&scene_);
    paintScene(scene, size());
    scene_key_ = key;
  }
  painter.drawImage(QPointF(0, 0), scene_);
  paintMoving(painter, size(), true);
  paintOverlay(painter, size());
}

void MapView::render(QPainter& painter, const QSize& size) const {
  paintScene(painter, size);
  paintMoving(painter, size, false);
  if (snapshot_ && layerVisible(Layer::kLegend)) paintLegend(painter, size);
}

void MapView::paintMoving(QPainter& painter, const QSize& size, bool on_screen) const {
  if (!snapshot_) return;
  const Snapshot& s = *snapshot_;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  const QTransform world = worldTransform(size);
  painter.setTransform(world);
  const auto on = [this](Layer l) { return layerVisible(l); };
  const auto color = [](Layer l) { return layerInfo(l).color; };
  const double goal_r = s.goal.tolerance_m;
  if (on(Layer::kRobot)) {
    // On screen where it glides to (between the last two cycles while the drive plays); an
    // export shows the cycle's pose.
    const core::Pose2 pose = on_screen ? shownPose() : s.pose;
    const QPointF c = toQt(pose.position());
    const double r = s.footprint.radius;
    const QPolygonF body = s.footprint.isCircle()
                               ? QPolygonF(QRectF(c - QPointF(r, r), QSizeF(2 * r, 2 * r)))
                               : footprintPolygon(s.footprint, pose);
    const auto outline = [&](QPainter& p) {
      if (s.footprint.isCircle()) {
        p.drawEllipse(c, r, r);
      } else {
        p.drawPolygon(body);
      }
    };
    const QColor fill(60, 110, 230, 90);
    paintTranslucent(painter, layer_, world, body.boundingRect(), 2.0, fill.alpha(),
                     [&](QPainter& p, int alpha) {
                       p.setPen(Qt::NoPen);
                       p.setBrush(withAlpha(fill, alpha));
                       outline(p);
                     });
    painter.setPen(cosmetic(color(Layer::kRobot), 2.0));
    painter.setBrush(Qt::NoBrush);
    outline(painter);
    const double nose = 1.4 * (s.footprint.isCircle() ? r : s.footprint.half_length);
    painter.drawLine(c, c + nose * QPointF(std::cos(pose.theta), std::sin(pose.theta)));
  }
  if (on_screen && goal_press_) {
    // The goal being set: where the button went down, and the heading a drag gives it.
    const QColor gc = color(Layer::kGoal);
    painter.setPen(cosmetic(gc, 2.0, Qt::DashLine));
    painter.setBrush(withAlpha(gc, 30));
    painter.drawEllipse(*goal_press_, goal_r, goal_r);
    if (goal_drag_) {
      const QPointF drag = *goal_drag_ - *goal_press_;
      if (std::hypot(drag.x(), drag.y()) * scale_ > 8.0) {
        painter.setPen(cosmetic(gc.darker(120), 2.5));
        painter.setBrush(Qt::NoBrush);
        drawArrow(painter, *goal_press_, *goal_drag_, scale_, 12.0);
      }
    }
  }
  painter.restore();
}

void MapView::paintScene(QPainter& painter, const QSize& size) const {
  painter.fillRect(QRect(QPoint(0, 0), size), QColor(250, 250, 247));
  if (!snapshot_) {
    painter.setPen(QColor(90, 90, 90));
    painter.drawText(QRect(QPoint(0, 0), size), Qt::AlignCenter, tr("Open a scenario"));
    return;
  }
  const Snapshot& s = *snapshot_;
  const core::Diagnostics& d = s.diagnostics;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  const QTransform world = worldTransform(size);
  painter.setTransform(world);
  // On a raster device, shortcuts that paint the same picture faster (an SVG keeps vectors).
  const bool raster = painter.paintEngine() != nullptr &&
                      painter.paintEngine()->type() == QPaintEngine::Raster;
  const auto on = [this](Layer l) { return layerVisible(l); };
  const auto color = [](Layer l) { return layerInfo(l).color; };

  if (on(Layer::kGrid) && !grid_image_.isNull()) {
    const core::OccupancyGrid& g = d.grid;
    const QRectF cells(g.origin().x(), g.origin().y(), g.width() * g.cellSize(),
                       g.height() * g.cellSize());
    // In device pixels, upright (the image is stored top row first), one cell a block.
    painter.save();
    painter.setRenderHint(QPainter::SmoothPixmapTransform, false);
    painter.setRenderHint(QPainter::Antialiasing, false);
    painter.resetTransform();
    if (const std::optional<RasterDevice> device = rasterDevice(painter)) {
      // Scaled here, to the device's pixels, and copied unscaled.
      const qreal dpr = device->dpr;
      const QRectF logical = world.mapRect(cells);
      const QRect pixels =
          scaleNearest(grid_image_, QRectF(logical.topLeft() * dpr, logical.size() * dpr),
                       device->pixels, grid_pixels_);
      if (!pixels.isEmpty()) {
        painter.drawImage(QRectF(QPointF(pixels.topLeft()) / dpr, QSizeF(pixels.size()) / dpr),
                          grid_pixels_, QRectF(QPointF(0, 0), QSizeF(pixels.size())));
      }
    } else {
      painter.drawImage(world.mapRect(cells), grid_image_);
    }
    painter.restore();
    painter.setPen(cosmetic(QColor(180, 180, 180), 1.0, Qt::DashLine));
    painter.setBrush(Qt::NoBrush);
    painter.drawRect(QRectF(g.origin().x(), g.origin().y(), g.width() * g.cellSize(),
                            g.height() * g.cellSize()));
  }
  const auto paintWorld = [&](QPainter& p) {
    const QPen edge = cosmetic(color(Layer::kWorld).darker(130), 1.0);
    const QColor fill(120, 120, 130, 170);
    for (const auto& ps : s.shapes) {
      // Each shape filled, then outlined, as one drawPolygon with both would (so where walls
      // meet, the fills are darker there as before), the fill through the layer.
      const sim::Shape& sh = ps.shape;
      const bool circle = sh.kind == sim::Shape::Kind::kCircle;
      const QPolygonF corners = circle ? QPolygonF() : boxPolygon(sh);
      const QRectF bounds =
          circle ? QRectF(toQt(sh.center) - QPointF(sh.radius, sh.radius),
                          QSizeF(2 * sh.radius, 2 * sh.radius))
                 : corners.boundingRect();
      const auto shape = [&](QPainter& q) {
        if (circle) {
          q.drawEllipse(bounds);
        } else {
          q.drawPolygon(corners);
        }
      };
      paintTranslucent(p, layer_, world, bounds, 2.0, fill.alpha(), [&](QPainter& q, int alpha) {
        q.setPen(Qt::NoPen);
        q.setBrush(withAlpha(fill, alpha));
        shape(q);
      });
      p.setPen(edge);
      p.setBrush(Qt::NoBrush);
      shape(p);
    }
  };
  if (on(Layer::kWorld) && raster) {
    // The obstacles change far less often than the cycle (never, in most worlds): painted once
    // into an image for this view and copied, until they or the view change.
    const qreal dpr = painter.device()->devicePixelRatioF();
    const WorldKey key{worldHash(s.shapes), size, dpr, world};
    if (!(key == world_key_) || world_image_.isNull()) {
      world_image_ = QImage(size * dpr, QImage::Format_ARGB32_Premultiplied);
      world_image_.setDevicePixelRatio(dpr);
      world_image_.fill(Qt::transparent);
      QPainter p(&world_image_);
      p.setRenderHint(QPainter::Antialiasing, true);
      p.setTransform(world);
      paintWorld(p);
      world_key_ = key;
    }
    painter.save();
    painter.resetTransform();
    painter.drawImage(QPointF(0, 0), world_image_);
    painter.restore();
  } else if (on(Layer::kWorld)) {
    paintWorld(painter);
  }
  if (on(Layer::kEllipses) && !d.ellipses.empty() && d.ellipses.size() < 3000) {
    // One ellipse a hit: neighbouring hits' outlines lie almost on each other and merge into a
    // band. Draw one outline per patch about an ellipse's width across (a close zoom shows more
    // of them), thin and translucent, and none a few pixels small (the grid shows those).
    std::vector<double> across;
    across.reserve(d.ellipses.size());
    for (const auto& e : d.ellipses)
      across.push_back(std::min(e.axes.along, e.axes.across) * scale_);
    std::nth_element(across.begin(), across.begin() + across.size() / 2, across.end());
    const double bin = std::clamp(0.9 * across[across.size() / 2], 8.0, 60.0);
    QSet<quint64> drawn;
    // Each outline a polygon of chords about 3 pixels long (12 to 48 of them), which the eye
    // does not tell from the curve, all stroked at once (strokeRings on an image, one path on
    // a vector device), where an ellipse each (its curves flattened, its own transform) cost
    // most of the frame.
    constexpr int kMinSides = 12, kMaxSides = 48;
    static const auto units = [] {
      std::array<std::vector<QPointF>, kMaxSides + 1> u;
      for (int n = kMinSides; n <= kMaxSides; ++n) {
        for (int i = 0; i < n; ++i) u[n].emplace_back(std::cos(2 * M_PI * i / n),
                                                       std::sin(2 * M_PI * i / n));
      }
      return u;
    }();
    // The corners, in world coordinates, outline after outline.
    thread_local std::vector<QPointF> corners;
    thread_local std::vector<size_t> ends;
    corners.clear();
    ends.clear();
    for (const auto& e : d.ellipses) {
      const double major_px = std::max(e.axes.along, e.axes.across) * scale_;
      if (major_px < 4.0) continue;
      const auto bx = static_cast<qint64>(std::floor(e.center.x() * scale_ / bin));
      const auto by = static_cast<qint64>(std::floor(e.center.y() * scale_ / bin));
      const quint64 key = (static_cast<quint64>(bx) << 32) ^ static_cast<quint32>(by);
      if (drawn.contains(key)) continue;
      drawn.insert(key);
      const double c = std::cos(e.heading), sn = std::sin(e.heading);
      const auto sides = std::clamp(static_cast<int>(std::ceil(2 * M_PI * major_px / 3.0)),
                                    kMinSides, kMaxSides);
      for (const QPointF& unit : units[sides]) {
        const double u = e.axes.along * unit.x(), w = e.axes.across * unit.y();
        corners.emplace_back(e.center.x() + c * u - sn * w, e.center.y() + sn * u + c * w);
      }
      ends.push_back(corners.size());
    }
    const QPen pen = ellipsePen();
    const auto by_x = [](const QPointF& a, const QPointF& b) { return a.x() < b.x(); };
    const auto by_y = [](const QPointF& a, const QPointF& b) { return a.y() < b.y(); };
    const auto [x0, x1] = std::minmax_element(corners.begin(), corners.end(), by_x);
    const auto [y0, y1] = std::minmax_element(corners.begin(), corners.end(), by_y);
    const QRectF box = corners.empty()
                           ? QRectF()
                           : QRectF(QPointF(x0->x(), y0->y()), QPointF(x1->x(), y1->y()));
    if (corners.empty()) {
      // None large enough to outline.
    } else if (const auto pixels = openLayer(painter, layer_, world, box, 2.0)) {
      if (!pixels->isEmpty()) {
        // Stroked here, in the device's pixels, and copied over (the pen's alpha is in them).
        const QTransform device = world * QTransform::fromScale(layer_.devicePixelRatio(),
                                                                 layer_.devicePixelRatio());
        for (QPointF& p : corners) p = device.map(p);
        strokeRings(layer_, *pixels, corners, ends, pen.color());
        closeLayer(painter, layer_, *pixels, 255);
      }
    } else {
      QPainterPath outlines;
      size_t begin = 0;
      for (const size_t end : ends) {
        QPolygonF outline(corners.begin() + begin, corners.begin() + end);
        outline << outline.front();
        outlines.addPolygon(outline);
        begin = end;
      }
      painter.setPen(pen);
      painter.setBrush(Qt::NoBrush);
      painter.drawPath(outlines);
    }
  }
  if (on(Layer::kTrail) && s.trail.size() > 1) {
    QPolygonF trail;
    for (const auto& p : s.trail) trail << toQt(p);
    painter.setPen(trailPen());
    painter.setBrush(Qt::NoBrush);
    strokeSegments(painter, trail, false, raster);
  }
  if (on(Layer::kLaser) && raster) {
    // A dot each: the same dot painted once and copied to each hit (in device pixels), where
    // a wide pen's points are stroked one by one.
    static const QImage dot = [] {
      QImage image(6, 6, QImage::Format_ARGB32_Premultiplied);
      image.fill(Qt::transparent);
      QPainter p(&image);
      p.setRenderHint(QPainter::Antialiasing, true);
      p.setPen(cosmetic(layerInfo(Layer::kLaser).color, 2.5));
      p.drawPoint(QPointF(3.0, 3.0));
      return image;
    }();
    painter.save();
    painter.resetTransform();
    for (const auto& h : s.hits) {
      const QPointF p = world.map(toQt(h));
      painter.drawImage(QPoint(static_cast<int>(std::lround(p.x())) - 3,
                               static_cast<int>(std::lround(p.y())) - 3),
                        dot);
    }
    painter.restore();
  } else if (on(Layer::kLaser)) {
    painter.setPen(cosmetic(color(Layer::kLaser), 2.5));
    QPolygonF pts;
    for (const auto& h : s.hits) pts << toQt(h);
    painter.drawPoints(pts);
  }
  const auto triangle = [](const core::CollisionTriangle& t) {
    return QPolygonF{toQt(t.robot), toQt(t.collision), toQt(t.visible)};
  };
  if (on(Layer::kTriangle) && s.has_cycle && d.has_triangle) {
    // Under the paths, so they stay readable across it: the fill, then its outline.
    const QPolygonF t = triangle(d.triangle);
    paintTranslucent(painter, layer_, world, t.boundingRect(), 2.0, triangleFill().alpha(),
                     [&](QPainter& p, int alpha) {
                       p.setPen(Qt::NoPen);
                       p.setBrush(withAlpha(triangleFill(), alpha));
                       p.drawPolygon(t);
                     });
    painter.setPen(trianglePen());
    strokeSegments(painter, t, true, raster);
  }
  const auto polyline = [&](const std::vector<core::Vec2>& path, const QPen& pen) {
    if (path.size() < 2) return;
    QPolygonF line;
    line.reserve(static_cast<qsizetype>(path.size()));
    for (const auto& p : path) line << toQt(p);
    paintTranslucent(painter, layer_, world, line.boundingRect(), pen.widthF() + 2.0,
                     pen.color().alpha(), [&](QPainter& p, int alpha) {
                       QPen opaque = pen;
                       opaque.setColor(withAlpha(pen.color(), alpha));
                       p.setPen(opaque);
                       p.setBrush(Qt::NoBrush);
                       strokeSegments(p, line, false, raster);
                     });
  };
  // The smoothed path thick and solid, A*'s thin and dashed over it: both seen where they agree.
  if (on(Layer::kSmoothPath) && s.has_cycle) polyline(d.smoothed_path, smoothPathPen());
  if (on(Layer::kRawPath) && s.has_cycle) polyline(d.raw_path, rawPathPen());
  if (on(Layer::kTriangle) && s.has_cycle && d.has_triangle) {
    const auto& t = d.triangle;
    const double r = 4.0 / scale_;
    painter.setPen(cosmetic(QColor(220, 0, 0), 2.0));
    painter.drawLine(toQt(t.collision) + QPointF(-r, -r), toQt(t.collision) + QPointF(r, r));
    painter.drawLine(toQt(t.collision) + QPointF(-r, r), toQt(t.collision) + QPointF(r, -r));
    painter.setPen(trianglePen());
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
      painter.drawPolygon(triangle(r.triangle));
    }
  }
  if (on(Layer::kTarget) && s.has_cycle) {
    const double r = 5.0 / scale_;
    painter.setPen(cosmetic(color(Layer::kTarget), 2.0));
    painter.setBrush(Qt::NoBrush);
    painter.drawRect(QRectF(toQt(d.local_target) - QPointF(r, r), QSizeF(2 * r, 2 * r)));
  }
  const double goal_r = s.goal.tolerance_m;
  if (on(Layer::kGoal)) {
    const QPointF g = toQt(s.goal.position);
    const QRectF disc(g - QPointF(goal_r, goal_r), QSizeF(2 * goal_r, 2 * goal_r));
    constexpr int kGoalFillAlpha = 40;
    paintTranslucent(painter, layer_, world, disc, 2.0, kGoalFillAlpha, [&](QPainter& p, int a) {
      p.setPen(Qt::NoPen);
      p.setBrush(withAlpha(color(Layer::kGoal), a));
      p.drawEllipse(disc);
    });
    painter.setPen(cosmetic(color(Layer::kGoal), 2.0));
    painter.setBrush(Qt::NoBrush);
    painter.drawEllipse(disc);
    if (s.goal.yaw) {
      // The heading to arrive with: an arrow out of the circle, at least 28 pixels long.
      const double L = std::max(goal_r * 1.6, 28.0 / scale_);
      painter.setBrush(Qt::NoBrush);
      drawArrow(painter, g, g + L * QPointF(std::cos(*s.goal.yaw), std::sin(*s.goal.yaw)), scale_,
                10.0);
    }
  }
  painter.restore();
}

void MapView::paintLegend(QPainter& painter, const QSize& size) const {
  const Snapshot& s = *snapshot_;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  QFont font = painter.font();
  font.setPointSizeF(font.pointSizeF() > 0 ? font.pointSizeF() * 0.85 : 8.0);
  painter.setFont(font);
  const QFontMetrics fm(font);
  // Compact, in a corner: only the layers shown that have something to show.
  std::vector<const LayerInfo*> rows;
  unsigned row_mask = 0;
  for (const auto& i : layerInfos()) {
    if (i.layer == Layer::kLegend || !layerVisible(i.layer) || !layerHasContent(s, i.layer))
      continue;
    rows.push_back(&i);
    row_mask |= static_cast<unsigned>(i.layer);
  }
  // The box is the same as long as its rows and font are: in pixels, painted once and copied.
  const bool image = rasterDevice(painter).has_value();
  const qreal dpr = painter.device()->devicePixelRatioF();
  const bool cached = image && !legend_image_.isNull() && legend_rows_ == row_mask &&
                      legend_font_ == font && legend_image_.devicePixelRatio() == dpr;
  int text_w = legend_text_w_;
  if (!cached) {
    text_w = 0;
    for (const LayerInfo* i : rows)
      text_w = std::max(text_w, fm.horizontalAdvance(QString::fromUtf8(i->name)));
  }
  const int line = fm.height(), sw = 18, pad = 4;
  if (!rows.empty()) {
    const int w = pad + sw + 5 + text_w + pad, h = pad + line * static_cast<int>(rows.size()) + pad;
    // The corner that hides least of what matters: the robot, the goal, the target and the
    // paths first, then the laser's hits (the status line has the bottom left).
    const QTransform t = worldTransform(size);
    const QRect corners[] = {QRect(size.width() - w - 6, 6, w, h), QRect(6, 6, w, h),
                             QRect(size.width() - w - 6, size.height() - h - 6, w, h)};
    QRect box = corners[0];
    long best = -1;
    for (const QRect& c : corners) {
      const QRectF around = QRectF(c).adjusted(-12, -12, 12, 12);
      long cost = 0;
      const auto count = [&](const core::Vec2& p, long weight) {
        if (around.contains(t.map(toQt(p)))) cost += weight;
      };
      count(s.pose.position(), 1000);
      count(s.goal.position, 1000);
      if (s.has_cycle) {
        count(s.diagnostics.local_target, 100);
        for (const auto& p : s.diagnostics.smoothed_path) count(p, 20);
        for (const auto& p : s.diagnostics.raw_path) count(p, 5);
      }
      for (const auto& p : s.hits) count(p, 1);
      if (best < 0 || cost < best) {
        best = cost;
        box = c;
      }
    }
    const auto paintBox = [&](QPainter& p, const QRect& at) {
      p.setPen(QColor(190, 190, 190));
      p.setBrush(QColor(255, 255, 255, 200));
      p.drawRect(at);
      int y = at.top() + pad;
      for (const LayerInfo* i : rows) {
        paintLayerSwatch(p, QRectF(at.left() + pad, y + 2, sw, line - 4), i->layer);
        p.setPen(QColor(25, 25, 25));
        p.drawText(at.left() + pad + sw + 5, y + fm.ascent(), QString::fromUtf8(i->name));
        y += line;
      }
    };
    if (image) {
      // With a margin of 2 pixels for the frame's pen; whole pixels away, so the same pixels.
      const QPoint margin(2, 2);
      if (!cached) {
        legend_image_ =
            QImage((box.size() + QSize(4, 4)) * dpr, QImage::Format_ARGB32_Premultiplied);
        legend_image_.setDevicePixelRatio(dpr);
        legend_image_.fill(Qt::transparent);
        QPainter p(&legend_image_);
        p.setRenderHints(painter.renderHints());
        p.setFont(font);
        paintBox(p, QRect(margin, box.size()));
        legend_rows_ = row_mask;
        legend_font_ = font;
        legend_text_w_ = text_w;
      }
      painter.drawImage(QPointF(box.topLeft() - margin), legend_image_);
    } else {
      paintBox(painter, box);
    }
  }
  // What is happening, bottom left.
  const QString status =
      QString("t = %1 s   %2   v = %3 m/s   omega = %4 rad/s%5")
          .arg(s.t_s, 0, 'f', 1)
          .arg(s.has_cycle ? QString::fromUtf8(core::toString(s.outcome).data())
                           : QStringLiteral("ready"))
          .arg(s.velocity.v, 0, 'f', 2)
          .arg(s.velocity.omega, 0, 'f', 2)
          .arg(s.ended ? QString("   drive ended: %1")
                             .arg(QString::fromUtf8(sim::toString(s.report.outcome).data()))
                       : QString());
  const QString shown = fm.elidedText(status, Qt::ElideRight, size.width() - 20);
  const QRect sbox(6, size.height() - line - 2 * pad - 6, fm.horizontalAdvance(shown) + 2 * pad,
                   line + 2 * pad);
  painter.setPen(Qt::NoPen);
  painter.setBrush(QColor(255, 255, 255, 200));
  painter.drawRect(sbox);
  painter.setPen(QColor(30, 30, 30));
  painter.drawText(sbox.left() + pad, sbox.top() + pad + fm.ascent(), shown);
  painter.restore();
}

void MapView::paintOverlay(QPainter& painter, const QSize& size) const {
  if (overlay_text_.isEmpty()) return;
  painter.save();
  painter.setRenderHint(QPainter::Antialiasing, true);
  QFont font = painter.font();
  font.setBold(true);
  if (font.pointSizeF() > 0) font.setPointSizeF(font.pointSizeF() * 1.1);
  painter.setFont(font);
  const QFontMetrics fm(font);
  const int pad_x = 8, pad_y = 4;
  const QString text = fm.elidedText(overlay_text_, Qt::ElideRight, size.width() - 16 - 2 * pad_x);
  const QRect box(8, 8, fm.horizontalAdvance(text) + 2 * pad_x, fm.height() + 2 * pad_y);
  painter.setPen(QPen(withAlpha(overlay_color_, 170), 1.5));
  painter.setBrush(QColor(255, 255, 255, 225));
  painter.drawRoundedRect(QRectF(box).adjusted(0.5, 0.5, -0.5, -0.5), 4, 4);
  painter.setPen(overlay_color_);
  painter.drawText(box.left() + pad_x, box.top() + pad_y + fm.ascent(), text);
  painter.restore();
}

QString MapView::describe(const QPointF& world) const {
  QString text = QString("x %1 m, y %2 m").arg(world.x(), 0, 'f', 2).arg(world.y(), 0, 'f', 2);
  if (snapshot_ && snapshot_->has_cycle) {
    const core::OccupancyGrid& g = snapshot_->diagnostics.grid;
    const core::Cell c = g.cellAt(toEigen(world));
    if (g.contains(c)) {
      static const char* names[] = {"free", "exit", "occupied (ellipse)", "laser hit"};
      text +=
          QString("   cell (%1, %2): %3").arg(c.x).arg(c.y).arg(names[std::min<int>(g.at(c), 3)]);
    } else {
      text += "   outside the grid";
    }
  }
  return text;
}

void MapView::wheelEvent(QWheelEvent* event) {
  // Following, the zoom is about the robot, which stays in the middle; else about the cursor.
  const QPointF at = following_ ? QPointF(width() / 2.0, height() / 2.0) : event->position();
  const QPointF before = toWorld(at);
  const double factor = std::pow(1.0015, event->angleDelta().y());
  scale_ = std::clamp(scale_ * factor, 2.0, 2000.0);
  // Keep the point under the cursor where it is.
  const QPointF after = toWorld(at);
  center_ += before - after;
  fitted_ = true;
  user_view_ = true;
  update();
  emit hovered(describe(toWorld(event->position())));  // the point under the cursor changed
  event->accept();
}

void MapView::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    pan_from_ = event->position();
  } else if (event->button() == Qt::LeftButton) {
    goal_press_ = toWorld(event->position());
    goal_drag_ = goal_press_;
    update();
  }
  event->accept();
}

void MapView::mouseMoveEvent(QMouseEvent* event) {
  if (pan_from_) {
    const QPointF delta = event->position() - *pan_from_;
    if (!delta.isNull()) {
      setFollow(false);  // the person moves the view: it no longer follows the robot
      center_ -= QPointF(delta.x() / scale_, -delta.y() / scale_);
      pan_from_ = event->position();
      user_view_ = true;
      update();
    }
  }
  if (goal_press_) {
    goal_drag_ = toWorld(event->position());
    update();
  }
  emit hovered(describe(toWorld(event->position())));
}

void MapView::mouseReleaseEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton && goal_press_) {
    const QPointF press = *goal_press_;
    const QPointF drag = toWorld(event->position()) - press;
    goal_press_.reset();
    goal_drag_.reset();
    update();
    std::optional<double> yaw;
    // A drag of more than a few pixels gives the goal a heading.
    if (std::hypot(drag.x(), drag.y()) * scale_ > 8.0) yaw = std::atan2(drag.y(), drag.x());
    emit goalChosen(press, yaw);
  } else if (event->button() == Qt::RightButton || event->button() == Qt::MiddleButton) {
    pan_from_.reset();
  }
  event->accept();
}

void MapView::resizeEvent(QResizeEvent*) {
  // Following, the robot stays in the middle; until the user zooms or pans, the view keeps the
  // whole world in sight.
  if (following_) {
    recentre();
  } else if (!user_view_) {
    fit();
  }
  update();
}

}  // namespace colav::gui
