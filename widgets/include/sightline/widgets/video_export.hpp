#pragma once
// Records a widget (the composed window or one pane) to an MP4 file through
// OpenCV's VideoWriter (FFmpeg backend, MPEG-4 part 2 'mp4v': in every
// Debian FFmpeg build). The GUI thread grabs the widget at a fixed rate; a
// writer thread converts and encodes. The hand-off is a bounded queue that
// drops and counts when the encoder falls behind, so recording never stalls
// the GUI (DESIGN.md "Threads"). The video's size is fixed when recording
// starts; later grabs of a resized widget are scaled to it.
#include <QImage>
#include <QObject>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

class QWidget;

namespace sightline::gui {

class VideoExport : public QObject {
  Q_OBJECT
 public:
  explicit VideoExport(QObject* parent = nullptr);
  ~VideoExport() override;  // stops and finishes the file

  // Starts recording `w` to `path` at `fps` (clamped to 1..60). Returns an
  // error naming the path or the codec, or empty on success.
  QString start(QWidget* w, const QString& path, double fps);
  // Stops, writes what is queued and closes the file. Returns the path written ("" if none).
  QString stop();
  bool recording() const { return writer_ != nullptr; }
  QString path() const { return path_; }
  std::uint64_t framesWritten() const { return written_; }
  std::uint64_t framesDropped() const { return dropped_; }
  QSize frameSize() const { return size_; }

 signals:
  void started(const QString& path);
  void stopped(const QString& path, quint64 frames, quint64 dropped);
  void failed(const QString& message);  // the widget went away or the encoder failed

 private:
  struct Writer;
  void grab();
  void writerLoop();
  QPointer<QWidget> target_;
  QString path_;
  QSize size_;
  QTimer timer_;
  std::unique_ptr<Writer> writer_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<QImage> queue_;
  bool closing_ = false;
  std::atomic<std::uint64_t> written_{0}, dropped_{0};
  std::atomic<bool> writeError_{false};
};

}  // namespace sightline::gui
