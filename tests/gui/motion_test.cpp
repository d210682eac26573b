// The map's motion and the snapshots' size, offscreen: between two cycles the robot glides at
// the display's rate (a frame drawn halfway shows it halfway), a pause or a jump is not glided,
// and what the drive publishes each cycle does not grow with the drive's length.
#include <QApplication>
#include <QElapsedTimer>
#include <QImage>
#include <QPainter>
#include <QTest>

#include <cmath>
#include <filesystem>
#include <memory>

#include "colav/sim/scenario.hpp"
#include "map_view.hpp"
#include "sim_controller.hpp"

using colav::gui::Layer;
using colav::gui::MapView;
using colav::gui::SimController;
using colav::gui::Snapshot;
using colav::gui::SnapshotPtr;
using colav::gui::Trail;

namespace {

/// A cycle of a drive at `t` seconds with the robot at (x, 0) heading along x.
SnapshotPtr cycle(double t, double x, bool playing = true) {
  auto s = std::make_shared<Snapshot>();
  s->t_s = t;
  s->pose = {x, 0.0, 0.0};
  s->footprint = {0.3, 0.2, 0.0};
  s->goal.position = {5.0, 0.0};
  s->playing = playing;
  return s;
}

/// A map showing only the robot, 100 pixels a metre about the origin, on `clock`.
void robotOnly(MapView& map, const double* clock) {
  map.resize(600, 300);
  map.setClock([clock] { return *clock; });
  for (const auto& info : colav::gui::layerInfos())
    map.setLayerVisible(info.layer, info.layer == Layer::kRobot);
}

/// The centre of what is painted (not the background) in `image` of `map`, in world metres.
QPointF paintedCentre(const MapView& map, const QImage& image) {
  const QRgb background = image.pixel(0, 0);
  double sx = 0.0, sy = 0.0;
  int n = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.pixel(x, y) == background) continue;
      sx += x;
      sy += y;
      ++n;
    }
  }
  if (n == 0) return {qQNaN(), qQNaN()};
  return map.toWorld({sx / n, sy / n});
}

/// ... of the map on screen.
QPointF paintedCentre(MapView& map) {
  return paintedCentre(map, map.grab().toImage().convertToFormat(QImage::Format_RGB32));
}

/// ... of the map's export.
QPointF exportedCentre(const MapView& map) {
  QImage image(map.size(), QImage::Format_RGB32);
  QPainter painter(&image);
  map.render(painter, map.size());
  painter.end();
  return paintedCentre(map, image);
}

/// The heap bytes a snapshot holds that a drive's length could grow: its trail, history, hits,
/// shapes and the cycle's diagnostics.
std::size_t heapBytes(const Snapshot& s) {
  const auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  const auto& d = s.diagnostics;
  return bytes(s.trail) + bytes(s.history) + bytes(s.hits) + bytes(s.shapes) +
         static_cast<std::size_t>(d.grid.width()) * static_cast<std::size_t>(d.grid.height()) +
         bytes(d.ellipses) + bytes(d.raw_path) + bytes(d.smoothed_path);
}

}  // namespace

class MotionTest : public QObject {
  Q_OBJECT

