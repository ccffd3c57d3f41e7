#include "wall_base_lines.hpp"

#include "safe_region_check.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/perception/detectors.hpp"

namespace sightline::detail {
namespace {

constexpr int kHalf = 3;        // half-resolution rows averaged on each side of a step
constexpr int kTolerance = 2;   // half-resolution rows between a column's step and a line
constexpr int kMaxLines = 3;
constexpr int kColumnStep = 2;  // every other half-resolution column (every fourth pixel) gives a candidate
constexpr int kSamples = 24;    // points along a line where the step is measured

struct Candidate {
  int u, v, sign;  // half-resolution column, row of the step, sign of (upper - lower)
};

// A column's state, kState ints in `state`: the first row scanned (INT_MAX:
// none), the steps so far, the lowest step's row and difference, the last row
// over the threshold.
constexpr int kState = 5;
enum { kFirst, kCount, kLowV, kLowD, kPrevV };

inline void stepEvent(int* c, int i, int d) {
  if (i < c[kFirst]) return;
  const bool fresh = i - c[kPrevV] > kHalf;  // a new step, not the same one a row further
  c[kCount] += fresh;
  if (fresh || std::abs(d) > std::abs(c[kLowD])) c[kLowV] = i, c[kLowD] = d;
  c[kPrevV] = i;
}

// The steps of row i (kHalf <= i < rows - kHalf) in every kColumnStep-th column, to their column states.
void rowSteps(const cv::Mat1b& img, int i, int minD, int* state) {
  const uchar* r[2 * kHalf + 1];
  for (int k = 0; k <= 2 * kHalf; ++k) r[k] = img.ptr<uchar>(i - kHalf + k);
  const int C = img.cols;
  int u = 0;
  static_assert(kHalf == 3 && kColumnStep == 2, "the vector loop sums three rows of even columns");
#if CV_SIMD128
  const cv::v_uint16x8 even = cv::v_setall_u16(0x00FF);
  const cv::v_int16x8 minDv = cv::v_setall_s16(static_cast<short>(std::clamp(minD, 0, 32767)));
  const auto col = [&](int k, int at) { return cv::v_reinterpret_as_u16(cv::v_load(r[k] + at)) & even; };
  for (; u + 16 <= C; u += 16) {  // the even columns of 16: the low bytes of 8 16-bit lanes
    const cv::v_int16x8 above = cv::v_reinterpret_as_s16(col(0, u) + col(1, u) + col(2, u));
    const cv::v_int16x8 below = cv::v_reinterpret_as_s16(col(4, u) + col(5, u) + col(6, u));
    const cv::v_int16x8 d = above - below;  // |d| <= 765
    unsigned bits = static_cast<unsigned>(cv::v_signmask(cv::v_reinterpret_as_s16(cv::v_abs(d)) >= minDv));
    if (bits == 0) continue;
    short dv[8];
    cv::v_store(dv, d);
    for (; bits; bits &= bits - 1) {
      const int k = std::countr_zero(bits);
      stepEvent(state + kState * ((u >> 1) + k), i, dv[k]);
    }
  }
#endif
  for (; u < C; u += kColumnStep) {
    const int d = r[0][u] + r[1][u] + r[2][u] - r[4][u] - r[5][u] - r[6][u];
    if (std::abs(d) >= minD) stepEvent(state + kState * (u / kColumnStep), i, d);
  }
}

// Per half-resolution column: its steps (local maxima of |upper - lower| of at
// least minD, kHalf rows each side) from the horizon down; a column whose
// lowest step is its only one — one surface from the step up to the horizon,
// as a wall above its base — gives a candidate. The image is walked row by
// row (the differences of 8 columns a step, in 16-bit lanes; no transpose),
// each column's steps followed in its own state in row order, as a scan down
// the column would.
void columnCandidates(const cv::Mat1b& img, const std::vector<int>& top, int minD, std::vector<int>& state,
                      std::vector<Candidate>& out) {
  out.clear();
  const int n = img.rows, m = (img.cols + kColumnStep - 1) / kColumnStep;
  state.assign(static_cast<size_t>(kState) * m, 0);
  int from = n;
  for (int j = 0; j < m; ++j) {
    int* c = state.data() + kState * j;
    const int t = top[static_cast<size_t>(j * kColumnStep)];
    c[kFirst] = t >= n ? std::numeric_limits<int>::max() : std::max(t, 0) + kHalf;
    c[kLowV] = -1;
    c[kPrevV] = -100;
    from = std::min(from, c[kFirst]);
  }
  for (int i = from; i + kHalf < n; ++i) rowSteps(img, i, minD, state.data());
  for (int j = 0; j < m; ++j) {
    const int* c = state.data() + kState * j;
    if (c[kCount] == 1) out.push_back({j * kColumnStep, c[kLowV], c[kLowD] > 0 ? 1 : -1});
  }
}

// Straight lines through the candidates (a fixed sequence of two-point
// hypotheses, best first, its inliers removed before the next), each with at
// least minCount same-signed inliers within kTolerance rows.
std::vector<std::pair<Candidate, Candidate>> fitLines(std::vector<Candidate> c, int minCount, double maxSlope) {
  std::vector<std::pair<Candidate, Candidate>> lines;
  std::uint32_t state = 0x2545f491u;
  auto next = [&state](size_t n) {
    state = state * 1664525u + 1013904223u;
    return static_cast<size_t>((state >> 8) % n);
  };
  while (lines.size() < static_cast<size_t>(kMaxLines) && c.size() >= static_cast<size_t>(minCount)) {
    int best = 0;
    double ba = 0, bb = 0;
    int bs = 1;
    for (int it = 0; it < 96; ++it) {
      const Candidate& p = c[next(c.size())];
      const Candidate& q = c[next(c.size())];
      if (p.u == q.u || p.sign != q.sign) continue;
      const double b = static_cast<double>(q.v - p.v) / (q.u - p.u);
      if (std::fabs(b) > maxSlope) continue;
      const double a = p.v - b * p.u;
      int k = 0;
      for (const auto& x : c) k += x.sign == p.sign && std::fabs(a + b * x.u - x.v) <= kTolerance;
      if (k > best) best = k, ba = a, bb = b, bs = p.sign;
    }
    if (best < minCount) break;
    Candidate lo{1 << 30, 0, bs}, hi{-1, 0, bs};
    std::vector<Candidate> rest;
    for (const auto& x : c) {
      if (x.sign == bs && std::fabs(ba + bb * x.u - x.v) <= kTolerance) {
        if (x.u < lo.u) lo = {x.u, static_cast<int>(std::lround(ba + bb * x.u)), bs};
        if (x.u > hi.u) hi = {x.u, static_cast<int>(std::lround(ba + bb * x.u)), bs};
      } else {
        rest.push_back(x);
      }
    }
    lines.push_back({lo, hi});
    c = std::move(rest);
  }
  return lines;
}

// Mean of the 3 x 3 patch at (x, y), or -1 outside the image.
float patchMean(const cv::Mat1b& img, int x, int y) {
  if (x < 1 || y < 1 || x >= img.cols - 1 || y >= img.rows - 1) return -1.0f;
  int s = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    const uchar* r = img.ptr<uchar>(y + dy);
    s += r[x - 1] + r[x] + r[x + 1];
  }
  return s / 9.0f;
}

// The step across the segment (upper side minus lower side), its median over
// the samples, or 0 when fewer than 80 % of them agree in sign.
double stepAt(const cv::Mat1b& img, const cv::Vec4i& s, int offset) {
  const double dx = s[2] - s[0], dy = s[3] - s[1], len = std::hypot(dx, dy);
  // The normal pointing up the image (smaller rows).
  double nx = dy / len, ny = -dx / len;
  if (ny > 0) nx = -nx, ny = -ny;
  std::vector<float> d;
  d.reserve(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double t = (i + 0.5) / kSamples;
    const double x = s[0] + t * dx, y = s[1] + t * dy;
    const float up = patchMean(img, static_cast<int>(std::lround(x + offset * nx)),
                               static_cast<int>(std::lround(y + offset * ny)));
    const float down = patchMean(img, static_cast<int>(std::lround(x - offset * nx)),
                                 static_cast<int>(std::lround(y - offset * ny)));
    if (up >= 0 && down >= 0) d.push_back(up - down);
  }
  if (d.size() < kSamples / 2) return 0;
  const auto pos = std::count_if(d.begin(), d.end(), [](float v) { return v > 0; });
  const auto neg = static_cast<long>(d.size()) - pos;
  if (std::max<long>(pos, neg) < 0.8 * static_cast<double>(d.size())) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// The step across s both near (offset) and far (beyond any ridge the
// morphology left: a thick grout line's edge is a step near it, not far from
// it); 0 unless both agree in sign, else the smaller of the two.
double stepAcross(const cv::Mat1b& img, const cv::Vec4i& s, int offset) {
  const double near = stepAt(img, s, offset), far = stepAt(img, s, 3 * offset + kRidgeHalf);
  if (near * far <= 0) return 0;
  return std::fabs(near) < std::fabs(far) ? near : far;
}

}  // namespace

std::vector<WallBase> findWallBases(const cv::Mat1b& img, int top, const std::vector<int>& horizonRow, int fullWidth,
                                    const WallBaseOptions& opt, std::vector<int>& sums) {
  std::vector<WallBase> out;
  if (img.rows < 8 * kHalf) return out;
  // A wall rises above the horizon: each column is scanned from 6 rows above
  // its horizon; a column whose horizon is not that far inside the image (a
  // camera looking steeply down) gives no candidate.
  if (horizonRow.empty()) return out;
  std::vector<int> colTop(static_cast<size_t>(img.cols), img.rows);
  for (int u = 0; u < img.cols; ++u) {
    const int h = horizonRow[static_cast<size_t>(std::min(2 * u + 1, fullWidth - 1))];
    if (h - 6 >= top) colTop[static_cast<size_t>(u)] = (h - 6 - top) / 2;
  }
  std::vector<Candidate> cand;
  columnCandidates(img, colTop, static_cast<int>(std::ceil(opt.minStep * kHalf)), sums, cand);
  const int minCount = std::max(6, static_cast<int>(opt.minLength * img.cols / kColumnStep));
  for (const auto& [lo, hi] : fitLines(std::move(cand), minCount, std::tan(opt.maxAngleDeg * CV_PI / 180.0))) {
    const cv::Vec4i s(lo.u, lo.v, hi.u, hi.v);
    const double step = stepAcross(img, s, opt.offset);
    if (std::fabs(step) < opt.minStep) continue;
    out.push_back({{2 * lo.u, 2 * lo.v + top}, {2 * hi.u + 1, 2 * hi.v + top}, step});
  }
  return out;
}

}  // namespace sightline::detail

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const BoolParam kColourWallLines{"colour.wall_lines"};
const DoubleParam kColourWallLineStep{"colour.wall_line_step"};
const DoubleParam kColourWallLineLength{"colour.wall_line_length"};
}  // namespace

