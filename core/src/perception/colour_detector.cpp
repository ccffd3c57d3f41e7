// Clarke (seed 003) ch. 5: floor colour model and likeness measure, eq. 5.1.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "perception_util.hpp"
#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

// The hue component (in [0,1), circular) differs from the mean by at most 1/2.
inline float hueDelta(float a, float b) {
  float d = std::fabs(a - b);
  return d > 0.5f ? 1.0f - d : d;
}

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
        const float d = (k == 0 && s == ColourFloorModel::Space::HS) ? hueDelta(p[u][0], mean[0]) : p[u][k] - mean[k];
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

ColourFloorModel::Space spaceOf(const ParamValues& p) {
  return p.getInt("colour.space") == 1 ? ColourFloorModel::Space::HS : ColourFloorModel::Space::RGB;
}

// Eq. 5.1 as one table per component of the 8-bit image (BGR, or HSV for HS):
// D = lut[0][c0] + lut[1][c1] + lut[2][c2].
void fillLut(float lut[3][256], const cv::Vec3f& mean, const cv::Vec3f& var, ColourFloorModel::Space s) {
  for (int k = 0; k < 3; ++k) {
    const float w = 1.0f / (2.0f * var[k] * var[k] + 1.0f);
    for (int i = 0; i < 256; ++i) {
      float d;
      if (s == ColourFloorModel::Space::RGB) d = i / 255.0f - mean[k];
      else if (k == 0) d = i < 180 ? hueDelta(i / 180.0f, mean[0]) : 0.0f;
      else if (k == 1) d = i / 255.0f - mean[1];
      else d = 0.0f;
      lut[k][i] = d * d * w;
    }
  }
}

// Eq. 5.1 for one model-space pixel against one mean / variance.
inline float likeness(const cv::Vec3f& q, const cv::Vec3f& m, const cv::Vec3f& v, ColourFloorModel::Space s) {
  const bool hs = s == ColourFloorModel::Space::HS;
  float D = 0;
  for (int k = 0; k < (hs ? 2 : 3); ++k) {
    const float d = (k == 0 && hs) ? hueDelta(q[0], m[0]) : q[k] - m[k];
    D += d * d / (2.0f * v[k] * v[k] + 1.0f);
  }
  return D;
}

// Moves `cur` toward `target` by `a`, the short way round for hue (HS component 0).
void blendTowards(cv::Vec3f& cur, const cv::Vec3f& target, float a, bool hueFirst) {
  for (int k = 0; k < 3; ++k) {
    float dm = target[k] - cur[k];
    if (k == 0 && hueFirst) {
      if (dm > 0.5f) dm -= 1.0f;
      if (dm < -0.5f) dm += 1.0f;
    }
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

}  // namespace

std::vector<ColourFloorModel::Mode> learnColourModes(const cv::Mat& samplesIn, ColourFloorModel::Space s, int k,
                                                     double minWeight) {
  std::vector<ColourFloorModel::Mode> modes;
  const cv::Mat samples = samplesIn.reshape(3, static_cast<int>(samplesIn.total()));
  const int n = samples.rows;
  if (n == 0 || k < 1) return modes;
  k = std::min(k, n);
  const bool hs = s == ColourFloorModel::Space::HS;
  // Feature space: the components themselves; hue as a point on a circle of
  // circumference 1, so that distances along it are hue differences.
  cv::Mat1f data(n, 3);
  for (int i = 0; i < n; ++i) {
    const cv::Vec3f& q = samples.at<cv::Vec3f>(i);
    if (hs) {
      data(i, 0) = std::cos(kTwoPi * q[0]) / kTwoPi;
      data(i, 1) = std::sin(kTwoPi * q[0]) / kTwoPi;
      data(i, 2) = q[1];
    } else {
      data(i, 0) = q[0];
      data(i, 1) = q[1];
      data(i, 2) = q[2];
    }
  }
  cv::Mat labels, centres;
  // cv::kmeans draws from cv::theRNG(): a fixed seed makes the result
  // repeatable; the caller's generator state is restored afterwards.
  cv::RNG& rng = cv::theRNG();
  const uint64 saved = rng.state;
  rng.state = 0x5167'6874'6c69'6e65ULL;
  cv::kmeans(data, k, labels, cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 20, 1e-5), 2,
             cv::KMEANS_PP_CENTERS, centres);
  rng.state = saved;
  cv::Mat1b member(n, 1);
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < n; ++i) member(i) = labels.at<int>(i) == j ? 255 : 0;
    ColourFloorModel::Mode m;
    int count = 0;
    regionStats(samples, member, s, m.mean, m.variance, count);
    if (count == 0) continue;
    m.weight = static_cast<float>(count) / n;
    modes.push_back(m);
  }
  std::sort(modes.begin(), modes.end(), [](const auto& a, const auto& b) { return a.weight > b.weight; });
  while (modes.size() > 1 && modes.back().weight < minWeight) modes.pop_back();
  return modes;
}

