#pragma once
// Playing the robot against an ArcosClientSession in the unit tests: decode what
// the client sent, answer with a packet, a standard SIP.
#include <cstdint>
#include <vector>

#include "sightline/robot/arcos_client.hpp"

namespace sightline::test {

inline std::vector<robot::arcos::Packet> sent(robot::ArcosClientSession& s) {
  std::vector<robot::arcos::Packet> out;
  robot::arcos::PacketReceiver r;
  for (const auto& b : s.takeOutgoing()) r.feed(b.data(), b.size(), out);
  return out;
}
inline void reply(robot::ArcosClientSession& s, const robot::arcos::Packet& p, double t) {
  const robot::Bytes b = robot::arcos::encode(p.type, p.data);
  s.onBytes(b.data(), b.size(), t);
}
inline void reply(robot::ArcosClientSession& s, std::uint8_t type, double t) { reply(s, robot::arcos::Packet{type, {}}, t); }
// A SIP with the motors enabled, at x (mm), battery 13.0 V.
inline robot::arcos::Packet sip(std::uint16_t x = 0) {
  robot::arcos::Sip s;
  s.x = x;
  s.flags = 1;
  s.battery_dV = 130;
  return robot::arcos::encodeSip(s);
}

}  // namespace sightline::test
