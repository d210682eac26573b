#include "plots_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QGraphicsLayout>
#include <QGraphicsLineItem>
#include <QGraphicsRectItem>
#include <QGraphicsTextItem>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QMouseEvent>
#include <QSignalBlocker>
#include <QStyle>
#include <QTextDocument>
#include <QToolButton>
#include <QVBoxLayout>
#include <QValueAxis>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <limits>

namespace colav::gui {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kXTicks = 6;  // at most this many intervals on the time axis
constexpr int kYTicks = 5;  // and on a value axis
// Ticks sit this fraction of a step above the multiples of the step, so that Qt's summed tick
// values never fall a hair below zero (a "-0.0" label), and the range ends this fraction of a
// step beyond its top, so that the top tick is not lost to rounding either.
constexpr double kAnchorNudge = 1e-7;
constexpr double kTopNudge = 1e-6;
// Qt Charts (6.4) lays a y tick label out in (axis height / labels) - 2 * kLabelPadding and
// elides one taller than that to "..."; it measures a label as a text item with kTextMargin
// around it, and hides a label that overlaps the one below it.
constexpr double kLabelPadding = 4.0;  // ChartAxisElement::labelPadding()
constexpr double kTextMargin = 0.5;    // ChartPresenter::textMargin()
constexpr double kLabelSlack = 1.0;    // px, for Qt's rounding to whole pixels
// A sample farther than this from the pointer's time is not "at" it.
constexpr double kReadoutReachS = 0.5;
constexpr double kMsFromUs = 1000.0;

QString labelFormat(double step) { return QStringLiteral("%.%1f").arg(stepDecimals(step)); }

/// The ticks a dynamic-tick axis from lo to hi puts `step` apart from `anchor`, as Qt Charts
/// counts them (ChartAxisElement::createValueLabels: the first at or above lo, then summed).
std::vector<double> ticks(double lo, double hi, double step, double anchor) {
  std::vector<double> values;
  if (!(step > 0.0) || !(hi > lo)) return values;
  double v = anchor - std::floor((anchor - lo) / step) * step;
  for (int i = 0; v <= hi && i < 1000; ++i, v += step) values.push_back(v);
  return values;
}

/// `v` with `decimals` decimals, without "-0.00" for a tiny negative value.
QString fixed(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;
  return QString::number(v, 'f', decimals);
}

}  // namespace

double niceStep(double span, int max_ticks) {
  if (!std::isfinite(span) || span <= 0.0) return 1.0;
  const int ticks = std::max(max_ticks, 1);
  const int exponent = static_cast<int>(std::floor(std::log10(span / ticks)));
  // m * 10^e, written so that 0.2 is the double nearest 0.2 (2 / 10, not 2 * 0.1).
  const auto make = [](double m, int e) {
    return e >= 0 ? m * std::pow(10.0, e) : m / std::pow(10.0, -e);
  };
  // The candidates in increasing order, from a decade below the estimate (log10 rounds).
  for (int e = exponent - 1; e <= exponent + 1; ++e) {
    for (const double m : {1.0, 2.0, 5.0}) {
      const double step = make(m, e);
      if (span / step <= ticks * (1.0 + 1e-12)) return step;
    }
  }
  return make(1.0, exponent + 2);
}

int stepDecimals(double step) {
  if (!std::isfinite(step) || step <= 0.0) return 0;
  return std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
}

/// A chart view that reads out the values under the pointer, and zooms and pans the time axis
/// while the plots are paused.
class PlotView : public QChartView {
 public:
  PlotView(QChart* chart, PlotsPanel* panel, int index, QWidget* parent)
      : QChartView(chart, parent), panel_(panel), index_(index) {
    setRenderHint(QPainter::Antialiasing);
    setMouseTracking(true);
    viewport()->setMouseTracking(true);
    setMinimumSize(kMinWidth, kMinHeight);
  }
  // Two rows of these and the panel asks for no more than 260 px.
  static constexpr int kMinWidth = 240, kMinHeight = 120;
  [[nodiscard]] QSize sizeHint() const override { return {420, 128}; }
  [[nodiscard]] QSize minimumSizeHint() const override { return {kMinWidth, kMinHeight}; }

