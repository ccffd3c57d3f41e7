// Transports against peers in the test: a pty pair for serial, loopback
// sockets for TCP, UDP and WebSocket. Each peer checks what was sent.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>

#include <asio.hpp>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/serial_transport.hpp"
#include "sightline/robot/tcp_transport.hpp"
#include "sightline/robot/udp_transport.hpp"
#include "sightline/robot/websocket_codec.hpp"
#include "sightline/robot/websocket_transport.hpp"

using namespace sightline;
using namespace sightline::robot;
using asio::ip::tcp;
using asio::ip::udp;

namespace {
// Collects received bytes; wait() until a predicate holds or a deadline.
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::string data;
  std::vector<std::string> messages;
  std::string dropReason;
  void add(const std::uint8_t* p, std::size_t n) {
    std::lock_guard lk(m);
    data.append(reinterpret_cast<const char*>(p), n);
    messages.emplace_back(reinterpret_cast<const char*>(p), n);
    cv.notify_all();
  }
  void dropped(const std::string& why) {
    std::lock_guard lk(m);
    dropReason = why;
    cv.notify_all();
  }
  template <class F>
  bool wait(F f, double s = 2.0) {
    std::unique_lock lk(m);
    return cv.wait_for(lk, std::chrono::duration<double>(s), f);
  }
};
void attach(Transport& t, Inbox& in) {
  t.onReceive([&in](const std::uint8_t* p, std::size_t n) { in.add(p, n); });
  t.onStateChange([&in](TransportState, const std::string& why) { in.dropped(why); });
}
std::string readFd(int fd, std::size_t want, int timeout_ms = 2000) {
  std::string s;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (s.size() < want && std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) > 0) {
      char b[256];
      const ssize_t k = ::read(fd, b, sizeof b);
      if (k > 0) s.append(b, static_cast<std::size_t>(k));
    }
  }
  return s;
}
struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    char n[128];
    if (::openpty(&master, &slave, n, nullptr, nullptr) == 0) name = n;
    // Keep the slave open here too, so the master does not see hang-ups between opens.
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};
}  // namespace

TEST(SerialTransport, ptyPair_bytesBothWays_andUnplugDetected) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  SerialTransport t(pty.name, 38400);
  Inbox in;
  attach(t, in);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_EQ(t.backendName(), "termios");  // libserialport 0.1.1 does not list ptys
  const Bytes pulse = arcos::encodeCommand(arcos::PULSE);
  ASSERT_TRUE(t.write(pulse));
  EXPECT_EQ(readFd(pty.master, pulse.size()), std::string(pulse.begin(), pulse.end()));
  ASSERT_EQ(::write(pty.master, "OK\r\n", 4), 4);
  EXPECT_TRUE(in.wait([&] { return in.data == "OK\r\n"; }));
  // Unplug: the other side disappears.
  ::close(pty.slave);
  pty.slave = -1;
  ::close(pty.master);
  pty.master = -1;
  EXPECT_TRUE(in.wait([&] { return !in.dropReason.empty(); }));
  EXPECT_EQ(t.state(), TransportState::Closed);
  EXPECT_FALSE(t.write(pulse));
  t.close();
}

TEST(SerialTransport, missingDevice_givesAReason) {
  SerialTransport t("/nonexistent/ttyNOPE", 9600);
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("ttyNOPE"), std::string::npos) << err;
  EXPECT_EQ(t.state(), TransportState::Failed);
}

TEST(SerialTransport, listPorts_doesNotCrash_andNamesAreNonEmpty) {
  for (const auto& p : listSerialPorts()) EXPECT_FALSE(p.name.empty());
}

