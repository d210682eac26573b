#include "param_panel.hpp"
#include "plots_panel.hpp"  // niceStep: the 1-2-5 steps the plots' ticks use too

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QTimer>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <cmath>
#include <map>
#include <utility>

namespace colav::gui {
namespace {

constexpr int kSliderSteps = 1000;

QString qs(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<int>(s.size())); }

/// A number box (QDoubleSpinBox or QSpinBox) that lets a person type a value outside its range,
/// which Qt would swallow keystroke by keystroke, so that on Enter it is refused with the range
/// named.
template <class Box>
class Typed final : public Box {
 public:
  explicit Typed(QWidget* parent) : Box(parent) {
    QObject::connect(this->lineEdit(), &QLineEdit::textEdited, this,
                     [this](const QString& t) { typed_ = t; });
  }
  /// What the person typed last, before Qt put the value back (empty once taken).
  QString takeTyped() { return std::exchange(typed_, QString()); }
  QValidator::State validate(QString& text, int& pos) const override {
    const QValidator::State st = Box::validate(text, pos);
    return st == QValidator::Invalid && outOfRange(text) ? QValidator::Intermediate : st;
  }
  /// The number in a box's text, without its unit.
  [[nodiscard]] QString number(QString text) const {
    if (!this->suffix().isEmpty() && text.endsWith(this->suffix()))
      text.chop(this->suffix().size());
    return text.trimmed();
  }
  /// Whether `text` is a number outside the range.
  [[nodiscard]] bool outOfRange(const QString& text) const {
    bool ok = false;
    const double v = this->locale().toDouble(number(text), &ok);
    return ok && (v < this->minimum() || v > this->maximum());
  }

 private:
  QString typed_;
};
using TypedDoubleSpinBox = Typed<QDoubleSpinBox>;
using TypedSpinBox = Typed<QSpinBox>;

bool sameValue(const core::Params& a, const core::Params& b, const core::ParamSpec& spec) {
  return core::formatParam(a, spec) == core::formatParam(b, spec);
}

}  // namespace

QString ParamPanel::typesetUnit(std::string_view unit) {
  QString u = qs(unit);
  u.replace(QLatin1String("^2"), QStringLiteral("\u00b2"));
  u.replace(QLatin1String("^-1"), QStringLiteral("\u207b\u00b9"));
  if (u == QLatin1String("deg")) u = QStringLiteral("\u00b0");
  return u;
}

double ParamPanel::stepFor(const core::ParamSpec& spec) {
  const double step = niceStep(spec.max - spec.min, kSliderSteps);
  return spec.kind == core::ParamKind::kInt ? std::max(1.0, step) : step;
}

int ParamPanel::decimalsFor(const core::ParamSpec& spec) {
  // Enough for one slider step, and for the default as written in the table's defaults.
  const double step = stepFor(spec);
  int d = std::clamp(static_cast<int>(std::ceil(-std::log10(step))), 0, 4);
  const double def = core::paramValue(core::Params{}, spec);
  while (d < 4 && std::abs(def * std::pow(10.0, d) - std::round(def * std::pow(10.0, d))) > 1e-6)
    ++d;
  return std::max(d, 1);
}

bool ParamPanel::eventFilter(QObject* watched, QEvent* event) {
  // The wheel scrolls the panel; it changes only the slider or box the person is working in.
  if (event->type() == QEvent::Wheel) {
    auto* w = qobject_cast<QWidget*>(watched);
    if (w != nullptr && !w->hasFocus()) {
      event->ignore();
      return true;  // not to the widget: the scroll area behind it gets it
    }
  }
  return QWidget::eventFilter(watched, event);
}

void ParamPanel::refuseOutOfRange(const core::ParamSpec& spec, const QString& number) {
  showProblem(tr("%1 refused: %2 is outside its range %3 .. %4 (kept %5)")
                  .arg(qs(spec.name), number)
                  .arg(spec.min)
                  .arg(spec.max)
                  .arg(QString::fromStdString(core::formatParam(params_, spec))));
}

void ParamPanel::showProblem(const QString& message) {
  problem_->setText(message);
  problem_->setVisible(!message.isEmpty());
  if (!message.isEmpty()) problem_timer_->start();
  emit problem(message);
}

