#pragma once
// An on-screen joystick: press inside the pad and drag. Holding the mouse
// button is the deadman — the command goes out while the button is held (and
// every 50 ms for the arbiter's stale guard), and releasing it, leaving the
// window or hiding the widget sends one zero at once. Up is forward, left
// turns counter-clockwise; the gamepad mapping's deadzone, expo and maximum
// speeds apply, so the pad and the mouse feel the same.
#include <QTimer>
#include <QWidget>

#include "sightline/control/gamepad_mapping.hpp"
#include "sightline/widgets/metatypes.hpp"

namespace sightline::gui {

class JoystickWidget : public QWidget {
  Q_OBJECT
 public:
  explicit JoystickWidget(QWidget *parent = nullptr);
  // Only the shaping and speeds are used; the axes and buttons are the mouse's.
  void setMapping(const GamepadMapping &m);
  bool dragging() const { return dragging_; }
  // Knob deflection: x right, y up, each in [-1, 1] (inside the unit circle).
  QPointF deflection() const { return knob_; }
  QSize sizeHint() const override { return {180, 180}; }
  QSize minimumSizeHint() const override { return {110, 110}; }

 public slots:
  void estopEngaged();  // stop sending; the next press starts afresh

 signals:
  void operatorCommand(const sightline::Twist &t);

 protected:
  void paintEvent(QPaintEvent *) override;
  void mousePressEvent(QMouseEvent *e) override;
  void mouseMoveEvent(QMouseEvent *e) override;
  void mouseReleaseEvent(QMouseEvent *e) override;
  void hideEvent(QHideEvent *e) override;
  void changeEvent(QEvent *e) override;

 private:
  void moveKnob(const QPointF &widgetPos);
  void release();
  void send();
  QRectF padRect() const;
  GamepadSnapshot snapshot() const;
  GamepadTeleop teleop_;
  QPointF knob_{0, 0};
  bool dragging_ = false;
  QTimer timer_;
};

}  // namespace sightline::gui
