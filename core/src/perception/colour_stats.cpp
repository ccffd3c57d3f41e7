// Clarke (seed 003) ch. 5: statistics of the floor colour model.
#include <algorithm>
#include <cmath>

#include "colour_stats.hpp"

namespace sightline::detail {
namespace {
// Parameters read here (checked against the table by a test).
const ChoiceParam kColourSpace{"colour.space"};
}  // namespace

// Mean / variance of the region pixels of a model-space image, single model.
// Hue (HS space, component 0) uses the circular mean and wrapped deviations.
void regionStats(const cv::Mat& space32f3, const cv::Mat1b& region, ColourFloorModel::Space s, cv::Vec3f& mean,
                 cv::Vec3f& var, int& count) {
  double sum[3] = {0, 0, 0}, c = 0, sn = 0;
  count = 0;
  for (int v = 0; v < space32f3.rows; ++v) {
    const cv::Vec3f* p = space32f3.ptr<cv::Vec3f>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = 0; u < space32f3.cols; ++u) {
      if (!r[u]) continue;
      ++count;
      for (int k = 0; k < 3; ++k) sum[k] += p[u][k];
      if (s == ColourFloorModel::Space::HS) {
        c += std::cos(kTwoPi * p[u][0]);
        sn += std::sin(kTwoPi * p[u][0]);
      }
    }
  }
  if (count == 0) return;
  for (int k = 0; k < 3; ++k) mean[k] = static_cast<float>(sum[k] / count);
  if (s == ColourFloorModel::Space::HS) {
    double h = std::atan2(sn, c) / kTwoPi;
    if (h < 0) h += 1.0;
    mean[0] = static_cast<float>(h);
  }
  double sq[3] = {0, 0, 0};
  for (int v = 0; v < space32f3.rows; ++v) {
    const cv::Vec3f* p = space32f3.ptr<cv::Vec3f>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = 0; u < space32f3.cols; ++u) {
      if (!r[u]) continue;
      for (int k = 0; k < 3; ++k) {
        const float d = componentDelta(p[u][k], mean[k], k, s == ColourFloorModel::Space::HS);
        sq[k] += static_cast<double>(d) * d;
      }
    }
  }
  for (int k = 0; k < 3; ++k) var[k] = static_cast<float>(sq[k] / count);
}

// As regionStats, on an 8-bit BGR (RGB space) or HSV (HS space) image, over the
// region's bounding box only.
void regionStats8(const cv::Mat& img, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                  cv::Vec3f& mean, cv::Vec3f& var, int& count) {
  const bool hs = s == ColourFloorModel::Space::HS;
  const float scale[3] = {hs ? 1.0f / 180.0f : 1.0f / 255.0f, 1.0f / 255.0f, hs ? 0.0f : 1.0f / 255.0f};
  count = 0;
  if (box.area() == 0) return;
  if (!hs) {
    // RGB: OpenCV's masked mean / standard deviation over the box.
    cv::Scalar m, sd;
    cv::meanStdDev(img(box), m, sd, region(box));
    count = cv::countNonZero(region(box));
    for (int k = 0; k < 3; ++k) {
      mean[k] = static_cast<float>(m[k] * scale[k]);
      var[k] = static_cast<float>(sd[k] * sd[k] * scale[k] * scale[k]);
    }
    return;
  }
  double c = 0, sn = 0, sum = 0;
  count = 0;
  float hueLut[256][2];
  for (int i = 0; i < 256; ++i) {
    hueLut[i][0] = std::cos(kTwoPi * i * scale[0]);
    hueLut[i][1] = std::sin(kTwoPi * i * scale[0]);
  }
  for (int v = box.y; v < box.y + box.height; ++v) {
    const uchar* p = img.ptr<uchar>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!r[u]) continue;
      ++count;
      c += hueLut[p[3 * u]][0];
      sn += hueLut[p[3 * u]][1];
      sum += p[3 * u + 1];
    }
  }
  mean = {0, 0, 0};
  var = {0, 0, 0};
  if (count == 0) return;
  double h = std::atan2(sn, c) / kTwoPi;
  if (h < 0) h += 1.0;
  mean[0] = static_cast<float>(h);
  mean[1] = static_cast<float>(sum / count * scale[1]);
  double sq0 = 0, sq1 = 0;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const uchar* p = img.ptr<uchar>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!r[u]) continue;
      const float d0 = hueDelta(p[3 * u] * scale[0], mean[0]);
      const float d1 = p[3 * u + 1] * scale[1] - mean[1];
      sq0 += d0 * d0;
      sq1 += d1 * d1;
    }
  }
  var[0] = static_cast<float>(sq0 / count);
  var[1] = static_cast<float>(sq1 / count);
}

