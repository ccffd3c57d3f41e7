#include "sightline/widgets/camera_controls_panel.hpp"

#include <cmath>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <opencv2/videoio.hpp>

namespace sightline::gui {
namespace {

const std::pair<int, int> kSizes[] = {{320, 240}, {640, 480}, {800, 600}, {1280, 720}, {1920, 1080}};
const int kRates[] = {5, 10, 15, 20, 25, 30, 60};

QDoubleSpinBox* spin(double lo, double hi, double step, const QString& suffix = {}) {
  auto* s = new QDoubleSpinBox;
  s->setRange(lo, hi);
  s->setSingleStep(step);
  s->setDecimals(0);
  s->setSuffix(suffix);
  s->setKeyboardTracking(false);  // one set per finished edit, not per key
  return s;
}

bool isToggleOn(int property, double v) {
  return property == cv::CAP_PROP_AUTO_EXPOSURE ? v != kV4l2ExposureManual : v != 0;
}

}  // namespace

CameraControlsPanel::CameraControlsPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("cameraControls");
  auto* col = new QVBoxLayout(this);
  device_ = new QLabel;
  device_->setWordWrap(true);
  col->addWidget(device_);
  auto* form = new QFormLayout;
  col->addLayout(form);
  setLayout(col);
  auto* autoExp = new QCheckBox;
  auto* exposure = spin(1, 10000, 10);
  auto* autoWb = new QCheckBox;
  auto* wb = spin(2000, 10000, 100, " K");
  auto* gain = spin(0, 255, 1);
  auto* size = new QComboBox;
  for (const auto& [w, h] : kSizes) size->addItem(QString("%1 × %2").arg(w).arg(h), QSize(w, h));
  auto* rate = new QComboBox;
  for (int r : kRates) rate->addItem(QString("%1 fps").arg(r), r);
  addRow(form, cv::CAP_PROP_AUTO_EXPOSURE, tr("Auto exposure"), autoExp, true);
  addRow(form, cv::CAP_PROP_EXPOSURE, tr("Exposure"), exposure);
  addRow(form, cv::CAP_PROP_AUTO_WB, tr("Auto white balance"), autoWb, true);
  addRow(form, cv::CAP_PROP_WB_TEMPERATURE, tr("White balance"), wb);
  addRow(form, cv::CAP_PROP_GAIN, tr("Gain"), gain);
  addRow(form, cv::CAP_PROP_FRAME_WIDTH, tr("Frame size"), size);
  addRow(form, cv::CAP_PROP_FPS, tr("Frame rate"), rate);
  connect(autoExp, &QCheckBox::toggled, this, [this](bool on) {
    apply(cv::CAP_PROP_AUTO_EXPOSURE, on ? kV4l2ExposureAuto : kV4l2ExposureManual);
  });
  connect(autoWb, &QCheckBox::toggled, this, [this](bool on) { apply(cv::CAP_PROP_AUTO_WB, on ? 1 : 0); });
  for (int prop : {cv::CAP_PROP_EXPOSURE, cv::CAP_PROP_WB_TEMPERATURE, cv::CAP_PROP_GAIN})
    connect(static_cast<QDoubleSpinBox*>(rows_[prop].editor), qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this, prop](double v) { apply(prop, v); });
  connect(size, qOverload<int>(&QComboBox::activated), this, [this, size](int i) {
    const QSize s = size->itemData(i).toSize();
    applyFrameSize(s.width(), s.height());
  });
  connect(rate, qOverload<int>(&QComboBox::activated), this,
          [this, rate](int i) { apply(cv::CAP_PROP_FPS, rate->itemData(i).toInt()); });
  auto* buttons = new QHBoxLayout;
  read_ = new QPushButton(tr("Read from camera"));
  fix_ = new QPushButton(tr("Fix for the floor model"));
  fix_->setToolTip(tr("Auto exposure and auto white balance off: the colour floor model needs a steady picture"));
  buttons->addWidget(read_);
  buttons->addWidget(fix_);
  col->addLayout(buttons);
  connect(read_, &QPushButton::clicked, this, &CameraControlsPanel::refresh);
  connect(fix_, &QPushButton::clicked, this, &CameraControlsPanel::fixForFloorModel);
  auto* hint = new QLabel(tr("A new frame size needs a camera file (--camera) for that size."));
  hint->setWordWrap(true);
  hint->setStyleSheet("color:#9aa0a8;");
  col->addWidget(hint);
  col->addStretch(1);
  setControls(nullptr);
}

void CameraControlsPanel::addRow(QFormLayout* form, int property, const QString& name, QWidget* editor, bool toggle) {
  Row r;
  r.name = name;
  r.editor = editor;
  r.toggle = toggle;
  r.note = new QLabel;
  r.note->setObjectName(QString("cameraNote%1").arg(property));
  r.note->setMinimumWidth(90);
  rows_[property] = r;
  auto* cell = new QWidget;
  auto* h = new QHBoxLayout(cell);
  h->setContentsMargins(0, 0, 0, 0);
  h->addWidget(editor);
  h->addWidget(r.note, 1);
  form->addRow(name, cell);
}

void CameraControlsPanel::setControls(std::shared_ptr<CameraControls> controls, const QString& why) {
  controls_ = std::move(controls);
  for (auto& [prop, row] : rows_) {
    row.editor->setEnabled(controls_ != nullptr);
    row.note->clear();
  }
  read_->setEnabled(controls_ != nullptr);
  fix_->setEnabled(controls_ != nullptr);
  if (!controls_) {
    device_->setText(tr("No local camera%1: these controls work with --source camera:N or /dev/videoN.")
                         .arg(why.isEmpty() ? QString() : tr(" (the source is %1)").arg(why)));
    return;
  }
  device_->setText(tr("Camera %1").arg(QString::fromStdString(controls_->device())));
  refresh();
}

