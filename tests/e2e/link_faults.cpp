// Link faults (issue 12): a fault-injecting TCP proxy (fault_proxy.hpp)
// between the real ARCOS client (StreamRobotLink, default options) and the
// simulator's ARCOS server. The proxy decodes what it forwards to the robot
// and finds when the robot was last told something that keeps it moving.
//
// Faults that break the link (drop, corrupt, half-open, peer gone) start while
// the stick is held: the link itself must stop the robot. Under faults that
// only degrade it (delay, duplicate, bursts, slow reader) the link may go on
// driving, so the stick is released during the fault and the stop must reach
// the robot in time. Once the fault is cleared (stick held again) the robot
// must be driven again within 2 s; a broken link must have reconnected (new
// epoch).
//
// Bound on the stop for corruption: a fault that still lets some bytes through
// is noticed only by the silence, counted from the last SIP (one SIP period
// before the fault at worst), plus one link tick: the command is held at zero
// after holdTimeout_s, so holdTimeout_s + sipPeriod_s + 2 tick_s = 0.44 s
// with the defaults (the connection is restarted later, at lostTimeout_s). The figures are in
// docs/reliability.md.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "fault_proxy.hpp"
#include "sightline/common/types.hpp"
#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/sim/arcos_server.hpp"

using namespace sightline;
using namespace sightline::test;
using namespace std::chrono_literals;

namespace {
double nowS() { return monotonicSeconds(); }

// ARCOS to the robot, decoded into the robot's commanded velocity.
DecoderFactory arcosDecoder() {
  return [] {
    auto rx = std::make_shared<robot::arcos::PacketReceiver>();
    auto robotState = std::make_shared<ArcosMotionState>();
    return [rx, robotState](const std::uint8_t* p, std::size_t n, double t, std::vector<MotionEvent>& out) {
      std::vector<robot::arcos::Packet> pk;
      rx->feed(p, n, pk);
      for (const auto& k : pk) out.push_back(robotState->apply(k, t));
    };
  };
}

struct Outcome {
  double toZero_s = -1;     // fault start (or stick release) → the robot's last command that kept it moving
  double recovered_s = -1;  // fault cleared → link Connected (new epoch for a broken link) and the robot driven again
  bool dropped = false;     // the link started over during the fault
};

constexpr double kStickRelease_s = 0.6;  // into a degrading fault
constexpr double kFault_s = 1.6;

Outcome runFault(Fault f) {
  std::string err;
  std::string scenErr;
  auto sc = sim::loadScenario("arena", scenErr);
  EXPECT_TRUE(sc) << scenErr;
  auto simulation = std::make_shared<sim::Simulation>(*sc, 7);
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  sim::ArcosSimServer server(simulation, cfg);
  EXPECT_TRUE(server.start(err)) << err;
  FaultProxy proxy(server.port(), arcosDecoder());
  auto link = robot::makeRobotLink("tcp://127.0.0.1:" + std::to_string(proxy.port()), robot::Protocol::Arcos, {},
                                   robot::LinkOptions{}, err);
  EXPECT_TRUE(link) << err;
  if (!link || !link->connect(err)) {
    ADD_FAILURE() << "connect: " << err;
    return {};
  }
  std::atomic<double> stick{0.2};
  std::atomic<bool> driving{true};
  std::thread operatorStick([&] {  // the control loop keeps commanding, as a held stick would
    while (driving) {
      link->sendVelocity({stick.load(), 0});
      std::this_thread::sleep_for(50ms);
    }
  });
  Outcome o;
  EXPECT_GT(secondsUntil([&] { return proxy.lastMotionToRobot_s() > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link->status().connectEpoch;
  const double t0 = nowS();
  proxy.setFault(f);
  double from = t0;
  if (degradesOnly(f)) {
    std::this_thread::sleep_for(std::chrono::duration<double>(kStickRelease_s));
    from = nowS();
    stick = 0.0;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(kFault_s - (from - t0)));
  o.toZero_s = proxy.robotStoppedAt_s(from) - from;
  o.dropped = link->status().connectEpoch > epoch0 || link->status().state != LinkState::Connected;
  stick = 0.2;
  const double cleared = nowS();
  proxy.setFault(Fault::None);
  o.recovered_s = secondsUntil(
      [&] {
        const auto st = link->status();
        return st.state == LinkState::Connected && (degradesOnly(f) || st.connectEpoch > epoch0) &&
               proxy.firstMotionAfter_s(cleared) > 0;
      },
      6.0);
  driving = false;
  operatorStick.join();
  link->disconnect();
  server.stop();
  std::printf("link fault %-15s: robot stopped or silent %.3f s after the %s, driven again %.3f s after it "
              "cleared%s\n",
              name(f), o.toZero_s, degradesOnly(f) ? "stick release" : "fault", o.recovered_s,
              o.dropped ? " (the link started over)" : "");
  return o;
}

}  // namespace

class LinkFaults : public ::testing::TestWithParam<Fault> {};

TEST_P(LinkFaults, robotStopsInTime_andIsDrivenAgainWithin2s) {
  const Fault f = GetParam();
  const Outcome o = runFault(f);
  const robot::LinkOptions d;
  const sim::ArcosServerConfig s;
  const test::FaultSettings fs;
  // What each fault may add to the stop, on top of a 0.1 s slack for a loaded machine.
  // Breaking faults: held at zero by the hold timeout.
  double bound = test::stopBound(f, fs, d.holdTimeout_s + s.sipPeriod_s + 2 * d.tick_s);
  // Two packets (VEL 0, RVEL 0: 18 bytes) at 80 B/s, behind at most one packet in the reader.
  if (f == Fault::SlowReader) bound = 27.0 / fs.slowBytes * fs.slowPeriod_s + 0.1;
  EXPECT_GE(o.toZero_s, 0.0) << name(f);
  EXPECT_LE(o.toZero_s, bound) << name(f);
  EXPECT_GE(o.recovered_s, 0.0) << name(f) << ": never driven again";
  EXPECT_LE(o.recovered_s, 2.0) << name(f);
}

INSTANTIATE_TEST_SUITE_P(Faults, LinkFaults,
                         ::testing::Values(Fault::Delay, Fault::Duplicate, Fault::Burst, Fault::SlowReader, Fault::Drop,
                                           Fault::Corrupt, Fault::HalfOpen, Fault::PeerGone),
                         [](const auto& info) { return testName(info.param); });
