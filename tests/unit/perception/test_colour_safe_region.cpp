// The colour detector's single-frame robustness (issue 8): the floor is one
// surface that reaches the safe region (colour.connected), and the model can be
// learned from the safe region's floor-like majority (colour.robust_learning).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

struct ColourCase : DetectorHarness {
  using DetectorHarness::DetectorHarness;
  Evidence detect(const cv::Mat& img) {
    ColourDetector d;  // a fresh detector: a single frame, learned from its own safe region
    return run(d, img);
  }
};

const cv::Scalar kFloor{150, 160, 170};

// A wall of the floor's own colour in the upper 100 rows, standing on a dark
// skirting board (rows 100-117) that runs across the whole view.
cv::Mat wallOnSkirting() {
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 3);
  img.rowRange(100, 118).setTo(cv::Scalar(50, 50, 55));
  return img;
}

}  // namespace

TEST(ColourConnectedFloor, floorColouredWallBeyondASkirtingBoard_isObstacle) {
  ColourCase t;
  const cv::Rect wall(0, 10, 320, 80), nearFloor(0, 140, 320, 60);
  t.p.set("colour.connected", 1);
  const Evidence on = t.detect(wallOnSkirting());
  EXPECT_GT(obstacleFraction(on.map, wall), 0.95);
  EXPECT_LT(obstacleFraction(on.map, nearFloor), 0.02);
  EXPECT_GT(on.diagnostics.at("unconnected_floor_px"), 0.9 * wall.area());
  // Clarke's colour model alone calls the wall floor: it has the floor's colour.
  t.p.set("colour.connected", 0);
  EXPECT_LT(obstacleFraction(t.detect(wallOnSkirting()).map, wall), 0.05);
}

TEST(ColourConnectedFloor, thinGroutLinesAcrossTheFloor_doNotCutTheFarFloorOff) {
  ColourCase t;
  t.p.set("colour.connected", 1);
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 4);
  for (int v = 30; v < 200; v += 40) img.rowRange(v, v + 2).setTo(cv::Scalar(60, 60, 60));  // lateral grout, 2 px
  const Evidence e = t.detect(img);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(0, 5, 320, 20)), 0.02);  // the floor beyond every grout line
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(0, 120, 320, 30)), 0.02);
}

TEST(ColourConnectedFloor, floorAroundAnObstacle_staysFloor) {
  ColourCase t;
  t.p.set("colour.connected", 1);
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 5);
  cv::rectangle(img, cv::Rect(100, 60, 120, 80), cv::Scalar(200, 40, 40), cv::FILLED);
  const Evidence e = t.detect(img);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(130, 10, 60, 40)), 0.02);  // behind the box, reached round its sides
  EXPECT_GT(obstacleFraction(e.map, cv::Rect(110, 70, 100, 60)), 0.98);
}

// The gap-closing growth of the obstacles is for the fill only: floor-coloured
// specks inside an obstacle (a door's grain, the lit spots of a box's shaded
// face) do not reach the safe region and are obstacle, while the floor along
// the obstacle's edges, reached, stays floor.
TEST(ColourConnectedFloor, floorColouredSpecksInsideAnObstacle_areObstacle_theFloorAlongItsEdgeIsNot) {
  ColourCase t;
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 7);
  const cv::Rect box(80, 40, 160, 100);
  img(box).setTo(cv::Scalar(50, 50, 55));
  const int m = 24;  // the specks' margin: wider than a narrow obstacle run (which would not cut)
  for (int v = box.y + m; v + 2 <= box.br().y - m; v += 6)
    for (int u = box.x + m; u + 2 <= box.br().x - m; u += 6) img(cv::Rect(u, v, 2, 2)).setTo(kFloor);
  const cv::Rect inside(box.x + m, box.y + m, box.width - 2 * m, box.height - 2 * m);
  t.p.set("colour.connected", 0);
  EXPECT_LT(obstacleFraction(t.detect(img).map, inside), 0.95);  // the colour alone: the specks are floor
  t.p.set("colour.connected", 1);
  const Evidence e = t.detect(img);
  EXPECT_GT(obstacleFraction(e.map, inside), 0.99);
  for (const cv::Rect& rim : {cv::Rect(box.x, box.br().y, box.width, 3), cv::Rect(box.x - 3, box.y, 3, box.height),
                              cv::Rect(box.br().x, box.y, 3, box.height), cv::Rect(box.x, box.y - 3, box.width, 3)})
    EXPECT_LT(obstacleFraction(e.map, rim), 0.02) << rim;
}

