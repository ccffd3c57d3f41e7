// Reference-area histogram method (Ulrich & Nourbakhsh; Lorigo et al.) and the
// image-processing chain of Li et al. (seed 001 §II, §V).
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kHistogramAdaptRate{"histogram.adapt_rate"};
const IntParam kHistogramBins{"histogram.bins"};
const DoubleParam kHistogramMinSaturation{"histogram.min_saturation"};
const DoubleParam kHistogramThreshold{"histogram.threshold"};
const BoolParam kLiBinarise{"li.binarise"};
const DoubleParam kLiCannyHigh{"li.canny_high"};
const DoubleParam kLiCannyLow{"li.canny_low"};
const DoubleParam kLiDomainFraction{"li.domain_fraction"};
const IntParam kLiHoughMaxGapPx{"li.hough_max_gap_px"};
const IntParam kLiHoughMinLengthPx{"li.hough_min_length_px"};
const IntParam kLiHoughThreshold{"li.hough_threshold"};
const DoubleParam kLiMaxWidthFraction{"li.max_width_fraction"};
const IntParam kLiMedianKsize{"li.median_ksize"};
const IntParam kLiMinAreaPx{"li.min_area_px"};
const IntParam kLiMorphKsize{"li.morph_ksize"};
const IntParam kLiThreshold{"li.threshold"};
}  // namespace

std::vector<ParamSpec> HistogramDetector::params() {
  const std::string g = "Reference-area histograms (Ulrich & Nourbakhsh)";
  return {
      {"histogram.enabled", "Histogram detector", "", ParamType::Bool, 0, 0, 1, 1,
       "Compare each pixel with hue and value histograms of the safe region (the colour detector's region).", g,
       {}},
      {"histogram.bins", "Bins", "", ParamType::Int, 32, 4, 128, 1,
       "Number of bins of the hue and the value histogram.", g, {}},
      {"histogram.threshold", "Bin threshold", "of reference", ParamType::Double, 0.005, 0.0, 0.2, 0.001,
       "A pixel whose bin holds less than this fraction of the reference pixels is obstacle.", g, {}},
      {"histogram.min_saturation", "Minimum saturation for hue", "", ParamType::Double, 0.12, 0.0, 1.0, 0.01,
       "Below this saturation hue is meaningless and only the value histogram decides.", g, {}},
      {"histogram.adapt_rate", "Adaptation rate", "per frame", ParamType::Double, 1.0, 0.0, 1.0, 0.01,
       "1 = the histograms of this frame's reference area (Ulrich & Nourbakhsh), less = a running mix.", g, {}},
  };
}

void HistogramDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat& bgr = in.frame->image;
  const int bins = p.get(kHistogramBins);
  const double rate = p.get(kHistogramAdaptRate);
  const int minSat = static_cast<int>(std::lround(255 * p.get(kHistogramMinSaturation)));
  cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);  // H in [0,180), S, V in [0,255]
  const cv::Mat1b region = ColourDetector::safeRegion(bgr.size(), p, in.floorVisible);

  auto hueBin = [&](int h) { return std::min(bins - 1, h * bins / 180); };
  auto valBin = [&](int v) { return std::min(bins - 1, v * bins / 256); };
  std::vector<double> hue(bins, 0.0), val(bins, 0.0);
  double nHue = 0, nVal = 0;
  for (int v = 0; v < hsv_.rows; ++v) {
    const cv::Vec3b* q = hsv_.ptr<cv::Vec3b>(v);
    const uchar* r = region.ptr<uchar>(v);
    for (int u = 0; u < hsv_.cols; ++u) {
      if (!r[u]) continue;
      if (q[u][1] >= minSat) {
        hue[hueBin(q[u][0])] += 1;
        nHue += 1;
      }
      val[valBin(q[u][2])] += 1;
      nVal += 1;
    }
  }
  out.diagnostics.clear();
  out.map.create(bgr.size());
  if (nVal == 0 && !valid_) {
    out.map.setTo(0);
    out.diagnostics["model_valid"] = 0;
    return;
  }
  for (auto& x : hue) x = nHue > 0 ? x / nHue : 0;
  for (auto& x : val) x = nVal > 0 ? x / nVal : 0;
  if (!valid_ || static_cast<int>(hue_.size()) != bins) {
    hue_ = hue;
    val_ = val;
    valid_ = true;
  } else if (nVal > 0) {
    for (int b = 0; b < bins; ++b) {
      hue_[b] += rate * (hue[b] - hue_[b]);
      val_[b] += rate * (val[b] - val_[b]);
    }
  }
  // Per grey level / hue value: is its bin rare in the reference area?
  const double t = p.get(kHistogramThreshold);
  uchar hueRare[256], valRare[256];
  for (int i = 0; i < 256; ++i) {
    hueRare[i] = (i < 180 && nHue > 0) ? hue_[hueBin(i)] < t : 0;
    valRare[i] = val_[valBin(i)] < t;
  }
  int obstacle = 0;
  for (int v = 0; v < hsv_.rows; ++v) {
    const cv::Vec3b* q = hsv_.ptr<cv::Vec3b>(v);
    float* e = out.map.ptr<float>(v);
    for (int u = 0; u < hsv_.cols; ++u) {
      const bool o = valRare[q[u][2]] || (q[u][1] >= minSat && hueRare[q[u][0]]);
      e[u] = o ? 1.0f : 0.0f;
      obstacle += o;
    }
  }
  out.diagnostics["model_valid"] = 1;
  out.diagnostics["obstacle_fraction"] = static_cast<double>(obstacle) / static_cast<double>(out.map.total());
}

