// Whole links (session + transport + health) against peers in the test over
// 127.0.0.1: rosbridge over a minimal RFC 6455 server, ARCOS over UDP.
// Each peer checks what the client sent and plays the robot's side.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include <asio.hpp>
#include <poll.h>
#include <sys/socket.h>
#include <nlohmann/json.hpp>

#include "support/wait.hpp"
#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/websocket_codec.hpp"

using namespace sightline;
using namespace sightline::robot;
using namespace std::chrono_literals;
using asio::ip::tcp;
using asio::ip::udp;
using sightline::test::waitFor;
using nlohmann::json;

namespace {

// nav_msgs/Odometry as rosbridge publishes it, ROS 1 or ROS 2 header form.
json odometry(bool ros2, int seq, double x, double v) {
  json header = ros2 ? json{{"stamp", {{"sec", seq / 20}, {"nanosec", (seq % 20) * 50000000}}}, {"frame_id", "odom"}}
                     : json{{"seq", seq}, {"stamp", {{"secs", seq / 20}, {"nsecs", (seq % 20) * 50000000}}},
                            {"frame_id", "odom"}};
  json cov = json::array();
  for (int i = 0; i < 36; ++i) cov.push_back(0.0);
  return {{"op", "publish"},
          {"topic", "/odom"},
          {"msg",
           {{"header", header},
            {"child_frame_id", "base_link"},
            {"pose",
             {{"pose", {{"position", {{"x", x}, {"y", 0.0}, {"z", 0.0}}},
                        {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}},
              {"covariance", cov}}},
            {"twist",
             {{"twist", {{"linear", {{"x", v}, {"y", 0.0}, {"z", 0.0}}}, {"angular", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}}}},
              {"covariance", cov}}}}}};
}

// A rosbridge server: accepts connections one after another. Connection k
// publishes odometry with the ROS 1 header when k is even and ROS 2 when odd,
// integrating the last Twist it received. mute() stops publishing while the
// socket stays open — how a wedged rosbridge connection looks to the client.
class FakeRosbridge {
 public:
  FakeRosbridge() : acc_(io_, tcp::endpoint(asio::ip::address_v4::loopback(), 0)) {
    thread_ = std::thread([this] { run(); });
  }
  ~FakeRosbridge() {
    stop_ = true;
    // A thread blocked in accept() is not woken by close() on Linux, only by
    // shutdown(): the server thread is there whenever it saw the client leave
    // before stop_ was set (a test hung on it under load).
    ::shutdown(acc_.native_handle(), SHUT_RDWR);
    std::error_code e;
    acc_.close(e);
    thread_.join();
  }
  std::uint16_t port() const { return acc_.local_endpoint().port(); }
  void mute(bool m) { mute_ = m; }
  struct Conn {
    std::vector<json> received;  // every client message, in order
    bool allMasked = true;
    std::string protocolError;
  };
  std::vector<Conn> conns() {
    std::lock_guard lk(m_);
    return conns_;
  }
  int connections() {
    std::lock_guard lk(m_);
    return static_cast<int>(conns_.size());
  }
  double lastTwistX() {
    std::lock_guard lk(m_);
    return lastV_;
  }

 private:
  void run() {
    while (!stop_) {
      std::error_code ec;
      tcp::socket s(io_);
      acc_.accept(s, ec);
      if (ec) return;
      serve(s);
    }
  }
  void serve(tcp::socket& s) {
    asio::streambuf sb;
    std::error_code ec;
    const std::size_t headLen = asio::read_until(s, sb, "\r\n\r\n", ec);
    if (ec) return;
    const std::string all(asio::buffers_begin(sb.data()), asio::buffers_end(sb.data()));
    const std::string head = all.substr(0, headLen);
    const std::string early = all.substr(headLen);  // frames the client sent right after its request
    const auto key = ws::parseHandshakeRequest(head);
    if (!key) return;
    asio::write(s, asio::buffer(ws::handshakeResponse(*key)), ec);
    std::size_t idx;
    bool ros2;
    {
      std::lock_guard lk(m_);
      idx = conns_.size();
      conns_.emplace_back();
      ros2 = idx % 2 == 1;
    }
    ws::FrameDecoder dec;
    double x = 0;
    int seq = 0;
    auto next = std::chrono::steady_clock::now();
    std::array<std::uint8_t, 4096> b{};
    std::size_t pending = std::min(early.size(), b.size());
    std::copy_n(early.begin(), pending, b.begin());
    while (!stop_) {
      // Blocking socket (whole frames are written); read only when readable,
      // which includes the client closing (read_some then reports it).
      pollfd pfd{s.native_handle(), POLLIN, 0};
      std::size_t n = std::exchange(pending, 0);
      if (n == 0 && ::poll(&pfd, 1, 0) > 0) {
        n = s.read_some(asio::buffer(b), ec);
        if (ec) return;  // client went away
      }
      if (n == 0) {
        // nothing to read
      } else {
        std::vector<ws::Message> msgs;
        const bool masked = n >= 2 && (b[1] & 0x80);
        const bool ok = dec.feed(b.data(), n, msgs);
        std::lock_guard lk(m_);
        auto& c = conns_[idx];
        c.allMasked = c.allMasked && masked;
        if (!ok) c.protocolError = dec.error();
        for (const auto& m : msgs) {
          if (m.op != ws::Opcode::Text) continue;
          auto j = json::parse(m.payload, nullptr, false);
          if (j.is_object() && j.value("op", "") == "publish" && j.value("topic", "") == "/cmd_vel")
            lastV_ = j["msg"]["linear"]["x"].get<double>();
          c.received.push_back(std::move(j));
        }
      }
      if (!mute_ && std::chrono::steady_clock::now() >= next) {
        next += 50ms;  // 20 Hz
        x += lastTwistX() * 0.05;
        const auto frame = ws::encodeText(odometry(ros2, seq++, x, lastTwistX()).dump(), false);
        asio::write(s, asio::buffer(frame), ec);
        if (ec) return;
      }
      std::this_thread::sleep_for(5ms);
    }
  }