void toModelSpace(const cv::Mat& bgr, ColourFloorModel::Space s, cv::Mat& out) {
  if (s == ColourFloorModel::Space::RGB) {
    bgr.convertTo(out, CV_32FC3, 1.0 / 255.0);
    return;
  }
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);  // 8-bit: H in [0,180), S, V in [0,255]
  out.create(bgr.size(), CV_32FC3);
  for (int v = 0; v < hsv.rows; ++v) {
    const cv::Vec3b* h = hsv.ptr<cv::Vec3b>(v);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(v);
    for (int u = 0; u < hsv.cols; ++u) o[u] = {h[u][0] / 180.0f, h[u][1] / 255.0f, 0.0f};
  }
}

std::string ColourFloorModel::learnFromImages(const std::vector<cv::Mat>& images, const cv::Mat1b& regionIn,
                                              Space s, int k, double minModeWeight) {
  if (images.empty()) return "no floor images given";
  if (k < 1 || k > 4) return "the number of colour modes must be 1 to 4";
  const cv::Size size = images.front().size();
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].type() != CV_8UC3) return "floor image " + std::to_string(i) + " is not an 8-bit colour image";
    if (images[i].size() != size) return "floor image " + std::to_string(i) + " differs in size from the first";
  }
  cv::Mat1b region = regionIn.empty() ? cv::Mat1b(size, 255) : regionIn;
  if (region.size() != size) return "floor region differs in size from the images";
  // Pass 1: per-pixel sums (hue as a unit vector); pass 2: wrapped deviations.
  std::vector<cv::Mat> spaces(images.size());
  for (size_t i = 0; i < images.size(); ++i) toModelSpace(images[i], s, spaces[i]);
  cv::Mat sum = cv::Mat::zeros(size, CV_64FC4);  // c0, c1, c2, sin(hue)
  for (const auto& sp : spaces)
    for (int v = 0; v < size.height; ++v) {
      const cv::Vec3f* p = sp.ptr<cv::Vec3f>(v);
      cv::Vec4d* a = sum.ptr<cv::Vec4d>(v);
      for (int u = 0; u < size.width; ++u) {
        if (s == Space::HS) {
          a[u][0] += std::cos(kTwoPi * p[u][0]);
          a[u][3] += std::sin(kTwoPi * p[u][0]);
        } else {
          a[u][0] += p[u][0];
        }
        a[u][1] += p[u][1];
        a[u][2] += p[u][2];
      }
    }
  const double n = static_cast<double>(spaces.size());
  meanMap.create(size, CV_32FC3);
  varianceMap.create(size, CV_32FC3);
  for (int v = 0; v < size.height; ++v) {
    const cv::Vec4d* a = sum.ptr<cv::Vec4d>(v);
    cv::Vec3f* m = meanMap.ptr<cv::Vec3f>(v);
    for (int u = 0; u < size.width; ++u) {
      double h = a[u][0] / n;
      if (s == Space::HS) {
        h = std::atan2(a[u][3], a[u][0]) / kTwoPi;
        if (h < 0) h += 1.0;
      }
      m[u] = {static_cast<float>(h), static_cast<float>(a[u][1] / n), static_cast<float>(a[u][2] / n)};
    }
  }
  varianceMap.setTo(cv::Scalar::all(0));
  for (const auto& sp : spaces)
    for (int v = 0; v < size.height; ++v) {
      const cv::Vec3f* p = sp.ptr<cv::Vec3f>(v);
      const cv::Vec3f* m = meanMap.ptr<cv::Vec3f>(v);
      cv::Vec3f* q = varianceMap.ptr<cv::Vec3f>(v);
      for (int u = 0; u < size.width; ++u)
        for (int k = 0; k < 3; ++k) {
          const float d = (k == 0 && s == Space::HS) ? hueDelta(p[u][0], m[u][0]) : p[u][k] - m[u][k];
          q[u][k] += static_cast<float>(d * d / n);
        }
    }
  // The single model over all region pixels of all images.
  cv::Mat stacked;
  cv::vconcat(spaces, stacked);
  cv::Mat1b stackedRegion;
  cv::vconcat(std::vector<cv::Mat>(spaces.size(), region), stackedRegion);
  int count = 0;
  regionStats(stacked, stackedRegion, s, mean, variance, count);
  if (count == 0) return "the floor region is empty";
  // Pixels outside the floor region saw something else: the single model there.
  cv::Mat1b outside;
  cv::bitwise_not(region, outside);
  meanMap.setTo(cv::Scalar(mean[0], mean[1], mean[2]), outside);
  varianceMap.setTo(cv::Scalar(variance[0], variance[1], variance[2]), outside);
  modes.clear();
  modesK = k;
  if (k > 1) {
    // k-means on a subsample (about 20000 of the region pixels of all images).
    const int step = std::max(1, count / 20000);
    cv::Mat samples(count / step + 1, 1, CV_32FC3);
    int n = 0, seen = 0;
    for (int v = 0; v < stacked.rows; ++v) {
      const cv::Vec3f* p = stacked.ptr<cv::Vec3f>(v);
      const uchar* r = stackedRegion.ptr<uchar>(v);
      for (int u = 0; u < stacked.cols; ++u)
        if (r[u] && seen++ % step == 0 && n < samples.rows) samples.at<cv::Vec3f>(n++) = p[u];
    }
    modes = learnColourModes(samples.rowRange(0, n), s, k, minModeWeight);
  }
  learned = region.clone();
  space = s;
  valid = true;
  return "";
}