QWidget* CameraControlsPanel::editorFor(int property) const {
  const auto it = rows_.find(property);
  return it == rows_.end() ? nullptr : it->second.editor;
}

QString CameraControlsPanel::noteFor(int property) const {
  const auto it = rows_.find(property);
  return it == rows_.end() ? QString() : it->second.note->text();
}

void CameraControlsPanel::setNote(int property, const QString& text, bool bad) {
  QLabel* n = rows_.at(property).note;
  n->setText(text);
  n->setStyleSheet(bad ? "color:#ef6c6c;" : "color:#9aa0a8;");
}

void CameraControlsPanel::showValue(int property, double v) {
  Row& row = rows_.at(property);
  const QSignalBlocker block(row.editor);
  if (auto* box = qobject_cast<QCheckBox*>(row.editor)) box->setChecked(isToggleOn(property, v));
  else if (auto* s = qobject_cast<QDoubleSpinBox*>(row.editor)) s->setValue(v);
  else if (auto* c = qobject_cast<QComboBox*>(row.editor)) {
    const int i = property == cv::CAP_PROP_FPS ? c->findData(static_cast<int>(std::lround(v))) : c->currentIndex();
    if (i >= 0) c->setCurrentIndex(i);
  }
}

void CameraControlsPanel::refresh() {
  if (!controls_) return;
  for (auto& [prop, row] : rows_) {
    if (prop == cv::CAP_PROP_FRAME_WIDTH) continue;
    if (const auto v = controls_->get(prop)) {
      showValue(prop, *v);
      setNote(prop, row.toggle ? (isToggleOn(prop, *v) ? tr("on") : tr("off")) : QString::number(*v), false);
    } else {
      setNote(prop, tr("not reported"), true);
    }
  }
  const auto w = controls_->get(cv::CAP_PROP_FRAME_WIDTH), h = controls_->get(cv::CAP_PROP_FRAME_HEIGHT);
  if (w && h) {
    auto* c = static_cast<QComboBox*>(rows_.at(cv::CAP_PROP_FRAME_WIDTH).editor);
    const QSignalBlocker block(c);
    c->setCurrentIndex(c->findData(QSize(static_cast<int>(*w), static_cast<int>(*h))));
    setNote(cv::CAP_PROP_FRAME_WIDTH, QString("%1 × %2").arg(*w).arg(*h), false);
  }
}

// After a set the device may round or ignore: what it reports is what the row shows.
QString CameraControlsPanel::readBack(int property, double asked) {
  const Row& row = rows_.at(property);
  const auto v = controls_->get(property);
  if (!v) {
    setNote(property, tr("set (not reported back)"), false);
    return {};
  }
  showValue(property, *v);
  const bool same = row.toggle ? isToggleOn(property, *v) == isToggleOn(property, asked)
                               : std::abs(*v - asked) <= 0.01 * std::max(1.0, std::abs(asked));
  if (same) {
    setNote(property, row.toggle ? (isToggleOn(property, *v) ? tr("on") : tr("off")) : QString::number(*v), false);
    return {};
  }
  const QString msg = tr("%1: asked %2, the camera reports %3").arg(row.name).arg(asked).arg(*v);
  setNote(property, tr("reports %1").arg(*v), true);
  emit message(msg);
  return msg;
}

QString CameraControlsPanel::apply(int property, double value) {
  if (!controls_ || !rows_.count(property)) return tr("no local camera");
  if (!controls_->set(property, value)) {
    const QString msg = tr("camera %1: %2 is not supported (the driver refused it)")
                            .arg(QString::fromStdString(controls_->device()), rows_.at(property).name.toLower());
    setNote(property, tr("not supported"), true);
    emit message(msg);
    return msg;
  }
  return readBack(property, value);
}

QString CameraControlsPanel::applyFrameSize(int width, int height) {
  if (!controls_) return tr("no local camera");
  if (!controls_->set(cv::CAP_PROP_FRAME_WIDTH, width) || !controls_->set(cv::CAP_PROP_FRAME_HEIGHT, height)) {
    const QString msg = tr("camera %1: frame size %2 × %3 is not supported")
                            .arg(QString::fromStdString(controls_->device())).arg(width).arg(height);
    setNote(cv::CAP_PROP_FRAME_WIDTH, tr("not supported"), true);
    emit message(msg);
    return msg;
  }
  const auto w = controls_->get(cv::CAP_PROP_FRAME_WIDTH), h = controls_->get(cv::CAP_PROP_FRAME_HEIGHT);
  refresh();
  if (w && h && (*w != width || *h != height)) {
    const QString msg = tr("frame size: asked %1 × %2, the camera gives %3 × %4").arg(width).arg(height).arg(*w).arg(*h);
    setNote(cv::CAP_PROP_FRAME_WIDTH, tr("gives %1 × %2").arg(*w).arg(*h), true);
    emit message(msg);
    return msg;
  }
  return {};
}

void CameraControlsPanel::fixForFloorModel() {
  const QString a = apply(cv::CAP_PROP_AUTO_EXPOSURE, kV4l2ExposureManual);
  const QString b = apply(cv::CAP_PROP_AUTO_WB, 0);
  if (a.isEmpty() && b.isEmpty()) emit message(tr("camera: auto exposure and auto white balance are off"));
}

}  // namespace sightline::gui
