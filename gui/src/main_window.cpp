#include "main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QBuffer>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QScrollBar>
#include <QStatusBar>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QKeyEvent>
#include <QMimeData>
#include <QSettings>
#include <QTimer>
#include <QToolBar>
#include <QToolButton>
#include <QTreeView>

#include <QPainter>
#include <QSvgGenerator>

#include <algorithm>

#include "colav/io/params_file.hpp"
#include "colav/sim/output_file.hpp"
#include "colav/sim/report.hpp"
#include "colav/sim/replay_robot.hpp"
#include "colav/sim/resources.hpp"
#include "connection_panel.hpp"
#include "drive_status.hpp"
#include "thread_handover.hpp"
#include "timeline.hpp"
#include "gamepad.hpp"
#include "joystick_pad.hpp"
#include "layer_list.hpp"
#include "live_panel.hpp"
#include "param_panel.hpp"
#include "plots_panel.hpp"
#include "sim_controller.hpp"
#include "tune_view.hpp"

// The compiled-in resources (resources/colav.qrc) of this static library: named here, so the
// linker keeps them; Q_INIT_RESOURCE must be called outside any namespace.
static void initColavResources() { Q_INIT_RESOURCE(colav); }

namespace colav::gui {
namespace {

// The same border in both, so the latch does not change the tool bar's height.
const QString kStopStyle = QStringLiteral(
    "QToolButton { background: #c62828; color: white; font-weight: bold; padding: 4px 10px; "
    "border: 2px solid #c62828; }");
const QString kStopLatchedStyle = QStringLiteral(
    "QToolButton { background: #7f0000; color: #ffeb3b; font-weight: bold; padding: 4px 10px; "
    "border: 2px solid #ffeb3b; }");
// The layer list's width beside the map, open and collapsed to its title.
constexpr int kLayerListWidth = 230, kLayerListCollapsed = 76;

}  // namespace

MainWindow::MainWindow(QWidget* parent, bool remember) : QMainWindow(parent), remember_(remember) {
  setWindowTitle(tr("colav studio"));
  initColavResources();
  setWindowIcon(QIcon(QStringLiteral(":/colav/icons/io.github.colav.Studio.svg")));
  // The map, and beside it (never over it) the list of its layers.
  auto* centre = new QWidget(this);
  auto* centre_row = new QHBoxLayout(centre);
  centre_row->setContentsMargins(0, 0, 0, 0);
  centre_row->setSpacing(0);
  map_ = new MapView(centre);
  layers_ = new LayerList(centre);
  layers_->setAccessibleName(tr("Layers"));
  // A narrow window squeezes the list, which then collapses to its title (resizeEvent).
  connect(layers_, &LayerList::collapsedChanged, this, [this] { layers_auto_collapsed_ = false; });
  // In a scroll area, so a short window scrolls the list rather than growing for it.
  auto* layers_scroll = new QScrollArea(centre);
  layers_scroll->setWidget(layers_);
  layers_scroll->setWidgetResizable(true);
  layers_scroll->setFrameShape(QFrame::NoFrame);
  layers_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  layers_scroll->setMinimumWidth(kLayerListCollapsed);
  layers_scroll->setMaximumWidth(kLayerListWidth);
  layers_scroll_ = layers_scroll;
  layers_scroll->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Expanding);
  centre_row->addWidget(map_, 1);
  centre_row->addWidget(layers_scroll, 0);
  // Collapsed, the list gives its width back to the map.
  connect(layers_, &LayerList::collapsedChanged, layers_scroll, [layers_scroll](bool collapsed) {
    layers_scroll->setMaximumWidth(collapsed ? kLayerListCollapsed : kLayerListWidth);
  });
  setCentralWidget(centre);
  connect(layers_, &LayerList::layerToggled, this, &MainWindow::setLayerVisible);

  params_ = new ParamPanel;
  auto* dock = new QDockWidget(tr("Parameters"), this);
  dock->setObjectName("parameters");
  dock->setWidget(params_);  // it scrolls its rows itself, under its filter
  // As narrow as its rows allow, without a horizontal scroll bar.
  dock->setMinimumWidth(params_->rowsMinimumWidth());
  params_dock_ = dock;
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  status_ = new QLabel(this);
  status_->setAccessibleName(tr("Drive status"));
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  hover_ = new QLabel(this);
  hover_->setAccessibleName(tr("Map point"));
  // Passing notes (a refusal, a gamepad, an undone goal) beside the status, never over it.
  note_ = new QLabel(this);
  note_->setAccessibleName(tr("Note"));
  note_->setStyleSheet("color: #8a4b00;");
  note_timer_ = new QTimer(this);
  note_timer_->setSingleShot(true);
  connect(note_timer_, &QTimer::timeout, note_, &QLabel::clear);
  statusBar()->addPermanentWidget(status_, 3);
  statusBar()->addPermanentWidget(note_, 2);
  statusBar()->addPermanentWidget(hover_);