 protected:
  void mouseMoveEvent(QMouseEvent* e) override {
    const QPoint pos = e->position().toPoint();
    if (panel_->dragging_ && (e->buttons() & Qt::LeftButton)) panel_->drag(index_, pos);
    panel_->hover(index_, pos);
    QChartView::mouseMoveEvent(e);
  }
  void mousePressEvent(QMouseEvent* e) override {
    if (panel_->paused_ && e->button() == Qt::LeftButton) {
      panel_->startDrag(index_, e->position().toPoint());
      e->accept();
      return;
    }
    QChartView::mousePressEvent(e);
  }
  void mouseReleaseEvent(QMouseEvent* e) override {
    if (panel_->dragging_ && e->button() == Qt::LeftButton) {
      panel_->dragging_ = false;
      for (PlotsPanel::Plot& p : panel_->plots_) p.view->viewport()->setCursor(Qt::OpenHandCursor);
      e->accept();
      return;
    }
    QChartView::mouseReleaseEvent(e);
  }
  void mouseDoubleClickEvent(QMouseEvent* e) override {
    if (panel_->paused_ && e->button() == Qt::LeftButton) {
      panel_->resetZoom();
      e->accept();
      return;
    }
    QChartView::mouseDoubleClickEvent(e);
  }
  void wheelEvent(QWheelEvent* e) override {
    // Live, the wheel is the surrounding scroll area's; paused, it zooms the time axis.
    if (!panel_->paused_) {
      e->ignore();
      return;
    }
    panel_->zoom(index_, e->position().toPoint(), e->angleDelta().y() / 120.0);
    e->accept();
  }
  void leaveEvent(QEvent* e) override {
    panel_->unhover();
    QChartView::leaveEvent(e);
  }

 private:
  PlotsPanel* panel_;
  int index_;
};

