// QtTest of the widgets that need no OpenGL: the generated parameter panel,
// keyboard driving, the connection panel, screenshot naming, the segmentation
// selector, the camera pane's Li overlay and the method comparison figure.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QtTest>

#include <nlohmann/json.hpp>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/widgets/camera_pane.hpp"
#include "sightline/widgets/comparison_figure.hpp"
#include "sightline/widgets/comparison_pane.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/image_convert.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/screenshot.hpp"
#include "sightline/widgets/segmentation_pane.hpp"
#include "sightline/widgets/status_panel.hpp"
#include "sightline/widgets/force_pane.hpp"
#include "sightline/widgets/teleop_keys.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {

const QStringList kDetectors{"colour", "edge", "temporal", "histogram", "li"};

// A synthetic result at 160x120 with the given detectors enabled; detector k of
// the enabled list has constant evidence (k+1)/(n+1), so each tile can be told apart.
FrameResultPtr makeResult(const QStringList& enabled) {
  auto r = std::make_shared<FrameResult>();
  r->params = ParamValues(&builtinParamTable());
  for (const auto& d : kDetectors) r->params.set(d.toStdString() + ".enabled", enabled.contains(d) ? 1 : 0);
  r->frame.image = cv::Mat3b(120, 160, cv::Vec3b(90, 100, 110));
  r->frame.seq = 7;
  for (int k = 0; k < enabled.size(); ++k) {
    Evidence e;
    e.map = cv::Mat1f(120, 160, static_cast<float>(k + 1) / (enabled.size() + 1));
    r->seg.evidence.emplace_back(enabled[k].toStdString(), e);
  }
  r->seg.obstacleMask = cv::Mat1b(120, 160, uchar(0));
  r->seg.obstacleMask.rowRange(0, 40).setTo(255);
  return r;
}

// The colour of the widget pixel over image point (x, y) of an ImagePane (image coordinates, not pixel centres).
QColor paneColourAt(ImagePane& pane, const QImage& grab, double x, double y) {
  const QRectF ir = pane.imageRect();
  const QPointF w(ir.left() + x * ir.width() / pane.image().width(), ir.top() + y * ir.height() / pane.image().height());
  return grab.pixelColor(static_cast<int>(w.x()), static_cast<int>(w.y()));
}

}  // namespace


class WidgetsTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() {
    qRegisterMetaType<sightline::ParamValues>("sightline::ParamValues");
    qRegisterMetaType<sightline::Twist>("sightline::Twist");
  }

  void paramPanel_hasOneControlOfTheRightKindPerSpec() {
    const ParamTable& t = builtinParamTable();
    QVERIFY(!t.specs().empty());
    ParamPanel panel(t, ParamValues(&t));
    QCOMPARE(panel.controlCount(), static_cast<int>(t.specs().size()));
    for (const ParamSpec& s : t.specs()) {
      QWidget* c = panel.controlFor(s.key);
      QVERIFY2(c, s.key.c_str());
      switch (s.type) {
        case ParamType::Bool: QVERIFY2(qobject_cast<QCheckBox*>(c), s.key.c_str()); break;
        case ParamType::Choice:
          QVERIFY2(qobject_cast<QComboBox*>(c), s.key.c_str());
          QCOMPARE(qobject_cast<QComboBox*>(c)->count(), static_cast<int>(s.choices.size()));
          break;
        default: QVERIFY2(qobject_cast<QSlider*>(c), s.key.c_str());
      }
      QVERIFY2(!c->toolTip().isEmpty(), s.key.c_str());
    }
  }

  void paramPanel_movingASlider_emitsTheNewValue() {
    const ParamTable& t = builtinParamTable();
    ParamPanel panel(t, ParamValues(&t));
    const ParamSpec* spec = nullptr;
    for (const auto& s : t.specs())
      if (s.type == ParamType::Double && s.max > s.min) { spec = &s; break; }
    QVERIFY(spec);
    auto* slider = qobject_cast<QSlider*>(panel.controlFor(spec->key));
    QSignalSpy spy(&panel, &ParamPanel::paramsChanged);
    const int target = slider->value() == slider->maximum() ? slider->minimum() : slider->maximum();
    slider->setValue(target);
    QCOMPARE(spy.count(), 1);
    const auto v = spy.takeFirst().at(0).value<ParamValues>();
    const double expect = target == slider->maximum() ? spec->max : spec->min;
    QCOMPARE(v.get(spec->key), expect);
    QCOMPARE(panel.values().get(spec->key), expect);
    // Every other key keeps its default.
    for (const auto& s : t.specs())
      if (s.key != spec->key) QCOMPARE(v.get(s.key), s.def);
  }

  void paramPanel_toggleAndChoice_emitValues() {
    const ParamTable& t = builtinParamTable();
    ParamPanel panel(t, ParamValues(&t));
    QSignalSpy spy(&panel, &ParamPanel::paramsChanged);
    for (const auto& s : t.specs()) {
      if (s.type == ParamType::Bool) {
        auto* cb = qobject_cast<QCheckBox*>(panel.controlFor(s.key));
        cb->setChecked(!cb->isChecked());
        QCOMPARE(panel.values().getBool(s.key), cb->isChecked());
      } else if (s.type == ParamType::Choice && s.choices.size() > 1) {
        auto* combo = qobject_cast<QComboBox*>(panel.controlFor(s.key));
        const int next = (combo->currentIndex() + 1) % combo->count();
        combo->setCurrentIndex(next);
        QCOMPARE(panel.values().getInt(s.key), next);
      }
    }
    QVERIFY(spy.count() > 0);
  }

  void paramPanel_badPreset_isRefusedWithAMessage_andValuesStay() {
    const ParamTable& t = builtinParamTable();
    ParamPanel panel(t, ParamValues(&t));
    QTemporaryDir dir;
    const QString bad = dir.filePath("bad.json");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("{ this is not json");
    f.close();
    const ParamValues before = panel.values();
    QSignalSpy msgs(&panel, &ParamPanel::statusMessage);
    QSignalSpy changes(&panel, &ParamPanel::paramsChanged);
    QVERIFY(!panel.loadPresetFile(bad).isEmpty());
    QVERIFY(!panel.loadPresetFile(dir.filePath("missing.json")).isEmpty());
    QCOMPARE(msgs.count(), 2);
    QCOMPARE(changes.count(), 0);
    QVERIFY(panel.values() == before);
  }

  void paramPanel_presetRoundTrip_restoresControls() {
    const ParamTable& t = builtinParamTable();
    ParamPanel panel(t, ParamValues(&t));
    const ParamSpec* spec = nullptr;
    for (const auto& s : t.specs())
      if (s.type == ParamType::Double && s.max > s.min) { spec = &s; break; }
    auto* slider = qobject_cast<QSlider*>(panel.controlFor(spec->key));
    slider->setValue(slider->maximum());
    QTemporaryDir dir;
    const QString path = dir.filePath("p.json");
    QVERIFY(panel.savePresetFile(path).isEmpty());
    panel.resetToDefaults();
    QCOMPARE(panel.values().get(spec->key), spec->def);
    QVERIFY(panel.loadPresetFile(path).isEmpty());
    QCOMPARE(panel.values().get(spec->key), spec->max);
    QCOMPARE(slider->value(), slider->maximum());
  }

  void defaultPreset_shipped_loadsAndEqualsTheTableDefaults() {
    const ParamTable& t = builtinParamTable();
    ParamValues v(&t);
    const std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/resources/presets/default.json";
    if (qEnvironmentVariableIsSet("SIGHTLINE_REGENERATE_DEFAULT_PRESET")) QVERIFY(v.savePreset(path).empty());
    const std::string err = v.loadPreset(path);
    QVERIFY2(err.empty(), err.c_str());
    QVERIFY2(v == ParamValues(&t), "resources/presets/default.json differs from the parameter table's defaults");
  }

  void teleop_holdUp_sendsForwardAtTheRate_releaseSendsZero() {
    TeleopKeys keys;
    keys.setSpeeds(0.4, 1.2);
    keys.setRate(50);
    QSignalSpy spy(&keys, &TeleopKeys::operatorCommand);
    QVERIFY(keys.handleKey(Qt::Key_Up, true, false));
    QCOMPARE(spy.count(), 1);
    QCOMPARE(spy.at(0).at(0).value<Twist>().v_mps, 0.4);
    QTRY_VERIFY_WITH_TIMEOUT(spy.count() >= 4, 2000);  // repeated while held
    QVERIFY(keys.handleKey(Qt::Key_A, true, false));   // plus left turn
    QVERIFY(spy.last().at(0).value<Twist>() == (Twist{0.4, 1.2}));
    keys.handleKey(Qt::Key_Up, false, false);
    keys.handleKey(Qt::Key_A, false, false);
    QVERIFY(spy.last().at(0).value<Twist>() == Twist{});
    const int n = spy.count();
    QTest::qWait(100);
    QCOMPARE(spy.count(), n);  // nothing more once released
  }

  void teleop_autoRepeat_isIgnored_andSpaceTogglesEstop() {
    TeleopKeys keys;
    QSignalSpy cmds(&keys, &TeleopKeys::operatorCommand);
    QSignalSpy estop(&keys, &TeleopKeys::estopToggleRequested);
    keys.handleKey(Qt::Key_S, true, true);  // a repeat without a press does nothing
    QCOMPARE(cmds.count(), 0);
    keys.handleKey(Qt::Key_Space, true, false);
    keys.handleKey(Qt::Key_Space, true, true);
    QCOMPARE(estop.count(), 1);
    QVERIFY(!keys.handleKey(Qt::Key_X, true, false));  // not ours
  }

  void teleop_estopToggleWithKeyHeld_keyGoesDeadUntilPressedAgain() {
    TeleopKeys keys;
    keys.setSpeeds(0.3, 1.0);
    QSignalSpy cmds(&keys, &TeleopKeys::operatorCommand);
    QSignalSpy estop(&keys, &TeleopKeys::estopToggleRequested);
    keys.handleKey(Qt::Key_Up, true, false);
    QCOMPARE(cmds.last().at(0).value<Twist>().v_mps, 0.3);
    keys.handleKey(Qt::Key_Space, true, false);  // e-stop engaged while Up is held
    QCOMPARE(estop.count(), 1);
    QVERIFY(cmds.last().at(0).value<Twist>() == Twist{});  // the input returns to zero at once
    keys.handleKey(Qt::Key_Space, true, false);  // released, Up still down
    const int n = cmds.count();
    QTest::qWait(150);
    QCOMPARE(cmds.count(), n);  // nothing sent for the dead key
    QVERIFY(!keys.anyHeld());
    keys.handleKey(Qt::Key_Up, false, false);  // let go ...
    QCOMPARE(cmds.count(), n);
    keys.handleKey(Qt::Key_Up, true, false);  // ... and press again: drives
    QCOMPARE(cmds.last().at(0).value<Twist>().v_mps, 0.3);
    keys.handleKey(Qt::Key_Up, false, false);
  }

  void forcePane_drawsTheChosenPlannersInternals() {
    ForcePane pane;
    pane.resize(480, 360);
    pane.setCamera(CameraModel::withFov(320, 240, 70, Mount{0.2, 25, 0, 0, 0, 0}));
    auto r = std::make_shared<FrameResult>();
    r->planner.planner = "gap_waypoint";
    r->planner.state = "cruise";
    PlannerGap g;
    g.leftBearing_rad = 0.3;
    g.rightBearing_rad = -0.1;
    g.depth_m = 1.0;
    g.chosen = g.passable = true;
    r->planner.gaps.push_back(g);
    r->planner.waypoint = FloorPoint{1.0, 0.1};
    PlannerSector sec;
    sec.from_rad = -0.2;
    sec.to_rad = 0.2;
    sec.range_m = 1.5;
    sec.free = true;
    r->planner.sectors.push_back(sec);
    r->planner.forces.push_back({0.5, 3.0});
    pane.showResult(r);
    const QImage img = pane.grab().toImage();
    // The chosen gap and the waypoint are drawn in green somewhere in the plot.
    int green = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const QColor c = img.pixelColor(x, y);
        green += c.green() > 200 && c.red() < 120 && c.blue() < 150;
      }
    QVERIFY2(green > 30, qPrintable(QString("green pixels: %1").arg(green)));
  }

  void teleop_digitKeys_requestModes() {
    qRegisterMetaType<sightline::DriveMode>("sightline::DriveMode");
    TeleopKeys keys;
    QSignalSpy spy(&keys, &TeleopKeys::modeRequested);
    keys.handleKey(Qt::Key_3, true, false);
    keys.handleKey(Qt::Key_2, true, false);
    keys.handleKey(Qt::Key_1, true, false);
    keys.handleKey(Qt::Key_1, true, true);  // repeat ignored
    QCOMPARE(spy.count(), 3);
    QVERIFY(spy.at(0).at(0).value<DriveMode>() == DriveMode::Autonomous);
    QVERIFY(spy.at(1).at(0).value<DriveMode>() == DriveMode::Assisted);
    QVERIFY(spy.at(2).at(0).value<DriveMode>() == DriveMode::Manual);
  }

  void connectionPanel_buildsTheUriOfEachTransport() {
    ConnectionPanel panel;
    panel.setPortLister([] { return std::vector<SerialPortEntry>{{"/dev/ttyUSB7", "test adapter", "0403:6001"}}; });
    ConnectionRequest r;
    r.protocol = "arcos";
    r.transport = "serial";
    r.serialPort = "/dev/ttyUSB7";
    r.baud = 38400;
    panel.setRequest(r);
    QCOMPARE(panel.request().uri(), QString("serial:/dev/ttyUSB7?baud=38400"));
    r.transport = "tcp";
    r.host = "127.0.0.1";
    r.port = 8101;
    panel.setRequest(r);
    QCOMPARE(panel.request().uri(), QString("tcp://127.0.0.1:8101"));
    QSignalSpy spy(&panel, &ConnectionPanel::connectRequested);
    for (auto* b : panel.findChildren<QPushButton*>())
      if (b->text() == "Connect") b->click();
    QCOMPARE(spy.count(), 1);
    QCOMPARE(spy.at(0).at(0).value<ConnectionRequest>().uri(), QString("tcp://127.0.0.1:8101"));
  }

  void connectionPanel_showsLostState() {
    ConnectionPanel panel;
    RobotStatus s;
    s.state = LinkState::Lost;
    s.error = "no packet for 500 ms";
    panel.showStatus(s);
    QVERIFY(panel.shownStatus().state == LinkState::Lost);
    bool found = false;
    for (auto* l : panel.findChildren<QLabel*>()) found |= l->text().contains("no packet for 500 ms");
    QVERIFY(found);
  }

  void screenshotFileName_carriesTheTimeAndPane() {
    const QDateTime t(QDate(2024, 1, 31), QTime(14, 25, 1));
    QCOMPARE(screenshotFileName(t), QString("sightline-20240131-142501.png"));
    QCOMPARE(screenshotFileName(t, "camera"), QString("sightline-20240131-142501-camera.png"));
  }

  void segmentationSelector_listsEveryDetector_andSaysWhenOneIsOff() {
    SegmentationPane pane;
    pane.resize(400, 320);
    pane.showResult(makeResult({"colour", "edge"}));
    const QStringList ids = pane.viewIds();
    QVERIFY(ids.contains(SegmentationPane::kMask));  // the fused mask
    QVERIFY(ids.contains(SegmentationPane::kIntensity));
    for (const auto& d : kDetectors) QVERIFY2(ids.contains(d), qPrintable(d));
    QVERIFY(pane.viewLabel("histogram").contains("off"));
    QVERIFY(!pane.viewLabel("colour").contains("off"));
    QVERIFY(pane.setView("colour"));
    QVERIFY(!pane.showingDisabledNotice());
    QVERIFY(!pane.image().isNull());
    QVERIFY(pane.setView("li"));  // not enabled: a notice, not the colour image left over
    QVERIFY(pane.showingDisabledNotice());
    QVERIFY(pane.image().isNull());
    QVERIFY(!pane.grab().isNull());  // paints the notice
    // Li turned on: the same view now shows its evidence.
    pane.showResult(makeResult({"colour", "edge", "li"}));
    QCOMPARE(pane.currentView(), QString("li"));
    QVERIFY(!pane.showingDisabledNotice());
    QVERIFY(!pane.image().isNull());
    QVERIFY(!pane.setView("nonsense"));
  }

  void segmentationSelector_keepsItsOwnView_andOldPresetsWithFusionViewLoad() {
    SegmentationPane pane;
    pane.showResult(makeResult({"colour", "temporal"}));
    QCOMPARE(pane.currentView(), QString(SegmentationPane::kMask));
    QVERIFY(pane.setView("temporal"));
    pane.showResult(makeResult({"colour", "temporal"}));  // a new frame does not move the choice
    QCOMPARE(pane.currentView(), QString("temporal"));
    // The view is no longer a core parameter; a preset written before still loads.
    QVERIFY(builtinParamTable().find("fusion.view") == nullptr);
    ParamValues v(&builtinParamTable());
    const auto j = nlohmann::json::parse(R"({"format":"sightline-preset","version":1,
                                            "values":{"fusion.view":"edge","fusion.threshold":0.4}})");
    QCOMPARE(QString::fromStdString(v.fromJson(j)), QString());
    QCOMPARE(v.get("fusion.threshold"), 0.4);
  }

  void cameraPane_liBoxesAndLines_drawWithEmptyAndNonEmptyLists() {
    CameraPane pane;
    pane.resize(420, 340);
    auto plain = makeResult({"colour"});
    pane.showResult(plain);
    const QImage before = pane.grab().toImage();
    QVERIFY(!before.isNull());
    auto r = std::const_pointer_cast<FrameResult>(makeResult({"li"}));
    ObstacleBox b;
    b.box = cv::Rect(20, 20, 40, 50);
    b.bottomMid = {40, 70};
    b.onFloor = true;
    b.floor = {0.8, 0.1};
    ObstacleBox outside;  // entirely outside the image, and a degenerate one: skipped, no crash
    outside.box = cv::Rect(-500, 900, 30, 30);
    ObstacleBox empty;
    r->seg.boxes = {b, outside, empty};
    WallLine wall;
    wall.a = {5, 100};
    wall.b = {155, 100};
    wall.onFloor = true;
    WallLine wild;  // far outside the image
    wild.a = {-100000, -5};
    wild.b = {100000, 100000};
    r->seg.lines = {wall, wild};
    pane.showResult(r);
    const QImage after = pane.grab().toImage();
    const QColor onLine = paneColourAt(pane, after, 100, 100);
    QVERIFY2(onLine.red() > 200 && onLine.blue() > 150 && onLine.green() < 140, qPrintable(onLine.name()));
    const QColor onBoxEdge = paneColourAt(pane, after, 20, 45);
    QVERIFY2(onBoxEdge.red() > 200 && onBoxEdge.green() > 150 && onBoxEdge.blue() < 120, qPrintable(onBoxEdge.name()));
    QCOMPARE(paneColourAt(pane, before, 100, 100), QColor(110, 100, 90));  // nothing drawn there without Li
  }

  void comparisonFigure_hasOneTilePerEnabledDetector_plusInputAndFused_data() {
    QTest::addColumn<QStringList>("enabled");
    QTest::newRow("one") << QStringList{"edge"};
    QTest::newRow("default three") << QStringList{"colour", "edge", "temporal"};
    QTest::newRow("all five") << kDetectors;
  }
  void comparisonFigure_hasOneTilePerEnabledDetector_plusInputAndFused() {
    QFETCH(QStringList, enabled);
    const auto r = makeResult(enabled);
    const auto tiles = comparisonTiles(*r);
    const int n = enabled.size();
    QCOMPARE(static_cast<int>(tiles.size()), n + 2);
    QVERIFY(tiles.front().label.startsWith("input"));
    QVERIFY(tiles.back().label.startsWith("fused"));
    // Exported as one PNG at full resolution; its size is that of N + 2 tiles of 160x120.
    QTemporaryDir dir;
    const QString path = dir.filePath(screenshotFileName(QDateTime::currentDateTime(), "comparison"));
    QVERIFY(renderComparisonFigure(*r).save(path, "PNG"));
    const QImage png(path);
    const ComparisonLayout L = comparisonLayout(n + 2, QSize(160, 120), 160);
    QCOMPARE(png.size(), L.figure);
    QCOMPARE(L.columns * L.rows >= n + 2, true);
    QCOMPARE(L.columns * (L.rows - 1) < n + 2, true);  // no empty row
    QVERIFY(png.width() >= L.columns * 160 && png.height() >= L.rows * 120);
    // Each tile holds its own picture: the input's colour, detector k's constant evidence, the mask tint.
    QCOMPARE(png.pixelColor(L.images[0].center()), QColor(110, 100, 90));
    for (int k = 0; k < n; ++k) {
      const QColor want = evidenceColour(static_cast<double>(k + 1) / (n + 1));
      const QColor got = png.pixelColor(L.images[k + 1].center());
      QVERIFY2(std::abs(got.red() - want.red()) <= 3 && std::abs(got.green() - want.green()) <= 3 &&
                   std::abs(got.blue() - want.blue()) <= 3,
               qPrintable(QString("tile %1: %2 vs %3").arg(k + 1).arg(got.name(), want.name())));
    }
    const QColor top = png.pixelColor(L.images[n + 1].topLeft() + QPoint(80, 10));  // obstacle rows: red
    const QColor bottom = png.pixelColor(L.images[n + 1].bottomLeft() + QPoint(80, -10));  // floor: green
    QVERIFY(top.red() > top.green() && bottom.green() > bottom.red());
  }

  void comparisonFigure_noFrame_isNull_andPaneCountsTiles() {
    FrameResult empty;
    QVERIFY(renderComparisonFigure(empty).isNull());
    QVERIFY(comparisonLayout(0, QSize(160, 120), 100).images.empty());
    ComparisonPane pane;
    pane.resize(600, 400);
    pane.show();
    pane.showResult(makeResult({"colour", "edge", "temporal", "histogram"}));
    QCOMPARE(pane.tileCount(), 6);
    QVERIFY(!pane.image().isNull());
  }

  void saveWidgetPng_missingFolder_isAnError() {
    QWidget w;
    w.resize(50, 40);
    QVERIFY(!saveWidgetPng(&w, "/nonexistent-folder-xyz/a.png").isEmpty());
    QTemporaryDir dir;
    const QString p = dir.filePath("w.png");
    QVERIFY(saveWidgetPng(&w, p).isEmpty());
    QImage img(p);
    QCOMPARE(img.size(), QSize(50, 40) * kScreenshotScale);  // screenshots are written at 2x
    QVERIFY(saveWidgetPng(&w, p, 1.0).isEmpty());
    QCOMPARE(QImage(p).size(), QSize(50, 40));
  }

  // Issue 11: the status bar lists the same stages frame after frame (a stage
  // that once took >= 0.5 ms stays while it is reported), never narrows, and
  // shows a bump or stall as a badge of its own.
  void statusPanel_stableStages_andABumpBadge() {
    QStatusBar bar;
    StatusPanel panel(&bar);
    FrameResult r;
    r.timings_ms = {{"colour", 0.9}, {"edge", 0.6}, {"temporal", 0.1}, {"total", 1.7}};
    panel.showResult(r);
    QCOMPARE(panel.stageText(), QString("colour 0.9 · edge 0.6 · total 1.7 ms"));
    const int width = bar.findChild<QLabel*>("status.stages")->minimumWidth();
    r.timings_ms = {{"colour", 0.8}, {"edge", 0.3}, {"temporal", 0.1}, {"total", 1.3}};  // edge now below 0.5
    panel.showResult(r);
    QCOMPARE(panel.stageText(), QString("colour 0.8 · edge 0.3 · total 1.3 ms"));
    QVERIFY(bar.findChild<QLabel*>("status.stages")->minimumWidth() >= width);
    r.timings_ms = {{"colour", 0.8}, {"total", 0.9}};  // edge switched off: it leaves the list
    panel.showResult(r);
    QCOMPARE(panel.stageText(), QString("colour 0.8 · total 0.9 ms"));

    QLabel* badge = bar.findChild<QLabel*>("status.badge");
    QVERIFY(badge);
    QVERIFY(panel.badgeText().isEmpty());
    RobotStatus st;
    st.state = LinkState::Connected;
    st.bumped = true;
    st.stalled = true;
    panel.setLink(st);
    QCOMPARE(panel.badgeText(), QString("BUMP STALL"));
    QVERIFY(!badge->isHidden());
    QVERIFY(!bar.findChild<QLabel*>("status.link")->text().contains("BUMP"));  // not plain text after the battery
    st.bumped = st.stalled = false;
    panel.setLink(st);
    QVERIFY(panel.badgeText().isEmpty());
    QVERIFY(badge->isHidden());
  }
};

QTEST_MAIN(WidgetsTest)
#include "test_gui_widgets.moc"
