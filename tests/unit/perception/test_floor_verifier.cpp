// Geometric verification of an appearance mask over two frames (issue 8): on a
// moving sequence, what lies in the floor plane (a painted shadow, grout) and
// was called obstacle is demoted; a box wearing the floor's own texture, which
// appearance calls floor, is promoted down to its floor contact; without a
// usable pair nothing changes.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "sightline/perception/segmenter.hpp"
#include "sightline/perception/two_frame/floor_verifier.hpp"
#include "test_seed002_scene.hpp"

using namespace sightline;
using two_frame::FloorVerifier;

namespace {

struct Rig {
  CameraModel cam = test2f::camera(320, 240, true);
  AnalyticGroundModel ground{cam};
  ParamTable table;
  std::unique_ptr<ParamValues> values;
  Rig() {
    table.add(FloorVerifier::params());
    values = std::make_unique<ParamValues>(&table);
  }
};

// An appearance detector fooled by darkness: pixels clearly darker than the
// bare floor are "obstacle" (the shadow and the grout lines).
cv::Mat1b darkIsObstacle(const cv::Mat3b& img) {
  cv::Mat1b g, m;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  cv::compare(g, 105, m, cv::CMP_LT);
  return m;
}

struct Outcome {
  cv::Mat1b before, after, label;
  Pose2D pose;  // true pose of the last frame
  two_frame::VerifyStats stats;
};

// Forward at 15 mm per frame; the last frame's mask is verified (earlier ones
// only fill the buffer). `appearance` makes the mask from the image.
template <class F>
Outcome drive(FloorVerifier& ver, Rig& rig, const test2f::Scene& scene, int frames, F appearance, bool withPose = true,
          double step_m = 0.015, double noise_m = 0, double odomScale = 1.0) {
  Outcome r;
  cv::RNG rng(5);
  for (int i = 0; i < frames; ++i) {
    const Pose2D truth{step_m * i, 0.002 * i, 0.001 * i};
    cv::Mat3b img;
    test2f::render(scene, rig.cam, truth, img, r.label, 1.5, i + 1);
    Frame f;
    f.image = img;
    f.seq = static_cast<uint64_t>(i);
    f.t_s = i / 30.0;
    if (withPose)
      f.odomPose = Pose2D{odomScale * truth.x_m + rng.gaussian(noise_m + 1e-12), truth.y_m + rng.gaussian(noise_m + 1e-12),
                          truth.theta_rad};
    DetectorInput in;
    in.frame = &f;
    in.ground = &rig.ground;
    in.params = rig.values.get();
    r.pose = truth;
    r.before = appearance(img);
    r.after = r.before.clone();
    r.stats = ver.apply(in, r.after);
    if (const char* dump = std::getenv("VERIFIER_DUMP"); dump && i + 1 == frames && r.stats.ran) {
      cv::imwrite(std::string(dump) + "/image.png", img);
      cv::imwrite(std::string(dump) + "/before.png", r.before);
      cv::imwrite(std::string(dump) + "/after.png", r.after);
      cv::imwrite(std::string(dump) + "/states.png", ver.states() * 120);
      cv::imwrite(std::string(dump) + "/promoted.png", ver.promoted());
      cv::imwrite(std::string(dump) + "/demoted.png", ver.demoted());
    }
  }
  return r;
}

// Pixels of `sel` within 1.5 m of the robot on the floor (as the ground model sees it).
cv::Mat1b near(const Rig& rig, const cv::Mat1b& sel) {
  cv::Mat1b out(sel.size(), uchar(0));
  for (int v = 0; v < sel.rows; ++v)
    for (int u = 0; u < sel.cols; ++u) {
      const auto fp = rig.ground.pixelToFloor(u, v);
      if (sel(v, u) && fp && fp->range_m() < 1.5) out(v, u) = 255;
    }
  return out;
}

double fraction(const cv::Mat1b& m, const cv::Mat1b& sel) {
  const int n = cv::countNonZero(sel);
  cv::Mat1b both;
  cv::bitwise_and(m, sel, both);
  return n ? static_cast<double>(cv::countNonZero(both)) / n : -1;
}

// Pixels seeing the painted shadow (its dark core) from `pose`.
cv::Mat1b shadowPixels(const Rig& rig, const test2f::Scene& sc, const Pose2D& pose) {
  cv::Mat1b out(rig.cam.height, rig.cam.width, uchar(0));
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const auto fp = rig.ground.pixelToFloor(u, v);
      if (!fp) continue;
      const double x = pose.x_m + c * fp->x_m - s * fp->y_m, y = pose.y_m + s * fp->x_m + c * fp->y_m;
      const double ex = (x - sc.floor.shadowCentre.x) / 0.18, ey = (y - sc.floor.shadowCentre.y) / 0.10;
      if (ex * ex + ey * ey < 0.8 * 0.8) out(v, u) = 255;
    }
  return out;
}

