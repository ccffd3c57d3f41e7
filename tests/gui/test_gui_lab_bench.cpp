// QtTest under Xvfb, the lab-bench parts of issue 11: the settings file
// (changed, closed, reopened, restored; a corrupt file gives the defaults and
// a warning); File → Open recording… (a recording replaces the simulator in the
// running window, a bad folder leaves it running with a message).
#include <QAction>
#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QVTKOpenGLNativeWidget.h>
#include <QtTest>

#include "sightline/session/replay_source.hpp"
#include "sightline/widgets/app_settings.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/banner.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/session_host.hpp"
#include "sightline/widgets/timeline.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {

SessionOptions simOptions() {
  SessionOptions o;
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  return o;
}

// A double parameter and a value for it that is not its default.
std::pair<std::string, double> someChange(const ParamTable& t, const ParamValues& v) {
  for (const auto& s : t.specs())
    if (s.type == ParamType::Double && s.max > s.min && v.get(s.key) != s.max) return {s.key, s.max};
  return {};
}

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
    auto s = Session::create(simOptions(), err);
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
    ho.session = simOptions();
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
    cli.session = simOptions();
    cli.sourceGiven = true;
    SessionHost given(cli);
    QCOMPARE(given.start(), QString());
    QVERIFY(!given.session()->live().replay());  // the simulator, as asked
  }

  void settings_corruptOrStale_giveDefaultsAndOneWarning() {
    const QString path = tmp_.filePath("bad/settings.json");
    QDir().mkpath(tmp_.filePath("bad"));
    HostOptions ho;
    ho.session = simOptions();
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
    ho.session = simOptions();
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
    QTRY_VERIFY_WITH_TIMEOUT(w->banner()->text().contains("not a recording"), 5000);
    QVERIFY(w->banner()->text().contains("current source goes on"));
    QCOMPARE(host.window(), w);
    QCOMPARE(replaced.count(), 0);
    const quint64 before = w->shownCount();
    QTRY_VERIFY_WITH_TIMEOUT(w->shownCount() > before + 2, 10000);  // still running
    // The recording: a new window with the timeline plays it, the sliders carried over.
    ParamValues p = w->paramPanel()->values();
    const auto [key, value] = someChange(host.session()->paramTable(), p);
    QCOMPARE(p.set(key, value), std::string());
    w->paramPanel()->setValues(p);
    w->setFolderChooser([this] { return recording_; });
    open->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(replaced.count(), 1, 10000);
    MainWindow* nw = host.window();
    QVERIFY(nw && nw->isVisible());
    QVERIFY(nw->timeline());
    QVERIFY(host.session()->live().replay());
    QVERIFY(nw->banner()->text().isEmpty());  // the recording brings its camera
    QTRY_VERIFY_WITH_TIMEOUT(nw->shownCount() >= 2, 20000);
    QCOMPARE(host.session()->live().latestResult()->params.get(key), value);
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
