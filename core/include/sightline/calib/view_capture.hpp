#pragma once
// Feeding a frame source's images to an intrinsic calibration: the one loop
// behind `calibrate intrinsics` for a folder, a video and a live camera.
// Every image is screened (board found, sharp, unlike the views kept); from a
// file source every view is recorded with its verdict, from a live source
// only the kept ones are (a camera gives thousands of frames without a board)
// and the refused ones are counted. The loop ends with the source, once
// `maxViews` views are kept, or after `timeout_s`.
#include <array>
#include <functional>
#include <string>

#include "sightline/calib/intrinsics.hpp"
#include "sightline/common/frame_source.hpp"

namespace sightline::calib {

struct CaptureOptions {
  int maxViews = 0;        // stop once this many views are kept; 0: no limit
  double timeout_s = 0;    // stop after this long; 0: no limit
  bool recordRefused = true;  // false: refused views are counted, not recorded (live sources)
  // The clock the timeout is measured on (seconds); monotonicSeconds when empty.
  std::function<double()> now;
};

enum class CaptureEnd { SourceEnded, EnoughViews, TimedOut, SourceFailed };
const char* toString(CaptureEnd e);

struct CaptureSummary {
  long long frames = 0;  // images screened (unreadable ones included)
  std::array<long long, 6> byVerdict{};  // indexed by ViewVerdict
  CaptureEnd end = CaptureEnd::SourceEnded;
  std::string sourceError;  // the last error the source gave (SourceFailed: why it stopped)
  long long count(ViewVerdict v) const { return byVerdict[static_cast<size_t>(v)]; }
};

// `onView` sees every screened view (recorded or not), e.g. to print it.
CaptureSummary captureViews(FrameSource& source, IntrinsicsCalibrator& calibrator, const CaptureOptions& options,
                            const std::function<void(const ViewRecord&)>& onView = {});

}  // namespace sightline::calib
