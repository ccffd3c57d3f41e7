// The check of the colour detector's safe region (issue 8): a wall or box that
// fills the bottom band is reported as an obstacle ahead instead of being
// learned as floor; grout lines are not taken for its top edge.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../../core/src/perception/safe_region_check.hpp"
#include "scene.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

detail::SafeRegionLine find(const cv::Mat1b& g, int top, int bottom) {
  std::vector<int> sums;
  cv::Mat1b half, tmp;
  const int row0 = detail::ridgeFreeHalf(g, {}, half, tmp);
  detail::SafeRegionCheckOptions o;
  o.searchTop = top;
  o.searchBottom = bottom;
  return detail::findSafeRegionLine(half, row0, {}, o, sums);
}

// A light floor with dark grout lines `groutPx` thick every 30 rows.
cv::Mat1b groutFloor(int groutPx) {
  cv::Mat img = floorImage(320, 240, {180, 180, 180}, 2.0, 11);
  for (int v = 20; v + groutPx <= 240; v += 30) img.rowRange(v, v + groutPx).setTo(cv::Scalar(70, 70, 70));
  cv::Mat1b g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  return g;
}

// Rows from the line v = a + b u down, over the columns [u0, u1), set to `grey`.
void fillBelow(cv::Mat1b& g, double a, double b, int u0, int u1, uchar grey) {
  for (int u = u0; u < u1; ++u)
    for (int v = std::max(0, static_cast<int>(a + b * u)); v < g.rows; ++v) g(v, u) = grey;
}

double fractionAtLeast(const cv::Mat1f& e, const cv::Mat1b& where, float level) {
  return static_cast<double>(cv::countNonZero((e >= level) & where)) / std::max(1, cv::countNonZero(where));
}

struct Rendered {
  sim::Scenario sc;
  sim::RenderOutput r;
  // At the start pose, or `forward_m` ahead of it turned by `turn_rad`.
  explicit Rendered(const std::string& name, double forward_m = 0, double turn_rad = 0)
      : sc(*sim::builtinScenario(name)) {
    Pose2D p = sc.start;
    p.x_m += forward_m * std::cos(p.theta_rad);
    p.y_m += forward_m * std::sin(p.theta_rad);
    p.theta_rad += turn_rad;
    sim::Renderer(sc.world, sc.camera).render(p, r, 1);
  }
};

}  // namespace

TEST(SafeRegionLine, tiltedStepAcrossTheView_isFound) {
  cv::Mat1b g = groutFloor(5);
  fillBelow(g, 170, 0.1, 0, 320, 80);  // the top of a box close in front, seen a little askew
  const auto line = find(g, 100, 238);
  ASSERT_TRUE(line.found) << line.coverage;
  EXPECT_GT(line.coverage, 0.9);
  EXPECT_NEAR(line.rowAt(0), 170, 4);  // within the four rows averaged on each side
  EXPECT_NEAR(line.rowAt(319), 202, 4);
}

TEST(SafeRegionLine, groutLinesUpToTwelveRowsThick_areRidgesNotSteps) {
  for (int px : {2, 5, 8, 12}) EXPECT_FALSE(find(groutFloor(px), 60, 238).found) << px << " px grout";
}

TEST(SafeRegionLine, stepAcrossHalfTheWidth_isAnObstacleNotABlockedBand) {
  cv::Mat1b g = groutFloor(3);
  fillBelow(g, 180, 0.0, 0, 160, 80);
  EXPECT_FALSE(find(g, 100, 238).found);
  fillBelow(g, 180, 0.0, 160, 260, 80);  // now 81 % of the width
  EXPECT_TRUE(find(g, 100, 238).found);
}

TEST(SafeRegionLine, weakStep_isBelowTheThreshold) {
  cv::Mat1b g = groutFloor(3);
  fillBelow(g, 180, 0.0, 0, 320, 168);  // 12 grey levels darker than the floor
  EXPECT_FALSE(find(g, 100, 238).found);
}

