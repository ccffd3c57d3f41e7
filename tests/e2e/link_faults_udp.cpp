// Link faults on the UDP path (issue 12): the real ARCOS client over udp://
// (one packet per datagram) against the simulator's ARCOS server, through a
// bridge in the test that turns datagrams into the server's byte stream and
// back, and injects faults on the datagrams. A SYNC0 from the client after the
// robot was open starts a new server connection (a UDP robot takes a new sync
// at any time; the simulator's TCP session would ignore it). Same rules as
// link_faults.cpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <deque>
#include <thread>

#include <asio.hpp>
#include <poll.h>

#include "fault_proxy.hpp"
#include "sightline/common/types.hpp"
#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/sim/arcos_server.hpp"

using namespace sightline;
using namespace sightline::test;
using namespace std::chrono_literals;
using asio::ip::tcp;
using asio::ip::udp;
namespace arcos = sightline::robot::arcos;

namespace {
double nowS() { return monotonicSeconds(); }

class UdpBridge {
 public:
  explicit UdpBridge(std::uint16_t serverPort)
      : server_(serverPort), sock_(io_, udp::endpoint(asio::ip::address_v4::loopback(), 0)) {
    sock_.non_blocking(true);
    thread_ = std::thread([this] { run(); });
  }
  ~UdpBridge() {
    stop_ = true;
    thread_.join();
    dropServer();
  }
  std::uint16_t port() const { return sock_.local_endpoint().port(); }
  void setFault(Fault f) {
    std::lock_guard lk(m_);
    fault_ = f;
    faultStart_ = nowS();
    if (f == Fault::PeerGone) dropServerLocked();
  }
  double robotStoppedAt_s(double t0) {
    std::lock_guard lk(m_);
    bool moving = true;
    double stop = t0;
    for (const auto& e : events_) {
      if (e.t_s < t0) continue;
      const bool was = moving;
      if (e.motion) moving = !e.zero;
      if (moving || was) stop = e.t_s;  // kept going by it, or stopped by it
    }
    return stop;
  }
  double firstMotionAfter_s(double t0) {
    std::lock_guard lk(m_);
    for (const auto& e : events_)
      if (e.t_s >= t0 && e.motion && !e.zero) return e.t_s;
    return -1;
  }

 private:
  struct Datagram {
    double due_s;
    std::vector<std::uint8_t> bytes;
    bool toRobot;
  };
  // Under m_: a datagram enters the fault.
  void admit(std::vector<std::uint8_t> b, bool toRobot) {
    const double now = nowS();
    if (fault_ == Fault::Drop || (fault_ == Fault::PeerGone)) return;
    if (fault_ == Fault::Corrupt && rng_() % 8 == 0)  // one datagram in 8 has a bit flipped
      b[rng_() % b.size()] ^= static_cast<std::uint8_t>(1u << (rng_() % 8));
    double due = now;
    if (fault_ == Fault::Delay) due = now + FaultSettings{}.delay_s;
    if (fault_ == Fault::Burst) {
      const double hold = FaultSettings{}.burstHold_s;
      due = faultStart_ + (std::floor((now - faultStart_) / hold) + 1) * hold;
    }
    if (fault_ == Fault::Duplicate) queue_.push_back({due, b, toRobot});
    queue_.push_back({due, std::move(b), toRobot});
  }
  void run() {
    std::array<std::uint8_t, 512> b{};
    while (!stop_) {
      pollfd p{sock_.native_handle(), POLLIN, 0};
      if (::poll(&p, 1, 2) > 0) {
        udp::endpoint from;
        std::error_code ec;
        const std::size_t n = sock_.receive_from(asio::buffer(b), from, 0, ec);
        if (!ec && n > 0) {
          std::lock_guard lk(m_);
          client_ = from;
          haveClient_ = true;
          admit(std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<long>(n)), true);
        }
      }
      deliverDue();
    }
  }
  void deliverDue() {
    std::unique_lock lk(m_);
    const double now = nowS();
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (it->due_s > now) {
        ++it;
        continue;
      }
      std::error_code ec;
      if (it->toRobot) {
        toRobot(it->bytes);
      } else if (haveClient_) {
        sock_.send_to(asio::buffer(it->bytes), client_, 0, ec);
      }
      it = queue_.erase(it);
    }
  }
  // Under m_: one datagram for the robot.
  void toRobot(const std::vector<std::uint8_t>& d) {
    std::vector<arcos::Packet> pk;
    arcos::PacketReceiver rx;
    rx.feed(d.data(), d.size(), pk);
      for (const auto& k : pk) {
      using namespace arcos;
      if (k.type == OPEN) robotState_ = {};  // a new connection starts at rest
      events_.push_back(robotState_.apply(k, nowS()));
      if (k.type == SYNC0 && opened_) dropServerLocked();  // a new sync: a new server connection
      if (k.type == OPEN) opened_ = true;
    }
    if (!server_sock_) connectServerLocked();
    if (!server_sock_) return;
    std::error_code ec;
    asio::write(*server_sock_, asio::buffer(d), ec);
  }
  void connectServerLocked() {
    auto s = std::make_shared<tcp::socket>(io_);
    std::error_code ec;
    s->connect(tcp::endpoint(asio::ip::address_v4::loopback(), server_), ec);
    if (ec) return;
    server_sock_ = s;
    opened_ = false;
    readers_.emplace_back([this, s] {  // server bytes → one datagram per packet
      arcos::PacketReceiver rx;
      std::array<std::uint8_t, 1024> b{};
      for (;;) {
        std::error_code e2;
        const std::size_t n = s->read_some(asio::buffer(b), e2);
        if (e2) {  // the server closed it (it refuses a second client while it still sees the first):
          std::lock_guard lk(m_);  // the next datagram connects again
          if (server_sock_ == s) server_sock_.reset();
          return;
        }
        std::vector<arcos::Packet> pk;
        rx.feed(b.data(), n, pk);
        std::lock_guard lk(m_);
        for (const auto& k : pk) admit(arcos::encode(k.type, k.data), false);
      }
    });
  }
  void dropServerLocked() {
    if (server_sock_) ::shutdown(server_sock_->native_handle(), SHUT_RDWR);
    server_sock_.reset();
  }
  void dropServer() {
    {
      std::lock_guard lk(m_);
      dropServerLocked();
    }
    for (auto& t : readers_) t.join();
  }

  std::uint16_t server_;
  asio::io_context io_;
  udp::socket sock_;
  std::thread thread_;
  std::vector<std::thread> readers_;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  Fault fault_ = Fault::None;
  double faultStart_ = 0;
  std::mt19937 rng_{3};
  std::deque<Datagram> queue_;
  udp::endpoint client_;
  bool haveClient_ = false, opened_ = false;
  std::shared_ptr<tcp::socket> server_sock_;
  std::vector<MotionEvent> events_;
  ArcosMotionState robotState_;
};

