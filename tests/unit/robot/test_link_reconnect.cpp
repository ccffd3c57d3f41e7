// Link faults (issue 12): a peer that accepts and closes at once (a robot that
// serves one client, a robot rebooting) must be retried at the reconnect
// backoff, not after the whole handshake timeout. The drop used to be lost
// when it arrived while the transport's open() was returning (seen once in
// five runs of LinkFaults/peerGone: 4.6 s to reconnect); that race is too
// narrow to hit on purpose here, so this checks the behaviour around it.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <asio.hpp>
#include <sys/socket.h>

#include "sightline/robot/link_factory.hpp"

using namespace sightline;
using namespace sightline::robot;
using asio::ip::tcp;
using namespace std::chrono_literals;

TEST(LinkReconnect, peerThatClosesAtOnce_isRetriedAtTheBackoff_notAfterTheHandshakeTimeout) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  std::atomic<int> accepted{0};
  std::atomic<bool> stop{false};
  std::thread peer([&] {
    while (!stop) {
      std::error_code ec;
      tcp::socket s(io);
      acc.accept(s, ec);
      if (ec || stop) return;
      ++accepted;
      s.close(ec);  // closes at once, before any byte of the handshake
    }
  });
  LinkOptions o;
  o.connectTimeout_s = 2.0;
  o.reconnectMin_s = 0.05;
  o.reconnectMax_s = 0.2;
  ProtocolConfig cfg;
  cfg.line.startupWait_s = 0;
  std::string err;
  auto link = makeRobotLink("tcp://127.0.0.1:" + std::to_string(acc.local_endpoint().port()), Protocol::Line, cfg, o,
                            err);
  ASSERT_TRUE(link) << err;
  // connect() gives up after connectTimeout_s; run it on the side and count
  // the attempts the link makes meanwhile (with autoReconnect it retries).
  std::thread connector([&] {
    std::string e;
    link->connect(e);
  });
  std::this_thread::sleep_for(1000ms);
  const int attempts = accepted;
  stop = true;
  ::shutdown(acc.native_handle(), SHUT_RDWR);
  peer.join();
  connector.join();
  link->disconnect();
  // The backoff allows several attempts in 1 s; the lost drop allowed one.
  EXPECT_GE(attempts, 3) << "the link waited for the handshake timeout after a drop";
}
