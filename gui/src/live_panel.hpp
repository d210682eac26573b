#pragma once

#include <QWidget>

class QAction;
class QLabel;
class QSpinBox;
class QToolButton;

namespace colav::gui {

/// The live view's controls: the toggle (the window's "Serve live view" action), the port, what
/// it serves now, and the plain note that the Foxglove WebSocket protocol has no authentication.
class LivePanel : public QWidget {
  Q_OBJECT

 public:
  static constexpr int kDefaultPort = 8765;

  explicit LivePanel(QAction* toggle, QWidget* parent = nullptr);
  [[nodiscard]] int port() const;
  void setPort(int port);
  /// Serving on `port`, or not (with why, when it failed).
  void setServing(bool serving, int port, const QString& problem = {});
  [[nodiscard]] QString statusText() const;
  [[nodiscard]] QSpinBox* portBox() const { return port_; }
  [[nodiscard]] QToolButton* toggleButton() const { return toggle_; }

 private:
  QToolButton* toggle_ = nullptr;
  QSpinBox* port_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace colav::gui