TEST(SafeRegionCheck, boxFillingTheBand_isObstacle_andTheFloorBeyondIsLearned) {
  Rendered s("wall-close");
  const cv::Mat1b obstacle = s.r.label != 0, floor = s.r.label == 0;
  const int H = s.r.image.rows;
  // The scene's premise: an object fills the whole bottom band.
  ASSERT_GT(cv::countNonZero(obstacle.rowRange(H - 60, H)), 0.95 * 60 * s.r.image.cols);
  DetectorHarness h(s.sc.camera);
  ColourDetector d;
  const Evidence on = h.run(d, s.r.image);
  EXPECT_EQ(on.diagnostics.at("region_blocked"), 1);
  const cv::Mat1b nearObstacle = obstacle & h.floorVisible;
  cv::Mat1b band = cv::Mat1b::zeros(obstacle.size());
  band.rowRange(H - 60, H).setTo(255);
  EXPECT_GT(fractionAtLeast(on.map, nearObstacle & band, 0.5f), 0.99);
  EXPECT_LT(fractionAtLeast(on.map, floor & h.floorVisible, 0.5f), 0.1);

  // Without the check the object is learned as floor and the real floor is obstacle.
  h.p.set("colour.region_check", 0);
  ColourDetector plain;
  const Evidence off = h.run(plain, s.r.image);
  EXPECT_LT(fractionAtLeast(off.map, nearObstacle & band, 0.5f), 0.05);
  EXPECT_GT(fractionAtLeast(off.map, floor & h.floorVisible, 0.5f), 0.5);
}

TEST(SafeRegionCheck, tiledCorridorAndCarpet_areNotBlocked) {
  for (const char* name : {"corridor", "carpet", "office", "shadows"}) {
    Rendered s(name);
    DetectorHarness h(s.sc.camera);
    ColourDetector d;
    EXPECT_EQ(h.run(d, s.r.image).diagnostics.at("region_blocked"), 0) << name;
  }
}

TEST(SafeRegionCheck, floorBandBeforeAnUprightWall_isFloor_andTheWallObstacle) {
  // A lit floor band, and right beyond it a darker wall that rises above the
  // horizon: the step is found, but the surface beyond it is upright, so the
  // band is floor as Clarke learns it and the wall is the obstacle close ahead
  // (a robot turning beside walls must not see an obstacle in its own band).
  DetectorHarness h(sim::builtinScenario("corridor")->camera);
  const int H = h.ground.height(), W = h.ground.width();
  const int horizon = *std::max_element(h.ground.horizonRow().begin(), h.ground.horizonRow().end());
  ASSERT_GT(horizon, 12);  // the test camera sees its horizon
  const int bandTop = H - H * 15 / 100;
  cv::Mat img = floorImage(W, H, {90, 100, 110}, 2.0, 12);
  img.rowRange(bandTop, H).setTo(cv::Scalar(170, 175, 180));
  ColourDetector d;
  const Evidence e = h.run(d, img);
  EXPECT_EQ(e.diagnostics.at("region_blocked"), 0);
  EXPECT_EQ(e.diagnostics.at("model_valid"), 1);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(0, bandTop + 6, W, H - bandTop - 6)), 0.01);
  EXPECT_GT(obstacleFraction(e.map, cv::Rect(0, horizon + 2, W, bandTop - horizon - 8)), 0.99);
}

TEST(ColourAutoThreshold, stronglyTexturedFloor_staysFloor_andASaturatedBoxStaysObstacle) {
  // A real floor's stains and grain: noise of 20 grey levels, far beyond the
  // fixed threshold's ~0.1 per component.
  cv::Mat img = floorImage(320, 240, {120, 125, 130}, 20.0, 13);
  cv::rectangle(img, cv::Rect(120, 60, 80, 60), cv::Scalar(30, 40, 210), cv::FILLED);
  const cv::Rect farFloor(0, 20, 100, 100), box(125, 65, 70, 50);
  DetectorHarness h;
  h.p.set("colour.connected", 0);
  h.p.set("colour.spread_factor", 0);  // the fixed threshold alone
  ColourDetector fixed;
  const Evidence e0 = h.run(fixed, img);
  EXPECT_GT(obstacleFraction(e0.map, farFloor), 0.05);  // the grain alone breaks the fixed threshold
  h.p.set("colour.auto_quantile", 0.99);  // 1 % of the safe region above the threshold
  ColourDetector adaptive;
  const Evidence e1 = h.run(adaptive, img);
  EXPECT_LT(obstacleFraction(e1.map, farFloor), 0.02);
  EXPECT_GT(obstacleFraction(e1.map, box), 0.98);
  EXPECT_GT(e1.diagnostics.at("threshold"), 0.03);
  EXPECT_LE(e1.diagnostics.at("threshold"), 0.12);
}

// ---- wall bases from line structure (colour.wall_lines) ------------------------

#include "../../../core/src/perception/wall_base_lines.hpp"

