#include "sightline/widgets/calibration_mount_page.hpp"

#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QMessageBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include <opencv2/imgproc.hpp>

#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {
namespace {

QDoubleSpinBox* spin(double lo, double hi, double value, const QString& suffix, int decimals) {
  auto* s = new QDoubleSpinBox;
  s->setRange(lo, hi);
  s->setDecimals(decimals);
  s->setSingleStep(decimals >= 3 ? 0.01 : 1);
  s->setSuffix(suffix);
  s->setValue(value);
  return s;
}

// Floor polyline (robot frame, z = 0) drawn where it projects into the image.
void drawFloorLine(cv::Mat& img, const RobotProjector& proj, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const cv::Scalar& colour) {
  constexpr int kSteps = 40;
  std::optional<cv::Point> prev;
  const cv::Rect inside(-img.cols, -img.rows, 3 * img.cols, 3 * img.rows);  // far-off points are not drawn
  for (int i = 0; i <= kSteps; ++i) {
    const auto px = proj(a + (b - a) * (double(i) / kSteps));
    std::optional<cv::Point> p;
    if (px && inside.contains(cv::Point(int((*px)[0]), int((*px)[1])))) p = cv::Point(int((*px)[0]), int((*px)[1]));
    if (p && prev) cv::line(img, *prev, *p, colour, 1, cv::LINE_AA);
    prev = p;
  }
}

}  // namespace

CalibrationMountPage::CalibrationMountPage(QWidget* parent) : QWidget(parent) {
  setObjectName("calibrationMountPage");
  auto* top = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  image_ = new QLabel(tr("waiting for frames…"));
  image_->setMinimumSize(640, 480);
  image_->setAlignment(Qt::AlignCenter);
  image_->setStyleSheet("background: #202020; color: #c0c0c0;");
  left->addWidget(image_, 1);
  status_ = new QLabel(tr("Lay the board flat on the floor, enter where its centre is in the robot frame "
                          "(x forward, y left), then Estimate. The grid shows the floor as the mount sees it."));
  status_->setWordWrap(true);
  left->addWidget(status_);
  top->addLayout(left, 1);
  auto* right = new QVBoxLayout;
  auto* form = new QFormLayout;
  x_m_ = spin(-10, 10, 0.5, " m", 3);
  y_m_ = spin(-10, 10, 0.0, " m", 3);
  yaw_deg_ = spin(-180, 180, 0.0, "°", 1);
  yaw_deg_->setToolTip(tr("The board's long side turned from the robot's y axis, counter-clockwise"));
  form->addRow(tr("Board centre X"), x_m_);
  form->addRow(tr("Board centre Y"), y_m_);
  form->addRow(tr("Board yaw"), yaw_deg_);
  right->addLayout(form);
  estimate_ = new QPushButton(tr("Estimate mount"));
  connect(estimate_, &QPushButton::clicked, this, &CalibrationMountPage::estimate);
  right->addWidget(estimate_);
  mount_ = new QLabel;
  right->addWidget(mount_);
  right->addStretch(1);
  save_ = new QPushButton(tr("Save…"));
  save_->setObjectName("mountSaveButton");
  save_->setEnabled(false);
  right->addWidget(save_);
  connect(save_, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save camera file with the mount"), "camera.yaml",
                                                      tr("Camera files (*.yaml *.yml)"));
    if (path.isEmpty()) return;
    if (const QString err = saveTo(path); !err.isEmpty())
      QMessageBox::warning(this, tr("Camera file not saved"), tr("%1\n\nNo file was changed.").arg(err));
  });
  top->addLayout(right);
  for (QDoubleSpinBox* s : {x_m_, y_m_, yaw_deg_})
    connect(s, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] { showImage(); });
  setCamera(camera_);
}

CalibrationMountPage::~CalibrationMountPage() {
  if (worker_.joinable()) worker_.join();
}

void CalibrationMountPage::setCamera(const CameraModel& camera) {
  camera_ = camera;
  const Mount& m = camera_.mount;
  mount_->setText(tr("%1\nheight %2 m  pitch %3°\nroll %4°  yaw %5°\nx %6 m  y %7 m")
                      .arg(estimated_ ? tr("Estimated mount (RMS %1 px)").arg(rms_px_, 0, 'f', 2) : tr("Current mount"))
                      .arg(m.height_m, 0, 'f', 3).arg(m.pitch_deg, 0, 'f', 2).arg(m.roll_deg, 0, 'f', 2)
                      .arg(m.yaw_deg, 0, 'f', 2).arg(m.x_m, 0, 'f', 3).arg(m.y_m, 0, 'f', 3));
  showImage();
}

