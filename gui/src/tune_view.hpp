#pragma once

#include <QString>
#include <QWidget>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "colav/core/result.hpp"

class QChart;
class QChartView;
class QLabel;
class QLineSeries;
class QScatterSeries;
class QValueAxis;

namespace colav::gui {

/// One line of a tune's evaluations.jsonl (colav-sim tune --out DIR).
struct TuneEvaluation {
  int index = 0;                    ///< "evaluation", from 1
  std::string phase;                ///< "base", "global", "local"
  std::optional<double> objective;  ///< none: the set was not driven (refused, null)
  bool feasible = false;            ///< every run as expected and no collision
  int runs = 0, met = 0, collisions = 0;
  int best_evaluation = 0;          ///< the best so far, as the tune judged it
  std::vector<std::pair<std::string, double>> params;  ///< the values searched
};

/// What `colav-sim tune --out DIR` wrote, as the studio shows it.
struct TuneOutput {
  std::filesystem::path folder;
  std::filesystem::path best_file;  ///< DIR/best.yaml
  /// best.yaml's header comment (how the set was found), its lines without "# ".
  std::string header;
  std::string objective;  ///< tune.json's "objective" (barn, barn2022, time); empty: unknown
  std::vector<TuneEvaluation> evaluations;
};

/// Reads a tune's folder: best.yaml (its header) and evaluations.jsonl (every line), and
/// tune.json when there. The error names the folder or the file, and the line, and what was
/// wrong; nothing is read in part.
[[nodiscard]] Result<TuneOutput> readTuneOutput(const std::filesystem::path& folder);

/// A tune's output: the header saying how the best set was found, and a plot of the objective
/// against the evaluations (each one a point, infeasible ones as red crosses, the best so far
/// as a line).
class TuneView : public QWidget {
  Q_OBJECT

 public:
  explicit TuneView(QWidget* parent = nullptr);
  ~TuneView() override;
  void setTune(const TuneOutput& tune);

  // For tests.
  [[nodiscard]] QChartView* chartView() const { return view_; }
  [[nodiscard]] QString headerText() const;
  [[nodiscard]] QString summaryText() const;
  /// Points of the feasible, the infeasible and the best-so-far series.
  [[nodiscard]] int feasiblePoints() const;
  [[nodiscard]] int infeasiblePoints() const;
  [[nodiscard]] std::vector<std::pair<double, double>> bestLine() const;
  [[nodiscard]] std::pair<double, double> yRange() const;
  [[nodiscard]] QString yTitle() const;

 private:
  QLabel* header_ = nullptr;
  QLabel* summary_ = nullptr;
  QChart* chart_ = nullptr;
  QChartView* view_ = nullptr;
  QScatterSeries* feasible_ = nullptr;
  QScatterSeries* infeasible_ = nullptr;
  QLineSeries* best_ = nullptr;
  QValueAxis* x_ = nullptr;
  QValueAxis* y_ = nullptr;
};

}  // namespace colav::gui
