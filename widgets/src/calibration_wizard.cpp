#include "sightline/widgets/calibration_wizard.hpp"

#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QTabWidget>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/widgets/calibration_mount_page.hpp"
#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {
namespace {

// Auto-capture takes a view only when its (x, y, size, skew) differ from every
// kept view's by more than this in sum: ROS camera_calibration's rule for
// "a new view" (a stricter one than the core's corner-shift duplicate test,
// which only refuses near-identical images).
constexpr double kAutoMinParamDistance = 0.2;

bool sameBoard(const calib::BoardSpec& a, const calib::BoardSpec& b) {
  return a.cols == b.cols && a.rows == b.rows && a.square_m == b.square_m;
}

}  // namespace

CalibrationWizard::CalibrationWizard(QWidget* parent) : QDialog(parent) {
  setObjectName("calibrationWizard");
  setWindowTitle(tr("Calibrate camera"));
  calibrator_ = std::make_unique<calib::IntrinsicsCalibrator>(board_);
  buildUi();
  worker_ = std::thread([this] { workerLoop(); });
}

CalibrationWizard::~CalibrationWizard() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void CalibrationWizard::buildUi() {
  auto* outer = new QVBoxLayout(this);
  tabs_ = new QTabWidget;
  tabs_->setObjectName("calibrationTabs");
  outer->addWidget(tabs_);
  auto* intrinsicsPage = new QWidget;
  tabs_->addTab(intrinsicsPage, tr("Intrinsics"));
  mount_ = new CalibrationMountPage;
  mount_->setBoard(board_);
  tabs_->addTab(mount_, tr("Mount"));
  auto* top = new QHBoxLayout(intrinsicsPage);
  auto* left = new QVBoxLayout;
  image_ = new QLabel(tr("waiting for frames…"));
  image_->setObjectName("calibrationImage");
  image_->setMinimumSize(640, 480);
  image_->setAlignment(Qt::AlignCenter);
  image_->setStyleSheet("background: #202020; color: #c0c0c0;");
  left->addWidget(image_, 1);
  status_ = new QLabel;
  status_->setObjectName("calibrationStatus");
  status_->setWordWrap(true);
  left->addWidget(status_);
  top->addLayout(left, 1);

  top->addLayout(buildControls());
  setStatus(tr("Show the board to the camera: across the image, near and far, tilted."));
}

// The right-hand column: board fields, coverage bars, capture, views, calibrate, save.
QLayout* CalibrationWizard::buildControls() {
  auto* right = new QVBoxLayout;
  auto* form = new QFormLayout;
  boardSize_ = new QLineEdit(QString("%1x%2").arg(board_.cols).arg(board_.rows));
  boardSize_->setToolTip(tr("Inner corners of the chessboard, COLSxROWS (OpenCV's count); or a whole ChArUco "
                            "spec, charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT (squares; the Square field is then unused)"));
  square_mm_ = new QDoubleSpinBox;
  square_mm_->setRange(1, 1000);
  square_mm_->setDecimals(1);
  square_mm_->setSuffix(" mm");
  square_mm_->setValue(board_.square_m * 1000);
  form->addRow(tr("Chessboard"), boardSize_);
  form->addRow(tr("Square"), square_mm_);
  connect(boardSize_, &QLineEdit::editingFinished, this, &CalibrationWizard::applyBoardFields);
  connect(square_mm_, &QDoubleSpinBox::editingFinished, this, &CalibrationWizard::applyBoardFields);
  const char* names[4] = {"X", "Y", "Size", "Skew"};
  for (int i = 0; i < 4; ++i) {
    bars_[i] = new QProgressBar;
    bars_[i]->setRange(0, 100);
    bars_[i]->setToolTip(tr("Coverage: share of the span ROS camera_calibration asks for"));
    form->addRow(tr(names[i]), bars_[i]);
  }
  right->addLayout(form);
  auto* row = new QHBoxLayout;
  auto_ = new QCheckBox(tr("Auto-capture"));
  auto_->setChecked(true);
  auto_->setToolTip(tr("Keep a view when the board is sharp and placed unlike every kept view"));
  connect(auto_, &QCheckBox::toggled, this, &CalibrationWizard::setAutoCapture);
  auto* capture = new QPushButton(tr("Capture"));
  capture->setObjectName("captureButton");
  connect(capture, &QPushButton::clicked, this, &CalibrationWizard::captureNow);
  row->addWidget(auto_);
  row->addWidget(capture);
  right->addLayout(row);
  views_ = new QTreeWidget;
  views_->setObjectName("calibrationViews");
  views_->setColumnCount(3);
  views_->setHeaderLabels({tr("View"), tr("Edge px"), tr("Error px")});
  views_->setRootIsDecorated(false);
  views_->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
  right->addWidget(views_, 1);
  rms_ = new QLabel(tr("not calibrated"));
  rms_->setObjectName("calibrationRms");
  right->addWidget(rms_);
  undistort_ = new QCheckBox(tr("Undistorted preview"));
  undistort_->setEnabled(false);
  connect(undistort_, &QCheckBox::toggled, this, [this] { showImage(); });
  right->addWidget(undistort_);
  auto* buttons = new QHBoxLayout;
  calibrate_ = new QPushButton(tr("Calibrate"));
  calibrate_->setObjectName("calibrateButton");
  connect(calibrate_, &QPushButton::clicked, this, [this] { calibrateNow(); });
  save_ = new QPushButton(tr("Save…"));
  save_->setObjectName("saveButton");
  save_->setEnabled(false);
  connect(save_, &QPushButton::clicked, this, &CalibrationWizard::saveWithDialog);
  buttons->addWidget(calibrate_);
  buttons->addWidget(save_);
  right->addLayout(buttons);
  return right;
}

