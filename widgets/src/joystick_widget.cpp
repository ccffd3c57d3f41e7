#include "sightline/widgets/joystick_widget.hpp"

#include <QEvent>
#include <QMouseEvent>
#include <QPainter>
#include <cmath>

namespace sightline::gui {

namespace {
// The mouse as a pad: axis 0 = x (right +), axis 1 = y (down +, SDL's
// convention), button 0 = held.
GamepadMapping mouseMapping(GamepadMapping m) {
  m.turnAxis = 0;
  m.forwardAxis = 1;
  m.invertTurn = true;
  m.invertForward = true;
  m.deadmanButton = 0;
  m.estopButton = 1;
  return m;
}
}  // namespace

JoystickWidget::JoystickWidget(QWidget *parent) : QWidget(parent), teleop_(mouseMapping({})) {
  setObjectName("joystickWidget");
  setToolTip(
      tr("On-screen joystick: press and drag (up = forward, left = turn "
         "left); release to stop"));
  setMouseTracking(false);
  setFocusPolicy(Qt::NoFocus);
  timer_.setInterval(20);
  connect(&timer_, &QTimer::timeout, this, &JoystickWidget::send);
}

void JoystickWidget::setMapping(const GamepadMapping &m) { teleop_.setMapping(mouseMapping(m)); }

QRectF JoystickWidget::padRect() const {
  const double side = std::min(width(), height()) - 12.0;
  return {(width() - side) / 2.0, (height() - side) / 2.0, side, side};
}

GamepadSnapshot JoystickWidget::snapshot() const {
  GamepadSnapshot s;
  s.axes = {knob_.x(), -knob_.y()};
  s.buttons = {dragging_, false};
  return s;
}

void JoystickWidget::send() {
  const auto out = teleop_.update(snapshot(), monotonicSeconds());
  if (out.command) emit operatorCommand(*out.command);
}

void JoystickWidget::moveKnob(const QPointF &p) {
  const QRectF r = padRect();
  const double radius = r.width() / 2.0;
  if (radius <= 0) return;
  QPointF d((p.x() - r.center().x()) / radius, -(p.y() - r.center().y()) / radius);
  const double len = std::hypot(d.x(), d.y());
  if (len > 1.0) d /= len;
  knob_ = d;
  update();
}

void JoystickWidget::release() {
  if (!dragging_) return;
  dragging_ = false;
  knob_ = {0, 0};
  timer_.stop();
  send();  // deadman up: one zero at once
  update();
}

void JoystickWidget::estopEngaged() {
  const auto out = teleop_.estopEngaged();
  dragging_ = false;
  knob_ = {0, 0};
  timer_.stop();
  send();  // clears the lock (the mouse is "up" now)
  if (out.command) emit operatorCommand(*out.command);
  update();
}

void JoystickWidget::mousePressEvent(QMouseEvent *e) {
  if (e->button() != Qt::LeftButton) return;
  const QRectF r = padRect();
  const QPointF c = r.center();
  if (std::hypot(e->pos().x() - c.x(), e->pos().y() - c.y()) > r.width() / 2.0) return;  // outside the pad
  dragging_ = true;
  moveKnob(e->pos());
  send();
  timer_.start();
}

void JoystickWidget::mouseMoveEvent(QMouseEvent *e) {
  if (!dragging_) return;
  moveKnob(e->pos());
  send();
}

void JoystickWidget::mouseReleaseEvent(QMouseEvent *e) {
  if (e->button() == Qt::LeftButton) release();
}

void JoystickWidget::hideEvent(QHideEvent *e) {
  release();
  QWidget::hideEvent(e);
}

void JoystickWidget::changeEvent(QEvent *e) {
  if (e->type() == QEvent::EnabledChange && !isEnabled()) release();
  if (e->type() == QEvent::ActivationChange && !isActiveWindow()) release();
  QWidget::changeEvent(e);
}

void JoystickWidget::paintEvent(QPaintEvent *) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QRectF r = padRect();
  const double radius = r.width() / 2.0;
  const GamepadMapping &m = teleop_.mapping();
  p.setPen(QPen(palette().mid().color(), 1.5));
  p.setBrush(dragging_ ? QColor(40, 90, 60) : palette().base().color());
  p.drawEllipse(r);
  // The deadzone ring, so the user sees where motion starts.
  p.setPen(QPen(palette().mid().color(), 1, Qt::DashLine));
  p.setBrush(Qt::NoBrush);
  p.drawEllipse(r.center(), radius * m.deadzone, radius * m.deadzone);
  p.drawLine(QPointF(r.center().x(), r.top() + 4), QPointF(r.center().x(), r.bottom() - 4));
  p.drawLine(QPointF(r.left() + 4, r.center().y()), QPointF(r.right() - 4, r.center().y()));
  p.setPen(palette().text().color());
  p.drawText(r.adjusted(0, 4, 0, 0), Qt::AlignHCenter | Qt::AlignTop, tr("fwd"));
  const QPointF k(r.center().x() + knob_.x() * radius, r.center().y() - knob_.y() * radius);
  p.setPen(QPen(Qt::black, 1));
  p.setBrush(dragging_ ? QColor(90, 200, 120) : QColor(150, 150, 150));
  p.drawEllipse(k, radius * 0.09, radius * 0.09);  // smaller than a typical deadzone ring
  if (dragging_) {
    const Twist t = gamepadTwist(m, snapshot());
    p.setPen(Qt::white);
    p.drawText(r.adjusted(0, 0, 0, -6), Qt::AlignHCenter | Qt::AlignBottom,
               tr("%1 m/s  %2 rad/s").arg(t.v_mps, 0, 'f', 2).arg(t.w_radps, 0, 'f', 2));
  }
}

}  // namespace sightline::gui
