#include <algorithm>
#include <cctype>
#include <filesystem>
#include <mutex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "quiet_video.hpp"
#include "sightline/pipeline/frame_source.hpp"
#include "sightline/pipeline/frame_source_controls.hpp"

namespace fs = std::filesystem;

namespace sightline {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

cv::Mat toBgr(const cv::Mat& in) {
  if (in.empty()) return in;
  cv::Mat out;
  if (in.channels() == 1) cv::cvtColor(in, out, cv::COLOR_GRAY2BGR);
  else if (in.channels() == 4) cv::cvtColor(in, out, cv::COLOR_BGRA2BGR);
  else out = in;
  if (out.depth() != CV_8U) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(out.reshape(1), &lo, &hi);
    out.convertTo(out, CV_8U, hi > 255 ? 255.0 / hi : 1.0);
  }
  return out;
}

class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(std::string dir, std::vector<std::string> files) : dir_(std::move(dir)), files_(std::move(files)) {}
  std::optional<Frame> next(std::string& error) override {
    if (i_ < files_.size()) {
      const std::string path = files_[i_++];
      cv::Mat img = toBgr(cv::imread(path, cv::IMREAD_UNCHANGED));
      if (img.empty()) {
        // One message per unreadable file; the caller goes on with the next.
        error = "cannot read image '" + path + "' (skipped)";
        return std::nullopt;
      }
      Frame f;
      f.image = img;
      f.seq = seq_++;
      f.t_s = monotonicSeconds();  // every source stamps frames on the steady clock
      f.name = fs::path(path).stem().string();
      return f;
    }
    return std::nullopt;
  }
  bool finished() const override { return i_ >= files_.size(); }
  std::string description() const override { return "image folder " + dir_; }
  bool isLive() const override { return false; }
  long long frameCount() const override { return static_cast<long long>(files_.size()); }

 private:
  std::string dir_;
  std::vector<std::string> files_;
  size_t i_ = 0;
  std::uint64_t seq_ = 0;
};

// A local camera's properties, set between the capture thread's reads; the
// source detaches it when it closes (then set fails and get gives nothing).
class V4l2Controls final : public CameraControls {
 public:
  V4l2Controls(cv::VideoCapture* cap, std::string device) : cap_(cap), device_(std::move(device)) {}
  std::string device() const override { return device_; }
  bool set(int property, double value) override {
    std::lock_guard lk(m_);
    try {
      return cap_ && cap_->set(property, value);
    } catch (const cv::Exception&) {
      return false;
    }
  }
  std::optional<double> get(int property) const override {
    std::lock_guard lk(m_);
    if (!cap_) return std::nullopt;
    const double v = cap_->get(property);
    return v == -1 ? std::nullopt : std::optional<double>(v);  // OpenCV's "not supported"
  }
  std::mutex& mutex() const { return m_; }
  void detach() {
    std::lock_guard lk(m_);
    cap_ = nullptr;
  }
  bool attached() const {
    std::lock_guard lk(m_);
    return cap_ != nullptr;
  }

 private:
  mutable std::mutex m_;
  cv::VideoCapture* cap_;
  std::string device_;
};

std::mutex gActiveMutex;
std::weak_ptr<V4l2Controls> gActive;

class CaptureSource final : public FrameSource {
 public:
  CaptureSource(std::unique_ptr<cv::VideoCapture> cap, std::string desc, bool live, std::string stem)
      : cap_(std::move(cap)), desc_(std::move(desc)), live_(live), stem_(std::move(stem)) {}
  ~CaptureSource() override {
    if (controls_) controls_->detach();
  }
  // A camera's controls (activeCameraControls) while this source is open.
  void publishControls(const std::string& device) {
    controls_ = std::make_shared<V4l2Controls>(cap_.get(), device);
    std::lock_guard lk(gActiveMutex);
    gActive = controls_;
  }
  std::optional<Frame> next(std::string& error) override {
    cv::Mat img;
    bool ok = false;
    if (controls_) {
      std::lock_guard lk(controls_->mutex());
      ok = cap_->read(img);
    } else {
      ok = cap_->read(img);
    }
    if (!ok || img.empty()) {
      if (live_) error = "camera stopped delivering frames: " + desc_;
      ended_ = true;
      return std::nullopt;
    }
    Frame f;
    f.image = toBgr(img);
    f.seq = seq_++;
    f.t_s = monotonicSeconds();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%06llu", static_cast<unsigned long long>(f.seq));
    f.name = live_ ? std::string(buf) : stem_ + "_" + buf;
    return f;
  }
  bool finished() const override { return ended_; }
  std::string description() const override { return desc_; }
  bool isLive() const override { return live_; }
  long long frameCount() const override {
    if (live_) return -1;
    const double n = cap_->get(cv::CAP_PROP_FRAME_COUNT);
    return n > 0 ? static_cast<long long>(n) : -1;
  }

