#pragma once

#include <QMainWindow>
#include <QThread>

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "colav/core/result.hpp"
#include "colav/sim/scenario.hpp"
#include "map_view.hpp"
#include "sim_controller.hpp"
#include "snapshot.hpp"

class QComboBox;
class QDockWidget;
class QLabel;
class QTimer;
class QToolButton;

namespace colav::gui {

class ConnectionPanel;
class LayerList;
class LivePanel;
class TuneView;
class Timeline;
class Gamepad;
class ParamPanel;
class PlotsPanel;

/// A scenario to open, with the parameter file and overrides of the command line.
struct OpenRequest {
  std::filesystem::path scenario;
  std::filesystem::path params_file;
  std::vector<std::string> sets;  ///< name=value, applied in order
};

/// The studio's window: the map view in the middle, the parameter panel at the side, run
/// controls on the tool bar. The drive runs on a thread of its own; the window only shows the
/// snapshots it sends.
class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  /// `remember`: restore the last session's layout and tuned parameters and save them on
  /// close (off for scripted runs, which must not depend on a person's last session).
  explicit MainWindow(QWidget* parent = nullptr, bool remember = true);
  ~MainWindow() override;

  /// Opens a scenario (paused at t = 0); the error names the file, line and key.
  Status open(const OpenRequest& request);
  /// Runs `seconds` of simulated time now and shows the result (scripts, tests).
  void runFor(double seconds);
  /// Starts the drive again from t = 0 with the parameters in force (the tool bar's Reset).
  void resetDrive();
  /// Sets the goal as a click would (Ctrl+Z takes it back). After the drive ended, the drive
  /// goes on from where the robot stands.
  void setGoal(double x, double y, std::optional<double> yaw);
  /// Back to the goal before the last one set (Edit > Undo goal, Ctrl+Z).
  void undoGoal();
  /// Sets a parameter as the panel would.
  Status setParam(const std::string& name, const std::string& value);
  /// Saves the window as PNG.
  Status screenshot(const std::filesystem::path& png);
  /// Loads a parameter file over the scenario's parameters (as the panel's Load does).
  Status loadParamsFile(const std::filesystem::path& yaml);
  /// Saves the parameters in force as a full parameter file.
  Status saveParamsFile(const std::filesystem::path& yaml) const;
  /// Exports the map view alone, as PNG or SVG by the file's extension; with `size`, that many
  /// pixels about the view's centre at the view's scale (a crop, or more than the window shows).
  Status exportMap(const std::filesystem::path& file, std::optional<QSize> size = std::nullopt);
  /// Shows or hides a layer of the map, as its entry in the View menu does (which follows).
  void setLayerVisible(Layer layer, bool visible);
  /// Writes the run report (SCENARIO.md's JSON) of the drive so far.
  Status writeReport(const std::filesystem::path& json) const;
  /// Drives from now on the robot `factory` makes (empty: the scenario's simulator), from the
  /// start of the scenario.
  void setBackend(SimController::BackendFactory factory);
  /// Connects to a UDP robot and drives it from now on (waits for the answer); the error says
  /// what was heard.
  Status connectRobot(const RobotAddress& address);
  /// Back to the simulator.
  void disconnectRobot();
  /// The emergency stop, as its button and the space bar: a robot is told at once, from this
  /// thread, not at the drive's next cycle.
  void emergencyStop();
  void releaseEmergency();
  /// Records every drive from the next one on into `folder` (empty: none), the folder kept
  /// within `cap_bytes`. The default: sim::defaultRecordingFolder(), 1 GB.
  void setRecording(const std::filesystem::path& folder,
                    std::uintmax_t cap_bytes = SimController::kDefaultRecordingCap);
  /// Opens a recorded drive (ours, or a CARMEN log) as the robot: the planner re-plans it with
  /// the current parameters, the recorded paths and commands beside; a timeline to scrub.
  Status openRecording(const std::filesystem::path& file);
  /// In a replay, to cycle `index` (from 0).
  void seek(int index);
  /// Opens the output folder of `colav-sim tune --out DIR`: best.yaml's parameters go into the
  /// panel and the drive (as Load parameters does), and the Tune panel plots every evaluation
  /// with the header saying how the set was found. On an error (naming the file and line)
  /// nothing changes.
  Status openTune(const std::filesystem::path& folder);
  [[nodiscard]] TuneView* tuneView() const { return tune_view_; }
  /// Serves the drive live on 127.0.0.1:`port` (0: any free one) over the Foxglove WebSocket
  /// protocol (the Live view panel's toggle); waits for the server. No authentication.
  Status startLive(int port);
  void stopLive();
  /// The port the live view serves on (0: not serving).
  [[nodiscard]] int livePort() const { return live_port_; }
  [[nodiscard]] QAction* liveAction() const { return live_action_; }
  [[nodiscard]] LivePanel* livePanel() const { return live_panel_; }
  /// Plays the drive (the tool bar's Play).
  void play();
  [[nodiscard]] Timeline* timeline() const { return timeline_; }
  /// Waits until the view shows the newest snapshot.
  void sync();
  /// Who drives: autonomous, assisted or direct.
  void setMode(sim::DriveMode mode);
  /// Holds or lets go of a drive key (Qt::Key_Up, ..., Qt::Key_W, ...), as the keyboard would.
  void driveKey(int key, bool held);
  /// The keyboard's and the on-screen stick's input now (the deadman is any drive key held).
  [[nodiscard]] const sim::TeleopInput& teleop() const { return teleop_; }

