#include "safe_region_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

#include "colour_stats.hpp"
#include "sightline/perception/detectors.hpp"

namespace sightline::detail {
namespace {

constexpr int kHalf = 2;       // half-resolution rows averaged on each side of a step
constexpr int kTolerance = 2;  // half-resolution rows between a column's step and the line

struct ColumnStep {
  int u, v, sign;
};

// Per searched half column, the row of the strongest step between the kHalf
// rows above and the kHalf rows below (a ridge — grout, tape — has the same
// surface on both sides and no step); only steps of at least minStep grey levels.
void columnSteps(const cv::Mat1b& img, int r0, int r1, const std::vector<int>& colTop, double minStep,
                 std::vector<ColumnStep>& steps, int& searched, std::vector<int>& colSum) {
  const int n = r1 - r0;
  steps.clear();
  searched = 0;
  if (n < 2 * kHalf + 2) return;
  colSum.assign(static_cast<size_t>(n) + 1, 0);
  const int minD = static_cast<int>(std::ceil(minStep * kHalf));
  thread_local cv::Mat1b columns;  // the searched rows transposed: a column is a contiguous row
  cv::transpose(img.rowRange(r0, r1), columns);
  for (int u = 0; u < img.cols; ++u) {
    if (colTop[static_cast<size_t>(u)] > r0) continue;  // the horizon lies inside the searched rows
    ++searched;
    const uchar* c = columns.ptr<uchar>(u);
    for (int i = 0; i < n; ++i) colSum[static_cast<size_t>(i) + 1] = colSum[static_cast<size_t>(i)] + c[i];
    int best = 0, bestV = -1;
    for (int i = kHalf; i + kHalf < n; ++i) {
      const int above = colSum[static_cast<size_t>(i)] - colSum[static_cast<size_t>(i - kHalf)];
      const int below = colSum[static_cast<size_t>(i + kHalf + 1)] - colSum[static_cast<size_t>(i + 1)];
      const int d = above - below;
      if (std::abs(d) > std::abs(best)) {
        best = d;
        bestV = r0 + i;
      }
    }
    if (bestV >= 0 && std::abs(best) >= minD) steps.push_back({u, bestV, best > 0 ? 1 : -1});
  }
}

// Grey-level morphology with a line of kRidgeHalf pixels, the window clamped
// to the image (what OpenCV's erode / dilate give with BORDER_REPLICATE, to
// the bit), without its filter engine: at half resolution a frame's eight
// passes cost less than one OpenCV call's set-up and border copies.
constexpr int kReach = kRidgeHalf / 2;

template <bool kMax>
uchar pick(uchar a, uchar b) {
  return kMax ? std::max(a, b) : std::min(a, b);
}
#if CV_SIMD128
template <bool kMax>
cv::v_uint8x16 pick(const cv::v_uint8x16& a, const cv::v_uint8x16& b) {
  return kMax ? cv::v_max(a, b) : cv::v_min(a, b);
}
#endif

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SIGHTLINE_RIDGE_AVX2 1
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}
template <bool kMax>
__attribute__((target("avx2"))) inline __m256i pick32(__m256i a, __m256i b) {
  return kMax ? _mm256_max_epu8(a, b) : _mm256_min_epu8(a, b);
}
__attribute__((target("avx2"))) inline __m256i at32(const uchar* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
// 32 columns a step of a full window of rows (kRidgeHalf pointers); returns the first column left.
template <bool kMax>
__attribute__((target("avx2"))) int columnsAvx2(const uchar* const* rows, uchar* d, int C) {
  int u = 0;
  for (; u + 32 <= C; u += 32) {
    const __m256i a = pick32<kMax>(at32(rows[0] + u), at32(rows[1] + u));
    const __m256i b = pick32<kMax>(at32(rows[2] + u), at32(rows[3] + u));
    const __m256i c = pick32<kMax>(at32(rows[4] + u), at32(rows[5] + u));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + u),
                        pick32<kMax>(pick32<kMax>(a, b), pick32<kMax>(c, at32(rows[6] + u))));
  }
  return u;
}
// 32 columns a step along a padded row (kReach extra pixels each side); returns the first column left.
template <bool kMax>
__attribute__((target("avx2"))) int rowAvx2(const uchar* p, uchar* d, int C) {
  int u = 0;
  for (; u + 32 <= C; u += 32) {
    const __m256i a = pick32<kMax>(at32(p + u), at32(p + u + 1));
    const __m256i b = pick32<kMax>(at32(p + u + 2), at32(p + u + 3));
    const __m256i c = pick32<kMax>(at32(p + u + 4), at32(p + u + 5));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + u),
                        pick32<kMax>(pick32<kMax>(a, b), pick32<kMax>(c, at32(p + u + 6))));
  }
  return u;
}
#endif