void trimmedRegionStats8(const cv::Mat& img, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                         float maxD, int passes, cv::Vec3f& mean, cv::Vec3f& var, int& count, cv::Mat1b& scratch) {
  if (count == 0 || box.area() == 0) return;
  if (scratch.size() != region.size()) scratch.create(region.size());
  scratch.setTo(0);
  if (s != ColourFloorModel::Space::HS) {
    // Start from the per-component median: the majority's colour even when a
    // third of the region is something else (the mean lies between the two).
    int hist[3][256] = {};
    for (int v = box.y; v < box.y + box.height; ++v) {
      const uchar* p = img.ptr<uchar>(v);
      const uchar* r = region.ptr<uchar>(v);
      for (int u = box.x; u < box.x + box.width; ++u)
        if (r[u])
          for (int k = 0; k < 3; ++k) ++hist[k][p[3 * u + k]];
    }
    for (int k = 0; k < 3; ++k) {
      int i = 0;
      for (int acc = 0; i < 255 && (acc += hist[k][i]) * 2 < count; ++i) {
      }
      mean[k] = i / 255.0f;
    }
  }
  float lut[3][256];
  for (int pass = 0; pass < passes; ++pass) {
    fillLut(lut, mean, var, s);
    int inliers = 0;
    for (int v = box.y; v < box.y + box.height; ++v) {
      const uchar* p = img.ptr<uchar>(v);
      const uchar* r = region.ptr<uchar>(v);
      uchar* o = scratch.ptr<uchar>(v);
      for (int u = box.x; u < box.x + box.width; ++u) {
        const uchar* q = p + 3 * u;
        const bool in = r[u] && lut[0][q[0]] + lut[1][q[1]] + lut[2][q[2]] <= maxD;
        o[u] = in ? 255 : 0;
        inliers += in;
      }
    }
    if (3 * inliers < count) return;
    cv::Vec3f m, vv;
    int c = 0;
    regionStats8(img, scratch, box, s, m, vv, c);
    if (c == 0) return;
    mean = m;
    var = vv;
    count = c;
  }
}

ColourFloorModel::Space spaceOf(const ParamValues& p) {
  const int i = p.index(kColourSpace);
  return i == 1 ? ColourFloorModel::Space::HS : (i == 2 ? ColourFloorModel::Space::Chroma : ColourFloorModel::Space::RGB);
}

void toChroma8(const cv::Mat& bgr, cv::Mat& out) {
  out.create(bgr.size(), CV_8UC3);
  static const std::vector<float> inv = [] {
    std::vector<float> t(766, 0.0f);
    for (int i = 1; i < 766; ++i) t[static_cast<size_t>(i)] = 255.0f / static_cast<float>(i);
    return t;
  }();
  for (int v = 0; v < bgr.rows; ++v) {
    const uchar* p = bgr.ptr<uchar>(v);
    uchar* o = out.ptr<uchar>(v);
    for (int u = 0; u < bgr.cols; ++u, p += 3, o += 3) {
      const int sum = p[0] + p[1] + p[2];
      if (sum == 0) {
        o[0] = o[1] = 85;
        o[2] = 0;
        continue;
      }
      const float r = inv[static_cast<size_t>(sum)];
      o[0] = static_cast<uchar>(p[0] * r + 0.5f);
      o[1] = static_cast<uchar>(p[1] * r + 0.5f);
      o[2] = static_cast<uchar>((sum + 1) / 3);
    }
  }
}