namespace {

std::vector<detail::WallBase> bases(const cv::Mat1b& g, const std::vector<int>& horizon) {
  cv::Mat1b half, tmp;
  std::vector<int> sums;
  const int top = detail::ridgeFreeHalf(g, horizon, half, tmp);
  return detail::findWallBases(half, top, horizon, g.cols, detail::WallBaseOptions{}, sums);
}

// A floor (grey 120) with 3-px grout lines across it and, on the left, a wall
// of nearly the floor's brightness (112) standing on the line from (0, 200) to
// (200, 100) and rising above the horizon (row 40) to the top of the image.
cv::Mat1b leftWallScene(uchar wallGrey) {
  cv::Mat img = floorImage(320, 240, {120, 120, 120}, 1.5, 21);
  for (int v = 60; v < 240; v += 35) img.rowRange(v, v + 3).setTo(cv::Scalar(70, 70, 70));
  for (int u = 0; u < 200; ++u)
    for (int v = 0; v < 200 - u / 2; ++v) img.at<cv::Vec3b>(v, u) = cv::Vec3b(wallGrey, wallGrey, wallGrey);
  cv::Mat1b g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  return g;
}

}  // namespace

TEST(WallBases, floorColouredWallsBase_isFoundAlongItsLength) {
  const std::vector<int> horizon(320, 40);
  const auto b = bases(leftWallScene(112), horizon);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_LT(b[0].step, 0);  // the wall is darker than the floor below it
  EXPECT_LT(b[0].a.x, 30);
  EXPECT_GT(b[0].b.x, 170);
  EXPECT_NEAR(b[0].a.y, 200 - b[0].a.x / 2.0, 4);
  EXPECT_NEAR(b[0].b.y, 200 - b[0].b.x / 2.0, 4);
  // No step (the wall exactly the floor's grey): nothing to find.
  EXPECT_TRUE(bases(leftWallScene(120), horizon).empty());
  // A camera looking steeply down (its horizon above the image) cannot tell a
  // wall from more floor: no base is claimed.
  EXPECT_TRUE(bases(leftWallScene(112), std::vector<int>(320, -50)).empty());
}

TEST(WallBases, seamBetweenTilesOfTwoShades_withTheFarWallAboveIt_isNotAWallBase) {
  // Lighter tiles below row 150 than above; the far wall's base at row 70.
  cv::Mat img = floorImage(320, 240, {120, 120, 120}, 1.5, 22);
  img.rowRange(150, 240).setTo(cv::Scalar(135, 135, 135));
  img.rowRange(40, 70).setTo(cv::Scalar(60, 60, 60));
  cv::Mat1b g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  for (const auto& b : bases(g, std::vector<int>(320, 40))) EXPECT_LT(std::max(b.a.y, b.b.y), 80) << b.a << b.b;
}

TEST(WallBases, dimCorridorsGreyWalls_becomeObstacle) {
  // Three views down the dim corridor, as `render --scenario dim` drives it
  // (frames 7, 10 and 15): wall pixels called floor, summed.
  // The wall lines alone (the shadow test off), then with the shadow test as well
  // (the default): it must not give back what the wall lines found.
  double missedOff = 0, missedOn = 0, missedDefault = 0, floorHit = 0;
  int found = 0;
  for (const auto& [fwd, turn] : {std::pair{0.094, 0.034}, std::pair{0.139, 0.068}, std::pair{0.21, 0.15}}) {
    Rendered s("dim", fwd, turn);
    DetectorHarness h(s.sc.camera);
    const cv::Mat1b wall = (s.r.label != 0) & h.floorVisible;
    ColourDetector byDefault;
    missedDefault += 1.0 - fractionAtLeast(h.run(byDefault, s.r.image).map, wall, 0.5f);
    h.p.set("colour.shadow_test", 0);
    h.p.set("colour.wall_lines", 0);
    ColourDetector off;
    missedOff += 1.0 - fractionAtLeast(h.run(off, s.r.image).map, wall, 0.5f);
    h.p.set("colour.wall_lines", 1);
    ColourDetector on;
    const Evidence e = h.run(on, s.r.image);
    missedOn += 1.0 - fractionAtLeast(e.map, wall, 0.5f);
    found += e.diagnostics.at("wall_bases") > 0;
    floorHit = std::max(floorHit, fractionAtLeast(e.map, (s.r.label == 0) & h.floorVisible, 0.5f));
  }
  EXPECT_GE(found, 2);
  EXPECT_LT(missedOn, 0.6 * missedOff) << "wall called floor, wall lines on " << missedOn << " off " << missedOff;
  EXPECT_LT(missedDefault, missedOn + 0.01) << "with the shadow test " << missedDefault << ", without " << missedOn;
  EXPECT_LT(floorHit, 0.03);
}

