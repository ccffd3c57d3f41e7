// The colour detector's shadow test (colour.shadow_test, issue 8): the floor
// darkened by a factor of the light is floor; another chromaticity at the
// same darkness, a smooth floor-hued object on a textured floor, a black
// object and an upright floor-coloured face stay obstacle.
#include <gtest/gtest.h>

#include "../../../core/src/perception/colour_shadow.hpp"
#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {
const cv::Rect kPatch(60, 100, 140, 70);  // on the floor, clear of the safe region (rows 204..239)
const cv::Rect kPatchCore(70, 110, 120, 50);

// The image times a per-pixel factor of the light (B, G, R), with soft edges
// (a penumbra about 10 pixels wide) when `blurSigma` > 0.
cv::Mat shade(const cv::Mat& img, const cv::Rect& r, cv::Vec3f k, double blurSigma = 4.0) {
  cv::Mat3f f(img.size(), cv::Vec3f(1, 1, 1));
  f(r).setTo(cv::Scalar(k[0], k[1], k[2]));
  if (blurSigma > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), blurSigma);
  cv::Mat3f x;
  img.convertTo(x, CV_32FC3);
  cv::multiply(x, f, x);
  cv::Mat out;
  x.convertTo(out, CV_8UC3);
  return out;
}

Evidence runColour(DetectorHarness& h, const cv::Mat& img) {
  ColourDetector d;
  return h.run(d, img);
}
}  // namespace

TEST(ColourShadow, shadowColour_acceptsTheFloorScaled_andRejectsOtherShares) {
  const cv::Vec3f floor(0.43f, 0.47f, 0.51f);  // B G R
  detail::ShadowRule rule;
  rule.blue = 0.03f;  // shade under a blue sky
  EXPECT_TRUE(detail::shadowColour(floor * 0.5f, floor, 0, rule));
  EXPECT_TRUE(detail::shadowColour(floor * 0.31f, floor, 0, rule));
  EXPECT_FALSE(detail::shadowColour(floor * 0.2f, floor, 0, rule));   // darker than the darkest shadow
  EXPECT_FALSE(detail::shadowColour(floor * 1.2f, floor, 0, rule));   // brighter: not a shadow
  // Bluish shade: blue drops to 0.6, red to 0.45 — within the blue allowance.
  EXPECT_TRUE(detail::shadowColour(cv::Vec3f(floor[0] * 0.6f, floor[1] * 0.5f, floor[2] * 0.45f), floor, 0, rule));
  rule.blue = 0;
  EXPECT_FALSE(detail::shadowColour(cv::Vec3f(floor[0] * 0.6f, floor[1] * 0.5f, floor[2] * 0.45f), floor, 0, rule));
  // Reddish at the same brightness: another material.
  EXPECT_FALSE(detail::shadowColour(cv::Vec3f(0.17f, 0.22f, 0.33f), floor, 0, rule));
  // Bad input: black floor or pixel.
  EXPECT_FALSE(detail::shadowColour(cv::Vec3f(0, 0, 0), floor, 0, rule));
  EXPECT_FALSE(detail::shadowColour(floor * 0.5f, cv::Vec3f(0, 0, 0), 0, rule));
}

TEST(ColourShadow, castShadowOnThePlainFloor_isFloor_whereClarkesRgbModelCallsItObstacle) {
  const cv::Mat img = shade(floorImage(320, 240, {110, 120, 130}, 2.0, 31), kPatch, {0.5f, 0.5f, 0.5f});
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  const Evidence on = runColour(h, img);
  EXPECT_LT(obstacleFraction(on.map, kPatch), 0.03);
  EXPECT_GT(on.diagnostics.at("shadow_px"), 0.9 * kPatchCore.area());
  h.p.set("colour.shadow_test", 0);
  const Evidence off = runColour(h, img);
  EXPECT_GT(obstacleFraction(off.map, kPatchCore), 0.98);
}

TEST(ColourShadow, otherChromaticityAtTheSameDarkness_staysObstacle) {
  cv::Mat img = floorImage(320, 240, {110, 120, 130}, 2.0, 32);
  // Brightness 60 like the floor at half light (55, 60, 65), but brownish.
  img(kPatch).setTo(cv::Scalar(40, 60, 80));
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  const Evidence e = runColour(h, img);
  EXPECT_GT(obstacleFraction(e.map, kPatch), 0.98);
}

TEST(ColourShadow, smoothFloorHuedBoxOnATexturedFloor_staysObstacle_whileTheTexturedShadowIsFloor) {
  // A grainy floor (a real floor's texture); the shadow keeps the grain,
  // scaled; a box of the floor's hue at the same darkness is smooth.
  const cv::Mat floor = floorImage(320, 240, {110, 120, 130}, 14.0, 33);
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  const Evidence shadow = runColour(h, shade(floor, kPatch, {0.5f, 0.5f, 0.5f}));
  EXPECT_LT(obstacleFraction(shadow.map, kPatchCore), 0.05);
  cv::Mat boxed = floor.clone();
  boxed(kPatch).setTo(cv::Scalar(55, 60, 65));
  const Evidence box = runColour(h, boxed);
  EXPECT_GT(obstacleFraction(box.map, kPatchCore), 0.95);
  // Its outline is sharp too; with neither check the box is taken for a shadow.
  h.p.set("colour.shadow_sharpness", 1.0);
  EXPECT_GT(obstacleFraction(runColour(h, boxed).map, kPatchCore), 0.95);  // the texture check alone
  h.p.set("colour.shadow_texture", 0);
  const Evidence noTexture = runColour(h, boxed);
  EXPECT_LT(obstacleFraction(noTexture.map, kPatchCore), 0.05);
}