 private:
  std::unique_ptr<cv::VideoCapture> cap_;
  std::string desc_;
  bool live_;
  std::string stem_;
  std::uint64_t seq_ = 0;
  bool ended_ = false;
  std::shared_ptr<V4l2Controls> controls_;
};

const char* kImageExt[] = {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff"};

}  // namespace

std::vector<std::string> listImageFiles(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string ext = lower(e.path().extension().string());
    for (const char* x : kImageExt)
      if (ext == x) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::unique_ptr<FrameSource> openImageFolder(const std::string& dir, std::string& error) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    error = "'" + dir + "' is not a folder";
    return nullptr;
  }
  auto files = listImageFiles(dir);
  if (files.empty()) {
    error = "folder '" + dir + "' holds no image files (png, jpg, bmp, ppm, pgm, tif)";
    return nullptr;
  }
  return std::make_unique<ImageFolderSource>(dir, std::move(files));
}

std::unique_ptr<FrameSource> openVideoFile(const std::string& path, std::string& error) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    error = "video file '" + path + "' does not exist";
    return nullptr;
  }
  auto cap = std::make_unique<cv::VideoCapture>();
  const detail::QuietVideoLibraries quiet;
  try {
    cap->open(path, cv::CAP_FFMPEG);
    if (!cap->isOpened()) cap->open(path);
  } catch (const cv::Exception& e) {
    error = "cannot open video '" + path + "': " + e.what();
    return nullptr;
  }
  if (!cap->isOpened()) {
    error = "cannot open video '" + path + "' (unknown format or codec)";
    return nullptr;
  }
  return std::make_unique<CaptureSource>(std::move(cap), "video " + path, false, fs::path(path).stem().string());
}

std::unique_ptr<FrameSource> openCamera(const std::string& indexOrDevice, std::string& error) {
  auto cap = std::make_unique<cv::VideoCapture>();
  const bool isIndex = !indexOrDevice.empty() && std::all_of(indexOrDevice.begin(), indexOrDevice.end(), ::isdigit);
  try {
    if (isIndex) cap->open(std::stoi(indexOrDevice), cv::CAP_V4L2);
    else cap->open(indexOrDevice, cv::CAP_V4L2);
  } catch (const std::exception& e) {
    error = "cannot open camera '" + indexOrDevice + "': " + e.what();
    return nullptr;
  }
  if (!cap->isOpened()) {
    error = "cannot open camera '" + indexOrDevice + "' (no such V4L2 device, or busy)";
    return nullptr;
  }
  auto src = std::make_unique<CaptureSource>(std::move(cap), "camera " + indexOrDevice, true, "camera");
  src->publishControls(isIndex ? "/dev/video" + indexOrDevice : indexOrDevice);
  return src;
}

std::shared_ptr<CameraControls> activeCameraControls() {
  std::shared_ptr<V4l2Controls> c;
  {
    std::lock_guard lk(gActiveMutex);
    c = gActive.lock();
  }
  return c && c->attached() ? c : nullptr;
}

std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, std::string& error) {
  if (spec.rfind("sim:", 0) == 0) {
    // The pipeline module knows no simulator; sessions resolve "sim:" themselves.
    error = "source '" + spec + "' is the simulator, which this program cannot open here "
            "(use a session: the GUI or sightline-cli run)";
    return nullptr;
  }
  if (spec.rfind("camera:", 0) == 0) return openCamera(spec.substr(7), error);
  if (spec.rfind("/dev/video", 0) == 0) return openCamera(spec, error);
  if (isNetworkUrl(spec)) return openNetworkStream(spec, error);
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return openImageFolder(spec, error);
  if (fs::exists(spec, ec)) return openVideoFile(spec, error);
  error = "no such source '" + spec + "' (expected camera:N, /dev/videoN, an http:// or rtsp:// URL, a folder or a video file)";
  return nullptr;
}

}  // namespace sightline