  controller_ = new SimController;
  controller_->setRecording(sim::defaultRecordingFolder(), SimController::kDefaultRecordingCap);
  controller_->moveToThread(&sim_thread_);
  connect(&sim_thread_, &QThread::finished, controller_, &QObject::deleteLater);
  sim_thread_.start();
  // Called on the controller's thread, which never waits for the screen.
  connect(controller_, &SimController::snapshotReady, this, &MainWindow::offerSnapshot,
          Qt::DirectConnection);
  connect(controller_, &SimController::problem, this,
          [this](const QString& m) { showNote(m, 8000); });
  connect(params_, &ParamPanel::paramsChanged, this, [this](const core::Params& p) {
    onController([c = controller_, p] { c->setParams(p); });
  });
  connect(params_, &ParamPanel::problem, this,
          [this](const QString& m) { showNote(m, 8000); });
  connect(map_, &MapView::goalChosen, this,
          [this](QPointF w, std::optional<double> yaw) { setGoal(w.x(), w.y(), yaw); });
  map_->setAccessibleName(tr("Map"));
  connect(map_, &MapView::hovered, hover_, &QLabel::setText);
  plots_ = new PlotsPanel;
  auto* plots_dock = new QDockWidget(tr("Plots"), this);
  plots_dock->setObjectName("plots");
  plots_dock->setWidget(plots_);
  plots_dock_ = plots_dock;
  addDockWidget(Qt::BottomDockWidgetArea, plots_dock);
  resizeDocks({plots_dock}, {260}, Qt::Vertical);
  auto* pad = new JoystickPad;
  auto* pad_dock = new QDockWidget(tr("Drive"), this);
  pad_dock->setObjectName("drive");
  pad_dock->setWidget(pad);
  pad_dock_ = pad_dock;
  addDockWidget(Qt::RightDockWidgetArea, pad_dock);
  connect(pad, &JoystickPad::inputChanged, this, &MainWindow::sendTeleop);
  connection_ = new ConnectionPanel;
  auto* robot_dock = new QDockWidget(tr("Robot"), this);
  robot_dock->setObjectName("robot");
  auto* robot_scroll = new QScrollArea;
  robot_scroll->setWidget(connection_);
  robot_scroll->setWidgetResizable(true);  // its fields keep their height; a small dock scrolls
  robot_scroll->setMinimumWidth(std::min(connection_->sizeHint().width() + 24, 220));
  robot_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  robot_dock->setWidget(robot_scroll);
  robot_dock_ = robot_dock;
  addDockWidget(Qt::RightDockWidgetArea, robot_dock);
  connect(connection_, &ConnectionPanel::connectRequested, this, [this](const RobotAddress& a) {
    if (remember_) {
      QSettings settings;
      settings.setValue("robot/host", QString::fromStdString(a.host));
      settings.setValue("robot/port", a.port);
      settings.setValue("robot/id", a.robot_id);
      settings.setValue("robot/key", QString::fromStdString(a.key_file));
    }
    onController([c = controller_, a] { c->connectRobot(a); });
  });
  connect(connection_, &ConnectionPanel::disconnectRequested, this, &MainWindow::disconnectRobot);
  connect(connection_, &ConnectionPanel::emergencyStopRequested, this, &MainWindow::emergencyStop);
  connect(connection_, &ConnectionPanel::releaseRequested, this, &MainWindow::releaseEmergency);
  connect(controller_, &SimController::robotConnected, this,
          [this](const LinkRobotPtr& robot, const QString& message) {
            connection_->setRobot(robot, message);
            if (!robot && message != tr("simulator")) showNote(message, 15000);
          });
  if (remember_) {
    QSettings settings;
    RobotAddress a;
    a.host = settings.value("robot/host", "127.0.0.1").toString().toStdString();
    a.port = settings.value("robot/port", 5600).toInt();
    a.robot_id = settings.value("robot/id", 1).toUInt();
    a.key_file = settings.value("robot/key").toString().toStdString();
    connection_->setAddress(a);
  }
  timeline_ = new Timeline;
  timeline_dock_ = new QDockWidget(tr("Replay"), this);
  timeline_dock_->setObjectName("replay");
  timeline_dock_->setWidget(timeline_);
  addDockWidget(Qt::TopDockWidgetArea, timeline_dock_);  // the whole width, under the tool bar
  timeline_dock_->hide();
  connect(timeline_, &Timeline::seekRequested, this, &MainWindow::seek);
  // A tune's evaluations, beside the plots once a tune is opened.
  tune_view_ = new TuneView;
  tune_dock_ = new QDockWidget(tr("Tune"), this);
  tune_dock_->setObjectName("tune");
  tune_dock_->setWidget(tune_view_);
  addDockWidget(Qt::BottomDockWidgetArea, tune_dock_);
  tabifyDockWidget(plots_dock_, tune_dock_);
  tune_dock_->hide();
  // The live view: the toggle (also in the File menu), its port and the note.
  live_action_ = new QAction(tr("Serve live view"), this);
  live_action_->setCheckable(true);
  live_action_->setToolTip(tr("Serve the drive live over the Foxglove WebSocket protocol on "
                              "127.0.0.1 (no authentication)"));
  connect(live_action_, &QAction::toggled, this, [this](bool on) {
    if (on && live_port_ == 0) {
      if (Status st = startLive(live_panel_->port()); !st)
        showNote(QString::fromStdString(st.error().message), 10000);
    } else if (!on && live_port_ != 0) {
      stopLive();
    }
  });
  live_panel_ = new LivePanel(live_action_);
  live_dock_ = new QDockWidget(tr("Live view"), this);
  live_dock_->setObjectName("live");
  auto* live_scroll = new QScrollArea;
  live_scroll->setWidget(live_panel_);
  live_scroll->setWidgetResizable(true);
  live_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  live_dock_->setWidget(live_scroll);
  addDockWidget(Qt::RightDockWidgetArea, live_dock_);
  tabifyDockWidget(robot_dock_, live_dock_);
  robot_dock_->raise();
  connect(controller_, &SimController::liveChanged, this, &MainWindow::showLive);
  connect(controller_, &SimController::modeTaken, this, [this](sim::DriveMode mode) {
    const QSignalBlocker block(mode_);
    mode_->setCurrentIndex(mode_->findData(static_cast<int>(mode)));
    showNote(tr("a live-view client drives (direct mode, capped by the planner's checks)"), 8000);
  });
  gamepad_ = new Gamepad(this);
  connect(gamepad_, &Gamepad::inputChanged, this, [this](const sim::TeleopInput& in) {
    // Only the window in focus drives: a pad in the hand of someone looking elsewhere does not.
    if (latest_ && latest_->mode != sim::DriveMode::kAutonomous && isActiveWindow()) sendTeleop(in);
  });
  connect(gamepad_, &Gamepad::connectedChanged, this, [this](bool on, const QString& name) {
    showNote(on ? tr("gamepad: %1 (hold the left shoulder button to drive)").arg(name)
                                : tr("gamepad disconnected"),
                             8000);
  });
  if (QString why; !gamepad_->start(&why)) {
    showNote(tr("no gamepad support: %1").arg(why), 8000);
  }
  buildActions();
  // Drive keys anywhere in the window; losing focus stops the robot.
  qApp->installEventFilter(this);
  setAcceptDrops(true);
  resize(1400, 860);  // within a 1440 x 900 screen with its panel and the title bar
  fitDocks();
  if (remember_) restoreSettings();
}

