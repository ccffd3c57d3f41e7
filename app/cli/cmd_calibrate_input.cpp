// The inputs `sightline-cli calibrate` reads: one image, an image folder, a
// video, or (intrinsics only) a live camera, all as one FrameSource.
#include <filesystem>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "sightline/pipeline/frame_source.hpp"

namespace sightline::cli {
namespace {

// One image file as a source of one frame (or of one unreadable input).
class OneImageSource final : public FrameSource {
 public:
  explicit OneImageSource(std::string path) : path_(std::move(path)) {}
  std::optional<Frame> next(std::string& error) override {
    if (done_) return std::nullopt;
    done_ = true;
    Frame f;
    f.image = cv::imread(path_, cv::IMREAD_COLOR);
    f.name = std::filesystem::path(path_).stem().string();
    if (f.image.empty()) {
      error = "cannot read image '" + path_ + "'";
      return std::nullopt;
    }
    return f;
  }
  bool finished() const override { return done_; }
  std::string description() const override { return "image " + path_; }
  bool isLive() const override { return false; }
  long long frameCount() const override { return 1; }

 private:
  std::string path_;
  bool done_ = false;
};

bool isCameraSpec(const std::string& s) { return s.rfind("camera:", 0) == 0 || s.rfind("/dev/video", 0) == 0; }

}  // namespace

std::unique_ptr<FrameSource> openCalibrationInput(const std::string& input, std::string& error) {
  if (isCameraSpec(input)) {
    // OpenCV's own "can't open camera by index" lines would bury our one message.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    auto src = openFrameSource(input, error);
    cv::utils::logging::setLogLevel(level);
    return src;
  }
  std::error_code ec;
  const std::filesystem::path p(input);
  if (!std::filesystem::exists(p, ec)) {
    error = "input '" + input + "' does not exist (expected an image, a folder, a video or camera:N)";
    return nullptr;
  }
  if (!std::filesystem::is_directory(p, ec) && cv::haveImageReader(input))
    return std::make_unique<OneImageSource>(input);
  return openInput(input, error);
}

std::string forEachInputImage(const std::string& input,
                              const std::function<void(const std::string&, const cv::Mat&)>& onImage) {
  if (isCameraSpec(input)) return "--input '" + input + "': a live camera is an input of `calibrate intrinsics` only";
  std::string err;
  auto src = openCalibrationInput(input, err);
  if (!src) return err;
  long long n = 0;
  while (!src->finished()) {
    std::string ferr;
    auto f = src->next(ferr);
    if (f) {
      onImage(f->name, f->image);
    } else if (!ferr.empty()) {  // "cannot read image 'PATH' ...": named by its file
      const size_t a = ferr.find('\''), b = ferr.rfind('\'');
      onImage(a < b ? std::filesystem::path(ferr.substr(a + 1, b - a - 1)).stem().string() : "input " + std::to_string(n),
              cv::Mat());
    }
    ++n;
  }
  return {};
}

}  // namespace sightline::cli
