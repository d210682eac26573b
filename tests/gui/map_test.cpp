// The map view and its layer list, offscreen: fitting, layer toggles, following the robot, the
// goal drag, the status banner and the exports' legend.
#include <QApplication>
#include <QCheckBox>
#include <QHBoxLayout>
#include <QImage>
#include <QPainter>
#include <QSignalSpy>
#include <QStyle>
#include <QStyleOptionButton>
#include <QTest>
#include <QToolButton>

#include <cmath>
#include <memory>

#include "colav/sim/scenario.hpp"
#include "colav/sim/world.hpp"
#include "layer_list.hpp"
#include "map_view.hpp"

using colav::gui::Layer;
using colav::gui::LayerList;
using colav::gui::MapView;
using colav::gui::Snapshot;
using colav::gui::SnapshotPtr;
using colav::sim::PlacedShape;
using colav::sim::Shape;

namespace {

PlacedShape circle(double x, double y, double r) {
  PlacedShape p;
  p.shape.kind = Shape::Kind::kCircle;
  p.shape.center = {x, y};
  p.shape.radius = r;
  return p;
}

PlacedShape box(double x, double y, double hx, double hy, double yaw) {
  PlacedShape p;
  p.shape.kind = Shape::Kind::kBox;
  p.shape.center = {x, y};
  p.shape.half = {hx, hy};
  p.shape.yaw = yaw;
  return p;
}

SnapshotPtr snapshotAt(double x, double y, std::vector<PlacedShape> shapes = {}) {
  auto s = std::make_shared<Snapshot>();
  s->pose = {x, y, 0.0};
  s->goal.position = {x, y};
  s->shapes = std::move(shapes);
  return s;
}

/// The corners of each shape's true bounding box.
std::vector<QPointF> corners(const std::vector<PlacedShape>& shapes) {
  std::vector<QPointF> out;
  for (const auto& p : shapes) {
    const Shape& s = p.shape;
    if (s.kind == Shape::Kind::kCircle) {
      for (double dx : {-s.radius, s.radius}) {
        for (double dy : {-s.radius, s.radius})
          out.emplace_back(s.center.x() + dx, s.center.y() + dy);
      }
    } else {
      const double c = std::cos(s.yaw), sn = std::sin(s.yaw);
      for (double u : {-1.0, 1.0}) {
        for (double w : {-1.0, 1.0}) {
          const double bx = u * s.half.x(), by = w * s.half.y();
          out.emplace_back(s.center.x() + c * bx - sn * by, s.center.y() + sn * bx + c * by);
        }
      }
    }
  }
  return out;
}

/// Checks that every corner is in the view and that the corners fill >= 80% of one axis.
bool framesTightly(const MapView& map, const std::vector<QPointF>& pts, QString* why) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const QPointF& w : pts) {
    const QPointF p = map.toWidget(w);
    if (p.x() < -0.5 || p.y() < -0.5 || p.x() > map.width() + 0.5 || p.y() > map.height() + 0.5) {
      *why = QString("(%1, %2) is outside the view at (%3, %4)")
                 .arg(w.x())
                 .arg(w.y())
                 .arg(p.x())
                 .arg(p.y());
      return false;
    }
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  const double fill = std::max((x1 - x0) / map.width(), (y1 - y0) / map.height());
  *why = QString("the shapes fill %1 of the view's tighter axis").arg(fill);
  return fill >= 0.8;
}

QImage screen(MapView& map) { return map.grab().toImage().convertToFormat(QImage::Format_RGB32); }

QImage exported(const MapView& map) {
  QImage image(map.size(), QImage::Format_RGB32);
  QPainter painter(&image);
  map.render(painter, map.size());
  painter.end();
  return image;
}

