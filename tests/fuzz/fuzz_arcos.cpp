// ARCOS: packet receiver, SIP / SYNC2 / argument decoders and the client session.
#include <cstddef>
#include <cstdint>

#include "sightline/robot/arcos_client.hpp"

using namespace sightline::robot;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  arcos::PacketReceiver r;
  std::vector<arcos::Packet> pk;
  r.feed(data, size, pk);
  arcos::SipOdometry odo;
  for (const auto& p : pk) {
    if (const auto s = arcos::decodeSip(p)) odo.update(*s, arcos::factorsForSubclass("p3dx"), 0);
    arcos::parseSync2(p);
    arcos::decodeIntArg(p);
    arcos::decodeVel2Arg(p);
    if (const auto c = arcos::decodeConfig(p)) arcos::encodeConfig(*c);
  }
  ArcosClientConfig cfg;
  cfg.initialBaud = 9600;  // exercise the HOSTBAUD steps too
  cfg.hostBaud = 38400;
  ArcosClientSession s(cfg);
  s.start(0);
  // Feed in two halves so split packets are exercised too.
  s.onBytes(data, size / 2, 0.1);
  s.onBytes(data + size / 2, size - size / 2, 0.2);
  if (const auto b = s.takeBaudRequest()) s.onBaudChanged(*b, size % 2 == 0, 0.3);
  s.tick(1.0);
  s.tick(1.5);
  s.setCommand({0.1, 0.1}, 1.0);
  s.takeOutgoing();
  return 0;
}
