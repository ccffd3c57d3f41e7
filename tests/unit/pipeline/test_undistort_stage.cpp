// The optional undistortion stage (undistort.enabled): a straight floor line
// drawn through a distorting lens comes out straight; with the stage off the
// pipeline is as before; on, the ground model answers for undistorted pixels.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/pipeline/undistort_stage.hpp"

using namespace sightline;

namespace {
// A wide-angle lens with strong barrel distortion, looking down at the floor.
CameraModel barrelCamera() {
  CameraModel c = CameraModel::withFov(640, 480, 90, Mount{0.3, 25, 0, 0, 0, 0});
  c.dist = {-0.32, 0.11, 0.0, 0.0, -0.015};
  return c;
}

// Pixels (1/16 px fixed point) where floor points from (x0, y0) to (x1, y1)
// appear through the lens, distortion included. Only points that a pinhole
// camera would see are kept: beyond them the distortion polynomial folds back.
std::vector<cv::Point> floorLinePixels(const CameraModel& cam, double x0, double x1, double y0, double y1) {
  std::vector<cv::Point> px;
  // RobotProjector keeps a pointer to its camera: the undistorted one must
  // outlive it (built from the temporary, it dangled: ASan stack-use-after-scope).
  const CameraModel pinholeCam = undistortedCamera(cam);
  const RobotProjector distorted(cam), pinhole(pinholeCam);
  for (int i = 0; i <= 4000; ++i) {
    const double t = i / 4000.0;
    const Eigen::Vector3d floor(x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.0);
    const auto ideal = pinhole(floor);
    if (!ideal || ideal->x() < 0 || ideal->y() < 0 || ideal->x() > cam.width - 1 || ideal->y() > cam.height - 1)
      continue;
    const Eigen::Vector2d p = *distorted(floor);
    px.emplace_back(static_cast<int>(std::lround(p.x() * 16)), static_cast<int>(std::lround(p.y() * 16)));
  }
  return px;
}

// How far a roughly horizontal bright line is from straight: each column's
// brightness-weighted centre row, a line fitted through them, the RMS
// distance (px) of the centres to it (the line's thickness does not count).
double straightnessResidual_px(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> centres;
  for (int u = 0; u < grey.cols; ++u) {
    double w = 0, wv = 0;
    for (int v = 0; v < grey.rows; ++v)
      if (const int g = grey.at<uchar>(v, u) - 60; g > 0) w += g, wv += g * v;
    if (w > 0) centres.emplace_back(static_cast<float>(u), static_cast<float>(wv / w));
  }
  if (centres.size() < 20) return -1;
  cv::Vec4f l;
  cv::fitLine(centres, l, cv::DIST_L2, 0, 0.01, 0.01);
  double ss = 0;
  for (const auto& p : centres) {
    const double d = (p.x - l[2]) * l[1] - (p.y - l[3]) * l[0];
    ss += d * d;
  }
  return std::sqrt(ss / static_cast<double>(centres.size()));
}

bool hasTiming(const FrameResult& r, const std::string& stage) {
  for (const auto& [name, ms] : r.timings_ms)
    if (name == stage) return true;
  return false;
}

ParamValues paramsWithUndistort(bool on) {
  ParamValues p(&builtinParamTable());
  EXPECT_EQ(p.set("undistort.enabled", on ? 1 : 0), "");
  return p;
}
}  // namespace