void ColourDetector::markWallBases(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  if (!p.get(kColourWallLines) || ridgeHalf_.empty()) return;
  const int W = out.map.cols, H = out.map.rows;
  if (!in.ground || in.ground->width() != W || in.ground->height() != H) return;
  const std::vector<int>& horizon = in.ground->horizonRow();
  detail::WallBaseOptions o;
  o.minStep = p.get(kColourWallLineStep);
  o.minLength = p.get(kColourWallLineLength);
  const auto bases = detail::findWallBases(ridgeHalf_, ridgeTop_, horizon, W, o, checkSums_);
  int marked = 0;
  for (const auto& b : bases) {
    for (int u = std::max(b.a.x, 0); u <= std::min(b.b.x, W - 1); ++u) {  // an odd width: the half image rounds up
      const double t = b.b.x > b.a.x ? static_cast<double>(u - b.a.x) / (b.b.x - b.a.x) : 0.0;
      const int line = static_cast<int>(std::lround(b.a.y + t * (b.b.y - b.a.y)));
      for (int v = std::max(horizon[static_cast<size_t>(u)], 0); v < std::min(line, H); ++v) {
        marked += out.map(v, u) < 0.5f;
        out.map(v, u) = 1.0f;
      }
    }
  }
  out.diagnostics["wall_bases"] = static_cast<double>(bases.size());
  out.diagnostics["wall_base_px"] = marked;
}