/// Pixels in `area` within `tolerance` (per channel) of `color`.
int pixelsNear(const QImage& image, const QRect& area, const QColor& color, int tolerance) {
  int n = 0;
  const QRect r = area.intersected(image.rect());
  for (int y = r.top(); y <= r.bottom(); ++y) {
    for (int x = r.left(); x <= r.right(); ++x) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - color.red()) <= tolerance &&
          std::abs(c.green() - color.green()) <= tolerance &&
          std::abs(c.blue() - color.blue()) <= tolerance) {
        ++n;
      }
    }
  }
  return n;
}

int pixelsDiffering(const QImage& a, const QImage& b, const QRect& area) {
  int n = 0;
  for (int y = area.top(); y <= area.bottom(); ++y) {
    for (int x = area.left(); x <= area.right(); ++x) n += a.pixel(x, y) != b.pixel(x, y);
  }
  return n;
}

}  // namespace

class MapTest : public QObject {
  Q_OBJECT

 private slots:
  void fitFramesTheShapesTrueBoundingBoxes() {
    // One long thin wall, slightly turned, and a few posts: its half-diagonal as a radius on
    // both axes would leave the strip a third of the view's height.
    const std::vector<PlacedShape> shapes = {box(5.0, 0.0, 10.0, 0.05, 0.1), circle(0.0, 2.0, 0.3),
                                             circle(8.0, -1.0, 0.2), circle(12.0, 1.5, 0.25)};
    MapView map;
    map.resize(800, 400);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    auto s = std::make_shared<Snapshot>();
    s->pose = {1.0, 0.0, 0.0};
    s->goal.position = {11.0, 0.5};
    s->shapes = shapes;
    map.setSnapshot(s);
    map.setView({40.0, 40.0}, 3.0);  // far away: the fit must bring it back
    map.fitToWorld();
    QString why;
    QVERIFY2(framesTightly(map, corners(shapes), &why), qPrintable(why));
    // The same in a tall window: the other axis is the tighter one.
    map.resize(300, 700);
    map.fitToWorld();
    QVERIFY2(framesTightly(map, corners(shapes), &why), qPrintable(why));

    // And a real world: the forest's walls and trees.
    auto forest = colav::sim::loadScenario(std::filesystem::path(COLAV_SOURCE_DIR) / "resources" /
                                           "scenarios" / "forest.yaml");
    QVERIFY(forest.ok());
    const colav::sim::World world(forest.value().obstacles);
    auto f = std::make_shared<Snapshot>();
    f->pose = forest.value().robot.start;
    f->goal = forest.value().goal;
    f->shapes = world.presentShapes();
    map.resize(1000, 600);
    map.setSnapshot(f);
    map.fitToWorld();
    QVERIFY2(framesTightly(map, corners(f->shapes), &why), qPrintable(why));
  }

