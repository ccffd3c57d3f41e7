#pragma once
// The calibration wizard's "Mount" page: a chessboard flat on the floor at a
// known place (centre X, Y in the robot frame, yaw), the mount estimated from
// the current frame by the core's calibrateMount (as `sightline-cli calibrate
// mount` does), the projected floor grid and board outline drawn over the
// live image so the user sees the fit, Save. Detection (the sector-based
// detector, about a second) runs on a worker thread.
#include <atomic>
#include <thread>

#include <QString>
#include <QWidget>

#include <opencv2/core.hpp>

#include "sightline/calib/mount.hpp"

class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace sightline::gui {

class CalibrationMountPage : public QWidget {
  Q_OBJECT
 public:
  explicit CalibrationMountPage(QWidget* parent = nullptr);
  ~CalibrationMountPage() override;  // joins the worker

  // The camera whose mount is measured (its intrinsics are kept).
  void setCamera(const CameraModel& camera);
  const CameraModel& camera() const { return camera_; }
  void setBoard(const calib::BoardSpec& board) { board_ = board; }
  void setPlacement(const calib::BoardPlacement& p);
  bool busy() const { return busy_; }
  bool hasEstimate() const { return estimated_; }
  double rms_px() const { return rms_px_; }
  QString statusText() const;
  // The live image with the floor grid of the current mount drawn (BGR).
  cv::Mat overlay() const;

 public slots:
  void setFrame(const cv::Mat& image);
  // Estimates the mount from the newest frame (on the worker); estimateFinished() after.
  void estimate();
  QString saveTo(const QString& path);  // "" or the error; nothing written on error

 signals:
  void estimateFinished(bool ok);

 private:
  void onEstimate(bool ok, const Mount& m, double rms, const QString& err);
  void showImage();
  calib::BoardPlacement placement() const;

  CameraModel camera_;
  calib::BoardSpec board_;
  cv::Mat latest_;
  std::thread worker_;
  std::atomic<bool> busy_{false};
  bool estimated_ = false;
  double rms_px_ = 0;
  QDoubleSpinBox *x_m_ = nullptr, *y_m_ = nullptr, *yaw_deg_ = nullptr;
  QLabel* image_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* mount_ = nullptr;
  QPushButton* estimate_ = nullptr;
  QPushButton* save_ = nullptr;
};

}  // namespace sightline::gui
