// Clarke (seed 003) ch. 6 (edge method) and ch. 7 (time derivative).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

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

// Canny with a 3 x 3 Sobel and the L1 gradient, the edge pixels of
// cv::Canny(src, edges, lo, hi, 3, false) to the bit, on one core and with
// buffers kept between frames (cv::Canny allocates its map, gradient images
// and a deque every call; here that cost as much as the work).
//   gradient: Sobel with replicated borders; m = |dx| + |dy|, 0 outside the image;
//   candidates: m > floor(lo) and not smaller than its two neighbours across the
//     gradient (horizontal, vertical or diagonal by tan 22.5 / 67.5, ties
//     broken as OpenCV does); strong when also m > floor(hi);
//   edges: the candidates 8-connected to a strong one.
struct CannyScratch {
  std::vector<short> v, d;       // one row's vertical [1 2 1] sum and difference, one column of border each side
  std::vector<short> rows[3];    // ring of dx, dy, m rows (m with a zero column each side)
  std::vector<short> zeros;      // the m row above the first and below the last
  std::vector<uchar> map;        // 1 no edge, 0 candidate, 2 edge; a border of 1s
  std::vector<uchar*> stack;
};

// cv::pyrDown of an 8-bit image of even width and height to the bit
// ([1 4 6 4 1] / 16 both ways, BORDER_REFLECT_101, (sum + 128) >> 8), with
// the row sums in 16-bit lanes (at most 16 * 16 * 255 + 128 < 2^16) and its
// buffers kept; other sizes go to cv::pyrDown.
struct PyrScratch {
  std::vector<uchar> padded;            // a source row, 2 reflected pixels each side (and slack for the vector loads)
  std::vector<ushort> sums[5];          // ring of horizontal sums, per source row
};

void pyrRowSums(const uchar* s, int W, PyrScratch& ps, ushort* out) {
  uchar* p = ps.padded.data() + 2;
  std::memcpy(p, s, static_cast<size_t>(W));
  p[-2] = s[2], p[-1] = s[1], p[W] = s[W - 2], p[W + 1] = s[W - 3];
  const int W2 = W / 2;
  int x = 0;
#if CV_SIMD128
  const cv::v_uint16x8 low = cv::v_setall_u16(0x00FF);
  for (; x + 8 <= W2; x += 8) {  // 8 outputs: the even and odd pixels are the low and high bytes of 16-bit lanes
    const cv::v_uint16x8 l = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x - 2));
    const cv::v_uint16x8 c = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x));
    const cv::v_uint16x8 r = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x + 2));
    const cv::v_uint16x8 e0 = c & low, o0 = c >> 8, o1 = l >> 8;
    cv::v_store(out + x, (l & low) + (r & low) + ((o1 + o0) << 2) + (e0 << 2) + (e0 << 1));
  }
#endif
  for (; x < W2; ++x)
    out[x] = static_cast<ushort>(p[2 * x - 2] + p[2 * x + 2] + 4 * (p[2 * x - 1] + p[2 * x + 1]) + 6 * p[2 * x]);
}

void pyrDownEven(const cv::Mat& src, cv::Mat& dst, PyrScratch& ps) {
  const int W = src.cols, H = src.rows;
  if (src.type() != CV_8UC1 || W % 2 || H % 2 || W < 4 || H < 4) {
    cv::pyrDown(src, dst);
    return;
  }
  const int W2 = W / 2, H2 = H / 2;
  dst.create(H2, W2, CV_8UC1);
  ps.padded.resize(static_cast<size_t>(W) + 32);
  for (auto& r : ps.sums) r.resize(static_cast<size_t>(W2));
  const auto reflect = [H](int v) { return v < 0 ? -v : v >= H ? 2 * H - 2 - v : v; };
  int have = -3;  // highest source row whose sums are in the ring (row v in sums[(v + 2) % 5])
  for (int y = 0; y < H2; ++y) {
    for (int v = std::max(have + 1, 2 * y - 2); v <= 2 * y + 2; ++v)
      pyrRowSums(src.ptr<uchar>(reflect(v)), W, ps, ps.sums[(v + 2) % 5].data());
    have = 2 * y + 2;
    const ushort* r[5];
    for (int k = 0; k < 5; ++k) r[k] = ps.sums[(2 * y + k) % 5].data();  // source rows 2y - 2 .. 2y + 2
    uchar* d = dst.ptr<uchar>(y);
    int x = 0;
#if CV_SIMD128
    const cv::v_uint16x8 half = cv::v_setall_u16(128);
    for (; x + 16 <= W2; x += 16) {
      const auto col = [&](int at) {
        const cv::v_uint16x8 c = cv::v_load(r[2] + at);
        return (cv::v_load(r[0] + at) + cv::v_load(r[4] + at) + ((cv::v_load(r[1] + at) + cv::v_load(r[3] + at)) << 2) +
                (c << 2) + (c << 1) + half) >> 8;
      };
      cv::v_store(d + x, cv::v_pack(col(x), col(x + 8)));
    }
#endif
    for (; x < W2; ++x) d[x] = static_cast<uchar>((r[0][x] + r[4][x] + 4 * (r[1][x] + r[3][x]) + 6 * r[2][x] + 128) >> 8);
  }
}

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