void MainWindow::showNote(const QString& text, int ms) {
  note_->setText(text);
  note_->setToolTip(text);
  note_->setAccessibleDescription(text);
  note_timer_->start(ms);
}

void MainWindow::fitDocks() {
  fitted_size_ = size();
  // The map keeps at least about half the window: the docks share the rest, within their sizes.
  const int w = width(), h = height();
  const int side = std::clamp(w * 27 / 100, params_dock_->minimumWidth(), 420);
  const int right = std::clamp(w * 20 / 100, 210, 300);
  const int plots = std::clamp(h * 27 / 100, 150, 280);
  resizeDocks({params_dock_, robot_dock_}, {side, right}, Qt::Horizontal);
  resizeDocks({plots_dock_}, {plots}, Qt::Vertical);
  // The stick keeps to a small square; the Robot panel below it takes the rest.
  const int pad = std::clamp((h - plots) * 25 / 100, 120, 200);
  resizeDocks({pad_dock_, robot_dock_}, {pad, std::max(200, h - plots - pad)}, Qt::Vertical);
}

void MainWindow::resizeEvent(QResizeEvent* event) {
  QMainWindow::resizeEvent(event);
  // Only when the map is squeezed: a person's own dock sizes stand otherwise.
  // After a large change (a small window maximised), the docks are sized afresh too.
  const bool large = std::abs(width() - fitted_size_.width()) > fitted_size_.width() / 5 ||
                     std::abs(height() - fitted_size_.height()) > fitted_size_.height() / 5;
  if (large || map_->width() < width() * 45 / 100 || map_->height() < height() * 45 / 100) {
    fitDocks();
  }
  // Once the layout has settled: the layer list collapses when there is no room for it, and
  // opens again when there is.
  QTimer::singleShot(0, this, &MainWindow::fitLayerList);
}

void MainWindow::fitLayerList() {
  constexpr int kLeastMap = 470;
  const int room = map_->width() + layers_scroll_->width();
  if (!layers_->collapsed() && room < kLeastMap + kLayerListWidth) {
    layers_->setCollapsed(true);
    layers_auto_collapsed_ = true;
  } else if (layers_auto_collapsed_ && layers_->collapsed() &&
             room >= kLeastMap + kLayerListWidth + 40) {
    layers_->setCollapsed(false);  // its collapsedChanged clears layers_auto_collapsed_
  }
}

void MainWindow::restoreSettings() {
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
  rebuildRecentMenu();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!remember_) {
    QMainWindow::closeEvent(event);
    return;
  }
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  // The parameters the person tuned come back next time, over the scenario's.
  settings.setValue("params/last", QString::fromStdString(io::dumpParams(params_->params())));
  settings.setValue("params/changed", [this] {
    QStringList names;
    for (const auto& n : params_->changedNames()) names << QString::fromStdString(n);
    return names;
  }());
  QMainWindow::closeEvent(event);
}

void MainWindow::rememberRecent(const std::filesystem::path& scenario) {
  QSettings settings;
  QStringList files = settings.value("recent/scenarios").toStringList();
  const QString f = QString::fromStdString(std::filesystem::absolute(scenario).string());
  files.removeAll(f);
  files.prepend(f);
  while (files.size() > 8) files.removeLast();
  settings.setValue("recent/scenarios", files);
  rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
  if (recent_ == nullptr) return;
  recent_->clear();
  const QStringList files = QSettings().value("recent/scenarios").toStringList();
  for (const QString& f : files) {
    recent_->addAction(f, this, [this, f] {
      if (Status st = open({f.toStdString(), {}, {}}); !st) {
        QMessageBox::warning(this, tr("Cannot open the scenario"),
                             QString::fromStdString(st.error().message));
      }
    });
  }
  recent_->setEnabled(!files.isEmpty());
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  for (const QUrl& url : event->mimeData()->urls()) {
    const std::string file = url.toLocalFile().toStdString();
    if (file.empty()) continue;
    // A recording (or a CARMEN log) replays; a scenario opens; a parameter file (no 'version:'
    // key) loads over the parameters.
    const std::string ext = std::filesystem::path(file).extension().string();
    if (ext == ".mcap" || ext == ".log" || ext == ".gz") {
      if (Status st = openRecording(file); !st) {
        QMessageBox::warning(this, tr("Cannot replay"), QString::fromStdString(st.error().message));
      }
      break;
    }
    Status st = open({file, {}, {}});
    if (!st) {
      Status as_params = loadParamsFile(file);
      if (!as_params) {
        QMessageBox::warning(this, tr("Cannot open the file"),
                             QString::fromStdString(st.error().message + "\n" +
                                                    as_params.error().message));
      }
    }
    break;
  }
}

MainWindow::~MainWindow() {
  qApp->removeEventFilter(this);
  sim_thread_.quit();
  sim_thread_.wait();
}

// Every call to the controller's thread goes through these two, carried with the annotations that
// let ThreadSanitizer see Qt's ordering of the handover (thread_handover.hpp).
template <class F>
void MainWindow::onController(F&& f) {
  QMetaObject::invokeMethod(controller_,
                            handover::Carried<std::decay_t<F>>(controller_, std::forward<F>(f)),
                            Qt::QueuedConnection);
}

template <class F>
void MainWindow::onControllerAndWait(F&& f) {
  QMetaObject::invokeMethod(controller_,
                            handover::Carried<std::decay_t<F>>(controller_, std::forward<F>(f)),
                            Qt::BlockingQueuedConnection);
}