std::vector<ParamSpec> LiDetector::params() {
  const std::string g = "Li et al. image processing (seed 001)";
  return {
      {"li.enabled", "Li et al. detector", "", ParamType::Bool, 0, 0, 1, 1,
       "Binarise, median, Canny, morphology, connected components; boxes in the visual domain (seed 001).", g,
       {}},
      {"li.binarise", "Binarise first", "", ParamType::Bool, 1, 0, 1, 1,
       "Apply eq. 2 (grey >= t -> 255) before the median filter; off = work on the grey image.", g, {}},
      {"li.threshold", "Binarisation threshold t", "grey level", ParamType::Int, 128, 0, 255, 1,
       "Eq. 2 threshold (Li et al.: 128).", g, {}},
      {"li.median_ksize", "Median filter size", "px", ParamType::Int, 5, 1, 15, 2,
       "Aperture of the median filter (odd).", g, {}},
      {"li.canny_low", "Canny low threshold", "", ParamType::Double, 50, 0, 1000, 1,
       "Hysteresis low threshold.", g, {}},
      {"li.canny_high", "Canny high threshold", "", ParamType::Double, 150, 1, 1000, 1,
       "Hysteresis high threshold.", g, {}},
      {"li.morph_ksize", "Closing size", "px", ParamType::Int, 5, 1, 31, 1,
       "Square structuring element of the morphological closing that joins broken edges.", g, {}},
      {"li.min_area_px", "Minimum box area", "px", ParamType::Int, 150, 1, 100000, 10,
       "Connected components with a smaller bounding box are noise.", g, {}},
      {"li.max_width_fraction", "Maximum box width", "of image", ParamType::Double, 0.9, 0.05, 1.0, 0.05,
       "Wider components span the view (walls, the floor's far edge) and are not obstacle boxes.", g, {}},
      {"li.domain_fraction", "Visual domain", "of image", ParamType::Double, 0.6, 0.1, 1.0, 0.05,
       "The lower part of the image considered (Li et al.: three-fifths).", g, {}},
      {"li.hough_threshold", "Hough votes", "", ParamType::Int, 60, 1, 1000, 1,
       "Accumulator threshold of the probabilistic Hough transform for wall lines.", g, {}},
      {"li.hough_min_length_px", "Wall line minimum length", "px", ParamType::Int, 60, 1, 2000, 1,
       "Shorter Hough segments are not wall lines.", g, {}},
      {"li.hough_max_gap_px", "Wall line maximum gap", "px", ParamType::Int, 10, 0, 200, 1,
       "Largest gap joined within one Hough segment.", g, {}},
  };
}

void LiDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat1b& gray = *in.gray;  // eq. 1, 0.299 R + 0.587 G + 0.114 B
  const int H = gray.rows, W = gray.cols;
  if (p.get(kLiBinarise))
    cv::threshold(gray, bin_, p.get(kLiThreshold) - 1, 255, cv::THRESH_BINARY);  // eq. 2: >= t -> 255
  else
    gray.copyTo(bin_);
  int k = p.get(kLiMedianKsize);
  if (k % 2 == 0) ++k;
  if (k > 1) cv::medianBlur(bin_, med_, k);
  else bin_.copyTo(med_);
  double lo = p.get(kLiCannyLow), hi = p.get(kLiCannyHigh);
  if (lo > hi) std::swap(lo, hi);
  cv::Canny(med_, edges_, lo, hi, 3, false);
  // Only the visual domain (lower part of the image) counts.
  const int top = std::clamp(static_cast<int>(std::lround(H * (1.0 - p.get(kLiDomainFraction)))), 0, H - 1);
  edges_.rowRange(0, top).setTo(0);
  const int m = p.get(kLiMorphKsize);
  cv::morphologyEx(edges_, closed_, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {m, m}));
  const int n = cv::connectedComponentsWithStats(closed_, labels_, stats_, centroids_, 8, CV_32S);

  boxes_.clear();
  out.map.create(gray.size());
  out.map.setTo(0);
  const int minArea = p.get(kLiMinAreaPx);
  const int maxWidth = static_cast<int>(p.get(kLiMaxWidthFraction) * W);
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(stats_.at<int>(i, cv::CC_STAT_LEFT), stats_.at<int>(i, cv::CC_STAT_TOP),
                     stats_.at<int>(i, cv::CC_STAT_WIDTH), stats_.at<int>(i, cv::CC_STAT_HEIGHT));
    if (r.area() < minArea || r.width > maxWidth) continue;
    boxes_.push_back({r, {r.x + r.width / 2, r.y + r.height - 1}});
    out.map(r).setTo(1.0f);
  }
  // Wall edges as line segments (Li et al. §II.5).
  lines_.clear();
  cv::HoughLinesP(edges_, lines_, 1.0, CV_PI / 180.0, p.get(kLiHoughThreshold),
                  p.get(kLiHoughMinLengthPx), p.get(kLiHoughMaxGapPx));
  out.boxes.clear();
  for (const Box& b : boxes_) out.boxes.push_back({b.box, b.bottomMid, false, {}});
  out.lines.clear();
  for (const cv::Vec4i& l : lines_) out.lines.push_back({{l[0], l[1]}, {l[2], l[3]}, false, {}, {}});
  out.diagnostics.clear();
  out.diagnostics["boxes"] = static_cast<double>(boxes_.size());
  out.diagnostics["lines"] = static_cast<double>(lines_.size());
  out.diagnostics["domain_top_row"] = top;
}

}  // namespace sightline
