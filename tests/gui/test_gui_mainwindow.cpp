// QtTest of the whole window under Xvfb: frames from the simulator (driven over
// the loopback ARCOS link, the GUI's default) are shown, keys drive the control
// loop, slider changes reach the pipeline, and screenshots are written.
#include <QApplication>
#include <QLabel>
#include <QSignalSpy>
#include <QSlider>
#include <QTabWidget>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest>

#include "sightline/sim/simulation.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/camera_pane.hpp"
#include "sightline/widgets/comparison_figure.hpp"
#include "sightline/widgets/comparison_pane.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/occupancy_view.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/screenshot.hpp"
#include "sightline/widgets/segmentation_pane.hpp"
#include "sightline/widgets/session.hpp"

using namespace sightline;
using namespace sightline::gui;

class MainWindowTest : public QObject {
  Q_OBJECT
  std::unique_ptr<Session> session_;
  std::unique_ptr<MainWindow> window_;

 private slots:
  void initTestCase() {
    std::string err;
    SessionOptions opt;  // default scenario, loopback ARCOS link
    session_ = Session::create(opt, err);
    QVERIFY2(session_, err.c_str());
    window_ = std::make_unique<MainWindow>(*session_);
    window_->resize(1400, 900);
    window_->show();
    QVERIFY(QTest::qWaitForWindowExposed(window_.get()));
    session_->start();
  }
  void cleanupTestCase() {
    window_.reset();
    session_.reset();
  }

