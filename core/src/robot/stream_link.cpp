#include "sightline/robot/stream_link.hpp"

#include <algorithm>
#include <chrono>

namespace sightline::robot {

StreamRobotLink::StreamRobotLink(std::unique_ptr<Transport> transport, std::unique_ptr<ProtocolSession> session,
                                 LinkOptions options)
    : transport_(std::move(transport)), session_(std::move(session)), opt_(options) {
  transport_->onReceive([this](const std::uint8_t* p, std::size_t n) {
    bool nowReady = false;
    {
      std::lock_guard lk(m_);
      const bool was = session_->ready();
      session_->onBytes(p, n, monotonicSeconds());
      nowReady = !was && session_->ready();
    }
    flush();  // handshake replies go out at once, not at the next tick
    if (nowReady) cv_.notify_all();
  });
  transport_->onStateChange([this](TransportState s, const std::string& why) {
    if (s == TransportState::Open) return;
    {
      std::lock_guard lk(m_);
      dropReason_ = why;
    }
    dropped_ = true;  // the worker reacts; never close the transport from its own I/O thread
    cv_.notify_all();
  });
}

StreamRobotLink::~StreamRobotLink() { disconnect(); }

void StreamRobotLink::flush() {
  std::lock_guard wl(writeM_);
  for (int round = 0; round < 4; ++round) {
    std::vector<Bytes> out;
    std::optional<int> baud;
    {
      std::lock_guard lk(m_);
      out = session_->takeOutgoing();
      baud = session_->takeBaudRequest();
    }
    for (const auto& b : out) transport_->write(b);
    if (!baud) return;
    // Everything queued before the request has been written at the old speed.
    std::string err;
    const bool ok = transport_->setBaudRate(*baud, err);
    std::lock_guard lk(m_);
    session_->onBaudChanged(*baud, ok, monotonicSeconds());
    if (!ok) error_ = "serial speed change to " + std::to_string(*baud) + " failed: " + err;
  }
}

bool StreamRobotLink::reopen(double now, std::string& error) {
  // Cleared before open(): a peer that closes at once (a robot that serves one
  // client, a reboot) drops the connection on the I/O thread while open() is
  // returning; clearing after it lost that drop and the link then sat out the
  // whole handshake timeout (5 s) instead of retrying (issue 12, link faults).
  dropped_ = false;
  if (!transport_->open(error)) return false;
  std::lock_guard lk(m_);
  transportOpen_ = true;
  attemptStart_ = now;
  session_->start(now);
  return true;
}

bool StreamRobotLink::connect(std::string& error) {
  disconnect();
  {
    std::lock_guard lk(m_);
    state_ = LinkState::Connecting;
    error_.clear();
    stop_ = false;
    everConnected_ = false;
    failed_ = false;
    reconnects_ = 0;
  }
  const double t0 = monotonicSeconds();
  if (!reopen(t0, error)) {
    std::lock_guard lk(m_);
    state_ = LinkState::Disconnected;
    error_ = error;
    return false;
  }
  flush();
  worker_ = std::thread([this] { run(); });
  std::unique_lock lk(m_);
  const bool ok = cv_.wait_for(lk, std::chrono::duration<double>(opt_.connectTimeout_s),
                               [&] { return state_ == LinkState::Connected || stop_ || failed_; });
  if (ok && state_ == LinkState::Connected) return true;
  const std::string detail = [&] {
    RobotStatus s;
    session_->fillStatus(s);
    return s.detail;
  }();
  error = "no answer from the robot on " + transport_->describe() + " within " +
          std::to_string(static_cast<int>(opt_.connectTimeout_s)) + " s (" + detail +
          (error_.empty() ? "" : "; " + error_) + ")";
  lk.unlock();
  disconnect();
  std::lock_guard lk2(m_);
  error_ = error;
  return false;
}

void StreamRobotLink::run() {
  std::unique_lock lk(m_);
  while (!stop_) {
    cv_.wait_for(lk, std::chrono::duration<double>(opt_.tick_s), [&] { return stop_ || dropped_.load(); });
    if (stop_) break;
    const double now = monotonicSeconds();
    if (transportOpen_) {
      session_->tick(now);
      const bool ready = session_->ready();
      const double last = session_->lastPacket_s();
      const bool silent = last >= 0 && now - last > opt_.lostTimeout_s;
      if (state_ == LinkState::Connected && quiet(now)) {
        if (!holding_) session_->setCommand(Twist{}, now);  // it may be moving on our last command
        holding_ = true;
      } else {
        holding_ = false;
      }
      if (ready && !silent && state_ != LinkState::Connected) {
        state_ = LinkState::Connected;
        ++epoch_;
        if (everConnected_) ++reconnects_;
        everConnected_ = true;
        backoff_ = 0;
        error_.clear();
        cv_.notify_all();
      }
      bool restart = false;
      if (dropped_) {
        error_ = dropReason_.empty() ? "connection dropped" : dropReason_;
        restart = true;
      } else if (state_ == LinkState::Connected && silent) {
        // A robot that stops reporting must not be believed to move.
        error_ = "no packet from the robot for " + std::to_string(static_cast<int>(opt_.lostTimeout_s * 1000)) +
                 " ms";
        restart = true;  // a TCP or rosbridge connection can wedge silently: start over
      } else if (!ready && now - attemptStart_ > opt_.connectTimeout_s) {
        RobotStatus st;
        session_->fillStatus(st);
        error_ = "handshake did not complete (" + st.detail + ")";
        restart = true;
      }
      if (restart) {
        session_->setCommand(Twist{}, now);
        lk.unlock();
        flush();
        transport_->close();
        lk.lock();
        transportOpen_ = false;
        dropped_ = false;
        if (everConnected_) state_ = LinkState::Lost;
        backoff_ = opt_.reconnectMin_s;
        nextAttempt_ = now + backoff_;
        if (!opt_.autoReconnect) {
          failed_ = true;
          cv_.notify_all();
        }
      }
    } else if (opt_.autoReconnect && now >= nextAttempt_) {
      lk.unlock();
      std::string err;
      const bool ok = reopen(now, err);
      lk.lock();
      if (!ok) {
        error_ = "reconnecting: " + err;
        backoff_ = std::clamp(backoff_ * 2, opt_.reconnectMin_s, opt_.reconnectMax_s);  // no busy loop
        nextAttempt_ = monotonicSeconds() + backoff_;
      }
    }
    lk.unlock();
    flush();
    lk.lock();
  }
}

void StreamRobotLink::disconnect() {
  {
    std::lock_guard lk(m_);
    if (!worker_.joinable() && !transportOpen_) {
      state_ = LinkState::Disconnected;
      return;
    }
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  bool open;
  {
    std::lock_guard lk(m_);
    open = transportOpen_ && transport_->state() == TransportState::Open;
    if (open) session_->beginClose(monotonicSeconds());
  }
  if (open) {
    flush();
    std::this_thread::sleep_for(std::chrono::duration<double>(opt_.closeGrace_s));
    {
      std::lock_guard lk(m_);
      session_->finishClose(monotonicSeconds());
    }
    flush();
  }
  transport_->close();
  std::lock_guard lk(m_);
  transportOpen_ = false;
  state_ = LinkState::Disconnected;
}

void StreamRobotLink::sendVelocity(const Twist& cmd) {
  {
    std::lock_guard lk(m_);
    if (state_ != LinkState::Connected) return;  // while lost: hold zero, never queue
    const double now = monotonicSeconds();
    if (quiet(now)) return;                       // the zero set when it went quiet stays
    session_->setCommand(cmd, now);
  }
  flush();
}

bool StreamRobotLink::quiet(double now) const {
  const double last = session_->lastPacket_s();
  return last >= 0 && now - last > std::min(opt_.holdTimeout_s, opt_.lostTimeout_s);
}

void StreamRobotLink::estop() {
  {
    std::lock_guard lk(m_);
    if (!transportOpen_) return;
    session_->estop(monotonicSeconds());
  }
  flush();
}

std::optional<Odometry> StreamRobotLink::latestOdometry() const {
  std::lock_guard lk(m_);
  auto o = session_->odometry();
  if (o && monotonicSeconds() - o->t_s > opt_.lostTimeout_s) o->twist = {};
  return o;
}

RobotStatus StreamRobotLink::status() const {
  std::lock_guard lk(m_);
  RobotStatus s;
  session_->fillStatus(s);
  s.state = state_;
  s.error = error_;
  s.link = transport_->describe();
  const double now = monotonicSeconds();
  const double last = session_->lastPacket_s();
  s.lastPacketAge_s = last >= 0 ? now - last : -1;
  const auto o = session_->odometry();
  s.odometryStale = !o || now - o->t_s > opt_.lostTimeout_s;
  s.connectEpoch = epoch_;
  s.reconnects = reconnects_;
  return s;
}

}  // namespace sightline::robot
