// Hostile peers (issue 12): each limit against memory exhaustion is hit on
// purpose; the input is refused or discarded with a reason, the memory held
// stays bounded, and valid traffic afterwards still works where the protocol
// allows it. One test per limit; the listening-address checks are here too.
#include <gtest/gtest.h>

#include <condition_variable>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <asio.hpp>

#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/rosbridge.hpp"
#include "sightline/robot/udp_transport.hpp"
#include "sightline/robot/websocket_codec.hpp"
#include "sightline/robot/websocket_transport.hpp"

using namespace sightline;
using namespace sightline::robot;
using asio::ip::tcp;

namespace {
const std::uint8_t* bytes(const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); }

// A server frame header announcing `len` payload bytes (no payload).
Bytes frameHeader(std::uint64_t len) {
  Bytes h{0x81, 127};
  for (int i = 7; i >= 0; --i) h.push_back(static_cast<std::uint8_t>(len >> (8 * i)));
  return h;
}

std::string odomMessage(const std::string& topic) {
  return R"({"op":"publish","topic":")" + topic +
         R"(","msg":{"pose":{"pose":{"position":{"x":1.5,"y":-2,"z":0},)"
         R"("orientation":{"x":0,"y":0,"z":0,"w":1}}}}})";
}
// `levels` nested arrays around a number, inside an otherwise valid odometry
// message (the extra field is ignored when within the limit).
std::string odomWithNesting(int levels) {
  std::string extra = std::string(static_cast<std::size_t>(levels), '[') + "1" +
                      std::string(static_cast<std::size_t>(levels), ']');
  std::string j = odomMessage("/odom");
  j.insert(j.size() - 1, R"(,"extra":)" + extra);
  return j;
}

// Local addresses (hex, as in /proc/net/{tcp,udp}) of the sockets on `port`.
std::vector<std::string> localAddressesOnPort(const char* table, std::uint16_t port) {
  std::ifstream f(table);
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::string> out;
  char portHex[8];
  std::snprintf(portHex, sizeof portHex, "%04X", port);
  while (std::getline(f, line)) {
    std::istringstream is(line);
    std::string slot, local;
    is >> slot >> local;
    const auto colon = local.find(':');
    if (colon != std::string::npos && local.substr(colon + 1) == portHex) out.push_back(local.substr(0, colon));
  }
  return out;
}
}  // namespace

// ------------------------------------------------------------ WebSocket

TEST(PeerLimits, websocketFrameOverLimit_failsAtTheHeader_beforeBufferingThePayload) {
  ws::FrameDecoder d;
  std::vector<ws::Message> out;
  const Bytes h = frameHeader(ws::kMaxMessageBytes + 1);
  EXPECT_FALSE(d.feed(h.data(), h.size(), out));
  EXPECT_NE(d.error().find(std::to_string(ws::kMaxMessageBytes)), std::string::npos) << d.error();
  EXPECT_EQ(d.bufferedBytes(), 0u);
  // Once failed, it stays failed: the connection is to be dropped.
  const Bytes ok = ws::encodeText("{}", false);
  EXPECT_FALSE(d.feed(ok.data(), ok.size(), out));
  EXPECT_TRUE(out.empty());
}

TEST(PeerLimits, websocketFrameAtLimit_isAccepted) {
  ws::FrameDecoder d(1000);
  std::vector<ws::Message> out;
  const Bytes f = ws::encodeText(std::string(1000, 'a'), false);
  EXPECT_TRUE(d.feed(f.data(), f.size(), out)) << d.error();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].payload.size(), 1000u);
}

TEST(PeerLimits, websocketFragmentsSummingOverLimit_areRefused) {
  ws::FrameDecoder d(1000);
  std::vector<ws::Message> out;
  // Non-final text frames of 400 bytes each: the third passes the limit.
  const std::string part(400, 'x');
  Bytes frag = ws::encodeText(part, false);
  frag[0] &= 0x7F;  // FIN off
  bool ok = d.feed(frag.data(), frag.size(), out);
  Bytes cont = frag;
  cont[0] = 0x00;  // continuation, FIN off
  for (int i = 0; i < 5 && ok; ++i) ok = d.feed(cont.data(), cont.size(), out);
  EXPECT_FALSE(ok);
  EXPECT_NE(d.error().find("fragmented message"), std::string::npos) << d.error();
  EXPECT_TRUE(out.empty());
  EXPECT_LE(d.bufferedBytes(), 1000u);
}

