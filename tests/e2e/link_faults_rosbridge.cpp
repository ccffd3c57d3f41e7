// Link faults on the WebSocket / rosbridge path (issue 12): the real client
// (makeRobotLink ws://, RosbridgeSession, default options) against a rosbridge
// server in the test that publishes odometry at 20 Hz and records every
// /cmd_vel Twist it receives (it stands for the robot end). The server is
// restarted mid-drive (its listening socket closed: connections refused while
// it is down), and the TCP faults of fault_proxy.hpp are put between the two.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include <asio.hpp>
#include <nlohmann/json.hpp>
#include <poll.h>

#include "fault_proxy.hpp"
#include "sightline/common/types.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/websocket_codec.hpp"

using namespace sightline;
using namespace sightline::test;
using namespace std::chrono_literals;
using asio::ip::tcp;
using nlohmann::json;
namespace ws = sightline::robot::ws;

namespace {
double nowS() { return monotonicSeconds(); }

// Client → server WebSocket frames: a /cmd_vel publish is a motion command
// (zero when both speeds are); nothing else keeps a ROS base moving.
void decodeTwists(ws::FrameDecoder& dec, const std::uint8_t* p, std::size_t n, double t,
                  std::vector<MotionEvent>& out) {
  std::vector<ws::Message> msgs;
  dec.feed(p, n, msgs);
  for (const auto& m : msgs) {
    if (m.op != ws::Opcode::Text) continue;
    const auto j = json::parse(m.payload, nullptr, false);
    if (!j.is_object() || j.value("op", "") != "publish" || j.value("topic", "") != "/cmd_vel") continue;
    const double v = j["msg"]["linear"].value("x", 0.0), w = j["msg"]["angular"].value("z", 0.0);
    out.push_back({t, true, v == 0 && w == 0, false});
  }
}
// The proxy's decoder: skips the client's HTTP upgrade request, then frames.
DecoderFactory rosbridgeDecoder() {
  return [] {
    auto dec = std::make_shared<ws::FrameDecoder>();
    auto head = std::make_shared<std::string>();
    auto inFrames = std::make_shared<bool>(false);
    return [=](const std::uint8_t* p, std::size_t n, double t, std::vector<MotionEvent>& out) {
      if (!*inFrames) {
        head->append(reinterpret_cast<const char*>(p), n);
        const auto end = head->find("\r\n\r\n");
        if (end == std::string::npos) return;
        *inFrames = true;
        const std::string rest = head->substr(end + 4);
        decodeTwists(*dec, reinterpret_cast<const std::uint8_t*>(rest.data()), rest.size(), t, out);
        return;
      }
      decodeTwists(*dec, p, n, t, out);
    };
  };
}

std::string odometryFrame(int seq, double x) {
  const json m = {{"op", "publish"},
                  {"topic", "/odom"},
                  {"msg",
                   {{"header", {{"stamp", {{"secs", seq / 20}, {"nsecs", (seq % 20) * 50000000}}}, {"frame_id", "odom"}}},
                    {"child_frame_id", "base_link"},
                    {"pose", {{"pose", {{"position", {{"x", x}, {"y", 0.0}, {"z", 0.0}}},
                                        {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}}}},
                    {"twist", {{"twist", {{"linear", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
                                          {"angular", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}}}}}}}}};
  const auto f = ws::encodeText(m.dump(), false);
  return std::string(f.begin(), f.end());
}

// A rosbridge server that can be stopped (listening socket and connection
// closed, as when the process dies) and started again on the same port.
class RosbridgeServer {
 public:
  RosbridgeServer() { start(); }
  ~RosbridgeServer() { stop(); }
  std::uint16_t port() const { return port_; }
  void start() {
    acc_ = std::make_unique<tcp::acceptor>(io_);
    acc_->open(tcp::v4());
    acc_->set_option(tcp::acceptor::reuse_address(true));
    acc_->bind(tcp::endpoint(asio::ip::address_v4::loopback(), port_));
    acc_->listen();
    port_ = acc_->local_endpoint().port();
    stop_ = false;
    thread_ = std::thread([this] { acceptLoop(); });
  }
  void stop() {
    if (!acc_) return;
    stop_ = true;
    ::shutdown(acc_->native_handle(), SHUT_RDWR);
    if (thread_.joinable()) thread_.join();
    std::error_code ec;
    acc_->close(ec);
    acc_.reset();
  }
  // While refusing, every connection is accepted and reset at once (as a
  // closed port answers), and the time of the last one is kept.
  void refuse(bool r) {
    refusing_ = r;
    if (r) ::shutdown(current_.load(), SHUT_RDWR);
  }
  double lastRefused_s() const { return lastRefused_; }
  int refused() const { return refusedCount_; }
  std::vector<MotionEvent> twists() {
    std::lock_guard lk(m_);
    return events_;
  }
  double firstMotionAfter_s(double t0) {
    for (const auto& e : twists())
      if (e.t_s >= t0 && e.motion && !e.zero) return e.t_s;
    return -1;
  }

 private:
  void acceptLoop() {
    while (!stop_) {
      tcp::socket s(io_);
      std::error_code ec;
      acc_->accept(s, ec);
      if (ec) return;
      if (refusing_) {
        s.set_option(asio::socket_base::linger(true, 0), ec);  // close with a reset
        s.close(ec);
        lastRefused_ = nowS();
        ++refusedCount_;
        continue;
      }
      current_ = s.native_handle();
      serve(s);
      current_ = -1;
    }
  }
  void serve(tcp::socket& s) {
    asio::streambuf sb;
    std::error_code ec;
    const std::size_t headLen = asio::read_until(s, sb, "\r\n\r\n", ec);
    if (ec) return;
    const std::string all(asio::buffers_begin(sb.data()), asio::buffers_end(sb.data()));
    const auto key = ws::parseHandshakeRequest(all.substr(0, headLen));
    if (!key) return;
    asio::write(s, asio::buffer(ws::handshakeResponse(*key)), ec);
    ws::FrameDecoder dec;
    {
      std::lock_guard lk(m_);
      const std::string early = all.substr(headLen);
      decodeTwists(dec, reinterpret_cast<const std::uint8_t*>(early.data()), early.size(), nowS(), events_);
    }
    int seq = 0;
    double next = nowS();
    std::array<std::uint8_t, 4096> b{};
    while (!stop_ && !refusing_) {
      pollfd pfd{s.native_handle(), POLLIN, 0};
      if (::poll(&pfd, 1, 5) > 0) {
        const std::size_t n = s.read_some(asio::buffer(b), ec);
        if (ec) return;  // the client went away
        std::lock_guard lk(m_);
        decodeTwists(dec, b.data(), n, nowS(), events_);
      }
      if (nowS() >= next) {
        next += 0.05;
        asio::write(s, asio::buffer(odometryFrame(seq, seq * 0.01)), ec);
        ++seq;
        if (ec) return;
      }
    }
  }  // the socket closes with the server: the client sees the connection end

  asio::io_context io_;
  std::unique_ptr<tcp::acceptor> acc_;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false}, refusing_{false};
  std::atomic<int> current_{-1}, refusedCount_{0};
  std::atomic<double> lastRefused_{-1};
  std::mutex m_;
  std::vector<MotionEvent> events_;
};

struct Drive {
  std::unique_ptr<robot::StreamRobotLink> link;
  std::atomic<double> stick{0.2};
  std::atomic<bool> on{true};
  std::thread thread;
  explicit Drive(std::uint16_t port) {
    std::string err;
    link = robot::makeRobotLink("ws://127.0.0.1:" + std::to_string(port), robot::Protocol::Rosbridge, {},
                                robot::LinkOptions{}, err);
    if (!link || !link->connect(err)) {
      ADD_FAILURE() << "connect: " << err;
      link.reset();
      return;
    }
    thread = std::thread([this] {
      while (on) {
        link->sendVelocity({stick.load(), 0});
        std::this_thread::sleep_for(50ms);
      }
    });
  }
  ~Drive() {
    on = false;
    if (thread.joinable()) thread.join();
    if (link) link->disconnect();
  }
};
}  // namespace