void MainWindow::buildActions() {
  QToolBar* bar = addToolBar(tr("Run"));
  bar->setObjectName("run");
  QAction* open = bar->addAction(tr("Open…"), this, &MainWindow::openDialog);
  open->setShortcut(QKeySequence::Open);
  play_ = bar->addAction(tr("Play"));
  play_->setCheckable(true);
  play_->setShortcut(Qt::Key_P);
  play_->setToolTip(tr("Play or pause the drive (P)"));
  // Its text says what a press does (Play, Pause); its name stays, for assistive tools.
  if (QWidget* w = bar->widgetForAction(play_)) {
    w->setAccessibleName(tr("Play"));
    // As wide for Pause as for Play: the buttons after it do not move under the pointer.
    w->setMinimumWidth(w->fontMetrics().horizontalAdvance(tr("Pause")) + 24);
  }
  connect(play_, &QAction::toggled, this, [this](bool on) {
    if (on) onController([c = controller_] { c->play(); });
    else onController([c = controller_] { c->pause(); });
  });
  connect(controller_, &SimController::playingChanged, play_, [this](bool playing) {
    const QSignalBlocker block(play_);
    play_->setChecked(playing);
    play_->setText(playing ? tr("Pause") : tr("Play"));
  });
  QAction* step =
      bar->addAction(tr("Step"), this, [this] { onController([c = controller_] { c->step(); }); });
  step->setShortcut(Qt::Key_N);
  step->setToolTip(tr("One planner cycle, then paused (N)"));
  // Not a bare letter beside WASD: a slip of the hand must not throw a drive away.
  QAction* reset = bar->addAction(tr("Reset"), this, [this] {
    if (latest_ && latest_->playing && !latest_->ended) {
      const auto answer = QMessageBox::question(
          this, tr("Reset the drive?"),
          tr("The drive is running. Start it again from the scenario's start?"),
          QMessageBox::Reset | QMessageBox::Cancel, QMessageBox::Cancel);
      if (answer != QMessageBox::Reset) return;
    }
    onController([c = controller_] { c->reset(); });
    map_->setFocus();  // the keys drive again, not a tool bar box
  });
  reset->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  reset->setToolTip(tr("The drive again from the scenario's start (Ctrl+R)"));
  speed_ = new QComboBox(this);
  speed_->addItem("1x", 1.0);
  speed_->addItem("2x", 2.0);
  speed_->addItem("5x", 5.0);
  speed_->addItem(tr("as fast as possible"), SimController::kAsFastAsPossible);
  speed_->setToolTip(tr("Simulated time per real time"));
  speed_->setFocusPolicy(Qt::ClickFocus);  // never the arrow keys' after a dialog or a reset
  connect(speed_, &QComboBox::currentIndexChanged, this, [this](int i) {
    const double f = speed_->itemData(i).toDouble();
    onController([c = controller_, f] { c->setSpeed(f); });
  });
  bar->addWidget(speed_);
  QAction* fit = bar->addAction(tr("Fit"), map_, &MapView::fitToWorld);
  fit->setShortcut(Qt::Key_F);
  fit->setToolTip(tr("Fit the world into the map (F)"));
  follow_ = bar->addAction(tr("Follow"));
  follow_->setCheckable(true);
  follow_->setToolTip(tr("Keep the robot in the middle of the map (a pan ends it)"));
  connect(follow_, &QAction::toggled, map_, &MapView::setFollow);
  connect(map_, &MapView::followChanged, follow_, [this](bool on) {
    const QSignalBlocker block(follow_);
    follow_->setChecked(on);
  });
  mode_ = new QComboBox(this);
  mode_->addItem(tr("autonomous"), static_cast<int>(sim::DriveMode::kAutonomous));
  mode_->addItem(tr("assisted"), static_cast<int>(sim::DriveMode::kAssisted));
  mode_->addItem(tr("direct"), static_cast<int>(sim::DriveMode::kDirect));
  mode_->setFocusPolicy(Qt::ClickFocus);
  mode_->setToolTip(tr("Who drives: the planner to the goal; you give the direction and the "
                       "planner the way; or you drive. The planner's checks cap every mode. Drive "
                       "with the arrow keys or WASD (held keys are the deadman) or the stick."));
  connect(mode_, &QComboBox::currentIndexChanged, this, [this](int i) {
    setMode(static_cast<sim::DriveMode>(mode_->itemData(i).toInt()));
  });
  bar->addWidget(mode_);
  bar->addSeparator();
  // Always in sight, whatever the docks show; the space bar does the same.
  auto* stop = new QToolButton(this);
  stop->setObjectName("toolbar_emergency_stop");
  stop->setAccessibleName(tr("Emergency stop"));
  stop->setText(tr("EMERGENCY STOP (space)"));
  stop->setMinimumWidth(
      std::max(stop->fontMetrics().horizontalAdvance(tr("EMERGENCY STOP latched")),
               stop->fontMetrics().horizontalAdvance(tr("EMERGENCY STOP (space)"))) +
      40);
  stop->setStyleSheet(kStopStyle);
  connect(stop, &QToolButton::clicked, this, &MainWindow::emergencyStop);
  bar->addWidget(stop);
  stop_button_ = stop;
  // The release is here too: nothing needed may hide in a closed dock.
  auto* release = new QToolButton(this);
  release->setObjectName("toolbar_release_emergency");
  release->setAccessibleName(tr("Release emergency stop"));
  release->setText(tr("Release"));
  release->setToolTip(tr("Release the emergency stop: the drive goes on"));
  release->setEnabled(false);
  connect(release, &QToolButton::clicked, this, &MainWindow::releaseEmergency);
  bar->addWidget(release);
  release_button_ = release;

  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(open);
  file->addAction(tr("Open recording…"), this, [this] {
    // The newest first: the drive just made is the one most often replayed.
    QFileDialog dialog(this, tr("Replay a recorded drive"),
                       QString::fromStdString(sim::defaultRecordingFolder().string()),
                       tr("Recordings and CARMEN logs (*.mcap *.log *.gz);;All files (*)"));
    dialog.setOption(QFileDialog::DontUseNativeDialog);
    dialog.setFileMode(QFileDialog::ExistingFile);
    dialog.setViewMode(QFileDialog::Detail);
    if (auto* tree = dialog.findChild<QTreeView*>()) {
      tree->setSortingEnabled(true);
      tree->sortByColumn(3, Qt::DescendingOrder);  // the file model's column 3: date modified
    }
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty()) return;
    const QString name = dialog.selectedFiles().front();
    if (Status st = openRecording(name.toStdString()); !st) {
      QMessageBox::warning(this, tr("Cannot replay"), QString::fromStdString(st.error().message));
    }
  });
  QAction* open_tune = file->addAction(tr("Open tune…"), this, &MainWindow::openTuneDialog);
  open_tune->setToolTip(tr("Open the output folder of colav-sim tune: load its best parameters "
                           "and plot its evaluations"));
  recent_ = file->addMenu(tr("Open recent"));
  file->addSeparator();
  file->addAction(tr("Load parameters…"), this, [this] {
    const QString name = QFileDialog::getOpenFileName(this, tr("Load a parameter file"), QString(),
                                                      tr("Parameter files (*.yaml *.yml)"));
    if (name.isEmpty()) return;
    if (Status st = loadParamsFile(name.toStdString()); !st) {
      QMessageBox::warning(this, tr("Load parameters"), QString::fromStdString(st.error().message));
    }
  });
  file->addAction(tr("Save parameters…"), this, [this] {
    const QString name = QFileDialog::getSaveFileName(this, tr("Save the parameters"),
                                                      "params.yaml", tr("YAML (*.yaml)"));
    if (name.isEmpty()) return;
    if (Status st = saveParamsFile(name.toStdString()); !st) {
      QMessageBox::warning(this, tr("Save parameters"), QString::fromStdString(st.error().message));
    }
  });
  file->addSeparator();
  file->addAction(tr("Export the map…"), this, [this] {
    const QString name = QFileDialog::getSaveFileName(this, tr("Export the map view"), "map.svg",
                                                      tr("SVG (*.svg);;PNG (*.png)"));
    if (name.isEmpty()) return;
    if (Status st = exportMap(name.toStdString()); !st) {
      QMessageBox::warning(this, tr("Export"), QString::fromStdString(st.error().message));
    }
  });
  file->addSeparator();
  file->addAction(live_action_);
  file->addSeparator();
  file->addAction(tr("Quit"), QKeySequence::Quit, this, &QWidget::close);
  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  undo_goal_ = edit->addAction(tr("Undo goal"), this, &MainWindow::undoGoal);
  undo_goal_->setShortcut(QKeySequence::Undo);
  undo_goal_->setEnabled(false);
  QMenu* view = menuBar()->addMenu(tr("&View"));
  // Every panel, so a closed one comes back.
  for (QDockWidget* d : {params_dock_, plots_dock_, pad_dock_, robot_dock_, live_dock_,
                         timeline_dock_, tune_dock_}) {
    view->addAction(d->toggleViewAction());
  }
  view->addAction(bar->toggleViewAction());
  QAction* list = view->addAction(tr("Layer list"));
  list->setCheckable(true);
  list->setChecked(!layers_->collapsed());
  connect(list, &QAction::toggled, layers_, [this](bool on) { layers_->setCollapsed(!on); });
  connect(layers_, &LayerList::collapsedChanged, list, [list](bool collapsed) {
    const QSignalBlocker block(list);
    list->setChecked(!collapsed);
  });
  view->addAction(follow_);
  view->addSeparator();
  for (const LayerInfo& info : layerInfos()) {
    QAction* a = view->addAction(QString::fromUtf8(info.name));
    a->setCheckable(true);
    a->setChecked(map_->layerVisible(info.layer));
    connect(a, &QAction::toggled, map_, [this, l = info.layer](bool on) {
      map_->setLayerVisible(l, on);
      layers_->setLayerChecked(l, on);
    });
    layer_actions_[info.layer] = a;
  }
}