std::string ColourFloorModel::save(const std::string& path) const {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return "cannot write floor model '" + path + "'";
    fs << "format" << "sightline-floor-model" << "version" << 1;
    fs << "space" << (space == Space::HS ? "hs" : "rgb");
    fs << "mean" << cv::Mat(mean).reshape(1, 1) << "variance" << cv::Mat(variance).reshape(1, 1);
    fs << "modes_k" << modesK;
    if (!modes.empty()) {
      cv::Mat1f mm(static_cast<int>(modes.size()), 7);  // weight, mean[3], variance[3] per row
      for (size_t j = 0; j < modes.size(); ++j) {
        mm(static_cast<int>(j), 0) = modes[j].weight;
        for (int k = 0; k < 3; ++k) {
          mm(static_cast<int>(j), 1 + k) = modes[j].mean[k];
          mm(static_cast<int>(j), 4 + k) = modes[j].variance[k];
        }
      }
      fs << "modes" << mm;
    }
    fs << "per_pixel" << !meanMap.empty();
    if (!meanMap.empty()) fs << "mean_map" << meanMap << "variance_map" << varianceMap << "learned" << learned;
  } catch (const cv::Exception& e) {
    return "cannot write floor model '" + path + "': " + e.what();
  }
  return "";
}

std::string ColourFloorModel::load(const std::string& path) {
  ColourFloorModel m;
  if (!std::ifstream(path).good()) return "cannot read floor model '" + path + "'";
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return "cannot read floor model '" + path + "'";
    if (static_cast<std::string>(fs["format"]) != "sightline-floor-model")
      return "floor model '" + path + "': field 'format' is not sightline-floor-model";
    const std::string sp = fs["space"];
    if (sp != "rgb" && sp != "hs") return "floor model '" + path + "': field 'space' must be rgb or hs";
    m.space = sp == "hs" ? Space::HS : Space::RGB;
    cv::Mat mean, var;
    fs["mean"] >> mean;
    fs["variance"] >> var;
    if (mean.total() != 3 || var.total() != 3) return "floor model '" + path + "': field 'mean' or 'variance' is not 3 numbers";
    mean.convertTo(mean, CV_32F);
    var.convertTo(var, CV_32F);
    for (int k = 0; k < 3; ++k) {
      m.mean[k] = mean.at<float>(k);
      m.variance[k] = var.at<float>(k);
    }
    if (!fs["modes_k"].empty()) {
      fs["modes_k"] >> m.modesK;
      if (m.modesK < 1 || m.modesK > 4) return "floor model '" + path + "': field 'modes_k' must be 1 to 4";
    }
    if (!fs["modes"].empty()) {
      cv::Mat mm;
      fs["modes"] >> mm;
      if (mm.cols != 7 || mm.rows < 1 || mm.rows > m.modesK || mm.channels() != 1)
        return "floor model '" + path + "': field 'modes' must be 1 to modes_k rows of 7 numbers";
      mm.convertTo(mm, CV_32F);
      for (int j = 0; j < mm.rows; ++j) {
        ColourFloorModel::Mode md;
        md.weight = mm.at<float>(j, 0);
        for (int k = 0; k < 3; ++k) {
          md.mean[k] = mm.at<float>(j, 1 + k);
          md.variance[k] = mm.at<float>(j, 4 + k);
        }
        if (!std::isfinite(md.weight) || md.weight < 0 || md.weight > 1)
          return "floor model '" + path + "': a mode's weight is not in [0,1]";
        m.modes.push_back(md);
      }
    }
    int perPixel = 0;
    fs["per_pixel"] >> perPixel;
    if (perPixel) {
      fs["mean_map"] >> m.meanMap;
      fs["variance_map"] >> m.varianceMap;
      cv::Mat l;
      fs["learned"] >> l;
      if (m.meanMap.type() != CV_32FC3 || m.varianceMap.type() != CV_32FC3 || l.type() != CV_8UC1 ||
          m.meanMap.size() != m.varianceMap.size() || l.size() != m.meanMap.size())
        return "floor model '" + path + "': fields 'mean_map', 'variance_map', 'learned' are malformed";
      m.learned = l;
    }
  } catch (const cv::Exception& e) {
    return "cannot read floor model '" + path + "': " + e.what();
  }
  m.valid = true;
  *this = m;
  return "";
}

