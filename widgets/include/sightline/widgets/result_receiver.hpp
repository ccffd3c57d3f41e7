#pragma once
// Hands FrameResults from the pipeline worker thread to the GUI thread.
// offer() may be called from any thread and only stores the newest pointer;
// a GUI-thread timer (default 33 ms) emits resultReady for the newest one that
// was not shown yet, so painting never queues up behind the pipeline.
#include <atomic>
#include <mutex>

#include <QObject>
#include <QTimer>

#include "sightline/pipeline/frame_result.hpp"

Q_DECLARE_METATYPE(sightline::FrameResultPtr)

namespace sightline::gui {

class ResultReceiver : public QObject {
  Q_OBJECT
 public:
  explicit ResultReceiver(int period_ms = 33, QObject* parent = nullptr);
  void offer(FrameResultPtr r);  // any thread
  std::uint64_t offered() const { return offered_; }
  std::uint64_t emitted() const { return emitted_; }
  int period_ms() const { return timer_.interval(); }

 signals:
  void resultReady(const sightline::FrameResultPtr& r);

 private:
  void poll();
  QTimer timer_;
  std::mutex m_;
  FrameResultPtr pending_;
  std::atomic<std::uint64_t> offered_{0};
  std::uint64_t emitted_ = 0;
};

}  // namespace sightline::gui