void CalibrationWizard::applyBoardFields() {
  if (!setBoard(boardSize_->text(), square_mm_->value() / 1000)) return;
}

bool CalibrationWizard::setBoard(const QString& colsXRows, double square_m) {
  std::string err;
  const std::string text = colsXRows.trimmed().toStdString();
  const bool charuco = text.rfind("charuco:", 0) == 0;  // a whole ChArUco spec
  const auto spec = charuco ? calib::parseBoardSpec(text, err, calib::BoardKinds::Any)
                            : calib::parseBoardSpec("chessboard:" + text + ":" + std::to_string(square_m), err);
  if (!spec) {
    setStatus(tr("Board: %1").arg(QString::fromStdString(err)), true);
    return false;
  }
  if (sameBoard(*spec, board_)) return true;
  {
    std::scoped_lock lock(mutex_, calMutex_);
    board_ = *spec;
    calibrator_ = std::make_unique<calib::IntrinsicsCalibrator>(board_);
    shown_ = snapshotLocked();
  }
  mount_->setBoard(board_);
  boardSize_->setText(QString("%1x%2").arg(spec->cols).arg(spec->rows));
  square_mm_->setValue(spec->square_m * 1000);
  result_.reset();
  save_->setEnabled(false);
  undistort_->setEnabled(false);
  undistort_->setChecked(false);
  rms_->setText(tr("not calibrated"));
  refreshViews();
  setStatus(tr("Board %1x%2, %3 mm squares: views cleared.").arg(spec->cols).arg(spec->rows).arg(spec->square_m * 1000));
  return true;
}

void CalibrationWizard::setCamera(const CameraModel& camera) { mount_->setCamera(camera); }

void CalibrationWizard::setAutoCapture(bool on) {
  {
    std::lock_guard lock(mutex_);
    autoCapture_ = on;
  }
  if (auto_->isChecked() != on) auto_->setChecked(on);
}

int CalibrationWizard::capturedCount() const { return static_cast<int>(shown_.kept.size()); }

CalibrationWizard::Snapshot CalibrationWizard::snapshotLocked() const {
  Snapshot s;
  for (const calib::ViewRecord& v : calibrator_->views())
    if (v.verdict == calib::ViewVerdict::Kept) s.kept.push_back(v);
  s.coverage = calibrator_->coverage();
  return s;
}

bool CalibrationWizard::detectionBusy() const {
  std::lock_guard lock(mutex_);
  return busy_ || pending_.has_value();
}

calib::Coverage CalibrationWizard::coverage() const { return shown_.coverage; }

QString CalibrationWizard::statusText() const { return status_->text(); }

void CalibrationWizard::setStatus(const QString& text, bool error) {
  status_->setText(text);
  status_->setStyleSheet(error ? "color: #d03030;" : "");
}

void CalibrationWizard::setFrame(const cv::Mat& image) {
  if (image.empty()) return;
  latest_ = image;  // frames are immutable once published; sharing is safe
  mount_->setFrame(image);
  if (tabs_->currentWidget() == mount_) return;  // no intrinsics detection competing with the mount's
  showImage();
  submit({image, false});
}

