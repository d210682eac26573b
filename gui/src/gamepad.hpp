#pragma once

#include <QObject>
#include <QTimer>

#include "colav/sim/runner.hpp"

namespace colav::gui {

/// A gamepad through SDL2's game controller API: the left stick drives (up: ahead, left: left),
/// the left shoulder button is the deadman. Polled from the GUI thread; a pad that goes away, or
/// a released deadman, sends a stop at once.
class Gamepad : public QObject {
  Q_OBJECT

 public:
  explicit Gamepad(QObject* parent = nullptr);
  ~Gamepad() override;

  /// Starts SDL's game controller subsystem and polling; false (with why) when SDL cannot.
  bool start(QString* why = nullptr);
  /// Reads the pad now (the timer does this every 20 ms).
  void poll();
  [[nodiscard]] bool connected() const { return controller_ != nullptr; }
  [[nodiscard]] const sim::TeleopInput& input() const { return input_; }

  static constexpr double kDeadband = 0.12;

 signals:
  void inputChanged(colav::sim::TeleopInput input);
  void connectedChanged(bool connected, QString name);

 private:
  void close();

  QTimer timer_;
  void* controller_ = nullptr;  // SDL_GameController, kept out of this header
  bool started_ = false;
  sim::TeleopInput input_;
};

}  // namespace colav::gui