PlotsPanel::PlotsPanel(QWidget* parent) : QWidget(parent) {
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(0, 0, 0, 0);
  row->setSpacing(2);
  pause_ = new QToolButton(this);
  pause_->setCheckable(true);
  pause_->setAutoRaise(true);
  pause_->setIcon(style()->standardIcon(QStyle::SP_MediaPause));
  pause_->setText(tr("Pause plots"));
  pause_->setAccessibleName(tr("Pause plots"));
  pause_->setToolTip(tr("Pause plots: freeze them while the drive goes on; then the wheel zooms "
                        "the time axis, a drag pans it, a double click shows all"));
  connect(pause_, &QToolButton::toggled, this, &PlotsPanel::setPaused);
  auto* side = new QVBoxLayout;
  side->setContentsMargins(0, 0, 0, 0);
  side->addWidget(pause_);
  side->addStretch(1);
  row->addLayout(side);
  auto* grid = new QGridLayout;
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setSpacing(2);
  row->addLayout(grid, 1);

  const QColor commanded(31, 119, 180), actual(255, 127, 14), recorded(110, 160, 215);
  const auto speed = +[](const Sample& s) { return s.command.v; };
  const auto speed_now = +[](const Sample& s) { return s.velocity.v; };
  const auto speed_then = +[](const Sample& s) {
    return s.recorded_command ? s.recorded_command->v : kNaN;
  };
  const auto turn = +[](const Sample& s) { return s.command.omega; };
  const auto turn_now = +[](const Sample& s) { return s.velocity.omega; };
  const auto turn_then = +[](const Sample& s) {
    return s.recorded_command ? s.recorded_command->omega : kNaN;
  };

  Plot p;
  p.name = tr("speed");
  p.quantity = "v";
  p.unit = "m/s";
  p.range = Range::kSigned;
  p.default_lo = -0.5;
  p.default_hi = 0.5;
  p.min_span = 0.2;
  p.specs = {{tr("commanded v"), speed, commanded},
             {tr("actual v"), speed_now, actual},
             {tr("recorded v"), speed_then, recorded, true, true}};
  plots_.push_back(makePlot(p));

  p = Plot{};
  p.name = tr("turn rate");
  p.quantity = "ω";
  p.unit = "rad/s";
  p.range = Range::kSymmetric;
  p.default_lo = -1.0;
  p.default_hi = 1.0;
  p.min_span = 0.2;
  p.specs = {{tr("commanded ω"), turn, commanded},
             {tr("actual ω"), turn_now, actual},
             {tr("recorded ω"), turn_then, recorded, true, true}};
  plots_.push_back(makePlot(p));

  p = Plot{};
  p.name = tr("clearance");
  p.quantity = tr("clearance");
  p.unit = "m";
  p.range = Range::kNonNegative;
  p.default_lo = 0.0;
  p.default_hi = 1.0;
  p.min_span = 0.2;
  p.cap = 3.0;  // the interesting part is near zero: farther runs off the top
  p.infinite_text = tr("none near");
  p.specs = {{tr("clearance"), +[](const Sample& s) { return s.clearance_m; },
              QColor(44, 160, 44)}};
  plots_.push_back(makePlot(p));

  p = Plot{};
  p.name = tr("planner stages");
  p.quantity = tr("time");  // short: the legend names the stages
  p.unit = "µs";
  p.range = Range::kNonNegative;
  p.default_lo = 0.0;
  p.default_hi = 100.0;
  p.min_span = 10.0;
  p.decimals = 0;
  p.ms_switch = true;
  p.specs = {{tr("grid"), +[](const Sample& s) { return s.times.grid_us; }, QColor(31, 119, 180)},
             {tr("search"), +[](const Sample& s) { return s.times.search_us; },
              QColor(214, 39, 40)},
             {tr("smoothing"), +[](const Sample& s) { return s.times.smooth_us; },
              QColor(44, 160, 44)},
             {tr("command"), +[](const Sample& s) { return s.times.command_us; },
              QColor(148, 103, 189)}};
  plots_.push_back(makePlot(p));

  for (size_t i = 0; i < plots_.size(); ++i) {
    Plot& plot = plots_[i];
    plot.view = new PlotView(plot.chart, this, static_cast<int>(i), this);
    plot.view->setAccessibleName(tr("Plot: %1").arg(plot.name));
    grid->addWidget(plot.view, static_cast<int>(i / 2), static_cast<int>(i % 2));
    // A new size: the step again, so that the labels keep fitting.
    connect(plot.chart, &QChart::plotAreaChanged, this, [this, i] { applyYAxis(plots_[i]); });
  }
  display(nullptr);
}

PlotsPanel::~PlotsPanel() = default;

