// Seed 002 eq. 8 (floor homography from odometry), the undistortion maps, and
// the frame buffer's pair selection (sec. III-A steps 1-2).
#include <gtest/gtest.h>

#include <cmath>

#include "sightline/perception/two_frame/frame_buffer.hpp"
#include "sightline/perception/two_frame/ground_homography.hpp"
#include "test_seed002_scene.hpp"

using namespace sightline;
using namespace sightline::two_frame;

namespace {

// World floor point -> robot-frame point at `pose`.
Eigen::Vector3d toRobot(const Pose2D& pose, double xw, double yw) {
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  const double dx = xw - pose.x_m, dy = yw - pose.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, 0.0};
}

// Distorted pixel -> undistorted pixel with the camera's own K.
cv::Point2d undistorted(const CameraModel& cam, const Eigen::Vector2d& px) {
  const Eigen::Vector2d n = cam.undistortPixel(px);
  return {cam.fx * n.x() + cam.cx, cam.fy * n.y() + cam.cy};
}

}  // namespace

TEST(Seed002Homography, FloorPointsMapBetweenViewsWithinATenthOfAPixel) {
  const CameraModel cam = test2f::camera(640, 480, true);
  const std::vector<std::pair<Pose2D, Pose2D>> motions{
      {{0, 0, 0}, {0.075, 0, 0}},                     // straight ahead
      {{1.0, -0.5, 0.3}, {1.06, -0.47, 0.34}},        // forward while turning
      {{-2, 3, -2.5}, {-2.05, 2.97, -2.45}},          // heading near -pi
      {{0, 0, 0}, {0.0, 0.0, 0.08}},                  // turn on the spot
  };
  cv::RNG rng(7);
  int checked = 0;
  for (const auto& [ref, cur] : motions) {
    const cv::Matx33d h = groundHomography(cam, ref, cur);
    for (int i = 0; i < 200; ++i) {
      // A floor point 0.3 .. 2.5 m ahead of the reference robot, +-0.8 m aside.
      const double fx = rng.uniform(0.3, 2.5), fy = rng.uniform(-0.8, 0.8);
      const double c = std::cos(ref.theta_rad), s = std::sin(ref.theta_rad);
      const double xw = ref.x_m + c * fx - s * fy, yw = ref.y_m + s * fx + c * fy;
      const auto pr = cam.projectRobot(toRobot(ref, xw, yw));
      const auto pc = cam.projectRobot(toRobot(cur, xw, yw));
      if (!pr || !pc) continue;
      if (pr->x() < 0 || pr->y() < 0 || pr->x() > 639 || pr->y() > 479) continue;
      if (pc->x() < 0 || pc->y() < 0 || pc->x() > 639 || pc->y() > 479) continue;
      const auto mapped = applyHomography(h, undistorted(cam, *pr));
      ASSERT_TRUE(mapped);
      const cv::Point2d expect = undistorted(cam, *pc);
      EXPECT_LT(std::hypot(mapped->x - expect.x, mapped->y - expect.y), 0.1);
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(Seed002Homography, FloorToPixelMatrixMatchesProjectRobot) {
  const CameraModel cam = test2f::camera(640, 480, false);
  const cv::Matx33d m = floorToPixelMatrix(cam);
  for (double x : {0.4, 0.9, 2.0})
    for (double y : {-0.5, 0.0, 0.3}) {
      const auto p = cam.projectRobot({x, y, 0});
      ASSERT_TRUE(p);
      const auto q = applyHomography(m, {x, y});
      ASSERT_TRUE(q);
      EXPECT_NEAR(q->x, p->x(), 1e-6);
      EXPECT_NEAR(q->y, p->y(), 1e-6);
    }
}

TEST(Seed002Homography, NoMotionIsIdentityAndPointsOffTheFloorMoveAlongTheEpipolarLine) {
  const CameraModel cam = test2f::camera(640, 480, false);
  const Pose2D ref{0, 0, 0}, cur{0.08, 0.01, 0.02};
  const cv::Matx33d id = groundHomography(cam, ref, ref);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(id.val[i], (i % 4 == 0) ? 1.0 : 0.0, 1e-9);
  const cv::Matx33d h = groundHomography(cam, ref, cur);
  const cv::Vec3d e = epipoleInCurrent(cam, ref, cur);
  // A point 0.15 m above the floor: current pixel x, reference pixel x'; after
  // warping, H x' lies on the line through x and the epipole, away from x.
  const Eigen::Vector3d pw(1.0, 0.1, 0.15);
  const auto pr = cam.projectRobot(pw);  // reference robot at the origin
  const double c = std::cos(cur.theta_rad), s = std::sin(cur.theta_rad);
  const Eigen::Vector3d pcr(c * (pw.x() - cur.x_m) + s * (pw.y() - cur.y_m),
                            -s * (pw.x() - cur.x_m) + c * (pw.y() - cur.y_m), pw.z());
  const auto pc = cam.projectRobot(pcr);
  ASSERT_TRUE(pr && pc);
  const auto hx = applyHomography(h, {pr->x(), pr->y()});
  ASSERT_TRUE(hx);
  const double dx = hx->x - pc->x(), dy = hx->y - pc->y();
  EXPECT_GT(std::hypot(dx, dy), 2.0);  // off the floor: parallax
  const cv::Vec2f dir = epipolarDirection(e, pc->x(), pc->y());
  const double cross = (dx * dir[1] - dy * dir[0]) / std::hypot(dx, dy);
  EXPECT_LT(std::abs(cross), 0.01);
}

TEST(Seed002Homography, UndistortMapsResampleAtTheModelsDistortion) {
  const CameraModel cam = test2f::camera(320, 240, true);
  UndistortMaps maps;
  maps.update(cam, 0.5);
  ASSERT_FALSE(maps.identity());
  ASSERT_EQ(maps.workingSize(), cv::Size(160, 120));
  // A ramp whose value is the column: bilinear remapping of it is exact.
  cv::Mat1f ramp(240, 320);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) ramp(v, u) = static_cast<float>(u);
  cv::Mat out;
  maps.toWorking(ramp, out);
  ASSERT_EQ(out.size(), cv::Size(160, 120));
  for (int v = 10; v < 110; v += 20)
    for (int u = 10; u < 150; u += 20) {
      const double uf = (u + 0.5) / 0.5 - 0.5, vf = (v + 0.5) / 0.5 - 0.5;
      const Eigen::Vector2d d = cam.distortNormalized({(uf - cam.cx) / cam.fx, (vf - cam.cy) / cam.fy});
      EXPECT_NEAR(out.at<float>(v, u), d.x(), 0.05);
    }
  // Back onto the camera grid: the working column of each camera pixel.
  cv::Mat1f work(120, 160);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) work(v, u) = static_cast<float>(u);
  cv::Mat back;
  maps.toCamera(work, back, cv::INTER_LINEAR);
  ASSERT_EQ(back.size(), cv::Size(320, 240));
  const Eigen::Vector2d n = cam.undistortPixel({300.0, 20.0});
  EXPECT_NEAR(back.at<float>(20, 300), 0.5 * (cam.fx * n.x() + cam.cx + 0.5) - 0.5, 0.05);
  EXPECT_THROW(maps.toWorking(cv::Mat1f(10, 10), out), std::invalid_argument);
}

TEST(Seed002FrameBuffer, PicksAFrameInsideTheBaselineBand) {
  FrameBuffer buf;
  buf.setCapacity(20);
  PairParams pp;
  // Frames every 10 mm going forward.
  for (int i = 0; i < 25; ++i) {
    cv::Mat img(4, 4, CV_8UC3, cv::Scalar::all(i)), g(4, 4, CV_8U, cv::Scalar(i));
    buf.push(img, g, {0.01 * i, 0, 0}, 0.05 * i, static_cast<uint64_t>(i));
  }
  EXPECT_EQ(buf.size(), 20);
  EXPECT_EQ(buf.at(0).seq, 24u);
  EXPECT_EQ(buf.at(19).seq, 5u);
  const Pose2D cur{0.25, 0, 0};
  const PairSelection sel = buf.select(cur, 1.25, pp);
  ASSERT_EQ(sel.status, PairStatus::Ok);
  EXPECT_GE(sel.baseline_m, 0.05);
  EXPECT_LE(sel.baseline_m, 0.10);
  EXPECT_NEAR(sel.baseline_m, 0.075, 0.0051);  // closest to the middle of the band
  EXPECT_EQ(buf.at(sel.index).gray.at<uchar>(0, 0), static_cast<uchar>(buf.at(sel.index).seq));
}

TEST(Seed002FrameBuffer, SaysWhyThereIsNoPair) {
  FrameBuffer buf;
  buf.setCapacity(5);
  PairParams pp;
  EXPECT_EQ(buf.select({0, 0, 0}, 0, pp).status, PairStatus::FirstFrame);
  cv::Mat a, b;
  for (int i = 0; i < 5; ++i) buf.push(a, b, {0.001 * i, 0, 0}, 0.1 * i, static_cast<uint64_t>(i));
  EXPECT_EQ(buf.select({0.004, 0, 0}, 0.5, pp).status, PairStatus::Stopped);
  // In the band by distance but turned 10 degrees.
  EXPECT_EQ(buf.select({0.08, 0, 10 * M_PI / 180}, 0.5, pp).status, PairStatus::Turning);
  // Far beyond the band.
  EXPECT_EQ(buf.select({1.0, 0, 0}, 0.5, pp).status, PairStatus::NoneInBand);
  // In the band but too old.
  EXPECT_EQ(buf.select({0.08, 0, 0}, 10.0, pp).status, PairStatus::NoneInBand);
  EXPECT_EQ(buf.select({0.08, 0, 0}, 0.5, pp).status, PairStatus::Ok);
  EXPECT_THROW(buf.setCapacity(0), std::invalid_argument);
}

// Mapping only the camera pixels that see a working region (the verifier's
// changes): the same values as the whole map there, and every camera pixel
// that sees the region inside the returned rectangle.
TEST(Seed002Homography, UndistortMapsToCameraOfARegionCoversItExactly) {
  for (const bool distortion : {true, false}) {
    const CameraModel cam = test2f::camera(640, 480, distortion);
    UndistortMaps maps;
    maps.update(cam, 0.5);
    const cv::Size ws = maps.workingSize();
    for (const cv::Rect roi : {cv::Rect(40, 100, 160, 130), cv::Rect(0, 0, 12, 9), cv::Rect(300, 200, 40, 60),
                               cv::Rect(ws.width - 1, ws.height - 1, 1, 1)}) {
      cv::Mat1b work(ws, uchar(0));
      cv::Mat1b inside = work(roi & cv::Rect(cv::Point(0, 0), ws));
      cv::randu(inside, 1, 255);
      cv::Mat whole, part(cam.height, cam.width, CV_8U, cv::Scalar(0));
      maps.toCamera(work, whole, cv::INTER_NEAREST);
      const cv::Rect cr = maps.toCamera(work, part, cv::INTER_NEAREST, roi);
      ASSERT_FALSE(cr.empty()) << roi;
      cv::Mat outside = whole.clone();
      outside(cr).setTo(0);
      EXPECT_EQ(cv::countNonZero(outside), 0) << "region " << roi << " seen outside " << cr;
      EXPECT_EQ(cv::countNonZero(whole(cr) != part(cr)), 0) << roi;
      if (distortion) {
        EXPECT_LT(cr.area(), 0.5 * cam.width * cam.height) << roi;  // not the whole frame
      }
    }
    cv::Mat out;
    EXPECT_TRUE(maps.toCamera(cv::Mat1b(ws, uchar(0)), out, cv::INTER_NEAREST, cv::Rect()).empty());
  }
}
