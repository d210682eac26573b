#pragma once

#include <QColor>
#include <QFont>
#include <QImage>
#include <QPointF>
#include <QString>
#include <QTimer>
#include <QTransform>
#include <QWidget>

#include <cstdint>
#include <functional>
#include <optional>

#include "meta_types.hpp"
#include "snapshot.hpp"

class QPainter;

namespace colav::gui {

/// The layers of the map view, each with a toggle.
enum class Layer : unsigned {
  kWorld = 1u << 0,      ///< the obstacles as they are (ground truth)
  kGrid = 1u << 1,       ///< the occupancy grid: ellipses, exits, hits
  kEllipses = 1u << 2,   ///< the ellipses' outlines
  kLaser = 1u << 3,      ///< rays and hits
  kRawPath = 1u << 4,    ///< A*'s path
  kSmoothPath = 1u << 5, ///< the smoothed path
  kTriangle = 1u << 6,   ///< the collision-free triangle and its points
  kTarget = 1u << 7,     ///< the local target
  kRobot = 1u << 8,      ///< footprint and heading
  kTrail = 1u << 9,      ///< where the robot has been
  kGoal = 1u << 10,      ///< the goal and its tolerance
  /// The painted legend and status line: in exports only (render()), never on screen, where
  /// the layer list beside the map tells the layers apart.
  kLegend = 1u << 11,
  kRecorded = 1u << 12,  ///< in a replay: the recorded paths, triangle and command, beside the new
};

/// One layer's name and colour, for toggles and the legend.
struct LayerInfo {
  Layer layer;
  const char* key;   ///< its short name in scripts (layer KEY on|off)
  const char* name;  ///< as the View menu, the layer list and the legend say it
  QColor color;
};
[[nodiscard]] const std::vector<LayerInfo>& layerInfos();
[[nodiscard]] const LayerInfo& layerInfo(Layer layer);

/// Paints `layer`'s sample into `box` (pixels) as the map draws it: a dashed or solid line for
/// paths, a filled patch for areas. The layer list and the exports' legend use it.
void paintLayerSwatch(QPainter& painter, const QRectF& box, Layer layer);

/// Whether the snapshot has anything to show on `layer` (the true obstacles only where a
/// simulator knows them, the recorded layer only in a replay, ...).
[[nodiscard]] bool layerHasContent(const Snapshot& snapshot, Layer layer);

/// The live map: world, laser, grid with its ellipses, paths, triangle, robot, trail and goal.
/// Wheel zooms about the cursor; right or middle drag pans; a left click sets the goal and a
/// drag from it gives the goal a heading (an arrow shows it while the button is held); hovering
/// reports the world point and the cell. It can follow the robot, and shows a status banner.
class MapView : public QWidget {
  Q_OBJECT

 public:
  explicit MapView(QWidget* parent = nullptr);

  /// The cycle to show. While the drive plays, the robot glides from where it is shown to the
  /// new pose over the time the last cycle took to arrive, redrawn at the display's rate, so
  /// it moves smoothly between the laser's cycles instead of jumping a cycle's way at a time.
  void setSnapshot(SnapshotPtr snapshot);
  [[nodiscard]] const SnapshotPtr& snapshot() const { return snapshot_; }
  /// The robot's pose as the screen shows it now: between the last two cycles' poses while the
  /// drive plays, the snapshot's otherwise (and always in exports).
  [[nodiscard]] core::Pose2 shownPose() const;
  /// The clock the gliding goes by, in seconds (for tests; a monotonic clock by default).
  void setClock(std::function<double()> seconds);
  /// The pause between frames while the robot glides.
  static constexpr int kFrameMs = 16;
  void setLayerVisible(Layer layer, bool visible);
  [[nodiscard]] bool layerVisible(Layer layer) const;
  /// Centres the view on `world` at `pixels_per_m` (ends following the robot).
  void setView(const QPointF& world, double pixels_per_m);
  /// Fits the world's obstacles (their true bounding boxes), the robot and the goal into the
  /// view, with a small margin (until the user zooms or pans, a resize fits again). Ends
  /// following the robot: the whole world is in view.
  void fitToWorld();
  /// Follow the robot: every snapshot recentres the view on it, at the same zoom. A hand pan,
  /// setView() and fitToWorld() end it; each change emits followChanged().
  void setFollow(bool follow);
  [[nodiscard]] bool following() const { return following_; }
  /// A compact status banner over the map's top-left corner, its text bold in `color` (an
  /// empty text: none). On screen only; exports carry the legend's status line instead.
  void setOverlay(const QString& text, const QColor& color = QColor(30, 30, 30));
  [[nodiscard]] const QString& overlayText() const { return overlay_text_; }
  [[nodiscard]] QPointF toWorld(const QPointF& widget) const;
  [[nodiscard]] QPointF toWidget(const QPointF& world) const;
  [[nodiscard]] double pixelsPerMetre() const { return scale_; }
  [[nodiscard]] QPointF viewCenter() const { return center_; }
  /// Paints the view into `painter` over `size` pixels, for export (PNG and SVG): the map, and
  /// the compact legend with the status line when the legend layer is on; no status banner and
  /// no goal being dragged, which belong to the screen.
  void render(QPainter& painter, const QSize& size) const;