void MainWindow::openDialog() {
  // In the scenarios' folder, or beside the scenario open now.
  QString dir = QString::fromStdString(sim::resourceFile("scenarios").string());
  if (!scenario_.file.empty() && scenario_.file.has_parent_path()) {
    dir = QString::fromStdString(scenario_.file.parent_path().string());
  }
  const QString file = QFileDialog::getOpenFileName(this, tr("Open a scenario"), dir,
                                                    tr("Scenarios (*.yaml *.yml)"));
  if (file.isEmpty()) return;
  if (Status st = open({file.toStdString(), {}, {}}); !st) {
    QMessageBox::warning(this, tr("Cannot open the scenario"),
                         QString::fromStdString(st.error().message));
  }
}

Status MainWindow::open(const OpenRequest& request) {
  auto loaded = sim::loadScenario(request.scenario);
  if (!loaded) return loaded.error();
  sim::Scenario scenario = std::move(loaded.value());
  auto resolved = io::applyParamOverrides(scenario.params, request.params_file, request.sets);
  if (!resolved) return resolved.error();
  core::Params params = resolved.value();
  if (Status st = sim::checkParamsAgainstRobot(params, scenario.robot); !st) return st;
  if (Status st = core::validate(params); !st) return st;
  // Parameters tuned in an earlier session come back (those the person changed), unless this
  // opening names its own.
  QStringList tuned;  // values kept from an earlier session that differ from the scenario's
  if (remember_ && request.params_file.empty() && request.sets.empty()) {
    QSettings settings;
    const QStringList changed = settings.value("params/changed").toStringList();
    auto last = io::parseParams(settings.value("params/last").toString().toStdString(),
                                "the last session's parameters");
    if (last && !changed.isEmpty()) {
      tuned.clear();
      core::Params merged = params;
      for (const QString& name : changed) {
        const core::ParamSpec* spec = core::findParam(name.toStdString());
        if (spec == nullptr) continue;
        core::Params trial = merged;
        if (core::setParamFromString(trial, spec->name, core::formatParam(last.value(), *spec)) &&
            sim::checkParamsAgainstRobot(trial, scenario.robot) && core::validate(trial)) {
          merged = trial;
          if (!(core::formatParam(merged, *spec) == core::formatParam(params, *spec))) {
            tuned << QString::fromUtf8(spec->name.data(), static_cast<int>(spec->name.size()));
          }
        }
      }
      params = merged;
    }
  }
  scenario_ = scenario;
  params_->setParams(params, scenario.params);
  params_->announceTuned(tuned);  // said, not carried silently: keep them or reset
  clearGoalHistory();
  if (remember_) rememberRecent(request.scenario);
  setWindowTitle(tr("colav studio — %1").arg(QString::fromStdString(scenario.name)));
  onControllerAndWait([c = controller_, scenario, params] { c->load(scenario, params); });
  sync();
  map_->fitToWorld();
  return {};
}