// cv::GaussianBlur(src, dst, {3, 3}, 0, 0, BORDER_REPLICATE) of an 8-bit
// image to the bit: OpenCV's fixed-point [1 2 1] / 4 both ways rounds once,
// (S + 8) >> 4 of the integer sum S; here in 16-bit lanes (S <= 16 * 255),
// with its row buffer kept.
void blur3(const cv::Mat& src, cv::Mat& dst, std::vector<ushort>& vbuf) {
  const int W = src.cols, H = src.rows;
  dst.create(H, W, CV_8UC1);
  vbuf.resize(static_cast<size_t>(W) + 2);
  ushort* vs = vbuf.data() + 1;
  for (int i = 0; i < H; ++i) {
    const uchar* a = src.ptr<uchar>(std::max(i - 1, 0));
    const uchar* b = src.ptr<uchar>(i);
    const uchar* c = src.ptr<uchar>(std::min(i + 1, H - 1));
    int j = 0;
#if CV_SIMD128
    for (; j + 16 <= W; j += 16) {
      cv::v_uint16x8 a0, a1, b0, b1, c0, c1;
      cv::v_expand(cv::v_load(a + j), a0, a1);
      cv::v_expand(cv::v_load(b + j), b0, b1);
      cv::v_expand(cv::v_load(c + j), c0, c1);
      cv::v_store(vs + j, a0 + b0 + b0 + c0);
      cv::v_store(vs + j + 8, a1 + b1 + b1 + c1);
    }
#endif
    for (; j < W; ++j) vs[j] = static_cast<ushort>(a[j] + 2 * b[j] + c[j]);
    vs[-1] = vs[0], vs[W] = vs[W - 1];
    uchar* d = dst.ptr<uchar>(i);
    j = 0;
#if CV_SIMD128
    const cv::v_uint16x8 eight = cv::v_setall_u16(8);
    for (; j + 16 <= W; j += 16) {
      const auto px = [&](int at) {
        const cv::v_uint16x8 m = cv::v_load(vs + at);
        return (cv::v_load(vs + at - 1) + m + m + cv::v_load(vs + at + 1) + eight) >> 4;
      };
      cv::v_store(d + j, cv::v_pack(px(j), px(j + 8)));
    }
#endif
    for (; j < W; ++j) d[j] = static_cast<uchar>((vs[j - 1] + 2 * vs[j] + vs[j + 1] + 8) >> 4);
  }
}

constexpr int kTg22 = 13573;  // tan(22.5 deg) * 2^15, rounded