TEST(ColourChroma, floorColouredFaceRisingAboveTheHorizon_isObstacle_aShadowOnTheFloorIsNot) {
  // Grey floor; a grey face at half the floor's brightness from row 170 up to
  // the top of the image (above the horizon); a soft-edged patch of the same
  // darkness lying on the floor (rows 150-200), bounded above by lit floor; and
  // a low face of that darkness with a sharp top.
  DetectorHarness h(sim::builtinScenario("corridor")->camera);
  const int W = h.ground.width(), H = h.ground.height();
  const int horizon = *std::max_element(h.ground.horizonRow().begin(), h.ground.horizonRow().end());
  ASSERT_GT(horizon, 10);
  ASSERT_LT(horizon, 140);
  cv::Mat img = floorImage(W, H, {150, 150, 150}, 2.0, 31);
  img(cv::Rect(40, 0, 100, 170)).setTo(cv::Scalar(75, 75, 75));
  // The shadow's edges are soft (a penumbra); a low box of the same darkness has a sharp top.
  cv::Mat1f shade(H, W, 1.0f);
  shade(cv::Rect(400, 150, 120, 50)).setTo(0.5f);
  cv::GaussianBlur(shade, shade, {0, 0}, 4.0);
  for (int v = 0; v < H; ++v)
    for (int u = 300; u < W; ++u) img.at<cv::Vec3b>(v, u) *= shade(v, u);
  img(cv::Rect(200, 180, 60, 40)).setTo(cv::Scalar(75, 75, 75));
  h.p.set("colour.connected", 0);
  h.p.set("colour.wall_lines", 0);
  h.p.values.setFromString("colour.space", "chroma");
  ColourDetector d;
  const Evidence e = h.run(d, img);
  EXPECT_GT(obstacleFraction(e.map, cv::Rect(45, horizon + 2, 90, 160 - horizon)), 0.98);
  EXPECT_NEAR(cv::mean(e.map(cv::Rect(410, 160, 100, 30)))[0], 0.5, 0.02);  // the shadow keeps the cap
  EXPECT_GT(obstacleFraction(e.map, cv::Rect(205, 182, 50, 36)), 0.98);   // the low box's face does not
  EXPECT_GT(e.diagnostics.at("upright_shadow_px"), 0.9 * 100 * (170 - horizon));
}

TEST(SafeRegionCheck, oddImageSizesAndASteepOrShallowCamera_runWithinBounds) {
  // The half images round odd sizes up; every mark must stay inside the frame.
  for (const auto& [w, h, pitch] : {std::tuple{321, 241, 10.0}, std::tuple{641, 479, 25.0}, std::tuple{97, 63, 60.0}}) {
    DetectorHarness t(testCamera(w, h, pitch));
    cv::Mat img = floorImage(w, h, {150, 150, 150}, 2.0, 41);
    img(cv::Rect(0, 0, w / 3, h * 2 / 3)).setTo(cv::Scalar(120, 120, 120));  // a wall on the left
    img.rowRange(h * 4 / 5, h).setTo(cv::Scalar(60, 60, 60));                 // and something in the band
    t.p.values.setFromString("colour.space", "chroma");
    ColourDetector d;
    const Evidence e = t.run(d, img);
    ASSERT_EQ(e.map.size(), img.size());
    double lo, hi;
    cv::minMaxLoc(e.map, &lo, &hi);
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 1.0);
  }
}

TEST(SafeRegionCheck, aSeamBetweenTileShadesInTheBand_isNotABlockOnceTheFloorIsKnown) {
  // Rows of lighter and darker tiles meet in a straight step across the band.
  // A robot that has learned this floor sees its band still matching the model:
  // no block (a turning robot would otherwise stop at every seam). On the very
  // first frame nothing is known yet and the step is taken for a block.
  DetectorHarness h(sim::builtinScenario("corridor")->camera);
  const int W = h.ground.width(), H = h.ground.height();
  const int horizon = *std::max_element(h.ground.horizonRow().begin(), h.ground.horizonRow().end());
  cv::Mat plain = floorImage(W, H, {150, 150, 150}, 2.0, 51);
  plain.rowRange(0, horizon + 4).setTo(cv::Scalar(60, 70, 80));  // the far wall
  cv::Mat seam = plain.clone();
  seam.rowRange(H * 9 / 10, H) += cv::Scalar(22, 22, 22);  // a lighter tile row at the bottom
  ColourDetector known;
  h.run(known, plain);
  const Evidence e = h.run(known, seam);
  EXPECT_EQ(e.diagnostics.at("region_blocked"), 0);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(0, H * 9 / 10 + 4, W, H / 10 - 4)), 0.02);
  ColourDetector fresh;
  EXPECT_EQ(h.run(fresh, seam).diagnostics.at("region_blocked"), 1);
}
