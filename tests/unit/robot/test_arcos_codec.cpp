#include <gtest/gtest.h>

#include "sightline/robot/arcos_codec.hpp"

using namespace sightline;
using namespace sightline::robot;
using namespace sightline::robot::arcos;

namespace {
Bytes B(std::initializer_list<int> v) {
  Bytes b;
  for (int x : v) b.push_back(static_cast<std::uint8_t>(x));
  return b;
}
std::vector<Packet> feedAll(PacketReceiver& r, const Bytes& b) {
  std::vector<Packet> out;
  r.feed(b.data(), b.size(), out);
  return out;
}
}  // namespace

// PROTOCOLS.md §1 test vectors.
TEST(ArcosCodec, commandVectors_matchProtocolsDoc) {
  EXPECT_EQ(encodeCommand(SYNC0), B({0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00}));
  EXPECT_EQ(encodeCommand(SYNC1), B({0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01}));
  EXPECT_EQ(encodeCommand(SYNC2), B({0xFA, 0xFB, 0x03, 0x02, 0x00, 0x02}));
  EXPECT_EQ(encodeInt(ENABLE, 1), B({0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B}));
  EXPECT_EQ(encodeInt(VEL, 200), B({0xFA, 0xFB, 0x06, 0x0B, 0x3B, 0xC8, 0x00, 0xD3, 0x3B}));
  EXPECT_EQ(encodeInt(VEL, -200), B({0xFA, 0xFB, 0x06, 0x0B, 0x1B, 0xC8, 0x00, 0xD3, 0x1B}));
  EXPECT_EQ(encodeInt(RVEL, -15), B({0xFA, 0xFB, 0x06, 0x15, 0x1B, 0x0F, 0x00, 0x24, 0x1B}));
  EXPECT_EQ(encodeInt(SETA, 1000), B({0xFA, 0xFB, 0x06, 0x05, 0x3B, 0xE8, 0x03, 0xED, 0x3E}));
  EXPECT_EQ(encodeCommand(ESTOP), B({0xFA, 0xFB, 0x03, 0x37, 0x00, 0x37}));
}

TEST(ArcosCodec, checksum_oddLengthXorsLastByte) {
  const Bytes d = B({0x01, 0x02, 0x03});
  EXPECT_EQ(checksum(d.data(), d.size()), 0x0102 ^ 0x03);
}

TEST(ArcosCodec, intArgument_roundTripsSignAndMagnitude) {
  for (int v : {0, 1, -1, 200, -200, 32767, -32767}) {
    PacketReceiver r;
    const auto pk = feedAll(r, encodeInt(VEL, v));
    ASSERT_EQ(pk.size(), 1u);
    EXPECT_EQ(decodeIntArg(pk[0]), v);
  }
  PacketReceiver r;
  EXPECT_EQ(decodeIntArg(feedAll(r, encodeInt(VEL, 100000))[0]), 32767);  // clamped
}

TEST(ArcosCodec, vel2_packsRightLowLeftHigh) {
  PacketReceiver r;
  const auto pk = feedAll(r, encodeVel2(-5, 10));
  ASSERT_EQ(pk.size(), 1u);
  EXPECT_EQ(pk[0].data[1], static_cast<std::uint8_t>(-5));
  EXPECT_EQ(pk[0].data[2], 10);
  EXPECT_EQ(decodeVel2Arg(pk[0]), std::make_pair(-5, 10));
}

TEST(ArcosCodec, badChecksum_isDropped) {
  Bytes b = encodeInt(VEL, 200);
  b.back() ^= 0x01;
  PacketReceiver r;
  EXPECT_TRUE(feedAll(r, b).empty());
  EXPECT_EQ(r.badChecksums(), 1u);
}

TEST(ArcosCodec, receiver_resyncsAfterGarbageAndSplitPackets) {
  Bytes stream = B({0x00, 0xFA, 0x12, 0xFA, 0xFA});  // junk, a lone FA, FA FA
  const Bytes p1 = encodeInt(VEL, 123), p2 = encodeCommand(PULSE);
  stream.insert(stream.end(), p1.begin(), p1.end());
  Bytes corrupt = encodeInt(RVEL, 5);
  corrupt[5] ^= 0xFF;  // bad checksum in the middle
  stream.insert(stream.end(), corrupt.begin(), corrupt.end());
  stream.insert(stream.end(), p2.begin(), p2.end());
  PacketReceiver r;
  std::vector<Packet> out;
  for (std::uint8_t c : stream) r.feed(&c, 1, out);  // byte by byte
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].type, VEL);
  EXPECT_EQ(decodeIntArg(out[0]), 123);
  EXPECT_EQ(out[1].type, PULSE);
  EXPECT_EQ(r.badChecksums(), 1u);
}