test2f::Scene shadowFloor() {
  test2f::Scene s;
  s.floor.shadow = true;
  return s;
}

// A plain floor (no grout) with the painted shadow: its soft edge is the only
// structure the refinement can align.
test2f::Scene plainShadowFloor() {
  test2f::Scene s = shadowFloor();
  s.floor.grout = false;
  return s;
}

}  // namespace

TEST(FloorVerifier, ShadowAndGroutOnTheFloorAreDemoted) {
  // 2 mm of odometry noise per frame: the refinement absorbs it.
  Rig rig;
  FloorVerifier ver;
  const auto scene = shadowFloor();
  const Outcome r = drive(ver, rig, scene, 7, darkIsObstacle, true, 0.015, 0.002);
  ASSERT_TRUE(r.stats.ran);
  const cv::Mat1b shadow = shadowPixels(rig, scene, r.pose);
  ASSERT_GT(cv::countNonZero(shadow), 500);
  const double before = fraction(r.before, shadow), after = fraction(r.after, shadow);
  ASSERT_GT(before, 0.9) << "the fooled appearance mask must flag the shadow";
  EXPECT_LT(after, 0.25) << "shadow still obstacle: before " << before << " after " << after;
  // Nothing on this empty floor stands up: no promotion to speak of.
  const cv::Mat1b floorNear = near(rig, r.label == test2f::kLabelFloor);
  EXPECT_LT(r.stats.promotedPx, 0.01 * cv::countNonZero(floorNear)) << r.stats.promotedPx;
  EXPECT_LE(fraction(r.after, floorNear), fraction(r.before, floorNear));
}

// Odometry that reads 10 % long (a worn wheel): over one pair baseline the
// reference pose is a few millimetres off, which at the near corners of the
// floor region is more than ten pixels. The refinement finds the small pose
// correction; it must be used (bounded in the pose, where odometry errs), or
// the shadow's edges are misaligned and the shadow stays obstacle.
TEST(FloorVerifier, SmallPoseCorrectionWithLargeNearFieldShiftIsUsed) {
  Rig rig;
  FloorVerifier ver;
  const auto scene = plainShadowFloor();
  const Outcome r = drive(ver, rig, scene, 7, darkIsObstacle, true, 0.015, 0.0, 1.10);
  ASSERT_TRUE(r.stats.ran);
  std::printf("[verify] refined %d, correction %.1f px\n", int(r.stats.pair.refined), r.stats.pair.refineCorrection_px);
  EXPECT_TRUE(r.stats.pair.refined) << "correction " << r.stats.pair.refineCorrection_px << " px";
  const cv::Mat1b shadow = shadowPixels(rig, scene, r.pose);
  ASSERT_GT(cv::countNonZero(shadow), 500);
  const double before = fraction(r.before, shadow), after = fraction(r.after, shadow);
  ASSERT_GT(before, 0.9);
  EXPECT_LT(after, 0.25) << "shadow still obstacle: before " << before << " after " << after;
}

// The same correction beyond the pose bound: the refinement is not trusted and
// the odometry homography is used (as a rejected refinement).
TEST(FloorVerifier, PoseCorrectionBeyondTheBoundFallsBackToOdometry) {
  Rig rig;
  ASSERT_EQ(rig.values->set("geometry.refine_max_shift_m", 0.001), "");
  FloorVerifier ver;
  const Outcome r = drive(ver, rig, plainShadowFloor(), 7, darkIsObstacle, true, 0.015, 0.0, 1.10);
  ASSERT_TRUE(r.stats.ran);
  EXPECT_FALSE(r.stats.pair.refined);
  EXPECT_EQ(r.stats.pair.H, r.stats.pair.odometryH);
}