// On UDP a corrupt datagram is a lost one: the link may well stay up, so
// corruption only degrades it there.
bool degradesUdp(Fault f) { return degradesOnly(f) || f == Fault::Corrupt; }
}  // namespace

class UdpLinkFaults : public ::testing::TestWithParam<Fault> {};

TEST_P(UdpLinkFaults, robotStopsInTime_andIsDrivenAgainWithin2s) {
  const Fault f = GetParam();
  std::string err, scenErr;
  auto sc = sim::loadScenario("arena", scenErr);
  ASSERT_TRUE(sc) << scenErr;
  auto simulation = std::make_shared<sim::Simulation>(*sc, 7);
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  sim::ArcosSimServer server(simulation, cfg);
  ASSERT_TRUE(server.start(err)) << err;
  UdpBridge bridge(server.port());
  auto link = robot::makeRobotLink("udp://127.0.0.1:" + std::to_string(bridge.port()), robot::Protocol::Arcos, {},
                                   robot::LinkOptions{}, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  std::atomic<double> stick{0.2};
  std::atomic<bool> driving{true};
  std::thread op([&] {
    while (driving) {
      link->sendVelocity({stick.load(), 0});
      std::this_thread::sleep_for(50ms);
    }
  });
  EXPECT_GT(secondsUntil([&] { return bridge.firstMotionAfter_s(0) > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link->status().connectEpoch;
  const double t0 = nowS();
  bridge.setFault(f);
  double from = t0;
  if (degradesUdp(f)) {
    std::this_thread::sleep_for(600ms);
    from = nowS();
    stick = 0.0;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(1.6 - (from - t0)));
  const double toZero_s = bridge.robotStoppedAt_s(from) - from;
  stick = 0.2;
  const double cleared = nowS();
  bridge.setFault(Fault::None);
  const double back_s = secondsUntil(
      [&] {
        const auto st = link->status();
        return st.state == LinkState::Connected && (degradesUdp(f) || st.connectEpoch > epoch0) &&
               bridge.firstMotionAfter_s(cleared) > 0;
      },
      6.0);
  const auto stEnd = link->status();
  const std::string lastError = stEnd.error + " [" + toString(stEnd.state) + ", " + stEnd.detail + ", epoch " +
                                std::to_string(epoch0) + " -> " + std::to_string(stEnd.connectEpoch) + "]";
  driving = false;
  op.join();
  link->disconnect();
  server.stop();
  std::printf("udp fault %-15s: robot stopped or silent %.3f s after the %s, driven again %.3f s after it cleared\n",
              name(f), toZero_s, degradesUdp(f) ? "stick release" : "fault", back_s);
  const robot::LinkOptions d;
  double bound = stopBound(f, FaultSettings{}, d.holdTimeout_s + cfg.sipPeriod_s + 2 * d.tick_s);
  // A lost stop is sent again every 0.1 s: two in a row lost (1 in 64) still stop it within 0.3 s.
  if (f == Fault::Corrupt) bound = 0.3 + 0.1;
  EXPECT_GE(toZero_s, 0.0);
  EXPECT_LE(toZero_s, bound) << name(f);
  EXPECT_GE(back_s, 0.0) << name(f) << ": " << lastError;
  EXPECT_LE(back_s, 2.0) << name(f);
}

INSTANTIATE_TEST_SUITE_P(Faults, UdpLinkFaults,
                         ::testing::Values(Fault::Delay, Fault::Duplicate, Fault::Burst, Fault::Drop, Fault::Corrupt,
                                           Fault::PeerGone),
                         [](const auto& info) {
                           std::string out;
                           for (char c : std::string(name(info.param)))
                             if (std::isalnum(static_cast<unsigned char>(c))) out += c;
                           return out;
                         });
