// The colour detector's shadow test (issue 8). A cast shadow or shade lowers
// the light on the floor: a shadowed floor pixel is the lit floor's colour
// times a factor k < 1 (the ambient share of the light), with nearly the same
// chromaticity (a little bluer under daylight or bluish ambient light) and
// the floor's own texture, scaled. Clarke (seed 003, sec. 9.2) finds the RGB
// model "susceptible to interpreting discrepancies caused by lighting, such as
// shadows ... as obstacles" (fig. 9.5a, the shade behind the desk legs).
// What else has the floor's colour at a lower brightness: a floor-coloured
// face (camouflage, a wall of the floor's hue) — upright, so it rises to the
// horizon, which a shadow lying on the floor never does — and smooth dark
// things of the floor's hue, whose texture is not the floor's.
#include "colour_shadow.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <opencv2/imgproc.hpp>

namespace sightline::detail {

bool shadowColour(const cv::Vec3f& p, const cv::Vec3f& floorBgr, float noise, const ShadowRule& rule) {
  const float b = (p[0] + p[1] + p[2]) / 3.0f, bf = (floorBgr[0] + floorBgr[1] + floorBgr[2]) / 3.0f;
  if (!(bf > 1e-3f) || !(b > 1e-3f)) return false;
  const float k = b / bf;
  if (k < rule.minRatio || k > rule.maxRatio) return false;
  // Chromaticity differences (each component's share of the sum); more blue
  // (with less red and green) up to rule.blue is the ambient light's tint.
  float d[3];
  for (int c = 0; c < 3; ++c) d[c] = p[c] / (3.0f * b) - floorBgr[c] / (3.0f * bf);
  const float tint = std::clamp(d[0], 0.0f, rule.blue);
  d[0] -= tint;
  d[1] += 0.5f * tint;
  d[2] += 0.5f * tint;
  const float tol = rule.chroma + noise;
  return std::fabs(d[0]) <= tol && std::fabs(d[1]) <= tol && std::fabs(d[2]) <= tol;
}

namespace {

// Whether any of the 8 bytes at p is nonzero.
inline bool any8(const uchar* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w != 0;
}

// Reflect-101 index, as OpenCV's default border (cv::blur).
inline int reflect(int i, int n) {
  if (i >= 0 && i < n) return i;
  if (n > 1 && i < 0 && -i < n) return -i;
  if (n > 1 && i >= n && 2 * n - 2 - i >= 0) return 2 * n - 2 - i;
  return cv::borderInterpolate(i, n, cv::BORDER_REFLECT_101);
}

// Half rows [r0, r1) that hold any pixel of the full-resolution `mask`'s first
// nonzero and last nonzero rows; empty (0, 0) when the mask is all zero.
std::pair<int, int> halfRowsOf(const cv::Mat1b& mask) {
  int a = 0, b = mask.rows;
  auto any = [&](int v) {
    const uchar* r = mask.ptr<uchar>(v);
    uint64_t acc = 0;
    int u = 0;
    for (uint64_t w; u + 8 <= mask.cols; u += 8) std::memcpy(&w, r + u, 8), acc |= w;
    for (; u < mask.cols; ++u) acc |= r[u];
    return acc != 0;
  };
  while (a < b && !any(a)) ++a;
  if (a == b) return {0, 0};
  while (!any(b - 1)) --b;
  return {a / 2, (b + 1) / 2};
}

// Half pixels (rows [v0, H2)) with full-resolution evidence above 0 and not
// more than two half rows above the horizon: 1 in s.candidate, else 0.
// Returns the half rows [first, last + 1) holding any; (0, 0) when none.
std::pair<int, int> markEvidence(const cv::Mat1f& map, const std::vector<int>& horizonHalf, int v0, ShadowScratch& s) {
  const int W2 = s.candidate.cols, H2 = s.candidate.rows, W = map.cols, H = map.rows;
  int first = H2, last = -1;
  // Rows from this one down lie below the horizon (minus two) in every column.
  const int below = horizonHalf.empty() ? 0 : *std::max_element(horizonHalf.begin(), horizonHalf.end()) - 2;
  for (int v2 = v0; v2 < H2; ++v2) {
    const float *e0 = map.ptr<float>(2 * v2), *e1 = map.ptr<float>(std::min(2 * v2 + 1, H - 1));
    uchar* c = s.candidate.ptr<uchar>(v2);
    const int pairs = W / 2;
    int any = evidenceRow(e0, e1, pairs, c, s.simd);
    if (pairs < W2) {  // odd width: the last half column has one full column
      const int ev = (e0[W - 1] > 0) | (e1[W - 1] > 0);
      c[W2 - 1] = static_cast<uchar>(ev);
      any |= ev;
    }
    if (v2 < below && any) {
      any = 0;
      for (int u2 = 0; u2 < W2; ++u2) {
        if (v2 < horizonHalf[static_cast<size_t>(u2)] - 2) c[u2] = 0;
        any |= c[u2];
      }
    }
    if (any) first = std::min(first, v2), last = v2;
  }
  return last < 0 ? std::pair{0, 0} : std::pair{first, last + 1};
}

// The half-resolution image (cv::resize INTER_AREA) rows [r0, r1) and its grey
// version. With even sizes a half pixel is the rounded mean of its 2 x 2 block,
// so a band of rows is the band of the whole image; with odd sizes the whole image.
void halfImage(const cv::Mat& bgr, int r0, int r1, ShadowScratch& s) {
  const int W2 = s.small.cols, H2 = s.small.rows;
  if (bgr.cols % 2 || bgr.rows % 2) r0 = 0, r1 = H2;
  if (r0 >= r1) return;
  cv::Mat dst = s.small.rowRange(r0, r1), grey = s.gray.rowRange(r0, r1);
  cv::resize(bgr.rowRange(2 * r0, std::min(2 * r1, bgr.rows)), dst, {W2, r1 - r0}, 0, 0, cv::INTER_AREA);
  cv::cvtColor(dst, grey, cv::COLOR_BGR2GRAY);
}

// `noisePerB` is the tolerance's spread term times the pixel's brightness b
// (the mean of B G R in [0, 1]): noise = noisePerB / b.
ColourTest colourTest(const cv::Vec3f& floorBgr, const ShadowRule& rule, float noisePerB) {
  ColourTest t;
  const float sumF = floorBgr[0] + floorBgr[1] + floorBgr[2];
  t.lo = rule.minRatio * 255.0f * sumF;
  t.hi = rule.maxRatio * 255.0f * sumF;
  for (int c = 0; c < 3; ++c) t.share[c] = sumF > 0 ? floorBgr[c] / sumF : 0.0f;
  t.chroma = rule.chroma;
  t.blue = std::max(0.0f, rule.blue);
  t.noise = 765.0f * noisePerB;  // b = S / 765
  return t;
}

// The 3 x 3 smoothing of the half image (cv::blur: rounded mean, reflected
// border) for rows [r0, r1) and its B + G + R (s.sum); the evidence half
// pixels of rows [c0, c1) stay candidates when their smoothed colour passes
// the test. Reads small rows r0 - 1 .. r1. Returns the candidates' half rows
// [first, last + 1); (0, 0) when none.
std::pair<int, int> smoothAndTest(int r0, int r1, int c0, int c1, const ColourTest& t, ShadowScratch& s) {
  const int W2 = s.small.cols, H2 = s.small.rows, n = 3 * W2;
  std::vector<ushort>& h = s.hrows;
  h.resize(static_cast<size_t>(3 * n));
  s.pad8.resize(static_cast<size_t>(n + 6) + 32);  // the kernels may read past the row
  auto hsum = [&](int v, ushort* out) {
    const uchar* q = s.small.ptr<uchar>(reflect(v, H2));
    std::memcpy(s.pad8.data() + 3, q, static_cast<size_t>(n));
    for (int c = 0; c < 3; ++c) {
      s.pad8[static_cast<size_t>(c)] = q[3 * reflect(-1, W2) + c];
      s.pad8[static_cast<size_t>(n + 3 + c)] = q[3 * reflect(W2, W2) + c];
    }
    hsum3Row(s.pad8.data(), n, out, s.simd);
  };
  ushort* rows[3] = {h.data(), h.data() + n, h.data() + 2 * n};
  hsum(r0 - 1, rows[0]);
  hsum(r0, rows[1]);
  int first = -1, last = -1;
  for (int v = r0; v < r1; ++v) {
    hsum(v + 1, rows[2]);
    uchar* d = s.smooth.ptr<uchar>(v);
    mean9Row(rows[0], rows[1], rows[2], n, d, s.simd);
    uchar* cand = v >= c0 && v < c1 ? s.candidate.ptr<uchar>(v) : nullptr;
    if (candidateRow(d, W2, t, cand, s.sum.ptr<ushort>(v), s.simd)) last = v, first = first < 0 ? v : first;
    std::rotate(rows, rows + 1, rows + 3);
  }
  return first < 0 ? std::pair{0, 0} : std::pair{first, last + 1};
}

// Relative texture at half resolution for rows [r0, r1): the mean absolute
// deviation from the 3 x 3 mean over a 7 x 7 window, divided by the local
// brightness (a shadow scales the texture and the brightness together), both
// windows with reflected borders as cv::blur. In integers: 9 times the
// deviation, summed. Written in rows `all` whole, elsewhere only at the
// candidates (eight at a time). Reads grey rows r0 - 4 .. r1 + 3.
void relativeTexture(int r0, int r1, std::pair<int, int> all, ShadowScratch& s) {
  const cv::Mat1b& g = s.gray;
  const int W2 = g.cols, H2 = g.rows;
  int a0 = std::max(0, r0 - 3), a1 = std::min(H2, r1 + 3);
  if (a0 <= 3) a0 = 0;  // the reflected rows above the image are rows 1 .. 3
  if (a1 >= H2 - 4) a1 = H2;
  s.hsum.create(H2, W2);
  s.gsum.create(H2, W2);
  s.pad16.resize(2 * static_cast<size_t>(W2) + 80);
  ushort* p = s.pad16.data();
  auto pad = [&](int k) {  // reflect k pixels on each side of p[k .. k + W2)
    for (int i = 1; i <= k; ++i) p[k - i] = p[k + reflect(-i, W2)], p[k + W2 - 1 + i] = p[k + reflect(W2 - 1 + i, W2)];
  };
  for (int v = a0; v < a1; ++v) {
    const uchar *gu = g.ptr<uchar>(reflect(v - 1, H2)), *gc = g.ptr<uchar>(v), *gd = g.ptr<uchar>(reflect(v + 1, H2));
    columnSum3Row(gu, gc, gd, W2, p + 1, s.simd);
    pad(1);
    deviationRow(p, gc, W2, p + 40 + W2, s.simd);  // beyond what pad(3) below uses
    // Horizontal 7-sums: of the deviation in s.hsum, of the grey level in s.gsum.
    std::copy(p + 40 + W2, p + 40 + 2 * W2, p + 3);
    pad(3);
    sum7Row(p, W2, s.hsum.ptr<ushort>(v), s.simd);
    for (int u = 0; u < W2; ++u) p[u + 3] = gc[u];
    pad(3);
    sum7Row(p, W2, s.gsum.ptr<ushort>(v), s.simd);
  }
  s.texture.create(H2, W2);
  for (int v = r0; v < r1; ++v) {
    const ushort* rd[7];
    const ushort* rg[7];
    for (int i = 0; i < 7; ++i) rd[i] = s.hsum.ptr<ushort>(reflect(v + i - 3, H2)), rg[i] = s.gsum.ptr<ushort>(reflect(v + i - 3, H2));
    // The safe region's rows whole (the floor's texture), the others at the candidates.
    const uchar* need = v >= all.first && v < all.second ? nullptr : s.candidate.ptr<uchar>(v);
    textureRow(rd, rg, W2, need, s.texture.ptr<float>(v), s.simd);
  }
}

// The element n / 2 of the sorted values (n = t.size(), at least 1; all >= 0, as
// std::nth_element would give): a histogram of their top bits (ordered as the
// values for floats >= 0) finds the bin holding it, and only that bin is selected in.
float medianOf(std::vector<float>& t, ShadowScratch& s) {
  constexpr int kShift = 20;  // 4096 bins
  s.bins.assign(size_t{1} << (32 - kShift), 0);
  auto bin = [](float x) {
    uint32_t b;
    std::memcpy(&b, &x, 4);
    return b >> kShift;
  };
  for (float x : t) ++s.bins[bin(x)];
  const size_t k = t.size() / 2;
  size_t below = 0, b = 0;
  while (below + static_cast<size_t>(s.bins[b]) <= k) below += static_cast<size_t>(s.bins[b++]);
  std::vector<float>& in = s.edgeSorted;  // free until the edges are summarised
  in.clear();
  for (float x : t)
    if (bin(x) == b) in.push_back(x);
  std::nth_element(in.begin(), in.begin() + static_cast<long>(k - below), in.end());
  return in[k - below];
}

// The floor's relative texture: the median over the safe region (half resolution).
float floorTexture(const cv::Mat1f& texture, const cv::Mat1b& region, std::pair<int, int> rows, ShadowScratch& s) {
  std::vector<float>& t = s.values;
  t.clear();
  for (int v = 2 * rows.first; v < std::min(region.rows, 2 * rows.second); v += 2) {
    const uchar* r = region.ptr<uchar>(v);
    const float* x = texture.ptr<float>(std::min(v / 2, texture.rows - 1));
    for (int u = 0; u < region.cols; u += 2)
      if (r[u]) t.push_back(x[std::min(u / 2, texture.cols - 1)]);
  }
  if (t.empty()) return 0.0f;
  return medianOf(t, s);
}

// Sharpness of the edge from region pixel (u, v) toward its neighbour at
// (u + du, v + dv), on the half-resolution grey image: the steepest one-pixel
// step among the seven between (u - 3 du) and (u + 4 du), less the floor's own
// step noise `grain`, over the whole step between those ends. About 1 at a
// sharp outline (1/2 when a mixed pixel splits it), 1/w across a penumbra w
// half pixels wide; -1 where there is no step.
float edgeSharpness(const cv::Mat1b& g, int u, int v, int du, int dv, float grain) {
  int x[8];  // grey levels at i = -3 .. 4
  const bool inside = std::min(u - 3 * du, u + 4 * du) >= 0 && std::max(u - 3 * du, u + 4 * du) < g.cols &&
                      std::min(v - 3 * dv, v + 4 * dv) >= 0 && std::max(v - 3 * dv, v + 4 * dv) < g.rows;
  if (inside) {
    const uchar* p = g.ptr<uchar>(v) + u;
    const long stride = dv * static_cast<long>(g.step[0]) + du;
    for (int i = 0; i < 8; ++i) x[i] = p[(i - 3) * stride];
  } else {
    for (int i = 0; i < 8; ++i)
      x[i] = g(std::clamp(v + (i - 3) * dv, 0, g.rows - 1), std::clamp(u + (i - 3) * du, 0, g.cols - 1));
  }
  const float wide = static_cast<float>(std::abs(x[7] - x[0]));
  if (wide < 4.0f + grain) return -1.0f;
  int near = 0;
  for (int i = 0; i < 7; ++i) near = std::max(near, std::abs(x[i + 1] - x[i]));
  return std::max(0.0f, static_cast<float>(near) - grain) / wide;
}

// The floor's step noise: twice the median one-pixel grey step over the safe
// region (half resolution), the largest step its grain gives a few pixels.
// The steps are whole grey levels: the median from their histogram.
float floorGrain(const cv::Mat1b& gray, const cv::Mat1b& region, std::pair<int, int> rows) {
  int hist[256] = {};
  int n = 0;
  for (int v = 2 * rows.first; v + 1 < std::min(region.rows, 2 * rows.second + 1); v += 2) {
    const uchar* r = region.ptr<uchar>(v);
    const uchar* g = gray.ptr<uchar>(std::min(v / 2, gray.rows - 1));
    for (int u = 0; u + 3 < region.cols; u += 2) {
      if (!r[u]) continue;
      const int u2 = std::min(u / 2, gray.cols - 2);
      ++hist[std::abs(g[u2 + 1] - g[u2])];
      ++n;
    }
  }
  if (n == 0) return 0.0f;
  for (int x = 0, below = 0;; below += hist[x++])
    if (below + hist[x] > n / 2) return 2.0f * static_cast<float>(x);
}

int findRoot(std::vector<int>& parent, int a) {
  while (parent[static_cast<size_t>(a)] != a) a = parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
  return a;
}

void join(std::vector<int>& parent, int a, int b) {
  if (a == b) return;
  a = findRoot(parent, a);
  b = findRoot(parent, b);
  if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
}

// Two neighbouring candidates of one surface: a brightness step of at most rule.step.
inline bool oneSurface(int S, int Sn, float step) {
  const float b = static_cast<float>(S) / 3.0f, bn = static_cast<float>(Sn) / 3.0f;
  return !(std::fabs(b - bn) > step * std::max(b, bn) + 1.0f);
}

// Regions and blobs of the candidates in rows [r0, r1) in one raster pass with
// union-find: a region joins 4-neighbour candidates of one surface; a blob
// joins all 4-neighbour candidates (touching regions: a shadow's core and the
// rings of its penumbra). s.label gets the provisional labels; s.region and
// s.blob map them to regions 1.. and blobs 1..; returns the number of regions.
int labelRegions(int r0, int r1, float step, ShadowScratch& s) {
  const int W2 = s.candidate.cols;
  s.parentR.assign(1, 0);
  s.parentB.assign(1, 0);
  for (int v = r0; v < r1; ++v) {
    const uchar* c = s.candidate.ptr<uchar>(v);
    const uchar* cu = v > r0 ? s.candidate.ptr<uchar>(v - 1) : nullptr;
    const ushort* S = s.sum.ptr<ushort>(v);
    const ushort* Su = v > r0 ? s.sum.ptr<ushort>(v - 1) : nullptr;
    int* l = s.label.ptr<int>(v);
    const int* lu = v > r0 ? s.label.ptr<int>(v - 1) : nullptr;
    for (int u = 0; u < W2; ++u) {
      if (u % 8 == 0 && u + 8 <= W2 && !any8(c + u)) {  // eight non-candidates
        std::fill(l + u, l + u + 8, 0);
        u += 7;
        continue;
      }
      l[u] = 0;
      if (!c[u]) continue;
      const bool left = u > 0 && c[u - 1], up = cu && cu[u];
      const bool leftSame = left && oneSurface(S[u], S[u - 1], step), upSame = up && oneSurface(S[u], Su[u], step);
      int lab = leftSame ? l[u - 1] : upSame ? lu[u] : 0;
      if (lab == 0) {
        lab = static_cast<int>(s.parentR.size());
        s.parentR.push_back(lab);
        s.parentB.push_back(lab);
      }
      l[u] = lab;
      if (left) join(s.parentB, lab, l[u - 1]);
      if (up) join(s.parentB, lab, lu[u]);
      if (upSame) join(s.parentR, lab, lu[u]);
    }
  }
  // Compact ids: region (and blob) 1.. in the order of their first pixel.
  const size_t n = s.parentR.size();
  s.region.assign(n, 0);
  s.blob.assign(n, 0);
  int regions = 0, blobs = 0;
  for (size_t i = 1; i < n; ++i) {
    const int r = findRoot(s.parentR, static_cast<int>(i)), b = findRoot(s.parentB, static_cast<int>(i));
    s.region[i] = r == static_cast<int>(i) ? ++regions : s.region[static_cast<size_t>(r)];
    s.blob[i] = b == static_cast<int>(i) ? ++blobs : s.blob[static_cast<size_t>(b)];
  }
  s.blobs = blobs;
  return regions;
}

// Per region (its pixels, textured ones) and per blob (pixels at the horizon,
// the sharpness of the edge toward the lit floor into s.edgeSorted, grouped by
// blob from s.edgeStart) over the labelled rows [r0, r1).
void summarise(int r0, int r1, const std::vector<int>& horizonHalf, float textureMin, bool textured, float litFloor,
               float grain, ShadowScratch& s) {
  const int W2 = s.candidate.cols, H2 = s.candidate.rows;
  s.edge.clear();
  for (int v = r0; v < r1; ++v) {
    const int* l = s.label.ptr<int>(v);
    const uchar* cand = s.candidate.ptr<uchar>(v);
    for (int u = 0; u < W2; ++u) {
      if (u % 8 == 0 && u + 8 <= W2 && !any8(cand + u)) {
        u += 7;
        continue;
      }
      if (!l[u]) continue;
      const int r = s.region[static_cast<size_t>(l[u])], b = s.blob[static_cast<size_t>(l[u])];
      RegionSummary& sum = s.summary[static_cast<size_t>(r)];
      s.regionBlob[static_cast<size_t>(r)] = b;
      ++sum.count;
      if (textured) sum.textured += s.texture(v, u) >= textureMin;
      const int hh = horizonHalf.empty() ? -1 : horizonHalf[static_cast<size_t>(u)];
      if (hh > 0 && hh < H2 && v <= hh + 1) ++s.atHorizon[static_cast<size_t>(b)];
      const int nu[4] = {u - 1, u + 1, u, u}, nv[4] = {v, v, v - 1, v + 1};
      for (int k = 0; k < 4; ++k) {
        if (nu[k] < 0 || nu[k] >= W2 || nv[k] < 0 || nv[k] >= H2) continue;
        if (nv[k] >= r0 && nv[k] < r1 && s.candidate(nv[k], nu[k])) continue;
        // Beside a non-candidate: lit floor when at least `litFloor` bright.
        if (static_cast<float>(s.sum(nv[k], nu[k])) / 3.0f < litFloor) continue;
        const float e = edgeSharpness(s.gray, u, v, nu[k] - u, nv[k] - v, grain);
        if (e >= 0) s.edge.emplace_back(b, e);
      }
    }
  }
  // Grouped by blob (a counting sort).
  s.edgeStart.assign(static_cast<size_t>(s.blobs) + 2, 0);
  for (const auto& [b, e] : s.edge) ++s.edgeStart[static_cast<size_t>(b) + 1];
  for (size_t b = 1; b < s.edgeStart.size(); ++b) s.edgeStart[b] += s.edgeStart[b - 1];
  s.edgeSorted.resize(s.edge.size());
  s.cursor.assign(s.edgeStart.begin(), s.edgeStart.end() - 1);
  for (const auto& [b, e] : s.edge) s.edgeSorted[static_cast<size_t>(s.cursor[static_cast<size_t>(b)]++)] = e;
}

// Per blob, whether its edge toward the lit floor is soft: the median
// sharpness of that edge at most rule.sharpness. A blob with no such edge is not soft.
bool softBlob(int b, const ShadowRule& rule, ShadowScratch& s) {
  const auto first = s.edgeSorted.begin() + s.edgeStart[static_cast<size_t>(b)];
  const auto last = s.edgeSorted.begin() + s.edgeStart[static_cast<size_t>(b) + 1];
  if (first == last) return false;
  const auto mid = first + (last - first) / 2;
  std::nth_element(first, mid, last);
  return *mid <= rule.sharpness;
}

// The half-resolution horizon: a half row sees the floor when both of its full rows do.
void halfHorizon(const std::vector<int>& horizon, int W, int H, std::vector<int>& half) {
  half.clear();
  if (static_cast<int>(horizon.size()) != W) return;
  const int W2 = (W + 1) / 2, H2 = (H + 1) / 2;
  half.resize(static_cast<size_t>(W2));
  for (int u2 = 0; u2 < W2; ++u2) {
    const int u = 2 * u2, un = std::min(u + 1, W - 1);
    const int h = std::max(horizon[static_cast<size_t>(u)], horizon[static_cast<size_t>(un)]);
    half[static_cast<size_t>(u2)] = h >= H ? H2 : (h + 1) / 2;
  }
}

// Each pixel of a shadow region (rows [r0, r1)) passes the colour test itself
// (the floor's spread unsmoothed), so the mixed pixels along a dark object's
// outline, which the smoothing took for a shade of the floor, stay obstacle.
int clearShadows(const cv::Mat& bgr, int r0, int r1, const ColourTest& t, const ShadowScratch& s, cv::Mat1f& map) {
  const int W = bgr.cols, H = bgr.rows;
  int cleared = 0;
  for (int v2 = r0; v2 < r1; ++v2) {
    const int* l = s.label.ptr<int>(v2);
    const uchar* cand = s.candidate.ptr<uchar>(v2);
    for (int u2 = 0; u2 < s.label.cols; ++u2) {
      if (u2 % 8 == 0 && u2 + 8 <= s.label.cols && !any8(cand + u2)) {
        u2 += 7;
        continue;
      }
      if (!l[u2] || !s.shadow[static_cast<size_t>(s.region[static_cast<size_t>(l[u2])])]) continue;
      for (int v = 2 * v2; v < std::min(2 * v2 + 2, H); ++v) {
        const cv::Vec3b* q = bgr.ptr<cv::Vec3b>(v);
        float* e = map.ptr<float>(v);
        for (int u = 2 * u2; u < std::min(2 * u2 + 2, W); ++u)
          if (e[u] > 0 && t.pass(q[u][0], q[u][1], q[u][2])) e[u] = 0.0f, ++cleared;
      }
    }
  }
  return cleared;
}

}  // namespace

// Only the rows that can hold candidates (from two half rows above the
// highest horizon point) and the safe region's rows are worked on, each image
// once; a frame with no evidence or no candidate stops early.
int shadowsToFloor(const cv::Mat& bgr, const cv::Vec3f& floorBgr, const cv::Vec3f& floorVar, const cv::Mat1b& region,
                   const std::vector<int>& horizon, const ShadowRule& rule, cv::Mat1f& map, ShadowScratch& s) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || map.size() != bgr.size()) return 0;
  const int W = bgr.cols, H = bgr.rows, W2 = (W + 1) / 2, H2 = (H + 1) / 2;
  const float sumF = floorBgr[0] + floorBgr[1] + floorBgr[2];
  if (!(sumF / 3.0f > 1e-3f)) return 0;  // no colour is a shade of black
  halfHorizon(horizon, W, H, s.horizonHalf);
  const std::vector<int>& horizonHalf = s.horizonHalf;
  const int v0 = horizonHalf.empty() ? 0 : std::max(0, *std::min_element(horizonHalf.begin(), horizonHalf.end()) - 2);
  s.candidate.create(H2, W2);
  const auto [e0, e1] = markEvidence(map, horizonHalf, v0, s);
  if (e0 >= e1) return 0;
  const bool haveRegion = region.size() == bgr.size();
  const std::pair<int, int> reg = haveRegion ? halfRowsOf(region) : std::pair{0, 0};
  const bool someRegion = reg.first < reg.second;
  // Half image rows: the evidence's and the region's with margins for the windows.
  const int w0 = std::max(0, (someRegion ? std::min(e0, reg.first) : e0) - 8);
  const int w1 = std::min(H2, (someRegion ? std::max(e1, reg.second) : e1) + 8);
  s.small.create(H2, W2, CV_8UC3);
  s.gray.create(H2, W2);
  s.smooth.create(H2, W2, CV_8UC3);
  s.sum.create(H2, W2);
  halfImage(bgr, w0, w1, s);
  const float spread = std::sqrt(std::max(0.0f, (floorVar[0] + floorVar[1] + floorVar[2]) / 3.0f));
  // The floor's spread after the smoothing (36 pixels), as chromaticity at the pixel's brightness.
  const auto [c0, c1] =
      smoothAndTest(std::max(0, e0 - 1), std::min(H2, e1 + 1), e0, e1, colourTest(floorBgr, rule, spread / 6.0f), s);
  if (c0 >= c1) return 0;
  // Lit floor beside a region: a non-candidate of at least 80 % of the floor's brightness.
  const float litFloor = 0.8f * 255.0f * sumF / 3.0f;
  float floorT = 0.0f;
  if (rule.texture > 0 && someRegion) {
    relativeTexture(std::min(c0, reg.first), std::max(c1, reg.second), reg, s);
    floorT = floorTexture(s.texture, region, reg, s);
  }
  const float grain = someRegion ? floorGrain(s.gray, region, reg) : 0.0f;
  s.label.create(H2, W2);
  const int regions = labelRegions(c0, c1, rule.step, s);
  s.summary.assign(static_cast<size_t>(regions) + 1, RegionSummary{});
  s.regionBlob.assign(static_cast<size_t>(regions) + 1, 0);
  s.atHorizon.assign(static_cast<size_t>(s.blobs) + 1, 0);
  summarise(c0, c1, horizonHalf, rule.texture * floorT, floorT > 0, litFloor, grain, s);
  s.soft.assign(static_cast<size_t>(s.blobs) + 1, 0);
  for (int b = 1; b <= s.blobs; ++b) s.soft[static_cast<size_t>(b)] = softBlob(b, rule, s) ? 1 : 0;
  s.shadow.assign(static_cast<size_t>(regions) + 1, 0);
  for (int i = 1; i <= regions; ++i) {
    const RegionSummary& r = s.summary[static_cast<size_t>(i)];
    const size_t b = static_cast<size_t>(s.regionBlob[static_cast<size_t>(i)]);
    // Upright: a blob that reaches the horizon anywhere. A face of the floor's
    // colour may join a floor shadow at the same brightness along its base (no
    // step to split them); the shadow's blob is then taken for the face's lower
    // part, obstacle, rather than the face for a shadow's far part.
    const bool upright = s.atHorizon[b] >= 2;
    // The median pixel is smoother than the floor (the rim, whose window takes
    // in the step to the floor around, is textured; the median ignores it).
    const bool smooth = floorT > 0 && 2 * r.textured < r.count;
    s.shadow[static_cast<size_t>(i)] = !upright && !smooth && s.soft[b];
  }
  return clearShadows(bgr, c0, c1, colourTest(floorBgr, rule, spread), s, map);
}


}  // namespace sightline::detail