 private slots:
  void aFrameHalfwayBetweenTwoCyclesShowsTheRobotHalfway() {
    double now = 0.0;
    MapView map;
    robotOnly(map, &now);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    map.setView({0.5, 0.0}, 100.0);
    map.setSnapshot(cycle(0.0, 0.0));
    const QPointF first = paintedCentre(map);
    now = 0.1;  // the next cycle comes 0.1 s later, 0.4 m on
    map.setSnapshot(cycle(0.1, 0.4));
    QCOMPARE(map.shownPose().x, 0.0);  // the glide starts where the robot was shown
    now = 0.15;
    QCOMPARE(map.shownPose().x, 0.2);
    const QPointF halfway = paintedCentre(map);
    now = 0.2;
    QCOMPARE(map.shownPose().x, 0.4);
    const QPointF last = paintedCentre(map);
    now = 0.5;  // no next cycle yet: it waits there
    QCOMPARE(map.shownPose().x, 0.4);
    // On screen, not only in the numbers: the painted robot moved 0.2 m, then 0.2 m again.
    QVERIFY2(
        std::abs(halfway.x() - first.x() - 0.2) < 0.01,
        qPrintable(QString("halfway the robot is painted %1 m on").arg(halfway.x() - first.x())));
    QVERIFY2(
        std::abs(last.x() - first.x() - 0.4) < 0.01,
        qPrintable(QString("at the end the robot is painted %1 m on").arg(last.x() - first.x())));
    QVERIFY(std::abs(halfway.y() - first.y()) < 0.01);

    // The next cycle came 0.45 s after the last: its glide lasts as long.
    now = 0.55;
    map.setSnapshot(cycle(0.2, 0.8));
    now = 0.55 + 0.45 / 2;
    QVERIFY(std::abs(map.shownPose().x - 0.6) < 1e-9);
    // One that comes during a glide goes on from where the robot is shown then, not from the
    // last cycle's pose: no jump back or forth.
    map.setSnapshot(cycle(0.3, 1.2));
    QVERIFY(std::abs(map.shownPose().x - 0.6) < 1e-9);
    now += 0.225 / 2;
    QVERIFY(std::abs(map.shownPose().x - 0.9) < 1e-9);
  }

  void theMapIsRedrawnBetweenCycles() {
    MapView map;
    map.resize(400, 300);
    map.show();
    QVERIFY(QTest::qWaitForWindowExposed(&map));
    map.setView({0.0, 0.0}, 100.0);
    struct PaintCounter : QObject {
      int paints = 0;
      bool eventFilter(QObject*, QEvent* e) override {
        if (e->type() == QEvent::Paint) ++paints;
        return false;
      }
    } counter;
    map.installEventFilter(&counter);
    map.setSnapshot(cycle(0.0, 0.0));
    QElapsedTimer since;
    since.start();
    QTest::qWait(100);
    const auto glide_ms = static_cast<double>(since.elapsed());
    map.setSnapshot(cycle(0.1, 0.2));  // a glide as long as this cycle took to come
    counter.paints = 0;
    QTest::qWait(300);
    qInfo("%d frames in a glide of about %.0f ms (%s)", counter.paints, glide_ms,
          qPrintable(QGuiApplication::platformName()));
    // Several frames in the glide (a frame every MapView::kFrameMs), not one a cycle.
    QVERIFY2(counter.paints >= 2,
             qPrintable(QString("%1 frames in the glide").arg(counter.paints)));
    QCOMPARE(map.shownPose().x, 0.2);
    // Ended, the frames stop until the next cycle.
    counter.paints = 0;
    QTest::qWait(100);
    QCOMPARE(counter.paints, 0);
  }

  void aPauseOrAJumpIsNotGlided() {
    double now = 0.0;
    MapView map;
    robotOnly(map, &now);
    map.setSnapshot(cycle(0.0, 0.0));
    now = 0.1;
    map.setSnapshot(cycle(0.1, 0.4));
    now = 0.12;
    QVERIFY(map.shownPose().x < 0.4);
    // Paused: the robot is shown where the drive is, at once.
    map.setSnapshot(cycle(0.1, 0.4, false));
    QCOMPARE(map.shownPose().x, 0.4);
    // Playing again: the first cycle after the pause is shown as it is.
    now = 5.0;
    map.setSnapshot(cycle(0.2, 0.5));
    QCOMPARE(map.shownPose().x, 0.5);
    // A reset (time goes back) and a jump of metres (a seek) are not motions.
    now = 5.1;
    map.setSnapshot(cycle(0.0, 0.0));
    QCOMPARE(map.shownPose().x, 0.0);
    now = 5.2;
    map.setSnapshot(cycle(0.1, 3.0));
    QCOMPARE(map.shownPose().x, 3.0);
    // An export shows the cycle's pose, never a glide.
    map.setView({3.0, 0.0}, 100.0);
    const QPointF at_3_0 = exportedCentre(map);
    now = 5.3;
    map.setSnapshot(cycle(0.2, 3.2));
    now = 5.35;
    QVERIFY(map.shownPose().x < 3.2);
    QVERIFY(std::abs(exportedCentre(map).x() - at_3_0.x() - 0.2) < 0.01);
  }

