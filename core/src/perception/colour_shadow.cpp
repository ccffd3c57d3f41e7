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

// Relative texture at half resolution: the mean absolute deviation from the
// 3 x 3 mean over a 7 x 7 window, divided by the local brightness (a shadow
// scales the texture and the brightness together).
void relativeTexture(const cv::Mat1b& gray, ShadowScratch& s) {
  gray.convertTo(s.bright, CV_32F);
  cv::blur(s.bright, s.tmp, {3, 3});
  cv::absdiff(s.bright, s.tmp, s.tmp);
  cv::blur(s.tmp, s.texture, {7, 7});
  cv::blur(s.bright, s.tmp, {7, 7});
  cv::max(s.tmp, 2.0f, s.tmp);
  cv::divide(s.texture, s.tmp, s.texture);
}

// The floor's relative texture: the median over the safe region (half resolution).
float floorTexture(const cv::Mat1f& texture, const cv::Mat1b& region) {
  std::vector<float> t;
  for (int v = 0; v < region.rows; v += 2) {
    const uchar* r = region.ptr<uchar>(v);
    for (int u = 0; u < region.cols; u += 2)
      if (r[u]) t.push_back(texture(std::min(v / 2, texture.rows - 1), std::min(u / 2, texture.cols - 1)));
  }
  if (t.empty()) return 0.0f;
  std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

// Half pixels whose full-resolution evidence is above 0 somewhere and whose
// smoothed colour passes shadowColour.
// Rows more than two half rows above the horizon (`horizonHalf`, per half
// column; empty: none known) hold no candidates: a shadow lies on the floor,
// and the rows at the horizon are enough to see that a blob reaches it.
void markCandidates(const cv::Mat1f& map, const cv::Vec3f& floorBgr, float spread, const ShadowRule& rule,
                    const std::vector<int>& horizonHalf, ShadowScratch& s) {
  const int W2 = s.smooth.cols, H2 = s.smooth.rows;
  s.candidate.create(H2, W2);
  for (int v2 = 0; v2 < H2; ++v2) {
    const cv::Vec3b* q = s.smooth.ptr<cv::Vec3b>(v2);
    const int v = 2 * v2, vn = std::min(v + 1, map.rows - 1);
    const float *e0 = map.ptr<float>(v), *e1 = map.ptr<float>(vn);
    uchar* c = s.candidate.ptr<uchar>(v2);
    for (int u2 = 0; u2 < W2; ++u2) {
      const int u = 2 * u2, un = std::min(u + 1, map.cols - 1);
      c[u2] = 0;
      if (!horizonHalf.empty() && v2 < horizonHalf[static_cast<size_t>(u2)] - 2) continue;
      if (!(e0[u] > 0 || e0[un] > 0 || e1[u] > 0 || e1[un] > 0)) continue;
      const cv::Vec3f p(q[u2][0] / 255.0f, q[u2][1] / 255.0f, q[u2][2] / 255.0f);
      const float b = (p[0] + p[1] + p[2]) / 3.0f;
      // The floor's spread after the smoothing (36 pixels), as chromaticity at this brightness.
      const float noise = b > 1e-3f ? spread / (6.0f * b) : 1.0f;
      c[u2] = shadowColour(p, floorBgr, noise, rule) ? 255 : 0;
    }
  }
}

struct RegionSummary {
  int count = 0, atHorizon = 0;  // pixels, those at or above the horizon
  int textured = 0;              // and those with the floor's texture (at least textureMin)
  double brightness = 0;         // summed (grey levels)
};

// Sharpness of the edge from region pixel (u, v) toward its neighbour at
// (u + du, v + dv), on the half-resolution grey image: the steepest one-pixel
// step among the seven between (u - 3 du) and (u + 4 du), less the floor's own
// step noise `grain`, over the whole step between those ends. About 1 at a
// sharp outline (1/2 when a mixed pixel splits it), 1/w across a penumbra w
// half pixels wide; -1 where there is no step.
float edgeSharpness(const cv::Mat1b& g, int u, int v, int du, int dv, float grain) {
  auto at = [&](int i) {
    return static_cast<float>(g(std::clamp(v + i * dv, 0, g.rows - 1), std::clamp(u + i * du, 0, g.cols - 1)));
  };
  const float wide = std::fabs(at(4) - at(-3));
  if (wide < 4.0f + grain) return -1.0f;
  float near = 0;
  for (int i = -3; i < 4; ++i) near = std::max(near, std::fabs(at(i + 1) - at(i)));
  return std::max(0.0f, near - grain) / wide;
}

// The floor's step noise: twice the median one-pixel grey step over the safe
// region (half resolution), the largest step its grain gives a few pixels.
float floorGrain(const cv::Mat1b& gray, const cv::Mat1b& region) {
  std::vector<float> d;
  for (int v = 0; v + 1 < region.rows; v += 2) {
    const uchar* r = region.ptr<uchar>(v);
    for (int u = 0; u + 3 < region.cols; u += 2) {
      const int v2 = std::min(v / 2, gray.rows - 1), u2 = std::min(u / 2, gray.cols - 2);
      if (r[u]) d.push_back(std::fabs(static_cast<float>(gray(v2, u2 + 1)) - gray(v2, u2)));
    }
  }
  if (d.empty()) return 0.0f;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return 2.0f * d[d.size() / 2];
}

// One region of candidates from (u0, v0): 4-neighbours of one surface (a
// brightness step of at most rule.step) are joined. Labels it `id`; its pixels
// beside the lit floor (a non-candidate at least `litFloor` bright) add the
// sharpness of that edge to s.edge as (id, sharpness).
RegionSummary growRegion(int u0, int v0, int id, const std::vector<int>& horizonHalf, const ShadowRule& rule,
                         float textureMin, float litFloor, float grain, ShadowScratch& s) {
  RegionSummary r;
  const int W2 = s.candidate.cols, H2 = s.candidate.rows;
  auto brightness = [&](int u, int v) {
    const cv::Vec3b& q = s.smooth.at<cv::Vec3b>(v, u);
    return (q[0] + q[1] + q[2]) / 3.0f;
  };
  s.stack.clear();
  s.stack.push_back(v0 * W2 + u0);
  s.label(v0, u0) = id;
  while (!s.stack.empty()) {
    const int i = s.stack.back();
    s.stack.pop_back();
    const int u = i % W2, v = i / W2;
    ++r.count;
    r.textured += s.texture(v, u) >= textureMin;
    const int hh = horizonHalf.empty() ? -1 : horizonHalf[static_cast<size_t>(u)];
    if (hh > 0 && hh < H2 && v <= hh + 1) ++r.atHorizon;
    const float b = brightness(u, v);
    r.brightness += b;
    const int nu[4] = {u - 1, u + 1, u, u}, nv[4] = {v, v, v - 1, v + 1};
    for (int k = 0; k < 4; ++k) {
      if (nu[k] < 0 || nu[k] >= W2 || nv[k] < 0 || nv[k] >= H2) continue;
      const float bn = brightness(nu[k], nv[k]);
      if (!s.candidate(nv[k], nu[k])) {
        if (bn < litFloor) continue;
        const float e = edgeSharpness(s.gray, u, v, nu[k] - u, nv[k] - v, grain);
        if (e >= 0) s.edge.emplace_back(static_cast<float>(id), e);
        continue;
      }
      if (s.label(nv[k], nu[k]) != 0 || std::fabs(b - bn) > rule.step * std::max(b, bn) + 1.0f) continue;
      s.label(nv[k], nu[k]) = id;
      s.stack.push_back(nv[k] * W2 + nu[k]);
    }
  }
  return r;
}

int findRoot(std::vector<int>& parent, int a) {
  while (parent[static_cast<size_t>(a)] != a) a = parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
  return a;
}

// Blobs: the regions that touch (a shadow's core and the rings of its
// penumbra, each ring one brightness). Returns each region's blob root.
std::vector<int> blobsOf(const cv::Mat1i& label, int regions) {
  std::vector<int> parent(static_cast<size_t>(regions) + 1);
  for (int i = 0; i <= regions; ++i) parent[static_cast<size_t>(i)] = i;
  auto join = [&](int a, int b) {
    if (a == 0 || b == 0 || a == b) return;
    a = findRoot(parent, a);
    b = findRoot(parent, b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  };
  for (int v = 0; v < label.rows; ++v) {
    const int* l = label.ptr<int>(v);
    const int* below = v + 1 < label.rows ? label.ptr<int>(v + 1) : nullptr;
    for (int u = 0; u < label.cols; ++u) {
      if (u + 1 < label.cols) join(l[u], l[u + 1]);
      if (below) join(l[u], below[u]);
    }
  }
  for (int i = 0; i <= regions; ++i) parent[static_cast<size_t>(i)] = findRoot(parent, i);
  return parent;
}

// Per blob, whether its edge toward the lit floor is soft: the median
// sharpness of that edge at most rule.sharpness. A blob with no such edge is not soft.
std::vector<uchar> softBlobs(const std::vector<int>& blob, const ShadowRule& rule, ShadowScratch& s) {
  const size_t n = blob.size();
  std::vector<std::vector<float>> sharpness(n);
  for (const auto& [id, e] : s.edge) sharpness[static_cast<size_t>(blob[static_cast<size_t>(id)])].push_back(e);
  std::vector<uchar> soft(n, 0);
  for (size_t b = 1; b < n; ++b) {
    std::vector<float>& e = sharpness[b];
    if (e.empty()) continue;
    auto mid = e.begin() + static_cast<long>(e.size() / 2);
    std::nth_element(e.begin(), mid, e.end());
    soft[b] = *mid <= rule.sharpness ? 1 : 0;
  }
  return soft;
}

}  // namespace

int shadowsToFloor(const cv::Mat& bgr, const cv::Vec3f& floorBgr, const cv::Vec3f& floorVar, const cv::Mat1b& region,
                   const std::vector<int>& horizon, const ShadowRule& rule, cv::Mat1f& map, ShadowScratch& s) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || map.size() != bgr.size()) return 0;
  const int W = bgr.cols, H = bgr.rows, W2 = (W + 1) / 2, H2 = (H + 1) / 2;
  cv::resize(bgr, s.small, {W2, H2}, 0, 0, cv::INTER_AREA);
  cv::blur(s.small, s.smooth, {3, 3});
  cv::cvtColor(s.small, s.gray, cv::COLOR_BGR2GRAY);
  const float spread = std::sqrt(std::max(0.0f, (floorVar[0] + floorVar[1] + floorVar[2]) / 3.0f));
  // The horizon at half resolution: a half row sees the floor when both of its full rows do.
  std::vector<int> horizonHalf;
  if (static_cast<int>(horizon.size()) == W) {
    horizonHalf.resize(static_cast<size_t>(W2));
    for (int u2 = 0; u2 < W2; ++u2) {
      const int u = 2 * u2, un = std::min(u + 1, W - 1);
      const int h = std::max(horizon[static_cast<size_t>(u)], horizon[static_cast<size_t>(un)]);
      horizonHalf[static_cast<size_t>(u2)] = h >= H ? H2 : (h + 1) / 2;
    }
  }
  markCandidates(map, floorBgr, spread, rule, horizonHalf, s);
  if (cv::countNonZero(s.candidate) == 0) return 0;
  relativeTexture(s.gray, s);
  // Lit floor beside a region: a non-candidate of at least 80 % of the floor's brightness.
  const float litFloor = 0.8f * 255.0f * (floorBgr[0] + floorBgr[1] + floorBgr[2]) / 3.0f;
  const bool haveRegion = region.size() == bgr.size();
  const float floorT = rule.texture > 0 && haveRegion ? floorTexture(s.texture, region) : 0.0f;
  const float grain = haveRegion ? floorGrain(s.gray, region) : 0.0f;
  s.label.create(H2, W2);
  s.label.setTo(0);
  s.edge.clear();
  std::vector<RegionSummary> regions(1);
  for (int v2 = 0; v2 < H2; ++v2)
    for (int u2 = 0; u2 < W2; ++u2)
      if (s.candidate(v2, u2) && s.label(v2, u2) == 0)
        regions.push_back(growRegion(u2, v2, static_cast<int>(regions.size()), horizonHalf, rule,
                                     rule.texture * floorT, litFloor, grain, s));
  const std::vector<int> blob = blobsOf(s.label, static_cast<int>(regions.size()) - 1);
  const std::vector<uchar> soft = softBlobs(blob, rule, s);
  std::vector<uchar> isShadow(regions.size(), 0);
  // Upright: a blob that reaches the horizon anywhere. A face of the floor's
  // colour may join a floor shadow at the same brightness along its base (no
  // step to split them); the shadow's blob is then taken for the face's lower
  // part, obstacle, rather than the face for a shadow's far part.
  std::vector<int> blobAtHorizon(regions.size(), 0);
  for (size_t i = 1; i < regions.size(); ++i) blobAtHorizon[static_cast<size_t>(blob[i])] += regions[i].atHorizon;
  for (size_t i = 1; i < regions.size(); ++i) {
    const RegionSummary& r = regions[i];
    const bool upright = blobAtHorizon[static_cast<size_t>(blob[i])] >= 2;
    // The median pixel is smoother than the floor (the rim, whose window takes
    // in the step to the floor around, is textured; the median ignores it).
    const bool smooth = floorT > 0 && 2 * r.textured < r.count;
    isShadow[i] = !upright && !smooth && soft[static_cast<size_t>(blob[i])];
  }
  // Each pixel of a shadow region passes the colour test itself (the floor's
  // spread unsmoothed), so the mixed pixels along a dark object's outline,
  // which the smoothing took for a shade of the floor, stay obstacle.
  int cleared = 0;
  for (int v2 = 0; v2 < H2; ++v2) {
    const int* l = s.label.ptr<int>(v2);
    for (int u2 = 0; u2 < W2; ++u2) {
      if (!isShadow[static_cast<size_t>(l[u2])]) continue;
      for (int v = 2 * v2; v < std::min(2 * v2 + 2, H); ++v) {
        const cv::Vec3b* q = bgr.ptr<cv::Vec3b>(v);
        float* e = map.ptr<float>(v);
        for (int u = 2 * u2; u < std::min(2 * u2 + 2, W); ++u) {
          if (!(e[u] > 0)) continue;
          const cv::Vec3f p(q[u][0] / 255.0f, q[u][1] / 255.0f, q[u][2] / 255.0f);
          const float b = (p[0] + p[1] + p[2]) / 3.0f;
          if (b > 1e-3f && shadowColour(p, floorBgr, spread / b, rule)) e[u] = 0.0f, ++cleared;
        }
      }
    }
  }
  return cleared;
}

}  // namespace sightline::detail
