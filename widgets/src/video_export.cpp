#include "sightline/widgets/video_export.hpp"

#include <QDir>
#include <QFileInfo>
#include <QWidget>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "sightline/widgets/screenshot.hpp"

namespace sightline::gui {

namespace {
constexpr std::size_t kQueueMax = 8;  // ~1 s at 8 fps: beyond that the encoder is not keeping up
}

struct VideoExport::Writer {
  cv::VideoWriter video;
};

VideoExport::VideoExport(QObject* parent) : QObject(parent) {
  connect(&timer_, &QTimer::timeout, this, &VideoExport::grab);
}

VideoExport::~VideoExport() { stop(); }

QString VideoExport::start(QWidget* w, const QString& path, double fps) {
  if (recording()) return tr("already recording to %1").arg(path_);
  if (!w || w->size().isEmpty()) return tr("nothing to record");
  const QFileInfo fi(path);
  if (!fi.absoluteDir().exists()) return tr("folder does not exist: %1").arg(fi.absolutePath());
  fps = std::isfinite(fps) ? std::clamp(fps, 1.0, 60.0) : 10.0;
  // Encoders want even sizes.
  size_ = QSize(w->width() & ~1, w->height() & ~1);
  auto wr = std::make_unique<Writer>();
  const int fourcc = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  if (!wr->video.open(path.toStdString(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(size_.width(), size_.height())) ||
      !wr->video.isOpened())
    return tr("could not open %1 for MP4 writing (OpenCV's FFmpeg backend with the mp4v codec)").arg(path);
  writer_ = std::move(wr);
  target_ = w;
  path_ = path;
  written_ = 0;
  dropped_ = 0;
  writeError_ = false;
  closing_ = false;
  thread_ = std::thread([this] { writerLoop(); });
  timer_.setInterval(static_cast<int>(std::lround(1000.0 / fps)));
  timer_.start();
  grab();  // the first frame now, not one period later
  emit started(path_);
  return {};
}

void VideoExport::grab() {
  if (!target_) {
    const QString p = stop();
    emit failed(tr("video stopped: the recorded widget went away (%1 kept)").arg(p));
    return;
  }
  if (writeError_) {
    const QString p = stop();
    emit failed(tr("video stopped: the encoder could not write %1").arg(p));
    return;
  }
  QImage img = grabWidget(target_, 1.0).toImage().convertToFormat(QImage::Format_RGB888);
  if (img.size() != size_) img = img.scaled(size_, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
  std::lock_guard lk(m_);
  if (queue_.size() >= kQueueMax) {
    ++dropped_;  // the encoder is behind: drop, never block the GUI
    return;
  }
  queue_.push_back(std::move(img));
  cv_.notify_one();
}

void VideoExport::writerLoop() {
  cv::Mat bgr;
  for (;;) {
    QImage img;
    {
      std::unique_lock lk(m_);
      cv_.wait(lk, [this] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing and drained
      img = std::move(queue_.front());
      queue_.pop_front();
    }
    const cv::Mat rgb(img.height(), img.width(), CV_8UC3, const_cast<uchar*>(img.constBits()),
                      static_cast<std::size_t>(img.bytesPerLine()));
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    try {
      writer_->video.write(bgr);
      ++written_;
    } catch (const cv::Exception&) {
      writeError_ = true;
    }
  }
}

QString VideoExport::stop() {
  if (!writer_) return {};
  timer_.stop();
  {
    std::lock_guard lk(m_);
    closing_ = true;
  }
  cv_.notify_one();
  if (thread_.joinable()) thread_.join();
  writer_->video.release();
  writer_.reset();
  queue_.clear();
  const QString p = path_;
  emit stopped(p, written_, dropped_);
  return p;
}

}  // namespace sightline::gui
