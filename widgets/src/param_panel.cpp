#include "sightline/widgets/param_panel.hpp"

#include <cmath>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>

namespace sightline::gui {

namespace {
// Sliders are integer; numbers map onto ticks of the spec's step (capped so huge ranges stay usable).
int tickCount(const ParamSpec& s) {
  const double step = s.step > 0 ? s.step : (s.max - s.min) / 100.0;
  const double n = step > 0 ? std::round((s.max - s.min) / step) : 100.0;
  return static_cast<int>(std::clamp(n, 1.0, 1000.0));
}
int toTick(const ParamSpec& s, double v) {
  if (s.max <= s.min) return 0;
  return static_cast<int>(std::lround((v - s.min) / (s.max - s.min) * tickCount(s)));
}
double fromTick(const ParamSpec& s, int t) {
  double v = s.min + (s.max - s.min) * t / tickCount(s);
  if (s.type == ParamType::Int) v = std::round(v);
  return std::clamp(v, s.min, s.max);
}
int decimalsFor(double step) {
  if (step <= 0) return 3;
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
}
}  // namespace

ParamPanel::ParamPanel(const ParamTable& table, const ParamValues& initial, QWidget* parent)
    : QWidget(parent), table_(table), values_(initial) {
  qRegisterMetaType<sightline::ParamValues>("sightline::ParamValues");
  setObjectName("parameters");
  if (values_.table() != &table_) values_ = ParamValues(&table_);
  build();
}

void ParamPanel::build() {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(4, 4, 4, 4);
  auto* buttons = new QHBoxLayout;
  auto* load = new QPushButton(tr("Load preset…"), this);
  auto* save = new QPushButton(tr("Save preset…"), this);
  auto* reset = new QPushButton(tr("Defaults"), this);
  load->setToolTip(tr("Load a JSON preset; a bad file changes nothing"));
  save->setToolTip(tr("Save the current values as a JSON preset"));
  reset->setToolTip(tr("Reset every parameter to its default"));
  for (auto* b : {load, save, reset}) {
    b->setFocusPolicy(Qt::NoFocus);
    buttons->addWidget(b);
  }
  outer->addLayout(buttons);
  connect(load, &QPushButton::clicked, this, &ParamPanel::askLoad);
  connect(save, &QPushButton::clicked, this, &ParamPanel::askSave);
  connect(reset, &QPushButton::clicked, this, &ParamPanel::resetToDefaults);

  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  auto* inner = new QWidget(scroll);
  auto* col = new QVBoxLayout(inner);
  col->setContentsMargins(0, 0, 0, 0);
  std::map<std::string, QFormLayout*> groups;
  for (const ParamSpec& s : table_.specs()) {
    const std::string g = s.group.empty() ? std::string("General") : s.group;
    auto it = groups.find(g);
    if (it == groups.end()) {
      // '&' would be taken as a mnemonic marker ("Ulrich & Nourbakhsh").
      auto* box = new QGroupBox(QString::fromStdString(g).replace('&', QStringLiteral("&&")), inner);
      auto* form = new QFormLayout(box);
      form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
      form->setContentsMargins(6, 4, 6, 4);
      col->addWidget(box);
      it = groups.emplace(g, form).first;
    }
    QString label = QString::fromStdString(s.label.empty() ? s.key : s.label);
    if (!s.unit.empty()) label += QStringLiteral(" [%1]").arg(QString::fromStdString(s.unit));
    const QString tip = QStringLiteral("<b>%1</b> (%2)<br>%3")
                            .arg(label.toHtmlEscaped(), QString::fromStdString(s.key).toHtmlEscaped(),
                                 QString::fromStdString(s.help).toHtmlEscaped());
    auto* lab = new QLabel(label, inner);
    lab->setToolTip(tip);
    Control c = makeControl(s, inner, lab, it->second);
    c.main->setToolTip(tip);
    c.main->setObjectName(QString::fromStdString("param:" + s.key));
    if (c.spin) c.spin->setToolTip(tip);
    controls_[s.key] = c;
    showValue(c, values_.get(s.key));
  }
  col->addStretch(1);
  scroll->setWidget(inner);
  outer->addWidget(scroll, 1);
}

ParamPanel::Control ParamPanel::makeControl(const ParamSpec& s, QWidget* inner, QLabel* lab, QFormLayout* form) {
  Control c;
  c.spec = &s;
  const std::string key = s.key;
  switch (s.type) {
    case ParamType::Bool: {
      auto* cb = new QCheckBox(inner);
      connect(cb, &QCheckBox::toggled, this, [this, key](bool on) { applyFromControl(key, on ? 1.0 : 0.0); });
      c.main = cb;
      form->addRow(lab, cb);
      break;
    }
    case ParamType::Choice: {
      auto* combo = new QComboBox(inner);
      for (const auto& ch : s.choices) combo->addItem(QString::fromStdString(ch));
      connect(combo, qOverload<int>(&QComboBox::currentIndexChanged), this,
              [this, key](int i) { applyFromControl(key, i); });
      c.main = combo;
      form->addRow(lab, combo);
      break;
    }
    case ParamType::Int:
    case ParamType::Double: {
      auto* row = new QWidget(inner);
      auto* h = new QHBoxLayout(row);
      h->setContentsMargins(0, 0, 0, 0);
      auto* slider = new QSlider(Qt::Horizontal, row);
      slider->setRange(0, tickCount(s));
      slider->setMinimumWidth(90);
      QAbstractSpinBox* spin = nullptr;
      if (s.type == ParamType::Int) {
        auto* sb = new QSpinBox(row);
        sb->setRange(static_cast<int>(s.min), static_cast<int>(s.max));
        sb->setSingleStep(std::max(1, static_cast<int>(s.step)));
        connect(sb, qOverload<int>(&QSpinBox::valueChanged), this, [this, key](int v) { applyFromControl(key, v); });
        spin = sb;
      } else {
        auto* sb = new QDoubleSpinBox(row);
        sb->setDecimals(decimalsFor(s.step));
        sb->setRange(s.min, s.max);
        sb->setSingleStep(s.step > 0 ? s.step : 0.01);
        connect(sb, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
                [this, key](double v) { applyFromControl(key, v); });
        spin = sb;
      }
      spin->setKeyboardTracking(false);
      spin->setMinimumWidth(70);
      const ParamSpec* sp = &s;
      connect(slider, &QSlider::valueChanged, this, [this, key, sp](int t) { applyFromControl(key, fromTick(*sp, t)); });
      h->addWidget(slider, 1);
      h->addWidget(spin);
      c.main = slider;
      c.spin = spin;
      form->addRow(lab, row);
      break;
    }
  }
  return c;
}

QWidget* ParamPanel::controlFor(const std::string& key) const {
  auto it = controls_.find(key);
  return it == controls_.end() ? nullptr : it->second.main;
}

void ParamPanel::showValue(const Control& c, double value) {
  const QSignalBlocker b1(c.main);
  if (auto* cb = qobject_cast<QCheckBox*>(c.main)) cb->setChecked(value != 0.0);
  else if (auto* combo = qobject_cast<QComboBox*>(c.main)) combo->setCurrentIndex(static_cast<int>(value));
  else if (auto* sl = qobject_cast<QSlider*>(c.main)) sl->setValue(toTick(*c.spec, value));
  if (c.spin) {
    const QSignalBlocker b2(c.spin);
    if (auto* sb = qobject_cast<QSpinBox*>(c.spin)) sb->setValue(static_cast<int>(value));
    else if (auto* dsb = qobject_cast<QDoubleSpinBox*>(c.spin)) dsb->setValue(value);
  }
}

void ParamPanel::applyFromControl(const std::string& key, double value) {
  const std::string err = values_.set(key, value);
  auto it = controls_.find(key);
  if (it != controls_.end()) showValue(it->second, values_.get(key));  // keep slider and spin box in step
  if (!err.empty()) {
    emit statusMessage(QString::fromStdString(err));
    return;
  }
  emit paramsChanged(values_);
}

void ParamPanel::setValues(const ParamValues& v) {
  if (v.table() != &table_) {
    emit statusMessage(tr("parameter values belong to another table; ignored"));
    return;
  }
  values_ = v;
  for (const auto& [key, c] : controls_) showValue(c, values_.get(key));
  emit paramsChanged(values_);
}

void ParamPanel::resetToDefaults() {
  setValues(ParamValues(&table_));
  emit statusMessage(tr("parameters reset to defaults"));
}

QString ParamPanel::loadPresetFile(const QString& path) {
  ParamValues next = values_;
  const std::string err = next.loadPreset(path.toStdString());
  if (!err.empty()) {
    const QString msg = tr("preset not loaded: %1").arg(QString::fromStdString(err));
    emit statusMessage(msg);
    return msg;
  }
  setValues(next);
  emit statusMessage(tr("preset loaded: %1").arg(path));
  emit presetFileChanged(path);
  return {};
}

QString ParamPanel::savePresetFile(const QString& path) {
  const std::string err = values_.savePreset(path.toStdString());
  if (!err.empty()) {
    const QString msg = tr("preset not saved: %1").arg(QString::fromStdString(err));
    emit statusMessage(msg);
    return msg;
  }
  emit statusMessage(tr("preset saved: %1").arg(path));
  emit presetFileChanged(path);
  return {};
}

void ParamPanel::askLoad() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Load preset"), lastDir_, tr("Presets (*.json);;All files (*)"));
  if (path.isEmpty()) return;
  lastDir_ = QFileInfo(path).absolutePath();
  loadPresetFile(path);
}

void ParamPanel::askSave() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save preset"), lastDir_, tr("Presets (*.json)"));
  if (path.isEmpty()) return;
  lastDir_ = QFileInfo(path).absolutePath();
  savePresetFile(path);
}

}  // namespace sightline::gui
