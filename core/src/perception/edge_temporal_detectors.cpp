// Clarke (seed 003) ch. 6 (edge method) and ch. 7 (time derivative).
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

#include "edge_kernels.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/mask_kernels.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const IntParam kEdgeBlurPasses{"edge.blur_passes"};
const DoubleParam kEdgeCannyHigh{"edge.canny_high"};
const DoubleParam kEdgeCannyLow{"edge.canny_low"};
const IntParam kEdgeAnalysisWidth{"edge.analysis_width_px"};

// Variance (px^2, in full-resolution pixels) of one 3x3 Gaussian pass at
// level l of the pyramid ([1 2 1]/4: 0.5 px^2 in its own pixels) and of one
// pyrDown from level l to l+1 ([1 4 6 4 1]/16: 1 px^2 in its own pixels).
double passVariance(int level) { return 0.5 * static_cast<double>(1 << (2 * level)); }
double pyrDownVariance(int level) { return static_cast<double>(1 << (2 * level)); }
constexpr double kLevelGradientGain = 1.5;

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SIGHTLINE_EDGE_AVX2 1
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}
// Row v of the evidence, 8 columns a step: 1.0f where v <= fillRow; returns the first column left.
__attribute__((target("avx2"))) int fillRowAvx2(int v, const int* fillRow, int w, float* m) {
  const __m256i row = _mm256_set1_epi32(v), one = _mm256_castps_si256(_mm256_set1_ps(1.0f));
  int u = 0;
  for (; u + 8 <= w; u += 8) {
    const __m256i below = _mm256_cmpgt_epi32(row, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fillRow + u)));
    _mm256_storeu_ps(m + u, _mm256_castsi256_ps(_mm256_andnot_si256(below, one)));
  }
  return u;
}
#endif

}  // namespace

std::vector<ParamSpec> EdgeDetector::params() {
  const std::string g = "Edge method (Clarke ch. 6)";
  return {
      {"edge.enabled", "Edge detector", "", ParamType::Bool, 1, 0, 1, 1,
       "Use the lowest-edge-per-column method (seed 003 ch. 6) in the fusion.", g, {}},
      {"edge.blur_passes", "Blur passes", "", ParamType::Int, 8, 0, 30, 1,
       "Number of 3x3 Gaussian blurs before Canny (Clarke: 8), counted at full resolution: on a "
       "decimated image the blur is the same in full-resolution pixels.", g, {}},
      {"edge.analysis_width_px", "Analysis width", "px", ParamType::Int, 320, 0, 4096, 16,
       "The edge method runs on the image halved (pyrDown) until it is at most this wide (Clarke's "
       "images are 424x240); the lowest edge is mapped back to full-resolution rows. 0 = full resolution.",
       g, {}},
      {"edge.canny_low", "Canny low threshold", "", ParamType::Double, 20, 0, 1000, 1,
       "Hysteresis low threshold on the Sobel gradient magnitude (L1), at full resolution.", g, {}},
      {"edge.canny_high", "Canny high threshold", "", ParamType::Double, 50, 1, 1000, 1,
       "Hysteresis high threshold: an edge must reach it somewhere.", g, {}},
  };
}

void EdgeDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat& gray = *in.gray;
  // Decimate to the analysis width: the blur below and Canny cost a quarter per level.
  const int maxWidth = p.get(kEdgeAnalysisWidth);
  const cv::Mat* src = &gray;
  int level = 0;
  double variance = 0;  // of the smoothing so far, in full-resolution px^2
  while (maxWidth > 0 && src->cols > maxWidth && src->cols >= 32 && src->rows >= 32) {
    cv::Mat& dst = pyramid_[level % 2];
    thread_local PyrScratch pyr;
    pyrDownEven(*src, dst, pyr);
    variance += pyrDownVariance(level);
    src = &dst;
    ++level;
  }
  // The rest of the requested blur, in 3x3 passes at this level (rounded).
  const double wanted = p.get(kEdgeBlurPasses) * passVariance(0);
  const int passes = std::max(0, static_cast<int>(std::lround((wanted - variance) / passVariance(level))));
  for (int i = 0; i < passes; ++i) {  // ping-pong: the passes do not allocate
    cv::Mat& dst = (i % 2 == 0) ? blurA_ : blurB_;
    thread_local std::vector<ushort> rowSums;
    if (src->type() == CV_8UC1 && !src->empty()) blur3(*src, dst, rowSums);
    else cv::GaussianBlur(*src, dst, cv::Size(3, 3), 0, 0, cv::BORDER_REPLICATE);
    src = &dst;
  }
  // The thresholds are given for full resolution. Halving the image doubles a
  // sharp step's per-pixel gradient but less for edges blurred over several
  // pixels; a gain of 1.5 per level reproduced the full-resolution lowest edges
  // (floor IoU and contact range to 0.001 on ten simulator scenarios).
  const double gain = std::pow(kLevelGradientGain, level);
  double lo = p.get(kEdgeCannyLow) * gain, hi = p.get(kEdgeCannyHigh) * gain;
  if (lo > hi) std::swap(lo, hi);
  thread_local CannyScratch canny;
  cannyL1(*src, lo, hi, edges_, canny);

  // Lowest edge row per column at the analysis level, then per full-resolution
  // column the nearer (lower) of the two level columns it lies between, mapped
  // to the full-resolution row at the centre of that level row's sample.
  const int wl = edges_.cols, hl = edges_.rows;
  lowest_.assign(static_cast<size_t>(wl), -1);
  int remaining = wl;
  for (int v = hl - 1; v >= 0 && remaining > 0; --v) {
    const uchar* e = edges_.ptr<uchar>(v);
    for (int u = 0; u < wl; ++u)
      if (e[u] && lowest_[u] < 0) {
        lowest_[u] = v;
        --remaining;
      }
  }
  const int w = gray.cols, h = gray.rows, scale = 1 << level;
  fillRow_.assign(static_cast<size_t>(w), -1);
  int columnsWithEdge = 0;
  for (int u = 0; u < w; ++u) {
    const int a = std::min(u / scale, wl - 1), b = std::min((u + scale - 1) / scale, wl - 1);
    const int r = std::max(lowest_[a], lowest_[b]);
    fillRow_[u] = r < 0 ? -1 : std::min(h - 1, r * scale);
    columnsWithEdge += r >= 0;
  }
  // Everything at or above the lowest edge is obstacle.
  out.map.create(h, w);
  const cv::v_float32x4 one = cv::v_setall_f32(1.0f);
  for (int v = 0; v < h; ++v) {
    float* m = out.map.ptr<float>(v);
    const cv::v_int32x4 row = cv::v_setall_s32(v);
    int u = 0;
#ifdef SIGHTLINE_EDGE_AVX2
    if (cpuHasAvx2()) u = fillRowAvx2(v, fillRow_.data(), w, m);
#endif
    for (; u + 4 <= w; u += 4)  // 4 columns at a time: all-ones lanes where v <= fillRow
      cv::v_store(m + u, cv::v_reinterpret_as_f32(cv::v_reinterpret_as_s32(one) & (row <= cv::v_load(fillRow_.data() + u))));
    for (; u < w; ++u) m[u] = v <= fillRow_[u] ? 1.0f : 0.0f;
  }
  out.diagnostics.clear();
  out.diagnostics["columns_with_edge"] = columnsWithEdge;
  out.diagnostics["analysis_level"] = level;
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
  // absdiff, threshold and the conversion to [0,1] in one pass (mask_kernels.hpp).
  const int changed = changedPixels(gray, *in.previousGray, in.params->get("temporal.threshold"), out.map);
  out.diagnostics["first_frame"] = 0;
  out.diagnostics["changed_fraction"] = static_cast<double>(changed) / static_cast<double>(gray.total());
}

}  // namespace sightline