namespace {

float columnMean(const cv::Mat1b& g, int u, int v0, int v1) {  // rows [v0, v1), columns u-1..u+1
  int s = 0, n = 0;
  for (int v = std::max(v0, 0); v < std::min(v1, g.rows); ++v)
    for (int x = std::max(u - 1, 0); x <= std::min(u + 1, g.cols - 1); ++x) s += g(v, x), ++n;
  return n ? static_cast<float>(s) / n : 0.0f;
}

}  // namespace

// Below the horizon run: each run of capped pixels whose top meets lit floor
// (evidence under the cap) across a sharp step is the top of a low face of the
// floor's colour (a cast shadow ends in a soft penumbra, or at its caster);
// its pixels become obstacle. Returns how many.
int ColourDetector::promoteSharpTopped(const cv::Mat1b& gray, int u, int from, float cap, cv::Mat1f& map) {
  constexpr float kEps = 1e-4f;
  int promoted = 0;
  for (int v = from; v < map.rows;) {
    if (std::fabs(map(v, u) - cap) >= kEps) {
      ++v;
      continue;
    }
    const int top = v;
    while (v < map.rows && std::fabs(map(v, u) - cap) < kEps) ++v;
    if (v - top < 4 || top < 8 || map(top - 1, u) >= cap - kEps) continue;
    const float wide = std::fabs(columnMean(gray, u, top - 8, top - 4) - columnMean(gray, u, top + 3, top + 7));
    const float near = std::fabs(columnMean(gray, u, top - 2, top) - columnMean(gray, u, top, top + 2));
    if (wide < 10 || near < 0.6f * wide) continue;
    for (int k = top; k < v; ++k) map(k, u) = 1.0f;
    promoted += v - top;
  }
  return promoted;
}

