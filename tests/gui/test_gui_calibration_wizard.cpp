// The calibration wizard fed synthetic chessboard renders of a known camera
// (the calib unit tests' renderer): auto-capture and the Capture button keep
// views, Calibrate recovers the camera, Save writes a camera file the loader
// reads, and a failed save changes nothing.
#include <QAction>
#include <QDir>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <QFile>
#include <QLabel>
#include <QSignalSpy>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QtTest>

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "board_render.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/widgets/calibration_mount_page.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/calibration_wizard.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/session.hpp"

using sightline::CameraModel;
using sightline::Mount;
using sightline::gui::CalibrationMountPage;
using sightline::calib::BoardSpec;
using sightline::calib::test::BoardRenderer;
using sightline::gui::CalibrationWizard;

namespace {

CameraModel truthCamera() { return sightline::calib::test::intrinsicsTestCamera(); }

std::vector<cv::Mat> renderViews(const BoardSpec& b) {
  const BoardRenderer r(truthCamera());
  std::vector<cv::Mat> out;
  for (const auto& p : sightline::calib::test::calibrationPoses()) {
    cv::Mat img = sightline::calib::test::renderPose(r, b, p);
    if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    out.push_back(img);
  }
  return out;
}

// Feeds one frame (or presses Capture) and waits for the worker's answer.
void feedFrame(CalibrationWizard& w, const cv::Mat& img, bool capture) {
  const std::uint64_t before = w.detectionsDone();
  if (capture) w.captureNow();
  else w.setFrame(img);
  QTRY_VERIFY_WITH_TIMEOUT(w.detectionsDone() > before, 30000);
}
#define FEED(w, img, capture)                  \
  do {                                         \
    feedFrame(w, img, capture);                \
    if (QTest::currentTestFailed()) return;    \
  } while (0)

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

  void charucoBoard_capturesAndCalibrates() {
    std::string err;
    const auto board = sightline::calib::parseBoardSpec("charuco:8x6:0.03:0.022:DICT_4X4_50", err,
                                                        sightline::calib::BoardKinds::Any);
    QVERIFY2(board.has_value(), err.c_str());
    const std::vector<cv::Mat> views = renderViews(*board);
    CalibrationWizard w;
    QVERIFY2(w.setBoard("charuco:8x6:0.03:0.022:DICT_4X4_50", 0.0), qPrintable(w.statusText()));
    QCOMPARE(w.board().kind, sightline::calib::BoardKind::Charuco);
    QVERIFY(!w.setBoard("charuco:8x6:0.03:0.04:DICT_4X4_50", 0.0));  // marker larger than the square
    QVERIFY2(w.statusText().contains("smaller than the square"), qPrintable(w.statusText()));
    w.setAutoCapture(false);
    for (const cv::Mat& v : views) {
      FEED(w, v, false);
      FEED(w, v, true);
    }
    QVERIFY2(w.capturedCount() >= 6, qPrintable(QString::number(w.capturedCount())));
    QCOMPARE(w.lastCorners().size(), size_t(7 * 5));  // the inner corners of 8 x 6 squares
    QVERIFY2(w.calibrateNow(), qPrintable(w.statusText()));
    const CameraModel truth = truthCamera();
    QVERIFY(std::abs(w.result()->camera.fx - truth.fx) < 0.01 * truth.fx);
    QVERIFY(std::abs(w.result()->camera.cx - truth.cx) < 3);
  }