// dst(v, u) = max (or min) of src(v - kReach .. v + kReach, u), rows clamped.
template <bool kMax>
void slideAlongColumns(const cv::Mat1b& src, cv::Mat1b& dst) {
  const int R = src.rows, C = src.cols;
  dst.create(R, C);
  for (int v = 0; v < R; ++v) {
    const int lo = std::max(0, v - kReach), n = std::min(R - 1, v + kReach) - lo + 1;
    const uchar* rows[kRidgeHalf];
    for (int k = 0; k < n; ++k) rows[k] = src.ptr<uchar>(lo + k);
    uchar* d = dst.ptr<uchar>(v);
    int u = 0;
#ifdef SIGHTLINE_RIDGE_AVX2
    if (n == kRidgeHalf && cpuHasAvx2()) u = columnsAvx2<kMax>(rows, d, C);
#endif
#if CV_SIMD128
    if (n == kRidgeHalf) {  // every row but the first and last kReach: the window unrolled
      for (; u + 16 <= C; u += 16) {
        const cv::v_uint8x16 a = pick<kMax>(cv::v_load(rows[0] + u), cv::v_load(rows[1] + u));
        const cv::v_uint8x16 b = pick<kMax>(cv::v_load(rows[2] + u), cv::v_load(rows[3] + u));
        const cv::v_uint8x16 c = pick<kMax>(cv::v_load(rows[4] + u), cv::v_load(rows[5] + u));
        cv::v_store(d + u, pick<kMax>(pick<kMax>(a, b), pick<kMax>(c, cv::v_load(rows[6] + u))));
      }
    } else {
      for (; u + 16 <= C; u += 16) {
        cv::v_uint8x16 a = cv::v_load(rows[0] + u);
        for (int k = 1; k < n; ++k) a = pick<kMax>(a, cv::v_load(rows[k] + u));
        cv::v_store(d + u, a);
      }
    }
#endif
    for (; u < C; ++u) {
      uchar a = rows[0][u];
      for (int k = 1; k < n; ++k) a = pick<kMax>(a, rows[k][u]);
      d[u] = a;
    }
  }
}

// dst(v, u) = max (or min) of src(v, u - kReach .. u + kReach), columns clamped.
template <bool kMax>
void slideAlongRows(const cv::Mat1b& src, cv::Mat1b& dst) {
  const int R = src.rows, C = src.cols;
  dst.create(R, C);
  if (C == 0) return;
  thread_local std::vector<uchar> padded;  // a row with kReach copies of its end pixels on each side
  padded.resize(static_cast<size_t>(C) + 2 * kReach);
  uchar* p = padded.data();
  for (int v = 0; v < R; ++v) {
    const uchar* s = src.ptr<uchar>(v);
    std::memset(p, s[0], kReach);
    std::memcpy(p + kReach, s, static_cast<size_t>(C));
    std::memset(p + kReach + C, s[C - 1], kReach);
    uchar* d = dst.ptr<uchar>(v);
    int u = 0;
#ifdef SIGHTLINE_RIDGE_AVX2
    if (cpuHasAvx2()) u = rowAvx2<kMax>(p, d, C);
#endif
#if CV_SIMD128
    for (; u + 16 <= C; u += 16) {
      const cv::v_uint8x16 a = pick<kMax>(cv::v_load(p + u), cv::v_load(p + u + 1));
      const cv::v_uint8x16 b = pick<kMax>(cv::v_load(p + u + 2), cv::v_load(p + u + 3));
      const cv::v_uint8x16 c = pick<kMax>(cv::v_load(p + u + 4), cv::v_load(p + u + 5));
      cv::v_store(d + u, pick<kMax>(pick<kMax>(a, b), pick<kMax>(c, cv::v_load(p + u + 6))));
    }
#endif
    for (; u < C; ++u) {
      uchar a = p[u];
      for (int k = 1; k < kRidgeHalf; ++k) a = pick<kMax>(a, p[u + k]);
      d[u] = a;
    }
  }
}

int countInliers(const std::vector<ColumnStep>& steps, double a, double b, int sign) {
  int c = 0;
  for (const auto& s : steps) c += s.sign == sign && std::fabs(a + b * s.u - s.v) <= kTolerance;
  return c;
}

}  // namespace

