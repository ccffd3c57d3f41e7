// colour.driven_over_m: a second floor colour (tile grout) that the safe region
// keeps holding while the robot drives forward joins the floor model, in thin
// lines only. Found in closed loop: on a tiled floor with dark grout the robot
// braked for every grout line near its front and crawled at 0.05 m/s.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "../../../core/src/perception/colour_driven.hpp"
#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

const cv::Scalar kTile{165, 170, 175}, kGrout{85, 90, 95};

// Light tiles with 3-pixel dark grout lines (through the safe region too) and
// a wide box of the grout's colour standing further up.
cv::Mat tiledFloor(int seed, bool box) {
  cv::Mat img = floorImage(320, 240, kTile, 2.0, seed);
  for (int u : {40, 100, 160, 220, 280}) img.colRange(u, u + 3).rowRange(130, 240).setTo(kGrout);
  for (int v : {170, 215}) img.rowRange(v, v + 3).setTo(kGrout);
  if (box) img(cv::Rect(110, 135, 90, 25)).setTo(kGrout);
  return img;
}

struct Drive : DetectorHarness {
  ColourDetector d;
  Evidence step(const cv::Mat& img, std::optional<Pose2D> pose) { return DetectorHarness::run(d, img, false, pose); }
  // Frames while the odometry advances `step_m` per frame.
  Evidence run(int frames, double step_m, bool box) {
    Evidence e;
    for (int i = 0; i < frames; ++i) e = step(tiledFloor(i + 1, box), Pose2D{i * step_m, 0.0, 0.0});
    return e;
  }
};

const cv::Rect kGroutLine{221, 180, 1, 30};  // inside the column of grout at u = 220..222, between the row lines
const cv::Rect kBoxInside{120, 140, 70, 15};

// The grout learned by DrivenOverColours alone: a tenth of the safe region
// (the lower half) while driving 0.6 m.
const cv::Vec3b kTileB{165, 170, 175}, kGroutB{85, 90, 95};
void learnGrout(detail::DrivenOverColours& d, int W, int H, const GroundModel* ground = nullptr) {
  cv::Mat3b learn(H, W, kTileB);
  for (int u = 0; u < W; u += 10) learn.colRange(u, u + 1).setTo(kGroutB);
  cv::Mat1b isGrout;
  cv::inRange(learn, kGroutB, kGroutB, isGrout);
  cv::Mat1f evidence(H, W, 0.0f);
  evidence.setTo(1.0f, isGrout);
  const cv::Mat1b region(H, W, uchar(255));
  for (int i = 0; i < 13; ++i)
    d.update(learn, region, cv::Rect(0, H / 2, W, H / 2), evidence, Pose2D{0.05 * i, 0, 0}, 0.5, 0.05f, ground);
}

}  // namespace

TEST(ColourDrivenOver, groutDrivenOverForHalfAMetre_isFloor_aWideBoxOfItsColourIsNot) {
  Drive s;
  s.p.set("colour.wall_lines", 0);  // the box's straight top edge is not under test here
  const Evidence first = s.step(tiledFloor(1, true), Pose2D{0, 0, 0});
  ASSERT_GT(obstacleFraction(first.map, kGroutLine), 0.9) << "Clarke's one-colour model calls grout obstacle";
  const Evidence e = s.run(40, 0.02, true);  // 0.8 m forward
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 1.0);
  EXPECT_LT(obstacleFraction(e.map, kGroutLine), 0.1) << "the grout it drove over";
  EXPECT_GT(obstacleFraction(e.map, kBoxInside), 0.9) << "a box of the grout's colour is too wide to be grout";
}

TEST(ColourDrivenOver, standingStill_orTurningOnTheSpot_learnsNothing) {
  Drive s;
  Evidence e;
  for (int i = 0; i < 60; ++i) e = s.step(tiledFloor(i + 1, false), Pose2D{0, 0, 0.05 * i});
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 0.0);
  EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9);
}

