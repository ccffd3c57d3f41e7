// Clarke (seed 003) ch. 6 (edge method) and ch. 7 (time derivative).
#include <opencv2/imgproc.hpp>

#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const IntParam kEdgeBlurPasses{"edge.blur_passes"};
const DoubleParam kEdgeCannyHigh{"edge.canny_high"};
const DoubleParam kEdgeCannyLow{"edge.canny_low"};
}  // namespace

std::vector<ParamSpec> EdgeDetector::params() {
  const std::string g = "Edge method (Clarke ch. 6)";
  return {
      {"edge.enabled", "Edge detector", "", ParamType::Bool, 1, 0, 1, 1,
       "Use the lowest-edge-per-column method (seed 003 ch. 6) in the fusion.", g, {}},
      {"edge.blur_passes", "Blur passes", "", ParamType::Int, 8, 0, 30, 1,
       "Number of 3x3 Gaussian blurs before Canny (Clarke: 8).", g, {}},
      {"edge.canny_low", "Canny low threshold", "", ParamType::Double, 20, 0, 1000, 1,
       "Hysteresis low threshold on the Sobel gradient magnitude (L1).", g, {}},
      {"edge.canny_high", "Canny high threshold", "", ParamType::Double, 50, 1, 1000, 1,
       "Hysteresis high threshold: an edge must reach it somewhere.", g, {}},
  };
}

void EdgeDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat& gray = *in.gray;
  const int passes = p.get(kEdgeBlurPasses);
  // Ping-pong between two buffers so the passes do not allocate.
  const cv::Mat* src = &gray;
  for (int i = 0; i < passes; ++i) {
    cv::Mat& dst = (i % 2 == 0) ? blurA_ : blurB_;
    cv::GaussianBlur(*src, dst, cv::Size(3, 3), 0, 0, cv::BORDER_REPLICATE);
    src = &dst;
  }
  double lo = p.get(kEdgeCannyLow), hi = p.get(kEdgeCannyHigh);
  if (lo > hi) std::swap(lo, hi);
  cv::Canny(*src, edges_, lo, hi, 3, false);

  // Per column, everything at or above the lowest edge pixel is obstacle: a
  // cumulative OR from the bottom row up (row-major, so it vectorises).
  filled_.create(gray.size());
  const int w = gray.cols;
  std::copy_n(edges_.ptr<uchar>(gray.rows - 1), w, filled_.ptr<uchar>(gray.rows - 1));
  for (int v = gray.rows - 2; v >= 0; --v) {
    const uchar* e = edges_.ptr<uchar>(v);
    const uchar* below = filled_.ptr<uchar>(v + 1);
    uchar* f = filled_.ptr<uchar>(v);
    for (int u = 0; u < w; ++u) f[u] = e[u] | below[u];
  }
  filled_.convertTo(out.map, CV_32F, 1.0 / 255.0);
  out.diagnostics.clear();
  int columnsWithEdge = 0;
  const uchar* top = filled_.ptr<uchar>(0);
  for (int u = 0; u < w; ++u) columnsWithEdge += top[u] != 0;
  out.diagnostics["columns_with_edge"] = columnsWithEdge;
}

std::vector<ParamSpec> TemporalDetector::params() {
  const std::string g = "Time derivative (Clarke ch. 7)";
  return {
      {"temporal.enabled", "Time derivative", "", ParamType::Bool, 1, 0, 1, 1,
       "Use the difference of consecutive grey frames (seed 003 ch. 7) in the fusion.", g, {}},
      {"temporal.threshold", "Difference threshold", "grey levels", ParamType::Double, 25, 0, 255, 1,
       "A pixel whose grey value changed by more than this between frames is evidence of an obstacle.", g, {}},
  };
}

void TemporalDetector::detect(const DetectorInput& in, Evidence& out) {
  const cv::Mat& gray = *in.gray;
  out.diagnostics.clear();
  if (!in.previousGray || in.previousGray->empty() || in.previousGray->size() != gray.size()) {
    out.map.create(gray.size());
    out.map.setTo(0);
    out.diagnostics["first_frame"] = 1;
    return;
  }
  cv::absdiff(gray, *in.previousGray, diff_);
  cv::threshold(diff_, diff_, in.params->get("temporal.threshold"), 255, cv::THRESH_BINARY);
  diff_.convertTo(out.map, CV_32F, 1.0 / 255.0);
  out.diagnostics["first_frame"] = 0;
  out.diagnostics["changed_fraction"] = static_cast<double>(cv::countNonZero(diff_)) / static_cast<double>(diff_.total());
}

}  // namespace sightline