int ridgeFreeHalf(const cv::Mat1b& gray, const std::vector<int>& horizonRow, cv::Mat1b& half, cv::Mat1b& tmp) {
  int top = gray.rows;
  for (int u = 0; u < gray.cols; ++u) top = std::min(top, horizonRow.empty() ? 0 : horizonRow[u] - kAboveHorizon);
  top = std::clamp(top, 0, std::max(0, gray.rows - 2)) & ~1;
  cv::resize(gray.rowRange(top, gray.rows), half, {}, 0.5, 0.5, cv::INTER_AREA);
  // Closings (dilate, erode) then openings (erode, dilate) with a 1 x 7 and a
  // 7 x 1 line: morphologyEx(MORPH_CLOSE / MORPH_OPEN, BORDER_REPLICATE).
  slideAlongColumns<true>(half, tmp);
  slideAlongColumns<false>(tmp, half);
  slideAlongRows<true>(half, tmp);
  slideAlongRows<false>(tmp, half);
  slideAlongColumns<false>(half, tmp);
  slideAlongColumns<true>(tmp, half);
  slideAlongRows<false>(half, tmp);
  slideAlongRows<true>(tmp, half);
  return top;
}

SafeRegionLine findSafeRegionLine(const cv::Mat1b& half, int top, const std::vector<int>& horizonRow,
                                  const SafeRegionCheckOptions& opt, std::vector<int>& sums) {
  SafeRegionLine line;
  std::vector<ColumnStep> steps;
  int searched = 0;
  std::vector<int> colTop(static_cast<size_t>(half.cols), 0);
  for (int u = 0; u < half.cols && !horizonRow.empty(); ++u) {
    const size_t uf = static_cast<size_t>(std::min(2 * u + 1, static_cast<int>(horizonRow.size()) - 1));
    colTop[static_cast<size_t>(u)] = std::max(0, (std::max(horizonRow[uf], horizonRow[uf - (uf > 0)]) - top + 1) / 2);
  }
  const int r0 = std::clamp((opt.searchTop - top) / 2, 0, half.rows), r1 = std::clamp((opt.searchBottom - top) / 2, 0, half.rows);
  columnSteps(half, r0, r1, colTop, opt.minStep, steps, searched, sums);
  if (searched == 0 || steps.size() < static_cast<size_t>(opt.minCoverage * searched)) return line;
  // Two-point hypotheses from a fixed sequence of pairs (deterministic), the
  // one with the most same-signed columns within kTolerance rows kept.
  std::uint32_t state = 0x9e3779b9u;
  auto next = [&state](size_t n) {
    state = state * 1664525u + 1013904223u;
    return static_cast<size_t>((state >> 8) % n);
  };
  int bestCount = 0;
  double bestA = 0, bestB = 0;
  int bestSign = 1;
  for (int it = 0; it < 64; ++it) {
    const ColumnStep& p = steps[next(steps.size())];
    const ColumnStep& q = steps[next(steps.size())];
    if (p.u == q.u || p.sign != q.sign) continue;
    const double b = static_cast<double>(q.v - p.v) / (q.u - p.u);
    if (std::fabs(b) > opt.maxSlope) continue;
    const double a = p.v - b * p.u;
    const int c = countInliers(steps, a, b, p.sign);
    if (c > bestCount) {
      bestCount = c;
      bestA = a;
      bestB = b;
      bestSign = p.sign;
    }
  }
  if (bestCount < opt.minCoverage * searched) return line;
  // Least squares over the inliers.
  double su = 0, sv = 0, suu = 0, suv = 0;
  int m = 0;
  for (const auto& s : steps) {
    if (s.sign != bestSign || std::fabs(bestA + bestB * s.u - s.v) > kTolerance) continue;
    su += s.u;
    sv += s.v;
    suu += static_cast<double>(s.u) * s.u;
    suv += static_cast<double>(s.u) * s.v;
    ++m;
  }
  const double den = m * suu - su * su;
  const double bh = den > 0 ? (m * suv - su * sv) / den : 0.0, ah = (sv - bh * su) / m;
  // Half (u', v') to full: u = 2 u' (+ 0.5), v = 2 v' + top (+ 0.5).
  line.b = bh;
  line.a = 2 * ah + top + 0.5 - 0.5 * bh;
  line.coverage = static_cast<double>(m) / searched;
  line.found = std::fabs(line.b) <= opt.maxSlope;
  return line;
}

}  // namespace sightline::detail

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const BoolParam kColourRegionCheck{"colour.region_check"};
const DoubleParam kColourRegionCheckStep{"colour.region_check_step"};
const DoubleParam kColourRegionCheckCoverage{"colour.region_check_coverage"};
const DoubleParam kColourShadowRatio{"colour.shadow_ratio"};
const DoubleParam kColourGuardFraction{"colour.guard_fraction"};
}  // namespace

using namespace detail;