void CalibrationWizard::captureNow() {
  if (latest_.empty()) return setStatus(tr("No frame to capture yet."), true);
  submit({latest_, true});
}

void CalibrationWizard::submit(Job job) {
  {
    std::lock_guard lock(mutex_);
    if (pending_ && pending_->capture && !job.capture) return;  // keep a requested capture
    if (busy_ && !job.capture) return;  // worker busy: drop the frame (the newest is shown anyway)
    pending_ = std::move(job);
  }
  wake_.notify_one();
}

void CalibrationWizard::workerLoop() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      job = std::move(*pending_);
      pending_.reset();
      busy_ = true;
    }
    Outcome o = process(job);
    const cv::Mat image = job.image;
    QMetaObject::invokeMethod(this, [this, o = std::move(o), image] { onDetection(o, image); }, Qt::QueuedConnection);
    std::lock_guard lock(mutex_);
    busy_ = false;
  }
}

// On the worker: detect; when auto-capture (or a capture request) wants the
// view, screen it through the core calibrator (which re-detects: the classic
// detector is fast on a board it found, it is failures that are slow).
CalibrationWizard::Outcome CalibrationWizard::process(const Job& job) {
  Outcome o;
  calib::BoardSpec board;
  bool autoCapture = false;
  {
    std::lock_guard lock(mutex_);
    board = board_;
    autoCapture = autoCapture_;
  }
  // ChArUco: the identified corners, the missing ones filled in by the board's
  // homography for the overlay and the coverage (the calibrator re-detects).
  std::optional<std::vector<cv::Point2f>> corners;
  if (board.kind == calib::BoardKind::Charuco) {
    if (const auto d = calib::detectBoard(job.image, board)) corners = calib::fullGridCorners(*d, board);
  } else {
    corners = calib::findBoard(job.image, board);
  }
  if (!corners) {
    if (job.capture) o.message = tr("View not kept: %1.").arg(calib::toString(calib::ViewVerdict::NoBoard));
    return o;
  }
  o.corners = *corners;
  if (!job.capture && !autoCapture) return o;
  std::lock_guard calLock(calMutex_);
  {
    std::lock_guard lock(mutex_);
    if (!sameBoard(board, board_)) return o;  // the board changed meanwhile
  }
  if (!job.capture) {  // auto-capture: sharp, and unlike every kept view
    const calib::ViewParams p = calib::viewParams(*corners, board, job.image.size());
    if (calib::boardEdgeWidth_px(job.image, board, *corners) > calib::IntrinsicsOptions{}.maxEdgeWidth_px) return o;
    for (const calib::ViewRecord& v : calibrator_->views())
      if (v.verdict == calib::ViewVerdict::Kept && calib::viewDistance(v.params, p) <= kAutoMinParamDistance) return o;
  }
  const std::string name = "view" + std::to_string(++viewCounter_);
  const calib::ViewRecord& v = calibrator_->addView(name, job.image);
  o.added = v.verdict == calib::ViewVerdict::Kept;
  o.message = o.added ? tr("Captured %1 (edge %2 px).").arg(QString::fromStdString(name)).arg(v.edgeWidth_px, 0, 'f', 2)
                      : tr("View not kept: %1.").arg(calib::toString(v.verdict));
  if (o.added) o.snapshot = snapshotLocked();
  return o;
}

void CalibrationWizard::onDetection(const Outcome& o, const cv::Mat& image) {
  ++detectionsDone_;
  lastCorners_ = o.corners;
  if (!o.message.isEmpty()) setStatus(o.message, !o.added);
  if (o.snapshot) {
    shown_ = std::move(*o.snapshot);
    refreshViews();
    emit viewsChanged();
  }
  if (image.data == latest_.data) showImage();
  emit detectionFinished();
}