TEST(ColourDrivenOver, tooShortADrive_orOff_orNoOdometry_keepsClarkesOneColour) {
  struct Case {
    double driveM;
    int frames;
    bool odometry;
  };
  for (const Case c : {Case{0.5, 20, true}, Case{0.0, 40, true}, Case{0.5, 40, false}}) {
    Drive s;
    s.p.set("colour.driven_over_m", c.driveM);
    Evidence e;
    for (int i = 0; i < c.frames; ++i)
      e = s.step(tiledFloor(i + 1, false), c.odometry ? std::optional<Pose2D>(Pose2D{0.02 * i, 0, 0}) : std::nullopt);
    EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9) << c.driveM << " " << c.frames << " " << c.odometry;
  }
}

TEST(ColourDrivenOver, resetForgetsTheColoursDrivenOver) {
  Drive s;
  s.run(40, 0.02, false);
  s.d.reset();
  const Evidence e = s.step(tiledFloor(50, false), Pose2D{1.0, 0, 0});
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 0.0);
  EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9);
}

namespace {

// DrivenOverColours::apply against its definition, pixel by pixel: a pixel
// the main model calls obstacle (>= 0.5) whose driven-over colour lowers it
// below 0.5 (a candidate) takes the lowered evidence if its stroke on the
// floor, 1 / sqrt(1 / r^2 + 1 / c^2) of its runs of candidates along the row
// (r) and down the column (c) in metres from the ground model at the image
// centre, is at most the row's limit — kWidthFactor times the colour's
// measured width plus the row's pixel, at most kLineWidth_m (kLineWidth_m
// when it was not measured) — unless its column run is at most kLineWidth_m
// long and the pixel right above it is an obstacle pixel that is no
// candidate; every other pixel keeps its evidence.
void checkApplyAgainstDefinition(bool measureWidth) {
  using detail::DrivenOverColours;
  DetectorHarness h;
  const int W = h.ground.width(), H = h.ground.height();
  const cv::Vec3b tile = kTileB, grout = kGroutB;
  cv::RNG rng(7);
  auto noisy = [&](cv::Vec3b c) {
    for (int k = 0; k < 3; ++k) c[k] = cv::saturate_cast<uchar>(c[k] + rng.uniform(-1, 2));
    return c;
  };
  DrivenOverColours d;
  learnGrout(d, W, H, measureWidth ? &h.ground : nullptr);
  ASSERT_EQ(d.confirmed().size(), 1u);
  const double width = d.confirmed()[0].width_m;
  if (measureWidth) ASSERT_GT(width, 0.0);
  else ASSERT_EQ(width, 0.0);

  const float lo = 0.02f, inv = 50.0f;  // D in units of the 0..1 components
  const int uc = W / 2;
  std::vector<float> across(H, 0.0f);
  std::vector<double> down(H, 0.0), limit(H, DrivenOverColours::kLineWidth_m);
  for (int v = 1; v < H; ++v)
    if (h.ground.seesFloor(uc, v) && h.ground.seesFloor(uc + 1, v) && h.ground.seesFloor(uc, v - 1)) {
      const FloorPoint a = h.ground.floorAtPixel(uc, v), b = h.ground.floorAtPixel(uc + 1, v),
                       c = h.ground.floorAtPixel(uc, v - 1);
      across[v] = static_cast<float>(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m));
      down[v] = std::hypot(c.x_m - a.x_m, c.y_m - a.y_m);
      if (!(down[v] > 0)) down[v] = 1.0;
    }
  if (width > 0)
    for (int v = 0; v < H; ++v)
      limit[v] = std::min(DrivenOverColours::kLineWidth_m, DrivenOverColours::kWidthFactor * width + down[v]);
  for (int trial = 0; trial < 4; ++trial) {
    // Grout rectangles from 1 px to 40 px on a side, anywhere; evidence at random.
    cv::Mat3b img(H, W);
    for (auto& p : img) p = noisy(tile);
    for (int k = 0; k < 60; ++k) {
      const cv::Rect r(rng.uniform(0, W), rng.uniform(0, H), rng.uniform(1, 41), rng.uniform(1, 41));
      for (int v = r.y; v < std::min(H, r.y + r.height); ++v)
        for (int u = r.x; u < std::min(W, r.x + r.width); ++u) img(v, u) = noisy(grout);
    }
    cv::Mat1f ev(H, W);
    for (auto& e : ev) e = rng.uniform(0.0f, 1.0f) < 0.8f ? rng.uniform(0.5f, 1.0f) : rng.uniform(0.0f, 0.5f);
    cv::Mat1f got = ev.clone();
    d.apply(img, &h.ground, lo, inv, got);

    cv::Mat1b cand(H, W, uchar(0));
    cv::Mat1f lowered(H, W, 1.0f);
    cv::Mat1b isGrout;
    cv::inRange(img, cv::Scalar(84, 89, 94), cv::Scalar(86, 91, 96), isGrout);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        lowered(v, u) = isGrout(v, u) ? 0.0f : 1.0f;  // D well below lo, or far above lo + 1 / inv
        cand(v, u) = across[v] > 0 && ev(v, u) >= 0.5f && isGrout(v, u);
      }
    int lowered_px = 0, capped_px = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        bool thin = false;
        if (cand(v, u)) {
          int a = u, b = u;
          while (a > 0 && cand(v, a - 1)) --a;
          while (b + 1 < W && cand(v, b + 1)) ++b;
          const float r = static_cast<float>(b - a + 1) * across[v];
          a = v, b = v;
          while (a > 0 && cand(a - 1, u)) --a;
          while (b + 1 < H && cand(b + 1, u)) ++b;
          double c = 0;
          for (int k = a; k <= b; ++k) c += down[k];
          // (stroke <= limit, as the implementation evaluates it: 1 / r^2 + 1 / c^2 >= 1 / limit^2)
          thin = static_cast<double>(1.0f / (r * r)) + 1.0 / (c * c) >= 1.0 / (limit[v] * limit[v]);
          if (c <= DrivenOverColours::kLineWidth_m && a > 0 && ev(a - 1, u) >= 0.5f) {
            capped_px += thin;
            thin = false;
          }
        }
        const float want = thin ? std::min(ev(v, u), lowered(v, u)) : ev(v, u);
        lowered_px += thin;
        ASSERT_EQ(got(v, u), want) << "pixel (" << u << ", " << v << ") trial " << trial;
      }
    EXPECT_GT(lowered_px, 200) << "the trial should hold thin runs";
    EXPECT_GT(capped_px, 50) << "and thin runs under an obstacle pixel";
    EXPECT_LT(lowered_px, cv::countNonZero(cand)) << "and runs too wide to be grout";
  }
}

}  // namespace

