#pragma once
// The calibration wizard (issue 9): intrinsics live from the current source.
// Frames arrive through setFrame(); board detection runs on one worker thread
// with a latest-frame slot (findBoard can take seconds to fail, frames that
// arrive while it is busy replace the pending one and are dropped). Views are
// captured automatically (a sharp board, far enough in (x, y, size, skew) from
// every kept view) or with the Capture button; Calibrate runs the core's
// IntrinsicsCalibrator (the same as `sightline-cli calibrate intrinsics`),
// Save writes the camera file with writeCameraFile (temp file + rename).
// A second tab measures the mount (CalibrationMountPage).
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <QDialog>
#include <QString>

#include <opencv2/core.hpp>

#include "sightline/calib/intrinsics.hpp"

class QCheckBox;
class QDoubleSpinBox;
class QLabel;
class QLayout;
class QLineEdit;
class QProgressBar;
class QTabWidget;
class QPushButton;
class QTreeWidget;

namespace sightline::gui {

class CalibrationMountPage;

class CalibrationWizard : public QDialog {
  Q_OBJECT
 public:
  explicit CalibrationWizard(QWidget* parent = nullptr);
  ~CalibrationWizard() override;  // stops and joins the worker

  // "9x6" and the square side in metres; false and the reason in the status
  // line on a bad spec. Changing the board clears the captured views.
  bool setBoard(const QString& colsXRows, double square_m);
  calib::BoardSpec board() const { return board_; }
  void setAutoCapture(bool on);
  // The camera the Mount page starts from (the session's); Calibrate replaces its intrinsics.
  void setCamera(const CameraModel& camera);
  CalibrationMountPage* mountPage() const { return mount_; }
  QTabWidget* tabs() const { return tabs_; }

  int capturedCount() const;
  bool detectionBusy() const;
  // Corners of the newest detection (empty when the board was not found).
  std::vector<cv::Point2f> lastCorners() const { return lastCorners_; }
  std::uint64_t detectionsDone() const { return detectionsDone_; }
  calib::Coverage coverage() const;
  const std::optional<calib::IntrinsicsResult>& result() const { return result_; }
  QString statusText() const;

 public slots:
  // A live frame (BGR 8UC3 or grey). Shown at once; detected when the worker is free.
  void setFrame(const cv::Mat& image);
  // Screens the newest frame as a view (on the worker); the verdict goes to the status line.
  void captureNow();
  // Calibrates from the kept views; false and the reason in the status line.
  bool calibrateNow();
  // Writes the camera file; "" or the error (nothing is written on error).
  QString saveTo(const QString& path);

 signals:
  void detectionFinished();
  void viewsChanged();

 private:
  struct Job {
    cv::Mat image;
    bool capture = false;  // screen as a view whatever auto-capture says
  };
  // What the GUI thread shows of the calibrator (copied by the worker after a change).
  struct Snapshot {
    std::vector<calib::ViewRecord> kept;
    calib::Coverage coverage;
  };
  struct Outcome {
    std::vector<cv::Point2f> corners;
    bool added = false;
    QString message;
    std::optional<Snapshot> snapshot;  // when the views changed
  };
  void buildUi();
  QLayout* buildControls();
  void submit(Job job);
  void workerLoop();
  Outcome process(const Job& job);
  void onDetection(const Outcome& o, const cv::Mat& image);
  void refreshViews();
  void refreshCoverage();
  void showImage();
  void saveWithDialog();
  void applyBoardFields();
  void setStatus(const QString& text, bool error = false);

  Snapshot snapshotLocked() const;

  calib::BoardSpec board_;
  // The job slot, flags and board_ (worker's copy) under mutex_ (held briefly);
  // calibrator_ under calMutex_ (the worker holds it while screening a view the
  // board was found in, which is fast). The GUI thread reads shown_ only.
  mutable std::mutex mutex_, calMutex_;
  std::condition_variable wake_;
  std::optional<Job> pending_;
  bool busy_ = false, stop_ = false, autoCapture_ = true;
  std::unique_ptr<calib::IntrinsicsCalibrator> calibrator_;
  int viewCounter_ = 0;
  std::thread worker_;

  cv::Mat latest_, undistortMapX_, undistortMapY_;
  std::vector<cv::Point2f> lastCorners_;
  std::uint64_t detectionsDone_ = 0;
  std::optional<calib::IntrinsicsResult> result_;
  Snapshot shown_;

  QLineEdit* boardSize_ = nullptr;
  QDoubleSpinBox* square_mm_ = nullptr;
  QLabel* image_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* rms_ = nullptr;
  QProgressBar* bars_[4] = {};
  QCheckBox* auto_ = nullptr;
  QCheckBox* undistort_ = nullptr;
  QPushButton* calibrate_ = nullptr;
  QPushButton* save_ = nullptr;
  QTreeWidget* views_ = nullptr;
  QTabWidget* tabs_ = nullptr;
  CalibrationMountPage* mount_ = nullptr;
};

}  // namespace sightline::gui
