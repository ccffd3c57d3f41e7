#pragma once
// Gamepad driving through SDL2's game-controller / joystick API. A poll thread
// of its own reads the device every 10 ms and hands each snapshot to the
// Qt-free GamepadTeleop, which decides what to send. operatorCommand is
// emitted ON THAT THREAD: connect it with Qt::DirectConnection to something
// thread-safe (ControlLoop::operatorCommand), so that a release or an unplug
// stops the robot even while the GUI thread is busy painting. The other
// signals are for the GUI (connect them normally; estopRequested and
// deviceChanged arrive queued, polled comes from a GUI-thread timer).
// Hot-plug: the first device that appears is used; when it is unplugged a
// zero command goes out at once and the next connected device takes over.
//
// SDL is initialised with only the joystick and game-controller subsystems
// (no video: Qt owns the window) and without its signal handlers (Ctrl+C
// stays Qt's); background events are allowed so the pad keeps working when
// another window has focus — the deadman is what makes that safe.
#include <QObject>
#include <QString>
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include "sightline/control/gamepad_mapping.hpp"
#include "sightline/widgets/metatypes.hpp"

struct _SDL_GameController;
struct _SDL_Joystick;

namespace sightline::gui {

class GamepadInput : public QObject {
  Q_OBJECT
 public:
  explicit GamepadInput(QObject *parent = nullptr, int pollPeriod_ms = 10);
  ~GamepadInput() override;  // joins the poll thread (bounded by one period),
                             // closes the device, releases SDL

  bool available() const { return sdlOk_; }  // false: SDL could not start (error() says why)
  QString error() const;
  bool connected() const;
  QString deviceName() const;  // "" when none
  bool isGameController() const;

  void setMapping(const GamepadMapping &m);
  GamepadMapping mapping() const;
  GamepadSnapshot snapshot() const;  // the last one read
  bool driving() const;
  bool awaitingDeadmanRelease() const;
  int pollPeriod_ms() const { return period_ms_; }

 public slots:
  // An e-stop from anywhere: stop sending; the deadman must be released and
  // pressed again.
  void estopEngaged();

 signals:
  void operatorCommand(const sightline::Twist &t);  // emitted on the poll thread (see above)
  void estopRequested();                            // the pad's e-stop button was pressed (poll thread;
                                                    // connect queued)
  void deviceChanged(const QString &name);          // "" = the device went away
  void polled();                                    // about 20 times a second, for displays (GUI thread,
                                                    // from a timer: not a cross-thread event)

 private:
  void run();
  void pollOnce();  // on the poll thread, with m_ held
  void openDevice(int deviceIndex);
  void closeDevice();
  void openFirstAvailable();
  void readSnapshot();
  void apply(const GamepadTeleop::Output &o) { pending_.push_back(o); }
  void deviceEvent(const QString &name) { devices_.push_back(name); }
  bool sdlOk_ = false;
  int period_ms_;
  mutable std::mutex m_;  // everything below
  QString error_, name_;
  _SDL_GameController *controller_ = nullptr;
  _SDL_Joystick *joystick_ = nullptr;
  int instance_ = -1;
  GamepadTeleop teleop_;
  GamepadSnapshot snap_;
  // Collected under m_ by the poll thread, emitted after it is released (a
  // directly connected slot may call back in).
  std::vector<GamepadTeleop::Output> pending_;
  std::vector<QString> devices_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace sightline::gui
