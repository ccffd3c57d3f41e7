#pragma once
// A RobotLink made of a protocol session over a transport, with link health:
// the command held at zero after `holdTimeout_s` without a packet and the link
// "lost" after `lostTimeout_s`, reconnection by itself with
// backoff, zero velocity held while lost, and nothing moving after a
// reconnection until commanded again.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "sightline/robot/protocol_session.hpp"
#include "sightline/robot/robot_link.hpp"
#include "sightline/robot/transport.hpp"

namespace sightline::robot {

struct LinkOptions {
  double lostTimeout_s = 0.5;     // no packet for this long → Lost
  // No packet for this long → the command is held at zero (the connection is
  // kept): a robot that went quiet is stopped within 0.5 s of its last report
  // (3 SIP periods, 6 line-protocol polls) without the cost of a reconnection
  // if it was only a hiccup. The next sendVelocity after a packet drives again.
  double holdTimeout_s = 0.3;
  double connectTimeout_s = 5.0;  // connect(): transport open + handshake
  double tick_s = 0.02;           // session tick period (keep-alive, polling)
  // Backoff between reopen attempts. The longest wait bounds how late a peer
  // that comes back is found again: 1 s plus the handshake keeps that within
  // 2 s (issue 12; at 2 s it took 2.05 s after a refused attempt).
  double reconnectMin_s = 0.1, reconnectMax_s = 1.0;
  bool autoReconnect = true;
  double closeGrace_s = 0.1;      // between beginClose and finishClose (ARCOS: ENABLE 0, ~100 ms, CLOSE)
};

class StreamRobotLink : public RobotLink {
 public:
  StreamRobotLink(std::unique_ptr<Transport> transport, std::unique_ptr<ProtocolSession> session,
                  LinkOptions options = {});
  ~StreamRobotLink() override;

  bool connect(std::string& error) override;
  void disconnect() override;
  void sendVelocity(const Twist& cmd) override;
  void estop() override;
  // Timestamped (steady clock). When stale (older than the lost timeout) the
  // pose is the last known one and the velocity is zero.
  std::optional<Odometry> latestOdometry() const override;
  RobotStatus status() const override;

  const LinkOptions& options() const { return opt_; }

 private:
  void run();
  void flush();
  bool reopen(double now, std::string& error);
  bool quiet(double now) const;  // no packet for holdTimeout_s (m_ held)

  std::unique_ptr<Transport> transport_;
  std::unique_ptr<ProtocolSession> session_;
  LinkOptions opt_;

  mutable std::mutex m_;      // session_, state fields
  std::mutex writeM_;         // keeps packets in order across threads
  std::condition_variable cv_;
  std::thread worker_;
  bool stop_ = false;
  std::atomic<bool> dropped_{false};  // set by the transport's I/O thread
  std::string dropReason_;

  LinkState state_ = LinkState::Disconnected;
  std::string error_;
  std::uint64_t epoch_ = 0;
  int reconnects_ = 0;
  bool everConnected_ = false;
  bool failed_ = false;  // gave up (autoReconnect off)
  bool transportOpen_ = false;
  bool holding_ = false;  // quiet: the command is held at zero
  double nextAttempt_ = 0, backoff_ = 0, attemptStart_ = 0;
};

}  // namespace sightline::robot