std::vector<ParamSpec> ColourDetector::params() {
  const std::string g = "Colour floor model (Clarke ch. 5)";
  std::vector<ParamSpec> s;
  s.push_back({"colour.enabled", "Colour detector", "", ParamType::Bool, 1, 0, 1, 1,
               "Use the floor colour model (seed 003 ch. 5) in the fusion.", g, {}});
  s.push_back({"colour.space", "Colour space", "", ParamType::Choice, 0, 0, 1, 1,
               "RGB, or hue-saturation (ignores brightness; Clarke found it blind to grey/black obstacles).", g,
               {"rgb", "hs"}});
  s.push_back({"colour.model", "Model", "", ParamType::Choice, 0, 0, 1, 1,
               "One mean/variance per component, or one per pixel (Clarke's 2-D model, ch. 5.1).", g,
               {"single", "per_pixel"}});
  s.push_back({"colour.region", "Safe region", "", ParamType::Choice, 0, 0, 1, 1,
               "Region assumed to be floor for run-time learning: a band at the bottom of the image or a "
               "trapezoid in front of the robot (Lorigo; Ulrich & Nourbakhsh).",
               g, {"bottom_band", "trapezoid"}});
  s.push_back({"colour.band_fraction", "Safe region height", "of image", ParamType::Double, 0.15, 0.02, 0.6, 0.01,
               "Height of the safe region as a fraction of the image height.", g, {}});
  s.push_back({"colour.trap_top_width", "Trapezoid top width", "of image", ParamType::Double, 0.4, 0.05, 1.0, 0.01,
               "Width of the trapezoid's top edge as a fraction of the image width.", g, {}});
  s.push_back({"colour.trap_bottom_width", "Trapezoid bottom width", "of image", ParamType::Double, 0.8, 0.05, 1.0,
               0.01, "Width of the trapezoid's bottom edge as a fraction of the image width.", g, {}});
  s.push_back({"colour.threshold", "Likeness threshold D", "", ParamType::Double, 0.03, 0.0005, 1.5, 0.0005,
               "Threshold on D = sum (p-m)^2/(2v^2+1) (eq. 5.1, components in [0,1]); above it a pixel is "
               "not floor. 0.03 is about 0.1 per RGB component.",
               g, {}});
  s.push_back({"colour.ramp", "Soft ramp", "of threshold", ParamType::Double, 0.5, 0.0, 0.95, 0.05,
               "Evidence rises linearly from 0 at D = t(1-r) to 1 at D = t(1+r); 0 = hard threshold.", g, {}});
  s.push_back({"colour.adapt_rate", "Adaptation rate", "per frame", ParamType::Double, 0.1, 0.0, 1.0, 0.01,
               "How fast the model follows the safe region (1 = relearn every frame, 0 = never change).", g, {}});
  s.push_back({"colour.guard_fraction", "Keep model if region is obstacle", "of region", ParamType::Double, 0.5,
               0.0, 1.0, 0.05,
               "If more than this fraction of the safe region is called obstacle, an obstacle fills it: the old "
               "model is kept (1 = never keep).",
               g, {}});
  s.push_back({"colour.modes", "Colour modes", "", ParamType::Int, 1, 1, 4, 1,
               "Number of floor colours (k-means modes of the safe region, e.g. 2 for tiles and grout); D is "
               "the smallest eq. 5.1 over the modes. 1 = Clarke's single mean/variance. Single model only.",
               g, {}});
  s.push_back({"colour.mode_min_weight", "Minimum mode share", "of region", ParamType::Double, 0.05, 0.0, 0.5, 0.01,
               "Modes holding less than this share of the safe region's pixels are dropped (noise, specks).", g,
               {}});
  return s;
}