// Chroma space with the shadow cap: a pixel of the floor's chromaticity but
// another brightness gets the cap (a shadow or a floor-coloured face). A cast
// shadow lies on the floor and never reaches the horizon; a face that rises
// from the floor to the horizon is upright. Per column, the run of capped or
// obstacle pixels that starts at the horizon: when mostly capped, its capped
// pixels become obstacle.
void ColourDetector::promoteUprightShadows(const DetectorInput& in, float cap, Evidence& out) const {
  const int W = out.map.cols, H = out.map.rows;
  if (cap <= 0 || cap >= 1 || !in.ground || in.ground->width() != W || in.ground->height() != H) return;
  const std::vector<int>& horizon = in.ground->horizonRow();
  constexpr float kEps = 1e-4f;
  int promoted = 0;
  for (int u = 0; u < W; ++u) {
    const int h = horizon[static_cast<size_t>(u)];
    if (h <= 0 || h >= H) continue;  // a camera looking down past its horizon: nothing is known to rise
    int end = h, capped = 0;
    while (end < H && out.map(end, u) >= cap - kEps) capped += std::fabs(out.map(end++, u) - cap) < kEps;
    if (end - h >= 3 && capped >= 0.6 * (end - h)) {
      for (int v = h; v < end; ++v)
        if (std::fabs(out.map(v, u) - cap) < kEps) out.map(v, u) = 1.0f, ++promoted;
    }
    if (in.gray && in.gray->type() == CV_8UC1) promoted += promoteSharpTopped(*in.gray, u, end, cap, out.map);
  }
  out.diagnostics["upright_shadow_px"] = promoted;
}

}  // namespace sightline
