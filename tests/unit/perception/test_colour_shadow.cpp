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

namespace {
// shadowsToFloor's input on a textured floor with a soft shadow in kPatch:
// evidence 1 over the patch and a red box, the safe region the bottom rows.
struct ShadowCase {
  cv::Mat img;
  cv::Mat1f map;
  cv::Mat1b region;
  std::vector<int> horizon;
  cv::Vec3f floor{110 / 255.0f, 120 / 255.0f, 130 / 255.0f}, var{4e-5f, 4e-5f, 4e-5f};
  explicit ShadowCase(int seed, int w = 320, int h = 240) {
    img = shade(floorImage(w, h, {110, 120, 130}, 2.0, seed), kPatch, {0.5f, 0.5f, 0.5f});
    const cv::Rect box(230, 120, 40, 30);
    img(box).setTo(cv::Scalar(40, 40, 190));
    map.create(img.size());
    map.setTo(0);
    map(kPatch).setTo(1.0f);
    map(box).setTo(1.0f);
    region.create(img.size());
    region.setTo(0);
    region.rowRange(h - 36, h).colRange(w / 10, w - w / 10).setTo(255);
    horizon.assign(static_cast<size_t>(w), 20);
  }
  int run(detail::ShadowScratch& s, cv::Mat1f& out) const {
    out = map.clone();
    return detail::shadowsToFloor(img, floor, var, region, horizon, detail::ShadowRule{}, out, s);
  }
};
}  // namespace

TEST(ColourShadow, rowKernels_avx2GivesThePlainLoopsResults) {
  cv::RNG rng(5);
  for (int n : {1, 15, 16, 77, 333}) {
    std::vector<uchar> a(static_cast<size_t>(3 * n + 64)), b(a.size()), c(a.size());
    for (auto* v : {&a, &b, &c}) rng.fill(*v, cv::RNG::UNIFORM, 0, 256);
    std::vector<ushort> h1(a.size()), h2(a.size()), p(a.size());
    // Sums of three rows of three grey levels (the smoothing's and the deviation's sums).
    for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<ushort>(rng.uniform(0, 766));
    std::vector<uchar> d1(a.size()), d2(a.size());
    detail::hsum3Row(a.data(), 3 * n, h1.data(), true);
    detail::hsum3Row(a.data(), 3 * n, h2.data(), false);
    EXPECT_EQ(h1, h2);
    detail::mean9Row(p.data(), p.data() + 1, p.data() + 2, n, d1.data(), true);
    detail::mean9Row(p.data(), p.data() + 1, p.data() + 2, n, d2.data(), false);
    EXPECT_EQ(d1, d2);
    detail::columnSum3Row(a.data(), b.data(), c.data(), n, h1.data(), true);
    detail::columnSum3Row(a.data(), b.data(), c.data(), n, h2.data(), false);
    EXPECT_EQ(h1, h2);
    detail::deviationRow(p.data(), a.data(), n, h1.data(), true);
    detail::deviationRow(p.data(), a.data(), n, h2.data(), false);
    EXPECT_EQ(h1, h2);
    for (auto& x : p) x = static_cast<ushort>(3 * x);  // deviations up to 9 * 255
    detail::sum7Row(p.data(), n, h1.data(), true);
    detail::sum7Row(p.data(), n, h2.data(), false);
    EXPECT_EQ(h1, h2);
    // The texture from seven rows of 7-sums (deviations, grey levels); with a
    // mask, the values where it is set.
    std::vector<std::vector<ushort>> hd(7, std::vector<ushort>(static_cast<size_t>(n))), hg = hd;
    const ushort* pd[7];
    const ushort* pg[7];
    for (int i = 0; i < 7; ++i) {
      for (int u = 0; u < n; ++u)
        hd[i][static_cast<size_t>(u)] = static_cast<ushort>(rng.uniform(0, 16066)),
        hg[i][static_cast<size_t>(u)] = static_cast<ushort>(rng.uniform(0, 30));
      pd[i] = hd[i].data(), pg[i] = hg[i].data();
    }
    std::vector<float> t1(static_cast<size_t>(n)), t2(t1.size(), -1.0f);
    detail::textureRow(pd, pg, n, nullptr, t1.data(), true);
    detail::textureRow(pd, pg, n, nullptr, t2.data(), false);
    EXPECT_EQ(t1, t2);
    std::vector<uchar> need(static_cast<size_t>(n) + 8, 0);
    need[static_cast<size_t>(n / 2)] = 1;
    std::vector<float> t3(t1.size(), -1.0f);
    detail::textureRow(pd, pg, n, need.data(), t3.data(), true);
    EXPECT_EQ(t3[static_cast<size_t>(n / 2)], t1[static_cast<size_t>(n / 2)]);
    // The colour test on pixels around the floor colour's shades; half of them evidence.
    detail::ShadowRule rule;
    rule.blue = 0.03f;
    const cv::Vec3f floor(0.43f, 0.47f, 0.51f);
    detail::ColourTest t;
    const float sumF = floor[0] + floor[1] + floor[2];
    t.lo = rule.minRatio * 255 * sumF, t.hi = 255 * sumF, t.chroma = rule.chroma, t.blue = rule.blue, t.noise = 2;
    for (int k = 0; k < 3; ++k) t.share[k] = floor[k] / sumF;
    for (int u = 0; u < n; ++u) {
      const float k = static_cast<float>(rng.uniform(0.2, 1.1));
      for (int ch = 0; ch < 3; ++ch)
        a[static_cast<size_t>(3 * u + ch)] = cv::saturate_cast<uchar>(255 * floor[ch] * k + rng.uniform(-4, 5));
    }
    std::vector<uchar> c1(static_cast<size_t>(n) + 8), c2(c1.size());
    for (size_t i = 0; i < c1.size(); ++i) c1[i] = c2[i] = static_cast<uchar>(i % 2 ? 1 : 0);
    std::vector<ushort> s1(c1.size()), s2(c1.size());
    EXPECT_EQ(detail::candidateRow(a.data(), n, t, c1.data(), s1.data(), true),
              detail::candidateRow(a.data(), n, t, c2.data(), s2.data(), false) ? 255 : 0);
    EXPECT_EQ(c1, c2);
    EXPECT_EQ(s1, s2);
    std::vector<float> e0(static_cast<size_t>(2 * n)), e1(e0.size());
    for (size_t i = 0; i < e0.size(); ++i) e0[i] = rng.uniform(0, 8) == 0 ? 0.5f : 0.0f, e1[i] = i % 7 == 3 ? 1.0f : -0.0f;
    EXPECT_EQ(detail::evidenceRow(e0.data(), e1.data(), n, c1.data(), true) != 0,
              detail::evidenceRow(e0.data(), e1.data(), n, c2.data(), false) != 0);
    EXPECT_EQ(c1, c2);
  }
}

