// Registration of a depth image to its colour camera (report_steps.hpp), for
// the depth-derived labels of real RGB-D frames whose depth is raw.
#include <cmath>

#include "report_steps.hpp"

namespace sightline::report_detail {

cv::Mat1f registerDepthToColour(const cv::Mat1f& depth, const PinholeK& dk, const PinholeK& ck, const cv::Matx33d& R,
                                const cv::Vec3d& t, const cv::Size& colourSize) {
  if (depth.empty() || colourSize.width <= 0 || colourSize.height <= 0 || !(dk.fx > 0) || !(dk.fy > 0) ||
      !(ck.fx > 0) || !(ck.fy > 0))
    return cv::Mat1f();
  cv::Mat1f out(colourSize, 0.0f);
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const double z = d[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      const cv::Vec3d p = R * cv::Vec3d((u - dk.cx) / dk.fx * z, (v - dk.cy) / dk.fy * z, z) + t;
      if (!(p[2] > 0)) continue;
      const long uc = std::lround(ck.fx * p[0] / p[2] + ck.cx), vc = std::lround(ck.fy * p[1] / p[2] + ck.cy);
      if (uc < 0 || vc < 0 || uc >= colourSize.width || vc >= colourSize.height) continue;
      float& o = out(static_cast<int>(vc), static_cast<int>(uc));
      if (o == 0.0f || p[2] < o) o = static_cast<float>(p[2]);  // the nearer surface hides the farther
    }
  }
  return out;
}

// NYU Depth v2 toolbox, camera_params.m (Silberman et al. 2012).
PinholeK nyuColourK() { return {518.85790117450188, 519.46961112127485, 325.58244941119034, 253.73616633400465}; }
PinholeK nyuDepthK() { return {582.62448167737955, 582.69103270988637, 313.04475870804731, 238.44389626620386}; }

void nyuDepthToColour(cv::Matx33d& R, cv::Vec3d& t) {
  // The toolbox maps a depth-camera point P to the colour camera by -inv(L') ... with its
  // projection's sign flip folded in: P_colour = L' P - (t_x, t_z, t_y), L the 3x3 it lists
  // row by row (a rotation of about 0.3 degrees) and the translation mostly 2.5 cm along x.
  const cv::Matx33d L(0.99997798940829263, 0.0050518419386157446, 0.0043011152014118693,   //
                      -0.0050359919480810989, 0.99998051861143999, -0.0036879781309514218,  //
                      -0.0043196624923060242, 0.0036662365748484798, 0.99998394948385538);
  R = L.t();
  t = cv::Vec3d(-0.025031875059141302, 0.00029342312935846411, -0.00066238747008330102);
}

}  // namespace sightline::report_detail