void MainWindow::runFor(double seconds) {
  onControllerAndWait([c = controller_, seconds] { c->runFor(seconds); });
  sync();
}

void MainWindow::resetDrive() {
  onControllerAndWait([c = controller_] { c->reset(); });
  sync();
}

void MainWindow::setGoal(double x, double y, std::optional<double> yaw) {
  sim::GoalSpec goal = scenario_.goal;
  goal.position = {x, y};
  goal.yaw = yaw;
  // The goal in force before this one, for Ctrl+Z.
  goal_history_.push_back(latest_ ? latest_->goal : scenario_.goal);
  if (undo_goal_ != nullptr) undo_goal_->setEnabled(true);
  onController([c = controller_, goal] { c->setGoal(goal); });
}

void MainWindow::undoGoal() {
  if (goal_history_.empty()) return;
  const sim::GoalSpec goal = goal_history_.back();
  goal_history_.pop_back();
  if (undo_goal_ != nullptr) undo_goal_->setEnabled(!goal_history_.empty());
  onController([c = controller_, goal] { c->setGoal(goal); });
  showNote(tr("goal undone: back to (%1, %2)")
               .arg(goal.position.x(), 0, 'f', 2)
               .arg(goal.position.y(), 0, 'f', 2),
           5000);
}

void MainWindow::clearGoalHistory() {
  goal_history_.clear();
  if (undo_goal_ != nullptr) undo_goal_->setEnabled(false);
}

Status MainWindow::setParam(const std::string& name, const std::string& value) {
  core::Params p = params_->params();
  if (Status st = core::setParamFromString(p, name, value); !st) return st;
  if (Status st = core::validate(p); !st) return st;
  if (Status st = sim::checkParamsAgainstRobot(p, scenario_.robot); !st) return st;
  params_->setParams(p, params_->baseline());
  onControllerAndWait([c = controller_, p] { c->setParams(p); });
  return {};
}

void MainWindow::setMode(sim::DriveMode mode) {
  if (mode_ != nullptr) {
    const QSignalBlocker block(mode_);
    mode_->setCurrentIndex(mode_->findData(static_cast<int>(mode)));
  }
  held_keys_.clear();
  teleop_ = {};
  onController([c = controller_, mode] { c->setMode(mode); });
}

void MainWindow::sendTeleop(const sim::TeleopInput& input) {
  teleop_ = input;
  onController([c = controller_, input] { c->setTeleop(input); });
}

void MainWindow::driveKey(int key, bool held) {
  if (held) held_keys_.insert(key);
  else held_keys_.erase(key);
  keysChanged();
}

void MainWindow::keysChanged() {
  const auto held = [this](std::initializer_list<int> keys) {
    for (int k : keys) {
      if (held_keys_.count(k) != 0) return 1.0;
    }
    return 0.0;
  };
  // Keys drive at half the stick's reach: a tap is a nudge, not a dash.
  constexpr double kKeyForward = 0.5, kKeyTurn = 0.6;
  sim::TeleopInput in;
  in.forward = kKeyForward * (held({Qt::Key_Up, Qt::Key_W}) - held({Qt::Key_Down, Qt::Key_S}));
  in.left = kKeyTurn * (held({Qt::Key_Left, Qt::Key_A}) - held({Qt::Key_Right, Qt::Key_D}));
  in.deadman = !held_keys_.empty();
  sendTeleop(in);
}

bool MainWindow::eventFilter(QObject* watched, QEvent* event) {
  static const std::set<int> kDriveKeys = {Qt::Key_Up,   Qt::Key_Down, Qt::Key_Left,
                                           Qt::Key_Right, Qt::Key_W,    Qt::Key_A,
                                           Qt::Key_S,     Qt::Key_D};
  // A signal of the controller's delivered here (thread_handover.hpp).
  if (handover::isQueuedCall(event)) handover::acquire(controller_);
  const QEvent::Type type = event->type();
  if (type == QEvent::KeyPress && isActiveWindow() &&
      static_cast<QKeyEvent*>(event)->key() == Qt::Key_Space) {
    // The emergency stop wins over anything a space would do elsewhere in the window.
    if (!static_cast<QKeyEvent*>(event)->isAutoRepeat()) emergencyStop();
    return true;
  }
  if ((type == QEvent::KeyPress || type == QEvent::KeyRelease) && isActiveWindow() &&
      latest_ && latest_->mode != sim::DriveMode::kAutonomous) {
    auto* key = static_cast<QKeyEvent*>(event);
    if (kDriveKeys.count(key->key()) != 0) {
      if (!key->isAutoRepeat()) {
        if (type == QEvent::KeyPress) held_keys_.insert(key->key());
        else held_keys_.erase(key->key());
        keysChanged();
      }
      return true;  // the map's and the panel's own arrow-key uses give way while driving
    }
  }
  if ((type == QEvent::WindowDeactivate && watched == this) ||
      type == QEvent::ApplicationDeactivate) {
    // Losing focus lets go of everything at once.
    if (!held_keys_.empty() || teleop_.deadman) {
      held_keys_.clear();
      sendTeleop({});
    }
  }
  return QMainWindow::eventFilter(watched, event);
}

