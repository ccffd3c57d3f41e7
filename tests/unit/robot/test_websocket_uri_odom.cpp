#include <gtest/gtest.h>

#include <cmath>

#include "sightline/robot/link_uri.hpp"
#include "sightline/robot/odometry_buffer.hpp"
#include "sightline/robot/websocket_codec.hpp"

using namespace sightline;
using namespace sightline::robot;

TEST(WebSocketCodec, acceptKey_matchesRfc6455Example) {
  EXPECT_EQ(ws::acceptKey("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST(WebSocketCodec, sha1_knownVector) {
  const auto d = ws::sha1("abc");
  EXPECT_EQ(ws::base64(d.data(), d.size()), "qZk+NkcGgWq6PiVxeFDCbJzQ2J0=");
}

TEST(WebSocketCodec, handshake_roundTripsAndRejectsWrongAccept) {
  const std::string key = "dGhlIHNhbXBsZSBub25jZQ==";
  const auto req = ws::handshakeRequest("127.0.0.1", 9090, "/", key);
  EXPECT_EQ(ws::parseHandshakeRequest(req), key);
  EXPECT_EQ(ws::checkHandshakeResponse(ws::handshakeResponse(key), key), "");
  EXPECT_NE(ws::checkHandshakeResponse(ws::handshakeResponse("other"), key), "");
  EXPECT_NE(ws::checkHandshakeResponse("HTTP/1.1 404 Not Found\r\n\r\n", key), "");
}

TEST(WebSocketCodec, maskedFrames_decodeForAllLengthForms) {
  for (std::size_t n : {0u, 5u, 125u, 126u, 300u, 70000u}) {
    const std::string text(n, 'x');
    const Bytes f = ws::encodeText(text, true, 0xA1B2C3D4u);
    ws::FrameDecoder d;
    std::vector<ws::Message> out;
    ASSERT_TRUE(d.feed(f.data(), f.size(), out));
    ASSERT_EQ(out.size(), 1u) << n;
    EXPECT_EQ(out[0].payload, text);
  }
}

TEST(WebSocketCodec, clientFrameIsMasked) {
  const Bytes f = ws::encodeText("hi", true, 0x01020304u);
  EXPECT_EQ(f[1] & 0x80, 0x80);
  EXPECT_EQ(f[6], 'h' ^ 0x01);
}

TEST(WebSocketCodec, fragmentedMessage_isReassembled_controlFramesInterleaved) {
  Bytes s;
  Bytes a = ws::encodeFrame(ws::Opcode::Text, reinterpret_cast<const std::uint8_t*>("Hel"), 3, false);
  a[0] &= 0x7F;  // not final
  Bytes ping = ws::encodeFrame(ws::Opcode::Ping, nullptr, 0, false);
  Bytes b = ws::encodeFrame(ws::Opcode::Continuation, reinterpret_cast<const std::uint8_t*>("lo"), 2, false);
  for (const Bytes* x : {&a, &ping, &b}) s.insert(s.end(), x->begin(), x->end());
  ws::FrameDecoder d;
  std::vector<ws::Message> out;
  for (std::uint8_t c : s) ASSERT_TRUE(d.feed(&c, 1, out));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].op, ws::Opcode::Ping);
  EXPECT_EQ(out[1].payload, "Hello");
}

TEST(WebSocketCodec, protocolViolations_areReported) {
  ws::FrameDecoder d;
  std::vector<ws::Message> out;
  const std::uint8_t reserved[] = {0xF1, 0x00};
  EXPECT_FALSE(d.feed(reserved, 2, out));
  EXPECT_NE(d.error(), "");
  ws::FrameDecoder d2(100);
  const Bytes big = ws::encodeText(std::string(200, 'a'), false);
  EXPECT_FALSE(d2.feed(big.data(), big.size(), out));
}