// Eq. 5.1 as one table per component of the 8-bit image (BGR, or HSV for HS):
// D = lut[0][c0] + lut[1][c1] + lut[2][c2].
void fillLut(float lut[3][256], const cv::Vec3f& mean, const cv::Vec3f& var, ColourFloorModel::Space s,
             float shadowRatio) {
  for (int k = 0; k < 3; ++k) {
    const float w = 1.0f / (2.0f * var[k] * var[k] + 1.0f);
    for (int i = 0; i < 256; ++i) {
      float d;
      if (s == ColourFloorModel::Space::Chroma) {
        if (k == 2) {
          lut[k][i] = brightnessTerm(i / 255.0f, mean[2], shadowRatio);
          continue;
        }
        d = kChromaScale * (i / 255.0f - mean[k]);
      } else if (s == ColourFloorModel::Space::RGB) d = i / 255.0f - mean[k];
      else if (k == 0) d = i < 180 ? hueDelta(i / 180.0f, mean[0]) : 0.0f;
      else if (k == 1) d = i / 255.0f - mean[1];
      else d = 0.0f;
      lut[k][i] = d * d * w;
    }
  }
}


// Moves `cur` toward `target` by `a`, the short way round for hue (HS component 0).
void blendTowards(cv::Vec3f& cur, const cv::Vec3f& target, float a, bool hueFirst) {
  for (int k = 0; k < 3; ++k) {
    float dm = target[k] - cur[k];
    if (k == 0 && hueFirst) dm = shortHueStep(dm);
    cur[k] += a * dm;
    if (k == 0 && hueFirst) cur[0] -= std::floor(cur[0]);
  }
}

// The modes used for D: those at or above the minimum weight (at least the largest).
int activeModes(const std::vector<ColourFloorModel::Mode>& modes, double minWeight,
                const ColourFloorModel::Mode* out[4]) {
  int n = 0;
  size_t best = 0;
  for (size_t j = 0; j < modes.size(); ++j) {
    if (modes[j].weight > modes[best].weight) best = j;
    if (modes[j].weight >= minWeight && n < 4) out[n++] = &modes[j];
  }
  if (n == 0 && !modes.empty()) out[n++] = &modes[best];
  return n;
}

// Up to about `maxSamples` pixels of the region (inside `box`) of an 8-bit BGR
// (RGB) or HSV (HS) image, as model-space values in an N x 1 CV_32FC3 matrix.
void subsampleRegion(const cv::Mat& img8, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                     int regionCount, int maxSamples, cv::Mat& samples) {
  const bool hs = s == ColourFloorModel::Space::HS;
  const int step = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(regionCount) / maxSamples))));
  samples.create(std::max(1, regionCount / (step * step) + box.width + box.height + 1), 1, CV_32FC3);
  int n = 0;
  for (int v = box.y; v < box.y + box.height; v += step) {
    const uchar* p = img8.ptr<uchar>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width && n < samples.rows; u += step) {
      if (!r[u]) continue;
      const uchar* q = p + 3 * u;
      samples.at<cv::Vec3f>(n++) = hs ? cv::Vec3f(q[0] / 180.0f, q[1] / 255.0f, 0.0f)
                                      : cv::Vec3f(q[0] / 255.0f, q[1] / 255.0f, q[2] / 255.0f);
    }
  }
  samples = samples.rowRange(0, n);
}

// One step of online k-means (hard assignment by eq. 5.1) toward the samples:
// each mode's mean, variance and weight move by `a` toward those of the
// samples nearest to it. Samples farther than `maxD` from every mode (called
// obstacle outright) teach no mode, so that an obstacle entering part of the
// safe region cannot drag the smaller modes toward itself.
void adaptModes(std::vector<ColourFloorModel::Mode>& modes, const cv::Mat& samples, ColourFloorModel::Space s, float a,
                float maxD) {
  if (modes.empty() || samples.rows == 0) return;
  cv::Mat1b member(samples.rows, 1);
  std::vector<int> label(samples.rows);
  for (int i = 0; i < samples.rows; ++i) {
    const cv::Vec3f& q = samples.at<cv::Vec3f>(i);
    float best = maxD;
    label[i] = -1;
    for (size_t j = 0; j < modes.size(); ++j) {
      const float D = likeness(q, modes[j].mean, modes[j].variance, s);
      if (D < best) {
        best = D;
        label[i] = static_cast<int>(j);
      }
    }
  }
  const int inliers = static_cast<int>(std::count_if(label.begin(), label.end(), [](int l) { return l >= 0; }));
  if (inliers == 0) return;
  for (size_t j = 0; j < modes.size(); ++j) {
    for (int i = 0; i < samples.rows; ++i) member(i) = label[i] == static_cast<int>(j) ? 255 : 0;
    cv::Vec3f m, v;
    int count = 0;
    regionStats(samples, member, s, m, v, count);
    const float w = static_cast<float>(count) / inliers;
    modes[j].weight += a * (w - modes[j].weight);
    if (count == 0) continue;
    blendTowards(modes[j].mean, m, a, s == ColourFloorModel::Space::HS);
    for (int k = 0; k < 3; ++k) modes[j].variance[k] += a * (v[k] - modes[j].variance[k]);
  }
}