PlotsPanel::Plot PlotsPanel::makePlot(Plot p) {
  QFont small = font();
  small.setPointSizeF(7.5);
  QFont smaller = small;  // the axis titles, so that the y axis' fits beside a short plot
  smaller.setPointSizeF(7.0);
  p.chart = new QChart;
  p.chart->setBackgroundRoundness(0);
  p.chart->setMargins(QMargins(2, 2, 2, 0));
  p.chart->layout()->setContentsMargins(0, 0, 0, 0);
  QLegend* legend = p.chart->legend();
  legend->setAlignment(Qt::AlignRight);
  legend->setFont(small);
  legend->setMarkerShape(QLegend::MarkerShapeFromSeries);
  legend->setContentsMargins(0, 0, 0, 0);

  p.x = new QValueAxis;
  p.x->setTickType(QValueAxis::TicksDynamic);
  p.x->setLabelsFont(small);
  p.x->setTitleFont(smaller);
  p.x->setTitleText(tr("t [s]"));
  p.y = new QValueAxis;
  p.y->setTickType(QValueAxis::TicksDynamic);
  p.y->setLabelsFont(small);
  p.y->setTitleFont(smaller);
  p.y->setTitleText(p.quantity + " [" + p.unit + "]");
  p.chart->addAxis(p.x, Qt::AlignBottom);
  p.chart->addAxis(p.y, Qt::AlignLeft);
  {
    QTextDocument label;  // as ChartPresenter::textBoundingRect measures
    label.setDocumentMargin(kTextMargin);
    label.setDefaultFont(p.y->labelsFont());
    label.setPlainText(QStringLiteral("0.0"));
    p.label_h = label.size().height();
  }
  for (const SeriesSpec& spec : p.specs) {
    auto* s = new QLineSeries;
    s->setName(spec.name);
    p.chart->addSeries(s);
    s->attachAxis(p.x);
    s->attachAxis(p.y);
    QPen pen(spec.colour, spec.dashed ? 1.6 : 1.5);
    if (spec.dashed) pen.setStyle(Qt::DashLine);
    s->setPen(pen);
    if (spec.replay_only) s->setVisible(false);
    p.series.push_back(s);
  }
  for (size_t i = 0; i < p.series.size(); ++i) {
    for (QLegendMarker* m : legend->markers(p.series[i])) m->setVisible(!p.specs[i].replay_only);
  }

  p.cursor = new QGraphicsLineItem(p.chart);
  p.cursor->setPen(QPen(QColor(90, 90, 90), 1.0, Qt::DashLine));
  p.cursor->setZValue(1000);
  p.cursor->hide();
  p.box = new QGraphicsRectItem(p.chart);
  p.box->setBrush(QColor(255, 255, 255, 225));
  p.box->setPen(QPen(QColor(150, 150, 150), 1.0));
  p.box->setZValue(1001);
  p.box->hide();
  p.text = new QGraphicsTextItem(p.box);
  p.text->setFont(small);
  p.text->document()->setDocumentMargin(3);
  return p;
}

std::pair<double, int> PlotsPanel::yLabelRoom(const Plot& plot) const {
  const QRectF area = plot.chart->plotArea();
  const QMarginsF margins = plot.chart->margins();
  const double axis_h = plot.chart->size().height() - margins.top() - margins.bottom();
  if (!(area.height() > 0.0) || !(axis_h > 0.0)) return {0.0, kYTicks + 1};  // not laid out
  const double span = plot.y_hi - plot.y_lo;
  const double min_step = (plot.label_h + kLabelSlack) * span / area.height();
  const int fit = static_cast<int>(
      std::floor(axis_h / (plot.label_h + 2.0 * kLabelPadding + kLabelSlack)));
  return {min_step, std::max(fit, 2)};
}

void PlotsPanel::setYAxis(Plot& plot, double lo, double hi) {
  plot.y_lo = lo;
  plot.y_hi = hi;
  applyYAxis(plot);
}

void PlotsPanel::applyYAxis(Plot& plot) {
  // Changing the axis may lay the chart out at once and so come back here (plotAreaChanged):
  // then once more afterwards, with the newest size.
  if (plot.applying) {
    plot.apply_again = true;
    return;
  }
  plot.applying = true;
  for (int pass = 0; pass < 3; ++pass) {
    plot.apply_again = false;
    const double lo = plot.y_lo, hi = plot.y_hi;
    // At most kYTicks intervals, and no more labels than the chart's height holds: in a short
    // chart a coarser step (a 1-2-5 one still).
    const auto [min_step, max_labels] = yLabelRoom(plot);
    double step = niceStep(hi - lo, kYTicks);
    for (int k = 0; k < 40; ++k) {
      const auto n = ticks(lo, hi + kTopNudge * step, step, kAnchorNudge * step).size();
      if (step >= min_step && static_cast<int>(n) <= max_labels) break;
      step = niceStep(1.5 * step, 1);  // the next 1-2-5 step
    }
    setYTicks(plot, step);
    if (!plot.apply_again) break;
  }
  plot.applying = false;
}