// dx, dy (columns 0..W-1) and m (columns -1..W, offset 1) of row i.
void sobelRow(const cv::Mat1b& src, int i, CannyScratch& s, short* dx, short* dy, short* mag) {
  const int W = src.cols, H = src.rows;
  const uchar* a = src.ptr<uchar>(std::max(i - 1, 0));
  const uchar* b = src.ptr<uchar>(i);
  const uchar* c = src.ptr<uchar>(std::min(i + 1, H - 1));
  short* v = s.v.data() + 1;
  short* d = s.d.data() + 1;
  int j = 0;
#if CV_SIMD128
  for (; j + 16 <= W; j += 16) {
    cv::v_uint16x8 a0, a1, b0, b1, c0, c1;
    cv::v_expand(cv::v_load(a + j), a0, a1);
    cv::v_expand(cv::v_load(b + j), b0, b1);
    cv::v_expand(cv::v_load(c + j), c0, c1);
    cv::v_store(v + j, cv::v_reinterpret_as_s16(a0 + b0 + b0 + c0));
    cv::v_store(v + j + 8, cv::v_reinterpret_as_s16(a1 + b1 + b1 + c1));
    cv::v_store(d + j, cv::v_reinterpret_as_s16(c0) - cv::v_reinterpret_as_s16(a0));
    cv::v_store(d + j + 8, cv::v_reinterpret_as_s16(c1) - cv::v_reinterpret_as_s16(a1));
  }
#endif
  for (; j < W; ++j) {
    v[j] = static_cast<short>(a[j] + 2 * b[j] + c[j]);
    d[j] = static_cast<short>(c[j] - a[j]);
  }
  v[-1] = v[0], v[W] = v[W - 1];  // replicated columns
  d[-1] = d[0], d[W] = d[W - 1];
  mag[0] = mag[W + 1] = 0;
  j = 0;
#if CV_SIMD128
  for (; j + 8 <= W; j += 8) {
    const cv::v_int16x8 gx = cv::v_load(v + j + 1) - cv::v_load(v + j - 1);
    const cv::v_int16x8 dc = cv::v_load(d + j);
    const cv::v_int16x8 gy = cv::v_load(d + j - 1) + dc + dc + cv::v_load(d + j + 1);
    cv::v_store(dx + j, gx);
    cv::v_store(dy + j, gy);
    cv::v_store(mag + 1 + j, cv::v_reinterpret_as_s16(cv::v_abs(gx) + cv::v_abs(gy)));  // <= 2040
  }
#endif
  for (; j < W; ++j) {
    dx[j] = static_cast<short>(v[j + 1] - v[j - 1]);
    dy[j] = static_cast<short>(d[j - 1] + 2 * d[j] + d[j + 1]);
    mag[1 + j] = static_cast<short>(std::abs(dx[j]) + std::abs(dy[j]));
  }
}

// Non-maximum suppression of pixel k of a row (m its magnitude above low; p,
// a, n the m rows above, at and below, offset 1): whether it is a local maximum.
inline bool localMax(int m, int xs, int ys, const short* p, const short* a, const short* n, int k) {
  const int x = std::abs(xs), y = std::abs(ys) << 15, tg22x = x * kTg22;
  if (y < tg22x) return m > a[k - 1] && m >= a[k + 1];
  if (y > tg22x + (x << 16)) return m > p[k] && m >= n[k];
  const int sgn = (xs ^ ys) < 0 ? -1 : 1;
  return m > p[k - sgn] && m > n[k + sgn];
}

#if CV_SIMD128
// localMax and the thresholds for 8 pixels from column j: the map entries (1,
// 0 or 2) and the strong pixels pushed.
inline void suppress8(int j, const cv::v_int16x8& lowv, const cv::v_int16x8& highv, const short* dx, const short* dy,
                      const short* p, const short* a, const short* n, uchar* map, std::vector<uchar*>& stack) {
  const cv::v_int16x8 m = cv::v_load(a + j);
  const cv::v_int16x8 one = cv::v_setall_s16(1);
  const cv::v_int16x8 above = m > lowv;
  if (cv::v_signmask(above) == 0) {
    cv::v_pack_u_store(map + j, one);
    return;
  }
  const cv::v_int16x8 gx = cv::v_load(dx + j), gy = cv::v_load(dy + j);
  const cv::v_uint16x8 ax = cv::v_abs(gx);
  cv::v_uint32x4 x0, x1, y0, y1, t0, t1;
  cv::v_expand(ax, x0, x1);
  cv::v_expand(cv::v_abs(gy), y0, y1);
  cv::v_mul_expand(ax, cv::v_setall_u16(static_cast<ushort>(kTg22)), t0, t1);  // tg22x
  const auto s32 = [](const cv::v_uint32x4& v) { return cv::v_reinterpret_as_s32(v); };  // all below 2^31
  const cv::v_int32x4 ys0 = s32(y0 << 15), ys1 = s32(y1 << 15);
  const cv::v_int16x8 horizontal = cv::v_pack(ys0 < s32(t0), ys1 < s32(t1));
  const cv::v_int16x8 vertical = cv::v_pack(ys0 > s32(t0 + (x0 << 16)), ys1 > s32(t1 + (x1 << 16)));
  const cv::v_int16x8 negative = (gx ^ gy) < cv::v_setzero_s16();  // s = -1
  const cv::v_int16x8 alongH = (m > cv::v_load(a + j - 1)) & ~(cv::v_load(a + j + 1) > m);
  const cv::v_int16x8 alongV = (m > cv::v_load(p + j)) & ~(cv::v_load(n + j) > m);
  const cv::v_int16x8 diagPos = (m > cv::v_load(p + j - 1)) & (m > cv::v_load(n + j + 1));
  const cv::v_int16x8 diagNeg = (m > cv::v_load(p + j + 1)) & (m > cv::v_load(n + j - 1));
  const cv::v_int16x8 peak =
      cv::v_select(horizontal, alongH, cv::v_select(vertical, alongV, cv::v_select(negative, diagNeg, diagPos)));
  const cv::v_int16x8 cand = above & peak, strong = cand & (m > highv);
  cv::v_pack_u_store(map + j, (~cand & one) | (strong & cv::v_setall_s16(2)));
  for (unsigned bits = static_cast<unsigned>(cv::v_signmask(strong)); bits; bits &= bits - 1)
    stack.push_back(map + j + std::countr_zero(bits));
}
#endif

