// A detector registered at run time, with no other edit, runs in the
// segmenter and appears in the segmentation pane's selector and in the method
// comparison figure (issue 7: "a new detector = one file + one registration line").
#include <QtTest>

#include "sightline/eval/report.hpp"
#include "sightline/perception/detector_registry.hpp"
#include "sightline/perception/segmenter.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/widgets/comparison_figure.hpp"
#include "sightline/widgets/segmentation_pane.hpp"

using namespace sightline;
using namespace sightline::gui;

namespace {

// Obstacle evidence 1 in the top quarter of the image, 0 elsewhere, and one box.
class TopBandDetector final : public Detector {
 public:
  std::string name() const override { return "top_band"; }
  void detect(const DetectorInput& in, Evidence& out) override {
    out.map.create(in.gray->size());
    out.map.setTo(0);
    out.map.rowRange(0, in.gray->rows / 4).setTo(1.0f);
    out.boxes.push_back({cv::Rect(10, 10, 20, 30), {20, 39}, false, {}});
    out.diagnostics["calls"] = ++calls_;
  }

 private:
  int calls_ = 0;
};

DetectorInfo topBandInfo() {
  DetectorInfo d;
  d.name = "top_band";
  d.label = "Top band (test)";
  d.seed = "test only";
  d.params = [] {
    return std::vector<ParamSpec>{{"top_band.enabled", "Top band", "", ParamType::Bool, 1, 0, 1, 1, "test", "Top band"}};
  };
  d.defaultWeight = 0.25;
  d.make = [] { return std::make_unique<TopBandDetector>(); };
  return d;
}

CameraModel smallCamera() {
  Mount m;
  m.height_m = 0.15;
  m.pitch_deg = 20;
  return CameraModel::withFov(160, 120, 60, m);
}

}  // namespace

class DetectorRegistryTest : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase() { registerDetector(topBandInfo()); }
  void cleanupTestCase() { QVERIFY(unregisterDetector("top_band")); }

  void registered_isListedOnceWithItsKeys() {
    QVERIFY(findDetector("top_band"));
    QCOMPARE(QString::fromStdString(findDetector("top_band")->weightKey()), QString("fusion.w_top_band"));
    QVERIFY_EXCEPTION_THROWN(registerDetector(topBandInfo()), std::invalid_argument);  // name taken
    const ParamTable t(perceptionParams());
    QVERIFY(t.find("top_band.enabled"));
    QVERIFY(t.find("fusion.w_top_band"));
    QCOMPARE(t.find("fusion.w_top_band")->def, 0.25);
  }

  void registered_isAReportConfiguration() {
    // The report evaluates each table detector alone and the fused default.
    const ParamTable table(perceptionParams());
    const auto configs = reportConfigurations(table);
    const auto alone = std::find_if(configs.begin(), configs.end(),
                                    [](const DetectorConfig& c) { return c.name == "top_band" && c.single; });
    QVERIFY(alone != configs.end());
    QVERIFY(alone->params.getBool("top_band.enabled"));
    QVERIFY(!alone->params.getBool("colour.enabled"));
    QCOMPARE(alone->params.get("fusion.w_top_band"), 1.0);
    // In every other single-detector configuration it is off.
    for (const auto& c : configs)
      if (c.single && c.name != "top_band") QVERIFY(!c.params.getBool("top_band.enabled"));
  }

  void registered_runsInSegmenter_andShowsInSelectorAndComparison() {
    const ParamTable table(perceptionParams());
    ParamValues params(&table);
    const AnalyticGroundModel ground(smallCamera());
    ObstacleSegmenter seg;
    const std::vector<std::string> names = seg.detectorNames();
    QCOMPARE(std::count(names.begin(), names.end(), "top_band"), std::ptrdiff_t(1));
    auto r = std::make_shared<FrameResult>();
    r->params = params;
    r->frame.image = cv::Mat3b(120, 160, cv::Vec3b(90, 100, 110));
    seg.process(r->frame, ground, params, r->seg);
    const Evidence* found = nullptr;
    for (const auto& [name, ev] : r->seg.evidence)
      if (name == "top_band") found = &ev;
    QVERIFY(found);
    QCOMPARE(found->map(5, 80), 1.0f);
    QCOMPARE(found->map(100, 80), 0.0f);
    QCOMPARE(r->seg.boxes.size(), size_t(1));  // its overlay reaches the result, with a floor point
    QVERIFY(r->seg.boxes[0].onFloor == ground.seesFloor(20, 39));

    SegmentationPane pane;
    pane.resize(400, 320);
    pane.showResult(r);
    QVERIFY(pane.viewIds().contains("top_band"));
    QVERIFY(pane.viewLabel("top_band").contains("Top band (test)"));
    QVERIFY(!pane.viewLabel("top_band").contains("off"));
    QVERIFY(pane.setView("top_band"));
    QVERIFY(!pane.showingDisabledNotice());
    QVERIFY(!pane.image().isNull());

    const auto tiles = comparisonTiles(*r);
    const bool inFigure = std::any_of(tiles.begin(), tiles.end(), [](const ComparisonTile& t) {
      return t.label.startsWith("Top band (test)") && t.label.contains("w 0.25");
    });
    QVERIFY(inFigure);

    // Turned off: gone from the segmenter's output, said to be off in the selector.
    QCOMPARE(params.set("top_band.enabled", 0), std::string());
    auto off = std::make_shared<FrameResult>();
    off->params = params;
    off->frame = r->frame;
    seg.process(off->frame, ground, params, off->seg);
    for (const auto& [name, ev] : off->seg.evidence) QVERIFY(name != "top_band");
    pane.showResult(off);
    QVERIFY(pane.viewLabel("top_band").contains("off"));
    QVERIFY(pane.showingDisabledNotice());
  }
};

QTEST_MAIN(DetectorRegistryTest)
#include "test_gui_detector_registry.moc"
