#pragma once

#include <QWidget>

#include <functional>
#include <vector>

#include "colav/core/params.hpp"
#include "meta_types.hpp"

class QFormLayout;
class QGroupBox;
class QLabel;
class QLineEdit;
class QScrollArea;
class QTimer;

namespace colav::gui {

/// Every planner parameter, built from the core's parameter table (never by hand): a slider and
/// a spin box (a choice for enums, a text field for sectors), the unit, the description as a
/// tooltip and a reset button, grouped as the table groups them, in its order. Values that
/// differ from the baseline (the scenario's parameters) are shown in bold. A typed value applies
/// when the person presses Enter or leaves the box, never keystroke by keystroke; a refused one
/// says why above the parameters and the old value comes back. The wheel scrolls the panel and
/// changes only a slider or box that has the focus. A filter box shows the parameters whose
/// name, group or description holds its text.
class ParamPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ParamPanel(QWidget* parent = nullptr);

  /// Shows `params`; `baseline` is what "reset" returns to. Emits nothing.
  void setParams(const core::Params& params, const core::Params& baseline);
  [[nodiscard]] const core::Params& params() const { return params_; }
  [[nodiscard]] const core::Params& baseline() const { return baseline_; }
  /// Sets one parameter as the user would (editor and all); false when the value is refused.
  bool setValue(std::string_view name, double value);
  /// The slider of a numeric parameter (for tests and keyboard focus), or nullptr.
  [[nodiscard]] QWidget* sliderFor(std::string_view name) const;
  /// The names of the parameters that differ from the baseline.
  [[nodiscard]] std::vector<std::string> changedNames() const;
  /// The spin box (or choice, or text field) of a parameter, or nullptr.
  [[nodiscard]] QWidget* editorFor(std::string_view name) const;
  /// Shows only the parameters whose name, group or description holds `text` (all: empty).
  void setFilter(const QString& text);
  /// How many parameters the filter shows.
  [[nodiscard]] int visibleCount() const;
  /// Announces values that differ from the scenario's (tuned in an earlier session) with a
  /// choice: keep them, or reset to the scenario's. Hidden by either choice.
  void announceTuned(const QStringList& names);
  /// The announcement as shown (empty: none), and the last refusal (for tests).
  [[nodiscard]] QString announcement() const;
  [[nodiscard]] QString problemText() const;
  /// The unit as shown: m/s², rad/s², °.
  [[nodiscard]] static QString typesetUnit(std::string_view unit);
  /// Decimals shown for a parameter: enough for its slider's step and its default.
  [[nodiscard]] static int decimalsFor(const core::ParamSpec& spec);
  /// A slider step: a 1-2-5 step of about a thousandth of the range.
  [[nodiscard]] static double stepFor(const core::ParamSpec& spec);
  /// The least width that shows every row whole (the filter and notices above them wrap).
  [[nodiscard]] int rowsMinimumWidth() const;

 public slots:
  void resetAll();

 signals:
  /// The user changed a parameter: the whole set, checked by the core's rules.
  void paramsChanged(const colav::core::Params& params);
  /// A value the core refused, with why.
  void problem(QString message);

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void showProblem(const QString& message);
  void refuseOutOfRange(const core::ParamSpec& spec, const QString& number);

  struct Row {
    const core::ParamSpec* spec = nullptr;
    QGroupBox* group = nullptr;
    QFormLayout* form = nullptr;
    QWidget* line = nullptr;
    QLabel* label = nullptr;
    QWidget* slider = nullptr;
    QWidget* editor = nullptr;
    std::function<void()> refresh;  // shows params_'s value without emitting
  };
  void apply(const core::ParamSpec& spec, const std::function<Status(core::Params&)>& change);
  void refreshAll();

  core::Params params_;
  core::Params baseline_;
  std::vector<Row> rows_;
  bool updating_ = false;
  QLineEdit* filter_ = nullptr;
  QWidget* rows_widget_ = nullptr;
  QScrollArea* scroll_ = nullptr;
  QLabel* none_ = nullptr;
  QLabel* problem_ = nullptr;
  QTimer* problem_timer_ = nullptr;
  QWidget* notice_ = nullptr;
  QLabel* notice_text_ = nullptr;
};

}  // namespace colav::gui
