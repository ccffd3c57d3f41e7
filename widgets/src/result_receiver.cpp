#include "sightline/widgets/result_receiver.hpp"

namespace sightline::gui {

ResultReceiver::ResultReceiver(int period_ms, QObject* parent) : QObject(parent) {
  qRegisterMetaType<sightline::FrameResultPtr>("sightline::FrameResultPtr");
  timer_.setInterval(period_ms);
  connect(&timer_, &QTimer::timeout, this, &ResultReceiver::poll);
  timer_.start();
}

void ResultReceiver::offer(FrameResultPtr r) {
  std::lock_guard lk(m_);
  pending_ = std::move(r);
  ++offered_;
}

void ResultReceiver::poll() {
  FrameResultPtr r;
  {
    std::lock_guard lk(m_);
    r.swap(pending_);
  }
  if (!r) return;
  ++emitted_;
  emit resultReady(r);
}

}  // namespace sightline::gui
