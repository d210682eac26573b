// The Plots panel, offscreen: 1-2-5 ticks, units, ranges, the readout, pause and zoom, replays.
#include <QApplication>
#include <QChart>
#include <QChartView>
#include <QDir>
#include <QElapsedTimer>
#include <QGraphicsScene>
#include <QGraphicsTextItem>
#include <QImage>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QRegularExpression>
#include <QSet>
#include <QTest>
#include <QToolButton>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "plots_panel.hpp"

using colav::gui::niceStep;
using colav::gui::PlotsPanel;
using colav::gui::Sample;
using colav::gui::Snapshot;
using colav::gui::SnapshotPtr;
using colav::gui::stepDecimals;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A snapshot whose history runs from t0 to t1 at 10 Hz, each sample made by `make`.
SnapshotPtr history(double t0, double t1, const std::function<void(Sample&)>& make) {
  auto s = std::make_shared<Snapshot>();
  for (int i = 0;; ++i) {
    const double t = t0 + 0.1 * i;
    if (t > t1 + 1e-9) break;
    Sample sample;
    sample.t_s = t;
    make(sample);
    s->history.push_back(sample);
  }
  s->t_s = s->history.empty() ? 0.0 : s->history.back().t_s;
  return s;
}

/// A drive-like history: speed and turn rate like sines, a clearance that dips (and +inf when
/// nothing is near), stage times of some hundred µs.
void driving(Sample& s) {
  const double t = s.t_s;
  s.command.v = 0.6 + 0.3 * std::sin(0.5 * t);
  s.velocity.v = 0.6 + 0.3 * std::sin(0.5 * t - 0.4);
  s.command.omega = 0.8 * std::sin(0.3 * t);
  s.velocity.omega = 0.8 * std::sin(0.3 * t - 0.3);
  s.clearance_m = std::fmod(t, 9.0) > 7.0 ? kInf : 0.3 + 0.5 * std::abs(std::sin(0.4 * t));
  s.times.grid_us = 120 + 30 * std::sin(t);
  s.times.search_us = 340 + 120 * std::abs(std::sin(0.7 * t));
  s.times.smooth_us = 60 + 10 * std::cos(t);
  s.times.command_us = 15;
}

/// Whether `step` is 1, 2 or 5 times a power of ten.
bool oneTwoFive(double step) {
  if (!(step > 0.0) || !std::isfinite(step)) return false;
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (std::abs(mantissa - m) < 1e-9 * m) return true;
  }
  return false;
}

/// The next smaller 1-2-5 step.
double smallerStep(double step) {
  const double e = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double m = std::round(step / e);
  return m == 1.0 ? 0.5 * e : (m == 2.0 ? e : 2.0 * e);
}

/// The viewport point over the middle of plot i's plot area, at fraction fx of its width.
QPoint plotPoint(const PlotsPanel& panel, int plot, double fx = 0.5) {
  QChartView* view = panel.chartView(plot);
  const QRectF area = view->chart()->plotArea();
  const QPointF chart_point(area.left() + fx * area.width(), area.center().y());
  return view->mapFromScene(view->chart()->mapToScene(chart_point));
}

