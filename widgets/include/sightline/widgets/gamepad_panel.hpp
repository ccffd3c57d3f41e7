#pragma once
// The "Gamepad" dock: which device is connected (hot-plug), its live axes and
// buttons (to find the indices to map), the on-screen joystick, and the
// mapping editor. Every valid edit applies at once and is saved to
// <XDG config>/sightline/gamepad.json (atomically); an invalid one is shown
// and not applied. Both input devices' commands leave through this panel's
// signals, which the main window routes like the keyboard's — with one
// difference: operatorCommand may be emitted on the pad's poll thread, so its
// receiver must be thread-safe and connected with Qt::DirectConnection.
#include <QString>
#include <QWidget>

#include "sightline/control/gamepad_mapping.hpp"
#include "sightline/widgets/metatypes.hpp"

class QCheckBox;
class QFormLayout;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace sightline::gui {

class GamepadInput;
class JoystickWidget;

class GamepadPanel : public QWidget {
  Q_OBJECT
 public:
  // `configPath` empty: the default file in the XDG config folder.
  explicit GamepadPanel(QWidget *parent = nullptr, const QString &configPath = {});
  GamepadInput *input() const { return input_; }
  JoystickWidget *joystick() const { return joystick_; }
  GamepadMapping mapping() const { return mapping_; }
  // Validates, applies to both devices, updates the editor and saves. Returns
  // the error, or empty.
  QString setMapping(const GamepadMapping &m);
  QString configPath() const { return path_; }
  QString statusText() const;
  static QString defaultConfigPath();

 public slots:
  void estopEngaged();  // lock both devices until their deadman is let go

 signals:
  void operatorCommand(const sightline::Twist &t);
  void estopRequested();

 private:
  void buildEditor(QFormLayout *form);
  void editorChanged();
  void showDevice();
  void showLive();
  QString load();
  QString save() const;
  GamepadMapping mapping_;
  QString path_;
  GamepadInput *input_;
  JoystickWidget *joystick_;
  QLabel *device_, *live_, *message_;
  QSpinBox *fwdAxis_, *turnAxis_, *deadman_, *estop_;
  QCheckBox *invFwd_, *invTurn_;
  QDoubleSpinBox *deadzone_, *expo_, *maxV_, *maxW_;
  bool updating_ = false;
};

}  // namespace sightline::gui