TEST(ColourShadow, blackObject_staysObstacle) {
  const cv::Mat img = shade(floorImage(320, 240, {110, 120, 130}, 2.0, 34), kPatch, {0.15f, 0.15f, 0.15f}, 0);
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  const Evidence e = runColour(h, img);
  EXPECT_GT(obstacleFraction(e.map, kPatchCore), 0.98);
}

TEST(ColourShadow, floorColouredFaceRisingToTheHorizon_staysObstacle_whileALowShadowIsFloor) {
  // A camera pitched 10 degrees down: the horizon crosses the image (row ~70).
  DetectorHarness h(testCamera(320, 240, 10.0));
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  int top = 240;
  for (int u = 0; u < 320; ++u) top = std::min(top, h.ground.horizonRow()[static_cast<size_t>(u)]);
  ASSERT_GT(top, 10);
  ASSERT_LT(top, 150);
  // The face: the floor colour at 60 % from above the horizon down to row 170.
  const cv::Rect face(40, top - 10, 90, 170 - (top - 10));
  const cv::Rect low(200, 140, 80, 40);  // a shadow on the floor, below the horizon
  cv::Mat img = floorImage(320, 240, {110, 120, 130}, 2.0, 35);
  img = shade(img, face, {0.6f, 0.6f, 0.6f}, 0);
  img = shade(img, low, {0.6f, 0.6f, 0.6f});
  const Evidence e = runColour(h, img);
  const cv::Rect faceBelowHorizon(45, top + 5, 80, 160 - top);
  EXPECT_GT(obstacleFraction(e.map, faceBelowHorizon), 0.95);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(205, 145, 70, 30)), 0.03);
}

TEST(ColourShadow, badInput_changesNothing) {
  detail::ShadowScratch scratch;
  const std::vector<int> noHorizon;
  const cv::Vec3f floor(0.43f, 0.47f, 0.51f), var(1e-4f, 1e-4f, 1e-4f);
  cv::Mat1f map(40, 60, 1.0f);
  // An empty image, a grey (one-channel) image, a map of another size: nothing is cleared.
  EXPECT_EQ(detail::shadowsToFloor(cv::Mat(), floor, var, {}, noHorizon, {}, map, scratch), 0);
  EXPECT_EQ(detail::shadowsToFloor(cv::Mat1b(40, 60, uchar(50)), floor, var, {}, noHorizon, {}, map, scratch), 0);
  const cv::Mat shaded(40, 60, CV_8UC3, cv::Scalar(55, 60, 65));
  cv::Mat1f small(20, 30, 1.0f);
  EXPECT_EQ(detail::shadowsToFloor(shaded, floor, var, {}, noHorizon, {}, small, scratch), 0);
  // A black floor model, or no safe region and a horizon of the wrong length: no crash, and
  // without an edge toward the lit floor the uniform patch is not taken for a shadow.
  EXPECT_EQ(detail::shadowsToFloor(shaded, cv::Vec3f(0, 0, 0), var, {}, noHorizon, {}, map, scratch), 0);
  EXPECT_EQ(detail::shadowsToFloor(shaded, floor, var, {}, std::vector<int>(3, 10), {}, map, scratch), 0);
  EXPECT_EQ(cv::countNonZero(map < 1.0f), 0);
}

TEST(ColourShadow, thinBlackLegStandingInAShadow_staysObstacle) {
  // A chair leg one pixel wide inside a table's shadow: at half resolution,
  // smoothed, it blends into the shade; each of its own pixels is far darker
  // than the darkest shadow and stays obstacle, while the shade around it is floor.
  cv::Mat img = shade(floorImage(320, 240, {110, 120, 130}, 2.0, 36), kPatch, {0.5f, 0.5f, 0.5f});
  const cv::Rect leg(131, 104, 1, 62);
  img(leg).setTo(cv::Scalar(12, 12, 14));
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  h.p.set("colour.connected", 0);  // the leg alone, not what the connectivity makes of it
  const Evidence e = runColour(h, img);
  EXPECT_GT(obstacleFraction(e.map, leg), 0.98);
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(kPatchCore.x, kPatchCore.y, 50, kPatchCore.height)), 0.03);
}

TEST(ColourShadow, greyWallBesideABrownFloor_staysObstacle) {
  // A closed-loop collision's frame (camouflage, issue 8): a grey wall (0.80, 0.80, 0.78)
  // darker than a brown floor (0.56, 0.50, 0.42), shaded softly. Its blue share is 0.04
  // above the floor's: another material, unless shade may be that much bluer.
  const cv::Scalar floorBgr(0.42 * 200, 0.50 * 200, 0.56 * 200);
  cv::Mat img = floorImage(320, 240, floorBgr, 2.0, 37);
  cv::Mat wall(kPatch.size(), CV_8UC3, cv::Scalar(0.78 * 80, 0.80 * 80, 0.80 * 80));
  wall.copyTo(img(kPatch));
  cv::GaussianBlur(img, img, cv::Size(0, 0), 3.0);  // a soft edge: only the colour tells
  DetectorHarness h;
  h.p.set("colour.shadow_test", 1);  // off by default (its cost)
  EXPECT_GT(obstacleFraction(runColour(h, img).map, kPatchCore), 0.98);
  h.p.set("colour.shadow_blue", 0.03);
  EXPECT_LT(obstacleFraction(runColour(h, img).map, kPatchCore), 0.05);  // the allowance lets it pass
}
