#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/eval/report.hpp"
#include "sightline/eval/report_template.hpp"

using namespace sightline;
namespace fs = std::filesystem;

TEST(ReportConfigs, eachSingleConfig_enablesExactlyItsDetector) {
  const ParamTable& t = builtinParamTable();
  const auto configs = reportConfigurations(t);
  int singles = 0;
  bool haveFused = false;
  for (const auto& c : configs) {
    if (c.name == "fused (default)") {
      haveFused = true;
      EXPECT_TRUE(c.params == ParamValues(&t));
    }
    if (!c.single) continue;
    ++singles;
    int enabled = 0;
    for (const auto& s : t.specs()) {
      const auto dot = s.key.rfind(".enabled");
      if (dot == std::string::npos || dot + 8 != s.key.size() || !t.find("fusion.w_" + s.key.substr(0, dot))) continue;
      if (c.params.getBool(s.key)) {
        ++enabled;
        EXPECT_EQ(s.key, c.name + ".enabled");
      }
    }
    EXPECT_EQ(enabled, 1) << c.name;
    EXPECT_GT(c.params.get("fusion.w_" + c.name), 0.0) << c.name;
  }
  EXPECT_GE(singles, 2);  // at least Clarke's colour and edge
  EXPECT_TRUE(haveFused);
}

TEST(ReportTable, nanPrintsDash_andRowsAppearInOrder) {
  ScoreRow a;
  a.config = "colour";
  a.summary.floorIoU = 0.91234;
  a.summary.obstacleCalledFloorRate = 0.05;
  a.summary.medianAbs_m = NAN;
  ScoreRow b = a;
  b.config = "edge";
  const std::string t = formatScoreTable({a, b}, false);
  EXPECT_NE(t.find("| colour | 0.912 | – | 5.0 %"), std::string::npos) << t;  // no counts: obstacle IoU NaN
  EXPECT_NE(t.find("–"), std::string::npos);
  EXPECT_LT(t.find("colour"), t.find("edge"));
  // Header, separator, two rows.
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 4);
}

TEST(ReportGeneration, oneScenarioOneFrame_writesMarkdownAndFigures) {
  const fs::path dir = fs::temp_directory_path() / "sightline_test_report";
  fs::remove_all(dir);
  ReportOptions opt;
  opt.outDir = dir.string();
  opt.frames = 1;
  opt.scenarios = {"arena"};
  opt.rangingDistances_m = {0.30};
  opt.rangingFrames = 1;
  opt.command = "sightline-cli report --out X --frames 1";
  int calls = 0;
  opt.progress = [&](const std::string&, int, int) { ++calls; };
  const ReportResult r = generateReport(opt);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_GT(calls, 0);
  std::ifstream in(dir / "evaluation.md");
  ASSERT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  EXPECT_NE(md.find("sightline-cli report --out X --frames 1"), std::string::npos);
  EXPECT_NE(md.find("### arena"), std::string::npos);
  EXPECT_NE(md.find("## Headline"), std::string::npos);
  EXPECT_NE(md.find("fused (default)"), std::string::npos);
  EXPECT_NE(md.find("Not evaluated in this run"), std::string::npos);  // no real data given
  EXPECT_NE(md.find("eval/ranging.png"), std::string::npos);
  EXPECT_NE(md.find("## Li et al.'s error metrics (seed 001 eqs 23, 24)"), std::string::npos);
  // The scores are in range and the figures can be read back.
  ASSERT_FALSE(r.sim.empty());
  for (const auto& row : r.sim) {
    EXPECT_GE(row.summary.floorIoU, 0.0);
    EXPECT_LE(row.summary.floorIoU, 1.0);
  }
  for (const auto& f : r.figures) EXPECT_FALSE(cv::imread(f).empty()) << f;
  EXPECT_TRUE(fs::exists(dir / "eval" / "compare_arena.jpg"));
  fs::remove_all(dir);
}