// regionThreshold: the share of the median D about the model that the region's
// offset from the model may be before the region counts as another surface.
constexpr double kOffsetShare = 0.5;

double regionThreshold(const cv::Mat& src8, const cv::Mat1b& region, const cv::Rect& box, const ColourFloorModel& model,
                       ColourFloorModel::Space s, float shadowRatio, const SpreadRule& rule, double t,
                       std::vector<float>& scratch) {
  const bool tolerant = s == ColourFloorModel::Space::RGB && rule.brightnessWeight < 1;
  // Eq. 5.1 (or brightnessTolerantD) of the region's pixels, every other row and column, against `centre`.
  auto collect = [&](const cv::Vec3f& centre) {
    float l[3][256];
    fillLut(l, centre, model.variance, s, shadowRatio);
    scratch.clear();
    for (int v = box.y; v < box.y + box.height; v += 2) {
      const uchar* rg = region.ptr<uchar>(v);
      const uchar* px = src8.ptr<uchar>(v);
      for (int u = box.x; u < box.x + box.width; u += 2)
        if (rg[u])
          scratch.push_back(tolerant ? brightnessTolerantD(px + 3 * u, centre, rule.brightnessWeight)
                                     : l[0][px[3 * u]] + l[1][px[3 * u + 1]] + l[2][px[3 * u + 2]]);
    }
  };
  auto quantile = [&](double f) {
    const size_t k = std::min(scratch.size() - 1, static_cast<size_t>(f * static_cast<double>(scratch.size())));
    std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k), scratch.end());
    return static_cast<double>(scratch[k]);
  };
  double out = t;
  if (rule.factor > 0) {
    // The median D about the model is the region's spread plus its offset from
    // the model (the squared distance of the region's mean colour). When the
    // offset is most of it (a wall filling the region against a prior or older
    // model), the region is another surface: its spread says nothing of the
    // floor, and the guard decides it. So does a median beyond fMax.
    cv::Vec3d sum(0, 0, 0);
    int count = 0;
    for (int v = box.y; v < box.y + box.height; v += 2) {
      const uchar* rg = region.ptr<uchar>(v);
      const uchar* px = src8.ptr<uchar>(v);
      for (int u = box.x; u < box.x + box.width; u += 2)
        if (rg[u]) {
          ++count;
          for (int k = 0; k < 3; ++k) sum[k] += px[3 * u + k];
        }
    }
    if (count == 0) return t;
    cv::Vec3f centre;
    for (int k = 0; k < 3; ++k)
      centre[k] = static_cast<float>(sum[k] / count / (k == 0 && s == ColourFloorModel::Space::HS ? 180.0 : 255.0));
    collect(model.mean);
    const double median = quantile(0.5);
    const double offset = tolerant ? static_cast<double>(brightnessTolerantD(centre, model.mean, rule.brightnessWeight))
                                   : static_cast<double>(likeness(centre, model.mean, model.variance, s, shadowRatio));
    if (median <= rule.fMax && offset <= kOffsetShare * median)
      out = std::max(out, std::min(rule.factor * median, rule.fMax));
  }
  if (rule.quantile > 0) {
    if (rule.factor <= 0) collect(model.mean);
    if (!scratch.empty()) out = std::max(out, std::min(quantile(rule.quantile), rule.qMax));
  }
  return out;
}

}  // namespace sightline::detail
