// Clarke (seed 003) ch. 5: the floor colour model learned offline (learn-floor),
// its colour modes, and its file format.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <fstream>
#include <string_view>

#include <opencv2/imgproc.hpp>

#include "colour_stats.hpp"
#include "sightline/perception/detectors.hpp"

namespace sightline {

using detail::hueDelta;
using detail::kTwoPi;
using detail::regionStats;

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
  if (s == ColourFloorModel::Space::Chroma) {
    cv::Mat c8;
    detail::toChroma8(bgr, c8);
    c8.convertTo(out, CV_32FC3, 1.0 / 255.0);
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
    fs << "space" << (space == Space::HS ? "hs" : (space == Space::Chroma ? "chroma" : "rgb"));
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

namespace {
// OpenCV allocates a matrix from its header (rows, cols, dt) before reading the
// data, so a header of a few bytes could ask for terabytes. Every element takes
// at least one byte of the file (text or base64), so a matrix that claims more
// elements than the file has bytes is refused before it is read (issue 12).
bool matrixFitsTheFile(const cv::FileNode& n, double fileBytes) {
  if (!n.isMap()) return true;  // not a matrix: the reader rejects it later
  double elems = 1;
  if (const cv::FileNode sizes = n["sizes"]; sizes.isSeq()) {  // opencv-nd-matrix
    for (const auto& d : sizes) elems *= d.real();
  } else {
    elems = n["rows"].real() * n["cols"].real();
  }
  const std::string dt = n["dt"].isString() ? n["dt"].string() : std::string();
  const double channels = !dt.empty() && std::isdigit(static_cast<unsigned char>(dt[0])) ? std::atof(dt.c_str()) : 1;
  elems *= channels;
  return std::isfinite(elems) && elems >= 0 && elems <= fileBytes;
}
// The line checks below walk the text's lines (without their '\n') in order:
// `look` answers kFound (the line's 1-based number is returned), kStop (0 is
// returned) or kNext; 0 when no line is found.
enum class LineVerdict { kNext, kFound, kStop };
template <typename Look>
int firstLineWhere(const std::string& text, Look look) {
  int line = 1;
  for (std::size_t b = 0; b < text.size(); ++line) {
    std::size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    const LineVerdict v = look(std::string_view(text.data() + b, e - b));
    if (v != LineVerdict::kNext) return v == LineVerdict::kFound ? line : 0;
    b = e + 1;
  }
  return 0;
}
// 1-based number of the first line that starts with "---" but is not "---", 0 if none.
int firstDashLine(const std::string& text) {
  return firstLineWhere(text, [](std::string_view l) {
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l.substr(0, 3) == "---" && l != "---" ? LineVerdict::kFound : LineVerdict::kNext;
  });
}
// The first line (1-based) that is not blank or a comment after a line
// starting with the document end marker "...", counting the rest of that line;
// 0 if none. OpenCV 4.6's YAML reader loops for ever on a "-" after "..."
// (found by fuzz_floor_model on Dec 24); FileStorage writes no "...", so a
// model file may end with one but hold nothing after it.
int firstLineAfterDocumentEnd(const std::string& text) {
  bool ended = false;
  return firstLineWhere(text, [&ended](std::string_view l) {
    if (!ended && l.substr(0, 3) == "...") {
      ended = true;
      l.remove_prefix(3);
    }
    if (!ended) return LineVerdict::kNext;
    const std::size_t first = l.find_first_not_of(" \t\r");
    return first != std::string_view::npos && l[first] != '#' ? LineVerdict::kFound : LineVerdict::kNext;
  });
}
// The line of the first key when it is indented (0 if not): FileStorage writes
// a YAML file's top-level keys at the start of the line, and OpenCV 4.6's
// reader loops for ever on indented top-level matrix fields followed by a
// dedented line (found by fuzz_floor_model). Directives, comments, "---" and
// JSON files (which start with '{') are not keys.
int firstKeyIndentedLine(const std::string& text) {
  return firstLineWhere(text, [](std::string_view l) {
    const std::size_t first = l.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || l[first] == '#' || l[first] == '%' || l.substr(0, 3) == "---")
      return LineVerdict::kNext;
    if (l[first] == '{') return LineVerdict::kStop;
    return first > 0 ? LineVerdict::kFound : LineVerdict::kStop;
  });
}

// The optional multi-modal part: rows of (weight, mean x3, variance x3).
std::string readModes(const cv::FileNode& node, const std::string& path, ColourFloorModel& m) {
  if (node.empty()) return {};
  cv::Mat mm;
  node >> mm;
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
    if (!cv::checkRange(mm.row(j))) return "floor model '" + path + "': field 'modes' holds NaN or Inf";
    m.modes.push_back(md);
  }
  return {};
}

// The optional per-pixel maps (Clarke ch. 5.1).
std::string readPerPixelMaps(const cv::FileStorage& fs, const std::string& path, ColourFloorModel& m) {
  int perPixel = 0;
  fs["per_pixel"] >> perPixel;
  if (!perPixel) return {};
  fs["mean_map"] >> m.meanMap;
  fs["variance_map"] >> m.varianceMap;
  cv::Mat l;
  fs["learned"] >> l;
  if (m.meanMap.type() != CV_32FC3 || m.varianceMap.type() != CV_32FC3 || l.type() != CV_8UC1 ||
      m.meanMap.size() != m.varianceMap.size() || l.size() != m.meanMap.size())
    return "floor model '" + path + "': fields 'mean_map', 'variance_map', 'learned' are malformed";
  if (!cv::checkRange(m.meanMap) || !cv::checkRange(m.varianceMap))
    return "floor model '" + path + "': field 'mean_map' or 'variance_map' holds NaN or Inf";
  m.learned = l;
  return {};
}
}  // namespace