ParamPanel::ParamPanel(QWidget* parent) : QWidget(parent) {
  // The filter, the notices and the refusals stay in view; the parameters scroll below them.
  auto* head = new QVBoxLayout(this);
  head->setContentsMargins(4, 4, 4, 0);
  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  rows_widget_ = new QWidget(scroll);
  auto* outer = new QVBoxLayout(rows_widget_);
  outer->setContentsMargins(0, 0, 0, 4);
  auto* buttons = new QHBoxLayout;
  filter_ = new QLineEdit(this);
  filter_->setPlaceholderText(tr("Filter: name, group or description"));
  filter_->setAccessibleName(tr("Parameter filter"));
  filter_->setClearButtonEnabled(true);
  connect(filter_, &QLineEdit::textChanged, this, &ParamPanel::setFilter);
  buttons->addWidget(filter_, 1);
  auto* reset_all = new QPushButton(tr("Reset all"), this);
  reset_all->setAccessibleName(tr("Reset all parameters"));
  reset_all->setToolTip(tr("Every parameter back to the scenario's value"));
  connect(reset_all, &QPushButton::clicked, this, &ParamPanel::resetAll);
  buttons->addWidget(reset_all);
  head->addLayout(buttons);

  // Tuned values from an earlier session: announced, with the choice to keep or drop them.
  notice_ = new QWidget(this);
  notice_->setObjectName("tuned_notice");
  notice_->setStyleSheet("#tuned_notice { background: #fff4c2; border: 1px solid #d4b000; }");
  auto* notice_row = new QHBoxLayout(notice_);
  notice_row->setContentsMargins(6, 4, 6, 4);
  notice_text_ = new QLabel(notice_);
  notice_text_->setWordWrap(true);
  notice_text_->setAccessibleName(tr("Tuned values notice"));
  auto* keep = new QPushButton(tr("Keep"), notice_);
  keep->setAccessibleName(tr("Keep tuned values"));
  auto* drop = new QPushButton(tr("Reset"), notice_);
  drop->setAccessibleName(tr("Reset tuned values"));
  drop->setToolTip(tr("Back to the scenario's values"));
  notice_row->addWidget(notice_text_, 1);
  notice_row->addWidget(keep);
  notice_row->addWidget(drop);
  connect(keep, &QPushButton::clicked, notice_, &QWidget::hide);
  connect(drop, &QPushButton::clicked, this, [this] {
    notice_->hide();
    resetAll();
  });
  notice_->hide();
  head->addWidget(notice_);

  problem_ = new QLabel(this);
  problem_->setWordWrap(true);
  problem_->setStyleSheet("color: #b00000; font-weight: bold;");
  problem_->setAccessibleName(tr("Parameter problem"));
  problem_->hide();
  head->addWidget(problem_);
  none_ = new QLabel(this);
  none_->setStyleSheet("color: #666;");
  none_->hide();
  head->addWidget(none_);
  scroll->setWidget(rows_widget_);
  head->addWidget(scroll, 1);
  scroll_ = scroll;
  problem_timer_ = new QTimer(this);
  problem_timer_->setSingleShot(true);
  problem_timer_->setInterval(10000);
  connect(problem_timer_, &QTimer::timeout, problem_, &QWidget::hide);

  std::map<std::string_view, std::pair<QGroupBox*, QFormLayout*>> groups;
  for (const core::ParamSpec& spec : core::parameterTable()) {
    auto& [group_box, form] = groups[spec.group];
    if (form == nullptr) {
      group_box = new QGroupBox(qs(spec.group), rows_widget_);
      form = new QFormLayout(group_box);
      form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
      outer->addWidget(group_box);
    }
    Row row;
    row.spec = &spec;
    row.group = group_box;
    row.form = form;
    const QString unit = typesetUnit(spec.unit);
    const QString tip = QString("<b>%1</b>%2<br>%3<br>range %4 .. %5")
                            .arg(qs(spec.name), unit.isEmpty() ? QString() : " [" + unit + "]",
                                 qs(spec.description))
                            .arg(spec.min)
                            .arg(spec.max);
    row.label = new QLabel(qs(spec.name), rows_widget_);
    row.label->setToolTip(tip);
    auto* line = new QWidget(rows_widget_);
    auto* h = new QHBoxLayout(line);
    h->setContentsMargins(0, 0, 0, 0);
    switch (spec.kind) {
      case core::ParamKind::kReal:
      case core::ParamKind::kInt: {
        const bool real = spec.kind == core::ParamKind::kReal;
        auto* slider = new QSlider(Qt::Horizontal, line);
        slider->setObjectName(qs(spec.name) + "_slider");
        slider->setAccessibleName(qs(spec.name) + " slider");
        const double step = stepFor(spec);
        const int positions = static_cast<int>(std::lround((spec.max - spec.min) / step));
        slider->setRange(0, positions);
        slider->setPageStep(std::max(1, positions / 10));
        slider->setToolTip(tip);
        slider->setFocusPolicy(Qt::StrongFocus);  // not the wheel's: it scrolls the panel
        slider->setMinimumWidth(36);
        slider->installEventFilter(this);
        QAbstractSpinBox* box = nullptr;
        if (real) {
          auto* spin = new TypedDoubleSpinBox(line);
          spin->setRange(spec.min, spec.max);
          spin->setDecimals(decimalsFor(spec));
          // Arrow keys step by a round amount: 0.05 -> 0.055, not -> 0.0549.
          spin->setSingleStep(niceStep(spec.max - spec.min, 100));
          connect(spin, &QDoubleSpinBox::editingFinished, this, [this, &spec, spin] {
            if (const QString t = spin->takeTyped(); spin->outOfRange(t))
              refuseOutOfRange(spec, spin->number(t));
          });
          spin->setSuffix(unit.isEmpty() ? QString() : " " + unit);
          box = spin;
          connect(spin, &QDoubleSpinBox::valueChanged, this, [this, &spec](double v) {
            apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
          });
        } else {
          auto* spin = new TypedSpinBox(line);
          spin->setRange(static_cast<int>(spec.min), static_cast<int>(spec.max));
          spin->setSingleStep(static_cast<int>(std::max(1.0, niceStep(spec.max - spec.min, 100))));
          connect(spin, &QSpinBox::editingFinished, this, [this, &spec, spin] {
            if (const QString t = spin->takeTyped(); spin->outOfRange(t))
              refuseOutOfRange(spec, spin->number(t));
          });
          spin->setSuffix(unit.isEmpty() ? QString() : " " + unit);
          box = spin;
          connect(spin, &QSpinBox::valueChanged, this, [this, &spec](int v) {
            apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
          });
        }
        box->setToolTip(tip);
        box->setMinimumWidth(86);
        box->setAccessibleName(qs(spec.name));
        // A typed value applies on Enter or on leaving the box, not keystroke by keystroke:
        // half-typed text ("0" of "0.3") is never the planner's.
        box->setKeyboardTracking(false);
        box->setFocusPolicy(Qt::StrongFocus);
        box->installEventFilter(this);
        connect(slider, &QSlider::valueChanged, this, [this, &spec, real, step](int pos) {
          double v = std::min(spec.max, spec.min + step * pos);
          if (!real) v = std::round(v);
          apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
        });
        h->addWidget(slider, 1);
        h->addWidget(box);
        row.slider = slider;
        row.editor = box;
        row.refresh = [this, &spec, slider, box, real, step] {
          const double v = core::paramValue(params_, spec);
          const QSignalBlocker b1(slider), b2(box);
          slider->setValue(static_cast<int>(std::lround((v - spec.min) / step)));
          if (real) static_cast<QDoubleSpinBox*>(box)->setValue(v);
          else static_cast<QSpinBox*>(box)->setValue(static_cast<int>(v));
        };
        break;
      }
      case core::ParamKind::kEnum: {
        auto* combo = new QComboBox(line);
        for (const auto& c : spec.choices) combo->addItem(qs(c));
        combo->setToolTip(tip);
        combo->setAccessibleName(qs(spec.name));
        combo->setFocusPolicy(Qt::StrongFocus);
        combo->installEventFilter(this);
        connect(combo, &QComboBox::currentIndexChanged, this, [this, &spec](int i) {
          apply(spec, [&spec, i](core::Params& p) { return core::setParamValue(p, spec, i); });
        });
        h->addWidget(combo, 1);
        row.editor = combo;
        row.refresh = [this, &spec, combo] {
          const QSignalBlocker b(combo);
          combo->setCurrentIndex(static_cast<int>(core::paramValue(params_, spec)));
        };
        break;
      }
      case core::ParamKind::kSectors: {
        auto* edit = new QLineEdit(line);
        edit->setPlaceholderText(tr("from:to degrees, e.g. -100:-80,80:100"));
        edit->setToolTip(tip);
        edit->setAccessibleName(qs(spec.name));
        connect(edit, &QLineEdit::editingFinished, this, [this, &spec, edit] {
          const std::string text = edit->text().toStdString();
          apply(spec, [&spec, text](core::Params& p) {
            return core::setParamFromString(p, spec.name, text);
          });
        });
        h->addWidget(edit, 1);
        row.editor = edit;
        row.refresh = [this, &spec, edit] {
          const QSignalBlocker b(edit);
          edit->setText(QString::fromStdString(core::formatParam(params_, spec)));
        };
        break;
      }
    }
    auto* reset = new QToolButton(line);
    reset->setText(QStringLiteral("\u21ba"));
    reset->setToolTip(tr("Back to the scenario's value"));
    reset->setAccessibleName(tr("Reset %1").arg(qs(spec.name)));
    connect(reset, &QToolButton::clicked, this, [this, &spec] {
      const std::string text = core::formatParam(baseline_, spec);
      apply(spec, [&spec, text](core::Params& p) {
        return core::setParamFromString(p, spec.name, text);
      });
    });
    h->addWidget(reset);
    row.label->setBuddy(row.editor);
    row.line = line;
    form->addRow(row.label, line);
    rows_.push_back(std::move(row));
  }
  outer->addStretch();
  refreshAll();
}

