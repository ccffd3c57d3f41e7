#include "sightline/widgets/gamepad_panel.hpp"

#include <QCheckBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QSaveFile>
#include <QSpinBox>
#include <QStandardPaths>
#include <QVBoxLayout>
#include <nlohmann/json.hpp>

#include "sightline/widgets/gamepad_input.hpp"
#include "sightline/widgets/joystick_widget.hpp"

namespace sightline::gui {

QString GamepadPanel::defaultConfigPath() {
  QString dir = QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation);
  if (dir.isEmpty()) dir = QDir::homePath() + "/.config";
  return QDir(dir).filePath("sightline/gamepad.json");
}

GamepadPanel::GamepadPanel(QWidget *parent, const QString &configPath)
    : QWidget(parent), path_(configPath.isEmpty() ? defaultConfigPath() : configPath) {
  setObjectName("gamepadPanel");
  updating_ = true;  // the editor's spin boxes emit while they are built
  auto *lay = new QVBoxLayout(this);
  device_ = new QLabel;
  device_->setObjectName("gamepad.device");
  device_->setWordWrap(true);
  lay->addWidget(device_);
  live_ = new QLabel;
  live_->setObjectName("gamepad.live");
  live_->setWordWrap(true);
  live_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  lay->addWidget(live_);
  joystick_ = new JoystickWidget;
  joystick_->setMaximumSize(320, 320);
  lay->addWidget(joystick_, 1, Qt::AlignHCenter);
  auto *box = new QGroupBox(tr("Mapping (saved on every change)"));
  box->setToolTip(tr("Saved to %1").arg(QDir::toNativeSeparators(path_)));
  auto *form = new QFormLayout(box);
  buildEditor(form);
  lay->addWidget(box);
  message_ = new QLabel;
  message_->setObjectName("gamepad.message");
  message_->setWordWrap(true);
  lay->addWidget(message_);

  input_ = new GamepadInput(this);
  const QString loadError = load();
  message_->setText(loadError);
  input_->setMapping(mapping_);
  joystick_->setMapping(mapping_);
  fwdAxis_->setValue(mapping_.forwardAxis);
  turnAxis_->setValue(mapping_.turnAxis);
  invFwd_->setChecked(mapping_.invertForward);
  invTurn_->setChecked(mapping_.invertTurn);
  deadzone_->setValue(mapping_.deadzone);
  expo_->setValue(mapping_.expo);
  maxV_->setValue(mapping_.maxV_mps);
  maxW_->setValue(mapping_.maxW_radps);
  deadman_->setValue(mapping_.deadmanButton);
  estop_->setValue(mapping_.estopButton);
  updating_ = false;

  // Direct: the pad's commands are emitted on its poll thread and must not wait
  // for the GUI thread.
  connect(input_, &GamepadInput::operatorCommand, this, &GamepadPanel::operatorCommand, Qt::DirectConnection);
  connect(input_, &GamepadInput::estopRequested, this, &GamepadPanel::estopRequested);
  connect(joystick_, &JoystickWidget::operatorCommand, this, &GamepadPanel::operatorCommand);
  connect(input_, &GamepadInput::deviceChanged, this, &GamepadPanel::showDevice);
  connect(input_, &GamepadInput::polled, this, &GamepadPanel::showLive);
  showDevice();
  showLive();
}

void GamepadPanel::buildEditor(QFormLayout *form) {
  auto index = [&](const char *name, const QString &tip) {
    auto *s = new QSpinBox;
    s->setObjectName(name);
    s->setRange(0, 63);
    s->setToolTip(tip);
    connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &GamepadPanel::editorChanged);
    return s;
  };
  auto number = [&](const char *name, double lo, double hi, double step, const QString &suffix, const QString &tip) {
    auto *s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setSingleStep(step);
    s->setDecimals(2);
    s->setSuffix(suffix);
    s->setToolTip(tip);
    connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &GamepadPanel::editorChanged);
    return s;
  };
  auto check = [&](const char *name, const QString &text) {
    auto *c = new QCheckBox(text);
    c->setObjectName(name);
    connect(c, &QCheckBox::toggled, this, &GamepadPanel::editorChanged);
    return c;
  };
  fwdAxis_ = index("gamepad.forwardAxis", tr("Axis for forward speed (1 = left stick Y on a mapped controller)"));
  invFwd_ = check("gamepad.invertForward", tr("invert"));
  turnAxis_ = index("gamepad.turnAxis", tr("Axis for turn rate (0 = left stick X)"));
  invTurn_ = check("gamepad.invertTurn", tr("invert"));
  auto row = [&](QWidget *a, QWidget *b) {
    auto *w = new QWidget;
    auto *h = new QHBoxLayout(w);
    h->setContentsMargins(0, 0, 0, 0);
    h->addWidget(a);
    h->addWidget(b);
    return w;
  };
  form->addRow(tr("forward axis"), row(fwdAxis_, invFwd_));
  form->addRow(tr("turn axis"), row(turnAxis_, invTurn_));
  deadzone_ = number("gamepad.deadzone", 0, 0.9, 0.01, {}, tr("Stick deflection read as zero (fraction of full)"));
  expo_ = number("gamepad.expo", 0, 1, 0.05, {}, tr("0 = linear, 1 = cubic: finer control near the centre"));
  maxV_ = number("gamepad.maxV", 0.01, 2.0, 0.05, tr(" m/s"), tr("Forward speed at full deflection"));
  maxW_ = number("gamepad.maxW", 0.01, 6.0, 0.1, tr(" rad/s"), tr("Turn rate at full deflection"));
  deadman_ = index("gamepad.deadmanButton", tr("Hold to drive; release stops at once (9 = left shoulder)"));
  estop_ = index("gamepad.estopButton", tr("Engages the e-stop (1 = B / circle); "
                                           "release it with space or the toolbar"));
  form->addRow(tr("deadzone"), deadzone_);
  form->addRow(tr("expo"), expo_);
  form->addRow(tr("max speed"), maxV_);
  form->addRow(tr("max turn rate"), maxW_);
  form->addRow(tr("deadman button"), deadman_);
  form->addRow(tr("e-stop button"), estop_);
}