TEST(PeerLimits, websocketHandshakeReplyWithoutEnd_isRefusedWithinTheLimit) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  WebSocketTransport t("127.0.0.1", acc.local_endpoint().port(), "/", 3.0);
  std::size_t sent = 0;
  std::thread peer([&] {
    tcp::socket s = acc.accept();
    asio::streambuf sb;
    asio::read_until(s, sb, "\r\n\r\n");
    // A reply head that never ends, 4 × the limit.
    std::string head = "HTTP/1.1 101 Switching Protocols\r\n";
    const std::string junk = "X-Junk: " + std::string(1000, 'j') + "\r\n";
    std::error_code ec;
    while (sent < 4 * ws::kMaxHandshakeBytes && !ec) sent += asio::write(s, asio::buffer(junk), ec);
  });
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("no end within " + std::to_string(ws::kMaxHandshakeBytes)), std::string::npos) << err;
  peer.join();
  t.close();
}

TEST(PeerLimits, websocketServerAnnouncingAHugeFrame_isDisconnectedWithTheReason) {
  asio::io_context io;
  tcp::acceptor acc(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  WebSocketTransport t("127.0.0.1", acc.local_endpoint().port(), "/", 3.0);
  std::mutex m;
  std::condition_variable cv;
  std::string dropped;
  t.onStateChange([&](TransportState, const std::string& why) {
    std::lock_guard lk(m);
    dropped = why;
    cv.notify_all();
  });
  std::thread peer([&] {
    tcp::socket s = acc.accept();
    asio::streambuf sb;
    asio::read_until(s, sb, "\r\n\r\n");
    const std::string head(asio::buffers_begin(sb.data()), asio::buffers_end(sb.data()));
    const auto key = ws::parseHandshakeRequest(head);
    if (!key) return;
    asio::write(s, asio::buffer(ws::handshakeResponse(*key)));
    const Bytes h = frameHeader(std::uint64_t{1} << 40);  // 1 TiB announced
    std::error_code ec;
    asio::write(s, asio::buffer(h), ec);
    std::array<std::uint8_t, 256> b{};
    while (!ec) s.read_some(asio::buffer(b), ec);  // until the client hangs up
  });
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  std::unique_lock lk(m);
  EXPECT_TRUE(cv.wait_for(lk, std::chrono::seconds(2), [&] { return !dropped.empty(); }));
  lk.unlock();
  EXPECT_NE(dropped.find("exceeds the " + std::to_string(ws::kMaxMessageBytes) + "-byte limit"), std::string::npos)
      << dropped;
  EXPECT_NE(t.state(), TransportState::Open);
  t.close();
  peer.join();
}

// ------------------------------------------------------------ rosbridge JSON

TEST(PeerLimits, rosbridgeNestingAtLimit_parses_andOneDeeper_isRefusedWithAReason) {
  std::string why;
  // "extra" is a member of the root object, so n nested arrays there make the
  // message 1 + n levels deep: 32 levels are accepted, 33 refused.
  EXPECT_TRUE(rosbridge::parseOdometry(odomWithNesting(rosbridge::kMaxJsonDepth - 1), "/odom", &why)) << why;
  EXPECT_TRUE(why.empty()) << why;
  EXPECT_FALSE(rosbridge::parseOdometry(odomWithNesting(rosbridge::kMaxJsonDepth), "/odom", &why));
  EXPECT_NE(why.find("nested deeper than " + std::to_string(rosbridge::kMaxJsonDepth)), std::string::npos) << why;
}

TEST(PeerLimits, rosbridgeHundredThousandLevels_areRefusedWithoutBuildingThem) {
  // 10^5 levels (within the size limit) would build a tree of 10^5 arrays.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string why;
  EXPECT_FALSE(rosbridge::parseOdometry(deep, "/odom", &why));
  EXPECT_NE(why.find("nested deeper"), std::string::npos) << why;
}

TEST(PeerLimits, rosbridgeMessageOverSizeLimit_isDiscardedAndCounted_thenValidOdometryStillArrives) {
  RosbridgeSession s;
  s.start(0);
  std::string big = odomMessage("/odom");
  big.insert(big.size() - 1, R"(,"pad":")" + std::string(rosbridge::kMaxMessageBytes, ' ') + "\"");
  s.onBytes(bytes(big), big.size(), 0.1);
  EXPECT_FALSE(s.odometry());
  EXPECT_EQ(s.rejectedMessages(), 1u);
  EXPECT_NE(s.lastRejection().find(std::to_string(rosbridge::kMaxMessageBytes) + "-byte limit"), std::string::npos)
      << s.lastRejection();
  const std::string deep = odomWithNesting(rosbridge::kMaxJsonDepth + 5);
  s.onBytes(bytes(deep), deep.size(), 0.15);
  EXPECT_EQ(s.rejectedMessages(), 2u);
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_NE(st.detail.find("2 messages discarded"), std::string::npos) << st.detail;
  const std::string ok = odomMessage("/odom");
  s.onBytes(bytes(ok), ok.size(), 0.2);
  ASSERT_TRUE(s.odometry());
  EXPECT_DOUBLE_EQ(s.odometry()->pose.x_m, 1.5);
  // Another topic is not an error: nothing counted.
  const std::string other = odomMessage("/other");
  s.onBytes(bytes(other), other.size(), 0.3);
  EXPECT_EQ(s.rejectedMessages(), 2u);
}

