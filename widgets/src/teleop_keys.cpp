#include "sightline/widgets/teleop_keys.hpp"

#include <QAbstractSpinBox>
#include <QApplication>
#include <QKeyEvent>
#include <QLineEdit>
#include <QTextEdit>

namespace sightline::gui {

namespace {
enum Dir { Fwd, Back, Left, Right, None };
Dir dirOf(int key) {
  switch (key) {
    case Qt::Key_Up: case Qt::Key_W: return Fwd;
    case Qt::Key_Down: case Qt::Key_S: return Back;
    case Qt::Key_Left: case Qt::Key_A: return Left;
    case Qt::Key_Right: case Qt::Key_D: return Right;
    default: return None;
  }
}
bool isTextEntry(QObject* o) {
  return qobject_cast<QLineEdit*>(o) || qobject_cast<QAbstractSpinBox*>(o) || qobject_cast<QTextEdit*>(o);
}
}  // namespace

TeleopKeys::TeleopKeys(QObject* parent) : QObject(parent) {
  qRegisterMetaType<sightline::Twist>("sightline::Twist");
  qRegisterMetaType<sightline::DriveMode>("sightline::DriveMode");
  setRate(20.0);
  connect(&timer_, &QTimer::timeout, this, &TeleopKeys::tick);
  // Focus leaving the application means the releases of held keys will never
  // arrive: forget them and stop. (Reacting to the transition, not polling the
  // active window, keeps this right without a window manager, e.g. under Xvfb.)
  connect(qApp, &QGuiApplication::applicationStateChanged, this, [this](Qt::ApplicationState st) {
    if (st == Qt::ApplicationActive) return;
    ignored_.clear();
    if (!anyHeld()) return;
    held_.clear();
    timer_.stop();
    emit operatorCommand(Twist{});
  });
}

void TeleopKeys::setSpeeds(double v_mps, double w_radps) {
  v_ = v_mps;
  w_ = w_radps;
}

void TeleopKeys::setRate(double hz) { timer_.setInterval(static_cast<int>(1000.0 / std::max(1.0, hz))); }

Twist TeleopKeys::currentCommand() const {
  int f = 0, t = 0;
  for (int k : held_) {
    switch (dirOf(k)) {
      case Fwd: f = std::min(f + 1, 1); break;
      case Back: f = std::max(f - 1, -1); break;
      case Left: t = std::min(t + 1, 1); break;
      case Right: t = std::max(t - 1, -1); break;
      case None: break;
    }
  }
  return {v_ * f, w_ * t};
}

bool TeleopKeys::handleKey(int key, bool pressed, bool autoRepeat) {
  // Handled here rather than as QAction shortcuts so they work whichever widget
  // has focus and without the window manager making the window active.
  if (key == Qt::Key_1 || key == Qt::Key_2 || key == Qt::Key_3) {
    if (pressed && !autoRepeat)
      emit modeRequested(key == Qt::Key_1 ? DriveMode::Manual : key == Qt::Key_2 ? DriveMode::Assisted : DriveMode::Autonomous);
    return true;
  }
  if (key == Qt::Key_Space) {
    if (pressed && !autoRepeat) {
      // Keys held now go dead until released and pressed again, and the drive
      // input returns to zero at once: the arbiter re-arms only on zero input.
      const bool was = anyHeld();
      ignored_.insert(held_.begin(), held_.end());
      held_.clear();
      timer_.stop();
      emit estopToggleRequested();
      if (was) emit operatorCommand(Twist{});
    }
    return true;
  }
  if (dirOf(key) == None) return false;
  if (autoRepeat) return true;  // holding is tracked by press/release, not repeats
  if (ignored_.count(key)) {
    if (!pressed) ignored_.erase(key);  // released: live again on its next press
    return true;
  }
  const bool was = anyHeld();
  if (pressed) held_.insert(key);
  else held_.erase(key);
  if (anyHeld()) {
    emit operatorCommand(currentCommand());
    if (!timer_.isActive()) timer_.start();
  } else if (was) {
    timer_.stop();
    emit operatorCommand(Twist{});  // stop at once on release, don't wait for staleness
  }
  return true;
}

void TeleopKeys::tick() {
  if (!anyHeld()) {
    timer_.stop();
    return;
  }
  emit operatorCommand(currentCommand());
}

bool TeleopKeys::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() != QEvent::KeyPress && event->type() != QEvent::KeyRelease) return false;
  if (!watched->isWidgetType()) return false;
  auto* ke = static_cast<QKeyEvent*>(event);
  if (ke->modifiers() & (Qt::ControlModifier | Qt::AltModifier | Qt::MetaModifier)) return false;
  const bool estopKey = ke->key() == Qt::Key_Space;
  if (isTextEntry(QApplication::focusWidget()) && !(estopKey && !qobject_cast<QLineEdit*>(QApplication::focusWidget())))
    return false;
  return handleKey(ke->key(), event->type() == QEvent::KeyPress, ke->isAutoRepeat());
}

}  // namespace sightline::gui