  /// The tool bar's Play/Pause toggle (checked while the drive runs).
  [[nodiscard]] QAction* playAction() const { return play_; }
  [[nodiscard]] MapView* mapView() const { return map_; }
  [[nodiscard]] ParamPanel* paramPanel() const { return params_; }
  [[nodiscard]] PlotsPanel* plotsPanel() const { return plots_; }
  [[nodiscard]] Gamepad* gamepad() const { return gamepad_; }
  [[nodiscard]] ConnectionPanel* connectionPanel() const { return connection_; }
  [[nodiscard]] const SnapshotPtr& latest() const { return latest_; }
  /// The parameters the drive runs with now.
  [[nodiscard]] const core::Params& currentParams() const;

 signals:
  void snapshotShown(colav::gui::SnapshotPtr snapshot);

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void closeEvent(QCloseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  /// Sizes the docks so the map keeps about half the window.
  void fitDocks();
  /// A passing note in the status bar, beside the drive's status (which stays).
  void showNote(const QString& text, int ms);
  QSize fitted_size_;
  /// Collapses the layer list when the map would get too little room beside it, and opens it
  /// again when there is room (unless the person collapsed it).
  void fitLayerList();
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void restoreSettings();
  void rememberRecent(const std::filesystem::path& scenario);
  void rebuildRecentMenu();
  void buildActions();
  void sendTeleop(const sim::TeleopInput& input);
  void keysChanged();
  void showSnapshot(SnapshotPtr snapshot);
  /// On the controller's thread: `snapshot` becomes the one to show next, replacing one not yet
  /// shown, and this thread is told once (takeSnapshot). A drive as fast as possible makes a
  /// snapshot every 16 ms; queued one by one, a screen slower than that (a loaded machine, a
  /// large window) held every one not yet shown, megabytes a second, and showed them all late.
  void offerSnapshot(SnapshotPtr snapshot);
  void takeSnapshot();
  void openDialog();
  void clearGoalHistory();
  /// The tool bar's stop shows the latch; its release is enabled only then.
  void showEmergency(bool latched);
  template <class F>
  void onController(F&& f);
  template <class F>
  void onControllerAndWait(F&& f);

  MapView* map_ = nullptr;
  ParamPanel* params_ = nullptr;
  PlotsPanel* plots_ = nullptr;
  Gamepad* gamepad_ = nullptr;
  ConnectionPanel* connection_ = nullptr;
  Timeline* timeline_ = nullptr;
  QDockWidget* timeline_dock_ = nullptr;
  bool fit_on_first_cycle_ = false;
  QLabel* status_ = nullptr;
  QLabel* hover_ = nullptr;
  QLabel* note_ = nullptr;
  QTimer* note_timer_ = nullptr;
  QComboBox* speed_ = nullptr;
  QAction* play_ = nullptr;
  QAction* follow_ = nullptr;
  QAction* undo_goal_ = nullptr;
  QToolButton* stop_button_ = nullptr;
  QToolButton* release_button_ = nullptr;
  QDockWidget* params_dock_ = nullptr;
  QDockWidget* plots_dock_ = nullptr;
  QDockWidget* pad_dock_ = nullptr;
  QDockWidget* robot_dock_ = nullptr;
  QDockWidget* tune_dock_ = nullptr;
  TuneView* tune_view_ = nullptr;
  QDockWidget* live_dock_ = nullptr;
  LivePanel* live_panel_ = nullptr;
  QAction* live_action_ = nullptr;
  int live_port_ = 0;
  void openTuneDialog();
  /// The live view started (port) or stopped, with why when it failed: the toggle follows.
  void showLive(bool serving, int port, const QString& message);
  LayerList* layers_ = nullptr;
  QWidget* layers_scroll_ = nullptr;  ///< the list's scroll area beside the map
  bool layers_auto_collapsed_ = false;  ///< collapsed for lack of room, not by the person
  std::vector<sim::GoalSpec> goal_history_;
  QThread sim_thread_;
  SimController* controller_ = nullptr;
  sim::Scenario scenario_;
  SnapshotPtr latest_;
  std::mutex next_mutex_;
  SnapshotPtr next_;  ///< offered, not yet taken (null: none, and no takeSnapshot on its way)
  QComboBox* mode_ = nullptr;
  QMenu* recent_ = nullptr;
  std::map<Layer, QAction*> layer_actions_;  ///< the View menu's toggles
  bool remember_ = true;
  std::set<int> held_keys_;
  sim::TeleopInput teleop_;
};

}  // namespace colav::gui