TEST(ColourDrivenOver, applyLowersExactlyTheThinStrokesOfTheColour) { checkApplyAgainstDefinition(false); }

TEST(ColourDrivenOver, applyLowersExactlyTheThinStrokesOfTheColour_asWideAsMeasured) {
  checkApplyAgainstDefinition(true);
}

// The run lengths come from the ground model; reset() (a new camera, a new
// ground model) must not keep the old one's metres per pixel.
TEST(ColourDrivenOver, afterResetTheNewGroundModelsScaleIsUsed) {
  const AnalyticGroundModel steep(testCamera(320, 240, 60.0)), shallow(testCamera(320, 240, 20.0));
  cv::Mat3b img(240, 320, kTileB);
  for (int w = 1; w <= 40; w += 3) img(cv::Rect(8 * w % 300, 100 + 3 * w % 130, w, w) & cv::Rect(0, 0, 320, 240)).setTo(kGroutB);
  const cv::Mat1f ev(240, 320, 1.0f);
  detail::DrivenOverColours reused, fresh;
  learnGrout(reused, 320, 240);
  cv::Mat1f first = ev.clone();
  reused.apply(img, &steep, 0.02f, 50.0f, first);
  reused.reset();
  learnGrout(reused, 320, 240);
  learnGrout(fresh, 320, 240);
  cv::Mat1f a = ev.clone(), b = ev.clone();
  reused.apply(img, &shallow, 0.02f, 50.0f, a);
  fresh.apply(img, &shallow, 0.02f, 50.0f, b);
  ASSERT_GT(cv::norm(first, b, cv::NORM_L1), 0.0) << "the two ground models should lower different runs";
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);
}
