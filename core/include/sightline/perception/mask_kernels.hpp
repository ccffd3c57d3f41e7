#pragma once
// Image kernels of the connected-floor check at half resolution (SIMD where
// the platform has it; the same results as the plain loops they replace).
#include <vector>

#include <opencv2/core.hpp>

namespace sightline {

// dst (rows (H+1)/2, cols (W+1)/2) = 255 where the largest of src's 2 x 2
// block — rows 2v', min(2v'+1, H-1), columns 2u', min(2u'+1, W-1), taken as
// std::max(std::max(row0 pair), std::max(row1 pair)) — is >= thr, else 0.
void maxPoolAtLeast2x2(const cv::Mat1f& src, float thr, cv::Mat1b& dst);

// map(v, u) = 1 where floorHalf(h, k) != 0, reachedHalf(h, k) == 0 and
// map(v, u) < thr, with h = min(v / 2, rows - 1), k = min(u / 2, cols - 1) of
// the half-resolution masks (same size). Returns how many pixels it set.
int raiseUnreachedFloor(const cv::Mat1b& floorHalf, const cv::Mat1b& reachedHalf, float thr, cv::Mat1f& map);

}  // namespace sightline

namespace sightline {

// The time derivative's evidence in one pass: out = 1 where |a - b| > threshold
// (8-bit, OpenCV's THRESH_BINARY on floor(threshold)), else 0; returns how many
// pixels changed. The same as absdiff, threshold and convertTo(1/255).
int changedPixels(const cv::Mat1b& a, const cv::Mat1b& b, double threshold, cv::Mat1f& out);

}  // namespace sightline

namespace sightline {

// removeFlatRunsTransposed (segmenter.hpp) on the transposed mask `maskT`
// that also clears what it clears in `mask` (the same mask, not transposed;
// ignored when null or of another size), so that the two stay in step
// without transposing back.
int removeFlatRunsMirrored(cv::Mat1b& maskT, const std::vector<int>& horizonRow, const std::vector<float>& raisedRow,
                           cv::Mat1b* mask);

}  // namespace sightline