void PlotsPanel::setYTicks(Plot& plot, double step) {
  const double lo = plot.y_lo, hi = plot.y_hi;
  const double top = hi + kTopNudge * step;
  if (plot.y->min() != lo || plot.y->max() != top) plot.y->setRange(lo, top);
  if (plot.y->tickInterval() != step) plot.y->setTickInterval(step);
  if (plot.y->tickAnchor() != kAnchorNudge * step) plot.y->setTickAnchor(kAnchorNudge * step);
  const QString format = labelFormat(step);
  if (plot.y->labelFormat() != format) plot.y->setLabelFormat(format);
  const QString title = plot.quantity + " [" + plot.unit + "]";
  if (plot.y->titleText() != title) plot.y->setTitleText(title);
}

void PlotsPanel::setXRange(double lo, double hi) {
  x_lo_ = lo;
  x_hi_ = hi;
  const double step = niceStep(hi - lo, kXTicks);
  const QString format = labelFormat(step);
  for (Plot& plot : plots_) {
    if (plot.x->min() != lo || plot.x->max() != hi) plot.x->setRange(lo, hi);
    if (plot.x->tickInterval() != step) plot.x->setTickInterval(step);
    if (plot.x->tickAnchor() != kAnchorNudge * step) plot.x->setTickAnchor(kAnchorNudge * step);
    if (plot.x->labelFormat() != format) plot.x->setLabelFormat(format);
  }
}