void ParamPanel::setParams(const core::Params& params, const core::Params& baseline) {
  params_ = params;
  baseline_ = baseline;
  refreshAll();
}

void ParamPanel::apply(const core::ParamSpec& spec,
                       const std::function<Status(core::Params&)>& change) {
  if (updating_) return;
  core::Params next = params_;
  Status st = change(next);
  if (st) st = core::validate(next);
  if (!st) {
    const std::string kept = core::formatParam(params_, spec);
    showProblem(tr("%1 refused: %2 (kept %3)")
                    .arg(qs(spec.name), QString::fromStdString(st.error().message),
                         kept.empty() ? tr("none") : QString::fromStdString(kept)));
    refreshAll();  // back to the value in force
    return;
  }
  if (problem_->isVisible()) showProblem({});
  if (sameValue(next, params_, spec)) return;
  params_ = next;
  refreshAll();
  emit paramsChanged(params_);
}

void ParamPanel::refreshAll() {
  updating_ = true;
  for (Row& r : rows_) {
    r.refresh();
    QFont f = r.label->font();
    f.setBold(!sameValue(params_, baseline_, *r.spec));
    r.label->setFont(f);
  }
  updating_ = false;
}

void ParamPanel::resetAll() {
  if (sameValue(params_, baseline_, core::parameterTable()[0]) &&
      changedNames().empty()) {
    return;
  }
  params_ = baseline_;
  refreshAll();
  emit paramsChanged(params_);
}

