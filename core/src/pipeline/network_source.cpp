// Network cameras (issue 11): HTTP MJPEG and RTSP by URL through OpenCV's
// FFmpeg backend, reconnected with back-off when the stream dies.
#include <algorithm>
#include <chrono>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "quiet_video.hpp"
#include "sightline/pipeline/frame_source.hpp"

namespace sightline {
namespace {

std::string secondsText(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

// Opens the URL with both timeouts so that neither a dead host nor a stalled stream blocks for long.
std::unique_ptr<cv::VideoCapture> openUrl(const std::string& url, const NetworkStreamOptions& o, std::string& why) {
  auto cap = std::make_unique<cv::VideoCapture>();
  const detail::QuietVideoLibraries quiet;
  try {
    cap->open(url, cv::CAP_FFMPEG,
              {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, o.openTimeout_ms, cv::CAP_PROP_READ_TIMEOUT_MSEC, o.readTimeout_ms});
  } catch (const cv::Exception& e) {
    why = e.what();
    return nullptr;
  }
  if (!cap->isOpened()) {
    why = "no stream there (host down, wrong path, or not MJPEG/RTSP)";
    return nullptr;
  }
  return cap;
}

class NetworkStreamSource final : public FrameSource {
 public:
  NetworkStreamSource(std::string url, std::unique_ptr<cv::VideoCapture> cap, NetworkStreamOptions o)
      : url_(std::move(url)), cap_(std::move(cap)), opt_(o), retry_s_(o.firstRetry_s) {}

  std::optional<Frame> next(std::string& error) override {
    if (!cap_ && !reconnect(error)) return std::nullopt;
    cv::Mat img;
    bool ok = false;
    try {
      ok = cap_->read(img) && !img.empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) {
      cap_.reset();
      nextAttempt_s_ = monotonicSeconds() + retry_s_;
      error = "network stream " + url_ + " lost: reconnecting in " + secondsText(retry_s_);
      return std::nullopt;
    }
    if (attempts_ > 0) {
      error = "network stream " + url_ + " reconnected after " + std::to_string(attempts_) + " attempt" +
              (attempts_ == 1 ? "" : "s");
      attempts_ = 0;
    }
    retry_s_ = opt_.firstRetry_s;
    Frame f;
    if (img.channels() == 1) cv::cvtColor(img, f.image, cv::COLOR_GRAY2BGR);
    else if (img.channels() == 4) cv::cvtColor(img, f.image, cv::COLOR_BGRA2BGR);
    else f.image = img;
    f.seq = seq_++;
    f.t_s = monotonicSeconds();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06llu", static_cast<unsigned long long>(f.seq));
    f.name = buf;
    return f;
  }
  bool finished() const override { return false; }  // a network camera is retried, never given up
  std::string description() const override { return "network stream " + url_; }
  bool isLive() const override { return true; }

 private:
  // One attempt when it is due; until then a short wait, so that stop() is never held up for long.
  bool reconnect(std::string& error) {
    const double now = monotonicSeconds();
    if (now < nextAttempt_s_) {
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(0.1, nextAttempt_s_ - now)));
      return false;
    }
    ++attempts_;
    std::string why;
    cap_ = openUrl(url_, opt_, why);
    if (cap_) return true;
    retry_s_ = std::min(retry_s_ * 2, opt_.maxRetry_s);
    nextAttempt_s_ = monotonicSeconds() + retry_s_;
    error = "network stream " + url_ + " down (" + why + "): attempt " + std::to_string(attempts_) +
            ", next in " + secondsText(retry_s_);
    return false;
  }

  std::string url_;
  std::unique_ptr<cv::VideoCapture> cap_;
  NetworkStreamOptions opt_;
  double retry_s_, nextAttempt_s_ = 0;
  int attempts_ = 0;
  std::uint64_t seq_ = 0;
};

}  // namespace

bool isNetworkUrl(const std::string& spec) {
  for (const char* scheme : {"http://", "https://", "rtsp://", "rtsps://"})
    if (spec.rfind(scheme, 0) == 0) return true;
  return false;
}

std::unique_ptr<FrameSource> openNetworkStream(const std::string& url, std::string& error,
                                               const NetworkStreamOptions& opt) {
  if (!isNetworkUrl(url)) {
    error = "'" + url + "' is no network camera URL (http://, https://, rtsp://, rtsps://)";
    return nullptr;
  }
  std::string why;
  auto cap = openUrl(url, opt, why);
  if (!cap) {
    error = "cannot open network stream " + url + ": " + why;
    return nullptr;
  }
  return std::make_unique<NetworkStreamSource>(url, std::move(cap), opt);
}

}  // namespace sightline
