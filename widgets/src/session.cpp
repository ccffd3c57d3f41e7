#include "sightline/widgets/session.hpp"

#include "sightline/widgets/result_receiver.hpp"

namespace sightline::gui {

std::unique_ptr<Session> Session::create(const SessionOptions& opt, std::string& error) {
  session::SessionOptions core = opt;
  core.stepped = false;  // the GUI runs in real time
  auto live = session::LiveSession::create(core, error);
  if (!live) return nullptr;
  std::unique_ptr<Session> s(new Session());
  s->live_ = std::move(live);
  s->receiver_ = new ResultReceiver(opt.guiPeriod_ms, s.get());
  Session* self = s.get();
  ResultReceiver* rx = s->receiver_;
  // Every observer runs on a session thread: hand over and return.
  s->live_->addResultObserver([rx](const FrameResultPtr& r) { rx->offer(r); });
  s->live_->addStatusObserver([self](const session::SessionStatus& st) {
    std::lock_guard lk(self->m_);
    self->status_ = st;  // latest wins
  });
  s->live_->addEventObserver([self](const session::SessionEvent& e) {
    const QString msg = QString::fromStdString(e.message);
    if (e.kind == session::SessionEventKind::LinkChanged) {
      QMetaObject::invokeMethod(self, [self, msg] { emit self->linkChanged(msg); }, Qt::QueuedConnection);
      return;
    }
    {
      std::lock_guard lk(self->m_);
      self->lastError_ = e.message;
    }
    const QString text = QString::fromUtf8(session::toString(e.kind)) + ": " + msg;
    QMetaObject::invokeMethod(self, [self, text] { emit self->sessionError(text); }, Qt::QueuedConnection);
  });
  return s;
}

Session::~Session() { live_.reset(); }  // joins the session's threads before the receiver goes

std::string Session::captureError() const {
  std::lock_guard lk(m_);
  return lastError_;
}

session::SessionStatus Session::status() const {
  {
    std::lock_guard lk(m_);
    if (status_) return *status_;
  }
  return live_->status();
}

}  // namespace sightline::gui