  void theLayerListTogglesALayer() {
    QWidget window;
    auto* layout = new QHBoxLayout(&window);
    auto* map = new MapView;
    auto* list = new LayerList;
    layout->addWidget(map, 1);
    layout->addWidget(list);
    QObject::connect(list, &LayerList::layerToggled, map, &MapView::setLayerVisible);
    window.resize(900, 600);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    map->setSnapshot(snapshotAt(0.0, 0.0));
    map->setLayerVisible(Layer::kGoal, false);
    map->setView({0.0, 0.0}, 100.0);
    const QRect robot(map->toWidget({-0.3, 0.3}).toPoint(), map->toWidget({0.4, -0.3}).toPoint());
    const QImage before = screen(*map);

    QCheckBox* robot_box = list->checkBox(Layer::kRobot);
    QVERIFY(robot_box != nullptr);
    QCOMPARE(robot_box->accessibleName(), QString("Layer: robot"));
    QVERIFY(robot_box->isChecked());
    QSignalSpy toggled(list, &LayerList::layerToggled);
    QStyleOptionButton opt;
    opt.initFrom(robot_box);
    const QRect indicator =
        robot_box->style()->subElementRect(QStyle::SE_CheckBoxIndicator, &opt, robot_box);
    QTest::mouseClick(robot_box, Qt::LeftButton, {}, indicator.center());
    QCOMPARE(toggled.count(), 1);
    QCOMPARE(toggled.at(0).at(0).value<Layer>(), Layer::kRobot);
    QCOMPARE(toggled.at(0).at(1).toBool(), false);
    QVERIFY(!map->layerVisible(Layer::kRobot));
    const QImage hidden = screen(*map);
    QVERIFY2(pixelsDiffering(before, hidden, robot) > 500, "the robot is still drawn");

    // The keyboard: Space on the focused box shows it again, as it was.
    robot_box->setFocus();
    QTest::keyClick(robot_box, Qt::Key_Space);
    QVERIFY(map->layerVisible(Layer::kRobot));
    QCOMPARE(pixelsDiffering(before, screen(*map), robot), 0);

    // Following the map (a script, the View menu): no signal back.
    toggled.clear();
    list->setLayerChecked(Layer::kRobot, false);
    QVERIFY(!robot_box->isChecked());
    QCOMPARE(toggled.count(), 0);
    QVERIFY(map->layerVisible(Layer::kRobot));

    // Collapsed, the list keeps its title only.
    QSignalSpy collapsed(list, &LayerList::collapsedChanged);
    QTest::mouseClick(list->collapseButton(), Qt::LeftButton);
    QVERIFY(list->collapsed());
    QCOMPARE(collapsed.count(), 1);
    QVERIFY(!robot_box->isVisible());
    QCOMPARE(list->collapseButton()->accessibleName(), QString("Expand the layer list"));
    QTest::mouseClick(list->collapseButton(), Qt::LeftButton);
    QVERIFY(!list->collapsed());
    QVERIFY(robot_box->isVisible());
  }

  void followingRecentresUntilAHandPan() {
    MapView map;
    QCOMPARE(map.accessibleName(), QString("Map"));
    map.resize(600, 400);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    map.setSnapshot(snapshotAt(0.0, 0.0));
    map.setView({5.0, 5.0}, 50.0);
    QSignalSpy changed(&map, &MapView::followChanged);
    map.setFollow(true);
    QVERIFY(map.following());
    QCOMPARE(changed.count(), 1);
    QCOMPARE(changed.at(0).at(0).toBool(), true);
    const QPointF middle(300.0, 200.0);
    QVERIFY(QLineF(map.toWidget({0.0, 0.0}), middle).length() < 1.0);

    map.setSnapshot(snapshotAt(3.0, 2.0));
    QVERIFY(QLineF(map.toWidget({3.0, 2.0}), middle).length() < 1.0);
    QCOMPARE(map.pixelsPerMetre(), 50.0);  // the zoom is kept

    // A hand pan ends it, and the view stays where the person put it.
    QTest::mousePress(&map, Qt::RightButton, {}, QPoint(300, 200));
    QTest::mouseMove(&map, QPoint(320, 210));
    QTest::mouseMove(&map, QPoint(340, 220));
    QTest::mouseRelease(&map, Qt::RightButton, {}, QPoint(340, 220));
    QVERIFY(!map.following());
    QCOMPARE(changed.count(), 2);
    QCOMPARE(changed.at(1).at(0).toBool(), false);
    QVERIFY(QLineF(map.toWidget({3.0, 2.0}), QPointF(340.0, 220.0)).length() < 1.0);
    map.setSnapshot(snapshotAt(6.0, 2.0));
    QVERIFY(QLineF(map.toWidget({3.0, 2.0}), QPointF(340.0, 220.0)).length() < 1.0);

    // Fitting the world ends it too.
    map.setFollow(true);
    QVERIFY(QLineF(map.toWidget({6.0, 2.0}), middle).length() < 1.0);
    map.fitToWorld();
    QVERIFY(!map.following());
    QCOMPARE(changed.count(), 4);
  }