// Row r's map entries from its gradient (dx, dy) and the three m rows
// (offset 1: p[-1], a[-1], n[-1] are the zero border).
void suppressRow(int W, int low, int high, const short* dx, const short* dy, const short* p, const short* a,
                 const short* n, uchar* map, std::vector<uchar*>& stack) {
  int j = 0;
#if CV_SIMD128
  const cv::v_int16x8 lowv = cv::v_setall_s16(static_cast<short>(std::clamp(low, -32768, 32767)));
  const cv::v_int16x8 highv = cv::v_setall_s16(static_cast<short>(std::clamp(high, -32768, 32767)));
  for (; j + 8 <= W; j += 8) suppress8(j, lowv, highv, dx, dy, p, a, n, map, stack);
#endif
  for (; j < W; ++j) {
    const int m = a[j];
    map[j] = 1;
    if (m <= low || !localMax(m, dx[j], dy[j], p, a, n, j)) continue;
    map[j] = m > high ? 2 : 0;
    if (m > high) stack.push_back(map + j);
  }
}

void cannyL1(const cv::Mat1b& src, double lo, double hi, cv::Mat1b& edges, CannyScratch& s) {
  if (lo > hi) std::swap(lo, hi);
  const int low = cvFloor(lo), high = cvFloor(hi);
  const int W = src.cols, H = src.rows;
  edges.create(H, W);
  if (W == 0 || H == 0) return;
  const size_t step = static_cast<size_t>(W) + 2;
  s.v.resize(step);
  s.d.resize(step);
  for (auto& r : s.rows) r.resize(4 * step);  // dx, dy (W each), m (W + 2)
  s.zeros.assign(step, 0);
  s.map.resize(step * (H + 2));
  std::memset(s.map.data(), 1, step);
  std::memset(s.map.data() + step * (H + 1), 1, step);
  s.stack.clear();
  const auto dxOf = [&](int r) { return s.rows[r % 3].data(); };
  const auto dyOf = [&](int r) { return s.rows[r % 3].data() + step; };
  const auto magOf = [&](int r) { return r < 0 || r >= H ? s.zeros.data() : s.rows[r % 3].data() + 2 * step; };
  for (int i = 0; i <= H; ++i) {
    if (i < H) sobelRow(src, i, s, dxOf(i), dyOf(i), magOf(i));
    if (i == 0) continue;
    const int r = i - 1;  // all three m rows of r are known
    uchar* row = s.map.data() + step * (r + 1);
    row[0] = row[W + 1] = 1;
    suppressRow(W, low, high, dxOf(r), dyOf(r), magOf(r - 1) + 1, magOf(r) + 1, magOf(r + 1) + 1, row + 1, s.stack);
  }
  // Hysteresis: candidates reached from a strong pixel become edges.
  const std::ptrdiff_t ms = static_cast<std::ptrdiff_t>(step);
  const std::ptrdiff_t around[8] = {-ms - 1, -ms, -ms + 1, -1, 1, ms - 1, ms, ms + 1};
  while (!s.stack.empty()) {
    uchar* m = s.stack.back();
    s.stack.pop_back();
    for (const std::ptrdiff_t o : around)
      if (!m[o]) m[o] = 2, s.stack.push_back(m + o);
  }
  for (int r = 0; r < H; ++r) {
    const uchar* m = s.map.data() + step * (r + 1) + 1;
    uchar* e = edges.ptr<uchar>(r);
    int j = 0;
#if CV_SIMD128
    for (; j + 16 <= W; j += 16) cv::v_store(e + j, cv::v_load(m + j) == cv::v_setall_u8(2));
#endif
    for (; j < W; ++j) e[j] = m[j] == 2 ? 255 : 0;
  }
}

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