void CalibrationWizard::refreshViews() {
  views_->clear();
  for (const calib::ViewRecord& v : shown_.kept) {
    auto* item = new QTreeWidgetItem({QString::fromStdString(v.name), QString::number(v.edgeWidth_px, 'f', 2), "—"});
    if (result_)
      for (size_t i = 0; i < result_->viewNames.size(); ++i)
        if (result_->viewNames[i] == v.name) item->setText(2, QString::number(result_->viewRms_px[i], 'f', 3));
    views_->addTopLevelItem(item);
  }
  const calib::Coverage& c = shown_.coverage;
  const double figures[4] = {c.x, c.y, c.size, c.skew};
  for (int i = 0; i < 4; ++i) bars_[i]->setValue(static_cast<int>(std::lround(std::clamp(figures[i], 0.0, 1.0) * 100)));
  calibrate_->setText(tr("Calibrate (%1 views)").arg(shown_.kept.size()));
}

void CalibrationWizard::showImage() {
  if (latest_.empty()) return;
  cv::Mat shown;
  const bool undist = undistort_->isChecked() && !undistortMapX_.empty() && undistortMapX_.size() == latest_.size();
  if (undist) {
    cv::remap(latest_, shown, undistortMapX_, undistortMapY_, cv::INTER_LINEAR);
  } else {
    shown = latest_.channels() == 1 ? cv::Mat() : latest_.clone();
    if (latest_.channels() == 1) cv::cvtColor(latest_, shown, cv::COLOR_GRAY2BGR);
    if (!lastCorners_.empty())
      cv::drawChessboardCorners(shown, board_.patternSize(), lastCorners_,
                                lastCorners_.size() == static_cast<size_t>(board_.cols * board_.rows));
  }
  const QImage img = matToQImage(shown);
  image_->setPixmap(QPixmap::fromImage(img).scaled(image_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
}

bool CalibrationWizard::calibrateNow() {
  calib::IntrinsicsResult res;
  std::string err;
  bool ok = false;
  {
    QApplication::setOverrideCursor(Qt::WaitCursor);
    std::lock_guard lock(calMutex_);
    ok = calibrator_->calibrate("sightline_camera", res, err);
    QApplication::restoreOverrideCursor();
  }
  if (!ok) {
    setStatus(tr("Calibration failed: %1").arg(QString::fromStdString(err)), true);
    return false;
  }
  const CameraModel& k = res.camera;
  rms_->setText(tr("RMS %1 px over %2 views\nfx %3  fy %4  cx %5  cy %6\nk1 %7  k2 %8")
                    .arg(res.rms_px, 0, 'f', 3).arg(res.viewNames.size())
                    .arg(k.fx, 0, 'f', 1).arg(k.fy, 0, 'f', 1).arg(k.cx, 0, 'f', 1).arg(k.cy, 0, 'f', 1)
                    .arg(k.dist[0], 0, 'f', 4).arg(k.dist[1], 0, 'f', 4));
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << k.dist[0], k.dist[1], k.dist[2], k.dist[3], k.dist[4]);
  cv::initUndistortRectifyMap(K, D, cv::noArray(), K, cv::Size(k.width, k.height), CV_32FC1, undistortMapX_,
                              undistortMapY_);
  CameraModel withMount = res.camera;
  withMount.mount = mount_->camera().mount;
  mount_->setCamera(withMount);
  result_ = std::move(res);
  refreshViews();
  save_->setEnabled(true);
  undistort_->setEnabled(true);
  const calib::Coverage c = coverage();
  setStatus(c.x < 0.5 || c.y < 0.5 || c.size < 0.5 || c.skew < 0.5
                ? tr("Calibrated. Coverage is thin: more views across the image, near and far, and tilted give a "
                     "better calibration.")
                : tr("Calibrated. Check the undistorted preview (straight edges stay straight), then Save."));
  return true;
}

QString CalibrationWizard::saveTo(const QString& path) {
  if (!result_) return tr("nothing to save: calibrate first");
  const std::string err = writeCameraFile(path.toStdString(), result_->camera);
  if (!err.empty()) {
    setStatus(tr("Not saved: %1").arg(QString::fromStdString(err)), true);
    return QString::fromStdString(err);
  }
  setStatus(tr("Wrote %1 (mount: defaults; measure it with `sightline-cli calibrate mount`).").arg(path));
  return {};
}

void CalibrationWizard::saveWithDialog() {
  const QString path =
      QFileDialog::getSaveFileName(this, tr("Save camera file"), "camera.yaml", tr("Camera files (*.yaml *.yml)"));
  if (path.isEmpty()) return;
  if (const QString err = saveTo(path); !err.isEmpty())
    QMessageBox::warning(this, tr("Camera file not saved"), tr("%1\n\nNo file was changed.").arg(err));
}

}  // namespace sightline::gui
