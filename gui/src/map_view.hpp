#pragma once

#include <QImage>
#include <QPointF>
#include <QWidget>

#include <optional>

#include "meta_types.hpp"
#include "snapshot.hpp"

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
  kLegend = 1u << 11,
  kRecorded = 1u << 12,  ///< in a replay: the recorded paths, triangle and command, beside the new
};

/// One layer's name and colour, for toggles and the legend.
struct LayerInfo {
  Layer layer;
  const char* key;   ///< its short name in scripts (layer KEY on|off)
  const char* name;  ///< as the View menu and the legend say it
  QColor color;
};
[[nodiscard]] const std::vector<LayerInfo>& layerInfos();

/// The live map: world, laser, grid with its ellipses, paths, triangle, robot, trail and goal.
/// Wheel zooms about the cursor; right or middle drag pans; a left click sets the goal and a
/// drag from it gives the goal a heading; hovering reports the world point and the cell.
class MapView : public QWidget {
  Q_OBJECT

 public:
  explicit MapView(QWidget* parent = nullptr);

  void setSnapshot(SnapshotPtr snapshot);
  [[nodiscard]] const SnapshotPtr& snapshot() const { return snapshot_; }
  void setLayerVisible(Layer layer, bool visible);
  [[nodiscard]] bool layerVisible(Layer layer) const;
  /// Centres the view on `world` at `pixels_per_m`.
  void setView(const QPointF& world, double pixels_per_m);
  /// Fits the world's obstacles, the robot and the goal into the view (until the user zooms or
  /// pans, a resize fits again).
  void fitToWorld();
  [[nodiscard]] QPointF toWorld(const QPointF& widget) const;
  [[nodiscard]] QPointF toWidget(const QPointF& world) const;
  [[nodiscard]] double pixelsPerMetre() const { return scale_; }
  /// Paints the view into `painter` over `size` pixels (screen, PNG and SVG export alike).
  void render(QPainter& painter, const QSize& size) const;

 signals:
  /// A goal set with the mouse: where, and the heading when dragged.
  void goalChosen(QPointF world, std::optional<double> yaw);
  /// The world point and the grid cell's state under the cursor.
  void hovered(QString text);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  [[nodiscard]] QTransform worldTransform(const QSize& size) const;
  void rebuildGridImage();
  [[nodiscard]] QString describe(const QPointF& world) const;

  SnapshotPtr snapshot_;
  QImage grid_image_;
  unsigned layers_;
  QPointF center_{0.0, 0.0};
  double scale_ = 40.0;  // pixels per metre
  bool fitted_ = false;
  bool user_view_ = false;  // zoomed or panned by hand: no more automatic fitting
  std::optional<QPointF> pan_from_;
  std::optional<QPointF> goal_press_;  // world point of a left press
};

}  // namespace colav::gui
