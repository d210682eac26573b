#include "layer_list.hpp"

#include <QCheckBox>
#include <QPainter>
#include <QPixmap>
#include <QToolButton>
#include <QVBoxLayout>

namespace colav::gui {
namespace {

constexpr QSize kSwatch(22, 12);

QIcon swatchIcon(Layer layer) {
  QPixmap pixmap(kSwatch * 2);
  pixmap.setDevicePixelRatio(2.0);
  pixmap.fill(Qt::transparent);
  QPainter painter(&pixmap);
  paintLayerSwatch(painter, QRectF(QPointF(0, 0), QSizeF(kSwatch)), layer);
  painter.end();
  return QIcon(pixmap);
}

}  // namespace

LayerList::LayerList(QWidget* parent) : QWidget(parent) {
  setAccessibleName(tr("Layers"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->setSpacing(2);

  toggle_ = new QToolButton(this);
  toggle_->setText(tr("Layers"));
  toggle_->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  toggle_->setAutoRaise(true);
  toggle_->setCheckable(true);
  toggle_->setChecked(true);  // checked: the list is open
  toggle_->setFocusPolicy(Qt::StrongFocus);
  layout->addWidget(toggle_);
  connect(toggle_, &QToolButton::toggled, this, [this](bool open) { setCollapsed(!open); });

  body_ = new QWidget(this);
  auto* list = new QVBoxLayout(body_);
  list->setContentsMargins(6, 0, 0, 0);
  list->setSpacing(1);
  for (const LayerInfo& info : layerInfos()) {
    const QString name = QString::fromUtf8(info.name);
    auto* box = new QCheckBox(name, body_);
    box->setIcon(swatchIcon(info.layer));
    box->setIconSize(kSwatch);
    box->setChecked(true);
    box->setAccessibleName(tr("Layer: %1").arg(name));
    box->setToolTip(tr("Show or hide the map's %1 (script: layer %2 on|off)")
                        .arg(name, QString::fromUtf8(info.key)));
    box->setFocusPolicy(Qt::StrongFocus);
    connect(box, &QCheckBox::toggled, this,
            [this, l = info.layer](bool on) { emit layerToggled(l, on); });
    list->addWidget(box);
    boxes_[info.layer] = box;
    available_[info.layer] = true;
  }
  layout->addWidget(body_);
  layout->addStretch(1);
  setCollapsed(false);
}

void LayerList::setLayerChecked(Layer layer, bool checked) {
  if (QCheckBox* box = checkBox(layer)) {
    const QSignalBlocker quiet(box);
    box->setChecked(checked);
  }
}

bool LayerList::layerChecked(Layer layer) const {
  const QCheckBox* box = checkBox(layer);
  return box != nullptr && box->isChecked();
}

QCheckBox* LayerList::checkBox(Layer layer) const {
  const auto it = boxes_.find(layer);
  return it == boxes_.end() ? nullptr : it->second;
}

void LayerList::setCollapsed(bool collapsed) {
  const bool changed = collapsed != collapsed_;
  collapsed_ = collapsed;
  {
    const QSignalBlocker quiet(toggle_);
    toggle_->setChecked(!collapsed);
  }
  toggle_->setArrowType(collapsed ? Qt::RightArrow : Qt::DownArrow);
  toggle_->setAccessibleName(collapsed ? tr("Expand the layer list")
                                       : tr("Collapse the layer list"));
  toggle_->setToolTip(toggle_->accessibleName());
  body_->setVisible(!collapsed);
  if (changed) emit collapsedChanged(collapsed);
}

void LayerList::setSnapshot(const SnapshotPtr& snapshot) {
  if (!snapshot) return;
  setAvailable(Layer::kWorld, layerHasContent(*snapshot, Layer::kWorld));
  setAvailable(Layer::kRecorded, layerHasContent(*snapshot, Layer::kRecorded));
}

void LayerList::setAvailable(Layer layer, bool available) {
  QCheckBox* box = checkBox(layer);
  if (box == nullptr || available_[layer] == available) return;
  available_[layer] = available;
  QPalette pal = palette();
  if (!available) {
    pal.setColor(QPalette::WindowText, pal.color(QPalette::Disabled, QPalette::WindowText));
    pal.setColor(QPalette::ButtonText, pal.color(QPalette::Disabled, QPalette::ButtonText));
  }
  box->setPalette(pal);
  const QString name = QString::fromUtf8(layerInfo(layer).name);
  box->setToolTip(available ? tr("Show or hide the map's %1 (script: layer %2 on|off)")
                                  .arg(name, QString::fromUtf8(layerInfo(layer).key))
                            : tr("%1: nothing to show in this drive").arg(name));
}

}  // namespace colav::gui
