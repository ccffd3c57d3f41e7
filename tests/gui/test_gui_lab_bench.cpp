// QtTest under Xvfb, the lab-bench parts of issue 11: the settings file
// (changed, closed, reopened, restored; a corrupt file gives the defaults and
// a warning); File → Open recording… (a recording replaces the simulator in the
// running window, a bad folder leaves it running with a message); the A/B
// view; network cameras over loopback (an MJPEG server that dies and comes back);
// the camera controls panel on a fake V4L2 device.
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QSurfaceFormat>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "mjpeg_server.hpp"
#include "sightline/pipeline/frame_source.hpp"
#include "sightline/session/replay_source.hpp"
#include "sightline/widgets/ab_view.hpp"
#include "sightline/widgets/app_settings.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/banner.hpp"
#include "sightline/widgets/camera_controls_panel.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/session_host.hpp"
#include "sightline/widgets/timeline.hpp"
#include "small_sim.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {

// A double parameter and a value for it that is not its default.
std::pair<std::string, double> someChange(const ParamTable& t, const ParamValues& v) {
  for (const auto& s : t.specs())
    if (s.type == ParamType::Double && s.max > s.min && v.get(s.key) != s.max) return {s.key, s.max};
  return {};
}

// A V4L2 camera as the panel sees it: some properties, one that rounds, the rest refused.
class FakeCamera : public CameraControls {
 public:
  std::map<int, double> values{{cv::CAP_PROP_AUTO_EXPOSURE, kV4l2ExposureAuto}, {cv::CAP_PROP_EXPOSURE, 300},
                               {cv::CAP_PROP_AUTO_WB, 1}, {cv::CAP_PROP_WB_TEMPERATURE, 4600},
                               {cv::CAP_PROP_FRAME_WIDTH, 640}, {cv::CAP_PROP_FRAME_HEIGHT, 480},
                               {cv::CAP_PROP_FPS, 30}};  // no gain
  std::vector<std::pair<int, double>> sets;
  std::string device() const override { return "/dev/video-fake"; }
  bool set(int p, double v) override {
    sets.emplace_back(p, v);
    if (!values.count(p)) return false;
    values[p] = p == cv::CAP_PROP_EXPOSURE ? std::round(v / 50) * 50 : v;  // the driver's step
    return true;
  }
  std::optional<double> get(int p) const override {
    const auto it = values.find(p);
    return it == values.end() ? std::nullopt : std::optional<double>(it->second);
  }
};

}  // namespace