void wheel(QWidget* viewport, QPoint pos, int delta) {
  QWheelEvent e(QPointF(pos), QPointF(viewport->mapToGlobal(pos)), QPoint(), QPoint(0, delta),
                Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(viewport, &e);
}

bool showPanel(PlotsPanel& panel, int w, int h) {
  panel.resize(w, h);
  panel.show();
  if (!QTest::qWaitForWindowExposed(&panel)) return false;
  QApplication::processEvents();
  return true;
}

/// Lets the charts lay themselves out again (a tick change asks for another pass).
void settle() {
  for (int k = 0; k < 4; ++k) QApplication::processEvents();
}

/// A y tick label as the chart draws it: its text and its box (scene coordinates).
struct DrawnLabel {
  QString text;
  QRectF box;
};

/// The y tick labels plot i draws now, bottom to top: the visible, upright, non-empty texts left
/// of the plot area (the axis title is rotated, the legend and the readout are right of it or
/// inside).
std::vector<DrawnLabel> drawnYLabels(const PlotsPanel& panel, int plot) {
  const QChartView* view = panel.chartView(plot);
  const QChart* chart = view->chart();
  const QRectF area = chart->mapRectToScene(chart->plotArea());
  std::vector<DrawnLabel> labels;
  for (QGraphicsItem* item : view->scene()->items()) {
    const auto* text = qgraphicsitem_cast<QGraphicsTextItem*>(item);
    if (!text || !text->isVisible() || text->rotation() != 0.0) continue;
    if (text->toPlainText().isEmpty()) continue;  // the chart's (empty) title
    const QRectF box = text->sceneBoundingRect();
    if (box.right() > area.left() + 1.0) continue;
    const double y = box.center().y();
    if (y < area.top() - box.height() || y > area.bottom() + box.height()) continue;
    labels.push_back({text->toPlainText(), box});
  }
  std::sort(labels.begin(), labels.end(), [](const DrawnLabel& a, const DrawnLabel& b) {
    return a.box.center().y() > b.box.center().y();
  });
  return labels;
}

/// Why plot i's y tick labels do not read well (empty: they do): every label yTickLabels names
/// drawn, whole (not elided to "..."), none over another.
QString yLabelTrouble(const PlotsPanel& panel, int plot) {
  const std::vector<DrawnLabel> drawn = drawnYLabels(panel, plot);
  QStringList texts;
  for (const DrawnLabel& l : drawn) texts << l.text;
  const QStringList wanted = panel.yTickLabels(plot);
  const QString what = QString("plot %1 (%2 px): drawn [%3], wanted [%4]")
                           .arg(plot)
                           .arg(panel.chartView(plot)->height())
                           .arg(texts.join(", "), wanted.join(", "));
  for (size_t k = 0; k < drawn.size(); ++k) {
    const QString& text = drawn[k].text;
    if (text.contains("...") || text.contains(QChar(0x2026))) return "elided: " + what;
    if (k > 0 && drawn[k].box.bottom() > drawn[k - 1].box.top() + 0.5) {
      return "overlapping: " + what;
    }
  }
  if (wanted.size() < 2) return "fewer than two ticks: " + what;
  if (texts != wanted) return "not as wanted: " + what;
  return {};
}

}  // namespace

class PlotsTest : public QObject {
  Q_OBJECT

 private slots:
  void niceStepsAreOneTwoFive() {
    int checked = 0;
    for (int max_ticks = 1; max_ticks <= 12; ++max_ticks) {
      for (int k = -300; k <= 300; ++k) {
        // Spans over twelve decades, on a grid that hits round numbers and everything between.
        for (const double span : {std::pow(10.0, k / 50.0), std::pow(10.0, k / 50.0) * 1.000001,
                                  k * 0.1 + 30.1, 2.0 * max_ticks * std::pow(10.0, k / 100)}) {
          if (!(span > 0.0)) continue;
          const double step = niceStep(span, max_ticks);
          QVERIFY2(oneTwoFive(step), qPrintable(QString("span %1 ticks %2: step %3")
                                                    .arg(span, 0, 'g', 17)
                                                    .arg(max_ticks)
                                                    .arg(step, 0, 'g', 17)));
          QVERIFY2(
              span / step <= max_ticks * (1 + 1e-9),
              qPrintable(QString("span %1 ticks %2: step %3").arg(span).arg(max_ticks).arg(step)));
          // The smallest such: one step finer would need more ticks.
          QVERIFY2(span / smallerStep(step) > max_ticks * (1 - 1e-9),
                   qPrintable(QString("span %1 ticks %2: step %3 is not the finest")
                                  .arg(span).arg(max_ticks).arg(step)));
          ++checked;
        }
      }
    }
    QVERIFY(checked > 20000);
    QCOMPARE(niceStep(20.0, 4), 5.0);
    QCOMPARE(niceStep(1.0, 5), 0.2);
    QCOMPARE(niceStep(1.0, 10), 0.1);
    QCOMPARE(niceStep(7.0, 5), 2.0);
    // Nonsense spans get a usable step, not a zero or a NaN.
    for (const double span : {0.0, -1.0, kInf, std::nan("")}) QCOMPARE(niceStep(span, 5), 1.0);
    QCOMPARE(niceStep(10.0, 0), 10.0);
    QCOMPARE(stepDecimals(5.0), 0);
    QCOMPARE(stepDecimals(1.0), 0);
    QCOMPARE(stepDecimals(0.1), 1);
    QCOMPARE(stepDecimals(0.2), 1);
    QCOMPARE(stepDecimals(0.05), 2);
  }