  void liveViews_calibrate_andSave() {
    const BoardSpec board{9, 6, 0.025};
    const std::vector<cv::Mat> views = renderViews(board);
    CalibrationWizard w;
    QVERIFY(w.setBoard("9x6", 0.025));
    w.resize(1100, 620);
    w.show();

    // Auto-capture: the first view is kept, the same view again is not.
    FEED(w, views[0], false);
    QCOMPARE(w.lastCorners().size(), size_t(54));
    QCOMPARE(w.capturedCount(), 1);
    FEED(w, views[0], false);
    QCOMPARE(w.capturedCount(), 1);
    for (size_t i = 1; i < views.size(); ++i) FEED(w, views[i], false);
    const int autoKept = w.capturedCount();
    QVERIFY2(autoKept >= 4 && autoKept <= int(views.size()), qPrintable(QString::number(autoKept)));

    // Capture button on each view: the ones auto-capture passed over are kept,
    // those already kept are refused as duplicates.
    w.setAutoCapture(false);
    for (const cv::Mat& v : views) {
      FEED(w, v, false);
      FEED(w, v, true);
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
    qInfo("auto-capture kept %d of %zu views; RMS %.3f px, fx %.2f (true %.0f), cx %.2f (true %.0f)", autoKept,
          views.size(), w.result()->rms_px, w.result()->camera.fx, truth.fx, w.result()->camera.cx, truth.cx);
    // The documentation's screenshot, on a view with its corners drawn.
    FEED(w, views[5], false);
    QCoreApplication::processEvents();
    const QString shot = qEnvironmentVariable("SIGHTLINE_WIZARD_SCREENSHOT", "screenshot-calibration-test.png");
    QVERIFY(w.grab().save(shot));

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

  }

  // Mount tab: a board flat on the floor at (0.55, 0.05) seen by a camera with a
  // known mount; Estimate recovers it and the floor grid is drawn over the frame.
  void mountTab_estimatesTheMount() {
    const Mount truth{0.25, 20, -2, 3, -0.03, 0.04};
    const CameraModel cam = CameraModel::withFov(640, 480, 70, truth);
    const BoardSpec board{8, 5, 0.05};
    const sightline::calib::BoardPlacement place{0.55, 0.05, 0};
    // The board's corner-row direction along the robot's y axis, origin at corner (0, 0).
    Eigen::Matrix3d R;
    R.col(0) = Eigen::Vector3d(0, 1, 0);
    R.col(1) = Eigen::Vector3d(1, 0, 0);
    R.col(2) = R.col(0).cross(R.col(1));
    const Eigen::Vector3d t =
        Eigen::Vector3d(place.centre_x_m, place.centre_y_m, 0) -
        R * Eigen::Vector3d((board.cols - 1) * board.square_m / 2, (board.rows - 1) * board.square_m / 2, 0);
    const cv::Mat img = BoardRenderer(cam).renderOnFloor(board, R, t);

    CalibrationWizard w;
    QVERIFY(w.setBoard("8x5", 0.05));
    CameraModel start = cam;
    start.mount = Mount{};
    w.setCamera(start);
    w.tabs()->setCurrentWidget(w.mountPage());
    w.show();
    auto* page = w.mountPage();
    page->setPlacement(place);
    const cv::Mat before = page->overlay();
    QVERIFY(before.empty());
    w.setFrame(img);
    QCOMPARE(w.detectionsDone(), std::uint64_t(0));  // the intrinsics detector idles on the Mount tab
    QSignalSpy done(page, &CalibrationMountPage::estimateFinished);
    page->estimate();
    QVERIFY(done.wait(30000));
    QVERIFY2(done.first().first().toBool(), qPrintable(page->statusText()));
    const Mount& m = page->camera().mount;
    QVERIFY2(std::abs(m.height_m - truth.height_m) < 0.005, qPrintable(QString::number(m.height_m)));
    QVERIFY(std::abs(m.pitch_deg - truth.pitch_deg) < 0.3);
    QVERIFY(std::abs(m.roll_deg - truth.roll_deg) < 0.3);
    QVERIFY(std::abs(m.x_m - truth.x_m) < 0.01 && std::abs(m.y_m - truth.y_m) < 0.01);
    QCOMPARE(page->camera().fx, cam.fx);  // the intrinsics are kept
    qInfo("mount: height %+.1f mm, pitch %+.2f deg, roll %+.2f deg, yaw %+.2f deg, x %+.1f mm, y %+.1f mm; RMS %.2f px",
          (m.height_m - truth.height_m) * 1e3, m.pitch_deg - truth.pitch_deg, m.roll_deg - truth.roll_deg,
          m.yaw_deg - truth.yaw_deg, (m.x_m - truth.x_m) * 1e3, (m.y_m - truth.y_m) * 1e3, page->rms_px());
    if (const QString s = qEnvironmentVariable("SIGHTLINE_WIZARD_MOUNT_SCREENSHOT"); !s.isEmpty()) {
      QCoreApplication::processEvents();
      QVERIFY(w.grab().save(s));
    }
    // The grid changes the image (green lines) where the floor is.
    const cv::Mat drawn = page->overlay();
    QCOMPARE(drawn.size(), img.size());
    QCOMPARE(img.type(), CV_8UC3);
    QVERIFY(cv::norm(drawn, img, cv::NORM_L1) > 0);

    QTemporaryDir dir;
    const QString path = dir.filePath("mounted.yaml");
    QVERIFY(page->saveTo(path).isEmpty());
    const auto back = sightline::readCameraFile(path.toStdString());
    QVERIFY2(back.camera.has_value(), back.error.c_str());
    QVERIFY(std::abs(back.camera->mount.height_m - m.height_m) < 1e-4);
  }

  // "Calibrate camera…" in the main window opens the wizard on the session's
  // camera, and the frames the window shows reach it.
  void mainWindowAction_opensTheWizardOnLiveFrames() {
    std::string err;
    auto session = sightline::gui::Session::create(sightline::gui::SessionOptions{}, err);
    QVERIFY2(session, err.c_str());
    sightline::gui::MainWindow window(*session);
    window.show();
    session->start();
    auto* action = window.findChild<QAction*>("calibrateCameraAction");
    QVERIFY(action);
    action->trigger();
    auto* w = window.findChild<CalibrationWizard*>();
    QVERIFY(w && w->isVisible());
    QCOMPARE(w->mountPage()->camera().width, session->camera().width);
    QCOMPARE(w->mountPage()->camera().fx, session->camera().fx);
    QTRY_VERIFY_WITH_TIMEOUT(w->detectionsDone() >= 1, 30000);  // simulator frames: no board, nothing kept
    QCOMPARE(w->capturedCount(), 0);
    action->trigger();  // a second time: the same dialog raised
    QCOMPARE(window.findChildren<CalibrationWizard*>().size(), 1);
    session->stop();
  }

  // A frame with no board: a clear message, no estimate, nothing to save.
  void mountTab_noBoard_saysSo() {
    CalibrationWizard w;
    w.tabs()->setCurrentWidget(w.mountPage());
    w.setFrame(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)));
    QSignalSpy done(w.mountPage(), &CalibrationMountPage::estimateFinished);
    w.mountPage()->estimate();
    QVERIFY(done.wait(30000));
    QVERIFY(!done.first().first().toBool());
    QVERIFY2(w.mountPage()->statusText().contains("no 9x6 board"), qPrintable(w.mountPage()->statusText()));
    QVERIFY(!w.mountPage()->saveTo(QDir::temp().filePath("never-mount.yaml")).isEmpty());
    QVERIFY(!QFile::exists(QDir::temp().filePath("never-mount.yaml")));
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());  // the main window's VTK view
  QApplication app(argc, argv);
  sightline::gui::setupApplication(app);
  CalibrationWizardTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_gui_calibration_wizard.moc"