const core::Params& MainWindow::currentParams() const { return params_->params(); }

Status MainWindow::openRecording(const std::filesystem::path& file) {
  // The drive's own recording, still open, is closed first so that it reads to its last cycle.
  onControllerAndWait([c = controller_, file] { c->closeRecordingInto(file); });
  auto rec = sim::readDriveLog(file);
  if (!rec) return rec.error();
  if (rec->cycles.empty()) return Error{file.string() + ": no cycle to replay"};
  if (!rec->complete) showNote(QString::fromStdString(rec->problem), 15000);
  auto recording = std::make_shared<const sim::Recording>(std::move(rec.value()));
  const sim::Scenario scenario = sim::replayScenario(*recording);
  const core::Params params =
      recording->params.empty() ? core::Params{} : recording->params.front();
  scenario_ = scenario;
  params_->setParams(params, params);  // what reproduces the recording; change them: what if
  setWindowTitle(
      tr("colav studio — replay of %1").arg(QString::fromStdString(file.filename().string())));
  const std::string name = file.filename().string();
  timeline_dock_->show();  // before the fit below: the map's size changes with it
  onControllerAndWait(
      [c = controller_, recording, name, params] { c->openRecording(recording, name, params); });
  connection_->setRobot(nullptr, tr("replay"));
  fit_on_first_cycle_ = true;  // what the laser sees frames the map: no world is known
  sync();
  return {};
}

void MainWindow::openTuneDialog() {
  // Not the desktop's own dialog: the same everywhere, and a folder can be typed.
  QFileDialog dialog(this, tr("Open a tune's output folder (colav-sim tune --out)"));
  dialog.setOption(QFileDialog::DontUseNativeDialog);
  dialog.setFileMode(QFileDialog::Directory);
  dialog.setOption(QFileDialog::ShowDirsOnly);
  if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty()) return;
  const QString folder = dialog.selectedFiles().front();
  if (Status st = openTune(folder.toStdString()); !st) {
    QMessageBox::warning(this, tr("Cannot open the tune"),
                         QString::fromStdString(st.error().message));
  }
}

Status MainWindow::openTune(const std::filesystem::path& folder) {
  auto tune = readTuneOutput(folder);
  if (!tune) return tune.error();
  // best.yaml over the parameters in force, checked against the robot; refused: nothing changes.
  if (Status st = loadParamsFile(tune->best_file); !st) return st;
  tune_view_->setTune(tune.value());
  tune_dock_->show();
  tune_dock_->raise();
  showNote(tr("tune %1: its best parameters are in force (best.yaml)")
               .arg(QString::fromStdString(folder.filename().empty()
                                               ? folder.parent_path().filename().string()
                                               : folder.filename().string())),
           8000);
  return {};
}

Status MainWindow::startLive(int port) {
  bool serving = false;
  int bound = 0;
  QString message;
  QMetaObject::Connection c = connect(
      controller_, &SimController::liveChanged, this,
      [&](bool on, int p, const QString& m) {
        serving = on;
        bound = p;
        message = m;
      },
      Qt::DirectConnection);
  onControllerAndWait([ctl = controller_, port] { ctl->startLive(port); });
  disconnect(c);
  QApplication::processEvents();  // the queued liveChanged: the panel and the toggle follow
  showLive(serving, bound, message);
  if (!serving) return Error{"the live view: " + message.toStdString()};
  return {};
}

void MainWindow::stopLive() {
  onControllerAndWait([c = controller_] { c->stopLive(); });
  showLive(false, 0, {});
}

void MainWindow::showLive(bool serving, int port, const QString& message) {
  live_port_ = serving ? port : 0;
  live_panel_->setServing(serving, port, message);
  if (live_action_->isChecked() != serving) {
    const QSignalBlocker block(live_action_);
    live_action_->setChecked(serving);
  }
  if (serving) {
    showNote(tr("live view on ws://127.0.0.1:%1 (Foxglove WebSocket; no authentication)").arg(port),
             8000);
  } else if (!message.isEmpty()) {
    showNote(tr("the live view: %1").arg(message), 10000);
  }
}

void MainWindow::play() {
  onControllerAndWait([c = controller_] { c->play(); });
  sync();
}

void MainWindow::seek(int index) {
  onControllerAndWait([c = controller_, index] { c->seek(index); });
  sync();
}

Status MainWindow::connectRobot(const RobotAddress& address) {
  LinkRobotPtr robot;
  QString message;
  QMetaObject::Connection c = connect(
      controller_, &SimController::robotConnected, this,
      [&robot, &message](const LinkRobotPtr& r, const QString& m) {
        robot = r;
        message = m;
      },
      Qt::DirectConnection);
  onControllerAndWait([ctl = controller_, address] { ctl->connectRobot(address); });
  disconnect(c);
  connection_->setRobot(robot, message);
  if (robot) connection_->setAddress(address);
  sync();
  if (!robot) return Error{message.toStdString()};
  return {};
}

void MainWindow::disconnectRobot() {
  onControllerAndWait([c = controller_] { c->disconnectRobot(); });
  sync();
}

void MainWindow::emergencyStop() {
  // At once, on this thread: the drive's thread may be waiting for the robot's next scan.
  if (const LinkRobotPtr& robot = connection_->robot()) robot->emergencyStop();
  onController([c = controller_] { c->setEmergencyStop(true); });
  connection_->setEmergencyShown(true);
  showEmergency(true);
  showNote(tr("EMERGENCY STOP: release it on the tool bar or in the Robot panel"), 10000);
}

void MainWindow::releaseEmergency() {
  onController([c = controller_] { c->setEmergencyStop(false); });
  connection_->setEmergencyShown(false);
  showEmergency(false);
}