TEST(UndistortStage, distortedStraightFloorLine_comesOutStraight) {
  const CameraModel cam = barrelCamera();
  cv::Mat img(cam.height, cam.width, CV_8UC3, cv::Scalar::all(40));
  // A floor line across the view, close in front of the robot (low in the
  // image, far from its centre): bent by the lens.
  cv::polylines(img, floorLinePixels(cam, 0.3, 0.3, 1.0, -1.0), false, cv::Scalar::all(255), 2, cv::LINE_AA, 4);
  const double before = straightnessResidual_px(img);
  UndistortStage stage;
  Frame f;
  f.image = img;
  f.seq = 7;
  const Frame out = stage.apply(f, cam);
  const double after = straightnessResidual_px(out.image);
  std::printf("[ figures  ] floor line residual to a fitted line: %.2f px distorted, %.2f px undistorted\n", before,
              after);
  ASSERT_GT(before, 0);
  ASSERT_GT(after, 0);
  EXPECT_GT(before, 3.0);  // the lens visibly bends it
  EXPECT_LT(after, 0.5);
  EXPECT_LT(after, before / 10);
  EXPECT_EQ(out.seq, 7u);
  EXPECT_NE(out.image.data, f.image.data);  // a new image: the input is left as it was
  // No distortion: the frame passes through untouched.
  EXPECT_EQ(stage.apply(f, undistortedCamera(cam)).image.data, f.image.data);
}

TEST(UndistortStage, off_leavesThePipelineAsBefore_on_givesTheUndistortedFrameAndGround) {
  const CameraModel cam = barrelCamera();
  // A red block on a grey floor whose base is the straight floor line x = 1 m.
  cv::Mat img(cam.height, cam.width, CV_8UC3, cv::Scalar(120, 125, 130));
  std::vector<cv::Point> base = floorLinePixels(cam, 1.0, 1.0, 0.45, -0.45);
  base.insert(base.begin(), cv::Point(base.front().x, 0));
  base.emplace_back(base.back().x, 0);
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{base}, cv::Scalar(30, 30, 200), cv::LINE_AA, 4);
  Frame f;
  f.image = img;
  for (const bool on : {false, true}) {
    Pipeline p(cam);
    std::string err;
    const auto r = p.process(f, paramsWithUndistort(on), &err);
    ASSERT_TRUE(r) << err;
    if (!on) {
      EXPECT_EQ(r->frame.image.data, f.image.data);  // the captured frame itself
      EXPECT_EQ(p.ground().camera().dist, cam.dist);
      EXPECT_FALSE(hasTiming(*r, "undistort"));
    } else {
      EXPECT_NE(r->frame.image.data, f.image.data);
      EXPECT_FALSE(p.ground().camera().hasDistortion());
      EXPECT_TRUE(hasTiming(*r, "undistort"));
    }
    // Either way the contacts along the block's base lie on the floor line x = 1 m.
    int hits = 0;
    for (const auto& c : r->seg.contacts) {
      if (!c.hit || std::abs(c.point.y_m) > 0.35) continue;
      ++hits;
      EXPECT_NEAR(c.point.x_m, 1.0, 0.06) << (on ? "on" : "off") << ", column " << c.column;
    }
    EXPECT_GT(hits, 100) << (on ? "on" : "off");
  }
}

TEST(UndistortStage, tableMeasuredOnLensPixels_isLookedUpAtTheDistortedPixel) {
  const CameraModel cam = barrelCamera();
  setGroundLut(std::make_shared<const GroundLut>(groundLutFromCamera(cam, 4)));
  const auto lut = makeGroundModel(cam, std::string("lut"));
  setGroundLut(nullptr);
  UndistortStage stage;
  const GroundModel& g = stage.ground(*lut);
  EXPECT_EQ(g.kind(), "lut");
  EXPECT_FALSE(g.camera().hasDistortion());
  const AnalyticGroundModel truth(undistortedCamera(cam));
  int checked = 0;
  for (int v = 260; v < 480; v += 40)
    for (int u = 40; u < 640; u += 60) {
      const auto a = truth.pixelToFloor(u, v), b = g.pixelToFloor(u, v);
      if (!a || !b) continue;
      ++checked;
      EXPECT_NEAR(b->range_m(), a->range_m(), 0.02 * a->range_m()) << u << "," << v;
    }
  EXPECT_GT(checked, 40);
  EXPECT_EQ(&stage.ground(*lut), &g);  // cached for the same model
}