  asio::io_context io_;
  tcp::acceptor acc_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, mute_{false};
  std::mutex m_;
  std::vector<Conn> conns_;
  double lastV_ = 0;
};
}  // namespace

TEST(RosbridgeLink, loopbackServer_advertiseThenPublish_odometryReported_lostAndReconnect) {
  FakeRosbridge server;
  LinkOptions o;
  o.lostTimeout_s = 0.4;
  std::string err;
  auto link = makeRobotLink("ws://127.0.0.1:" + std::to_string(server.port()), Protocol::Rosbridge, {}, o, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;  // ready once odometry arrives (ROS 1 header form)
  EXPECT_EQ(link->status().connectEpoch, 1u);
  for (int i = 0; i < 10; ++i) {
    link->sendVelocity({0.5, 0.2});
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(waitFor([&] { return link->latestOdometry() && link->latestOdometry()->pose.x_m > 0.05; }, 2.0));
  EXPECT_NEAR(link->latestOdometry()->twist.v_mps, 0.5, 1e-9);

  auto c = server.conns();
  ASSERT_EQ(c.size(), 1u) << link->status().error;
  EXPECT_TRUE(c[0].allMasked);
  EXPECT_TRUE(c[0].protocolError.empty()) << c[0].protocolError;
  // The sequence on the wire: advertise /cmd_vel before any publish on it; a
  // subscription to /odom; Twists carrying the commanded speeds.
  int advertiseAt = -1, firstPublishAt = -1, subscribeAt = -1;
  for (int i = 0; i < static_cast<int>(c[0].received.size()); ++i) {
    const auto& j = c[0].received[i];
    ASSERT_TRUE(j.is_object()) << "client sent something that is not a JSON object";
    const std::string op = j.value("op", "");
    if (op == "advertise" && advertiseAt < 0) {
      advertiseAt = i;
      EXPECT_EQ(j.value("topic", ""), "/cmd_vel");
      EXPECT_EQ(j.value("type", ""), "geometry_msgs/Twist");
    }
    if (op == "subscribe" && j.value("topic", "") == "/odom") subscribeAt = i;
    if (op == "publish" && firstPublishAt < 0) {
      firstPublishAt = i;
      EXPECT_EQ(j.value("topic", ""), "/cmd_vel");
      EXPECT_DOUBLE_EQ(j["msg"]["linear"]["x"].get<double>(), 0.5);
      EXPECT_DOUBLE_EQ(j["msg"]["angular"]["z"].get<double>(), 0.2);
    }
  }
  EXPECT_EQ(advertiseAt, 0);
  EXPECT_GE(subscribeAt, 0);
  EXPECT_GT(firstPublishAt, advertiseAt);

  // Odometry stops (the connection wedges): Lost within the timeout, velocity reported zero.
  server.mute(true);
  ASSERT_TRUE(waitFor([&] { return link->status().state == LinkState::Lost; }, 2.0)) << toString(link->status().state);
  EXPECT_TRUE(link->status().odometryStale);
  EXPECT_EQ(link->latestOdometry()->twist.v_mps, 0.0);
  // The link starts over on a new connection; odometry comes back (ROS 2 header form).
  server.mute(false);
  ASSERT_TRUE(waitFor([&] { return link->status().state == LinkState::Connected; }, 4.0)) << link->status().error;
  EXPECT_GE(server.connections(), 2);
  EXPECT_EQ(link->status().connectEpoch, 2u);
  EXPECT_EQ(link->status().reconnects, 1);
  EXPECT_FALSE(link->status().odometryStale);
  // The new connection advertised again before anything else.
  c = server.conns();
  ASSERT_FALSE(c.back().received.empty());
  EXPECT_EQ(c.back().received[0].value("op", ""), "advertise");
  link->disconnect();
}

namespace {
// An ARCOS robot behind a UDP socket: one packet per datagram, SIPs every
// 100 ms to whoever synced last; x advances with the commanded VEL.
class FakeUdpRobot {
 public:
  FakeUdpRobot() : sock_(io_, udp::endpoint(asio::ip::address_v4::loopback(), 0)) {
    sock_.non_blocking(true);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeUdpRobot() {
    stop_ = true;
    thread_.join();
  }
  std::uint16_t port() const { return sock_.local_endpoint().port(); }
  void silence(bool s) { silent_ = s; }
  std::vector<std::pair<int, int>> commands() {
    std::lock_guard lk(m_);
    return cmds_;
  }
  int opens() {
    std::lock_guard lk(m_);
    return opens_;
  }
  int badDatagrams() {
    std::lock_guard lk(m_);
    return bad_;
  }

 private:
  void run() {
    using namespace arcos;
    std::array<std::uint8_t, 512> b{};
    udp::endpoint client;
    bool open = false, haveClient = false;
    double x_mm = 0, v_mmps = 0;
    auto next = std::chrono::steady_clock::now();
    while (!stop_) {
      udp::endpoint from;
      std::error_code ec;
      const auto n = sock_.receive_from(asio::buffer(b), from, 0, ec);
      if (!ec && !silent_) {
        PacketReceiver rx;
        std::vector<Packet> pk;
        rx.feed(b.data(), n, pk);
        std::lock_guard lk(m_);
        if (pk.size() != 1) ++bad_;  // a datagram must carry exactly one packet
        for (const auto& q : pk) {
          auto reply = [&](const Packet& p) {
            const auto e = encode(p.type, p.data);
            sock_.send_to(asio::buffer(e), from, 0, ec);
          };
          if (q.type == SYNC0) open = false;
          if (!open && q.type <= SYNC2) {
            if (q.type == OPEN && haveClient && from == client) {
              open = true;
              x_mm = v_mmps = 0;
              ++opens_;
            } else if (q.type == SYNC2) {
              reply(makeSync2Reply({"udp-robot", "Pioneer", "p3dx-sh"}));
              client = from;
              haveClient = true;
            } else {
              reply(Packet{q.type, {}});
            }
          } else if (q.type == VEL || q.type == RVEL) {
            cmds_.emplace_back(q.type, decodeIntArg(q).value_or(-99999));
            if (q.type == VEL) v_mmps = decodeIntArg(q).value_or(0);
          }
        }
      }
      if (open && !silent_ && std::chrono::steady_clock::now() >= next) {
        next = std::chrono::steady_clock::now() + 100ms;
        x_mm += v_mmps * 0.1;
        Sip s;
        s.x = static_cast<std::uint16_t>(static_cast<long>(std::lround(x_mm)) & 0x7FFF);
        s.flags = 1;
        s.battery_dV = 125;
        const auto p = encodeSip(s);
        const auto e = encode(p.type, p.data);
        sock_.send_to(asio::buffer(e), client, 0, ec);
      }
      std::this_thread::sleep_for(2ms);
    }
  }
  asio::io_context io_;
  udp::socket sock_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, silent_{false};
  std::mutex m_;
  std::vector<std::pair<int, int>> cmds_;
  int opens_ = 0, bad_ = 0;
};
}  // namespace

TEST(ArcosUdpLink, loopbackRobot_syncsDrivesReportsOdometry_lostThenResyncs) {
  FakeUdpRobot robot;
  LinkOptions o;
  o.lostTimeout_s = 0.5;
  std::string err;
  auto link = makeRobotLink("udp://127.0.0.1:" + std::to_string(robot.port()), Protocol::Arcos, {}, o, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  auto st = link->status();
  EXPECT_EQ(st.robotName, "udp-robot");
  EXPECT_DOUBLE_EQ(st.battery_v, 12.5);
  EXPECT_EQ(st.serialBaud, 0);  // no serial line, no HOSTBAUD
  link->sendVelocity({0.25, -0.1});
  ASSERT_TRUE(waitFor([&] { return link->latestOdometry() && link->latestOdometry()->pose.x_m > 0.05; }, 2.0));
  const auto cmds = robot.commands();
  ASSERT_GE(cmds.size(), 2u);
  EXPECT_EQ(cmds[0], (std::pair<int, int>{arcos::VEL, 250}));
  EXPECT_EQ(cmds[1], (std::pair<int, int>{arcos::RVEL, -6}));  // -0.1 rad/s = -5.7 deg/s
  EXPECT_EQ(robot.badDatagrams(), 0);

  robot.silence(true);
  ASSERT_TRUE(waitFor([&] { return link->status().state == LinkState::Lost; }, 2.0));
  robot.silence(false);
  ASSERT_TRUE(waitFor([&] { return link->status().state == LinkState::Connected; }, 4.0)) << link->status().error;
  EXPECT_EQ(robot.opens(), 2);  // synced and opened again
  EXPECT_EQ(link->status().connectEpoch, 2u);
  // Nothing moves after the reconnection until commanded again: no VEL replayed.
  const auto n = robot.commands().size();
  std::this_thread::sleep_for(300ms);
  for (std::size_t i = n; i < robot.commands().size(); ++i) EXPECT_EQ(robot.commands()[i].second, 0);
  link->disconnect();
}
