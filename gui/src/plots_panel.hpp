#pragma once

#include <QColor>
#include <QPoint>
#include <QString>
#include <QStringList>
#include <QWidget>

#include <utility>
#include <vector>

#include "snapshot.hpp"

class QChart;
class QChartView;
class QGraphicsLineItem;
class QGraphicsRectItem;
class QGraphicsTextItem;
class QLineSeries;
class QToolButton;
class QValueAxis;

namespace colav::gui {

/// The tick step for an axis `span` long with at most `max_ticks` intervals: the smallest of
/// 1, 2 or 5 times a power of ten with span / step <= max_ticks (1 for a span that is not a
/// positive finite number; max_ticks below 1 counts as 1).
[[nodiscard]] double niceStep(double span, int max_ticks);

/// How many decimals the labels of ticks `step` apart need (0 for steps of 1 and more).
[[nodiscard]] int stepDecimals(double step);

class PlotView;

/// The last seconds of the drive, plotted (Qt Charts): commanded and actual speed and turn rate,
/// the clearance the simulator measures, and each planner stage's time. Hovering a chart shows
/// the values under the pointer; "Pause plots" freezes them, and then the wheel zooms the time
/// axis and a drag pans it.
class PlotsPanel : public QWidget {
  Q_OBJECT

 public:
  /// The plots, in the grid's order (row by row).
  enum PlotIndex : int { kSpeed = 0, kTurnRate = 1, kClearance = 2, kStages = 3, kPlotCount = 4 };

  explicit PlotsPanel(QWidget* parent = nullptr);
  ~PlotsPanel() override;
  /// Shows the snapshot's history (the last seconds of the drive); while paused, keeps it for
  /// when the pause ends.
  void addSnapshot(const SnapshotPtr& snapshot);
  /// How many samples each plot holds now (for tests).
  [[nodiscard]] int samples() const;

  /// Freezes the display (the drive goes on); un-pausing shows the live last kWindowS again.
  void setPaused(bool paused);
  [[nodiscard]] bool paused() const { return paused_; }
  [[nodiscard]] QToolButton* pauseButton() const { return pause_; }

  // For tests and views: plot i (a PlotIndex).
  [[nodiscard]] QChartView* chartView(int plot) const;
  [[nodiscard]] std::pair<double, double> xRange(int plot) const;
  [[nodiscard]] std::pair<double, double> yRange(int plot) const;
  [[nodiscard]] double xTickInterval(int plot) const;
  [[nodiscard]] double yTickInterval(int plot) const;
  [[nodiscard]] QString xTitle(int plot) const;
  [[nodiscard]] QString yTitle(int plot) const;
  /// The labels the y axis shows now, bottom to top.
  [[nodiscard]] QStringList yTickLabels(int plot) const;
  [[nodiscard]] QStringList seriesNames(int plot) const;
  /// How many points the named series holds (-1: no such series).
  [[nodiscard]] int seriesPoints(int plot, const QString& name) const;
  /// Whether the named series is shown (in the chart and its legend).
  [[nodiscard]] bool seriesShown(int plot, const QString& name) const;
  /// The readout the chart shows now (empty: none).
  [[nodiscard]] QString readout(int plot) const;
  /// The readout for the pointer at `viewport_pos` (the chart view's viewport's coordinates;
  /// empty outside the plot area).
  [[nodiscard]] QString readoutAt(int plot, QPoint viewport_pos) const;

  static constexpr double kWindowS = 20.0;
  static constexpr double kMinZoomSpanS = 0.5;

 private:
  friend class PlotView;
  using Value = double (*)(const Sample&);
  enum class Range { kSigned, kSymmetric, kNonNegative };
  struct SeriesSpec {
    QString name;
    Value value;
    QColor colour;
    bool dashed = false;
    bool replay_only = false;  ///< shown only in a replay
  };
  struct Plot {
    QString name, quantity, unit;
    Range range = Range::kSigned;
    double default_lo = 0.0, default_hi = 1.0;
    double min_span = 0.1;
    double cap = 0.0;     ///< > 0: the y axis ends there at most (the values go on above)
    int decimals = 2;     ///< the readout's
    double scale = 1.0;   ///< shown value = value * scale (µs to ms)
    bool ms_switch = false;  ///< µs, in ms from 1000 µs on
    QString infinite_text;   ///< the readout for +inf (empty: a dash)
    std::vector<SeriesSpec> specs;
    QChart* chart = nullptr;
    PlotView* view = nullptr;
    QValueAxis* x = nullptr;
    QValueAxis* y = nullptr;
    std::vector<QLineSeries*> series;
    QGraphicsLineItem* cursor = nullptr;
    QGraphicsRectItem* box = nullptr;
    QGraphicsTextItem* text = nullptr;
    QString readout;  ///< the text the readout shows, plain
    double y_lo = 0.0, y_hi = 1.0;  ///< the value range the y axis shows (its top nudged)
    double label_h = 0.0;  ///< a y tick label's height as Qt Charts measures it
    bool applying = false, apply_again = false;  ///< applyYAxis under way, and asked for again
  };
  Plot makePlot(Plot p);
  void display(const SnapshotPtr& snapshot);
  void fill(Plot& plot, const std::vector<Sample>& history, bool replay);
  void setXRange(double lo, double hi);
  /// Shows lo..hi on the plot's y axis, ticks on a 1-2-5 step (again when the chart's size
  /// changes: the step leaves each label room enough in the chart's height).
  void setYAxis(Plot& plot, double lo, double hi);
  void applyYAxis(Plot& plot);
  void setYTicks(Plot& plot, double step);
  /// The room the chart's height leaves the y tick labels: the smallest step that keeps them
  /// apart (0: any), and how many of them Qt Charts draws whole (not elided to "...").
  [[nodiscard]] std::pair<double, int> yLabelRoom(const Plot& plot) const;
  [[nodiscard]] int seriesIndex(int plot, const QString& name) const;
  /// The time under `viewport_pos` on plot i (false: outside the plot area).
  bool timeAt(int plot, QPoint viewport_pos, double& t) const;
  /// The readout at time t, plain (and in `html`, with the series' colours, when given).
  [[nodiscard]] QString readoutText(int plot, double t, QString* html = nullptr) const;
  void hover(int plot, QPoint viewport_pos);
  void unhover();
  void zoom(int plot, QPoint viewport_pos, double wheel_steps);
  void startDrag(int plot, QPoint viewport_pos);
  void drag(int plot, QPoint viewport_pos);
  void resetZoom();
  void setPausedRange(double lo, double hi);

  std::vector<Plot> plots_;
  QToolButton* pause_ = nullptr;
  SnapshotPtr latest_;  ///< the newest snapshot handed in
  SnapshotPtr shown_;   ///< the one on display (older than latest_ while paused)
  bool paused_ = false;
  double x_lo_ = 0.0, x_hi_ = kWindowS;          ///< the time axis now
  double frozen_lo_ = 0.0, frozen_hi_ = kWindowS;  ///< the time axis when the pause began
  int hover_plot_ = -1;
  QPoint hover_pos_;
  bool dragging_ = false;
  QPoint drag_from_;
  double drag_lo_ = 0.0, drag_hi_ = 0.0;
};

}  // namespace colav::gui
