// The studio, offscreen: parameters, goals by mouse, scripts, exports, the program itself.
#include <SDL.h>

#include <QApplication>
#include <QAction>
#include <QFile>
#include <QFileDialog>
#include <QTimer>
#include <QTreeView>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSettings>
#include <QPushButton>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QSlider>
#include <QSpinBox>
#include <QToolBar>
#include <QToolButton>
#include <QStandardPaths>
#include <QTest>
#include <QThread>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "colav/core/params.hpp"
#include "colav/sim/recording.hpp"
#include "connection_panel.hpp"
#include "timeline.hpp"
#include "fixtures/background_program.hpp"
#include "fixtures/odometry_robot.hpp"
#include "fixtures/run_program.hpp"
#include "gamepad.hpp"
#include "main_window.hpp"
#include "param_panel.hpp"
#include "plots_panel.hpp"
#include "script.hpp"

namespace fs = std::filesystem;
using colav::gui::MainWindow;
using colav::gui::LayerInfo;
using colav::gui::layerInfos;
using colav::gui::ScriptCommandInfo;
using colav::gui::scriptCommands;

namespace {

const fs::path kScenarios = fs::path(COLAV_SOURCE_DIR) / "resources" / "scenarios";

fs::path scratch(const char* name) {
  const fs::path dir = fs::temp_directory_path() / ("colav_gui_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

/// Shows `w` as the active window on the empty room, driven by a person (direct mode).
bool showDrivingDirect(MainWindow& w) {
  w.resize(1200, 800);
  w.show();
  QApplication::setActiveWindow(&w);
  if (!w.open({kScenarios / "empty_room.yaml", {}, {}}).ok()) return false;
  w.setMode(colav::sim::DriveMode::kDirect);
  w.sync();
  return true;
}

const fs::path kHallway = kScenarios / "long_hallway.yaml";

/// The port colav-robot took (its first line, `port N`), into `a`.
bool readPort(colav::test::BackgroundProgram& robot, colav::gui::RobotAddress& a) {
  const auto first = robot.readLine(10.0);
  if (!first || first->rfind("port ", 0) != 0) return false;
  a.port = std::stoi(first->substr(5));
  return true;
}

/// Shows `w` as the active window (as a person's, with the keyboard) on `scenario`.
bool showActive(MainWindow& w, const fs::path& scenario, QSize size = {1200, 800}) {
  w.resize(size);
  w.show();
  QApplication::setActiveWindow(&w);
  return QTest::qWaitForWindowActive(&w) && w.open({scenario, {}, {}}).ok();
}

/// The widget under `root` a person's assistive tool finds by this accessible name.
template <class T = QWidget>
T* byName(QWidget* root, const QString& name) {
  for (T* w : root->findChildren<T*>()) {
    if (w->accessibleName() == name) return w;
  }
  return nullptr;
}

/// Selects everything in a focused box and types `text` with real key events, then `end`
/// (Enter, or Tab to leave the box).
void typeInto(QAbstractSpinBox* box, const QString& text, Qt::Key end) {
  QTest::mouseClick(box->findChild<QLineEdit*>(), Qt::LeftButton);
  QTest::keyClick(box, Qt::Key_A, Qt::ControlModifier);
  QTest::keyClicks(box, text);
  if (end != Qt::Key_unknown) QTest::keyClick(box, end);
}

/// The tool bar's button of the Play action.
QWidget* playButton(MainWindow& w) {
  return w.findChild<QToolBar*>("run")->widgetForAction(w.playAction());
}

/// Waits, with the window's events going on, for `seconds` of wall-clock time.
void waitReal(double seconds) { QTest::qWait(static_cast<int>(seconds * 1000)); }

/// The heap's bytes in use, every arena's (glibc).
double heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd);
}

}  // namespace

class StudioTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    // Settings go to a test location, never the user's.
    QStandardPaths::setTestModeEnabled(true);
    QSettings().clear();
    // Recordings go to this test's folder, never the source tree's logs/.
    qputenv("COLAV_RECORD_DIR", QByteArray::fromStdString(scratch("recordings").string()));
  }

  void theLayerCommandNamesEveryLayerOfTheMap() {
    // Its usage (in --help and in errors) lists the layers' keys, which the reader looks up.
    const auto commands = scriptCommands();
    const auto layer = std::find_if(commands.begin(), commands.end(),
                                    [](const ScriptCommandInfo& c) { return c.name == "layer"; });
    QVERIFY(layer != commands.end());
    std::string names(layer->usage.substr(std::string_view("layer ").size()));
    names.resize(names.find(' '));
    std::set<std::string> listed;
    for (size_t from = 0; from <= names.size();) {
      const size_t bar = std::min(names.find('|', from), names.size());
      listed.insert(names.substr(from, bar - from));
      from = bar + 1;
    }
    std::set<std::string> keys;
    for (const LayerInfo& i : layerInfos()) keys.insert(i.key);
    QCOMPARE(listed, keys);
  }

  void theWindowShowsTheDesktopEntrysIcon() {
    // The icon compiled in is the one the package installs for the desktop entry.
    MainWindow w(nullptr, false);
    const QImage drawn = w.windowIcon().pixmap(64, 64).toImage();
    QVERIFY(!drawn.isNull());
    QFile installed(QString::fromStdString(
        (fs::path(COLAV_SOURCE_DIR) / "resources/icons/io.github.colav.Studio.svg").string()));
    QVERIFY(installed.open(QIODevice::ReadOnly));
    QFile compiled(":/colav/icons/io.github.colav.Studio.svg");
    QVERIFY(compiled.open(QIODevice::ReadOnly));
    QCOMPARE(compiled.readAll(), installed.readAll());
    // Drawn, not blank: the icon's dark tile fills the middle.
    const QColor middle = drawn.pixelColor(32, 20);
    QVERIFY2(middle.alpha() == 255 && middle.lightness() < 100,
             qPrintable(QString("middle pixel %1").arg(middle.name(QColor::HexArgb))));
  }

  void savedSettingsComeBackAfterARestart() {
    {
      MainWindow w;
      w.show();
      QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
      QVERIFY(w.paramPanel()->setValue("k_v", 0.3));
      QVERIFY(w.close());
    }
    MainWindow again;
    again.show();
    QVERIFY(again.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    QCOMPARE(again.paramPanel()->params().k_v, 0.3);
    again.runFor(0.1);
    QCOMPARE(again.latest()->params.k_v, 0.3);
    QCOMPARE(again.paramPanel()->changedNames(), std::vector<std::string>{"k_v"});
    // Said, not carried silently: which value differs, with keep or reset.
    QVERIFY2(again.paramPanel()->announcement().contains("1 value") &&
                 again.paramPanel()->announcement().contains("k_v"),
             qPrintable(again.paramPanel()->announcement()));
    // The announcement's Reset brings back the scenario's value, and that is remembered too.
    QTest::mouseClick(byName<QPushButton>(again.paramPanel(), "Reset tuned values"),
                      Qt::LeftButton);
    QVERIFY(again.paramPanel()->announcement().isEmpty());
    QCOMPARE(again.paramPanel()->params().k_v, 0.5);
    QVERIFY(again.close());
    MainWindow third;
    QVERIFY(third.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    QCOMPARE(third.paramPanel()->params().k_v, 0.5);
    QVERIFY(third.paramPanel()->announcement().isEmpty());  // nothing differs: nothing said
    // Parameter files: save and load back.
    const fs::path yaml = scratch("params.yaml");
    QVERIFY(third.setParam("l_sec", "0.07").ok());
    QVERIFY(third.saveParamsFile(yaml).ok());
    QVERIFY(third.setParam("l_sec", "0.05").ok());
    QVERIFY(third.loadParamsFile(yaml).ok());
    QCOMPARE(third.paramPanel()->params().l_sec_m, 0.07);
    QSettings().clear();
  }

  void aSliderChangesThePlannersParameter() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    auto* slider = qobject_cast<QSlider*>(w.paramPanel()->sliderFor("l_sec"));
    QVERIFY(slider != nullptr);
    const double before = w.latest()->params.l_sec_m;
    slider->setFocus();
    for (int i = 0; i < 40; ++i) QTest::keyClick(slider, Qt::Key_Right);  // 40 steps of 1/1000
    const double expected = w.paramPanel()->params().l_sec_m;
    QVERIFY(expected > before + 0.01);
    w.runFor(0.2);
    QCOMPARE(w.latest()->params.l_sec_m, expected);
  }

  void aTypedValueAppliesOnEnterOrLeavingTheBoxAndARefusalSaysWhy() {
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kScenarios / "doorway.yaml"));
    colav::gui::ParamPanel* panel = w.paramPanel();
    auto* k_v = qobject_cast<QDoubleSpinBox*>(byName(panel, "k_v"));
    QVERIFY(k_v != nullptr);
    const double k_v_before = w.currentParams().k_v;
    // Half typed, nothing applies: not the "0" of "0.3".
    typeInto(k_v, "0.3", Qt::Key_unknown);
    QCOMPARE(w.currentParams().k_v, k_v_before);
    QTest::keyClick(k_v, Qt::Key_Return);
    QCOMPARE(w.currentParams().k_v, 0.3);
    QCOMPARE(k_v->value(), 0.3);
    auto* slider = qobject_cast<QSlider*>(panel->sliderFor("k_v"));
    const auto* spec = colav::core::findParam("k_v");
    QCOMPARE(
        slider->value(),
        static_cast<int>(std::lround((0.3 - spec->min) / colav::gui::ParamPanel::stepFor(*spec))));
    w.runFor(0.2);
    QCOMPARE(w.latest()->params.k_v, 0.3);  // the planner runs with it

    // l_sec: its half-typed "0" is below l_sec_min, which must not refuse what is being typed.
    auto* l_sec = qobject_cast<QDoubleSpinBox*>(byName(panel, "l_sec"));
    typeInto(l_sec, "0.15", Qt::Key_Tab);  // leaving the box applies it too
    QCOMPARE(w.currentParams().l_sec_m, 0.15);
    QVERIFY(!l_sec->hasFocus());

    // A value the cross-parameter rules refuse, on Enter: it says why and the old one returns.
    typeInto(l_sec, "0.005", Qt::Key_Return);  // below l_sec_min (0.01)
    QCOMPARE(w.currentParams().l_sec_m, 0.15);
    QCOMPARE(l_sec->value(), 0.15);
    QVERIFY2(panel->problemText().contains("l_sec"), qPrintable(panel->problemText()));

    // Out of its range: typed in full (not swallowed key by key), refused with the range named.
    typeInto(k_v, "999", Qt::Key_Return);
    QCOMPARE(w.currentParams().k_v, 0.3);
    QCOMPARE(k_v->value(), 0.3);
    QVERIFY2(panel->problemText().contains("999 is outside its range"),
             qPrintable(panel->problemText()));
    // The arrow keys step by round amounts.
    k_v->setFocus();
    QTest::keyClick(k_v, Qt::Key_Up);
    QCOMPARE(w.currentParams().k_v, 0.3 + colav::gui::niceStep(spec->max - spec->min, 100));

    // The filter shows the parameters that match; the wheel over an unfocused box changes nothing.
    panel->setFilter("l_sec");
    QCOMPARE(panel->visibleCount(), 2);  // l_sec, l_sec_min
    panel->setFilter({});
    QVERIFY(panel->visibleCount() > 30);
    w.setFocus();
    const double k_v_now = w.currentParams().k_v;
    QWheelEvent wheel(QPointF(5, 5), k_v->mapToGlobal(QPointF(5, 5)), {}, QPoint(0, 120),
                      Qt::NoButton, {}, Qt::NoScrollPhase, false);
    QApplication::sendEvent(k_v, &wheel);
    QCOMPARE(w.currentParams().k_v, k_v_now);
  }

  void aUdpRobotDrivesAfterAWaitBetweenConnectAndPlay() {
    colav::test::BackgroundProgram robot(COLAV_ROBOT_EXE, {kHallway.string(), "--port", "0"});
    colav::gui::RobotAddress robot_address;
    QVERIFY(readPort(robot, robot_address));
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kHallway, {1400, 900}));
    colav::gui::ConnectionPanel* panel = w.connectionPanel();
    auto* backend = panel->findChild<QComboBox*>();
    backend->setCurrentIndex(1);  // UDP robot
    auto* port = qobject_cast<QSpinBox*>(byName(panel, "Robot port"));
    QVERIFY(port != nullptr && port->isEnabled());
    typeInto(port, QString::number(robot_address.port), Qt::Key_Return);
    QTest::mouseClick(byName<QPushButton>(panel, "Connect"), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(panel->robot() != nullptr, 5000);
    // A person looks around before pressing Play: the link lives on meanwhile.
    waitReal(4.0);
    QVERIFY2(!panel->warningText().contains("link quiet"), qPrintable(panel->warningText()));
    QVERIFY2(panel->statusText().contains("rtt") && !panel->statusText().contains("rtt \u2014"),
             qPrintable(panel->statusText()));
    QVERIFY(!w.latest()->ended);
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->velocity.v > 0.3, 8000);
    QVERIFY2(!w.latest()->ended, w.latest()->report.message.c_str());
    QVERIFY(w.playAction()->isChecked());
    QVERIFY2(panel->statusText().contains("in control"), qPrintable(panel->statusText()));
    // Paused again for a while, then Play: it drives on.
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(!w.latest()->playing, 2000);
    waitReal(3.0);
    const double x_paused = w.latest()->pose.x;
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->pose.x > x_paused + 0.3, 8000);
    QVERIFY2(!w.latest()->ended, w.latest()->report.message.c_str());
    // A drive that ends says the backend's own reason: the robot goes away.
    QVERIFY(robot.stop() == 0);
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->ended, 8000);
    const std::string& why = w.latest()->report.message;  // whichever clock ran out first
    QVERIFY2(why.find("nothing from the robot") != std::string::npos ||
                 why.find("no fresh scan") != std::string::npos,
             why.c_str());
    QVERIFY(!w.playAction()->isChecked());
    QVERIFY2(!panel->statusText().contains("in control"), qPrintable(panel->statusText()));
    // Its numbers are old now, and the panel says so.
    QTRY_VERIFY_WITH_TIMEOUT(panel->statusText().contains("nothing heard"), 3000);
  }

  void aRobotsOwnLatchedStopIsShownAndReleasedAfterAReconnection() {
    colav::test::BackgroundProgram robot(COLAV_ROBOT_EXE, {kHallway.string(), "--port", "0"});
    colav::gui::RobotAddress a;
    QVERIFY(readPort(robot, a));
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kHallway, {1400, 900}));
    QVERIFY(w.connectRobot(a).ok());
    // The robot's state comes back with its heartbeats (1 Hz): up to 8 s for each change, for a
    // loaded machine or a sanitizer's (3 s was enough on a quiet one).
    w.emergencyStop();
    QTRY_VERIFY_WITH_TIMEOUT(w.connectionPanel()->robot()->status().emergency_latched, 8000);
    w.disconnectRobot();
    w.releaseEmergency();  // the simulator's: the robot, no longer connected, stays latched
    w.sync();
    QVERIFY(!w.latest()->emergency);
    QVERIFY(w.connectRobot(a).ok());
    // The robot's latch is the drive's: shown, on the tool bar's stop too.
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->emergency, 8000);
    auto* release = w.findChild<QToolButton*>("toolbar_release_emergency");
    QVERIFY(release->isEnabled());
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    waitReal(1.0);
    QVERIFY2(w.latest()->velocity.v < 0.05, "latched: the robot stands");
    QTest::mouseClick(release, Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(!w.connectionPanel()->robot()->status().emergency_latched, 8000);
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->velocity.v > 0.3, 8000);
    QVERIFY2(!w.latest()->ended, w.latest()->report.message.c_str());
    QVERIFY(!w.latest()->emergency);
  }

  void aLongEmergencyStopDoesNotEndTheDrive() {
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kScenarios / "office.yaml"));
    w.runFor(3.0);
    QTest::keyClick(w.mapView(), Qt::Key_Space);
    w.runFor(30.0);  // longer than the scenario's stuck_after_s (20 s) and the dead-end clock (8 s)
    QVERIFY2(!w.latest()->ended, w.latest()->report.message.c_str());
    QVERIFY(w.latest()->emergency);
    const double x_held = w.latest()->pose.x, y_held = w.latest()->pose.y;
    auto* release = w.findChild<QToolButton*>("toolbar_release_emergency");
    QVERIFY(release->isEnabled());
    QTest::mouseClick(release, Qt::LeftButton);
    w.runFor(6.0);
    QVERIFY2(!w.latest()->ended, w.latest()->report.message.c_str());
    QVERIFY2(std::hypot(w.latest()->pose.x - x_held, w.latest()->pose.y - y_held) > 1.0,
             "released, the drive goes on");
    QVERIFY(!release->isEnabled());
  }

  void aGoalAfterTheEndDrivesOnFromWhereTheRobotStands() {
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kScenarios / "empty_room.yaml"));
    w.runFor(30.0);
    QVERIFY(w.latest()->ended);
    QVERIFY2(w.latest()->report.outcome == colav::sim::RunOutcome::kReached,
             w.latest()->report.message.c_str());
    const double t_end = w.latest()->t_s;
    const colav::core::Vec2 at_end = w.latest()->pose.position();
    // Play on an ended drive: the button does not stay pressed, the status says why.
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    w.sync();
    QVERIFY(!w.playAction()->isChecked());
    // A click on the map: a new goal, and the drive goes on from here, not from the start.
    colav::gui::MapView* map = w.mapView();
    const colav::core::Vec2 start = w.latest()->trail.front();
    const QPointF goal_world((at_end + start).x() / 2, (at_end + start).y() / 2);
    QTest::mouseClick(map, Qt::LeftButton, {}, map->toWidget(goal_world).toPoint());
    QTRY_VERIFY_WITH_TIMEOUT(w.playAction()->isChecked(), 2000);
    w.runFor(25.0);
    QVERIFY(w.latest()->ended);
    QVERIFY2(w.latest()->report.outcome == colav::sim::RunOutcome::kReached,
             w.latest()->report.message.c_str());
    QVERIFY(w.latest()->t_s > t_end);
    QVERIFY(
        (w.latest()->pose.position() - colav::core::Vec2(goal_world.x(), goal_world.y())).norm() <
        0.5);
    // Ctrl+Z: the goal before.
    QTest::keyClick(&w, Qt::Key_Z, Qt::ControlModifier);
    w.sync();
    QVERIFY((w.latest()->goal.position - colav::core::Vec2(goal_world.x(), goal_world.y())).norm() >
            0.5);
    // Reset after an end, then one press of Play plays (it does not only pause).
    w.runFor(30.0);
    QVERIFY(w.latest()->ended);
    w.resetDrive();
    QVERIFY(!w.playAction()->isChecked() && !w.latest()->ended);
    QTest::mouseClick(playButton(w), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(w.latest()->playing && w.latest()->t_s > 0.3, 3000);
    QVERIFY(w.playAction()->isChecked());
  }

  void assistedModeDrivesTheWayAHeldKeyPoints() {
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kScenarios / "doorway.yaml"));
    w.setMode(colav::sim::DriveMode::kAssisted);
    w.sync();
    const colav::core::Pose2 start = w.latest()->pose;
    QTest::keyPress(w.mapView(), Qt::Key_Up);  // held: the deadman, towards the door
    w.sync();
    w.runFor(3.5);
    QTest::keyRelease(w.mapView(), Qt::Key_Up);
    const double moved = (w.latest()->pose.position() - start.position()).norm();
    QVERIFY2(moved > 1.0, qPrintable(QString("moved %1 m in 3.5 s").arg(moved)));
  }

  void theWindowIsUsableAt1024By700() {
    MainWindow w(nullptr, false);
    QVERIFY(w.open({kScenarios / "office.yaml", {}, {}}).ok());
    w.show();
    const QSize least = w.minimumSizeHint().expandedTo(w.minimumSize());
    qInfo("minimum size %d x %d", least.width(), least.height());
    // A 1024 x 700 screen, less its panel and the window's title bar.
    QVERIFY2(least.width() <= 1024 && least.height() <= 640,
             qPrintable(QString("minimum %1 x %2").arg(least.width()).arg(least.height())));
    w.resize(1024, 640);
    // A window manager resizes when it will, and the layer list collapses once the layout
    // settled: the map's room, within a second.
    const auto roomy = [&w] {
      const QSize map = w.mapView()->size();
      return w.size() == QSize(1024, 640) && map.width() >= 360 && map.height() >= 280;
    };
    QTRY_VERIFY_WITH_TIMEOUT(roomy(), 2000);
    const QSize map = w.mapView()->size();
    qInfo("map at 1024 x 640: %d x %d", map.width(), map.height());
    QVERIFY(w.screenshot(scratch("studio_1024.png")).ok());
    // Maximised, the stick keeps to its size and the Robot panel shows its release.
    w.resize(1400, 860);
    QTRY_VERIFY_WITH_TIMEOUT(w.size() == QSize(1400, 860), 2000);
    QTest::qWait(100);
    auto* release = w.connectionPanel()->findChild<QPushButton*>("release_emergency");
    const QPoint bottom = release->mapTo(&w, QPoint(0, release->height()));
    QVERIFY2(
        release->isVisible() && bottom.y() <= w.height(),
        qPrintable(QString("release button ends at y %1 of %2").arg(bottom.y()).arg(w.height())));
  }

  void theFileDialogsOpenWhereTheFilesAre() {
    const fs::path dir = scratch("dialog_recordings");
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int i = 0; i < 3; ++i) {  // the newest is the one written last
      const fs::path f = dir / ("2026010" + std::to_string(i) + "-000000-r.mcap");
      std::ofstream(f) << "x";
      fs::last_write_time(f, fs::file_time_type::clock::now() - std::chrono::hours(10 - i));
    }
    qputenv("COLAV_RECORD_DIR", QByteArray::fromStdString(dir.string()));
    MainWindow w(nullptr, false);
    w.setRecording({});  // the dialog's folder is the default one; this drive adds nothing to it
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    w.show();
    const auto action = [&w](const QString& text) {
      for (QAction* a : w.findChildren<QAction*>()) {
        if (a->text() == text) return a;
      }
      return static_cast<QAction*>(nullptr);
    };
    QString folder, first;
    const auto inspect = [&folder, &first] {
      auto* d = qobject_cast<QFileDialog*>(QApplication::activeModalWidget());
      if (d == nullptr) return;
      folder = d->directory().absolutePath();
      first.clear();
      if (auto* tree = d->findChild<QTreeView*>()) {
        // The file model reads the folder on a thread of its own: wait for it (bounded).
        for (int i = 0; i < 300 && tree->model()->rowCount(tree->rootIndex()) == 0; ++i) {
          QTest::qWait(10);
        }
        QTest::qWait(50);  // sorted once loaded
        first = tree->model()->index(0, 0, tree->rootIndex()).data().toString();
      }
      d->reject();  // always: a modal dialog left open would hang the test
    };
    // The scenario dialog: in the folder of the scenario open now, the scenarios.
    QTimer::singleShot(300, inspect);
    action("Open…")->trigger();
    QCOMPARE(folder, QString::fromStdString(kScenarios.lexically_normal().string()));
    // The recordings: newest first.
    QTimer::singleShot(300, inspect);
    action("Open recording…")->trigger();
    QCOMPARE(folder, QString::fromStdString(dir.string()));
    QCOMPARE(first, QString("20260102-000000-r.mcap"));
    qputenv("COLAV_RECORD_DIR", QByteArray::fromStdString(scratch("recordings").string()));
  }

  void aClickSetsTheGoalAtThatWorldPointAndADragGivesItAHeading() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    colav::gui::MapView* map = w.mapView();
    map->setView({0.0, 0.0}, 50.0);
    const QPoint at = map->toWidget({2.0, 1.0}).toPoint();
    QTest::mouseClick(map, Qt::LeftButton, {}, at);
    w.sync();
    const auto& goal = w.latest()->goal;
    QVERIFY(std::abs(goal.position.x() - 2.0) < 1.0 / 50.0);
    QVERIFY(std::abs(goal.position.y() - 1.0) < 1.0 / 50.0);
    QVERIFY(!goal.yaw.has_value());

    // Press at (-1, -1), drag up (north on the map) and release: heading +pi/2.
    const QPoint press = map->toWidget({-1.0, -1.0}).toPoint();
    QTest::mousePress(map, Qt::LeftButton, {}, press);
    QTest::mouseMove(map, press + QPoint(0, -30));
    QTest::mouseRelease(map, Qt::LeftButton, {}, press + QPoint(0, -60));
    w.sync();
    const auto& headed = w.latest()->goal;
    QVERIFY(std::abs(headed.position.x() + 1.0) < 1.0 / 50.0);
    QVERIFY(headed.yaw.has_value());
    QVERIFY(std::abs(*headed.yaw - M_PI / 2) < 0.05);
  }

  void aScriptWritesItsReportScreenshotAndExports() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    const fs::path png = scratch("shot.png"), svg = scratch("map.svg"),
                   map_png = scratch("map.png"), json = scratch("report.json"),
                   script = scratch("script.txt");
    for (const auto& f : {png, svg, map_png, json}) fs::remove(f);
    std::ofstream(script) << "# a comment\nset l_sec 0.06\nrun 2.5\nview 4.5 0.8 100\n"
                          << "screenshot " << png.string() << "\nexport " << svg.string()
                          << "\nexport " << map_png.string() << "\nreport " << json.string()
                          << "\n";
    const colav::Status st = colav::gui::runScript(w, script);
    QVERIFY2(st.ok(), st.ok() ? "" : st.error().message.c_str());
    for (const auto& f : {png, svg, map_png, json}) {
      QVERIFY2(fs::exists(f) && fs::file_size(f) > 200, f.c_str());
    }
    QFile report(QString::fromStdString(json.string()));
    QVERIFY(report.open(QIODevice::ReadOnly));
    const QJsonObject r = QJsonDocument::fromJson(report.readAll()).object();
    QCOMPARE(r["scenario"].toString(), QString("doorway"));
    QVERIFY(std::abs(r["time_s"].toDouble() - 2.5) < 1e-6);
    QCOMPARE(w.latest()->params.l_sec_m, 0.06);
    std::string head(400, '\0');
    std::ifstream(svg).read(head.data(), static_cast<std::streamsize>(head.size()));
    QVERIFY(head.find("<svg") != std::string::npos);
  }

  void scriptsResetTheDriveToggleLayersAndExportACrop() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    const fs::path first = scratch("crop_first.png"), again = scratch("crop_again.png"),
                   script = scratch("crop.txt");
    for (const auto& f : {first, again}) fs::remove(f);
    // The same 1.2 s twice, the second time after a reset, must give the same picture.
    std::ofstream(script) << "layer ellipses off\nlayer legend off\nview 3 0 80\nrun 1.2\n"
                          << "export " << first.string() << " 300 200\nrun 1\nreset\nrun 1.2\n"
                          << "export " << again.string() << " 300 200\n";
    const colav::Status st = colav::gui::runScript(w, script);
    QVERIFY2(st.ok(), st.ok() ? "" : st.error().message.c_str());
    QVERIFY(!w.mapView()->layerVisible(colav::gui::Layer::kEllipses));
    QVERIFY(!w.mapView()->layerVisible(colav::gui::Layer::kLegend));
    QVERIFY(w.mapView()->layerVisible(colav::gui::Layer::kGrid));
    QVERIFY(std::abs(w.latest()->t_s - 1.2) < 1e-6);
    const QImage a(QString::fromStdString(first.string()));
    const QImage b(QString::fromStdString(again.string()));
    QCOMPARE(a.size(), QSize(300, 200));  // the crop's size, not the map view's
    QVERIFY(a == b);
    // The View menu follows a script's layer command.
    bool menu_follows = false;
    for (QAction* action : w.findChildren<QAction*>()) {
      if (action->isCheckable() && action->text() == "ellipse outlines") {
        menu_follows = !action->isChecked();
      }
    }
    QVERIFY(menu_follows);
    for (const char* bad : {"layer ellipses maybe\n", "layer nonsense on\n", "reset now\n",
                            "export x.png 300\n", "export x.png 3 200\n"}) {
      std::ofstream(script) << bad;
      const colav::Status wrong = colav::gui::runScript(w, script);
      QVERIFY2(!wrong.ok(), bad);
      QVERIFY2(wrong.error().message.find("crop.txt:1:") != std::string::npos, bad);
    }
  }

  void aBadScriptLineStopsTheScriptWithItsNumber() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    const fs::path script = scratch("bad.txt");
    std::ofstream(script) << "run 0.5\nfrobnicate 3\nrun 100\n";
    const colav::Status st = colav::gui::runScript(w, script);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message.find("bad.txt:2:") != std::string::npos,
             st.error().message.c_str());
    QVERIFY(st.error().message.find("frobnicate") != std::string::npos);
    QVERIFY(w.latest()->t_s < 1.0);  // line 3 never ran
    std::ofstream(script) << "set l_sec 0.9\n";
    const colav::Status range = colav::gui::runScript(w, script);
    QVERIFY(!range.ok());
    QVERIFY(range.error().message.find("[0, 0.5]") != std::string::npos);
  }

  void releasingTheDeadmanOrLosingFocusStopsTheRobotAtOnce() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    QVERIFY(showDrivingDirect(w));
    QTest::keyPress(w.mapView(), Qt::Key_Up);
    QVERIFY(w.teleop().deadman);
    w.runFor(1.0);
    QVERIFY2(w.latest()->velocity.v > 0.5, "the key drives");
    QVERIFY(w.latest()->command.v > 0.5);
    QTest::keyRelease(w.mapView(), Qt::Key_Up);
    w.sync();
    QVERIFY(w.latest()->command.isZero());  // before the next cycle, not after it
    w.runFor(0.1);
    QVERIFY(w.latest()->command.isZero());

    QTest::keyPress(w.mapView(), Qt::Key_Up);
    w.runFor(0.5);
    QVERIFY(w.latest()->command.v > 0.5);
    QEvent deactivate(QEvent::WindowDeactivate);
    QApplication::sendEvent(&w, &deactivate);
    w.sync();
    QVERIFY(!w.teleop().deadman);
    QVERIFY(w.latest()->command.isZero());
  }

  void aScreenSlowerThanTheDriveHoldsNoBacklogOfSnapshots() {
    // As fast as possible, the drive hands over a snapshot every 16 ms (each about 100 KB:
    // the grid, the ellipses, the last 20 s of samples). Here showing one takes the window
    // 50 ms (a loaded machine, a slow view): it shows the latest snapshot, and those it had no
    // time for are dropped, not queued.
    MainWindow w(nullptr, false);
    w.setRecording({}, 0);  // no recorder's buffers in the figures
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "dead_end.yaml", {}, {}}).ok());
    w.setMode(colav::sim::DriveMode::kDirect);  // the robot stands: 150 s of drive, never stuck
    bool fast = false;  // the speed box to "as fast as possible", as a person would
    for (auto* box : w.findChildren<QComboBox*>()) {
      const int i = box->findData(colav::gui::SimController::kAsFastAsPossible);
      if (i < 0 || !box->itemText(i).contains("fast")) continue;
      box->setCurrentIndex(i);
      fast = true;
    }
    QVERIFY(fast);
    int shown = 0;
    QObject::connect(&w, &MainWindow::snapshotShown, &w, [&shown] {
      ++shown;
      QThread::msleep(50);
    });
    w.play();
    const auto run = [](double seconds) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      while (std::chrono::steady_clock::now() < end) QApplication::processEvents();
    };
    run(1.0);  // the views' caches made, the plots' window filling
    QVERIFY(w.latest());
    // The heap in use swings by several MB from one moment to the next (a snapshot being made,
    // a report, a frame being drawn: +9 and -7 MB seen on a loaded machine). What a backlog
    // grows is what the heap never falls below: the least of half a second's samples.
    const auto floor_mb = [&run] {
      double least = heapInUse();
      for (int i = 0; i < 10; ++i) {
        run(0.05);
        least = std::min(least, heapInUse());
      }
      return least / 1e6;
    };
    const double before_mb = floor_mb(), t = w.latest()->t_s;
    const int shown_before = shown;
    run(4.0);
    const double grown_mb = floor_mb() - before_mb, driven_s = w.latest()->t_s - t;
    qInfo("in 4.5 s: %.1f s driven, %d snapshots shown, the heap's floor %+.1f MB", driven_s,
          shown - shown_before, grown_mb);
    // Hundreds of snapshots made (one every 16 ms), at most 80 shown (queued one by one, all
    // of them were kept until shown: 35 MB more here).
    QVERIFY2(driven_s > 20.0, "the drive ran slower than the test needs");
    QVERIFY2(grown_mb < 5.0, std::to_string(grown_mb).c_str());
    QVERIFY(!w.latest()->ended);
  }

  void thePlotsShowTheLastSecondsOfTheDrive() {
    MainWindow w(nullptr, false);
    QVERIFY(w.open({kScenarios / "long_hallway.yaml", {}, {}}).ok());
    w.runFor(5.0);
    // A sample a cycle (10 Hz) of the last 5 s, the first cycle's included.
    QVERIFY2(std::abs(w.plotsPanel()->samples() - 50) <= 1,
             std::to_string(w.plotsPanel()->samples()).c_str());
    w.runFor(25.0);
    QVERIFY(w.plotsPanel()->samples() <= 201);  // a 20 s window
  }

  void noModeLetsTheRobotHitAWallItIsSteeredAt() {
    // Held "up" (and "left" into the side wall) for long enough to reach the wall many times
    // over; the scenario's goal is beyond the hallway's end wall, so autonomy aims at it too.
    for (const char* mode : {"direct", "assisted", "autonomous"}) {
      MainWindow w(nullptr, false);
      w.show();
      QApplication::setActiveWindow(&w);
      QVERIFY(w.open({kScenarios / "long_hallway.yaml", {}, {}}).ok());
      QVERIFY(w.setParam("goal_tolerance", "0.3").ok());
      w.setGoal(35.0, 0.0, std::nullopt);  // behind the end wall at x = 31
      const fs::path script = scratch("wall.txt"), json = scratch("wall.json");
      std::ofstream(script) << "mode " << mode << "\npress up\nrun 40\npress left\nrun 5\n"
                            << "report " << json.string() << "\n";
      const colav::Status st = colav::gui::runScript(w, script);
      QVERIFY2(st.ok(), st.ok() ? "" : st.error().message.c_str());
      QVERIFY2(!w.latest()->report.collided, mode);
      QVERIFY2(w.latest()->report.min_clearance_m > 0.0, mode);
      double farthest = 0.0;
      for (const auto& p : w.latest()->trail) farthest = std::max(farthest, p.x());
      // A person's stick did drive it up to the end wall (autonomy may give up earlier: its goal
      // lies behind the wall, a dead end).
      if (std::string(mode) != "autonomous") QVERIFY2(farthest > 28.0, mode);
    }
  }

  void anotherRobotBackendDrivesBehindTheSameWindow() {
    MainWindow w(nullptr, false);
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "office.yaml", {}, {}}).ok());
    QVERIFY(!w.latest()->shapes.empty());  // the simulator knows its world
    w.setBackend([](const colav::sim::Scenario& s) {
      return std::make_unique<colav::test::OdometryOnlyRobot>(s);
    });
    QCOMPARE(QString::fromStdString(w.latest()->backend), QString("odometry robot"));
    w.runFor(3.0);
    const colav::gui::Snapshot& s = *w.latest();
    QVERIFY(s.shapes.empty());  // a robot's world is what its laser sees
    QVERIFY(!s.hits.empty());
    QVERIFY(std::abs(s.t_s - 3.0) < 0.11);  // the drive's clock, not the robot's
    QVERIFY(s.velocity.v > 0.2);             // it drives
    QVERIFY(std::isfinite(s.clearance_m) && s.clearance_m > 0.0);  // as the laser senses it
    QVERIFY(!s.report.ground_truth);
    const fs::path png = scratch("odometry.png");
    QVERIFY(w.exportMap(png).ok());
    QVERIFY(fs::file_size(png) > 1000);
    w.setBackend({});  // back to the simulator
    QCOMPARE(QString::fromStdString(w.latest()->backend), QString("simulator"));
    QVERIFY(!w.latest()->shapes.empty());
  }

  void aGamepadDrivesOnlyWhileItsDeadmanIsHeld() {
    MainWindow w(nullptr, false);  // independent of other tests' sessions
    QVERIFY(showDrivingDirect(w));
    // A virtual game controller, as SDL2 offers for tests.
    SDL_VirtualJoystickDesc desc;
    SDL_zero(desc);
    desc.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    desc.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    desc.naxes = SDL_CONTROLLER_AXIS_MAX;
    desc.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    desc.name = "colav test pad";
    const int index = SDL_JoystickAttachVirtualEx(&desc);
    QVERIFY2(index >= 0, SDL_GetError());
    SDL_Joystick* joy = SDL_JoystickOpen(index);
    QVERIFY(joy != nullptr);
    w.gamepad()->poll();
    QVERIFY(w.gamepad()->connected());
    SDL_JoystickSetVirtualAxis(joy, SDL_CONTROLLER_AXIS_LEFTY, -32767);  // stick fully ahead
    w.gamepad()->poll();
    w.runFor(0.5);
    QVERIFY2(w.latest()->velocity.v == 0.0, "no deadman, no motion");
    SDL_JoystickSetVirtualButton(joy, SDL_CONTROLLER_BUTTON_LEFTSHOULDER, 1);
    w.gamepad()->poll();
    QVERIFY(w.teleop().deadman);
    w.runFor(1.0);
    QVERIFY(w.latest()->velocity.v > 0.5);
    SDL_JoystickSetVirtualButton(joy, SDL_CONTROLLER_BUTTON_LEFTSHOULDER, 0);
    w.gamepad()->poll();
    w.sync();
    QVERIFY(w.latest()->command.isZero());
    SDL_JoystickClose(joy);
    SDL_JoystickDetachVirtual(index);
    w.gamepad()->poll();
    QVERIFY(!w.gamepad()->connected());
  }

  void theStudioDrivesAUdpRobotAndItsEmergencyStopHolds() {
    colav::test::BackgroundProgram robot(COLAV_ROBOT_EXE, {kHallway.string(), "--port", "0"});
    colav::gui::RobotAddress a;
    QVERIFY(readPort(robot, a));
    MainWindow w(nullptr, false);
    QVERIFY(showActive(w, kHallway, {1400, 900}));
    const colav::Status st = w.connectRobot(a);
    QVERIFY2(st.ok(), st.ok() ? "" : st.error().message.c_str());
    QVERIFY(QString::fromStdString(w.latest()->backend).startsWith("udp 127.0.0.1:"));
    // Real seconds, the robot's clock: a loaded machine, or a sanitizer's, delays the link's
    // first cycles, so the drive has up to 6 s to get going (2 s was enough on a quiet one).
    for (int i = 0; i < 12 && !(w.latest()->velocity.v > 0.5); ++i) w.runFor(0.5);
    QVERIFY2(w.latest()->velocity.v > 0.5, "the planner drives the robot down the hallway");
    colav::gui::ConnectionPanel* panel = w.connectionPanel();
    QTest::qWait(150);  // the panel's status refreshes on its own timer
    QVERIFY2(panel->statusText().contains("rtt") && panel->statusText().contains("in control"),
             qPrintable(panel->statusText()));
    QVERIFY(panel->warningText().contains("not authenticated"));

    QTest::keyClick(w.mapView(), Qt::Key_Space);  // the emergency stop, from anywhere
    w.runFor(1.5);  // braking from at most 2 m/s at 2 m/s^2 takes at most 1 s
    QCOMPARE(w.latest()->velocity.v, 0.0);
    QTest::qWait(150);
    QVERIFY2(panel->warningText().contains("EMERGENCY STOP latched"),
             qPrintable(panel->warningText()));
    QVERIFY(panel->robot()->status().emergency_latched);
    const double x_held = w.latest()->pose.x;
    w.runFor(1.0);
    QCOMPARE(w.latest()->pose.x, x_held);  // latched: the planner's commands are refused
    QTest::mouseClick(panel->findChild<QPushButton*>("release_emergency"), Qt::LeftButton);
    w.runFor(1.5);
    QVERIFY2(w.latest()->pose.x > x_held + 0.2, "released, the drive goes on");

    // The robot goes away: the link falls quiet, and the panel says so within about a second.
    QVERIFY(robot.stop() == 0);
    QTest::qWait(1400);
    QVERIFY2(panel->warningText().contains("link quiet"), qPrintable(panel->warningText()));
    w.disconnectRobot();
    QCOMPARE(QString::fromStdString(w.latest()->backend), QString("simulator"));
    QVERIFY(!panel->robot());
  }

  void connectingToNoRobotSaysSoAndKeepsTheSimulator() {
    MainWindow w(nullptr, false);
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    colav::gui::RobotAddress a;
    a.port = 9;  // discard: nobody answers
    const colav::Status st = w.connectRobot(a);
    QVERIFY(!st.ok());
    QVERIFY2(st.error().message.find("no heartbeat from robot 1") != std::string::npos,
             st.error().message.c_str());
    QCOMPARE(QString::fromStdString(w.latest()->backend), QString("simulator"));
    a.key_file = scratch("missing.key").string();
    QVERIFY(!w.connectRobot(a).ok());
  }

  void everyDriveIsRecordedAndTheFolderKeptWithinItsCap() {
    const fs::path dir = scratch("capped");
    fs::remove_all(dir);
    fs::create_directories(dir);
    // Three older recordings of 1 MB each; the cap leaves room for about two.
    for (int i = 0; i < 3; ++i) {
      const fs::path old = dir / ("2020010" + std::to_string(i) + "-000000-old.mcap");
      std::ofstream(old) << std::string(1000000, 'x');
      fs::last_write_time(old,
                          fs::file_time_type::clock::now() - std::chrono::hours(24 * (10 - i)));
    }
    MainWindow w(nullptr, false);
    w.setRecording(dir, 2500000);
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    const fs::path file = w.latest()->recording;
    QVERIFY(!file.empty() && file.parent_path() == dir);
    QVERIFY(!fs::exists(dir / "20200100-000000-old.mcap"));  // the oldest went first
    QVERIFY(fs::exists(dir / "20200102-000000-old.mcap"));
    w.runFor(3.0);
    const int cycles = w.latest()->report.cycles;
    QVERIFY(cycles >= 30);
    w.setRecording({});
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());  // ends the recorded drive
    QVERIFY(w.latest()->recording.empty());
    auto rec = colav::sim::readRecording(file);
    QVERIFY2(rec.ok(), rec.ok() ? "" : rec.error().message.c_str());
    QVERIFY(rec->complete);
    QCOMPARE(static_cast<int>(rec->cycles.size()), cycles);
    QCOMPARE(QString::fromStdString(rec->scenario_name), QString("empty_room"));
  }

  void aDriveThatNeverMovedLeavesNoRecording() {
    const fs::path dir = scratch("unmoved");
    fs::remove_all(dir);
    fs::create_directories(dir);
    MainWindow w(nullptr, false);
    w.setRecording(dir);
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    w.resetDrive();
    w.resetDrive();
    QVERIFY(w.open({kScenarios / "empty_room.yaml", {}, {}}).ok());
    w.runFor(2.0);  // this one moves
    w.resetDrive();
    w.setRecording({});
    w.resetDrive();
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir))
      files += e.path().extension() == ".mcap" ? 1 : 0;
    QCOMPARE(files, 1);
  }

  void aParameterChangedWhilePausedIsShownAtOnce() {
    MainWindow w(nullptr, false);
    w.resize(1200, 800);
    w.show();
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    w.runFor(2.0);
    const double t = w.latest()->t_s;
    const auto cells = [&w] {  // the ellipses' extent: they grow with l_sec
      double n = 0;
      for (const auto& e : w.latest()->diagnostics.ellipses) n += e.axes.across;
      return n;
    };
    const double before = cells();
    auto* l_sec = qobject_cast<QDoubleSpinBox*>(byName(w.paramPanel(), "l_sec"));
    typeInto(l_sec, "0.2", Qt::Key_Return);
    w.sync();
    QCOMPARE(w.latest()->t_s, t);  // no cycle ran: the same frame, planned again
    QVERIFY(w.latest()->preview);
    QCOMPARE(w.latest()->params.l_sec_m, 0.2);
    QVERIFY2(cells() > before,
             qPrintable(QString("ellipses' half widths %1 -> %2 m").arg(before).arg(cells())));
    w.runFor(0.2);
    QVERIFY(!w.latest()->preview);
    QCOMPARE(w.latest()->params.l_sec_m, 0.2);
  }

  void aRecordedDriveReplaysAndReplansWithOtherParameters() {
    const fs::path dir = scratch("replay");
    fs::remove_all(dir);
    MainWindow w(nullptr, false);
    w.resize(1400, 900);
    w.show();
    w.setRecording(dir);
    QVERIFY(w.open({kScenarios / "doorway.yaml", {}, {}}).ok());
    const fs::path file = w.latest()->recording;
    w.runFor(6.0);
    const int cycles = w.latest()->report.cycles;
    w.setRecording({});
    QVERIFY(w.openRecording(file).ok());
    QVERIFY(w.latest()->recorded.has_value());
    QCOMPARE(w.latest()->recorded->cycles, cycles);
    QVERIFY(QString::fromStdString(w.latest()->backend).startsWith("replay "));
    QVERIFY(w.latest()->recording.empty());  // a replay is not recorded again
    // With the recorded parameters the planner decides as it did, cycle by cycle.
    QVERIFY(w.latest()->recorded->marks.empty());
    for (const int k : {5, 20, cycles - 1}) {
      w.seek(k);
      const colav::gui::Snapshot& s = *w.latest();
      QCOMPARE(s.recorded->index, k);
      QCOMPARE(s.command.v, s.recorded->command.v);
      QCOMPARE(s.command.omega, s.recorded->command.omega);
      QCOMPARE(s.diagnostics.smoothed_path.size(), s.recorded->smoothed_path.size());
    }
    QVERIFY(w.timeline()->text().contains(QString("cycle %1 / %2").arg(cycles).arg(cycles)));
    // What if: another security distance; the timeline marks where the command changes most.
    QVERIFY(w.setParam("l_sec", "0.15").ok());
    w.seek(0);
    const std::vector<int> marks = w.latest()->recorded->marks;
    QVERIFY(!marks.empty());
    w.seek(marks.front());
    const colav::gui::Snapshot& s = *w.latest();
    QVERIFY(s.command.v != s.recorded->command.v || s.command.omega != s.recorded->command.omega);
    const fs::path png = scratch("replay.png");
    QVERIFY(w.exportMap(png).ok());
    QVERIFY(fs::file_size(png) > 1000);
    // Neither a recording nor a CARMEN log: a clear error naming the file and line.
    const fs::path junk = scratch("junk.mcap");
    std::ofstream(junk) << "junk";
    const colav::Status bad = w.openRecording(junk);
    QVERIFY(!bad.ok());
    QVERIFY2(bad.error().message.find("junk.mcap:1:") != std::string::npos,
             bad.error().message.c_str());
    QVERIFY(QString::fromStdString(w.latest()->backend).startsWith("replay "));  // as it was
  }

  void theProgramRunsOffscreenAndRejectsBadInput() {
    const fs::path png = scratch("cli.png"), json = scratch("cli.json");
    const auto run = colav::test::runProgram(
        COLAV_STUDIO_EXE,
        "--scenario " + colav::test::shellQuoted((kScenarios / "empty_room.yaml").string()) +
            " --run-for 3 --screenshot " + colav::test::shellQuoted(png.string()) + " --report " +
            colav::test::shellQuoted(json.string()) + " --quit",
        true);
    QCOMPARE(run.exit_code, 0);
    QVERIFY(fs::file_size(png) > 1000);
    QVERIFY(fs::file_size(json) > 50);
    const auto bad = colav::test::runProgram(COLAV_STUDIO_EXE, "--set l_sec=9 --quit", true);
    QCOMPARE(bad.exit_code, 2);
    QVERIFY2(bad.out.find("l_sec") != std::string::npos, bad.out.c_str());

    // Without any display: --help and --version answer; a window says why it cannot open.
    const std::string bare = "-u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM " +
                             colav::test::shellQuoted(COLAV_STUDIO_EXE);
    const auto help = colav::test::runProgram("env", bare + " --help", true);
    QCOMPARE(help.exit_code, 0);
    QVERIFY2(help.out.find("Script commands") != std::string::npos, help.out.c_str());
    const auto version = colav::test::runProgram("env", bare + " --version", true);
    QCOMPARE(version.exit_code, 0);
    QVERIFY2(version.out.rfind("colav-studio ", 0) == 0, version.out.c_str());
    const auto window = colav::test::runProgram("env", bare, true);
    QCOMPARE(window.exit_code, 2);
    QVERIFY2(window.out.find("no display") != std::string::npos, window.out.c_str());
  }
};

QTEST_MAIN(StudioTest)
#include "studio_test.moc"