cv::Mat1b ColourDetector::safeRegion(const cv::Size& size, const ParamValues& p, const cv::Mat* floorVisible) {
  cv::Mat1b r(size, uchar(0));
  const int h = std::clamp(static_cast<int>(std::lround(p.get("colour.band_fraction") * size.height)), 1,
                           size.height);
  if (p.getInt("colour.region") == 0) {
    r.rowRange(size.height - h, size.height).setTo(255);
  } else {
    const double wt = p.get("colour.trap_top_width"), wb = p.get("colour.trap_bottom_width");
    const cv::Point pts[4] = {
        {static_cast<int>(std::lround(size.width * (1 - wb) / 2)), size.height - 1},
        {static_cast<int>(std::lround(size.width * (1 + wb) / 2)) - 1, size.height - 1},
        {static_cast<int>(std::lround(size.width * (1 + wt) / 2)) - 1, size.height - h},
        {static_cast<int>(std::lround(size.width * (1 - wt) / 2)), size.height - h}};
    cv::fillConvexPoly(r, pts, 4, cv::Scalar(255));
  }
  if (floorVisible && !floorVisible->empty()) cv::bitwise_and(r, *floorVisible, r);
  return r;
}

void ColourDetector::reset() { model_ = prior_; }

void ColourDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat& bgr = in.frame->image;
  const ColourFloorModel::Space s = spaceOf(p);
  const bool perPixel = p.getInt("colour.model") == 1;
  const double t = p.get("colour.threshold"), r = p.get("colour.ramp");
  const float lo = static_cast<float>(t * (1 - r));
  const float inv = r > 0 ? static_cast<float>(1.0 / (2 * r * t)) : 0.0f;

  // The safe region depends only on the size and a few parameters: cache it.
  const std::vector<double> key{p.get("colour.region"), p.get("colour.band_fraction"),
                                p.get("colour.trap_top_width"), p.get("colour.trap_bottom_width")};
  if (regionSize_ != bgr.size() || key != regionKey_) {
    region_ = safeRegion(bgr.size(), p, in.floorVisible);
    regionSize_ = bgr.size();
    regionKey_ = key;
    regionBox_ = cv::boundingRect(region_);
  }
  const cv::Mat1b region = region_;

  // A model in another space or of another size cannot be used: relearn.
  if (model_.valid && (model_.space != s || (!model_.meanMap.empty() && model_.meanMap.size() != bgr.size())))
    model_ = ColourFloorModel{};

  // Single models work on the 8-bit image (BGR, or HSV for HS); the per-pixel
  // model on the float component image.
  cv::Mat src8 = bgr;
  if (s == ColourFloorModel::Space::HS) {
    cv::cvtColor(bgr, work_, cv::COLOR_BGR2HSV);
    src8 = work_;
  }
  if (perPixel) toModelSpace(bgr, s, space_);

  cv::Vec3f regionMean, regionVar;
  int regionCount = 0;
  const double rate = p.get("colour.adapt_rate");
  if (!model_.valid || rate > 0) {
    if (perPixel) regionStats(space_, region, s, regionMean, regionVar, regionCount);
    else regionStats8(src8, region, regionBox_, s, regionMean, regionVar, regionCount);
  }
  const int wantModes = perPixel ? 1 : p.getInt("colour.modes");
  const double minModeWeight = p.get("colour.mode_min_weight");
  if (!model_.valid && regionCount > 0) {
    model_ = ColourFloorModel{};
    model_.space = s;
    model_.mean = regionMean;
    model_.variance = regionVar;
    model_.valid = true;
    if (wantModes > 1) {
      subsampleRegion(src8, region, regionBox_, s, regionCount, 3000, samples_);
      model_.modes = learnColourModes(samples_, s, wantModes, minModeWeight);
      model_.modesK = wantModes;
    }
  }
  if (perPixel && model_.valid && model_.meanMap.empty()) {
    model_.meanMap.create(bgr.size(), CV_32FC3);
    model_.varianceMap.create(bgr.size(), CV_32FC3);
    model_.meanMap.setTo(cv::Scalar(model_.mean[0], model_.mean[1], model_.mean[2]));
    model_.varianceMap.setTo(cv::Scalar(model_.variance[0], model_.variance[1], model_.variance[2]));
    space_.copyTo(model_.meanMap, region);
    model_.learned = region.clone();
  }

  out.map.create(bgr.size());
  out.diagnostics.clear();
  if (!model_.valid) {  // empty safe region (e.g. all above the horizon): no opinion
    out.map.setTo(0);
    out.diagnostics["model_valid"] = 0;
    return;
  }

  // Eq. 5.1 and the ramp to evidence.
  if (!perPixel) {
    // Single model: D is a sum of one table lookup per component.
    float lut[3][256];
    fillLut(lut, model_.mean, model_.variance, s);
    const cv::Mat& src = src8;
    // Multi-modal: one table triple per mode, D = min over the modes.
    const ColourFloorModel::Mode* active[4];
    const int nm = wantModes > 1 && model_.modesK == wantModes ? activeModes(model_.modes, minModeWeight, active) : 0;
    if (nm <= 1) {
      if (nm == 1) fillLut(lut, active[0]->mean, active[0]->variance, s);
      for (int v = 0; v < src.rows; ++v) {
        const uchar* q = src.ptr<uchar>(v);
        float* e = out.map.ptr<float>(v);
        for (int u = 0; u < src.cols; ++u, q += 3) {
          const float D = lut[0][q[0]] + lut[1][q[1]] + lut[2][q[2]];
          e[u] = detail::ramp(D, lo, inv);
        }
      }
    } else {
      float luts[4][3][256];
      for (int j = 0; j < nm; ++j) fillLut(luts[j], active[j]->mean, active[j]->variance, s);
      for (int v = 0; v < src.rows; ++v) {
        const uchar* q = src.ptr<uchar>(v);
        float* e = out.map.ptr<float>(v);
        for (int u = 0; u < src.cols; ++u, q += 3) {
          float D = luts[0][0][q[0]] + luts[0][1][q[1]] + luts[0][2][q[2]];
          for (int j = 1; j < nm; ++j) D = std::min(D, luts[j][0][q[0]] + luts[j][1][q[1]] + luts[j][2][q[2]]);
          e[u] = detail::ramp(D, lo, inv);
        }
      }
    }
    out.diagnostics["modes"] = nm;
  } else {
    const int nk = s == ColourFloorModel::Space::HS ? 2 : 3;
    for (int v = 0; v < space_.rows; ++v) {
      const cv::Vec3f* q = space_.ptr<cv::Vec3f>(v);
      const cv::Vec3f* m = model_.meanMap.ptr<cv::Vec3f>(v);
      const cv::Vec3f* var = model_.varianceMap.ptr<cv::Vec3f>(v);
      float* e = out.map.ptr<float>(v);
      for (int u = 0; u < space_.cols; ++u) {
        float D = 0;
        for (int k = 0; k < nk; ++k) {
          const float d = (k == 0 && s == ColourFloorModel::Space::HS) ? hueDelta(q[u][0], m[u][0]) : q[u][k] - m[u][k];
          D += d * d / (2.0f * var[u][k] * var[u][k] + 1.0f);
        }
        e[u] = detail::ramp(D, lo, inv);
      }
    }
  }

  // Run-time adaptation from the safe region, unless an obstacle fills it.
  int obstacleInRegion = 0;
  for (int v = regionBox_.y; v < regionBox_.y + regionBox_.height; ++v) {
    const uchar* rg = region.ptr<uchar>(v);
    const float* e = out.map.ptr<float>(v);
    for (int u = regionBox_.x; u < regionBox_.x + regionBox_.width; ++u) obstacleInRegion += (rg[u] && e[u] >= 0.5f);
  }
  const double regionObstacle = regionCount > 0 ? static_cast<double>(obstacleInRegion) / regionCount : 0.0;
  const bool keep = regionObstacle > p.get("colour.guard_fraction");
  if (rate > 0 && regionCount > 0 && !keep) {
    const float a = static_cast<float>(rate);
    if (wantModes > 1) {
      subsampleRegion(src8, region, regionBox_, s, regionCount, 3000, samples_);
      if (model_.modesK != wantModes || model_.modes.empty()) {
        // Asked for another number of modes: learn them afresh from this region.
        model_.modes = learnColourModes(samples_, s, wantModes, minModeWeight);
        model_.modesK = wantModes;
      } else {
        adaptModes(model_.modes, samples_, s, a, static_cast<float>(t * (1 + r)));
      }
    }
    for (int k = 0; k < 3; ++k) {
      float dm = regionMean[k] - model_.mean[k];
      if (k == 0 && s == ColourFloorModel::Space::HS) {  // move along the short way round the hue circle
        if (dm > 0.5f) dm -= 1.0f;
        if (dm < -0.5f) dm += 1.0f;
      }
      model_.mean[k] += a * dm;
      if (k == 0 && s == ColourFloorModel::Space::HS) model_.mean[0] -= std::floor(model_.mean[0]);
      model_.variance[k] += a * (regionVar[k] - model_.variance[k]);
    }
    if (perPixel) {
      // Online per-pixel mean and variance inside the region; elsewhere the single model.
      for (int v = 0; v < region.rows; ++v) {
        const uchar* rg = region.ptr<uchar>(v);
        const cv::Vec3f* q = space_.ptr<cv::Vec3f>(v);
        cv::Vec3f* m = model_.meanMap.ptr<cv::Vec3f>(v);
        cv::Vec3f* var = model_.varianceMap.ptr<cv::Vec3f>(v);
        uchar* l = model_.learned.ptr<uchar>(v);
        for (int u = 0; u < region.cols; ++u) {
          if (!rg[u]) continue;
          for (int k = 0; k < 3; ++k) {
            float d = q[u][k] - m[u][k];
            if (k == 0 && s == ColourFloorModel::Space::HS) {
              if (d > 0.5f) d -= 1.0f;
              if (d < -0.5f) d += 1.0f;
            }
            m[u][k] += a * d;
            if (k == 0 && s == ColourFloorModel::Space::HS) m[u][0] -= std::floor(m[u][0]);
            var[u][k] += a * (d * d - var[u][k]);
          }
          l[u] = 255;
        }
      }
      cv::Mat1b notLearned;
      cv::bitwise_not(model_.learned, notLearned);
      model_.meanMap.setTo(cv::Scalar(model_.mean[0], model_.mean[1], model_.mean[2]), notLearned);
      model_.varianceMap.setTo(cv::Scalar(model_.variance[0], model_.variance[1], model_.variance[2]), notLearned);
    }
  }
  out.diagnostics["model_valid"] = 1;
  out.diagnostics["model_kept"] = keep ? 1 : 0;
  out.diagnostics["region_obstacle_fraction"] = regionObstacle;
  for (int k = 0; k < 3; ++k) {
    out.diagnostics["mean" + std::to_string(k)] = model_.mean[k];
    out.diagnostics["variance" + std::to_string(k)] = model_.variance[k];
  }
}

}  // namespace sightline