// The line protocol over a pty, with a fake ros_arduino_bridge board.
TEST(LineLink, overPty_syncsDrivesAndStops) {
  Pty pty;
  LineConfig lc;
  lc.startupWait_s = 0.05;
  LinkOptions lo;
  lo.connectTimeout_s = 3;
  std::string err;
  auto link = std::make_unique<StreamRobotLink>(std::make_unique<SerialTransport>(pty.name, 57600),
                                                std::make_unique<LineProtocolSession>(lc), lo);
  std::atomic<bool> stop{false};
  std::mutex gm;
  std::vector<std::string> got;
  std::thread board([&] {
    std::string buf;
    long enc = 0;
    while (!stop) {
      const std::string s = readFd(pty.master, 1, 50);
      buf += s;
      std::size_t cr;
      while ((cr = buf.find('\r')) != std::string::npos) {
        const std::string cmd = buf.substr(0, cr);
        buf.erase(0, cr + 1);
        {
          std::lock_guard lk(gm);
          got.push_back(cmd);
        }
        std::string reply = "OK";
        if (cmd == "b") reply = "57600";
        if (cmd == "e") {
          enc += 10;
          reply = std::to_string(enc) + " " + std::to_string(enc);
        }
        reply += "\r\n";
        if (::write(pty.master, reply.data(), reply.size()) < 0) break;
      }
    }
  });
  ASSERT_TRUE(link->connect(err)) << err;
  link->sendVelocity({0.1, 0});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto o = link->latestOdometry();
  ASSERT_TRUE(o);
  EXPECT_GT(o->pose.x_m, 0);
  link->disconnect();
  stop = true;
  board.join();
  std::lock_guard lk(gm);
  ASSERT_GE(got.size(), 4u);
  EXPECT_EQ(got[0], "b");
  EXPECT_EQ(got[1], "r");
  // 0.1 m/s with the defaults: 0.1 / (2π·0.035 m) · 1200 ticks / 30 Hz = 18.2 → 18.
  EXPECT_NE(std::find(got.begin(), got.end(), "m 18 18"), got.end());
  EXPECT_EQ(got.back(), "m 0 0");
}

TEST(TcpTransport, loopbackPeer_seesWrites_andPeerCloseIsReported) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  const auto port = acc.local_endpoint().port();
  TcpTransport t("127.0.0.1", port);
  Inbox in;
  attach(t, in);
  std::string err;
  std::thread peer([&] {
    tcp::socket s = acc.accept();
    std::array<char, 6> b{};
    asio::read(s, asio::buffer(b));
    asio::write(s, asio::buffer(std::string(b.begin(), b.end()) + "!"));  // echo + marker
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    s.close();
  });
  ASSERT_TRUE(t.open(err)) << err;
  ASSERT_TRUE(t.write(arcos::encodeCommand(arcos::SYNC1)));
  EXPECT_TRUE(in.wait([&] { return in.data.size() == 7; }));
  const Bytes s1 = arcos::encodeCommand(arcos::SYNC1);
  EXPECT_EQ(in.data.substr(0, 6), std::string(s1.begin(), s1.end()));
  EXPECT_TRUE(in.wait([&] { return !in.dropReason.empty(); }));
  EXPECT_NE(in.dropReason.find("closed"), std::string::npos) << in.dropReason;
  peer.join();
  t.close();
}

TEST(TcpTransport, nothingListening_isRefusedWithAReason) {
  asio::io_context io;
  std::uint16_t port;
  {
    tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
    port = acc.local_endpoint().port();
  }
  TcpTransport t("127.0.0.1", port, 1.0);
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << err;
}

TEST(UdpTransport, loopbackPeer_datagramsBothWays) {
  asio::io_context io;
  udp::socket peer(io, udp::endpoint(asio::ip::address_v4::loopback(), 0));
  UdpTransport t("127.0.0.1", peer.local_endpoint().port(), 0);
  Inbox in;
  attach(t, in);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  ASSERT_NE(t.localPort(), 0);
  ASSERT_TRUE(t.write(Bytes{'h', 'i'}));
  std::array<char, 64> b{};
  udp::endpoint from;
  const auto n = peer.receive_from(asio::buffer(b), from);
  EXPECT_EQ(std::string(b.data(), n), "hi");
  EXPECT_EQ(from.port(), t.localPort());
  peer.send_to(asio::buffer(std::string("one")), from);
  peer.send_to(asio::buffer(std::string("two")), from);
  EXPECT_TRUE(in.wait([&] { return in.messages.size() == 2; }));
  EXPECT_EQ(in.messages[0], "one");  // datagram boundaries kept
  EXPECT_EQ(in.messages[1], "two");
  t.close();
}

