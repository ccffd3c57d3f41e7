#pragma once
// cv::Mat -> QImage conversions and the colour scales the panes share.
// Everything that turns OpenCV data into Qt pixels lives here (and only in widgets/).
#include <QColor>
#include <QImage>

#include <opencv2/core.hpp>

namespace sightline::gui {

// BGR 8UC3, grey 8UC1 or BGRA 8UC4 -> a deep-copied QImage (safe to keep after the Mat dies).
// An empty or unsupported Mat gives a null QImage.
QImage matToQImage(const cv::Mat& mat);

// Float map in [0,1] (e.g. obstacle evidence) -> colour image through a perceptual
// dark-blue -> yellow scale. Values outside [0,1] are clamped, NaN is black.
QImage evidenceToQImage(const cv::Mat1f& map);

// Colour for a floor range: red when near, through yellow, to green at `far_m` and beyond.
QColor rangeColour(double range_m, double far_m);

// The evidence colour scale at t in [0,1] (used by legends too).
QColor evidenceColour(double t);

// The camera image dimmed, obstacle pixels (mask != 0) tinted red and floor
// tinted green. If the mask is empty or of another size, the plain image.
QImage maskOverlayQImage(const cv::Mat& bgr, const cv::Mat1b& mask);

}  // namespace sightline::gui
