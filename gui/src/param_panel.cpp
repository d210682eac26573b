#include "param_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QToolButton>
#include <QVBoxLayout>

#include <cmath>
#include <map>

namespace colav::gui {
namespace {

constexpr int kSliderSteps = 1000;

QString qs(std::string_view s) { return QString::fromUtf8(s.data(), static_cast<int>(s.size())); }

int decimalsFor(const core::ParamSpec& spec) {
  const double step = (spec.max - spec.min) / kSliderSteps;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step))) + 1, 2, 5);
}

bool sameValue(const core::Params& a, const core::Params& b, const core::ParamSpec& spec) {
  return core::formatParam(a, spec) == core::formatParam(b, spec);
}

}  // namespace

ParamPanel::ParamPanel(QWidget* parent) : QWidget(parent) {
  auto* outer = new QVBoxLayout(this);
  auto* buttons = new QHBoxLayout;
  auto* reset_all = new QPushButton(tr("Reset all"), this);
  reset_all->setToolTip(tr("Every parameter back to the scenario's value"));
  connect(reset_all, &QPushButton::clicked, this, &ParamPanel::resetAll);
  buttons->addWidget(reset_all);
  buttons->addStretch();
  outer->addLayout(buttons);

  std::map<std::string_view, QFormLayout*> groups;
  for (const core::ParamSpec& spec : core::parameterTable()) {
    QFormLayout*& form = groups[spec.group];
    if (form == nullptr) {
      auto* box = new QGroupBox(qs(spec.group), this);
      form = new QFormLayout(box);
      form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
      outer->addWidget(box);
    }
    Row row;
    row.spec = &spec;
    const QString tip = QString("<b>%1</b> [%2]<br>%3<br>range %4 .. %5")
                            .arg(qs(spec.name), qs(spec.unit), qs(spec.description))
                            .arg(spec.min)
                            .arg(spec.max);
    row.label = new QLabel(qs(spec.name), this);
    row.label->setToolTip(tip);
    auto* line = new QWidget(this);
    auto* h = new QHBoxLayout(line);
    h->setContentsMargins(0, 0, 0, 0);
    switch (spec.kind) {
      case core::ParamKind::kReal:
      case core::ParamKind::kInt: {
        const bool real = spec.kind == core::ParamKind::kReal;
        auto* slider = new QSlider(Qt::Horizontal, line);
        slider->setObjectName(qs(spec.name) + "_slider");
        slider->setRange(0, kSliderSteps);
        slider->setToolTip(tip);
        QAbstractSpinBox* box = nullptr;
        if (real) {
          auto* spin = new QDoubleSpinBox(line);
          spin->setRange(spec.min, spec.max);
          spin->setDecimals(decimalsFor(spec));
          spin->setSingleStep((spec.max - spec.min) / 100.0);
          spin->setSuffix(spec.unit.empty() ? QString() : " " + qs(spec.unit));
          box = spin;
          connect(spin, &QDoubleSpinBox::valueChanged, this, [this, &spec](double v) {
            apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
          });
        } else {
          auto* spin = new QSpinBox(line);
          spin->setRange(static_cast<int>(spec.min), static_cast<int>(spec.max));
          spin->setSuffix(spec.unit.empty() ? QString() : " " + qs(spec.unit));
          box = spin;
          connect(spin, &QSpinBox::valueChanged, this, [this, &spec](int v) {
            apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
          });
        }
        box->setToolTip(tip);
        box->setMinimumWidth(110);
        connect(slider, &QSlider::valueChanged, this, [this, &spec, real](int pos) {
          double v = spec.min + (spec.max - spec.min) * pos / kSliderSteps;
          if (!real) v = std::round(v);
          apply(spec, [&spec, v](core::Params& p) { return core::setParamValue(p, spec, v); });
        });
        h->addWidget(slider, 1);
        h->addWidget(box);
        row.slider = slider;
        row.editor = box;
        row.refresh = [this, &spec, slider, box, real] {
          const double v = core::paramValue(params_, spec);
          const QSignalBlocker b1(slider), b2(box);
          slider->setValue(static_cast<int>(std::lround((v - spec.min) / (spec.max - spec.min) * kSliderSteps)));
          if (real) static_cast<QDoubleSpinBox*>(box)->setValue(v);
          else static_cast<QSpinBox*>(box)->setValue(static_cast<int>(v));
        };
        break;
      }
      case core::ParamKind::kEnum: {
        auto* combo = new QComboBox(line);
        for (const auto& c : spec.choices) combo->addItem(qs(c));
        combo->setToolTip(tip);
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
    connect(reset, &QToolButton::clicked, this, [this, &spec] {
      const std::string text = core::formatParam(baseline_, spec);
      apply(spec, [&spec, text](core::Params& p) { return core::setParamFromString(p, spec.name, text); });
    });
    h->addWidget(reset);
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
    emit problem(QString::fromStdString(st.error().message));
    refreshAll();  // back to the value in force
    return;
  }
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