void GamepadPanel::editorChanged() {
  if (updating_) return;
  GamepadMapping m;
  m.forwardAxis = fwdAxis_->value();
  m.invertForward = invFwd_->isChecked();
  m.turnAxis = turnAxis_->value();
  m.invertTurn = invTurn_->isChecked();
  m.deadzone = deadzone_->value();
  m.expo = expo_->value();
  m.maxV_mps = maxV_->value();
  m.maxW_radps = maxW_->value();
  m.deadmanButton = deadman_->value();
  m.estopButton = estop_->value();
  const QString err = setMapping(m);
  message_->setText(err.isEmpty() ? tr("mapping saved") : err);
  message_->setStyleSheet(err.isEmpty() ? QString() : "QLabel{color:#e06060;}");
}

QString GamepadPanel::setMapping(const GamepadMapping &m) {
  if (const std::string e = validate(m); !e.empty()) return QString::fromStdString(e);
  mapping_ = m;
  input_->setMapping(m);
  joystick_->setMapping(m);
  joystick_->update();
  if (!updating_) {
    updating_ = true;
    fwdAxis_->setValue(m.forwardAxis);
    turnAxis_->setValue(m.turnAxis);
    invFwd_->setChecked(m.invertForward);
    invTurn_->setChecked(m.invertTurn);
    deadzone_->setValue(m.deadzone);
    expo_->setValue(m.expo);
    maxV_->setValue(m.maxV_mps);
    maxW_->setValue(m.maxW_radps);
    deadman_->setValue(m.deadmanButton);
    estop_->setValue(m.estopButton);
    updating_ = false;
  }
  return save();
}

QString GamepadPanel::load() {
  QFile f(path_);
  if (!f.exists()) return {};
  if (!f.open(QIODevice::ReadOnly))
    return tr("gamepad mapping %1 not read: %2 (defaults used)").arg(path_, f.errorString());
  const nlohmann::json j = nlohmann::json::parse(f.readAll().toStdString(), nullptr, false);
  if (j.is_discarded()) return tr("gamepad mapping %1 is not valid JSON (defaults used)").arg(path_);
  GamepadMapping m;
  if (const std::string e = fromJson(j, m); !e.empty())
    return tr("%1 in %2 (defaults used)").arg(QString::fromStdString(e), path_);
  mapping_ = m;
  return {};
}

QString GamepadPanel::save() const {
  const QFileInfo fi(path_);
  if (!QDir().mkpath(fi.absolutePath()))
    return tr("mapping applied, not saved: cannot create %1").arg(fi.absolutePath());
  QSaveFile f(path_);  // temp file + rename: a crash never leaves half a file
  if (!f.open(QIODevice::WriteOnly)) return tr("mapping applied, not saved: %1").arg(f.errorString());
  f.write(QByteArray::fromStdString(toJson(mapping_).dump(2) + "\n"));
  if (!f.commit()) return tr("mapping applied, not saved: %1").arg(f.errorString());
  return {};
}

void GamepadPanel::estopEngaged() {
  input_->estopEngaged();
  joystick_->estopEngaged();
}

QString GamepadPanel::statusText() const { return device_->text(); }

void GamepadPanel::showDevice() {
  if (!input_->available())
    device_->setText(input_->error());
  else if (input_->connected())
    device_->setText(tr("gamepad: %1%2 — hold button %3 to drive")
                         .arg(input_->deviceName(), input_->isGameController() ? QString() : tr(" (raw joystick)"))
                         .arg(mapping_.deadmanButton));
  else
    device_->setText(
        tr("no gamepad — plug one in (hot-plug works), or drag "
           "the on-screen joystick"));
}

void GamepadPanel::showLive() {
  if (!isVisible()) return;  // the label is cheap, but not at 100 Hz when nobody sees it
  const GamepadSnapshot s = input_->snapshot();
  if (!input_->connected()) {
    live_->clear();
    return;
  }
  QStringList axes, held;
  for (std::size_t i = 0; i < s.axes.size(); ++i) axes << QStringLiteral("%1:%2").arg(i).arg(s.axes[i], 0, 'f', 2);
  for (std::size_t i = 0; i < s.buttons.size(); ++i)
    if (s.buttons[i]) held << QString::number(i);
  QString state = input_->awaitingDeadmanRelease() ? tr("release the deadman to re-arm")
                  : input_->driving()              ? tr("driving")
                                                   : tr("deadman up");
  live_->setText(
      tr("axes %1\nbuttons held: %2 — %3").arg(axes.join(' '), held.isEmpty() ? tr("none") : held.join(' '), state));
}

}  // namespace sightline::gui