TEST(ArcosCodec, sync2Reply_givesNameClassSubclass) {
  const Packet p = makeSync2Reply({"MobileSim", "Pioneer", "p3dx"});
  PacketReceiver r;
  const auto pk = feedAll(r, encode(p.type, p.data));
  ASSERT_EQ(pk.size(), 1u);
  const auto info = parseSync2(pk[0]);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->name, "MobileSim");
  EXPECT_EQ(info->robotClass, "Pioneer");
  EXPECT_EQ(info->subclass, "p3dx");
}

TEST(ArcosCodec, convFactors_followSubclass) {
  EXPECT_DOUBLE_EQ(factorsForSubclass("p3dx").dist, 0.485);
  EXPECT_DOUBLE_EQ(factorsForSubclass("p3dx-sh").dist, 1.0);
}

TEST(ArcosCodec, sip_roundTripsAllFields) {
  Sip s;
  s.x = 1234;
  s.y = 0x7FF0;
  s.heading = -1024;
  s.leftVel = -100;
  s.rightVel = 250;
  s.battery_dV = 125;
  s.stallBumpers = 0x0301;
  s.flags = 0x21;
  s.compass = 45;
  s.sonar = {{0, 500}, {7, 5000}};
  const Packet p = encodeSip(s);
  PacketReceiver r;
  const auto pk = feedAll(r, encode(p.type, p.data));
  ASSERT_EQ(pk.size(), 1u);
  const auto d = decodeSip(pk[0]);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->x, 1234);
  EXPECT_EQ(d->y, 0x7FF0);
  EXPECT_EQ(d->heading, -1024);
  EXPECT_EQ(d->leftVel, -100);
  EXPECT_EQ(d->rightVel, 250);
  EXPECT_EQ(d->battery_dV, 125);
  EXPECT_TRUE(d->leftStall());
  EXPECT_TRUE(d->rightStall());
  EXPECT_TRUE(d->frontBumped());
  EXPECT_FALSE(d->rearBumped());
  EXPECT_TRUE(d->motorsOn());
  EXPECT_TRUE(d->estopped());
  ASSERT_EQ(d->sonar.size(), 2u);
  EXPECT_EQ(d->sonar[1].second, 5000);
}

TEST(ArcosCodec, sipTooShort_isRejected) {
  Packet p = encodeSip(Sip{});
  p.data.resize(10);
  EXPECT_FALSE(decodeSip(p));
}

TEST(ArcosCodec, wrapDelta15_crossesBoundaryBothWays) {
  EXPECT_EQ(wrapDelta15(5, 0x7FFB), 10);
  EXPECT_EQ(wrapDelta15(0x7FFB, 5), -10);
  EXPECT_EQ(wrapDelta15(100, 50), 50);
}

TEST(ArcosCodec, sipOdometry_integratesAcrossWraparound_withSubclassFactor) {
  SipOdometry odo;
  const ConvFactors f = factorsForSubclass("p3dx");  // 0.485 mm per unit
  Sip s;
  s.x = 0x7FF0;  // near the top of the 15-bit counter
  odo.update(s, f, 0.0);
  const double x0 = odo.update(s, f, 0.1).pose.x_m;
  s.x = 0x0010;  // wrapped: +32 units
  const auto o = odo.update(s, f, 0.2);
  EXPECT_NEAR(o.pose.x_m - x0, 32 * 0.485 / 1000.0, 1e-9);
}

TEST(ArcosCodec, sipOdometry_velocityFromWheelSpeeds) {
  SipOdometry odo;
  Sip s;
  s.leftVel = 100;
  s.rightVel = 300;
  s.heading = 1024;  // a quarter turn
  const auto o = odo.update(s, ConvFactors{}, 1.0);
  EXPECT_NEAR(o.twist.v_mps, 0.2, 1e-9);
  EXPECT_NEAR(o.twist.w_radps, 100 * 0.0056, 1e-9);
  EXPECT_NEAR(o.pose.theta_rad, 1024 * 0.001534, 1e-9);
}