class LabBenchTest : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  QString recording_;

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    qRegisterMetaType<MainWindow*>();
    qputenv("XDG_CONFIG_HOME", tmp_.filePath("config").toUtf8());  // never the settings of whoever runs this
    // A short recording of the simulator for the replay parts.
    std::string err;
    auto s = Session::create(test::smallSimOptions(), err);
    QVERIFY2(s, err.c_str());
    recording_ = tmp_.filePath("rec");
    QCOMPARE(s->live().startRecording(recording_.toStdString()), std::string());
    s->start();
    QTRY_VERIFY_WITH_TIMEOUT(s->live().recordingStats()->framesWritten >= 12, 30000);
    s->live().stopRecording();
    s->stop();
    QVERIFY(session::isRecordingFolder(recording_.toStdString()));
  }

  void settings_changedClosedReopened_areRestored() {
    const QString path = AppSettings::defaultPath();
    QVERIFY2(path.startsWith(tmp_.filePath("config")), qPrintable(path));
    QVERIFY(!QFile::exists(path));
    const QString preset = tmp_.filePath("tuned.json");
    HostOptions ho;
    ho.session = test::smallSimOptions();
    ho.settingsPath = path;
    std::string key;
    double value = 0;
    ConnectionRequest link;
    link.protocol = "arcos";
    link.transport = "tcp";
    link.host = "127.0.0.1";
    link.port = 8123;
    QRect geometry(60, 50, 1280, 820);
    {
      SessionHost host(ho);
      QCOMPARE(host.start(), QString());
      QVERIFY(host.notices().isEmpty());  // no settings file yet: no warning
      MainWindow* w = host.window();
      std::tie(key, value) = someChange(host.session()->paramTable(), w->paramPanel()->values());
      QVERIFY(!key.empty());
      ParamValues p = w->paramPanel()->values();
      QCOMPARE(p.set(key, value), std::string());
      w->paramPanel()->setValues(p);
      QCOMPARE(w->paramPanel()->savePresetFile(preset), QString());
      w->connectionPanel()->setRequest(link);
      w->setGeometry(geometry);
      auto* plots = w->findChild<QDockWidget*>("plotsDock");
      QVERIFY(plots);
      plots->setFloating(true);  // a layout change the dock state must carry
      QTest::qWait(200);
      geometry = w->geometry();
      QVERIFY(host.openSource(recording_).isEmpty());  // the source to remember
      QVERIFY(host.window()->close());
    }
    QVERIFY(QFile::exists(path));
    QString warning;
    const StoredSettings stored = AppSettings(path).load(warning);
    QVERIFY(warning.isEmpty());
    QCOMPARE(stored.source, QFileInfo(recording_).absoluteFilePath());
    QCOMPARE(stored.preset, QFileInfo(preset).absoluteFilePath());
    SessionHost again(ho);
    QCOMPARE(again.start(), QString());
    QVERIFY2(again.notices().isEmpty(), qPrintable(again.notices().join("; ")));
    MainWindow* w = again.window();
    QCOMPARE(QString::fromStdString(again.session()->live().sourceDescription()).contains("rec"), true);
    QVERIFY(again.session()->live().replay());  // the recording plays again
    QVERIFY(w->timeline());
    QCOMPARE(w->paramPanel()->values().get(key), value);  // through the remembered preset
    QCOMPARE(w->connectionPanel()->request(), link);
    QTest::qWait(200);
    QCOMPARE(w->geometry().size(), geometry.size());
    QVERIFY(w->findChild<QDockWidget*>("plotsDock")->isFloating());
    // The command line wins over the settings file.
    HostOptions cli = ho;
    cli.session = test::smallSimOptions();
    cli.sourceGiven = true;
    SessionHost given(cli);
    QCOMPARE(given.start(), QString());
    QVERIFY(!given.session()->live().replay());  // the simulator, as asked
  }

  void settings_corruptOrStale_giveDefaultsAndOneWarning() {
    const QString path = tmp_.filePath("bad/settings.json");
    QDir().mkpath(tmp_.filePath("bad"));
    HostOptions ho;
    ho.session = test::smallSimOptions();
    ho.settingsPath = path;
    {
      QFile f(path);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("{\"format\": \"sightline-settings\", \"source\": ");  // cut off mid-write
    }
    {
      SessionHost host(ho);
      QCOMPARE(host.start(), QString());
      QCOMPARE(host.notices().size(), 1);
      QVERIFY(host.notices().first().contains("defaults used"));
      QVERIFY(host.window()->banner()->text().contains("settings file"));
      QVERIFY(!host.session()->live().replay());
    }
    // Wrong types are refused as a whole.
    {
      QFile f(path);
      QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
      f.write("{\"format\": \"sightline-settings\", \"source\": 7, \"link\": []}");
    }
    QString warning;
    QCOMPARE(AppSettings(path).load(warning), StoredSettings{});
    QVERIFY(warning.contains("wrong type"));
    // A remembered source that is gone: the simulator, with a notice naming it.
    StoredSettings gone;
    gone.source = tmp_.filePath("deleted-recording");
    QCOMPARE(AppSettings(path).save(gone), QString());
    SessionHost host(ho);
    QCOMPARE(host.start(), QString());
    QCOMPARE(host.notices().size(), 1);
    QVERIFY(host.notices().first().contains("deleted-recording"));
    QVERIFY(host.notices().first().contains("simulator instead"));
    QVERIFY(!host.session()->live().replay());
  }

  void openRecording_replacesTheSource_badFolderKeepsIt() {
    HostOptions ho;
    ho.session = test::smallSimOptions();
    SessionHost host(ho);
    QCOMPARE(host.start(), QString());
    QVERIFY(!host.window()->timeline());
    QTRY_VERIFY_WITH_TIMEOUT(host.window()->shownCount() >= 3, 20000);
    // A bad folder: the message in the window, the simulator runs on.
    QDir().mkpath(tmp_.filePath("empty"));
    MainWindow* w = host.window();
    w->setFolderChooser([this] { return tmp_.filePath("empty"); });
    QAction* open = w->findChild<QAction*>("openRecordingAction");
    QVERIFY(open);
    QSignalSpy replaced(&host, &SessionHost::windowReplaced);
    open->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(w->banner()->text().contains("not a recording"), 30000);
    QVERIFY(w->banner()->text().contains("current source goes on"));
    QCOMPARE(host.window(), w);
    QCOMPARE(replaced.count(), 0);
    const quint64 before = w->shownCount();
    QTRY_VERIFY_WITH_TIMEOUT(w->shownCount() > before + 2, 30000);  // still running
    // The recording: a new window with the timeline plays it, the sliders carried over.
    ParamValues p = w->paramPanel()->values();
    const auto [key, value] = someChange(host.session()->paramTable(), p);
    QCOMPARE(p.set(key, value), std::string());
    w->paramPanel()->setValues(p);
    w->setFolderChooser([this] { return recording_; });
    open->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(replaced.count(), 1, 30000);
    MainWindow* nw = host.window();
    QVERIFY(nw && nw->isVisible());
    QVERIFY(nw->timeline());
    QVERIFY(host.session()->live().replay());
    QVERIFY(nw->banner()->text().isEmpty());  // the recording brings its camera
    // The results are coalesced for display (latest wins): count what the pipeline processed.
    QTRY_VERIFY_WITH_TIMEOUT(host.session()->live().processedCount() >= 2 && nw->shownCount() >= 1, 30000);
    QCOMPARE(host.session()->live().latestResult()->params.get(key), value);
  }

  void abView_twoPresetsOnTheSameReplayedFrames_differAndAreLabelled() {
    SessionOptions o;
    o.source = recording_.toStdString();
    std::string err;
    auto s = Session::create(o, err);
    QVERIFY2(s, err.c_str());
    MainWindow w(*s);
    w.resize(1400, 900);
    w.show();
    s->start();
    AbView* ab = w.abView();
    QVERIFY(ab);
    w.segmentationTabs()->setCurrentWidget(ab);
    session::ReplaySource* replay = s->live().replay();
    QTRY_VERIFY_WITH_TIMEOUT(replay->state().shown >= 1, 20000);
    replay->setPlaying(false);
    replay->seek(replay->frameCount() / 2);
    QTRY_COMPARE_WITH_TIMEOUT(s->live().latestResult()->frame.name, QString("%1").arg(replay->frameCount() / 2, 6, 10, QChar('0')).toStdString(), 30000);
    // B: a preset that calls far less obstacle than A's defaults.
    ParamValues b = s->live().params();
    QCOMPARE(b.set("fusion.threshold", 0.95), std::string());
    const QString presetB = tmp_.filePath("preset-b.json");
    QCOMPARE(b.savePreset(presetB.toStdString()), std::string());
    QCOMPARE(ab->loadPresetB(presetB), QString());
    QCOMPARE(ab->nameB(), QString("preset-b.json"));
    QVERIFY(!ab->loadPresetB(tmp_.filePath("no-such-preset.json")).isEmpty());  // refused, B unchanged
    QCOMPARE(ab->paramsB().get("fusion.threshold"), 0.95);
    QTRY_VERIFY_WITH_TIMEOUT(ab->resultB() && ab->resultB()->params.get("fusion.threshold") == 0.95, 30000);
    const FrameResultPtr ra = ab->resultA(), rb = ab->resultB();
    QCOMPARE(rb->frame.seq, ra->frame.seq);  // the same frame
    QCOMPARE(rb->frame.name, ra->frame.name);
    QVERIFY(ra->params.get("fusion.threshold") != 0.95);  // A: the session's own sliders
    const AbSummary sa = summarize(*ra), sb = summarize(*rb);
    qInfo("A obstacle %.3f nearest %.2f; B obstacle %.3f nearest %.2f; differ %.3f", sa.obstacleFraction, sa.nearest_m,
          sb.obstacleFraction, sb.nearest_m, maskDifference(ra->seg.obstacleMask, rb->seg.obstacleMask));
    QVERIFY(sb.obstacleFraction < sa.obstacleFraction);
    QVERIFY(maskDifference(ra->seg.obstacleMask, rb->seg.obstacleMask) > 0.01);
    QVERIFY2(ab->captionA().startsWith("A: current sliders"), qPrintable(ab->captionA()));
    QVERIFY(ab->captionA().contains(QString::number(100 * sa.obstacleFraction, 'f', 1) + " %"));
    QVERIFY2(ab->captionB().startsWith("B: preset-b.json"), qPrintable(ab->captionB()));
    QVERIFY(ab->captionB().contains(QString::number(100 * sb.obstacleFraction, 'f', 1) + " %"));
    QVERIFY(ab->captionDiff().contains("differ on"));
    // B = sliders: the same values on the same frame call (nearly) the same pixels.
    const double differBefore = maskDifference(ra->seg.obstacleMask, rb->seg.obstacleMask);
    ab->copySlidersToB();
    QTRY_VERIFY_WITH_TIMEOUT(ab->resultB()->params == ab->resultA()->params, 30000);
    QVERIFY(maskDifference(ab->resultA()->seg.obstacleMask, ab->resultB()->seg.obstacleMask) < differBefore / 2);
    QVERIFY(ab->nameB().startsWith("sliders at"));
    if (const QByteArray shot = qgetenv("SIGHTLINE_TEST_SHOT_DIR"); !shot.isEmpty()) {
      ab->loadPresetB(presetB);
      QTRY_VERIFY_WITH_TIMEOUT(ab->resultB()->params.get("fusion.threshold") == 0.95, 30000);
      QTest::qWait(300);
      w.saveWindowScreenshot(QString::fromUtf8(shot) + "/ab-view.png");
    }
  }

  std::vector<cv::Mat> recordedImages() {
    std::string err;
    const auto rec = session::readRecording(recording_.toStdString(), err);
    std::vector<cv::Mat> out;
    if (rec)
      for (const auto& f : rec->images) out.push_back(cv::imread(f));
    return out;
  }

  void networkSource_deliversFrames_andReconnects() {
    test::MjpegServer server(recordedImages());
    const int port = server.start();
    QVERIFY(port > 0);
    NetworkStreamOptions opt;
    opt.firstRetry_s = 0.1;
    opt.maxRetry_s = 0.4;
    std::string err;
    auto src = openNetworkStream(server.url(), err, opt);
    QVERIFY2(src, err.c_str());
    QVERIFY(src->isLive());
    QVERIFY(QString::fromStdString(src->description()).contains("127.0.0.1"));
    int frames = 0;
    for (int i = 0; i < 200 && frames < 5; ++i) {
      std::string e;
      if (auto f = src->next(e)) {
        QCOMPARE(f->image.cols, 160);
        QCOMPARE(f->image.rows, 120);
        ++frames;
      }
    }
    QCOMPARE(frames, 5);
    // The camera goes away: errors that say so, never an end.
    server.stop();
    std::vector<std::string> errors;
    for (int i = 0; i < 100 && errors.size() < 3; ++i) {
      std::string e;
      if (src->next(e)) continue;  // frames still buffered
      if (!e.empty()) errors.push_back(e);
      QVERIFY(!src->finished());
    }
    QVERIFY(errors.size() >= 2);
    QVERIFY2(QString::fromStdString(errors[0]).contains("lost"), errors[0].c_str());
    QVERIFY2(QString::fromStdString(errors[1]).contains("attempt"), errors[1].c_str());
    // ... and comes back on the same port: frames again, and a note that it reconnected.
    QCOMPARE(server.start(port), port);
    std::string reconnected;
    frames = 0;
    for (int i = 0; i < 400 && frames < 3; ++i) {
      std::string e;
      const auto f = src->next(e);
      if (e.find("reconnected") != std::string::npos) reconnected = e;
      frames += f ? 1 : 0;
    }
    QCOMPARE(frames, 3);
    QVERIFY2(!reconnected.empty(), "no reconnect message");
    // Nothing listening: a clear error at once, no source.
    server.stop();
    QVERIFY(!openNetworkStream(server.url(), err, opt));
    QVERIFY2(QString::fromStdString(err).contains("cannot open network stream"), err.c_str());
    QVERIFY(!openNetworkStream("ftp://127.0.0.1/x", err));
    QVERIFY(QString::fromStdString(err).contains("no network camera URL"));
  }

  void networkSource_inTheWindow_showsTheOutageAndRecovers() {
    test::MjpegServer server(recordedImages());
    const int port = server.start();
    QVERIFY(port > 0);
    SessionOptions o;
    o.source = server.url();
    o.cameraFile = (recording_ + "/camera.yaml").toStdString();
    std::string err;
    auto s = Session::create(o, err);
    QVERIFY2(s, err.c_str());
    MainWindow w(*s);
    w.resize(1400, 900);
    w.show();
    s->start();
    QTRY_VERIFY_WITH_TIMEOUT(w.shownCount() >= 5, 20000);
    QVERIFY(w.windowTitle().contains("network stream"));
    server.stop();
    QTRY_VERIFY_WITH_TIMEOUT(w.banner()->text().contains("network stream"), 30000);
    QVERIFY(w.banner()->level() == Banner::Level::Error);
    if (const QByteArray shot = qgetenv("SIGHTLINE_TEST_SHOT_DIR"); !shot.isEmpty())
      w.saveWindowScreenshot(QString::fromUtf8(shot) + "/network-outage.png");
    QCOMPARE(server.start(port), port);
    QTRY_VERIFY_WITH_TIMEOUT(w.banner()->text().contains("reconnected"), 20000);
    const quint64 before = w.shownCount();
    QTRY_VERIFY_WITH_TIMEOUT(w.shownCount() > before + 3, 30000);
    QVERIFY(server.clientsServed() >= 2);
  }

  void cameraControls_setAndReadTheFakeDevice_reportUnsupported() {
    CameraControlsPanel panel;
    QVERIFY(!panel.hasControls());
    QVERIFY(!panel.editorFor(cv::CAP_PROP_GAIN)->isEnabled());
    auto cam = std::make_shared<FakeCamera>();
    panel.setControls(cam);
    QVERIFY(panel.hasControls());
    auto* autoExp = qobject_cast<QCheckBox*>(panel.editorFor(cv::CAP_PROP_AUTO_EXPOSURE));
    auto* autoWb = qobject_cast<QCheckBox*>(panel.editorFor(cv::CAP_PROP_AUTO_WB));
    auto* exposure = qobject_cast<QDoubleSpinBox*>(panel.editorFor(cv::CAP_PROP_EXPOSURE));
    auto* size = qobject_cast<QComboBox*>(panel.editorFor(cv::CAP_PROP_FRAME_WIDTH));
    QVERIFY(autoExp && autoWb && exposure && size);
    // Read from the device: the values it has, and the one it does not report.
    QVERIFY(autoExp->isChecked());
    QCOMPARE(exposure->value(), 300.0);
    QCOMPARE(size->currentData().toSize(), QSize(640, 480));
    QCOMPARE(panel.noteFor(cv::CAP_PROP_GAIN), QString("not reported"));
    QVERIFY(cam->sets.empty());  // reading sets nothing
    // Auto exposure off by the check box: V4L2's "manual".
    QSignalSpy messages(&panel, &CameraControlsPanel::message);
    autoExp->click();
    QCOMPARE(cam->sets.back(), std::make_pair(int(cv::CAP_PROP_AUTO_EXPOSURE), kV4l2ExposureManual));
    QCOMPARE(cam->values[cv::CAP_PROP_AUTO_EXPOSURE], kV4l2ExposureManual);
    QCOMPARE(panel.noteFor(cv::CAP_PROP_AUTO_EXPOSURE), QString("off"));
    // A value the driver rounds: the row shows what the camera reports, and says so.
    exposure->setValue(333);
    QCOMPARE(cam->sets.back(), std::make_pair(int(cv::CAP_PROP_EXPOSURE), 333.0));
    QCOMPARE(exposure->value(), 350.0);
    QVERIFY2(panel.noteFor(cv::CAP_PROP_EXPOSURE).contains("350"), qPrintable(panel.noteFor(cv::CAP_PROP_EXPOSURE)));
    QVERIFY(messages.last().at(0).toString().contains("asked 333"));
    // Gain: refused, clearly.
    const QString gain = panel.apply(cv::CAP_PROP_GAIN, 8);
    QVERIFY2(gain.contains("gain is not supported"), qPrintable(gain));
    QVERIFY(gain.contains("/dev/video-fake"));
    QCOMPARE(panel.noteFor(cv::CAP_PROP_GAIN), QString("not supported"));
    QCOMPARE(messages.last().at(0).toString(), gain);
    // Frame size and rate.
    size->setCurrentIndex(size->findData(QSize(320, 240)));
    emit size->activated(size->currentIndex());
    QCOMPARE(cam->values[cv::CAP_PROP_FRAME_WIDTH], 320.0);
    QCOMPARE(cam->values[cv::CAP_PROP_FRAME_HEIGHT], 240.0);
    QCOMPARE(panel.applyFrameSize(640, 480), QString());
    QCOMPARE(panel.apply(cv::CAP_PROP_FPS, 15), QString());
    QCOMPARE(cam->values[cv::CAP_PROP_FPS], 15.0);
    // One click for the floor model: both automatic controls off.
    autoExp->click();
    QVERIFY(autoExp->isChecked());
    panel.fixForFloorModel();
    QCOMPARE(cam->values[cv::CAP_PROP_AUTO_EXPOSURE], kV4l2ExposureManual);
    QCOMPARE(cam->values[cv::CAP_PROP_AUTO_WB], 0.0);
    QVERIFY(!autoExp->isChecked() && !autoWb->isChecked());
    // In the window: the simulator is no local camera, and the panel says so.
    std::string err;
    auto s = Session::create(test::smallSimOptions(), err);
    QVERIFY2(s, err.c_str());
    MainWindow w(*s);
    w.resize(1400, 900);
    w.show();
    QVERIFY(w.cameraControls());
    QVERIFY(!w.cameraControls()->hasControls());
    QVERIFY(!activeCameraControls());
    if (const QByteArray shot = qgetenv("SIGHTLINE_TEST_SHOT_DIR"); !shot.isEmpty()) {
      w.cameraControls()->setControls(cam);
      w.cameraControls()->apply(cv::CAP_PROP_GAIN, 8);
      w.findChild<QDockWidget*>("cameraControlsDock")->raise();
      QTest::qWait(300);
      w.saveWindowScreenshot(QString::fromUtf8(shot) + "/camera-controls.png");
    }
  }
};

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("sightline");
  setupApplication(app);
  LabBenchTest t;
  return QTest::qExec(&t, argc, argv);
}
#include "test_gui_lab_bench.moc"
