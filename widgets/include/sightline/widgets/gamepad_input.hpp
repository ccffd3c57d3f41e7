#pragma once
// Gamepad driving through SDL2's game-controller / joystick API. Polls on the
// GUI thread (every 10 ms by default, like the keyboard: user input becomes
// operator commands here, DESIGN.md "Threads") and hands each snapshot to the
// Qt-free GamepadTeleop, which decides what to send. Hot-plug: the first
// device that appears is used; when it is unplugged a zero command goes out
// at once and the next connected device (if any) takes over.
//
// SDL is initialised with only the joystick and game-controller subsystems
// (no video: Qt owns the window) and without its signal handlers (Ctrl+C
// stays Qt's); background events are allowed so the pad keeps working when
// another window has focus — the deadman is what makes that safe.
#include <QObject>
#include <QString>
#include <QTimer>

#include "sightline/control/gamepad_mapping.hpp"
#include "sightline/widgets/metatypes.hpp"

struct _SDL_GameController;
struct _SDL_Joystick;

namespace sightline::gui {

class GamepadInput : public QObject {
  Q_OBJECT
 public:
  explicit GamepadInput(QObject* parent = nullptr);
  ~GamepadInput() override;  // closes the device and releases SDL's subsystems

  bool available() const { return sdlOk_; }  // false: SDL could not start (error() says why)
  QString error() const { return error_; }
  bool connected() const { return joystick_ != nullptr; }
  QString deviceName() const { return name_; }  // "" when none
  bool isGameController() const { return controller_ != nullptr; }

  void setMapping(const GamepadMapping& m) { teleop_.setMapping(m); }
  const GamepadMapping& mapping() const { return teleop_.mapping(); }
  const GamepadSnapshot& snapshot() const { return snap_; }  // the last one read
  bool driving() const { return teleop_.driving(); }
  bool awaitingDeadmanRelease() const { return teleop_.awaitingDeadmanRelease(); }
  void setPollPeriod(int ms) { timer_.setInterval(ms); }
  int pollPeriod_ms() const { return timer_.interval(); }

 public slots:
  // Handle SDL's pending events (device added / removed) and read the device.
  void poll();
  // An e-stop from anywhere: stop sending; the deadman must be released and pressed again.
  void estopEngaged();

 signals:
  void operatorCommand(const sightline::Twist& t);
  void estopRequested();  // the pad's e-stop button was pressed
  void deviceChanged(const QString& name);  // "" = the device went away
  void polled();  // after each poll, for displays

 private:
  void openDevice(int deviceIndex);
  void closeDevice();
  void openFirstAvailable();
  void readSnapshot();
  void apply(const GamepadTeleop::Output& o);
  bool sdlOk_ = false;
  QString error_, name_;
  _SDL_GameController* controller_ = nullptr;
  _SDL_Joystick* joystick_ = nullptr;
  int instance_ = -1;
  GamepadTeleop teleop_;
  GamepadSnapshot snap_;
  QTimer timer_;
};

}  // namespace sightline::gui