  void window_showsFramesFromTheSimulator() {
    QSignalSpy shown(window_.get(), &MainWindow::resultShown);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 5, 30000);
    // Coalesced: never more results shown than produced.
    QVERIFY(window_->shownCount() <= session_->worker().processedCount());
    QVERIFY(!window_->cameraPane()->image().isNull());
    QCOMPARE(window_->cameraPane()->image().width(), session_->camera().width);
    QVERIFY(window_->occupancyView()->renderedFrames() >= 5);
    QVERIFY(window_->segmentationPane()->viewIds().size() >= 3);  // mask, intensity, >= 1 detector
    QCOMPARE(QString::fromStdString(session_->link()->status().robotName).isEmpty(), false);
    // The connection panel says what the session drives: ARCOS over loopback, not "direct".
    auto* link = window_->connectionPanel()->findChild<QLabel*>("connection.link");
    QVERIFY(link);
    QTRY_VERIFY_WITH_TIMEOUT(link->text().contains("ARCOS") && link->text().contains("127.0.0.1"), 5000);
    QVERIFY(session_->link()->status().state == LinkState::Connected);
  }

  void spaceKey_engagesThenReleasesEstop() {
    QVERIFY(!session_->control().estopped());
    QTest::keyClick(window_.get(), Qt::Key_Space);
    QVERIFY(session_->control().estopped());
    QVERIFY(window_->cameraPane()->estopShown() || (QTest::qWait(200), window_->cameraPane()->estopShown()));
    QTRY_VERIFY_WITH_TIMEOUT(session_->control().lastOutput().command == Twist{}, 1000);
    QTest::keyClick(window_.get(), Qt::Key_Space);
    QVERIFY(!session_->control().estopped());
  }

  void modeKeys_switchTheControlLoop() {
    QTest::keyClick(window_.get(), Qt::Key_3);
    QVERIFY(session_->control().mode() == DriveMode::Autonomous);
    QTest::keyClick(window_.get(), Qt::Key_2);
    QVERIFY(session_->control().mode() == DriveMode::Assisted);
    QTest::keyClick(window_.get(), Qt::Key_1);
    QVERIFY(session_->control().mode() == DriveMode::Manual);
  }

  void holdingUp_drivesTheSimulatedRobotForward() {
    sim::Simulation* sim = session_->simulation();
    QVERIFY(sim);
    QTest::keyPress(window_.get(), Qt::Key_Up);
    QTRY_VERIFY2_WITH_TIMEOUT(session_->control().lastOutput().command.v_mps > 0,
                              qPrintable(QString::fromStdString("arbiter: " + session_->control().lastOutput().reason)),
                              2000);
    // The command travels over the loopback ARCOS link: the simulated robot's measured speed rises.
    QTRY_VERIFY2_WITH_TIMEOUT(sim->odometry().twist.v_mps > 0.05 || sim->inCollision(),
                              qPrintable(QString("v %1 m/s").arg(sim->odometry().twist.v_mps)), 3000);
    QTest::keyRelease(window_.get(), Qt::Key_Up);
    QTRY_VERIFY_WITH_TIMEOUT(session_->control().lastOutput().command == Twist{}, 2000);
  }

  void movingASlider_reachesThePipeline() {
    const ParamTable& t = session_->paramTable();
    const ParamSpec* spec = nullptr;
    for (const auto& s : t.specs())
      if (s.type == ParamType::Double && s.max > s.min) { spec = &s; break; }
    QVERIFY(spec);
    auto* slider = qobject_cast<QSlider*>(window_->paramPanel()->controlFor(spec->key));
    QVERIFY(slider);
    slider->setValue(slider->maximum());
    QCOMPARE(session_->worker().params().get(spec->key), spec->max);
    // A frame processed after the change carries the new value.
    QSignalSpy shown(window_.get(), &MainWindow::resultShown);
    QTRY_VERIFY_WITH_TIMEOUT(session_->worker().latest() && session_->worker().latest()->params.get(spec->key) == spec->max,
                             10000);
    slider->setValue(slider->minimum());
  }

  void comparisonExport_writesOneFigureWithATilePerEnabledDetector() {
    QTemporaryDir dir;
    window_->setScreenshotFolder(dir.path());
    QSignalSpy saved(window_.get(), &MainWindow::screenshotSaved);
    const QString p = window_->saveComparisonFigure();
    QVERIFY(!p.isEmpty());
    QVERIFY(QFileInfo(p).fileName().startsWith("sightline-") && p.endsWith("-comparison.png"));
    QCOMPARE(saved.count(), 1);
    QCOMPARE(QDir(dir.path()).entryList({"*.png"}).size(), 1);
    const FrameResultPtr r = window_->comparisonPane()->result();
    QVERIFY(r);
    int enabled = 0;
    for (const QString& d : allDetectorIds(*r)) enabled += detectorEnabled(*r, d) ? 1 : 0;
    QVERIFY(enabled >= 1);
    const QSize frame(r->frame.image.cols, r->frame.image.rows);
    QCOMPARE(QImage(p).size(), comparisonLayout(enabled + 2, frame, frame.width()).figure);
    // The comparison tab renders the same figure on screen.
    window_->segmentationTabs()->setCurrentWidget(window_->comparisonPane());
    QTRY_VERIFY_WITH_TIMEOUT(!window_->comparisonPane()->image().isNull(), 5000);
    QCOMPARE(window_->comparisonPane()->tileCount(), enabled + 2);
    window_->segmentationTabs()->setCurrentIndex(0);
    QVERIFY(window_->saveComparisonFigure("/nonexistent-folder-xyz/c.png").isEmpty());
  }

  void occupancyView_drawsOnlyWallLinesThatLieOnTheFloor() {
    auto r = std::make_shared<FrameResult>(*session_->worker().latest());
    WallLine onFloor;
    onFloor.onFloor = true;
    onFloor.floorA = {1.0, 0.5};
    onFloor.floorB = {1.5, -0.5};
    WallLine above;  // an end above the horizon: not on the floor
    r->seg.lines = {onFloor, above};
    window_->occupancyView()->showResult(r);
    QCOMPARE(window_->occupancyView()->wallLinesShown(), 1);
    r->seg.lines.clear();
    window_->occupancyView()->showResult(r);
    QCOMPARE(window_->occupancyView()->wallLinesShown(), 0);
  }

  // Issue 9: the nearest contact's map coordinates by Li et al.'s eqs 12-15,
  // from the frame's odometry pose (robot at (1, 2) facing +y: 1 m ahead is (1, 3)).
  void occupancyView_showsTheNearestObstacleOnTheMapFromOdometry() {
    auto r = std::make_shared<FrameResult>(*session_->worker().latest());
    FloorContact near, far;
    near.hit = far.hit = true;
    near.point = {1.0, 0.0};
    far.point = {2.5, 0.4};
    r->seg.contacts = {far, near};
    r->frame.odomPose = Pose2D{1.0, 2.0, M_PI / 2};
    OccupancyView* v = window_->occupancyView();
    v->showResult(r);
    QVERIFY2(v->mapReadout()->text().contains("X 1.00 m, Y 3.00 m"), qPrintable(v->mapReadout()->text()));
    r->frame.odomPose.reset();
    v->showResult(r);
    QVERIFY2(v->mapReadout()->text().contains("no odometry"), qPrintable(v->mapReadout()->text()));
  }

  // Issue 11: the bird's-eye rings are labelled, inside the pane, nearer rings
  // lower on screen; the legend names every colour and fits in the pane.
  void occupancyView_ringsAreLabelledAndTheLegendFits() {
    OccupancyView* v = window_->occupancyView();
    QTRY_VERIFY_WITH_TIMEOUT(v->renderedFrames() >= 2, 5000);
    const QList<QLabel*>& labels = v->ringLabels();
    QVERIFY(labels.size() >= 4);  // a 6 m map: rings every 0.5 m out to 3 m
    QCOMPARE(labels[0]->text(), QString("0.5 m"));
    QCOMPARE(labels[1]->text(), QString("1 m"));
    int shown = 0, lastY = 1 << 30;
    const QRect pane = v->vtkWidget()->rect();
    for (QLabel* l : labels) {
      if (!l->isVisible()) continue;
      ++shown;
      QVERIFY2(pane.contains(l->geometry()), qPrintable(l->text() + " outside the pane"));
      QVERIFY2(l->y() < lastY, qPrintable(l->text() + " not above the nearer ring's label"));
      lastY = l->y();
    }
    QVERIFY(shown >= 3);
    QVERIFY(v->legend()->isVisible());
    QVERIFY(pane.contains(v->legend()->geometry()));
    for (const char* word : {"free", "obstacle", "unknown", "contacts", "robot"})
      QVERIFY2(v->legend()->text().contains(word), word);
  }

  void screenshots_areWrittenWithTheWindowAndPaneSize() {
    QTemporaryDir dir;
    window_->setScreenshotFolder(dir.path());
    const QString win = window_->saveWindowScreenshot();
    QVERIFY(!win.isEmpty());
    QVERIFY(QFileInfo(win).fileName().startsWith("sightline-"));
    QImage img(win);
    QCOMPARE(img.size(), window_->size() * kScreenshotScale);  // 2x, whatever the screen
    for (QWidget* pane : window_->panes()) {
      const QString p = window_->savePaneScreenshot(pane);
      QVERIFY2(!p.isEmpty(), qPrintable(pane->objectName()));
      QVERIFY(p.endsWith("-" + pane->objectName() + ".png"));
      const QImage pi(p);
      QCOMPARE(pi.size(), pane->size() * kScreenshotScale);
    }
    // The VTK pane is really drawn (not a blank grab): more than one colour in it.
    const QImage occ(window_->savePaneScreenshot(window_->occupancyView(), dir.filePath("occ.png")));
    QSet<QRgb> colours;
    for (int y = 30; y < occ.height(); y += 7)
      for (int x = 0; x < occ.width(); x += 7) colours.insert(occ.pixel(x, y));
    QVERIFY2(colours.size() > 3, qPrintable(QString("%1 colours").arg(colours.size())));
    // An unwritable folder is reported, not a crash.
    QVERIFY(window_->saveWindowScreenshot("/nonexistent-folder-xyz/x.png").isEmpty());
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  setupApplication(app);
  MainWindowTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_gui_mainwindow.moc"
