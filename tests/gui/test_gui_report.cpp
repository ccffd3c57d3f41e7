// The plots pane (ring buffer, pause, CSV and PNG export) and the report
// figure (PNG + PDF + clipboard with the changed parameters), under Xvfb
// because the report grabs the main window's VTK pane.
#include <QClipboard>
#include <QDockWidget>
#include <QFile>
#include <QGuiApplication>
#include <QLabel>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <opencv2/videoio.hpp>

#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/plots_pane.hpp"
#include "sightline/widgets/report_figure.hpp"
#include "sightline/widgets/screenshot.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/video_export.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {
FrameResultPtr frameAt(double t_s, double nearest_m) {
  auto r = std::make_shared<FrameResult>();
  r->processedAt_s = t_s;
  r->timings_ms = {{"undistort", 1.5}, {"colour", 4.0}, {"total", 7.25}};
  FloorContact far, near;
  far.point = {3.0, 0.0};
  near.point = {nearest_m, 0.0};
  near.hit = far.hit = true;
  FloorContact miss;  // a column with no obstacle does not count
  miss.point = {0.1, 0};
  r->seg.contacts = {far, near, miss};
  return r;
}
QStringList readLines(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll()).split('\n', Qt::SkipEmptyParts);
}
}  // namespace

class ReportTest : public QObject {
  Q_OBJECT

 private slots:
  void history_keepsTheLastSixtySeconds() {
    PlotHistory h(60.0);
    for (int i = 0; i <= 900; ++i) h.addFrame(*frameAt(100.0 + i * 0.1, 0.8));  // 90 s at 10 Hz
    QVERIFY(std::abs(h.newest_s() - 190.0) < 1e-9);
    QVERIFY(h.oldest_s() >= 130.0 - 1e-9);
    QCOMPARE(static_cast<int>(h.frames().size()), 601);  // 130.0 … 190.0 inclusive
    QVERIFY(std::abs(h.frames().back().fps - 10.0) < 0.01);
    QCOMPARE(h.frames().back().nearest_m, 0.8);
    // The row cap bounds memory whatever the rate.
    PlotHistory capped(60.0, 50);
    for (int i = 0; i < 200; ++i) capped.addFrame(*frameAt(i * 0.01, 1.0));
    QCOMPARE(static_cast<int>(capped.frames().size()), 50);
  }

  void csvExport_hasTheColumnsAndOneRowPerSample() {
    PlotsPane pane;
    for (int i = 0; i < 20; ++i) pane.addResult(frameAt(10.0 + i * 0.05, 1.25));
    for (int i = 0; i < 5; ++i) {
      PlotLinkRow l;
      l.t_s = 10.0 + i * 0.2;
      l.commanded = {0.3, -0.5};
      l.measured = Twist{0.28, -0.45};
      l.battery_v = 12.6;
      l.linkAge_ms = 40;
      pane.addLinkSample(l);
    }
    QTemporaryDir dir;
    const QString path = dir.filePath("plots.csv");
    QCOMPARE(pane.saveCsv(path), QString());
    const QStringList lines = readLines(path);
    QCOMPARE(lines.size(), 1 + 20 + 5);
    QCOMPARE(lines[0], QString("t_s,kind,fps,nearest_m,undistort_ms,colour_ms,total_ms,v_cmd_mps,v_meas_mps,"
                               "w_cmd_radps,w_meas_radps,battery_v,link_age_ms"));
    QCOMPARE(lines[1], QString("0.000,frame,,1.25,1.5,4,7.25,,,,,,"));  // no fps from a single frame
    int frames = 0, links = 0;
    for (const QString& l : lines.mid(1)) {
      const QStringList c = l.split(',');
      QCOMPARE(c.size(), 13);
      if (c[1] == "frame") ++frames;
      if (c[1] == "link") {
        ++links;
        QCOMPARE(c.mid(7), QStringList({"0.3", "0.28", "-0.5", "-0.45", "12.6", "40"}));
      }
    }
    QCOMPARE(frames, 20);
    QCOMPARE(links, 5);
    QVERIFY(lines.last().startsWith("0.950,frame"));  // time order, from the oldest row
    QVERIFY(!pane.saveCsv("/nonexistent-folder-xyz/p.csv").isEmpty());
  }

