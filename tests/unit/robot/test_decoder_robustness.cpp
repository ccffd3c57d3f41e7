// Every decoder is fed random and mutated bytes; none may crash, hang or
// produce non-finite odometry (the fuzz targets do the same for longer).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sightline/robot/arcos_client.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/link_uri.hpp"
#include "sightline/robot/rosbridge.hpp"
#include "sightline/robot/websocket_codec.hpp"

using namespace sightline;
using namespace sightline::robot;

namespace {
Bytes randomBytes(std::mt19937& rng, std::size_t n) {
  Bytes b(n);
  for (auto& c : b) c = static_cast<std::uint8_t>(rng());
  return b;
}
// Valid traffic with random bit flips: exercises paths deep inside decoders.
Bytes mutated(std::mt19937& rng, Bytes b) {
  for (int k = 0; k < 3 && !b.empty(); ++k) b[rng() % b.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
  return b;
}
void expectFinite(const std::optional<Odometry>& o) {
  if (!o) return;
  EXPECT_TRUE(std::isfinite(o->pose.x_m) && std::isfinite(o->pose.y_m) && std::isfinite(o->pose.theta_rad));
  EXPECT_TRUE(std::isfinite(o->twist.v_mps) && std::isfinite(o->twist.w_radps));
}
}  // namespace

TEST(DecoderRobustness, arcosClient_survivesRandomAndMutatedBytes) {
  std::mt19937 rng(1);
  ArcosClientSession s;
  s.start(0);
  arcos::Sip sip;
  sip.sonar = {{1, 2}, {3, 4}};
  const auto sp = arcos::encodeSip(sip);
  const auto sync2 = arcos::makeSync2Reply({"n", "c", "s"});
  const Bytes valid[] = {arcos::encode(sp.type, sp.data), arcos::encode(sync2.type, sync2.data),
                         arcos::encodeCommand(0), arcos::encodeCommand(1)};
  for (int i = 0; i < 3000; ++i) {
    const Bytes b = i % 2 ? randomBytes(rng, rng() % 300) : mutated(rng, valid[rng() % 4]);
    s.onBytes(b.data(), b.size(), i * 0.01);
    s.tick(i * 0.01);
    s.takeOutgoing();
    expectFinite(s.odometry());
    std::vector<arcos::Packet> pk;
    arcos::PacketReceiver r;
    r.feed(b.data(), b.size(), pk);
    for (const auto& p : pk) {
      arcos::decodeSip(p);
      arcos::parseSync2(p);
      arcos::decodeIntArg(p);
      arcos::decodeVel2Arg(p);
    }
  }
}

TEST(DecoderRobustness, lineProtocol_survivesRandomBytes) {
  std::mt19937 rng(2);
  LineConfig c;
  c.startupWait_s = 0;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0);
  const std::string ok = "57600\r\n";
  s.onBytes(reinterpret_cast<const std::uint8_t*>(ok.data()), ok.size(), 0);
  const std::string lines[] = {"12 -4\r\n", "9223372036854775807 -9223372036854775808\r\n", "OK\r\n", "1 2 3\r\n"};
  for (int i = 0; i < 3000; ++i) {
    Bytes b = randomBytes(rng, rng() % 100);
    if (i % 2) {
      const auto& l = lines[rng() % 4];
      b = mutated(rng, Bytes(l.begin(), l.end()));
    }
    s.onBytes(b.data(), b.size(), 0.01 * (i + 1));
    expectFinite(s.odometry());
  }
}

TEST(DecoderRobustness, rosbridgeAndWebSocket_surviveRandomBytes) {
  std::mt19937 rng(3);
  RosbridgeSession s;
  s.start(0);
  const std::string seed =
      R"({"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":1,"y":2},"orientation":{"x":0,"y":0,"z":0,"w":1}}},"twist":{"twist":{"linear":{"x":1},"angular":{"z":1}}}}})";
  for (int i = 0; i < 2000; ++i) {
    const Bytes b = i % 2 ? randomBytes(rng, rng() % 200) : mutated(rng, Bytes(seed.begin(), seed.end()));
    s.onBytes(b.data(), b.size(), i * 0.01);
    expectFinite(s.odometry());
    ws::FrameDecoder d(4096);
    std::vector<ws::Message> out;
    d.feed(b.data(), b.size(), out);
    ws::checkHandshakeResponse(std::string(b.begin(), b.end()), "k");
    ws::parseHandshakeRequest(std::string(b.begin(), b.end()));
    std::string e;
    parseLinkUri(std::string(b.begin(), b.end()), e);
  }
}