void CalibrationMountPage::setPlacement(const calib::BoardPlacement& p) {
  x_m_->setValue(p.centre_x_m);
  y_m_->setValue(p.centre_y_m);
  yaw_deg_->setValue(p.yaw_deg);
}

calib::BoardPlacement CalibrationMountPage::placement() const {
  return {x_m_->value(), y_m_->value(), yaw_deg_->value()};
}

QString CalibrationMountPage::statusText() const { return status_->text(); }

void CalibrationMountPage::setFrame(const cv::Mat& image) {
  if (image.empty()) return;
  latest_ = image;
  if (isVisible()) showImage();
}

void CalibrationMountPage::estimate() {
  if (busy_) return;
  if (latest_.empty()) return status_->setText(tr("No frame yet."));
  if (latest_.cols != camera_.width || latest_.rows != camera_.height)
    return status_->setText(tr("The frame is %1x%2 but the camera is %3x%4: calibrate the intrinsics at this size first.")
                                .arg(latest_.cols).arg(latest_.rows).arg(camera_.width).arg(camera_.height));
  if (worker_.joinable()) worker_.join();
  busy_ = true;
  estimate_->setEnabled(false);
  status_->setText(tr("Looking for the board…"));
  worker_ = std::thread([this, img = latest_, cam = camera_, board = board_, place = placement()] {
    calib::MountResult res;
    std::string err;
    bool ok = false;
    if (const auto corners = calib::findBoard(img, board, calib::BoardDetector::SectorBased); !corners)
      err = "no " + std::to_string(board.cols) + "x" + std::to_string(board.rows) + " board found in the frame";
    else if ((ok = calib::calibrateMount(cam, board, place, {*corners}, res, err)) &&
             !(res.mount.height_m > 0.01 && res.mount.height_m < 5.0)) {
      ok = false;
      err = "the measured camera height " + std::to_string(res.mount.height_m) +
            " m is implausible; check the board centre and the square size";
    }
    QMetaObject::invokeMethod(
        this, [this, ok, m = res.mount, rms = res.rms_px, e = QString::fromStdString(err)] { onEstimate(ok, m, rms, e); },
        Qt::QueuedConnection);
  });
}

void CalibrationMountPage::onEstimate(bool ok, const Mount& m, double rms, const QString& err) {
  busy_ = false;
  estimate_->setEnabled(true);
  if (!ok) {
    status_->setText(tr("Mount not found: %1").arg(err));
  } else {
    estimated_ = true;
    rms_px_ = rms;
    CameraModel c = camera_;
    c.mount = m;
    setCamera(c);
    save_->setEnabled(true);
    status_->setText(rms > 2.0 ? tr("Large reprojection error: check the board centre, yaw and the intrinsics.")
                               : tr("Mount estimated: the grid should lie on the floor's lines. Save writes it."));
  }
  emit estimateFinished(ok);
}

cv::Mat CalibrationMountPage::overlay() const {
  if (latest_.empty()) return {};
  cv::Mat img;
  if (latest_.channels() == 1) cv::cvtColor(latest_, img, cv::COLOR_GRAY2BGR);
  else img = latest_.clone();
  const RobotProjector proj(camera_);
  const cv::Scalar grid(80, 220, 80), board(0, 220, 255);
  for (double x = 0.25; x <= 3.001; x += 0.25) drawFloorLine(img, proj, {x, -1.5, 0}, {x, 1.5, 0}, grid);
  for (double y = -1.5; y <= 1.501; y += 0.25) drawFloorLine(img, proj, {0.1, y, 0}, {3.0, y, 0}, grid);
  const auto c = calib::boardCornersOnFloor(board_, placement());
  const int n = board_.cols * board_.rows;
  if (static_cast<int>(c.size()) == n) {
    const int idx[5] = {0, board_.cols - 1, n - 1, n - board_.cols, 0};
    for (int i = 0; i < 4; ++i)
      drawFloorLine(img, proj, {c[idx[i]].x, c[idx[i]].y, 0}, {c[idx[i + 1]].x, c[idx[i + 1]].y, 0}, board);
  }
  return img;
}

void CalibrationMountPage::showImage() {
  const cv::Mat img = overlay();
  if (img.empty()) return;
  image_->setPixmap(QPixmap::fromImage(matToQImage(img)).scaled(image_->size(), Qt::KeepAspectRatio,
                                                                Qt::SmoothTransformation));
}

QString CalibrationMountPage::saveTo(const QString& path) {
  if (!estimated_) return tr("nothing to save: estimate the mount first");
  const std::string err = writeCameraFile(path.toStdString(), camera_);
  if (!err.empty()) {
    status_->setText(tr("Not saved: %1").arg(QString::fromStdString(err)));
    return QString::fromStdString(err);
  }
  status_->setText(tr("Wrote %1.").arg(path));
  return {};
}

}  // namespace sightline::gui
