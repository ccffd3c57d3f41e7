// The GroundModel interface: the per-pixel table agrees with pixelToFloor for
// any implementation, the factory follows `ground.model`, and pixel
// undistortion through cv::undistortPoints agrees with the textbook
// fixed-point inverse it replaced.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sightline/geometry/ground_model.hpp"

using namespace sightline;

namespace {

CameraModel distortedCamera() {
  CameraModel c = CameraModel::withFov(320, 240, 90, Mount{0.15, 25, 2, -3, 0.05, 0.01});
  c.dist = {-0.28, 0.09, 0.001, -0.0015, -0.012};  // a wide hobby lens
  return c;
}

// The fixed-point inverse of the plumb_bob model that CameraModel used before.
Eigen::Vector2d referenceUndistort(const CameraModel& c, double u, double v) {
  const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
  const double k1 = c.dist[0], k2 = c.dist[1], p1 = c.dist[2], p2 = c.dist[3], k3 = c.dist[4];
  double x = xd, y = yd;
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

// A second implementation: the analytic model's geometry through the generic
// per-pixel table builder, as a lookup-table model would use it.
class PlaneModel final : public GroundModel {
 public:
  explicit PlaneModel(const CameraModel& c) : GroundModel(c), a_(c) { buildTable(); }
  std::string kind() const override { return "plane_test"; }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override { return a_.pixelToFloor(u, v); }
  std::optional<Eigen::Vector2d> floorToPixel(double x, double y) const override { return a_.floorToPixel(x, y); }

 private:
  AnalyticGroundModel a_;
};

}  // namespace

TEST(CameraModel, undistortPixel_agreesWithFixedPointReference) {
  // Where the fixed-point iteration converges (its result distorts back onto
  // the pixel) both agree; in the far corners of this strong lens neither
  // converges and OpenCV gives up earlier, so those pixels are not compared.
  const CameraModel c = distortedCamera();
  double worst = 0;
  int compared = 0, total = 0;
  for (int v = 0; v < c.height; v += 7)
    for (int u = 0; u < c.width; u += 7) {
      ++total;
      const Eigen::Vector2d b = referenceUndistort(c, u, v);
      if ((c.distortNormalized(b) - Eigen::Vector2d(u, v)).norm() > 1e-6) continue;
      ++compared;
      const Eigen::Vector2d a = c.undistortPixel({double(u), double(v)});
      worst = std::max(worst, (a - b).norm());
    }
  EXPECT_GT(compared, total * 3 / 4);
  EXPECT_LT(worst, 1e-9);
}

TEST(CameraModel, undistortPixels_invertsDistortion) {
  const CameraModel c = distortedCamera();
  std::vector<cv::Point2d> px;
  std::vector<Eigen::Vector2d> truth;
  for (double x = -0.5; x <= 0.5; x += 0.1)
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      truth.emplace_back(x, y);
      const Eigen::Vector2d d = c.distortNormalized({x, y});
      px.emplace_back(d.x(), d.y());
    }
  const auto xn = c.undistortPixels(px);
  ASSERT_EQ(xn.size(), px.size());
  for (size_t i = 0; i < xn.size(); ++i) {
    EXPECT_NEAR(xn[i].x, truth[i].x(), 1e-6);
    EXPECT_NEAR(xn[i].y, truth[i].y(), 1e-6);
  }
}

TEST(GroundModel, table_matchesPixelToFloor_forDistortedCamera) {
  const CameraModel c = distortedCamera();
  const AnalyticGroundModel g(c);
  int floor = 0;
  for (int v = 0; v < c.height; v += 5)
    for (int u = 0; u < c.width; u += 5) {
      const auto f = g.pixelToFloor(u, v);
      ASSERT_EQ(f.has_value(), g.seesFloor(u, v)) << u << "," << v;
      EXPECT_EQ(g.floorVisible()(v, u), f ? 255 : 0);
      if (!f) continue;
      ++floor;
      EXPECT_NEAR(g.floorAtPixel(u, v).x_m, f->x_m, 1e-9);
      EXPECT_NEAR(g.floorAtPixel(u, v).y_m, f->y_m, 1e-9);
      EXPECT_NEAR(g.rangeAtPixel(u, v), f->range_m(), 1e-5 * f->range_m());
      EXPECT_NEAR(g.bearingAtPixel(u, v), f->bearing_rad(), 1e-5);
    }
  EXPECT_GT(floor, 100);
}

TEST(GroundModel, genericTable_equalsAnalyticTable_andHorizonIsFirstFloorRow) {
  CameraModel c = CameraModel::withFov(160, 120, 60, Mount{0.2, 3, 0, 0, 0, 0});
  const AnalyticGroundModel a(c);
  const PlaneModel p(c);
  EXPECT_NE(a.id(), p.id());
  EXPECT_EQ(p.kind(), "plane_test");
  for (int u = 0; u < c.width; ++u) {
    EXPECT_EQ(a.horizonRow()[u], p.horizonRow()[u]);
    const int h = p.horizonRow()[u];
    ASSERT_LT(h, c.height);
    ASSERT_GT(h, 0);  // pitched 3 deg down, 60 deg FOV: the horizon is inside the image
    EXPECT_FALSE(p.seesFloor(u, h - 1));
    for (int v = h; v < c.height; ++v) ASSERT_TRUE(p.seesFloor(u, v));
  }
  EXPECT_EQ(cv::countNonZero(a.floorVisible() != p.floorVisible()), 0);
}

TEST(GroundModel, factory_followsParameter_andRejectsUnknownModel) {
  ParamTable t(groundParams());
  ParamValues v(&t);
  const CameraModel c = CameraModel::withFov(64, 48, 60);
  auto g = makeGroundModel(c, v);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->kind(), "analytic");
  EXPECT_EQ(g->width(), 64);
  EXPECT_EQ(g->height(), 48);
  EXPECT_THROW(makeGroundModel(c, std::string("four_spot_typo")), std::invalid_argument);
  EXPECT_NE(v.setFromString("ground.model", "nonsense"), "");
}
