// The planar refinement of the odometry homography (two_frame_pair.hpp): given
// a reference pose that odometry got a few millimetres or a fraction of a
// degree wrong, aligning the floor of the two frames recovers the true pose;
// with the true pose it stays there; an error beyond the accepted correction
// is refused rather than trusted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sightline/perception/two_frame/two_frame_pair.hpp"
#include "test_seed002_scene.hpp"

using namespace sightline;
using namespace sightline::two_frame;

namespace {

struct Result {
  PairResult pair;
  double error_mm = 0, errorTheta_deg = 0;  // refined reference pose against the truth
};

// Frame 0 at `ref`, buffered with the odometry `ref + err`; then the current
// frame at `cur` (odometry exact). Returns the refined pair.
Result align(const test2f::Scene& scene, const Pose2D& ref, const Pose2D& cur, const Pose2D& err,
             double maxCorrection_px = 30) {
  const CameraModel cam = test2f::camera(320, 240, true);
  const AnalyticGroundModel ground(cam);
  TwoFramePair pair;
  PairParams pp;
  RefineParams rp;
  rp.maxCorrection_px = maxCorrection_px;
  Result out;
  for (int i = 0; i < 2; ++i) {
    const Pose2D truth = i == 0 ? ref : cur;
    cv::Mat3b img;
    cv::Mat1b label;
    test2f::render(scene, cam, truth, img, label, 1.5, i + 1);
    Frame f;
    f.image = img;
    f.seq = static_cast<uint64_t>(i);
    f.t_s = i / 10.0;
    f.odomPose = i == 0 ? Pose2D{ref.x_m + err.x_m, ref.y_m + err.y_m, ref.theta_rad + err.theta_rad} : cur;
    DetectorInput in;
    in.frame = &f;
    in.ground = &ground;
    out.pair = pair.prepare(in, pp, rp, 1.0, false);
    pair.commit();
  }
  out.error_mm = 1e3 * std::hypot(out.pair.refPose.x_m - ref.x_m, out.pair.refPose.y_m - ref.y_m);
  out.errorTheta_deg = std::abs(out.pair.refPose.theta_rad - ref.theta_rad) * 180.0 / M_PI;
  return out;
}

constexpr double kDeg = M_PI / 180.0;

}  // namespace

const struct {
  const char* name;
  Pose2D err;
} kErrors[] = {{"x +4 mm", {0.004, 0, 0}},         {"y -3 mm", {0, -0.003, 0}},
               {"theta +0.3 deg", {0, 0, 0.3 * kDeg}}, {"all three", {-0.003, 0.002, -0.25 * kDeg}},
               {"x +8 mm", {0.008, 0, 0}},         {"y +6 mm", {0, 0.006, 0}},
               {"theta -1 deg", {0, 0, -1.0 * kDeg}}};

const Pose2D kRef{0, 0, 0}, kCur{0.075, 0.004, 0.5 * kDeg};

TEST(TwoFrameRefine, RecoversTheReferencePoseFromWrongOdometry) {
  test2f::Scene grout;  // tiles with grout
  test2f::Scene shadowed = grout;
  shadowed.floor.shadow = true;
  for (const test2f::Scene* scene : {&grout, &shadowed})
    for (const auto& c : kErrors) {
      const Result r = align(*scene, kRef, kCur, c.err);
      std::printf("[refine] %s, %s: %.2f mm %.3f deg -> %.2f mm %.3f deg (correction %.1f px)\n",
                  scene == &grout ? "grout" : "grout+shadow", c.name, 1e3 * std::hypot(c.err.x_m, c.err.y_m),
                  std::abs(c.err.theta_rad) / kDeg, r.error_mm, r.errorTheta_deg, r.pair.refineCorrection_px);
      ASSERT_EQ(r.pair.status, PairStatus::Ok);
      EXPECT_TRUE(r.pair.refined) << c.name;
      EXPECT_LT(r.error_mm, 0.5) << c.name;
      EXPECT_LT(r.errorTheta_deg, 0.03) << c.name;
    }
}

// A plain floor whose only structure is one painted shadow constrains only
// that blob's motion (a sideways shift and a turn look alike there): the pose
// may slide along that ambiguity, but the floor under the shadow must map
// where it truly goes.
TEST(TwoFrameRefine, AlignsTheOnlyStructureOfAPlainFloor) {
  test2f::Scene plain;
  plain.floor.grout = false;
  plain.floor.shadow = true;
  const CameraModel cam = test2f::camera(320, 240, true);
  const cv::Matx33d truth = groundHomography(cam, kRef, kCur);
  const cv::Matx33d m = floorToPixelMatrix(cam);
  for (const auto& c : kErrors) {
    const Result r = align(plain, kRef, kCur, c.err);
    ASSERT_EQ(r.pair.status, PairStatus::Ok);
    EXPECT_TRUE(r.pair.refined) << c.name;
    double worst = 0, before = 0;
    for (int i = 0; i < 16; ++i) {  // the shadow's edge, in the reference robot frame (= world)
      const double a = 2 * M_PI * i / 16;
      const cv::Vec3d x = m * cv::Vec3d(plain.floor.shadowCentre.x + 0.18 * 0.85 * std::cos(a),
                                        plain.floor.shadowCentre.y + 0.10 * 0.85 * std::sin(a), 1.0);
      const cv::Point2d p(x[0] / x[2], x[1] / x[2]);
      const auto want = applyHomography(truth, p), got = applyHomography(r.pair.H, p),
                 odo = applyHomography(r.pair.odometryH, p);
      ASSERT_TRUE(want && got && odo);
      worst = std::max(worst, std::hypot(got->x - want->x, got->y - want->y));
      before = std::max(before, std::hypot(odo->x - want->x, odo->y - want->y));
    }
    std::printf("[refine] plain, %s: shadow edge off by %.2f px -> %.2f px\n", c.name, before, worst);
    EXPECT_LT(worst, 0.35) << c.name;
  }
}

TEST(TwoFrameRefine, ExactOdometryStaysExact) {
  const test2f::Scene grout;
  const Result r = align(grout, {0.2, 0.1, 0.1}, {0.27, 0.105, 0.1 - 1.5 * kDeg}, {0, 0, 0});
  ASSERT_EQ(r.pair.status, PairStatus::Ok);
  EXPECT_LT(r.error_mm, 0.3);
  EXPECT_LT(r.errorTheta_deg, 0.02);
  EXPECT_LT(r.pair.refineCorrection_px, 1.0);
}

TEST(TwoFrameRefine, ACorrectionBeyondTheCapIsRefused) {
  // 4 mm moves the near floor by several pixels; with a 1 px cap the
  // refinement must fall back to the odometry homography.
  const test2f::Scene grout;
  const Result r = align(grout, {0, 0, 0}, {0.075, 0, 0}, {0.004, 0, 0}, 1.0);
  ASSERT_EQ(r.pair.status, PairStatus::Ok);
  EXPECT_FALSE(r.pair.refined);
  EXPECT_GT(r.pair.refineCorrection_px, 1.0);
  EXPECT_EQ(r.pair.H, r.pair.odometryH);
  EXPECT_NEAR(r.pair.refPose.x_m, 0.004, 1e-12);  // the odometry pose, unrefined
}