  void theTrailKeepsItsShapeInABoundedNumberOfPoints() {
    // A 50 km drive around a 10 m circle and back along a line: the trail holds at most
    // kMaxPoints, begins where the drive began and ends where the robot is.
    Trail trail;
    const double step = 0.01;
    std::size_t most = 0;
    for (int i = 0; i <= 5'000'000; ++i) {
      const double a = i * step / 10.0;
      trail.add({10.0 * std::cos(a), 10.0 * std::sin(a)});
      most = std::max(most, trail.points().size());
    }
    QVERIFY(most <= Trail::kMaxPoints);
    QVERIFY(trail.points().size() > Trail::kMaxPoints / 2);
    QCOMPARE(trail.points().front().x(), 10.0);
    QCOMPARE(trail.points().front().y(), 0.0);
    const double a_end = 5'000'000 * step / 10.0;
    QVERIFY(
        (trail.points().back() - colav::core::Vec2(10.0 * std::cos(a_end), 10.0 * std::sin(a_end)))
            .norm() < trail.step());
    // Every point still on the circle, and the whole circle still covered: no gap wider than
    // the step the thinning came to.
    for (const auto& p : trail.points()) QVERIFY(std::abs(p.norm() - 10.0) < 1e-9);
    for (std::size_t i = 1; i < trail.points().size(); ++i) {
      QVERIFY((trail.points()[i] - trail.points()[i - 1]).norm() < 2.0 * trail.step());
    }
    // Cleared, it starts again at the fine step.
    trail.clear();
    QVERIFY(trail.points().empty());
    QCOMPARE(trail.step(), Trail::kStepM);
  }

  void aSnapshotAfterMinutesIsNoLargerThanAfterSeconds() {
    // The office driven there and back for minutes: what each cycle publishes (its trail, its
    // history of the last kHistoryS, the cycle's grid and paths) stays the size it had early on.
    auto office = colav::sim::loadScenario(std::filesystem::path(COLAV_SOURCE_DIR) / "resources" /
                                           "scenarios" / "office.yaml");
    QVERIFY(office.ok());
    SimController controller;
    controller.setSpeed(SimController::kAsFastAsPossible);
    SnapshotPtr latest;
    QObject::connect(&controller, &SimController::snapshotReady,
                     [&latest](SnapshotPtr s) { latest = std::move(s); });
    controller.load(office.value(), office.value().params);
    const colav::sim::GoalSpec there = office.value().goal;
    colav::sim::GoalSpec back = there;
    back.position = {1.0, 1.0};  // the corridor's west end
    const auto driveUntil = [&](double t_s) {
      bool to_there = true;
      while (latest->t_s < t_s - 1e-6) {
        controller.runFor(std::min(10.0, t_s - latest->t_s));
        if (latest->ended) {
          QVERIFY2(latest->report.outcome == colav::sim::RunOutcome::kReached,
                   latest->report.message.c_str());
          to_there = !to_there;
          controller.setGoal(to_there ? there : back);
          controller.pause();
        }
      }
    };
    driveUntil(20.0);
    const std::size_t early = heapBytes(*latest);
    const std::size_t early_trail = latest->trail.size();
    driveUntil(240.0);
    const std::size_t late = heapBytes(*latest);
    qInfo("snapshot: %zu bytes after 20 s (%zu trail points), %zu after %.0f s (%zu trail points)",
          early, early_trail, late, latest->t_s, latest->trail.size());
    QVERIFY(latest->report.path_length_m > 100.0);  // far enough to thin the trail
    QVERIFY(latest->trail.size() <= Trail::kMaxPoints);
    QVERIFY(latest->history.size() <= static_cast<std::size_t>(SimController::kHistoryS *
                                                                office.value().laser.rate_hz) + 1);
    // The trail's bound aside, no larger (the grid, scan and paths are a cycle's, whatever the
    // length of the drive).
    QVERIFY2(late <= early + Trail::kMaxPoints * sizeof(colav::core::Vec2) + early / 2,
             qPrintable(QString("%1 bytes after 20 s, %2 after 240 s").arg(early).arg(late)));
  }
};

QTEST_MAIN(MotionTest)
#include "motion_test.moc"