void MainWindow::showEmergency(bool latched) {
  if (stop_button_ == nullptr) return;
  stop_button_->setText(latched ? tr("EMERGENCY STOP latched") : tr("EMERGENCY STOP (space)"));
  stop_button_->setStyleSheet(latched ? kStopLatchedStyle : kStopStyle);
  release_button_->setEnabled(latched);
}

void MainWindow::setBackend(SimController::BackendFactory factory) {
  onControllerAndWait([c = controller_, f = std::move(factory)] {
    c->setBackendFactory(f);
    c->reset();
  });
  sync();
}

void MainWindow::setRecording(const std::filesystem::path& folder, std::uintmax_t cap_bytes) {
  onControllerAndWait([c = controller_, folder, cap_bytes] { c->setRecording(folder, cap_bytes); });
}

void MainWindow::sync() {
  // The controller's last snapshot arrives through this thread's event loop.
  onControllerAndWait([] {});
  QApplication::processEvents();
}

void MainWindow::offerSnapshot(SnapshotPtr snapshot) {
  {
    const std::lock_guard lock(next_mutex_);
    const bool told = next_ != nullptr;
    next_ = std::move(snapshot);
    if (told) return;  // the takeSnapshot on its way takes this one instead
  }
  QMetaObject::invokeMethod(this, &MainWindow::takeSnapshot, Qt::QueuedConnection);
}

void MainWindow::takeSnapshot() {
  SnapshotPtr snapshot;
  {
    const std::lock_guard lock(next_mutex_);
    snapshot = std::move(next_);
    next_ = nullptr;
  }
  if (snapshot) showSnapshot(std::move(snapshot));
}

void MainWindow::showSnapshot(SnapshotPtr snapshot) {
  latest_ = snapshot;
  map_->setSnapshot(snapshot);
  plots_->addSnapshot(snapshot);
  timeline_->setSnapshot(snapshot);
  if (fit_on_first_cycle_ && snapshot->has_cycle) {
    fit_on_first_cycle_ = false;
    map_->fitToWorld();
  }
  if (snapshot->recorded && !timeline_dock_->isVisible()) timeline_dock_->show();
  connection_->setEmergencyShown(snapshot->emergency);
  connection_->setDriveOver(snapshot->ended);
  showEmergency(snapshot->emergency);
  // One status, said the same in every place.
  const Snapshot& s = *snapshot;
  const DriveStatus status = driveStatus(s, teleop_.deadman);
  status_->setText(statusLine(s, status));
  status_->setAccessibleDescription(status_->text());  // a named label's text, read over AT-SPI
  map_->setOverlay(status.headline, status.color);
  layers_->setSnapshot(snapshot);
  if (play_->isChecked() != s.playing) {
    const QSignalBlocker block(play_);
    play_->setChecked(s.playing);
  }
  play_->setText(s.playing ? tr("Pause") : tr("Play"));
  emit snapshotShown(snapshot);
}

namespace {

/// Encodes in memory, then writes through sim::writeOutput: every byte checked (a full disk is
/// an error) and the file put in place whole, so a failed write leaves an older one as it was.
template <typename Paint>
Status writeEncoded(const std::filesystem::path& file, std::string_view what, Paint paint) {
  QBuffer buffer;
  buffer.open(QIODevice::WriteOnly);
  if (!paint(buffer)) return Error{file.string() + ": cannot encode " + std::string(what)};
  return sim::writeOutput(file, buffer.data().toStdString(), what);
}

}  // namespace

Status MainWindow::screenshot(const std::filesystem::path& png) {
  sync();
  const QPixmap shot = grab();
  return writeEncoded(png, "the screenshot",
                      [&shot](QBuffer& buffer) { return shot.save(&buffer, "PNG"); });
}

Status MainWindow::loadParamsFile(const std::filesystem::path& yaml) {
  auto loaded = io::loadParams(yaml, params_->params());
  if (!loaded) return loaded.error();
  if (Status st = sim::checkParamsAgainstRobot(loaded.value(), scenario_.robot); !st) return st;
  params_->setParams(loaded.value(), params_->baseline());
  onControllerAndWait([c = controller_, p = loaded.value()] { c->setParams(p); });
  return {};
}

Status MainWindow::saveParamsFile(const std::filesystem::path& yaml) const {
  return sim::writeOutput(yaml, io::dumpParams(params_->params()), "the parameter file");
}

void MainWindow::setLayerVisible(Layer layer, bool visible) {
  if (auto it = layer_actions_.find(layer); it != layer_actions_.end()) {
    it->second->setChecked(visible);  // its toggled() tells the map
  }
  map_->setLayerVisible(layer, visible);
  layers_->setLayerChecked(layer, visible);
}

Status MainWindow::exportMap(const std::filesystem::path& file, std::optional<QSize> wanted) {
  sync();
  const QSize size = wanted ? *wanted : map_->size();
  const std::string ext = file.extension().string();
  if (ext == ".svg") {
    return writeEncoded(file, "the SVG", [&](QBuffer& buffer) {
      QSvgGenerator svg;
      svg.setOutputDevice(&buffer);
      svg.setSize(size);
      svg.setViewBox(QRect(QPoint(0, 0), size));
      svg.setTitle(tr("colav map view"));
      QPainter painter;
      if (!painter.begin(&svg)) return false;
      map_->render(painter, size);
      return painter.end();
    });
  }
  if (ext == ".png") {
    return writeEncoded(file, "the PNG", [&](QBuffer& buffer) {
      QImage image(size, QImage::Format_ARGB32_Premultiplied);
      QPainter painter(&image);
      map_->render(painter, size);
      painter.end();
      return image.save(&buffer, "PNG");
    });
  }
  return Error{file.string() + ": export as .png or .svg"};
}

Status MainWindow::writeReport(const std::filesystem::path& json) const {
  if (!latest_) return Error{"no drive to report: open a scenario first"};
  // Checked to the last byte (report /dev/full is an error) and put in place whole.
  return sim::writeOutput(json, sim::toJson(latest_->report) + "\n", "the report");
}

}  // namespace colav::gui