// The real data beyond the RGB-D frames: the hand-labelled corridor frame is
// scored per configuration (the bottle counted), and on the real sequence the
// two-frame configurations get pairs from the camera poses.
TEST(ReportGeneration, realData_gmrpdFrameAndNyuSequenceAreScoredPerConfiguration) {
  const char* env = std::getenv("SIGHTLINE_REAL_DATA");
  const std::string real = env ? env : SIGHTLINE_REAL_DATA_DIR;
  if (!fs::exists(fs::path(real) / "gmrpd-corridor") || !fs::exists(fs::path(real) / "nyu-raw-sequence"))
    GTEST_SKIP() << "no real data at " << real;
  const fs::path dir = fs::temp_directory_path() / "sightline_test_report_real";
  fs::remove_all(dir);
  ReportOptions opt;
  opt.outDir = dir.string();
  opt.frames = 1;
  opt.scenarios = {"arena"};
  opt.ranging = false;
  opt.realDataDir = real;
  opt.configs = {"edge", "warp_subtract", kFusedGeometryConfig};
  const ReportResult r = generateReport(opt);
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::map<std::string, int> rows;
  for (const auto& row : r.realExtra) {
    ++rows[row.dataset];
    EXPECT_GE(row.summary.floorIoU, 0.0);
    EXPECT_LE(row.summary.floorIoU, 1.0);
  }
  EXPECT_EQ(rows["gmrpd-corridor"], 3);
  EXPECT_EQ(rows["nyu-raw-sequence"], 3);
  std::ifstream in(dir / "evaluation.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  EXPECT_NE(md.find("### gmrpd-corridor"), std::string::npos);
  EXPECT_NE(md.find("### nyu-raw-sequence"), std::string::npos);
  // The warp-and-subtract detector and the verification paired frames 2-5; edge never pairs.
  EXPECT_NE(md.find("warp_subtract 4,"), std::string::npos);
  EXPECT_NE(md.find("edge 0,"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "eval" / "real_gmrpd-corridor.jpg"));
  EXPECT_TRUE(fs::exists(dir / "eval" / "real_nyu-raw-sequence.jpg"));
  fs::remove_all(dir);
}

TEST(ReportGeneration, unknownScenario_isAnErrorNamingIt) {
  const fs::path dir = fs::temp_directory_path() / "sightline_test_report_bad";
  ReportOptions opt;
  opt.outDir = dir.string();
  opt.frames = 1;
  opt.scenarios = {"no-such-scenario"};
  opt.ranging = false;
  const ReportResult r = generateReport(opt);
  EXPECT_NE(r.error.find("no-such-scenario"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ReportConfigs, rangingMethods_areClarkesTwoTheFusionAndTheLabel) {
  const ParamTable& t = builtinParamTable();
  const auto methods = rangingMethods(reportConfigurations(t), ParamValues(&t));
  std::vector<std::string> names;
  for (const auto& m : methods) names.push_back(m.name);
  EXPECT_EQ(names, (std::vector<std::string>{"colour", "edge", kFusedDefaultConfig, kGroundTruthRangingMethod}));
  EXPECT_TRUE(methods.back().groundTruth);
  EXPECT_FALSE(methods.front().groundTruth);
}

TEST(ReportTemplate, fillReplacesKeys_andAMissingKeyIsAnErrorNamingIt) {
  EXPECT_EQ(fillTemplate("a {{x}} b {{y}}{{x}}", {{"x", "1"}, {"y", "{{x}}"}}), "a 1 b {{x}}1");
  try {
    fillTemplate("see {{nope}}", {});
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
  }
  EXPECT_THROW(reportPiece("no-such-piece"), std::out_of_range);
}

// The embedded template holds the report's fixed text: every piece the code
// fills exists, and the notes of the built-in hard cases and detectors are there.
TEST(ReportTemplate, embeddedPiecesExist_andEndInANewline) {
  const auto names = reportPieceNames();
  for (const char* n : {"header", "configuration", "headline", "headline_sim_data", "headline_real_data",
                        "headline_ranging", "headline_pooling", "failures", "scenario", "scenario_why",
                        "scenario_figure", "real_missing", "real", "real_frame", "real_figure", "ranging",
                        "ranging_figure", "ranging_details", "warnings", "footer", "real_gmrpd", "real_sequence",
                        "real_extra_figure"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& n : names) {
    const std::string p = reportPiece(n);
    ASSERT_FALSE(p.empty()) << n;
    EXPECT_EQ(p.back(), '\n') << n;
    EXPECT_EQ(p.find("@@"), std::string::npos) << n;
  }
  for (const char* s : {"shadows", "camouflage", "carpet", "wall-close"})
    EXPECT_FALSE(reportNote(std::string("hard_case.") + s).empty()) << s;
  for (const auto& c : reportConfigurations(builtinParamTable()))
    if (c.single) {
      EXPECT_FALSE(reportNote("detector." + c.name).empty()) << c.name;
    }
  EXPECT_NE(reportPiece("header").find("## How it is measured"), std::string::npos);
}

// --set changes every configuration: the wall-close scene without the
// safe-region check loses its floor, and a bad assignment is refused by name.
TEST(ReportGeneration, setAssignments_applyToEveryConfiguration_andABadOneIsRefused) {
  const fs::path dir = fs::temp_directory_path() / "sightline_test_report_set";
  ReportOptions opt;
  opt.outDir = dir.string();
  opt.frames = 2;
  opt.scenarios = {"wall-close"};
  opt.ranging = false;
  opt.configs = {kFusedDefaultConfig};
  const ReportResult checked = generateReport(opt);
  ASSERT_TRUE(checked.error.empty()) << checked.error;
  opt.sets = {"colour.region_check=0"};
  const ReportResult unchecked = generateReport(opt);
  ASSERT_TRUE(unchecked.error.empty()) << unchecked.error;
  ASSERT_EQ(checked.sim.size(), 1u);
  ASSERT_EQ(unchecked.sim.size(), 1u);
  EXPECT_GT(checked.sim[0].summary.floorIoU, 0.9);
  EXPECT_LT(unchecked.sim[0].summary.floorIoU, 0.5);
  opt.sets = {"colour.no_such_key=1"};
  EXPECT_NE(generateReport(opt).error.find("colour.no_such_key"), std::string::npos);
  fs::remove_all(dir);
}

// ---- true contacts on depth-derived labels ---------------------------------------

#include "sightline/eval/evaluation.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "../../../core/src/eval/report_steps.hpp"

TEST(ReportRealLabels, noDepthInTheBottomRows_isNoTrueContact_theObstacleAboveIs) {
  // A depth camera that misses the colour image's last 6 rows (TUM, SUN), a box
  // from row 150 to 180 in the columns 100-199, floor elsewhere.
  Mount m;
  m.height_m = 0.3;
  m.pitch_deg = 30;
  const CameraModel cam = CameraModel::withFov(320, 240, 60.0, m);
  const AnalyticGroundModel ground(cam);
  cv::Mat1b label(240, 320, uchar(0)), valid(240, 320, uchar(255));
  label.rowRange(234, 240).setTo(255);  // no depth: labelled obstacle
  valid.rowRange(234, 240).setTo(0);
  label(cv::Rect(100, 150, 100, 30)).setTo(255);
  label(cv::Rect(260, 200, 4, 10)).setTo(255);  // a black leg without depth
  valid(cv::Rect(260, 200, 4, 10)).setTo(0);
  EvalOptions opt;
  opt.contactMaxRange_m = 5.0;
  // The prediction: the box, at the ranges of its own bottom row.
  std::vector<double> pred(320, NAN);
  for (int u = 100; u < 200; ++u) pred[u] = ground.rangeAtPixel(u, 179);

  const EvalCounts raw = evaluateFrame(label, label, pred, ground, opt, valid);
  ASSERT_FALSE(raw.rangeAbs_m.empty());
  EXPECT_GT(*std::max_element(raw.rangeAbs_m.begin(), raw.rangeAbs_m.end()), 0.1);  // truth at the image bottom

  const cv::Mat1b gt = report_detail::contactLabel(label, valid);
  EXPECT_EQ(gt(237, 10), 0);
  EXPECT_EQ(gt(205, 261), 255);  // missing depth above the border stays obstacle
  const EvalCounts fixed = evaluateFrame(label, gt, pred, ground, opt, valid);
  ASSERT_EQ(fixed.rangeAbs_m.size(), 100u);
  EXPECT_LT(*std::max_element(fixed.rangeAbs_m.begin(), fixed.rangeAbs_m.end()), 0.05);
  EXPECT_EQ(fixed.floorInter, raw.floorInter);  // the pixel scores do not change
  EXPECT_EQ(fixed.obstacleCalledFloor, raw.obstacleCalledFloor);
}

// The real frames' error tile: each kind of disagreement has its own colour,
// agreement and unscored pixels do not look like either, and masks of the
// wrong size give the input alone instead of a crash.
TEST(ReportFigures, errorOverlay_colorsEachKindOfErrorAndRefusesMismatchedMasks) {
  const cv::Mat3b bgr(4, 4, cv::Vec3b(100, 100, 100));
  cv::Mat1b pred(4, 4, uchar(0)), label(4, 4, uchar(0)), unscored(4, 4, uchar(0));
  pred(0, 0) = 255;   // floor called obstacle
  label(0, 1) = 255;  // obstacle called floor
  pred(0, 2) = label(0, 2) = 255;  // agreed obstacle
  pred(0, 3) = 255;
  unscored(0, 3) = 255;  // a disagreement that is not scored
  const cv::Mat3b e = report_detail::errorOverlay(bgr, pred, label, unscored);
  ASSERT_EQ(e.size(), bgr.size());
  const cv::Vec3b fco = e(0, 0), ocf = e(0, 1), agreeObstacle = e(0, 2), grey = e(0, 3), agreeFloor = e(1, 1);
  EXPECT_NE(fco, ocf);
  EXPECT_GT(fco[0], fco[2]);  // blue
  EXPECT_GT(ocf[2], ocf[0]);  // yellow: red and green over blue
  EXPECT_GT(ocf[1], ocf[0]);
  EXPECT_EQ(agreeObstacle, agreeFloor);  // agreement is the dimmed input whichever the class
  EXPECT_LT(agreeFloor[0], 100);
  EXPECT_EQ(grey, report_detail::errorOverlay(bgr, cv::Mat1b(4, 4, uchar(0)), label, unscored)(0, 3));
  const cv::Mat3b bad = report_detail::errorOverlay(bgr, cv::Mat1b(2, 2, uchar(255)), label, cv::Mat());
  EXPECT_EQ(bad(0, 0), bgr(0, 0));
}
