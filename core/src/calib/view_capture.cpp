#include "sightline/calib/view_capture.hpp"

#include <filesystem>

namespace sightline::calib {

const char* toString(CaptureEnd e) {
  switch (e) {
    case CaptureEnd::SourceEnded: return "the input ended";
    case CaptureEnd::EnoughViews: return "enough views kept";
    case CaptureEnd::TimedOut: return "timed out";
    case CaptureEnd::SourceFailed: return "the source failed";
  }
  return "?";
}

namespace {
// A folder's unreadable file arrives as an error "cannot read image 'PATH' ...":
// named by its file, like the images that could be read.
std::string unreadableName(const std::string& error, long long position) {
  const size_t a = error.find('\''), b = error.rfind('\'');
  if (a < b && b != std::string::npos)
    return std::filesystem::path(error.substr(a + 1, b - a - 1)).stem().string();
  return "input " + std::to_string(position);
}
}  // namespace

CaptureSummary captureViews(FrameSource& source, IntrinsicsCalibrator& cal, const CaptureOptions& opt,
                            const std::function<void(const ViewRecord&)>& onView) {
  const std::function<double()> now = opt.now ? opt.now : monotonicSeconds;
  const double t0 = now();
  CaptureSummary s;
  const auto take = [&](ViewRecord v) {
    ++s.frames;
    ++s.byVerdict[static_cast<size_t>(v.verdict)];
    if (onView) onView(v);
    if (opt.recordRefused || v.verdict == ViewVerdict::Kept) cal.record(std::move(v));
  };
  for (;;) {
    if (opt.maxViews > 0 && cal.keptCount() >= opt.maxViews) {
      s.end = CaptureEnd::EnoughViews;
      break;
    }
    if (opt.timeout_s > 0 && now() - t0 >= opt.timeout_s) {
      s.end = CaptureEnd::TimedOut;
      break;
    }
    if (source.finished()) break;
    std::string err;
    auto frame = source.next(err);
    if (frame) {
      const std::string name = frame->name.empty() ? "frame" + std::to_string(frame->seq) : frame->name;
      take(cal.screenView(name, frame->image));
      continue;
    }
    if (err.empty()) continue;
    s.sourceError = err;
    // A camera that stops ends the capture; a folder's unreadable file (even
    // its last one, after which the source is finished) is a refused view.
    if (source.isLive() && source.finished()) {
      s.end = CaptureEnd::SourceFailed;
      break;
    }
    take(cal.screenView(unreadableName(err, s.frames), cv::Mat()));
  }
  return s;
}

}  // namespace sightline::calib