void PlotsPanel::fill(Plot& plot, const std::vector<Sample>& history, bool replay) {
  // The extremes first (finite values only: +inf clearance is "nothing near"), for the unit.
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (const SeriesSpec& spec : plot.specs) {
    if (spec.replay_only && !replay) continue;
    for (const Sample& s : history) {
      const double y = spec.value(s);
      if (!std::isfinite(y)) continue;
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
  }
  if (plot.ms_switch) {
    // The stage times: in ms from 1000 µs on, never as 1.5e+03.
    const bool ms = hi >= kMsFromUs;
    plot.scale = ms ? 1.0 / kMsFromUs : 1.0;
    plot.unit = ms ? "ms" : "µs";
    plot.decimals = ms ? 2 : 0;
  }
  // The range: what is there, with a margin; zero included; defaults when empty or all zero.
  const bool empty = !(lo <= hi);
  const double scale = plot.scale;
  lo *= scale;
  hi *= scale;
  const double min_span = plot.min_span * scale;
  if (!empty) {
    switch (plot.range) {
      case Range::kSigned:
        lo = std::min(lo, 0.0);
        hi = std::max(hi, 0.0);
        break;
      case Range::kSymmetric: {
        const double m = std::max(std::abs(lo), std::abs(hi));
        lo = -m;
        hi = m;
        break;
      }
      case Range::kNonNegative:
        lo = 0.0;
        hi = std::max(hi, 0.0);
        break;
    }
    if (plot.cap > 0.0) hi = std::min(hi, plot.cap);
  }
  if (empty || hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    lo = plot.default_lo;
    hi = plot.default_hi;
  } else {
    const double pad = 0.06 * (hi - lo);
    if (lo < 0.0) lo -= pad;
    if (hi > 0.0) hi += pad;
    if (hi - lo < min_span) {
      if (plot.range == Range::kSymmetric) {
        lo = -min_span / 2;
        hi = min_span / 2;
      } else if (lo >= 0.0) {
        hi = lo + min_span;
      } else if (hi <= 0.0) {
        lo = hi - min_span;
      } else {
        const double grow = (min_span - (hi - lo)) / 2;
        lo -= grow;
        hi += grow;
      }
    }
  }
  setYAxis(plot, lo, hi);

  // The points; +inf (nothing near) a plot's height above the top, so the line runs off the
  // scale there instead of joining the finite values across the gap.
  const double off_scale = hi + (hi - lo);
  for (size_t i = 0; i < plot.series.size(); ++i) {
    const SeriesSpec& spec = plot.specs[i];
    QLineSeries* series = plot.series[i];
    const bool shown = !spec.replay_only || replay;
    if (series->isVisible() != shown) {
      series->setVisible(shown);
      for (QLegendMarker* m : plot.chart->legend()->markers(series)) m->setVisible(shown);
    }
    QList<QPointF> points;
    if (shown) {
      points.reserve(static_cast<qsizetype>(history.size()));
      for (const Sample& s : history) {
        const double y = spec.value(s);
        if (std::isfinite(y)) {
          points.append(QPointF(s.t_s, y * scale));
        } else if (std::isinf(y) && y > 0 && !plot.infinite_text.isEmpty()) {
          points.append(QPointF(s.t_s, off_scale));
        }
      }
    }
    if (!points.isEmpty() || series->count() > 0) series->replace(points);  // one update a series
  }
}

void PlotsPanel::display(const SnapshotPtr& snapshot) {
  shown_ = snapshot;
  static const std::vector<Sample> kNone;
  const std::vector<Sample>& h = snapshot ? snapshot->history : kNone;
  const bool replay = std::any_of(h.begin(), h.end(),
                                  [](const Sample& s) { return s.recorded_command.has_value(); });
  for (Plot& plot : plots_) fill(plot, h, replay);
  const double t = h.empty() ? 0.0 : h.back().t_s;
  setXRange(std::max(0.0, t - kWindowS), std::max(kWindowS, t));
  if (hover_plot_ >= 0) hover(hover_plot_, hover_pos_);
}

void PlotsPanel::addSnapshot(const SnapshotPtr& snapshot) {
  if (!snapshot) return;
  latest_ = snapshot;
  if (!paused_) display(snapshot);
}

int PlotsPanel::samples() const {
  return plots_.empty() || plots_[0].series.empty() ? 0 : plots_[0].series[0]->count();
}

void PlotsPanel::setPaused(bool paused) {
  if (pause_->isChecked() != paused) {
    const QSignalBlocker block(pause_);
    pause_->setChecked(paused);
  }
  if (paused == paused_) return;
  paused_ = paused;
  dragging_ = false;
  pause_->setIcon(style()->standardIcon(paused ? QStyle::SP_MediaPlay : QStyle::SP_MediaPause));
  const QString title = paused ? tr("t [s]  (paused: wheel zooms, drag pans)") : tr("t [s]");
  for (Plot& plot : plots_) {
    plot.x->setTitleText(title);
    if (paused) {
      plot.view->viewport()->setCursor(Qt::OpenHandCursor);
    } else {
      plot.view->viewport()->unsetCursor();
    }
  }
  if (paused) {
    frozen_lo_ = x_lo_;
    frozen_hi_ = x_hi_;
  } else {
    display(latest_);
  }
}

QChartView* PlotsPanel::chartView(int plot) const { return plots_.at(plot).view; }

std::pair<double, double> PlotsPanel::xRange(int plot) const {
  return {plots_.at(plot).x->min(), plots_.at(plot).x->max()};
}

std::pair<double, double> PlotsPanel::yRange(int plot) const {
  return {plots_.at(plot).y->min(), plots_.at(plot).y->max()};
}

double PlotsPanel::xTickInterval(int plot) const { return plots_.at(plot).x->tickInterval(); }
double PlotsPanel::yTickInterval(int plot) const { return plots_.at(plot).y->tickInterval(); }
QString PlotsPanel::xTitle(int plot) const { return plots_.at(plot).x->titleText(); }
QString PlotsPanel::yTitle(int plot) const { return plots_.at(plot).y->titleText(); }

QStringList PlotsPanel::yTickLabels(int plot) const {
  // As Qt Charts makes them (ChartAxisElement::createValueLabels, dynamic ticks).
  const QValueAxis* y = plots_.at(plot).y;
  const double lo = y->min(), hi = y->max(), step = y->tickInterval(), anchor = y->tickAnchor();
  const QByteArray format = y->labelFormat().toLatin1();
  QStringList labels;
  for (const double v : ticks(lo, hi, step, anchor)) labels << QString::asprintf(format, v);
  return labels;
}

QStringList PlotsPanel::seriesNames(int plot) const {
  QStringList names;
  for (const SeriesSpec& spec : plots_.at(plot).specs) names << spec.name;
  return names;
}

int PlotsPanel::seriesIndex(int plot, const QString& name) const {
  const auto& specs = plots_.at(plot).specs;
  for (size_t i = 0; i < specs.size(); ++i) {
    if (specs[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int PlotsPanel::seriesPoints(int plot, const QString& name) const {
  const int i = seriesIndex(plot, name);
  return i < 0 ? -1 : plots_.at(plot).series[static_cast<size_t>(i)]->count();
}

bool PlotsPanel::seriesShown(int plot, const QString& name) const {
  const int i = seriesIndex(plot, name);
  return i >= 0 && plots_.at(plot).series[static_cast<size_t>(i)]->isVisible();
}

bool PlotsPanel::timeAt(int plot, QPoint viewport_pos, double& t) const {
  const Plot& p = plots_.at(plot);
  const QPointF c = p.chart->mapFromScene(p.view->mapToScene(viewport_pos));
  const QRectF area = p.chart->plotArea();
  if (area.width() <= 0.0) return false;
  t = x_lo_ + (c.x() - area.left()) / area.width() * (x_hi_ - x_lo_);
  return area.contains(c);
}

QString PlotsPanel::readoutText(int plot, double t, QString* html) const {
  const Plot& p = plots_.at(plot);
  const std::vector<Sample>* h = shown_ ? &shown_->history : nullptr;
  QString head;
  std::vector<std::pair<int, QString>> values;  // series, value
  if (!h || h->empty()) {
    head = tr("t %1 s: no samples").arg(fixed(t, 2));
  } else {
    // The sample nearest t.
    auto it = std::lower_bound(h->begin(), h->end(), t,
                               [](const Sample& s, double v) { return s.t_s < v; });
    if (it == h->end() || (it != h->begin() && t - std::prev(it)->t_s < it->t_s - t)) --it;
    const Sample& s = *it;
    if (std::abs(s.t_s - t) > kReadoutReachS) {
      head = tr("t %1 s: no sample").arg(fixed(t, 2));
    } else {
      head = tr("t %1 s").arg(fixed(s.t_s, 2));
      for (size_t i = 0; i < p.specs.size(); ++i) {
        if (!p.series[i]->isVisible()) continue;
        const double v = p.specs[i].value(s);
        QString value;
        if (std::isfinite(v)) {
          value = fixed(v * p.scale, p.decimals) + " " + p.unit;
        } else {
          value = std::isinf(v) && v > 0 && !p.infinite_text.isEmpty() ? p.infinite_text
                                                                       : QStringLiteral("–");
        }
        values.emplace_back(static_cast<int>(i), value);
      }
    }
  }
  QStringList lines{head};
  for (const auto& [i, value] : values)
    lines << p.specs[static_cast<size_t>(i)].name + "  " + value;
  if (html) {
    *html = "<b>" + head.toHtmlEscaped() + "</b><table cellspacing=0 cellpadding=0>";
    for (const auto& [i, value] : values) {
      const SeriesSpec& spec = p.specs[static_cast<size_t>(i)];
      *html += QStringLiteral("<tr><td style=\"color:%1\">%2&nbsp;&nbsp;</td>"
                              "<td align=right>%3</td></tr>")
                   .arg(spec.colour.darker(120).name(), spec.name.toHtmlEscaped(),
                        value.toHtmlEscaped());
    }
    *html += "</table>";
  }
  return lines.join('\n');
}

QString PlotsPanel::readoutAt(int plot, QPoint viewport_pos) const {
  double t = 0.0;
  if (!timeAt(plot, viewport_pos, t)) return {};
  return readoutText(plot, t);
}

QString PlotsPanel::readout(int plot) const {
  const Plot& p = plots_.at(plot);
  return p.box->isVisible() ? p.readout : QString();
}

void PlotsPanel::hover(int plot, QPoint viewport_pos) {
  hover_plot_ = plot;
  hover_pos_ = viewport_pos;
  double t = 0.0;
  if (!timeAt(plot, viewport_pos, t)) {
    for (Plot& p : plots_) {
      p.cursor->hide();
      p.box->hide();
    }
    return;
  }
  // A cursor on every plot at that time (the time axis is common), the values on this one.
  for (size_t i = 0; i < plots_.size(); ++i) {
    Plot& p = plots_[i];
    const QRectF area = p.chart->plotArea();
    const double x = area.left() + (t - x_lo_) / (x_hi_ - x_lo_) * area.width();
    p.cursor->setLine(x, area.top(), x, area.bottom());
    p.cursor->show();
    if (static_cast<int>(i) != plot) {
      p.box->hide();
      continue;
    }
    QString html;
    p.readout = readoutText(plot, t, &html);
    p.text->setHtml(html);
    const QRectF text = p.text->boundingRect();
    const double w = text.width(), hgt = text.height();
    double bx = x + 8;
    if (bx + w > area.right()) bx = x - 8 - w;
    bx = std::max(bx, area.left());
    p.box->setRect(0, 0, w, hgt);
    p.box->setPos(bx, area.top() + 2);
    p.box->show();
  }
}

void PlotsPanel::unhover() {
  hover_plot_ = -1;
  for (Plot& p : plots_) {
    p.cursor->hide();
    p.box->hide();
  }
}

void PlotsPanel::setPausedRange(double lo, double hi) {
  const double span = std::min(hi - lo, frozen_hi_ - frozen_lo_);
  if (lo < frozen_lo_) lo = frozen_lo_;
  hi = lo + span;
  if (hi > frozen_hi_) {
    hi = frozen_hi_;
    lo = hi - span;
  }
  setXRange(lo, hi);
  if (hover_plot_ >= 0) hover(hover_plot_, hover_pos_);
}

void PlotsPanel::zoom(int plot, QPoint viewport_pos, double wheel_steps) {
  if (!paused_ || wheel_steps == 0.0) return;
  double t = 0.0;
  timeAt(plot, viewport_pos, t);
  t = std::clamp(t, x_lo_, x_hi_);
  const double span = x_hi_ - x_lo_;
  const double wanted = std::clamp(span * std::pow(0.8, wheel_steps), kMinZoomSpanS,
                                   frozen_hi_ - frozen_lo_);
  const double lo = t - (t - x_lo_) * wanted / span;  // the time under the pointer stays put
  setPausedRange(lo, lo + wanted);
}

void PlotsPanel::startDrag(int /*plot*/, QPoint viewport_pos) {
  dragging_ = true;
  drag_from_ = viewport_pos;
  drag_lo_ = x_lo_;
  drag_hi_ = x_hi_;
  for (Plot& p : plots_) p.view->viewport()->setCursor(Qt::ClosedHandCursor);
}

void PlotsPanel::drag(int plot, QPoint viewport_pos) {
  if (!paused_ || !dragging_) return;
  const double width = plots_.at(plot).chart->plotArea().width();
  if (width <= 0.0) return;
  const double dt = -(viewport_pos.x() - drag_from_.x()) / width * (drag_hi_ - drag_lo_);
  setPausedRange(drag_lo_ + dt, drag_hi_ + dt);
}

void PlotsPanel::resetZoom() {
  if (paused_) setPausedRange(frozen_lo_, frozen_hi_);
}

}  // namespace colav::gui
