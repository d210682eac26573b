#pragma once

#include <QWidget>

#include <map>

#include "map_view.hpp"

class QCheckBox;
class QToolButton;

namespace colav::gui {

/// The map's layers beside it, in place of a legend painted over it: each layer's swatch (drawn
/// as the map draws it) and name with a check box to show or hide it, under a button that
/// collapses the list to its title. Every layer of layerInfos(), all checked at first (the
/// map's default). Keyboard: Tab to a box, Space toggles it.
class LayerList : public QWidget {
  Q_OBJECT

 public:
  explicit LayerList(QWidget* parent = nullptr);

  /// Checks or unchecks a layer's box without emitting layerToggled() (to follow the map, the
  /// View menu or a script).
  void setLayerChecked(Layer layer, bool checked);
  [[nodiscard]] bool layerChecked(Layer layer) const;
  /// Shows only the title and its button (collapsed) or the whole list.
  void setCollapsed(bool collapsed);
  [[nodiscard]] bool collapsed() const { return collapsed_; }
  /// Greys the layers that have nothing to show in this drive (the true obstacles where no
  /// simulator knows them, the recorded layer outside a replay); they stay toggleable.
  void setSnapshot(const SnapshotPtr& snapshot);
  [[nodiscard]] QCheckBox* checkBox(Layer layer) const;
  [[nodiscard]] QToolButton* collapseButton() const { return toggle_; }

 signals:
  /// The person checked or unchecked a layer's box.
  void layerToggled(Layer layer, bool visible);
  void collapsedChanged(bool collapsed);

 private:
  void setAvailable(Layer layer, bool available);

  QToolButton* toggle_ = nullptr;
  QWidget* body_ = nullptr;
  std::map<Layer, QCheckBox*> boxes_;
  std::map<Layer, bool> available_;
  bool collapsed_ = false;
};

}  // namespace colav::gui