  void pause_freezesWhatIsShownAndExported() {
    PlotsPane pane;
    pane.addResult(frameAt(1.0, 1.0));
    pane.setPaused(true);
    pane.addResult(frameAt(1.1, 1.0));
    pane.addLinkSample(PlotLinkRow{1.1, {}, std::nullopt, kNoValue, kNoValue});
    QCOMPARE(static_cast<int>(pane.history().frames().size()), 1);
    QVERIFY(pane.history().links().empty());
    pane.setPaused(false);
    pane.addResult(frameAt(1.2, 1.0));
    QCOMPARE(static_cast<int>(pane.history().frames().size()), 2);
  }

  void pngExport_isWrittenAtTwiceTheSize() {
    PlotsPane pane;
    pane.resize(500, 700);
    pane.show();
    QVERIFY(QTest::qWaitForWindowExposed(&pane));
    for (int i = 0; i < 30; ++i) pane.addResult(frameAt(i * 0.1, 0.5 + i * 0.02));
    QTemporaryDir dir;
    const QString path = dir.filePath("plots.png");
    QCOMPARE(pane.savePng(path), QString());
    const QImage img(path);
    QVERIFY(!img.isNull());
    QVERIFY(img.width() >= 2 * 400 && img.height() >= 2 * 500);
    // Something is drawn: the curves add colours to the dark background.
    QSet<QRgb> colours;
    for (int y = 0; y < img.height(); y += 5)
      for (int x = 0; x < img.width(); x += 5) colours.insert(img.pixel(x, y));
    QVERIFY(colours.size() > 20);
  }