TEST(ColourRobustLearning, wallCoveringAThirdOfTheSafeRegion_doesNotShiftTheModel) {
  // A saturated wall fills the left third of the view (and of the safe band);
  // the floor is the band's majority.
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 6);
  img.colRange(0, 100).setTo(cv::Scalar(10, 250, 250));
  const cv::Rect floor(140, 20, 180, 200), wall(0, 20, 90, 200);
  ColourCase t;
  t.p.set("colour.connected", 0);
  t.p.set("colour.region", 0);  // the whole bottom band: the wall is a third of it
  t.p.set("colour.robust_learning", 1);
  const Evidence robust = t.detect(img);
  EXPECT_LT(obstacleFraction(robust.map, floor), 0.02);
  EXPECT_GT(obstacleFraction(robust.map, wall), 0.98);
  EXPECT_NEAR(robust.diagnostics.at("mean1"), kFloor[1] / 255.0, 0.02);
  // Clarke's mean over the whole band lies between wall and floor.
  t.p.set("colour.robust_learning", 0);
  t.p.set("colour.adapt_floor_only", 0);  // nor adapted toward the floor-like part in the same frame
  const Evidence plain = t.detect(img);
  EXPECT_GT(std::abs(plain.diagnostics.at("mean1") - kFloor[1] / 255.0), 0.1);
}

// ---- the illumination-tolerant model (colour.space = chroma) -------------------

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

namespace {

// The built-in "shadows" scene at its start pose: floor pixels (by the
// renderer's label) darker than 60 % of the median floor brightness are cast
// shadow, the rest of the floor is lit.
struct ShadowScene {
  sim::RenderOutput r;
  cv::Mat1b shadow, lit, colouredObstacle;
  ShadowScene() {
    const auto sc = sim::builtinScenario("shadows");
    if (!sc) throw std::runtime_error("no shadows scenario");
    sim::Renderer(sc->world, sc->camera).render(sc->start, r, 1);
    cv::Mat1b grey;
    cv::cvtColor(r.image, grey, cv::COLOR_BGR2GRAY);
    std::vector<uchar> floorGrey;
    for (int v = 0; v < grey.rows; ++v)
      for (int u = 0; u < grey.cols; ++u)
        if (r.label(v, u) == 0) floorGrey.push_back(grey(v, u));
    std::nth_element(floorGrey.begin(), floorGrey.begin() + floorGrey.size() / 2, floorGrey.end());
    const int median = floorGrey[floorGrey.size() / 2];
    shadow = (r.label == 0) & (grey < 0.6 * median);
    lit = (r.label == 0) & (grey >= 0.9 * median);
    // The saturated obstacles (the blue box, the red bin; the grey room walls have the floor's chromaticity).
    cv::Mat hsv;
    cv::cvtColor(r.image, hsv, cv::COLOR_BGR2HSV);
    cv::Mat1b saturated;
    cv::extractChannel(hsv, saturated, 1);
    colouredObstacle = (r.label != 0) & (saturated > 80);
  }
};

double shareAtLeast(const cv::Mat1f& e, const cv::Mat1b& where, float level) {
  return static_cast<double>(cv::countNonZero((e >= level) & where)) / std::max(1, cv::countNonZero(where));
}

}  // namespace