// ------------------------------------------------------------ line protocol

TEST(PeerLimits, lineWithoutEnd_staysBounded_isDiscardedWhole_andTheNextLineCounts) {
  LineConfig c;
  c.startupWait_s = 0;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0);
  const std::string baud = "57600\r\n";
  s.onBytes(bytes(baud), baud.size(), 0);
  ASSERT_TRUE(s.ready());
  line::LineReceiver r;
  std::vector<std::string> lines;
  // 1 MB of digits and spaces with no end: never buffered beyond the limit.
  const std::string chunk = std::string(4000, '1') + " ";
  for (int i = 0; i < 250; ++i) {
    r.feed(bytes(chunk), chunk.size(), lines);
    s.onBytes(bytes(chunk), chunk.size(), 0.01 * i);
    ASSERT_LE(r.bufferedBytes(), line::kMaxLineBytes);
  }
  // Its tail must not be read as a line of its own after the end arrives.
  const std::string tail = "5 7\r\n10 20\r\n";
  r.feed(bytes(tail), tail.size(), lines);
  EXPECT_EQ(lines, (std::vector<std::string>{"10 20"}));
  EXPECT_EQ(r.droppedLines(), 1u);
  s.onBytes(bytes(tail), tail.size(), 3.0);
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_NE(st.detail.find("1 reply lines over " + std::to_string(line::kMaxLineBytes)), std::string::npos)
      << st.detail;
  // A line of exactly the limit is kept.
  const std::string atLimit = std::string(line::kMaxLineBytes, 'a') + "\n";
  lines.clear();
  r.feed(bytes(atLimit), atLimit.size(), lines);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].size(), line::kMaxLineBytes);
}

TEST(PeerLimits, encoderCountsThatOverflowTheDifference_reBaseInsteadOfUndefinedBehaviour) {
  LineConfig c;
  line::EncoderOdometry e;
  e.update(std::numeric_limits<long long>::max(), std::numeric_limits<long long>::min(), 0.0, c);
  const Odometry o = e.update(std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max(), 0.1, c);
  EXPECT_DOUBLE_EQ(o.pose.x_m, 0.0);
  EXPECT_DOUBLE_EQ(o.twist.v_mps, 0.0);
  // Counting resumes from the new base.
  const Odometry o2 = e.update(std::numeric_limits<long long>::min() + 100, std::numeric_limits<long long>::max(), 0.2, c);
  EXPECT_GT(o2.pose.x_m, 0.0);
}

// ------------------------------------------------------------ ARCOS

TEST(PeerLimits, arcosReceiver_holdsAtMostOnePartialPacket_underEndlessGarbage) {
  std::mt19937 rng(12);
  arcos::PacketReceiver r;
  std::vector<arcos::Packet> out;
  Bytes chunk(4096);
  std::size_t most = 0;
  for (int i = 0; i < 500; ++i) {  // 2 MB, with many FA FB <len> false starts
    for (auto& b : chunk) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0xFA : rng() % 3 == 0 ? 0xFB : rng());
    r.feed(chunk.data(), chunk.size(), out);
    most = std::max(most, r.bufferedBytes());
  }
  EXPECT_LE(most, arcos::kMaxPayload + 6);
  EXPECT_GT(r.skippedBytes(), 1000000u);
  // A valid packet after all that still decodes.
  out.clear();
  r.reset();
  const Bytes pulse = arcos::encodeCommand(arcos::PULSE);
  r.feed(pulse.data(), pulse.size(), out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].type, arcos::PULSE);
}

// ------------------------------------------------------------ listening addresses

TEST(PeerLimits, udpToLoopback_bindsLoopbackOnly) {
  UdpTransport t("127.0.0.1", 9);  // discard port: nothing needs to answer
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  const auto addrs = localAddressesOnPort("/proc/net/udp", t.localPort());
  ASSERT_FALSE(addrs.empty());
  for (const auto& a : addrs) EXPECT_EQ(a, "0100007F") << "UDP socket bound to " << a << ", not 127.0.0.1";
  t.close();
}
