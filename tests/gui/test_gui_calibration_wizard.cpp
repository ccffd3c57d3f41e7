// The calibration wizard fed synthetic chessboard renders of a known camera
// (the calib unit tests' renderer): auto-capture and the Capture button keep
// views, Calibrate recovers the camera, Save writes a camera file the loader
// reads, and a failed save changes nothing.
#include <QDir>
#include <QFile>
#include <QLabel>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "board_render.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/widgets/calibration_wizard.hpp"

using sightline::CameraModel;
using sightline::calib::BoardSpec;
using sightline::calib::test::BoardRenderer;
using sightline::gui::CalibrationWizard;

namespace {

CameraModel truthCamera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 520;
  c.fy = 518;
  c.cx = 326;
  c.cy = 236;
  c.dist = {-0.22, 0.06, 0.001, -0.0008, 0.0};
  return c;
}

// Tilt (ax, ay) degrees about the camera's x and y axes, board centre at (cx, cy, z) m.
struct Pose {
  double ax_deg, ay_deg, cx_m, cy_m, z_m;
};

std::vector<cv::Mat> renderViews(const BoardSpec& b) {
  const std::vector<Pose> poses = {
      {0, 0, 0, 0, 0.45},          {25, 0, 0, 0, 0.45},         {-25, 0, 0, 0, 0.45},        {0, 25, 0, 0, 0.45},
      {0, -25, 0, 0, 0.45},        {15, 15, -0.09, -0.06, 0.4}, {-15, 15, 0.09, -0.06, 0.4}, {15, -15, -0.09, 0.06, 0.4},
      {-15, -15, 0.09, 0.06, 0.4}, {10, -20, 0, 0, 0.3},        {0, 0, 0.12, 0.08, 0.6},     {0, 0, -0.12, -0.08, 0.6},
  };
  const BoardRenderer r(truthCamera());
  std::vector<cv::Mat> out;
  const double k = M_PI / 180;
  for (const Pose& p : poses) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(p.ax_deg * k, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(p.ay_deg * k, Eigen::Vector3d::UnitY()))
                                  .matrix();
    const Eigen::Vector3d half((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
    cv::Mat img = r.render(b, R, Eigen::Vector3d(p.cx_m, p.cy_m, p.z_m) - R * half);
    if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    out.push_back(img);
  }
  return out;
}

// Feeds one frame (or presses Capture) and waits for the worker's answer.
bool feed(CalibrationWizard& w, const cv::Mat& img, bool capture) {
  const std::uint64_t before = w.detectionsDone();
  if (capture) w.captureNow();
  else w.setFrame(img);
  QTRY_VERIFY_WITH_TIMEOUT(w.detectionsDone() > before, 30000);
  return true;
}

}  // namespace

class CalibrationWizardTest : public QObject {
  Q_OBJECT
 private slots:
  void badBoard_isRefusedWithTheReason() {
    CalibrationWizard w;
    QVERIFY(!w.setBoard("9y6", 0.025));
    QVERIFY2(w.statusText().contains("Board"), qPrintable(w.statusText()));
    QCOMPARE(w.board().cols, 9);
    QVERIFY(!w.calibrateNow());  // no views
    QVERIFY2(w.statusText().contains("failed"), qPrintable(w.statusText()));
    QVERIFY(!w.saveTo(QDir::temp().filePath("never.yaml")).isEmpty());
  }

  void liveViews_calibrate_andSave() {
    const BoardSpec board{9, 6, 0.025};
    const std::vector<cv::Mat> views = renderViews(board);
    CalibrationWizard w;
    QVERIFY(w.setBoard("9x6", 0.025));
    w.resize(1100, 620);
    w.show();

    // Auto-capture: the first view is kept, the same view again is not.
    QVERIFY(feed(w, views[0], false));
    QCOMPARE(w.lastCorners().size(), size_t(54));
    QCOMPARE(w.capturedCount(), 1);
    QVERIFY(feed(w, views[0], false));
    QCOMPARE(w.capturedCount(), 1);
    for (size_t i = 1; i < views.size(); ++i) QVERIFY(feed(w, views[i], false));
    const int autoKept = w.capturedCount();
    QVERIFY2(autoKept >= 4 && autoKept <= int(views.size()), qPrintable(QString::number(autoKept)));

    // Capture button on each view: the ones auto-capture passed over are kept,
    // those already kept are refused as duplicates.
    w.setAutoCapture(false);
    for (const cv::Mat& v : views) {
      QVERIFY(feed(w, v, false));
      QVERIFY(feed(w, v, true));
    }
    QCOMPARE(w.capturedCount(), int(views.size()));
    const auto c = w.coverage();
    QVERIFY(c.x > 0.3 && c.skew > 0.3);

    QVERIFY2(w.calibrateNow(), qPrintable(w.statusText()));
    QVERIFY(w.result().has_value());
    const CameraModel truth = truthCamera();
    QVERIFY2(w.result()->rms_px > 0 && w.result()->rms_px < 0.3, qPrintable(QString::number(w.result()->rms_px)));
    QVERIFY(std::abs(w.result()->camera.fx - truth.fx) < 0.01 * truth.fx);
    QVERIFY(std::abs(w.result()->camera.cx - truth.cx) < 3);
    auto* list = w.findChild<QTreeWidget*>("calibrationViews");
    QVERIFY(list);
    QCOMPARE(list->topLevelItemCount(), int(views.size()));
    bool ok = false;
    QVERIFY(list->topLevelItem(0)->text(2).toDouble(&ok) >= 0 && ok);  // per-view error shown
    QVERIFY(w.findChild<QLabel*>("calibrationRms")->text().contains("RMS"));

    // Save: the loader reads what was written; a path in a missing folder fails, writing nothing.
    QTemporaryDir dir;
    const QString path = dir.filePath("camera.yaml");
    QVERIFY2(w.saveTo(path).isEmpty(), qPrintable(w.statusText()));
    const auto back = sightline::readCameraFile(path.toStdString());
    QVERIFY2(back.camera.has_value(), back.error.c_str());
    QVERIFY(std::abs(back.camera->fx - w.result()->camera.fx) < 1e-3);
    QCOMPARE(back.camera->width, 640);
    const QString bad = dir.filePath("missing/camera.yaml");
    QVERIFY(!w.saveTo(bad).isEmpty());
    QVERIFY(!QFile::exists(bad));
    QVERIFY(w.statusText().contains("Not saved"));

    // The documentation's screenshot, on a view with its corners drawn.
    QVERIFY(feed(w, views[5], false));
    QCoreApplication::processEvents();
    const QString shot = qEnvironmentVariable("SIGHTLINE_WIZARD_SCREENSHOT", "screenshot-calibration-test.png");
    QVERIFY(w.grab().save(shot));
  }
};

QTEST_MAIN(CalibrationWizardTest)
#include "test_gui_calibration_wizard.moc"
