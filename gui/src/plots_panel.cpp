#include "plots_panel.hpp"

#include <QChart>
#include <QChartView>
#include <QGridLayout>
#include <QLineSeries>
#include <QValueAxis>

#include <algorithm>
#include <cmath>

namespace colav::gui {

PlotsPanel::PlotsPanel(QWidget* parent) : QWidget(parent) {
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(0, 0, 0, 0);
  plots_.push_back(makePlot(tr("speed"), "m/s", {tr("commanded v"), tr("actual v")}));
  plots_.push_back(makePlot(tr("turn rate"), "rad/s", {tr("commanded ω"), tr("actual ω")}));
  plots_.push_back(makePlot(tr("clearance (simulator)"), "m", {tr("clearance")}));
  plots_.push_back(makePlot(tr("planner stages"), "µs",
                            {tr("grid"), tr("search"), tr("smoothing"), tr("command")}));
  for (size_t i = 0; i < plots_.size(); ++i) {
    auto* view = new QChartView(plots_[i].chart, this);
    view->setRenderHint(QPainter::Antialiasing);
    view->setMinimumSize(240, 150);
    grid->addWidget(view, static_cast<int>(i / 2), static_cast<int>(i % 2));
  }
}

PlotsPanel::Plot PlotsPanel::makePlot(const QString& title, const QString& unit,
                                      const std::vector<QString>& names) {
  Plot p;
  p.chart = new QChart;
  p.chart->setTitle(title + " [" + unit + "]");
  QFont small = p.chart->font();
  small.setPointSizeF(7.5);
  p.chart->legend()->setAlignment(Qt::AlignBottom);
  p.chart->setMargins(QMargins(2, 2, 2, 2));
  p.x = new QValueAxis;
  p.x->setLabelFormat("%.0f s");
  p.x->setLabelsFont(small);
  p.x->setTickCount(5);
  p.y = new QValueAxis;
  p.y->setLabelFormat("%.3g");
  p.y->setLabelsFont(small);
  p.y->setTickCount(4);
  p.chart->legend()->setFont(small);
  p.chart->addAxis(p.x, Qt::AlignBottom);
  p.chart->addAxis(p.y, Qt::AlignLeft);
  for (const QString& n : names) {
    auto* s = new QLineSeries;
    s->setName(n);
    p.chart->addSeries(s);
    s->attachAxis(p.x);
    s->attachAxis(p.y);
    p.series.push_back(s);
  }
  return p;
}

void PlotsPanel::fill(Plot& plot, const std::vector<Sample>& history,
                      const std::vector<double (*)(const Sample&)>& values) {
  double lo = 0.0, hi = 0.0;
  for (size_t i = 0; i < plot.series.size() && i < values.size(); ++i) {
    QList<QPointF> points;
    points.reserve(static_cast<qsizetype>(history.size()));
    for (const Sample& s : history) {
      const double y = values[i](s);
      if (!std::isfinite(y)) continue;
      points.append(QPointF(s.t_s, y));
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    plot.series[i]->replace(points);  // one update a series, not one a point
  }
  const double t = history.empty() ? 0.0 : history.back().t_s;
  plot.x->setRange(std::max(0.0, t - kWindowS), std::max(kWindowS, t));
  const double pad = 0.08 * std::max(hi - lo, 1e-3);
  plot.y->setRange(lo - pad, hi + pad);
}

void PlotsPanel::addSnapshot(const SnapshotPtr& snapshot) {
  if (!snapshot) return;
  const auto& h = snapshot->history;
  fill(plots_[0], h, {[](const Sample& s) { return s.command.v; },
                      [](const Sample& s) { return s.velocity.v; }});
  fill(plots_[1], h, {[](const Sample& s) { return s.command.omega; },
                      [](const Sample& s) { return s.velocity.omega; }});
  // Beyond 2 m (or nothing near) the plot shows 2 m: the interesting part is near zero.
  fill(plots_[2], h, {[](const Sample& s) {
         return std::isfinite(s.clearance_m) ? std::min(s.clearance_m, 2.0) : 2.0;
       }});
  fill(plots_[3], h, {[](const Sample& s) { return s.times.grid_us; },
                      [](const Sample& s) { return s.times.search_us; },
                      [](const Sample& s) { return s.times.smooth_us; },
                      [](const Sample& s) { return s.times.command_us; }});
}

int PlotsPanel::samples() const {
  return plots_.empty() || plots_[0].series.empty() ? 0 : plots_[0].series[0]->count();
}

}  // namespace colav::gui