std::string ColourFloorModel::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.good()) return "cannot read floor model '" + path + "'";
  std::string text;
  try {
    // A directory opens, then its read throws (libstdc++'s filebuf), and that
    // left the loader (found while comparing this loader's old and new paths).
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {
    return "cannot read floor model '" + path + "': " + e.what();
  }
  return loadText(text, path);
}

// The file is read once, here as text: the checks below need the text, and
// OpenCV parses the same bytes from memory (it used to open the file again).
std::string ColourFloorModel::loadText(const std::string& text, const std::string& path) {
  ColourFloorModel m;
  // OpenCV 4.6's YAML reader loops for ever on some inputs with a NUL byte
  // (found by fuzz_floor_model); a model file is text, so refuse them first.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    return "floor model '" + path + "' is not a text file (NUL byte at offset " + std::to_string(nul) + ")";
  // ... and on lines of four dashes ("----x" twice, also found by the fuzzer):
  // the only line FileStorage writes that starts with "---" is the marker.
  if (const int bad = firstDashLine(text); bad > 0)
    return "floor model '" + path + "' line " + std::to_string(bad) + ": only the document marker '---' may start with '---'";
  if (const int bad = firstLineAfterDocumentEnd(text); bad > 0)
    return "floor model '" + path + "' line " + std::to_string(bad) + ": nothing may follow the document end marker '...'";
  if (const int bad = firstKeyIndentedLine(text); bad > 0)
    return "floor model '" + path + "' line " + std::to_string(bad) + ": the first key is indented (top-level keys start the line)";
  try {
    // Format from the first bytes ("%YAML", "{"), as when OpenCV reads a file.
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return "cannot read floor model '" + path + "'";
    const double fileBytes = static_cast<double>(text.size());
    for (const char* f : {"mean", "variance", "modes", "mean_map", "variance_map", "learned"})
      if (!matrixFitsTheFile(fs[f], fileBytes))
        return "floor model '" + path + "': field '" + f + "' claims more elements than the file holds";
    if (static_cast<std::string>(fs["format"]) != "sightline-floor-model")
      return "floor model '" + path + "': field 'format' is not sightline-floor-model";
    const std::string sp = fs["space"];
    if (sp != "rgb" && sp != "hs" && sp != "chroma")
      return "floor model '" + path + "': field 'space' must be rgb, hs or chroma";
    m.space = sp == "hs" ? Space::HS : (sp == "chroma" ? Space::Chroma : Space::RGB);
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
    // NaN or Inf would make every pixel's D NaN: obstacle nowhere, or everywhere.
    if (!cv::checkRange(mean) || !cv::checkRange(var))
      return "floor model '" + path + "': field 'mean' or 'variance' holds NaN or Inf";
    if (!fs["modes_k"].empty()) {
      fs["modes_k"] >> m.modesK;
      if (m.modesK < 1 || m.modesK > 4) return "floor model '" + path + "': field 'modes_k' must be 1 to 4";
    }
    if (std::string e = readModes(fs["modes"], path, m); !e.empty()) return e;
    if (std::string e = readPerPixelMaps(fs, path, m); !e.empty()) return e;
  } catch (const std::exception& e) {  // cv::Exception, or bad_alloc for a matrix of absurd size
    return "cannot read floor model '" + path + "': " + e.what();
  }
  m.valid = true;
  *this = m;
  return "";
}

}  // namespace sightline