  void axesHaveUnitsAndOneTwoFiveTicks() {
    PlotsPanel panel;
    panel.addSnapshot(history(10.0, 30.0, driving));
    const QStringList titles{"v [m/s]", "ω [rad/s]", "clearance [m]", "time [µs]"};
    for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
      QCOMPARE(panel.xTitle(i), QString("t [s]"));
      QCOMPARE(panel.yTitle(i), titles[i]);
      QVERIFY(oneTwoFive(panel.xTickInterval(i)));
      QVERIFY2(oneTwoFive(panel.yTickInterval(i)),
               qPrintable(QString::number(panel.yTickInterval(i))));
      const auto [lo, hi] = panel.yRange(i);
      const double intervals = (hi - lo) / panel.yTickInterval(i);
      QVERIFY2(intervals >= 1.5 && intervals <= 5.0 + 1e-6, qPrintable(QString::number(intervals)));
      const QStringList labels = panel.yTickLabels(i);
      QVERIFY2(labels.size() >= 2, qPrintable(labels.join(' ')));
      for (const QString& l : labels) {
        QVERIFY2(!l.contains('e') && l != "-0" && !l.startsWith("-0.0"), qPrintable(l));
      }
    }
    // 20 s of time: ticks 5 s apart.
    QCOMPARE(panel.xRange(0).first, 10.0);
    QCOMPARE(panel.xRange(0).second, 30.0);
    QCOMPARE(panel.xTickInterval(0), 5.0);
    // Speeds and turn rates: the turn rate symmetric, zero among the speed's values.
    const auto [wlo, whi] = panel.yRange(PlotsPanel::kTurnRate);
    QVERIFY(std::abs(wlo + whi) < 1e-3 * (whi - wlo));
    QVERIFY(whi >= 0.8 && whi < 1.2);
    const auto [vlo, vhi] = panel.yRange(PlotsPanel::kSpeed);
    QVERIFY(vlo <= 0.0 && vhi >= 0.9 && vhi < 1.2);
    // Ranges across zero, with steps like 0.1 and 0.2 that doubles only approximate: the tick
    // at zero reads "0.0" (not "-0.0"), and the top tick is there (not lost to rounding).
    for (int k = 1; k <= 60; ++k) {
      const double a = 0.037 * k;
      panel.addSnapshot(history(0.0, 10.0, [a](Sample& s) {
        s.command.omega = a * std::sin(s.t_s);
        s.command.v = -a * (0.55 + 0.45 * std::sin(s.t_s));  // reversing: zero on top
      }));
      for (const int plot : {int{PlotsPanel::kTurnRate}, int{PlotsPanel::kSpeed}}) {
        const QStringList labels = panel.yTickLabels(plot);
        const QString zero = QString::number(0.0, 'f', stepDecimals(panel.yTickInterval(plot)));
        QVERIFY2(labels.contains(zero), qPrintable(QString("%1: %2").arg(a).arg(labels.join(' '))));
        QVERIFY2(!labels.contains("-" + zero), qPrintable(labels.join(' ')));
        // Symmetric about zero: as many ticks below as above.
        if (plot == PlotsPanel::kTurnRate) {
          QVERIFY2(labels.indexOf(zero) * 2 + 1 == labels.size(), qPrintable(labels.join(' ')));
        }
      }
    }
    // The accessible names, for screen readers and scripts.
    const QStringList names{"Plot: speed", "Plot: turn rate", "Plot: clearance",
                            "Plot: planner stages"};
    for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
      QCOMPARE(panel.chartView(i)->accessibleName(), names[i]);
    }
    QCOMPARE(panel.pauseButton()->accessibleName(), QString("Pause plots"));
  }

  void infiniteClearanceAndMillisecondStagesStartAtZero() {
    PlotsPanel panel;
    panel.addSnapshot(history(0.0, 12.0, [](Sample& s) {
      s.clearance_m = s.t_s < 6.0 ? kInf : 0.8;  // nothing near, then a wall 0.8 m off
      s.times.grid_us = 1500;
      s.times.search_us = 900;
    }));
    const auto [clo, chi] = panel.yRange(PlotsPanel::kClearance);
    QCOMPARE(clo, 0.0);
    QVERIFY2(std::isfinite(chi) && chi > 0.8 && chi < 1.5, qPrintable(QString::number(chi)));
    // Where nothing is near the line runs off the top of the scale (not across the gap).
    const auto* clearance = qobject_cast<QLineSeries*>(
        panel.chartView(PlotsPanel::kClearance)->chart()->series().at(0));
    QVERIFY(clearance);
    QCOMPARE(clearance->count(), 121);
    for (const QPointF& p : clearance->points()) {
      QVERIFY(std::isfinite(p.y()));
      QVERIFY2(p.x() < 6.0 - 1e-9 ? p.y() > chi : std::abs(p.y() - 0.8) < 1e-12,
               qPrintable(QString("%1: %2").arg(p.x()).arg(p.y())));
    }
    // Stage times of 1500 µs: in ms, from 0, plain numbers.
    const auto [slo, shi] = panel.yRange(PlotsPanel::kStages);
    QCOMPARE(slo, 0.0);
    QVERIFY2(shi > 1.5 && shi < 2.5, qPrintable(QString::number(shi)));
    QCOMPARE(panel.yTitle(PlotsPanel::kStages), QString("time [ms]"));
    const QStringList labels = panel.yTickLabels(PlotsPanel::kStages);
    QVERIFY2(labels.size() >= 3, qPrintable(labels.join(' ')));
    QCOMPARE(labels.first(), QString("0.0"));
    for (const QString& l : labels) QVERIFY2(!l.contains('e'), qPrintable(l));
    // And below 1000 µs, µs again, plain too.
    panel.addSnapshot(history(0.0, 12.0, [](Sample& s) { s.times.search_us = 640; }));
    QCOMPARE(panel.yTitle(PlotsPanel::kStages), QString("time [µs]"));
    const QStringList us = panel.yTickLabels(PlotsPanel::kStages);
    QVERIFY2(us.contains("600") && !us.join(' ').contains('e'), qPrintable(us.join(' ')));
    // All clearances +inf: still a range from 0.
    panel.addSnapshot(history(0.0, 12.0, [](Sample& s) { s.clearance_m = kInf; }));
    QCOMPARE(panel.yRange(PlotsPanel::kClearance).first, 0.0);
    QVERIFY(panel.yRange(PlotsPanel::kClearance).second > 0.1);
    QVERIFY(std::isfinite(panel.yRange(PlotsPanel::kClearance).second));
  }

  void emptyAndFlatHistoriesGetAUsefulRange() {
    PlotsPanel panel;
    for (const SnapshotPtr& s : {std::make_shared<const Snapshot>(),
                                 history(0.0, 5.0, [](Sample&) {})}) {
      panel.addSnapshot(s);
      for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
        const auto [lo, hi] = panel.yRange(i);
        QVERIFY2(std::isfinite(lo) && std::isfinite(hi) && hi - lo > 0.1,
                 qPrintable(QString("plot %1: %2..%3").arg(i).arg(lo).arg(hi)));
        QVERIFY(panel.yTickLabels(i).size() >= 2);
        const auto [xlo, xhi] = panel.xRange(i);
        QCOMPARE(xlo, 0.0);
        QCOMPARE(xhi, PlotsPanel::kWindowS);
      }
      // Signed quantities around zero, the others from it.
      QVERIFY(panel.yRange(PlotsPanel::kSpeed).first < -0.1);
      QVERIFY(panel.yRange(PlotsPanel::kSpeed).second > 0.1);
      QVERIFY(panel.yRange(PlotsPanel::kTurnRate).first < -0.1);
      QCOMPARE(panel.yRange(PlotsPanel::kClearance).first, 0.0);
      QCOMPARE(panel.yRange(PlotsPanel::kStages).first, 0.0);
    }
    // A flat nonzero value sits inside the range, not on its edge.
    panel.addSnapshot(history(0.0, 5.0, [](Sample& s) {
      s.command.v = s.velocity.v = 0.3;
      s.command.omega = s.velocity.omega = -0.4;
      s.clearance_m = 1.2;
      s.times.search_us = 250;
    }));
    QVERIFY(panel.yRange(PlotsPanel::kSpeed).second > 0.31);
    QVERIFY(panel.yRange(PlotsPanel::kTurnRate).first < -0.41);
    QVERIFY(panel.yRange(PlotsPanel::kClearance).second > 1.21);
    QVERIFY(panel.yRange(PlotsPanel::kStages).second > 251);
    QCOMPARE(panel.yRange(PlotsPanel::kClearance).first, 0.0);
  }

  void tickLabelsReadWellInEveryState() {
    // At t = 0 (no snapshot yet, then an empty one), flat zero, a drive, stage times in ms;
    // in the panel's usual sizes and its smallest: each chart's y labels whole and apart.
    const std::vector<std::pair<QString, SnapshotPtr>> states{
        {"none", nullptr},
        {"empty", std::make_shared<const Snapshot>()},
        {"zero", history(0.0, 5.0, [](Sample&) {})},
        {"driving", history(10.0, 30.0, driving)},
        {"ms", history(0.0, 12.0, [](Sample& s) {
           driving(s);
           s.times.search_us = 2400 + 900 * std::sin(s.t_s);
         })},
        {"reversing", history(0.0, 10.0, [](Sample& s) {
           s.command.v = s.velocity.v = -0.06 + 1.06 * std::abs(std::sin(0.2 * s.t_s));
           s.clearance_m = 0.2 + 0.75 * std::abs(std::sin(0.3 * s.t_s));
         })}};
    for (const QSize size : {QSize(1024, 260), QSize(1000, 242), QSize(1400, 420)}) {
      for (const auto& [name, snapshot] : states) {
        PlotsPanel panel;
        if (snapshot) panel.addSnapshot(snapshot);
        QVERIFY(showPanel(panel, size.width(), size.height()));
        settle();
        for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
          const QString trouble = yLabelTrouble(panel, i);
          QVERIFY2(trouble.isEmpty(), qPrintable(QString("%1 at %2x%3: %4")
                                                     .arg(name).arg(size.width())
                                                     .arg(size.height()).arg(trouble)));
        }
      }
    }
    // Shown first, the snapshots after: the same.
    PlotsPanel panel;
    QVERIFY(showPanel(panel, 1000, 242));
    for (const auto& [name, snapshot] : states) {
      if (snapshot) panel.addSnapshot(snapshot);
      settle();
      for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
        const QString trouble = yLabelTrouble(panel, i);
        QVERIFY2(trouble.isEmpty(), qPrintable(name + " after another: " + trouble));
      }
    }
    // Taller, the finer steps again (five intervals from 0 to 1 m, 0 to 100 µs).
    panel.addSnapshot(std::make_shared<const Snapshot>());
    settle();
    QCOMPARE(panel.yTickLabels(PlotsPanel::kClearance).size(), 3);
    panel.resize(1000, 600);
    settle();
    for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
      const QString trouble = yLabelTrouble(panel, i);
      QVERIFY2(trouble.isEmpty(), qPrintable("tall: " + trouble));
    }
    QCOMPARE(panel.yTickLabels(PlotsPanel::kClearance).size(), 6);
    QCOMPARE(panel.yTickLabels(PlotsPanel::kStages).size(), 6);
  }

  void thePlotAreaIsMostOfEachChart() {
    PlotsPanel panel;
    panel.addSnapshot(history(10.0, 30.0, driving));
    // In a 2×2 grid the panel asks for no more than about 260 px, yet each chart shows a plot.
    QVERIFY2(panel.minimumSizeHint().height() <= 260,
             qPrintable(QString::number(panel.minimumSizeHint().height())));
    QVERIFY(panel.sizeHint().height() <= 270);
    for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
      QVERIFY(panel.chartView(i)->minimumSizeHint().height() >= 100);
    }
    for (const int height : {260, panel.minimumSizeHint().height()}) {
      QVERIFY(showPanel(panel, 1100, height));
      for (int i = 0; i < PlotsPanel::kPlotCount; ++i) {
        const QChartView* view = panel.chartView(i);
        const double plot_h = view->chart()->plotArea().height();
        QVERIFY2(plot_h >= 0.5 * view->height(),
                 qPrintable(QString("plot %1 at %2: %3 of %4")
                                .arg(i).arg(height).arg(plot_h).arg(view->height())));
      }
    }
  }

  void hoveringReadsOutTheValuesUnderThePointer() {
    PlotsPanel panel;
    // The actual speed a ramp: 0 at 10 s, 1 m/s at 30 s.
    const auto ramp = [](Sample& s) {
      s.command.v = 0.5;
      s.velocity.v = 0.05 * (s.t_s - 10.0);
    };
    panel.addSnapshot(history(10.0, 30.0, ramp));
    QVERIFY(showPanel(panel, 1100, 260));
    QVERIFY(panel.readout(PlotsPanel::kSpeed).isEmpty());  // nothing before the pointer comes
    QChartView* view = panel.chartView(PlotsPanel::kSpeed);
    for (const double fx : {0.3, 0.7}) {
      const QPoint p = plotPoint(panel, PlotsPanel::kSpeed, fx);
      QTest::mouseMove(view->viewport(), p);
      QApplication::processEvents();
      const QString text = panel.readout(PlotsPanel::kSpeed);
      QVERIFY2(!text.isEmpty(), "no readout");
      QCOMPARE(text, panel.readoutAt(PlotsPanel::kSpeed, p));
      // The time there, by the chart's own mapping.
      const QPointF chart_p = view->chart()->mapFromScene(view->mapToScene(p));
      const double t = view->chart()->mapToValue(chart_p, view->chart()->series().first()).x();
      QVERIFY(t > 10.0 && t < 30.0);
      const QRegularExpression time_re("t ([0-9.]+) s");
      const auto tm = time_re.match(text);
      QVERIFY2(tm.hasMatch(), qPrintable(text));
      QVERIFY2(std::abs(tm.captured(1).toDouble() - t) <= 0.051, qPrintable(text));
      const QRegularExpression v_re("actual v +(-?[0-9.]+) m/s");
      const auto vm = v_re.match(text);
      QVERIFY2(vm.hasMatch(), qPrintable(text));
      QVERIFY2(std::abs(vm.captured(1).toDouble() - 0.05 * (t - 10.0)) <= 0.0051, qPrintable(text));
      QVERIFY2(text.contains("commanded v  0.50 m/s"), qPrintable(text));
      QVERIFY(!text.contains("recorded v"));  // not a replay
    }
    // The clearance with nothing near says so; outside the plot area there is no readout.
    panel.addSnapshot(history(10.0, 30.0, [](Sample& s) { s.clearance_m = kInf; }));
    const QString none = panel.readoutAt(PlotsPanel::kClearance,
                                         plotPoint(panel, PlotsPanel::kClearance, 0.5));
    QVERIFY2(none.contains("none near"), qPrintable(none));
    QVERIFY(panel.readoutAt(PlotsPanel::kSpeed, QPoint(1, 1)).isEmpty());
    // The pointer gone, the readout goes.
    QTest::mouseMove(panel.pauseButton());
    QApplication::processEvents();
    QVERIFY(panel.readout(PlotsPanel::kSpeed).isEmpty());
  }

  void pauseFreezesAndLetsTheWheelZoom() {
    PlotsPanel panel;
    panel.addSnapshot(history(10.0, 30.0, driving));
    QVERIFY(showPanel(panel, 1100, 260));
    QChartView* view = panel.chartView(PlotsPanel::kSpeed);
    const QPoint p = plotPoint(panel, PlotsPanel::kSpeed, 0.25);
    // Live, the wheel scrolls (whatever is around), it does not zoom.
    wheel(view->viewport(), p, 120);
    QCOMPARE(panel.xRange(0), std::make_pair(10.0, 30.0));

    QVERIFY(!panel.paused());
    QTest::mouseClick(panel.pauseButton(), Qt::LeftButton);
    QVERIFY(panel.paused());
    QVERIFY(panel.pauseButton()->isChecked());
    const int samples = panel.samples();
    panel.addSnapshot(history(30.0, 50.0, driving));  // the drive goes on
    QCOMPARE(panel.xRange(0), std::make_pair(10.0, 30.0));
    QCOMPARE(panel.samples(), samples);

    // The wheel zooms the time axis, about the pointer, on every plot.
    const double t_before = 10.0 + 0.25 * 20.0;
    wheel(view->viewport(), p, 120);
    const auto [lo, hi] = panel.xRange(0);
    QVERIFY2(hi - lo < 19.0 && hi - lo > 10.0, qPrintable(QString("%1..%2").arg(lo).arg(hi)));
    QVERIFY2(std::abs(lo + 0.25 * (hi - lo) - t_before) < 0.05,
             qPrintable(QString("%1..%2").arg(lo).arg(hi)));
    for (int i = 1; i < PlotsPanel::kPlotCount; ++i) QCOMPARE(panel.xRange(i), panel.xRange(0));
    QVERIFY(oneTwoFive(panel.xTickInterval(0)));
    for (int k = 0; k < 30; ++k) wheel(view->viewport(), p, 120);  // in as far as it goes
    QVERIFY(panel.xRange(0).second - panel.xRange(0).first >= PlotsPanel::kMinZoomSpanS - 1e-9);
    QVERIFY(panel.xRange(0).second - panel.xRange(0).first < 1.0);
    for (int k = 0; k < 30; ++k) wheel(view->viewport(), p, -120);  // out as far as it goes
    QCOMPARE(panel.xRange(0), std::make_pair(10.0, 30.0));
    wheel(view->viewport(), p, 240);

    // A drag pans: the pointer moved right shows earlier times.
    const auto before = panel.xRange(0);
    QTest::mousePress(view->viewport(), Qt::LeftButton, {}, p);
    QTest::mouseMove(view->viewport(), p + QPoint(60, 0));
    QTest::mouseRelease(view->viewport(), Qt::LeftButton, {}, p + QPoint(60, 0));
    const auto after = panel.xRange(0);
    QVERIFY2(after.first < before.first - 0.1,
             qPrintable(QString("%1 -> %2").arg(before.first).arg(after.first)));
    QVERIFY(std::abs((after.second - after.first) - (before.second - before.first)) < 1e-9);
    QVERIFY(after.first >= 10.0 - 1e-9);

    // Un-paused: the live last 20 s, the newest samples.
    QTest::mouseClick(panel.pauseButton(), Qt::LeftButton);
    QVERIFY(!panel.paused());
    QCOMPARE(panel.xRange(0), std::make_pair(30.0, 50.0));
    QCOMPARE(panel.xTitle(0), QString("t [s]"));
    QCOMPARE(panel.xTickInterval(0), 5.0);
    QVERIFY(panel.samples() == 201);
    wheel(view->viewport(), p, 120);
    QCOMPARE(panel.xRange(0), std::make_pair(30.0, 50.0));
  }

  void aReplayShowsTheRecordedCommandBesideTheNewOne() {
    PlotsPanel panel;
    panel.addSnapshot(history(0.0, 10.0, driving));
    QVERIFY(showPanel(panel, 1100, 260));
    for (const char* name : {"recorded v", "recorded ω"}) {
      const int plot = QString(name).endsWith('v') ? PlotsPanel::kSpeed : PlotsPanel::kTurnRate;
      QCOMPARE(panel.seriesPoints(plot, name), 0);
      QVERIFY(!panel.seriesShown(plot, name));
    }
    const auto legendShows = [&](int plot, const QString& name) {
      for (QLegendMarker* m : panel.chartView(plot)->chart()->legend()->markers()) {
        if (m->label() == name) return m->isVisible();
      }
      return false;
    };
    QVERIFY(!legendShows(PlotsPanel::kSpeed, "recorded v"));
    QVERIFY(legendShows(PlotsPanel::kSpeed, "commanded v"));

    panel.addSnapshot(history(0.0, 10.0, [](Sample& s) {
      driving(s);
      s.recorded_command = colav::core::Command{};
      s.recorded_command->v = 0.9;
      s.recorded_command->omega = -1.5;
    }));
    QCOMPARE(panel.seriesPoints(PlotsPanel::kSpeed, "recorded v"), 101);
    QCOMPARE(panel.seriesPoints(PlotsPanel::kTurnRate, "recorded ω"), 101);
    QVERIFY(panel.seriesShown(PlotsPanel::kSpeed, "recorded v"));
    QVERIFY(legendShows(PlotsPanel::kSpeed, "recorded v"));
    QVERIFY(legendShows(PlotsPanel::kTurnRate, "recorded ω"));
    // The range holds the recorded command too.
    QVERIFY(panel.yRange(PlotsPanel::kTurnRate).first < -1.5);
    const auto* recorded = qobject_cast<QLineSeries*>(
        panel.chartView(PlotsPanel::kSpeed)->chart()->series().at(2));
    QVERIFY(recorded && recorded->name() == "recorded v");
    QCOMPARE(recorded->pen().style(), Qt::DashLine);
    QCOMPARE(recorded->at(0).y(), 0.9);
    const QString text =
        panel.readoutAt(PlotsPanel::kSpeed, plotPoint(panel, PlotsPanel::kSpeed, 0.2));
    QVERIFY2(text.contains("recorded v  0.90 m/s"), qPrintable(text));

    // Back outside a replay: hidden again.
    panel.addSnapshot(history(0.0, 10.0, driving));
    QCOMPARE(panel.seriesPoints(PlotsPanel::kSpeed, "recorded v"), 0);
    QVERIFY(!legendShows(PlotsPanel::kSpeed, "recorded v"));
  }

  void addingASnapshotIsFast() {
    PlotsPanel panel;
    QVERIFY(showPanel(panel, 1100, 260));
    std::vector<SnapshotPtr> snapshots;
    for (int k = 0; k < 20; ++k) snapshots.push_back(history(k, k + 40.0, driving));  // 401 each
    QElapsedTimer timer;
    timer.start();
    for (int k = 0; k < 100; ++k) panel.addSnapshot(snapshots[static_cast<size_t>(k % 20)]);
    QApplication::processEvents();
    QVERIFY2(timer.elapsed() < 3000, qPrintable(QString::number(timer.elapsed())));
    QCOMPARE(panel.samples(), 401);
  }

  void thePictureReadsWell() {
    // For a person to look at: /tmp/plots.png (and with a readout, /tmp/plots_hover.png).
    PlotsPanel panel;
    panel.addSnapshot(history(12.0, 32.0, driving));
    QVERIFY(showPanel(panel, 1100, 260));
    const QImage image = panel.grab().toImage();
    QVERIFY(image.save(QDir::temp().filePath("plots.png")));
    QSet<QRgb> colours;
    for (int y = 0; y < image.height(); y += 2) {
      for (int x = 0; x < image.width(); x += 2) colours.insert(image.pixel(x, y));
    }
    QVERIFY2(colours.size() > 50, qPrintable(QString::number(colours.size())));
    QTest::mouseMove(panel.chartView(PlotsPanel::kStages)->viewport(),
                     plotPoint(panel, PlotsPanel::kStages, 0.6));
    QApplication::processEvents();
    QVERIFY(!panel.readout(PlotsPanel::kStages).isEmpty());
    QVERIFY(panel.grab().toImage().save(QDir::temp().filePath("plots_hover.png")));
    // A replay, paused and zoomed in, stage times in ms (/tmp/plots_replay.png).
    panel.addSnapshot(history(12.0, 32.0, [](Sample& s) {
      driving(s);
      s.recorded_command = colav::core::Command{};
      s.recorded_command->v = 0.55 + 0.35 * std::sin(0.5 * s.t_s + 0.3);
      s.recorded_command->omega = 0.6 * std::sin(0.3 * s.t_s + 0.5);
      s.times.search_us *= 4;
    }));
    QTest::mouseClick(panel.pauseButton(), Qt::LeftButton);
    QChartView* speed = panel.chartView(PlotsPanel::kSpeed);
    wheel(speed->viewport(), plotPoint(panel, PlotsPanel::kSpeed, 0.5), 360);
    QTest::mouseMove(speed->viewport(), plotPoint(panel, PlotsPanel::kSpeed, 0.4));
    QApplication::processEvents();
    QVERIFY(panel.readout(PlotsPanel::kSpeed).contains("recorded v"));
    QVERIFY(panel.grab().toImage().save(QDir::temp().filePath("plots_replay.png")));
  }
};

QTEST_MAIN(PlotsTest)
#include "plots_test.moc"
