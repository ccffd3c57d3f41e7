#include "sightline/widgets/image_convert.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace sightline::gui {

QImage matToQImage(const cv::Mat& mat) {
  if (mat.empty() || mat.depth() != CV_8U) return {};
  switch (mat.channels()) {
    case 1: {
      QImage img(mat.data, mat.cols, mat.rows, static_cast<int>(mat.step), QImage::Format_Grayscale8);
      return img.copy();
    }
    case 3: {
      // BGR -> RGB while copying.
      QImage img(mat.data, mat.cols, mat.rows, static_cast<int>(mat.step), QImage::Format_RGB888);
      return img.rgbSwapped();
    }
    case 4: {
      QImage img(mat.data, mat.cols, mat.rows, static_cast<int>(mat.step), QImage::Format_ARGB32);
      return img.copy();
    }
    default:
      return {};
  }
}

QColor evidenceColour(double t) {
  // A short piecewise-linear approximation of a viridis-like scale (dark blue -> teal -> yellow).
  static constexpr std::array<std::array<int, 3>, 5> stops{{
      {{68, 1, 84}}, {{59, 82, 139}}, {{33, 145, 140}}, {{94, 201, 98}}, {{253, 231, 37}}}};
  if (std::isnan(t)) return QColor(0, 0, 0);
  t = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const auto i = std::min(static_cast<size_t>(t), stops.size() - 2);
  const double f = t - static_cast<double>(i);
  auto mix = [&](int c) { return static_cast<int>(std::lround(stops[i][c] + f * (stops[i + 1][c] - stops[i][c]))); };
  return QColor(mix(0), mix(1), mix(2));
}

QImage evidenceToQImage(const cv::Mat1f& map) {
  if (map.empty()) return {};
  std::array<QRgb, 256> lut{};
  for (int i = 0; i < 256; ++i) lut[i] = evidenceColour(i / 255.0).rgb();
  QImage img(map.cols, map.rows, QImage::Format_RGB32);
  for (int r = 0; r < map.rows; ++r) {
    const float* src = map.ptr<float>(r);
    auto* dst = reinterpret_cast<QRgb*>(img.scanLine(r));
    for (int c = 0; c < map.cols; ++c) {
      const float v = src[c];
      dst[c] = std::isnan(v) ? qRgb(0, 0, 0) : lut[static_cast<int>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f)];
    }
  }
  return img;
}

QColor rangeColour(double range_m, double far_m) {
  const double t = far_m > 0 ? std::clamp(range_m / far_m, 0.0, 1.0) : 1.0;
  // Hue 0 (red) near -> 120 (green) far.
  return QColor::fromHsvF(t * 120.0 / 360.0, 0.9, 1.0);
}

QImage maskOverlayQImage(const cv::Mat& bgr, const cv::Mat1b& mask) {
  QImage base = matToQImage(bgr).convertToFormat(QImage::Format_RGB32);
  if (base.isNull() || mask.empty() || mask.cols != base.width() || mask.rows != base.height()) return base;
  for (int r = 0; r < mask.rows; ++r) {
    auto* px = reinterpret_cast<QRgb*>(base.scanLine(r));
    const uchar* m = mask.ptr<uchar>(r);
    for (int c = 0; c < mask.cols; ++c) {
      const int g = qGray(px[c]) / 2;
      px[c] = m[c] ? qRgb(std::min(255, 150 + g), g / 2, g / 2) : qRgb(g / 2, std::min(255, 90 + g), g / 2 + 20);
    }
  }
  return base;
}

}  // namespace sightline::gui
