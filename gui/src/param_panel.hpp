#pragma once

#include <QWidget>

#include <functional>
#include <vector>

#include "colav/core/params.hpp"
#include "meta_types.hpp"

class QLabel;

namespace colav::gui {

/// Every planner parameter, built from the core's parameter table (never by hand): a slider and
/// a spin box (a choice for enums, a text field for sectors), the unit, the description as a
/// tooltip and a reset button, grouped as the table groups them, in its order. Values that
/// differ from the baseline (the scenario's parameters) are shown in bold.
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

 public slots:
  void resetAll();

 signals:
  /// The user changed a parameter: the whole set, checked by the core's rules.
  void paramsChanged(const colav::core::Params& params);
  /// A value the core refused, with why.
  void problem(QString message);

 private:
  struct Row {
    const core::ParamSpec* spec = nullptr;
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
};

}  // namespace colav::gui
