#include "sightline/widgets/gamepad_input.hpp"

#include <SDL.h>

#include <QTimer>
#include <algorithm>
#include <chrono>

namespace sightline::gui {

namespace {
constexpr Uint32 kSubsystems = SDL_INIT_JOYSTICK | SDL_INIT_GAMECONTROLLER;
double normalised(Sint16 v) { return std::clamp(static_cast<double>(v) / 32767.0, -1.0, 1.0); }
}  // namespace

GamepadInput::GamepadInput(QObject *parent, int pollPeriod_ms)
    : QObject(parent), period_ms_(std::clamp(pollPeriod_ms, 1, 100)) {
  qRegisterMetaType<sightline::Twist>("sightline::Twist");
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  // Initialised here (the GUI thread) so that SDL is up when the constructor
  // returns.
  if (SDL_InitSubSystem(kSubsystems) != 0) {
    error_ = tr("gamepad support unavailable: SDL could not start its joystick "
                "subsystem (%1)")
                 .arg(QString::fromUtf8(SDL_GetError()));
    return;
  }
  sdlOk_ = true;
  SDL_GameControllerEventState(SDL_ENABLE);
  SDL_JoystickEventState(SDL_ENABLE);
  thread_ = std::thread([this] { run(); });
  // The display tick comes from this (the GUI) thread: the poll thread posts
  // nothing to Qt's event queue unless something happened on the pad.
  auto *tick = new QTimer(this);
  tick->setInterval(std::max(period_ms_, 50));
  connect(tick, &QTimer::timeout, this, &GamepadInput::polled);
  tick->start();
}

GamepadInput::~GamepadInput() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lk(m_);
  closeDevice();
  if (sdlOk_) SDL_QuitSubSystem(kSubsystems);
}

QString GamepadInput::error() const {
  std::lock_guard lk(m_);
  return error_;
}
bool GamepadInput::connected() const {
  std::lock_guard lk(m_);
  return joystick_ != nullptr;
}
QString GamepadInput::deviceName() const {
  std::lock_guard lk(m_);
  return name_;
}
bool GamepadInput::isGameController() const {
  std::lock_guard lk(m_);
  return controller_ != nullptr;
}
void GamepadInput::setMapping(const GamepadMapping &m) {
  std::lock_guard lk(m_);
  teleop_.setMapping(m);
}
GamepadMapping GamepadInput::mapping() const {
  std::lock_guard lk(m_);
  return teleop_.mapping();
}
GamepadSnapshot GamepadInput::snapshot() const {
  std::lock_guard lk(m_);
  return snap_;
}
bool GamepadInput::driving() const {
  std::lock_guard lk(m_);
  return teleop_.driving();
}
bool GamepadInput::awaitingDeadmanRelease() const {
  std::lock_guard lk(m_);
  return teleop_.awaitingDeadmanRelease();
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
  const char *n = controller_ ? SDL_GameControllerName(controller_) : SDL_JoystickName(joystick_);
  name_ = n && *n ? QString::fromUtf8(n) : tr("gamepad %1").arg(deviceIndex);
  readSnapshot();
  deviceEvent(name_);
}

void GamepadInput::closeDevice() {
  if (controller_)
    SDL_GameControllerClose(controller_);  // closes its joystick too
  else if (joystick_)
    SDL_JoystickClose(joystick_);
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
    for (int a = 0; a < SDL_JoystickNumAxes(joystick_); ++a)
      snap_.axes.push_back(normalised(SDL_JoystickGetAxis(joystick_, a)));
    for (int b = 0; b < SDL_JoystickNumButtons(joystick_); ++b)
      snap_.buttons.push_back(SDL_JoystickGetButton(joystick_, b) != 0);
  }
}

void GamepadInput::pollOnce() {
  SDL_Event e;
  bool lost = false;
  while (SDL_PollEvent(&e)) {
    if (e.type == SDL_JOYDEVICEREMOVED && joystick_ && e.jdevice.which == instance_)
      lost = true;
    else if (e.type == SDL_JOYDEVICEADDED && !joystick_)
      openDevice(e.jdevice.which);
  }
  // A device no longer attached counts as unplugged even if its event went
  // elsewhere.
  if (joystick_ && !SDL_JoystickGetAttached(joystick_)) lost = true;
  if (lost) {
    closeDevice();
    apply(teleop_.disconnected());  // stop now, not after the arbiter's stale guard
    deviceEvent(QString());
  }
  // Another SDL user in the process may have taken the added event: look while
  // none is open.
  if (!joystick_ && SDL_NumJoysticks() > 0) openFirstAvailable();
  if (joystick_) {
    readSnapshot();
    apply(teleop_.update(snap_, monotonicSeconds()));
  }
}

void GamepadInput::run() {
  const auto period = std::chrono::milliseconds(period_ms_);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    std::vector<GamepadTeleop::Output> outs;
    std::vector<QString> devices;
    {
      std::lock_guard lk(m_);
      pollOnce();
      outs.swap(pending_);
      devices.swap(devices_);
    }
    for (const auto &o : outs) {
      if (o.command) emit operatorCommand(*o.command);
      if (o.estop) emit estopRequested();
    }
    for (const QString &d : devices) emit deviceChanged(d);
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // fell behind (machine busy): don't burst to catch up
    std::this_thread::sleep_until(next);
  }
}

void GamepadInput::estopEngaged() {
  GamepadTeleop::Output o;
  {
    std::lock_guard lk(m_);
    o = teleop_.estopEngaged();
  }
  if (o.command) emit operatorCommand(*o.command);
}

}  // namespace sightline::gui