// A minimal RFC 6455 server peer built from the codec's server-side helpers.
TEST(WebSocketTransport, loopbackServer_handshakeMaskedTextPingClose) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  WebSocketTransport t("127.0.0.1", acc.local_endpoint().port(), "/");
  Inbox in;
  attach(t, in);
  std::string serverGot, pongPayload;
  bool clientMasked = true;
  std::thread peer([&] {
    tcp::socket s = acc.accept();
    asio::streambuf sb;
    asio::read_until(s, sb, "\r\n\r\n");
    const std::string head(asio::buffers_begin(sb.data()), asio::buffers_end(sb.data()));
    const auto key = ws::parseHandshakeRequest(head);
    if (!key) return;
    asio::write(s, asio::buffer(ws::handshakeResponse(*key)));
    // Server frames are unmasked; send a text message and a ping in one write.
    Bytes out = ws::encodeText("{\"op\":\"publish\"}", false);
    const Bytes ping = ws::encodeFrame(ws::Opcode::Ping, reinterpret_cast<const std::uint8_t*>("p1"), 2, false);
    out.insert(out.end(), ping.begin(), ping.end());
    asio::write(s, asio::buffer(out));
    ws::FrameDecoder dec;
    std::vector<ws::Message> msgs;
    std::array<std::uint8_t, 1024> b{};
    while (msgs.size() < 2) {  // the client's text message and its pong
      std::error_code ec;
      const auto n = s.read_some(asio::buffer(b), ec);
      if (ec) return;
      clientMasked = clientMasked && (b[1] & 0x80);
      dec.feed(b.data(), n, msgs);
    }
    for (const auto& m : msgs) {
      if (m.op == ws::Opcode::Text) serverGot = m.payload;
      if (m.op == ws::Opcode::Pong) pongPayload = m.payload;
    }
    asio::write(s, asio::buffer(ws::encodeFrame(ws::Opcode::Close, nullptr, 0, false)));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  });
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_TRUE(in.wait([&] { return !in.messages.empty(); }));
  ASSERT_FALSE(in.messages.empty());
  EXPECT_EQ(in.messages[0], "{\"op\":\"publish\"}");
  const std::string hello = "{\"op\":\"advertise\"}";
  t.write(reinterpret_cast<const std::uint8_t*>(hello.data()), hello.size());
  EXPECT_TRUE(in.wait([&] { return !in.dropReason.empty(); }, 3.0));
  peer.join();
  EXPECT_EQ(serverGot, hello);
  EXPECT_EQ(pongPayload, "p1");
  EXPECT_TRUE(clientMasked);
  t.close();
}

TEST(WebSocketTransport, nonWebSocketServer_isRefusedWithAReason) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  WebSocketTransport t("127.0.0.1", acc.local_endpoint().port(), "/", 2.0);
  std::thread peer([&] {
    tcp::socket s = acc.accept();
    asio::streambuf sb;
    asio::read_until(s, sb, "\r\n\r\n");
    asio::write(s, asio::buffer(std::string("HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\n\r\n")));
  });
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("404"), std::string::npos) << err;
  peer.join();
}

TEST(LinkFactory, protocolAndSchemeMismatch_isRefused) {
  std::string err;
  EXPECT_FALSE(makeRobotLink("tcp://127.0.0.1:9090", Protocol::Rosbridge, {}, {}, err));
  EXPECT_NE(err.find("ws://"), std::string::npos);
  EXPECT_FALSE(makeRobotLink("ws://127.0.0.1:9090", Protocol::Arcos, {}, {}, err));
  EXPECT_FALSE(makeRobotLink("nonsense", Protocol::Arcos, {}, {}, err));
  EXPECT_FALSE(parseProtocol("mavlink"));
}