TEST(ColourShadow, avx2AndPlainPaths_clearTheSamePixels) {
  const ShadowCase c(41);
  detail::ShadowScratch fast, plain;
  plain.simd = false;
  cv::Mat1f a, b;
  const int n = c.run(fast, a);
  EXPECT_GT(n, kPatchCore.area() / 2);  // the shadow is floor (else the comparison says little)
  EXPECT_EQ(c.run(plain, b), n);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_EQ(cv::countNonZero(a(cv::Rect(230, 120, 40, 30)) < 1.0f), 0);  // the red box stays obstacle
}

TEST(ColourShadow, scratchKeptFromAnotherFrame_givesTheFreshResult) {
  detail::ShadowScratch kept, fresh;
  cv::Mat1f a, b;
  ShadowCase(43, 300, 200).run(kept, a);  // another size, another shadow
  const ShadowCase c(44);
  c.run(kept, a);
  const int n = c.run(fresh, b);
  EXPECT_GT(n, 0);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(ColourShadow, noEvidenceOrNoCandidate_returnsEarly_changingNothing) {
  ShadowCase c(45);
  detail::ShadowScratch s;
  c.map.setTo(0);  // no evidence
  cv::Mat1f out;
  EXPECT_EQ(c.run(s, out), 0);
  EXPECT_EQ(cv::countNonZero(out != c.map), 0);
  c.map(cv::Rect(230, 120, 40, 30)).setTo(1.0f);  // evidence only on the red box: no candidate
  EXPECT_EQ(c.run(s, out), 0);
  EXPECT_EQ(cv::countNonZero(out != c.map), 0);
  c.map.setTo(0);
  c.map.rowRange(0, 8).setTo(1.0f);  // evidence only above the horizon
  EXPECT_EQ(c.run(s, out), 0);
  EXPECT_EQ(cv::countNonZero(out != c.map), 0);
}
