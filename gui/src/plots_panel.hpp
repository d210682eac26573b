#pragma once

#include <QWidget>

#include <vector>

#include "snapshot.hpp"

class QChart;
class QLineSeries;
class QValueAxis;

namespace colav::gui {

/// The last seconds of the drive, plotted (Qt Charts): commanded and actual speed and turn rate,
/// the clearance the simulator measures, and each planner stage's time.
class PlotsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit PlotsPanel(QWidget* parent = nullptr);
  /// Shows the snapshot's history (the last seconds of the drive).
  void addSnapshot(const SnapshotPtr& snapshot);
  /// How many samples each plot holds now (for tests).
  [[nodiscard]] int samples() const;

  static constexpr double kWindowS = 20.0;

 private:
  struct Plot {
    QChart* chart = nullptr;
    QValueAxis* x = nullptr;
    QValueAxis* y = nullptr;
    std::vector<QLineSeries*> series;
  };
  Plot makePlot(const QString& title, const QString& unit, const std::vector<QString>& names);
  void fill(Plot& plot, const std::vector<Sample>& history,
            const std::vector<double (*)(const Sample&)>& values);

  std::vector<Plot> plots_;
};

}  // namespace colav::gui