TEST(LinkUri, wellFormedUris_parse) {
  std::string e;
  auto u = parseLinkUri("serial:/dev/ttyUSB0?baud=38400", e);
  ASSERT_TRUE(u) << e;
  EXPECT_EQ(u->scheme, LinkScheme::Serial);
  EXPECT_EQ(u->device, "/dev/ttyUSB0");
  EXPECT_EQ(u->baud, 38400);
  u = parseLinkUri("tcp://127.0.0.1:8101", e);
  ASSERT_TRUE(u) << e;
  EXPECT_EQ(u->host, "127.0.0.1");
  EXPECT_EQ(u->port, 8101);
  u = parseLinkUri("udp://127.0.0.1:9000?bind=9001", e);
  ASSERT_TRUE(u) << e;
  EXPECT_EQ(u->scheme, LinkScheme::Udp);
  EXPECT_EQ(u->bindPort, 9001);
  u = parseLinkUri("ws://127.0.0.1:9090", e);
  ASSERT_TRUE(u) << e;
  EXPECT_EQ(u->scheme, LinkScheme::WebSocket);
  EXPECT_EQ(u->path, "/");
  u = parseLinkUri("ws://localhost/rosbridge", e);
  ASSERT_TRUE(u) << e;
  EXPECT_EQ(u->port, 9090);
  EXPECT_EQ(u->path, "/rosbridge");
}

TEST(LinkUri, malformedUris_areRefusedWithAReason) {
  struct Case {
    const char* uri;
    const char* mentions;
  };
  for (const Case& c : {Case{"", "scheme"}, Case{"ftp://x:1", "unknown scheme"}, Case{"tcp://127.0.0.1", "port"},
                        Case{"tcp://127.0.0.1:0", "port"}, Case{"tcp://127.0.0.1:70000", "port"},
                        Case{"tcp://:8101", "host"}, Case{"tcp:127.0.0.1:8101", "tcp://"},
                        Case{"serial:", "device"}, Case{"serial:/dev/ttyUSB0?baud=12345", "baud"},
                        Case{"udp://127.0.0.1:9000?bind=x", "bind"}, Case{"tcp://127.0.0.1:8101?baud=9600", "option"},
                        Case{"tcp://127.0.0.1:8101/path", "path"}, Case{"tcp://127.0.0.1:81a", "port"}}) {
    std::string e;
    EXPECT_FALSE(parseLinkUri(c.uri, e)) << c.uri;
    EXPECT_NE(e.find(c.mentions), std::string::npos) << c.uri << " → " << e;
  }
}

TEST(OdometryBuffer, interpolatesPoseAndHeadingAcrossPi) {
  OdometryBuffer b;
  Odometry a, c;
  a.t_s = 1.0;
  a.pose = {0, 0, M_PI - 0.1};
  c.t_s = 2.0;
  c.pose = {1.0, 2.0, -M_PI + 0.1};  // +0.2 rad through ±π
  ASSERT_TRUE(b.push(a));
  ASSERT_TRUE(b.push(c));
  const auto m = b.at(1.5);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->pose.x_m, 0.5, 1e-12);
  EXPECT_NEAR(m->pose.y_m, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(m->pose.theta_rad), M_PI, 1e-9);
}

TEST(OdometryBuffer, extrapolatesOnlyALittle_andRejectsOutOfOrder) {
  OdometryBuffer b(8, 0.1);
  Odometry a;
  a.t_s = 1.0;
  a.twist.v_mps = 1.0;
  ASSERT_TRUE(b.push(a));
  EXPECT_FALSE(b.push(a));  // duplicate time
  const auto e = b.at(1.05);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->pose.x_m, 0.05, 1e-12);
  EXPECT_FALSE(b.at(1.5));
  EXPECT_FALSE(b.at(0.5));
}

TEST(OdometryBuffer, boundedCapacity_dropsOldest) {
  OdometryBuffer b(3, 0.0);
  for (int i = 0; i < 5; ++i) {
    Odometry o;
    o.t_s = i;
    b.push(o);
  }
  EXPECT_EQ(b.size(), 3u);
  EXPECT_FALSE(b.at(1.0));
  EXPECT_TRUE(b.at(2.0));
}