 signals:
  /// A goal set with the mouse: where, and the heading when dragged.
  void goalChosen(QPointF world, std::optional<double> yaw);
  /// The world point and the grid cell's state under the cursor.
  void hovered(QString text);
  /// Following the robot started or ended (by setFollow(), a hand pan, setView, fitToWorld).
  void followChanged(bool following);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  [[nodiscard]] QTransform worldTransform(const QSize& size) const;
  /// Everything but the robot (and the goal being set), which glide frames paint over it.
  void paintScene(QPainter& painter, const QSize& size) const;
  void paintMoving(QPainter& painter, const QSize& size, bool on_screen) const;
  void paintLegend(QPainter& painter, const QSize& size) const;
  void paintOverlay(QPainter& painter, const QSize& size) const;
  void fit();  ///< fitToWorld() without ending the follow (the automatic fits)
  void recentre();
  void rebuildGridImage();
  [[nodiscard]] QString describe(const QPointF& world) const;

  void frame();  ///< a display frame while the robot glides
  [[nodiscard]] bool gliding(double now) const;

  SnapshotPtr snapshot_;
  // The robot's glide to the latest pose: from glide_from_ at glide_start_s_ (on clock_) to the
  // snapshot's pose glide_s_ later.
  std::function<double()> clock_;
  core::Pose2 glide_from_;
  double glide_start_s_ = 0.0;
  double glide_s_ = 0.0;
  double arrived_s_ = -1.0;  // when the last snapshot came (< 0: none yet)
  QTimer frames_;
  QImage grid_image_;
  mutable QImage grid_pixels_;  // grid_image_ scaled to the device's pixels (a raster frame's)
  // The scene painted for the screen, and what it was painted for.
  struct SceneKey {
    std::uint64_t snapshot = 0;  // snapshots_ when painted
    QSize size;
    qreal dpr = 0.0;
    QPointF center;
    double scale = 0.0;
    unsigned layers = 0;
    bool operator==(const SceneKey&) const = default;
  };
  QImage scene_;
  SceneKey scene_key_;
  // The obstacles painted for a view (its transform and size), and which obstacles.
  struct WorldKey {
    std::size_t shapes = 0;
    QSize size;
    qreal dpr = 0.0;
    QTransform transform;
    bool operator==(const WorldKey&) const = default;
  };
  mutable QImage world_image_;
  mutable WorldKey world_key_;
  // Where translucent shapes are painted opaque before they are copied over at their alpha
  // (paintTranslucent in map_view.cpp: Qt's translucent fills go through its thread pool).
  mutable QImage layer_;
  // The exports' legend box, painted for these rows (a mask of layers) in this font.
  mutable QImage legend_image_;
  mutable unsigned legend_rows_ = 0;
  mutable QFont legend_font_;
  mutable int legend_text_w_ = 0;
  std::uint64_t snapshots_ = 0;  // snapshots set so far
  unsigned layers_;
  QPointF center_{0.0, 0.0};
  double scale_ = 40.0;  // pixels per metre
  bool fitted_ = false;
  bool user_view_ = false;  // zoomed or panned by hand: no more automatic fitting
  bool following_ = false;
  QString overlay_text_;
  QColor overlay_color_;
  std::optional<QPointF> pan_from_;
  std::optional<QPointF> goal_press_;  // world point of a left press
  std::optional<QPointF> goal_drag_;   // world point under the pointer while it is held
};

}  // namespace colav::gui
