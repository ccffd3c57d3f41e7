#include "sightline/widgets/gamepad_input.hpp"

#include <algorithm>

#include <SDL.h>

namespace sightline::gui {

namespace {
constexpr Uint32 kSubsystems = SDL_INIT_JOYSTICK | SDL_INIT_GAMECONTROLLER;
double normalised(Sint16 v) { return std::clamp(static_cast<double>(v) / 32767.0, -1.0, 1.0); }
}  // namespace

GamepadInput::GamepadInput(QObject* parent) : QObject(parent) {
  qRegisterMetaType<sightline::Twist>("sightline::Twist");
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  if (SDL_InitSubSystem(kSubsystems) != 0) {
    error_ = tr("gamepad support unavailable: SDL could not start its joystick subsystem (%1)")
                 .arg(QString::fromUtf8(SDL_GetError()));
  } else {
    sdlOk_ = true;
    SDL_GameControllerEventState(SDL_ENABLE);
    SDL_JoystickEventState(SDL_ENABLE);
  }
  timer_.setInterval(10);
  connect(&timer_, &QTimer::timeout, this, &GamepadInput::poll);
  if (sdlOk_) {
    openFirstAvailable();
    timer_.start();
  }
}

GamepadInput::~GamepadInput() {
  timer_.stop();
  closeDevice();
  if (sdlOk_) SDL_QuitSubSystem(kSubsystems);
}

void GamepadInput::openFirstAvailable() {
  for (int i = 0; i < SDL_NumJoysticks() && !joystick_; ++i) openDevice(i);
}

void GamepadInput::openDevice(int deviceIndex) {
  if (joystick_) return;  // one device drives at a time
  if (SDL_IsGameController(deviceIndex)) {
    controller_ = SDL_GameControllerOpen(deviceIndex);
    if (controller_) joystick_ = SDL_GameControllerGetJoystick(controller_);
  }
  if (!joystick_) joystick_ = SDL_JoystickOpen(deviceIndex);
  if (!joystick_) {
    error_ = tr("gamepad %1 could not be opened: %2").arg(deviceIndex).arg(QString::fromUtf8(SDL_GetError()));
    return;
  }
  error_.clear();
  instance_ = SDL_JoystickInstanceID(joystick_);
  const char* n = controller_ ? SDL_GameControllerName(controller_) : SDL_JoystickName(joystick_);
  name_ = n && *n ? QString::fromUtf8(n) : tr("gamepad %1").arg(deviceIndex);
  readSnapshot();
  emit deviceChanged(name_);
}

void GamepadInput::closeDevice() {
  if (controller_) SDL_GameControllerClose(controller_);  // closes its joystick too
  else if (joystick_) SDL_JoystickClose(joystick_);
  controller_ = nullptr;
  joystick_ = nullptr;
  instance_ = -1;
  name_.clear();
  snap_ = {};
}

void GamepadInput::readSnapshot() {
  snap_.axes.clear();
  snap_.buttons.clear();
  if (controller_) {
    for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a)
      snap_.axes.push_back(normalised(SDL_GameControllerGetAxis(controller_, static_cast<SDL_GameControllerAxis>(a))));
    for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b)
      snap_.buttons.push_back(SDL_GameControllerGetButton(controller_, static_cast<SDL_GameControllerButton>(b)) != 0);
  } else if (joystick_) {
    for (int a = 0; a < SDL_JoystickNumAxes(joystick_); ++a) snap_.axes.push_back(normalised(SDL_JoystickGetAxis(joystick_, a)));
    for (int b = 0; b < SDL_JoystickNumButtons(joystick_); ++b) snap_.buttons.push_back(SDL_JoystickGetButton(joystick_, b) != 0);
  }
}

void GamepadInput::apply(const GamepadTeleop::Output& o) {
  if (o.estop) emit estopRequested();
  if (o.command) emit operatorCommand(*o.command);
}

void GamepadInput::poll() {
  if (!sdlOk_) return;
  SDL_Event e;
  bool rescan = false;
  while (SDL_PollEvent(&e)) {
    if (e.type == SDL_JOYDEVICEREMOVED && joystick_ && e.jdevice.which == instance_) {
      closeDevice();
      apply(teleop_.disconnected());  // stop now, not after the stale guard
      emit deviceChanged(QString());
      rescan = true;
    } else if (e.type == SDL_JOYDEVICEADDED && !joystick_) {
      openDevice(e.jdevice.which);
    }
  }
  // SDL may miss a removal while events are off; a device that is no longer attached counts as unplugged.
  if (joystick_ && !SDL_JoystickGetAttached(joystick_)) {
    closeDevice();
    apply(teleop_.disconnected());
    emit deviceChanged(QString());
    rescan = true;
  }
  // Another SDL user in the process may have taken the added event: look for devices while none is open.
  if (rescan || (!joystick_ && SDL_NumJoysticks() > 0)) openFirstAvailable();
  if (joystick_) {
    readSnapshot();
    apply(teleop_.update(snap_, monotonicSeconds()));
  }
  emit polled();
}

void GamepadInput::estopEngaged() { apply(teleop_.estopEngaged()); }

}  // namespace sightline::gui