bool ParamPanel::setValue(std::string_view name, double value) {
  const core::ParamSpec* spec = core::findParam(name);
  if (spec == nullptr) return false;
  const core::Params before = params_;
  apply(*spec, [spec, value](core::Params& p) { return core::setParamValue(p, *spec, value); });
  return !sameValue(before, params_, *spec) || core::paramValue(params_, *spec) == value;
}

QWidget* ParamPanel::editorFor(std::string_view name) const {
  for (const Row& r : rows_) {
    if (r.spec->name == name) return r.editor;
  }
  return nullptr;
}

void ParamPanel::setFilter(const QString& text) {
  if (filter_->text() != text) {
    const QSignalBlocker block(filter_);
    filter_->setText(text);
  }
  const QString t = text.trimmed();
  std::map<QGroupBox*, bool> any;
  for (const Row& r : rows_) {
    const bool show = t.isEmpty() || qs(r.spec->name).contains(t, Qt::CaseInsensitive) ||
                      qs(r.spec->group).contains(t, Qt::CaseInsensitive) ||
                      qs(r.spec->description).contains(t, Qt::CaseInsensitive);
    r.form->setRowVisible(r.line, show);
    any[r.group] = any[r.group] || show;
  }
  bool some = false;
  for (const auto& [group, show] : any) {
    group->setVisible(show);
    some = some || show;
  }
  none_->setText(tr("No parameter matches \u201c%1\u201d.").arg(t));
  none_->setVisible(!some);
}

int ParamPanel::rowsMinimumWidth() const {
  return rows_widget_->minimumSizeHint().width() +
         scroll_->verticalScrollBar()->sizeHint().width() + 8;
}

int ParamPanel::visibleCount() const {
  int n = 0;
  for (const Row& r : rows_) n += !r.group->isHidden() && r.form->isRowVisible(r.line) ? 1 : 0;
  return n;
}

void ParamPanel::announceTuned(const QStringList& names) {
  if (names.isEmpty()) {
    notice_->hide();
    return;
  }
  notice_text_->setText(tr("%n value(s) differ from the scenario, kept from your last session: %1",
                           nullptr, static_cast<int>(names.size()))
                            .arg(names.join(QStringLiteral(", "))));
  notice_->show();
}

QString ParamPanel::announcement() const {
  return notice_->isVisible() ? notice_text_->text() : QString();
}
QString ParamPanel::problemText() const {
  return problem_->isVisible() ? problem_->text() : QString();
}

QWidget* ParamPanel::sliderFor(std::string_view name) const {
  for (const Row& r : rows_) {
    if (r.spec->name == name) return r.slider;
  }
  return nullptr;
}

std::vector<std::string> ParamPanel::changedNames() const {
  std::vector<std::string> out;
  for (const Row& r : rows_) {
    if (!sameValue(params_, baseline_, *r.spec)) out.emplace_back(r.spec->name);
  }
  return out;
}

}  // namespace colav::gui