class RosbridgeRestart : public ::testing::TestWithParam<double> {};

// rosbridge dies mid-drive and is back after `down` seconds (1 s: a restart;
// 5 s: long enough for the reconnection backoff to reach its maximum).
TEST_P(RosbridgeRestart, midDrive_linkLostAtOnce_drivenAgainWithin2sOfItsReturn) {
  const double down = GetParam();
  RosbridgeServer server;
  Drive d(server.port());
  ASSERT_TRUE(d.link);
  ASSERT_GT(secondsUntil([&] { return server.firstMotionAfter_s(0) > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = d.link->status().connectEpoch;
  const double t0 = nowS();
  server.stop();
  const double lost_s = secondsUntil([&] { return d.link->status().state == LinkState::Lost; }, 2.0);
  std::this_thread::sleep_for(std::chrono::duration<double>(down - (nowS() - t0)));
  server.start();
  const double back = nowS();
  const double back_s = secondsUntil(
      [&] {
        const auto st = d.link->status();
        return st.state == LinkState::Connected && st.connectEpoch > epoch0 && server.firstMotionAfter_s(back) > 0;
      },
      6.0);
  std::printf("rosbridge down %.0f s mid-drive: link Lost after %.3f s, driven again %.3f s after it returned\n", down,
              lost_s, back_s);
  EXPECT_GE(lost_s, 0.0);
  EXPECT_LE(lost_s, 0.25);  // the connection's end, not the lost timeout
  EXPECT_GE(back_s, 0.0) << d.link->status().error;
  EXPECT_LE(back_s, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Outage, RosbridgeRestart, ::testing::Values(1.0, 5.0),
                         [](const auto& info) { return "down" + std::to_string(static_cast<int>(info.param)) + "s"; });

// The worst moment to come back: just after the client's attempt failed, once
// its backoff has reached the maximum (down for 4 s). The next attempt, and so
// the reconnection, must still come within 2 s.
TEST(RosbridgeRestart, returnJustAfterAFailedAttempt_atTheLongestBackoff_drivenAgainWithin2s) {
  RosbridgeServer server;
  Drive d(server.port());
  ASSERT_TRUE(d.link);
  ASSERT_GT(secondsUntil([&] { return server.firstMotionAfter_s(0) > 0; }, 2.0), 0) << "never drove";
  const auto epoch0 = d.link->status().connectEpoch;
  server.refuse(true);
  std::this_thread::sleep_for(4s);
  const int n = server.refused();
  ASSERT_GT(secondsUntil([&] { return server.refused() > n; }, 3.0), 0) << "no attempt within 3 s";
  server.refuse(false);
  const double back = nowS();
  const double sinceAttempt_s = back - server.lastRefused_s();
  const double back_s = secondsUntil(
      [&] {
        const auto st = d.link->status();
        return st.state == LinkState::Connected && st.connectEpoch > epoch0 && server.firstMotionAfter_s(back) > 0;
      },
      6.0);
  std::printf("rosbridge back %.3f s after a refused attempt (%d refused in all): driven again after %.3f s\n",
              sinceAttempt_s, server.refused(), back_s);
  EXPECT_GE(back_s, 0.0) << d.link->status().error;
  EXPECT_LE(back_s, 2.0);
}

class RosbridgeFaults : public ::testing::TestWithParam<Fault> {};

// The proxy's faults on the WebSocket path; the same rules as link_faults.cpp.
TEST_P(RosbridgeFaults, robotStopsInTime_andIsDrivenAgainWithin2s) {
  const Fault f = GetParam();
  RosbridgeServer server;
  // A Twist frame is ~150 bytes, republished every 0.2 s while moving: the
  // slow reader takes 2.56 kB/s, slower than the link but keeping up with it.
  FaultSettings fs;
  fs.slowBytes = 256;
  FaultProxy proxy(server.port(), rosbridgeDecoder(), fs);
  Drive d(proxy.port());
  ASSERT_TRUE(d.link);
  ASSERT_GT(secondsUntil([&] { return proxy.lastMotionToRobot_s() > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = d.link->status().connectEpoch;
  const double t0 = nowS();
  proxy.setFault(f);
  double from = t0;
  if (degradesOnly(f)) {
    std::this_thread::sleep_for(600ms);
    from = nowS();
    d.stick = 0.0;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(1.6 - (from - t0)));
  const double toZero_s = proxy.robotStoppedAt_s(from) - from;
  d.stick = 0.2;
  const double cleared = nowS();
  proxy.setFault(Fault::None);
  const double back_s = secondsUntil(
      [&] {
        const auto st = d.link->status();
        return st.state == LinkState::Connected && (degradesOnly(f) || st.connectEpoch > epoch0) &&
               proxy.firstMotionAfter_s(cleared) > 0;
      },
      6.0);
  std::printf("rosbridge fault %-15s: robot stopped or silent %.3f s after the %s, driven again %.3f s after it "
              "cleared\n",
              name(f), toZero_s, degradesOnly(f) ? "stick release" : "fault", back_s);
  const robot::LinkOptions o;
  // Breaking faults: the command is held at zero by the hold timeout after the last odometry (20 Hz), plus two
  // ticks.
  double bound = stopBound(f, fs, o.holdTimeout_s + 0.05 + 2 * o.tick_s);
  if (f == Fault::SlowReader) bound = 2.0 * 150 / (fs.slowBytes / fs.slowPeriod_s) + fs.slowPeriod_s + 0.1;
  EXPECT_GE(toZero_s, 0.0);
  EXPECT_LE(toZero_s, bound) << name(f);
  EXPECT_GE(back_s, 0.0) << name(f) << ": " << d.link->status().error;
  EXPECT_LE(back_s, 2.0) << name(f);
}

INSTANTIATE_TEST_SUITE_P(Faults, RosbridgeFaults,
                         ::testing::Values(Fault::Delay, Fault::Duplicate, Fault::Burst, Fault::SlowReader, Fault::Drop,
                                           Fault::Corrupt, Fault::HalfOpen, Fault::PeerGone),
                         [](const auto& info) {
                           std::string n = name(info.param);
                           std::string out;
                           for (char c : n)
                             if (std::isalnum(static_cast<unsigned char>(c))) out += c;
                           return out;
                         });