TEST(FloorVerifier, BoxWearingTheFloorsTextureIsPromotedToItsContact) {
  Rig rig;
  FloorVerifier ver;
  test2f::Scene scene;
  scene.boxes.push_back({{0.55, -0.12, 0}, {0.75, 0.12, 0.25}, true, {0, 0, 0}});
  const auto blind = [](const cv::Mat3b& img) { return cv::Mat1b(img.size(), uchar(0)); };
  const Outcome r = drive(ver, rig, scene, 7, blind);
  ASSERT_TRUE(r.stats.ran);
  EXPECT_GT(r.stats.raisedPoints, 0);
  // Per column of the box: the lowest promoted row is near the box's lowest row.
  int cols = 0, found = 0;
  for (int u = 0; u < r.label.cols; ++u) {
    int truth = -1, got = -1;
    for (int v = r.label.rows - 1; v >= 0 && truth < 0; --v)
      if (r.label(v, u) == test2f::kLabelBox) truth = v;
    if (truth < 0) continue;
    ++cols;
    for (int v = r.label.rows - 1; v >= 0 && got < 0; --v)
      if (r.after(v, u)) got = v;
    found += got >= 0 && std::abs(got - truth) <= 6;
  }
  ASSERT_GT(cols, 20);
  EXPECT_GT(static_cast<double>(found) / cols, 0.6) << found << " of " << cols << " box columns";
  const cv::Mat1b floorNear = near(rig, r.label == test2f::kLabelFloor);
  EXPECT_LT(fraction(r.after, floorNear), 0.05);
}

TEST(FloorVerifier, ChangesNothingWithoutAUsablePair) {
  Rig rig;
  const auto scene = shadowFloor();
  {
    FloorVerifier ver;  // no odometry
    const Outcome r = drive(ver, rig, scene, 7, darkIsObstacle, false);
    EXPECT_FALSE(r.stats.ran);
    EXPECT_EQ(r.stats.status, two_frame::PairStatus::NoOdometry);
    EXPECT_EQ(cv::countNonZero(r.before != r.after), 0);
  }
  {
    FloorVerifier ver;  // stopped robot
    const Outcome r = drive(ver, rig, scene, 7, darkIsObstacle, true, 0.0);
    EXPECT_FALSE(r.stats.ran);
    EXPECT_EQ(r.stats.status, two_frame::PairStatus::Stopped);
    EXPECT_EQ(cv::countNonZero(r.before != r.after), 0);
  }
}

// Through the segmenter with the default detectors: "geometry.verify" demotes
// the painted shadow the appearance fusion calls obstacle, and leaves a
// still sequence (no pair) exactly as the appearance fusion has it.
namespace {

double shadowCalledObstacle(bool verify, double step_m, cv::Mat1b* last = nullptr) {
  Rig rig;
  ParamTable table;
  table.add(perceptionParams());
  ParamValues params(&table);
  EXPECT_EQ(params.set("geometry.verify", verify ? 1 : 0), "");
  ObstacleSegmenter seg;
  const auto scene = shadowFloor();
  SegmentationResult out;
  Pose2D pose;
  cv::Mat1b label;
  for (int i = 0; i < 7; ++i) {
    pose = {step_m * i, 0.002 * i, 0.001 * i};
    cv::Mat3b img;
    test2f::render(scene, rig.cam, pose, img, label, 1.5, i + 1);
    Frame f;
    f.image = img;
    f.seq = static_cast<uint64_t>(i);
    f.t_s = i / 30.0;
    f.odomPose = pose;
    seg.process(f, rig.ground, params, out);
  }
  if (last) *last = out.obstacleMask.clone();
  return fraction(out.obstacleMask, shadowPixels(rig, scene, pose));
}

}  // namespace

TEST(FloorVerifier, SegmenterDemotesTheShadowTheAppearanceFusionCallsObstacle) {
  const double appearance = shadowCalledObstacle(false, 0.015), verified = shadowCalledObstacle(true, 0.015);
  std::printf("[verify] shadow pixels called obstacle: %.3f appearance, %.3f verified\n", appearance, verified);
  ASSERT_GT(appearance, 0.3) << "the default appearance fusion must be fooled by the shadow for this test to mean much";
  EXPECT_LT(verified, 0.5 * appearance);
  cv::Mat1b still, stillVerified;
  shadowCalledObstacle(false, 0.0, &still);
  shadowCalledObstacle(true, 0.0, &stillVerified);
  EXPECT_EQ(cv::countNonZero(still != stillVerified), 0) << "a stopped robot gets the appearance result";
}