TEST(ColourChroma, renderedCastShadow_isFloor_whereRgbCallsItObstacle) {
  ShadowScene s;
  ASSERT_GT(cv::countNonZero(s.shadow), 2000);  // the scene does cast long shadows
  ASSERT_GT(cv::countNonZero(s.colouredObstacle), 2000);
  ColourCase t(sim::builtinScenario("shadows")->camera);
  t.p.set("colour.connected", 0);
  t.p.values.setFromString("colour.space", "rgb");
  t.p.set("colour.shadow_test", 0);
  const Evidence rgb = t.detect(s.r.image);
  EXPECT_GT(shareAtLeast(rgb.map, s.shadow, 0.5f), 0.9);  // Clarke fig. 9.5a: the shadow is obstacle
  // RGB with the shadow test (the default): the shadow is floor, the coloured obstacles are not.
  t.p.set("colour.shadow_test", 1);
  const Evidence tested = t.detect(s.r.image);
  // (What stays obstacle is mostly the thin shadows that join the room's grey
  // walls, which rise to the horizon, and their sharp ends at the boxes.)
  EXPECT_LT(shareAtLeast(tested.map, s.shadow, 0.5f), 0.5);
  EXPECT_LT(shareAtLeast(tested.map, s.lit, 0.5f), 0.02);
  EXPECT_GT(shareAtLeast(tested.map, s.colouredObstacle, 0.5f), 0.9);
  t.p.set("colour.shadow_test", 0);
  t.p.values.setFromString("colour.space", "chroma");
  t.p.set("colour.shadow_evidence", 0.0);  // chromaticity alone
  const Evidence chroma = t.detect(s.r.image);
  EXPECT_LT(shareAtLeast(chroma.map, s.shadow, 0.5f), 0.05);
  EXPECT_LT(shareAtLeast(chroma.map, s.lit, 0.5f), 0.02);
  EXPECT_GT(shareAtLeast(chroma.map, s.colouredObstacle, 0.5f), 0.9);  // coloured obstacles stay obstacle
  // With the default cap, the shadow gets the cap: the fusion's other detectors
  // decide. Where a shadow joins the room's grey walls (the floor's
  // chromaticity, darker) the run reaches the horizon and is taken as upright,
  // and where a shadow ends in a sharp edge it is taken for a low face
  // (promoteUprightShadows): about a sixth of the shadow here.
  t.p.set("colour.shadow_evidence", 0.5);
  const Evidence capped = t.detect(s.r.image);
  EXPECT_GT(shareAtLeast(capped.map, s.shadow, 0.45f), 0.9);
  EXPECT_LT(shareAtLeast(capped.map, s.shadow, 0.55f), 0.2);
}

TEST(ColourChroma, darkObstacleBeyondTheShadowRange_isObstacle_andGreyOnGreyIsNot) {
  // A grey floor, a black block (5 % of the floor's brightness) and a grey
  // block at half the floor's brightness: chromaticity cannot tell the second
  // from a shadow (the documented blind spot), the brightness term catches the first.
  cv::Mat img = floorImage(320, 240, {150, 150, 150}, 2.0, 9);
  cv::rectangle(img, cv::Rect(40, 60, 80, 80), cv::Scalar(8, 8, 8), cv::FILLED);
  cv::rectangle(img, cv::Rect(200, 60, 80, 80), cv::Scalar(75, 75, 75), cv::FILLED);
  ColourCase t;
  t.p.set("colour.connected", 0);
  t.p.values.setFromString("colour.space", "chroma");
  t.p.set("colour.shadow_evidence", 0.0);
  const Evidence e = t.detect(img);
  EXPECT_GT(obstacleFraction(e.map, cv::Rect(45, 65, 70, 70)), 0.98);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(205, 65, 70, 70)), 0.02);
  t.p.set("colour.shadow_evidence", 0.5);
  const Evidence capped = t.detect(img);
  EXPECT_NEAR(cv::mean(capped.map(cv::Rect(205, 65, 70, 70)))[0], 0.5, 0.02);
}