  void videoExport_writesAnMp4OfTheWidget() {
    QLabel label("0");
    label.resize(321, 200);  // odd width: the video rounds down to even
    label.setAutoFillBackground(true);
    label.show();
    QVERIFY(QTest::qWaitForWindowExposed(&label));
    QTemporaryDir dir;
    const QString path = dir.filePath("pane.mp4");
    VideoExport video;
    QSignalSpy stopped(&video, &VideoExport::stopped);
    QCOMPARE(video.start(&label, path, 20.0), QString());
    QVERIFY(video.recording());
    QVERIFY(!video.start(&label, path, 20.0).isEmpty());  // one recording at a time
    for (int i = 1; i <= 10; ++i) {
      label.setText(QString::number(i));
      QTest::qWait(50);
    }
    QCOMPARE(video.stop(), path);
    QCOMPARE(stopped.count(), 1);
    QVERIFY(!video.recording());
    cv::VideoCapture cap(path.toStdString(), cv::CAP_FFMPEG);
    QVERIFY(cap.isOpened());
    QCOMPARE(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 320);
    QCOMPARE(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)), 200);
    int frames = 0;
    cv::Mat f;
    while (cap.read(f)) ++frames;
    QCOMPARE(static_cast<std::uint64_t>(frames), video.framesWritten());
    QVERIFY2(frames + static_cast<int>(video.framesDropped()) >= 6, qPrintable(QString::number(frames)));
    QVERIFY(!video.start(&label, "/nonexistent-folder-xyz/v.mp4", 10).isEmpty());
  }

  void changedParameters_listsOnlyWhatDiffers() {
    ParamTable t({{"a.x", "x", "m", ParamType::Double, 0.5, 0, 1, 0.1, "", "", {}},
                  {"a.on", "on", "", ParamType::Bool, 1, 0, 1, 1, "", "", {}},
                  {"a.kind", "kind", "", ParamType::Choice, 0, 0, 1, 1, "", "", {"fast", "slow"}}});
    ParamValues v(&t);
    QVERIFY(changedParameters(v).isEmpty());
    QCOMPARE(QString::fromStdString(v.set("a.x", 0.8)), QString());
    QCOMPARE(QString::fromStdString(v.set("a.kind", 1)), QString());
    QCOMPARE(changedParameters(v), QStringList({"a.x = 0.8 m (default 0.5)", "a.kind = slow (default fast)"}));
  }

  void reportFigure_fromTheWindow_writesPngAndPdfAndListsAChangedParameter() {
    std::string err;
    auto session = Session::create(SessionOptions{}, err);
    QVERIFY2(session, err.c_str());
    MainWindow window(*session);
    window.resize(1400, 900);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    session->start();
    QSignalSpy shown(&window, &MainWindow::resultShown);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 3, 30000);
    // The plots pane is fed by the window: frames and 10 Hz link samples.
    QTRY_VERIFY_WITH_TIMEOUT(!window.plotsPane()->history().frames().empty(), 5000);
    QTRY_VERIFY_WITH_TIMEOUT(window.plotsPane()->history().links().size() >= 3, 5000);
    // Change one double parameter through the same path as its slider.
    const ParamSpec* spec = nullptr;
    for (const auto& s : session->paramTable().specs())
      if (s.type == ParamType::Double && s.max > s.def) {
        spec = &s;
        break;
      }
    QVERIFY(spec);
    ParamValues v = session->worker().params();
    QCOMPARE(QString::fromStdString(v.set(spec->key, spec->max)), QString());
    session->worker().setParams(v);
    const QString key = QString::fromStdString(spec->key);

    QTemporaryDir dir;
    const QString png = dir.filePath("report.png");
    QSignalSpy saved(&window, &MainWindow::screenshotSaved);
    QCOMPARE(window.saveReportFigure(png), png);
    QCOMPARE(saved.count(), 1);
    const QImage img(png);
    QVERIFY(!img.isNull());
    QList<QPair<QString, QWidget*>> grid;
    for (QWidget* p : window.panes()) grid.append({p->objectName(), p});
    const ReportFigureInput in =
        collectReportInput(grid, session->worker().params(), QString::fromStdString(session->sourceDescription()));
    QCOMPARE(in.panes.size(), 4);
    for (const auto& [caption, pane] : in.panes) QVERIFY2(!pane.isNull(), qPrintable(caption));
    // Grabbed at 2x: each pane image is twice its widget.
    QCOMPARE(in.panes[0].second.size(), window.panes()[0]->size() * kScreenshotScale);
    QVERIFY(std::any_of(in.changedParams.begin(), in.changedParams.end(),
                        [&](const QString& l) { return l.startsWith(key + " = "); }));
    QVERIFY(!in.version.isEmpty());
    QCOMPARE(img.size(), (reportPageSize(in) * kScreenshotScale).toSize());
    // The PDF next to it, and the clipboard holds the same image.
    QFile pdf(dir.filePath("report.pdf"));
    QVERIFY(pdf.open(QIODevice::ReadOnly));
    QVERIFY(pdf.read(5) == "%PDF-");
    QVERIFY(pdf.size() > 10000);
    QCOMPARE(QGuiApplication::clipboard()->image().size(), img.size());
    // An unwritable folder is reported, not a crash.
    QVERIFY(window.saveReportFigure("/nonexistent-folder-xyz/r.png").isEmpty());

    // SIGHTLINE_FIGURE_DIR=DIR keeps README figures: the report after a
    // little driving, the plots pane and the window with the plots dock raised.
    const QString keep = qEnvironmentVariable("SIGHTLINE_FIGURE_DIR");
    if (keep.isEmpty()) return;
    QVERIFY(QDir(keep).exists());
    session->control().setMode(DriveMode::Autonomous);
    window.findChild<QDockWidget*>("plotsDock")->raise();
    QTest::qWait(20000);
    QCOMPARE(window.saveReportFigure(QDir(keep).filePath("report-figure.png")).isEmpty(), false);
    QCOMPARE(window.plotsPane()->savePng(QDir(keep).filePath("plots-pane.png")), QString());
    QCOMPARE(window.plotsPane()->saveCsv(QDir(keep).filePath("plots-pane.csv")), QString());
    QCOMPARE(window.saveWindowScreenshot(QDir(keep).filePath("window-plots.png")).isEmpty(), false);
    QCOMPARE(window.toggleVideo(nullptr, QDir(keep).filePath("window.mp4")).isEmpty(), false);
    QTest::qWait(5000);
    QCOMPARE(window.toggleVideo(), QDir(keep).filePath("window.mp4"));
  }
};

QTEST_MAIN(ReportTest)
#include "test_gui_report.moc"
