#pragma once
// The flat-run filter with its table in 16 bits (internal to the perception
// module): the filter reads one table entry per run, scattered over the
// whole table, and at 640 x 480 raisedRowTable's floats (1.2 MB) missed the
// cache on most of those reads; the same decisions from half the memory.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace sightline {

// Per pixel (raisedRowTable's column-major layout), the highest top row that
// keeps a run whose bottom is that pixel: removeFlatRunsTransposed keeps a run
// when its raised row need is not NaN and top <= need + 0.5 (in float), that is
// when top <= floor(need + 0.5f) — clamped to the 16-bit range, NaN and -inf
// as -32768 (no run is kept). Exact for masks of fewer than 32767 rows.
std::vector<std::int16_t> flatRunKeepTable(const std::vector<float>& raisedRow);

// removeFlatRunsMirrored (mask_kernels.hpp) with that table: the same pixels
// cleared. Returns 0 and changes nothing when the sizes do not match or the
// mask has 32767 rows or more.
int removeFlatRunsMirrored(cv::Mat1b& maskT, const std::vector<int>& horizonRow,
                           const std::vector<std::int16_t>& keepTop, cv::Mat1b* mask);

}  // namespace sightline
