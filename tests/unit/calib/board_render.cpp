#include "board_render.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace sightline::calib::test {

BoardRenderer::BoardRenderer(const CameraModel& cam, int supersample) : cam_(cam), ss_(supersample) {
  const int W = cam.width * ss_, H = cam.height * ss_;
  std::vector<cv::Point2d> px;
  px.reserve(static_cast<size_t>(W) * H);
  // Sample (U, V) of the fine grid sits at ((U + 0.5) / ss - 0.5) in pixel units.
  for (int V = 0; V < H; ++V)
    for (int U = 0; U < W; ++U) px.emplace_back((U + 0.5) / ss_ - 0.5, (V + 0.5) / ss_ - 0.5);
  // More iterations than CameraModel's 20: the image corners of a strongly
  // distorted lens need them for an exact render.
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Vec<double, 5> D(cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3], cam.dist[4]);
  cv::undistortPoints(px, rays_, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
}

cv::Mat BoardRenderer::render(const BoardSpec& b, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) const {
  const int W = cam_.width * ss_, H = cam_.height * ss_;
  cv::Mat1b fine(H, W, uchar(128));
  const Eigen::Vector3d n = R.col(2);
  const double nt = n.dot(t), s = b.square_m;
  for (int V = 0; V < H; ++V) {
    uchar* row = fine.ptr<uchar>(V);
    for (int U = 0; U < W; ++U) {
      const cv::Point2d& r = rays_[static_cast<size_t>(V) * W + U];
      const Eigen::Vector3d d(r.x, r.y, 1.0);
      const double nd = n.dot(d);
      if (std::abs(nd) < 1e-12) continue;
      const double k = nt / nd;
      if (k <= 0) continue;
      const Eigen::Vector3d p = R.transpose() * (k * d - t);
      const double i = std::floor(p.x() / s) + 1, j = std::floor(p.y() / s) + 1;
      if (i < -1 || j < -1 || i > b.cols + 1 || j > b.rows + 1) continue;
      const bool margin = i < 0 || j < 0 || i > b.cols || j > b.rows;
      const bool black = !margin && (static_cast<long>(i + j) % 2 == 0);
      row[U] = black ? 20 : 235;
    }
  }
  cv::Mat1b out;
  cv::resize(fine, out, {cam_.width, cam_.height}, 0, 0, cv::INTER_AREA);
  cv::Mat bgr;
  cv::cvtColor(out, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat BoardRenderer::renderPicture(const BoardSpec& b, const cv::Mat& picture, int pxPerSquare,
                                     const Eigen::Matrix3d& R, const Eigen::Vector3d& t) const {
  const int W = cam_.width * ss_, H = cam_.height * ss_;
  cv::Mat1f u(H, W, -1.f), v(H, W, -1.f);
  const Eigen::Vector3d n = R.col(2);
  const double nt = n.dot(t);
  // Inner corner (0, 0) sits two squares in (margin + first square); a
  // texel's centre is at +0.5.
  const double texelsPerM = pxPerSquare / b.square_m, origin = 2.0 * pxPerSquare - 0.5;
  for (int V = 0; V < H; ++V)
    for (int U = 0; U < W; ++U) {
      const cv::Point2d& r = rays_[static_cast<size_t>(V) * W + U];
      const Eigen::Vector3d d(r.x, r.y, 1.0);
      const double nd = n.dot(d);
      if (std::abs(nd) < 1e-12 || nt / nd <= 0) continue;
      const Eigen::Vector3d p = R.transpose() * ((nt / nd) * d - t);
      u(V, U) = static_cast<float>(origin + p.x() * texelsPerM);
      v(V, U) = static_cast<float>(origin + p.y() * texelsPerM);
    }
  cv::Mat grey = picture.channels() == 1 ? picture : cv::Mat();
  if (grey.empty()) cv::cvtColor(picture, grey, cv::COLOR_BGR2GRAY);
  cv::Mat fine, out, bgr;
  cv::remap(grey, fine, u, v, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  cv::resize(fine, out, {cam_.width, cam_.height}, 0, 0, cv::INTER_AREA);
  cv::cvtColor(out, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat BoardRenderer::renderOnFloor(const BoardSpec& b, const Eigen::Matrix3d& R_rb, const Eigen::Vector3d& t_rb) const {
  const Eigen::Matrix3d R_rc = cam_.robotFromCamera();
  const Eigen::Vector3d c = cam_.positionInRobot();
  return render(b, R_rc.transpose() * R_rb, R_rc.transpose() * (t_rb - c));
}

CameraModel intrinsicsTestCamera() {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 520;
  c.fy = 518;
  c.cx = 326;
  c.cy = 236;
  c.dist = {-0.22, 0.06, 0.001, -0.0008, 0.0};
  return c;
}

const std::vector<BoardPose>& calibrationPoses() {
  static const std::vector<BoardPose> p = {
      {0, 0, 0, 0, 0.45},          {25, 0, 0, 0, 0.45},         {-25, 0, 0, 0, 0.45},
      {0, 25, 0, 0, 0.45},         {0, -25, 0, 0, 0.45},        {15, 15, -0.09, -0.06, 0.4},
      {-15, 15, 0.09, -0.06, 0.4}, {15, -15, -0.09, 0.06, 0.4}, {-15, -15, 0.09, 0.06, 0.4},
      {10, -20, 0, 0, 0.3},        {0, 0, 0.12, 0.08, 0.6},     {0, 0, -0.12, -0.08, 0.6},
  };
  return p;
}

cv::Mat renderPose(const BoardRenderer& r, const BoardSpec& b, const BoardPose& p) {
  const double k = M_PI / 180;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(p.ax_deg * k, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(p.ay_deg * k, Eigen::Vector3d::UnitY()))
                                .matrix();
  const cv::Size n = b.patternSize();
  const Eigen::Vector3d half((n.width - 1) * b.square_m / 2, (n.height - 1) * b.square_m / 2, 0);
  const Eigen::Vector3d t = Eigen::Vector3d(p.cx_m, p.cy_m, p.z_m) - R * half;
  if (b.kind == BoardKind::Charuco) {
    constexpr int kPxPerSquare = 64;
    static thread_local std::string drawnFor;
    static thread_local cv::Mat picture;
    if (drawnFor != b.text()) picture = drawBoard(b, kPxPerSquare), drawnFor = b.text();
    return r.renderPicture(b, picture, kPxPerSquare, R, t);
  }
  return r.render(b, R, t);
}

}  // namespace sightline::calib::test