  void aLeftDragShowsTheHeadingAndGivesTheGoalItsYaw() {
    MapView map;
    map.resize(600, 400);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    auto s = std::make_shared<Snapshot>();
    s->pose = {-3.0, -2.0, 0.0};
    s->goal.position = {-4.0, 2.5};
    map.setSnapshot(s);
    map.setView({0.0, 0.0}, 50.0);
    QSignalSpy chosen(&map, &MapView::goalChosen);
    const QPoint press = map.toWidget({1.0, 1.0}).toPoint();
    const QPoint to = press + QPoint(60, -60);  // north-east on the map: pi/4
    const QPoint mid = press + QPoint(30, -30);
    const QColor arrow = QColor(0, 130, 0).darker(120);
    const QRect near_mid(mid - QPoint(3, 3), QSize(7, 7));
    QCOMPARE(pixelsNear(screen(map), near_mid, arrow, 40), 0);

    QTest::mousePress(&map, Qt::LeftButton, {}, press);
    QTest::mouseMove(&map, press + QPoint(30, -30));
    QTest::mouseMove(&map, to);
    QCOMPARE(chosen.count(), 0);  // not before the release
    QVERIFY2(pixelsNear(screen(map), near_mid, arrow, 40) > 0, "no heading arrow while dragging");
    QTest::mouseRelease(&map, Qt::LeftButton, {}, to);
    QCOMPARE(chosen.count(), 1);
    const QPointF at = chosen.at(0).at(0).toPointF();
    QVERIFY(QLineF(at, QPointF(1.0, 1.0)).length() < 2.0 / 50.0);
    const auto yaw = chosen.at(0).at(1).value<std::optional<double>>();
    QVERIFY(yaw.has_value());
    QVERIFY2(std::abs(*yaw - M_PI / 4) < 0.03, qPrintable(QString::number(*yaw)));
    QCOMPARE(pixelsNear(screen(map), near_mid, arrow, 40), 0);  // gone with the release

    // A click without a drag: no heading.
    QTest::mouseClick(&map, Qt::LeftButton, {}, press);
    QCOMPARE(chosen.count(), 2);
    QVERIFY(!chosen.at(1).at(1).value<std::optional<double>>().has_value());
  }

  void theOverlayShowsOnScreenInItsColour() {
    MapView map;
    map.resize(600, 400);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    map.setSnapshot(snapshotAt(0.0, 0.0));
    const QColor red(200, 0, 0);
    const QRect banner(0, 0, 400, 60);
    QCOMPARE(pixelsNear(screen(map), banner, red, 50), 0);
    map.setOverlay("EMERGENCY STOP latched", red);
    QCOMPARE(map.overlayText(), QString("EMERGENCY STOP latched"));
    QVERIFY2(pixelsNear(screen(map), banner, red, 50) > 40, "no banner text in its colour");
    QCOMPARE(pixelsNear(screen(map), QRect(0, 100, 600, 300), red, 50), 0);  // compact, at the top
    QCOMPARE(pixelsNear(exported(map), banner, red, 50), 0);  // exports: no banner
    map.setOverlay({}, red);
    QCOMPARE(pixelsNear(screen(map), banner, red, 50), 0);
  }

  void theLegendIsPaintedInExportsOnly() {
    MapView map;
    map.resize(600, 400);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    map.setSnapshot(snapshotAt(0.0, 0.0));
    map.setView({0.0, 0.0}, 50.0);
    QVERIFY(map.layerVisible(Layer::kLegend));
    const QRect corner(400, 0, 200, 80), bottom(0, 360, 600, 40);
    const QImage on_screen = screen(map), with_legend = exported(map);
    QVERIFY2(pixelsDiffering(on_screen, with_legend, corner) > 100, "no legend in the export");
    QVERIFY2(pixelsDiffering(on_screen, with_legend, bottom) > 100, "no status line in the export");
    map.setLayerVisible(Layer::kLegend, false);
    QVERIFY(exported(map) == on_screen);
  }
};

QTEST_MAIN(MapTest)
#include "map_test.moc"
