#include "gamepad.hpp"

#include <SDL.h>

#include <cmath>

namespace colav::gui {
namespace {

SDL_GameController* pad(void* p) { return static_cast<SDL_GameController*>(p); }

double axis(SDL_GameController* c, SDL_GameControllerAxis a) {
  const double v = SDL_GameControllerGetAxis(c, a) / 32767.0;
  if (std::abs(v) < Gamepad::kDeadband) return 0.0;
  return std::clamp(v, -1.0, 1.0);
}

}  // namespace

Gamepad::Gamepad(QObject* parent) : QObject(parent), timer_(this) {
  connect(&timer_, &QTimer::timeout, this, &Gamepad::poll);
}

Gamepad::~Gamepad() {
  close();
  if (started_) SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
}

bool Gamepad::start(QString* why) {
  if (started_) return true;
  // The studio has the focus rules of its own window: SDL must not stop reading a pad because
  // it has no window of its own in focus.
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  // SDL would catch SIGINT and SIGTERM and only queue a quit event, which no one here reads, so
  // the studio would go on running when asked to stop (kill, a session's end, a test's cleanup).
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
    if (why != nullptr) *why = QString::fromUtf8(SDL_GetError());
    return false;
  }
  started_ = true;
  timer_.start(20);
  return true;
}

void Gamepad::close() {
  if (controller_ != nullptr) {
    SDL_GameControllerClose(pad(controller_));
    controller_ = nullptr;
  }
}

void Gamepad::poll() {
  if (!started_) return;
  SDL_GameControllerUpdate();
  if (controller_ != nullptr && SDL_GameControllerGetAttached(pad(controller_)) == SDL_FALSE) {
    close();
    emit connectedChanged(false, {});
    if (input_.deadman) {
      input_ = {};
      emit inputChanged(input_);  // a pad that goes away lets go
    }
  }
  if (controller_ == nullptr) {
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      if (SDL_IsGameController(i) == SDL_FALSE) continue;
      controller_ = SDL_GameControllerOpen(i);
      if (controller_ != nullptr) {
        emit connectedChanged(true, QString::fromUtf8(SDL_GameControllerName(pad(controller_))));
        break;
      }
    }
    if (controller_ == nullptr) return;
  }
  SDL_GameController* c = pad(controller_);
  sim::TeleopInput in;
  in.deadman = SDL_GameControllerGetButton(c, SDL_CONTROLLER_BUTTON_LEFTSHOULDER) != 0;
  if (in.deadman) {
    in.forward = -axis(c, SDL_CONTROLLER_AXIS_LEFTY);
    in.left = -axis(c, SDL_CONTROLLER_AXIS_LEFTX);
  }
  if (in.deadman != input_.deadman || in.forward != input_.forward || in.left != input_.left) {
    input_ = in;
    emit inputChanged(input_);
  }
}

}  // namespace colav::gui