bool ColourDetector::checkRegion(const DetectorInput& in, const cv::Mat& src8, ColourFloorModel::Space s, float maxD,
                                 RegionStats& beyond) {
  const ParamValues& p = *in.params;
  beyond = RegionStats{};
  if (!p.get(kColourRegionCheck) || ridgeHalf_.empty() || regionBox_.empty()) return false;
  const int W = src8.cols, H = src8.rows;
  // A band that still looks like the floor learned before is floor (a seam
  // between tiles of two shades is a step too): the check is for the first
  // frames, and for a band that has stopped looking like the floor.
  if (model_.valid && model_.space == s && model_.meanMap.empty()) {
    float l[3][256];
    fillLut(l, model_.mean, model_.variance, s, static_cast<float>(p.get(kColourShadowRatio)));
    int n = 0, unlike = 0;
    for (int v = regionBox_.y; v < regionBox_.y + regionBox_.height; v += 2) {
      const uchar* rg = region_.ptr<uchar>(v);
      const uchar* q = src8.ptr<uchar>(v);
      for (int u = regionBox_.x; u < regionBox_.x + regionBox_.width; u += 2) {
        if (!rg[u]) continue;  // a trapezoid's box holds pixels outside it
        ++n;
        unlike += l[0][q[3 * u]] + l[1][q[3 * u + 1]] + l[2][q[3 * u + 2]] > maxD;
      }
    }
    if (unlike <= p.get(kColourGuardFraction) * n) return false;
  }
  static const std::vector<int> kNoHorizon;
  const bool g = in.ground && in.ground->width() == W && in.ground->height() == H;
  const std::vector<int>& horizon = g ? in.ground->horizonRow() : kNoHorizon;
  detail::SafeRegionCheckOptions o;
  o.searchTop = std::max(0, regionBox_.y - 2 * regionBox_.height);
  // Down to the middle of the band: an edge lower than that is the base of
  // something beyond a sliver of floor (a wall beside the robot), not the top
  // of what fills the band.
  o.searchBottom = regionBox_.y + regionBox_.height / 2;
  o.minStep = p.get(kColourRegionCheckStep);
  o.minCoverage = p.get(kColourRegionCheckCoverage);
  const detail::SafeRegionLine line = detail::findSafeRegionLine(ridgeHalf_, ridgeTop_, horizon, o, checkSums_);
  if (!line.found) return false;
  lineA_ = line.a;
  lineB_ = line.b;
  // The strip beyond the edge, as high as the band, kept below the horizon.
  strip_.create(H, W);
  strip_.setTo(0);
  int top = H, bottom = 0;
  for (int u = 0; u < W; ++u) {
    const int end = std::min(line.rowAt(u) - 6, H);
    const int h0 = horizon.empty() ? 0 : horizon[static_cast<size_t>(u)] + 4;
    const int begin = std::max({end - regionBox_.height, h0, 0});
    for (int v = begin; v < end; ++v) strip_(v, u) = 255;
    if (begin < end) top = std::min(top, begin), bottom = std::max(bottom, end);
  }
  // Nothing beyond, or no horizon to test it against: not known to be blocked.
  if (top >= bottom || horizon.empty()) return false;
  const cv::Rect box(0, top, W, bottom - top);
  regionStats8(src8, strip_, box, s, beyond.mean, beyond.var, beyond.count);
  // A surface that reaches above the horizon is upright (the wall beyond a
  // floor band), not floor: then nothing is learned from it.
  float l[3][256];
  fillLut(l, beyond.mean, beyond.var, s, static_cast<float>(p.get(kColourShadowRatio)));
  int tested = 0, same = 0;
  for (int u = 0; u < W; u += 2) {
    const int h = horizon[static_cast<size_t>(u)];
    for (int v = std::max(0, h - 12); v < std::min(h - 4, H); ++v, ++tested) {
      const uchar* q = src8.ptr<uchar>(v) + 3 * u;
      same += l[0][q[0]] + l[1][q[1]] + l[2][q[2]] <= maxD;
    }
  }
  // Blocked only when the surface beyond the edge is floor: when it rises above
  // the horizon it is a wall standing just beyond a floor band (an obstacle
  // close ahead, found as such by the detectors), and the band is left as it is.
  if (tested == 0 || same > 0.3 * tested || beyond.count < regionBox_.area() / 5) {
    beyond.count = 0;
    return false;
  }
  return true;
}

// Rows from the blocking edge down, where the floor could be seen: obstacle.
void ColourDetector::markBlockedBand(const DetectorInput& in, Evidence& out) const {
  const int W = out.map.cols, H = out.map.rows;
  const bool g = in.ground && in.ground->width() == W && in.ground->height() == H;
  for (int u = 0; u < W; ++u) {
    const int h = g ? in.ground->horizonRow()[static_cast<size_t>(u)] : 0;
    const int v0 = std::clamp(std::max(static_cast<int>(lineA_ + lineB_ * u + 0.5), h), 0, H);
    for (int v = v0; v < H; ++v) out.map(v, u) = 1.0f;
  }
}

}  // namespace sightline
