// The capture loop behind `calibrate intrinsics` (files and live cameras):
// what it records and counts, and when it stops.
#include <gtest/gtest.h>

#include <deque>

#include "board_render.hpp"
#include "sightline/calib/view_capture.hpp"

namespace sightline::calib {
namespace {

// A scripted source: each step is an image, or an error (empty image) the
// source reports; a live one ends by failing, a file one by running out.
class ScriptedSource final : public FrameSource {
 public:
  struct Step {
    cv::Mat image;
    std::string error;
  };
  ScriptedSource(std::deque<Step> steps, bool live, bool endless = false)
      : steps_(std::move(steps)), live_(live), endless_(endless) {}
  std::optional<Frame> next(std::string& error) override {
    ++reads;
    if (steps_.empty()) {
      if (endless_) return Frame{cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(90)), 0, seq_++, {}, ""};
      if (live_) error = "camera stopped delivering frames: scripted";
      failed_ = true;
      return std::nullopt;
    }
    Step s = std::move(steps_.front());
    steps_.pop_front();
    if (!s.error.empty()) {
      error = s.error;
      return std::nullopt;
    }
    return Frame{s.image, 0, seq_++, {}, live_ ? "" : "file" + std::to_string(seq_)};
  }
  bool finished() const override { return failed_ || (!live_ && !endless_ && steps_.empty()); }
  std::string description() const override { return "scripted"; }
  bool isLive() const override { return live_; }
  int reads = 0;

 private:
  std::deque<Step> steps_;
  bool live_, endless_;
  bool failed_ = false;
  std::uint64_t seq_ = 0;
};

struct Views {
  BoardSpec board{9, 6, 0.025};
  test::BoardRenderer renderer{test::intrinsicsTestCamera()};
  cv::Mat pose(size_t i) const { return test::renderPose(renderer, board, test::calibrationPoses()[i]); }
  cv::Mat blank() const { return cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(128)); }
};

TEST(ViewCapture, liveSource_recordsOnlyKeptViews_andStopsAtMaxViews) {
  const Views v;
  const cv::Mat first = v.pose(0);
  ScriptedSource src({{v.blank(), ""}, {first, ""}, {v.blank(), ""}, {first, ""}, {v.pose(1), ""}, {v.pose(2), ""},
                      {v.pose(3), ""}},
                     /*live=*/true);
  IntrinsicsCalibrator cal(v.board);
  CaptureOptions opt;
  opt.maxViews = 3;
  opt.recordRefused = false;
  int seen = 0;
  const CaptureSummary s = captureViews(src, cal, opt, [&](const ViewRecord&) { ++seen; });
  EXPECT_EQ(s.end, CaptureEnd::EnoughViews);
  EXPECT_EQ(cal.keptCount(), 3);
  EXPECT_EQ(cal.views().size(), 3u);  // the refused frames are counted only
  EXPECT_EQ(s.count(ViewVerdict::NoBoard), 2);
  EXPECT_EQ(s.count(ViewVerdict::Duplicate), 1);
  EXPECT_EQ(s.frames, 6);
  EXPECT_EQ(seen, 6);
  EXPECT_EQ(src.reads, 6);  // the seventh frame is never read
}

TEST(ViewCapture, timeout_endsTheCaptureOnTheGivenClock) {
  const Views v;
  ScriptedSource src({}, /*live=*/true, /*endless=*/true);
  IntrinsicsCalibrator cal(v.board);
  CaptureOptions opt;
  opt.timeout_s = 5;
  opt.recordRefused = false;
  double t = 100;
  opt.now = [&t] { return t += 1.0; };  // one second a look at the clock
  const CaptureSummary s = captureViews(src, cal, opt);
  EXPECT_EQ(s.end, CaptureEnd::TimedOut);
  EXPECT_EQ(s.frames, 4);
  EXPECT_EQ(s.count(ViewVerdict::NoBoard), 4);
  EXPECT_TRUE(cal.views().empty());
}

TEST(ViewCapture, cameraThatStops_endsWithItsMessage_keepingWhatWasCaptured) {
  const Views v;
  ScriptedSource src({{v.pose(0), ""}, {v.pose(1), ""}}, /*live=*/true);
  IntrinsicsCalibrator cal(v.board);
  CaptureOptions opt;
  opt.recordRefused = false;
  const CaptureSummary s = captureViews(src, cal, opt);
  EXPECT_EQ(s.end, CaptureEnd::SourceFailed);
  EXPECT_NE(s.sourceError.find("stopped delivering"), std::string::npos) << s.sourceError;
  EXPECT_EQ(cal.keptCount(), 2);
  EXPECT_EQ(s.frames, 2);  // the failure is not a view
}

TEST(ViewCapture, fileSource_recordsEveryView_includingAnUnreadableLastFile) {
  const Views v;
  ScriptedSource src({{v.pose(0), ""}, {v.blank(), ""}, {cv::Mat(), "cannot read image '/data/left99.jpg' (skipped)"}},
                     /*live=*/false);
  IntrinsicsCalibrator cal(v.board);
  const CaptureSummary s = captureViews(src, cal, {});
  EXPECT_EQ(s.end, CaptureEnd::SourceEnded);
  ASSERT_EQ(cal.views().size(), 3u);
  EXPECT_EQ(cal.views()[0].verdict, ViewVerdict::Kept);
  EXPECT_EQ(cal.views()[1].verdict, ViewVerdict::NoBoard);
  EXPECT_EQ(cal.views()[2].verdict, ViewVerdict::Unreadable);
  EXPECT_EQ(cal.views()[2].name, "left99");
  EXPECT_EQ(s.count(ViewVerdict::Unreadable), 1);
}

}  // namespace
}  // namespace sightline::calib
