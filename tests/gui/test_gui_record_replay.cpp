// QtTest under Xvfb: the record toggle (button and Ctrl+R) writes a recording
// of the simulator; that recording replays with the timeline (pause, seek,
// step, speed, loop, re-processing a paused frame with new parameters, the end
// notice); and errors and warnings of the source and the pipeline reach the
// window's banner, not only stderr.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QSignalSpy>
#include <QSlider>
#include <QStatusBar>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QToolButton>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest>

#include "sightline/session/replay_source.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/banner.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/record_action.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/timeline.hpp"
#include "small_sim.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {

struct Window {
  std::unique_ptr<Session> session;
  std::unique_ptr<MainWindow> window;
};

Window openWindow(const SessionOptions& opt, std::string& err) {
  Window w;
  w.session = Session::create(opt, err);
  if (!w.session) return w;
  w.window = std::make_unique<MainWindow>(*w.session);
  w.window->resize(1400, 900);
  w.window->show();
  w.session->start();
  return w;
}

// The index of the frame the window shows (recording frames are named by index).
long long shownIndex(Session& s) {
  const auto r = s.live().latestResult();
  return r ? QString::fromStdString(r->frame.name).toLongLong() : -1;
}

}  // namespace

class RecordReplayTest : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  QString recording_;

 private slots:
  void recordToggle_writesARecordingThatReadsBack() {
    std::string err;
    Window w = openWindow(test::smallSimOptions(), err);
    QVERIFY2(w.session, err.c_str());
    RecordAction* rec = w.window->recordAction();
    QVERIFY(rec);
    rec->setBaseFolder(tmp_.filePath("toggled"));
    QSignalSpy changed(rec, &RecordAction::recordingChanged);
    rec->trigger();  // the toolbar button
    QVERIFY(rec->recording());
    QVERIFY(rec->isChecked());
    recording_ = rec->folder();
    QVERIFY(recording_.startsWith(tmp_.filePath("toggled")));
    QTRY_VERIFY_WITH_TIMEOUT(w.session->live().recordingStats()->framesWritten >= 15, 30000);
    QTRY_VERIFY_WITH_TIMEOUT(rec->text().contains("Stop recording"), 2000);
    rec->trigger();
    QVERIFY(!rec->recording());
    QCOMPARE(changed.count(), 2);
    std::string rerr;
    const auto r = session::readRecording(recording_.toStdString(), rerr);
    QVERIFY2(r, rerr.c_str());
    QVERIFY(r->images.size() >= 15);
    QCOMPARE(r->camera.width, 160);
    // Ctrl+R toggles too, into a new folder.
    w.window->activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(w.window.get()));
    QTest::keyClick(w.window.get(), Qt::Key_R, Qt::ControlModifier);
    QVERIFY(rec->recording());
    QVERIFY(rec->folder() != recording_);
    QTest::keyClick(w.window.get(), Qt::Key_R, Qt::ControlModifier);
    QVERIFY(!rec->recording());
    // A folder that already holds a recording is refused, and the window says so.
    QVERIFY(!rec->startInto(recording_));
    QVERIFY(rec->lastError().contains("already holds a recording"));
    QVERIFY(w.window->timeline() == nullptr);  // the simulator is no recording
  }

  void timeline_playsPausesSeeksStepsAndRetunesAPausedFrame() {
    QVERIFY(!recording_.isEmpty());
    SessionOptions o;
    o.source = recording_.toStdString();
    std::string err;
    Window w = openWindow(o, err);
    QVERIFY2(w.session, err.c_str());
    Timeline* tl = w.window->timeline();
    QVERIFY(tl);
    session::ReplaySource* replay = w.session->live().replay();
    QVERIFY(replay);
    const long long n = replay->frameCount();
    QCOMPARE(tl->slider()->maximum(), static_cast<int>(n - 1));
    QVERIFY(w.window->banner()->text().isEmpty());  // the recording brings its own camera: no warning
    QTRY_VERIFY_WITH_TIMEOUT(shownIndex(*w.session) >= 2, 20000);
    tl->playButton()->click();
    QVERIFY(!replay->state().playing);

    // Seek by dragging the slider; the time to the frame shown is the figure for the report.
    const int target = static_cast<int>(n * 2 / 3);
    QElapsedTimer clock;
    qint64 seek_ms = -1;
    const auto conn = connect(w.window.get(), &MainWindow::resultShown, this, [&](quint64) {
      if (seek_ms < 0 && shownIndex(*w.session) == target) seek_ms = clock.elapsed();
    });
    clock.start();
    tl->slider()->setSliderDown(true);
    tl->slider()->setSliderPosition(target);
    tl->slider()->setSliderDown(false);
    QTRY_COMPARE_WITH_TIMEOUT(shownIndex(*w.session), static_cast<long long>(target), 5000);
    disconnect(conn);
    qInfo("seek to frame %d of %lld: shown in the window after %lld ms", target, n, static_cast<long long>(seek_ms));
    tl->stepForwardButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(shownIndex(*w.session), static_cast<long long>(target + 1), 5000);
    tl->stepBackButton()->click();
    tl->stepBackButton()->click();
    QTRY_COMPARE_WITH_TIMEOUT(shownIndex(*w.session), static_cast<long long>(target - 1), 5000);
    QTRY_COMPARE_WITH_TIMEOUT(tl->slider()->value(), target - 1, 2000);
    QVERIFY(tl->positionLabel()->text().startsWith(QString("frame %1 / %2").arg(target).arg(n)));

    // Paused, a new parameter value re-processes the same frame (tuning on replay).
    const ParamSpec* spec = nullptr;
    for (const auto& s : w.session->paramTable().specs())
      if (s.type == ParamType::Double && s.max > s.min) { spec = &s; break; }
    QVERIFY(spec);
    ParamValues p = w.session->live().params();
    QCOMPARE(p.set(spec->key, spec->max), std::string());
    w.session->live().setParams(p);
    QTRY_VERIFY_WITH_TIMEOUT(w.session->live().latestResult()->params.get(spec->key) == spec->max, 5000);
    QCOMPARE(shownIndex(*w.session), static_cast<long long>(target - 1));

    tl->speedBox()->setCurrentIndex(tl->speedBox()->findText("2×"));
    QCOMPARE(replay->state().speed, 2.0);
    tl->loopBox()->setChecked(true);
    QVERIFY(replay->state().loop);
    tl->loopBox()->setChecked(false);

    // Played to the end: a notice in the banner and on the timeline, and nothing was dropped.
    replay->seek(n - 3);
    tl->playButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(w.window->banner()->text().contains("end of the recording"), 10000);
    QVERIFY(w.window->banner()->level() == Banner::Level::Info);
    QTRY_VERIFY_WITH_TIMEOUT(tl->positionLabel()->text().endsWith("end"), 2000);
    QCOMPARE(w.session->live().latestResult()->sourceDropped, std::uint64_t{0});
  }

  void errorsAndWarnings_reachTheBanner() {
    QVERIFY(!recording_.isEmpty());
    // A plain folder with no camera file: a warning that a default camera is used.
    SessionOptions o;
    o.source = (recording_ + "/images").toStdString();
    std::string err;
    {
      Window w = openWindow(o, err);
      QVERIFY2(w.session, err.c_str());
      QSignalSpy statusMessages(w.window->statusBar(), &QStatusBar::messageChanged);
      QVERIFY(w.window->banner()->text().contains("--camera"));
      QVERIFY(w.window->banner()->level() == Banner::Level::Warning);
      // The default camera (640x480) does not fit the 160x120 images: the pipeline's error shows.
      QTRY_VERIFY_WITH_TIMEOUT(w.window->banner()->text().contains("but the camera model is"), 10000);
      QVERIFY(w.window->banner()->level() == Banner::Level::Error);
      // The status bar said so too (it may have moved on to "source ended" since).
      bool inStatusBar = false;
      for (const auto& args : statusMessages) inStatusBar |= args.at(0).toString().contains("camera model");
      QVERIFY(inStatusBar);
      w.window->findChild<QToolButton*>("bannerClose")->click();
      QVERIFY(!w.window->banner()->shown());
    }
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  setupApplication(app);
  RecordReplayTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_gui_record_replay.moc"
