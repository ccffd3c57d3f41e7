// ARCOS config packet (CONFIG 18 → 0x20) and the HOSTBAUD serial speed-up:
// codec round trips, the session's state machine byte for byte, and the whole
// link over a pseudo-terminal pair against a fake robot that only understands
// the client while both ends are set to the same speed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include "arcos_peer.hpp"
#include "sightline/robot/arcos_client.hpp"
#include "support/wait.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/serial_transport.hpp"

using namespace sightline;
using namespace sightline::robot;
using namespace sightline::robot::arcos;
using namespace std::chrono_literals;
using sightline::test::reply;
using sightline::test::sent;
using sightline::test::sip;
using sightline::test::waitFor;

namespace {
std::vector<int> types(const std::vector<Packet>& p) {
  std::vector<int> t;
  for (const auto& k : p) t.push_back(k.type);
  return t;
}
void syncTo(ArcosClientSession& s, double t) {
  s.start(t);
  sent(s);
  reply(s, Packet{SYNC0, {}}, t);
  reply(s, Packet{SYNC1, {}}, t);
  reply(s, makeSync2Reply({"robot", "Pioneer", "p3dx-sh"}), t);
}
RobotConfig sampleConfig() {
  RobotConfig c;
  c.type = "Pioneer";
  c.subtype = "p3dx-sh";
  c.serial = "SN42";
  c.name = "lab-p3dx";
  c.rotVelTop_degps = 360;
  c.transVelTop_mmps = 1500;
  c.sipCycle_ms = 100;
  c.hostBaudCode = 2;
  c.watchdog_ms = 2000;
  c.transVelMax_mmps = 750;
  c.rotVelMax_degps = 100;
  c.transAccel_mmps2 = 300;
  c.transDecel_mmps2 = 400;
  return c;
}
}  // namespace

TEST(ArcosConfig, encodeDecode_roundTripsWatchdogAndLimits) {
  const auto c = decodeConfig(encodeConfig(sampleConfig()));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->type, "Pioneer");
  EXPECT_EQ(c->subtype, "p3dx-sh");
  EXPECT_EQ(c->serial, "SN42");
  EXPECT_EQ(c->name, "lab-p3dx");
  EXPECT_EQ(c->watchdog_ms, 2000);
  EXPECT_EQ(c->transVelTop_mmps, 1500);
  EXPECT_EQ(c->hostBaudCode, 2);
  EXPECT_EQ(c->transVelMax_mmps, 750);
  EXPECT_EQ(c->rotVelMax_degps, 100);
  EXPECT_EQ(c->transAccel_mmps2, 300);
  EXPECT_EQ(c->transDecel_mmps2, 400);
}

TEST(ArcosConfig, watchdogIsLittleEndianU16AfterTheStrings) {
  auto p = encodeConfig(sampleConfig());
  // type "Pioneer\0" (8) subtype "p3dx-sh\0" (8) serial "SN42\0" (5), 4mots (1),
  // five u16 tops (10), name "lab-p3dx\0" (9), sipCycle, hostBaud, aux1Baud (3),
  // gripper u16, front sonar u16, rear sonar u8 (5), low battery, rev count (4).
  const std::size_t at = 8 + 8 + 5 + 1 + 10 + 9 + 3 + 5 + 4;
  p.data[at] = 0x34;
  p.data[at + 1] = 0x12;
  EXPECT_EQ(decodeConfig(p)->watchdog_ms, 0x1234);
}

TEST(ArcosConfig, truncatedBeforeWatchdog_isRejected_shortTailIsOptional) {
  auto p = encodeConfig(sampleConfig());
  const std::size_t watchdogEnd = 8 + 8 + 5 + 1 + 10 + 9 + 3 + 5 + 4 + 2;
  Packet cut = p;
  cut.data.resize(watchdogEnd - 1);
  EXPECT_FALSE(decodeConfig(cut));
  cut = p;
  cut.data.resize(watchdogEnd);
  const auto c = decodeConfig(cut);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->watchdog_ms, 2000);
  EXPECT_EQ(c->transVelMax_mmps, -1);  // not in the packet
  EXPECT_FALSE(decodeConfig(Packet{kSipStopped, p.data}));
  EXPECT_FALSE(decodeConfig(Packet{kConfigPacket, {'a', 'b'}}));  // string without NUL
}

TEST(ArcosConfig, hostBaudCodes_matchProtocolTable) {
  EXPECT_EQ(hostBaudCode(9600), 0);
  EXPECT_EQ(hostBaudCode(19200), 1);
  EXPECT_EQ(hostBaudCode(38400), 2);
  EXPECT_EQ(hostBaudCode(57600), 3);
  EXPECT_EQ(hostBaudCode(115200), 4);
  EXPECT_FALSE(hostBaudCode(4800));
  EXPECT_EQ(baudOfHostBaudCode(2), 38400);
  EXPECT_EQ(baudOfHostBaudCode(5), 0);
}

TEST(ArcosClient, configPacket_reportsWatchdogInStatus) {
  ArcosClientSession s;
  syncTo(s, 0);
  reply(s, sip(), 0.1);
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_EQ(st.watchdog_ms, -1);
  reply(s, encodeConfig(sampleConfig()), 0.2);
  s.fillStatus(st);
  EXPECT_EQ(st.watchdog_ms, 2000);
  ASSERT_TRUE(s.robotConfig());
  EXPECT_EQ(s.robotConfig()->name, "lab-p3dx");
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 0.2);
}

TEST(ArcosClient, hostBaud_switchesAfterFirstSip_andIsReadyOnceHeardAtNewSpeed) {
  ArcosClientConfig c;
  c.initialBaud = 9600;
  c.hostBaud = 38400;
  ArcosClientSession s(c);
  syncTo(s, 0);
  sent(s);
  reply(s, sip(), 0.1);
  EXPECT_FALSE(s.ready());  // not before the speed is settled
  const auto p = sent(s);
  ASSERT_EQ(types(p), (std::vector<int>{HOSTBAUD}));
  EXPECT_EQ(decodeIntArg(p[0]), 2);  // 38400
  EXPECT_EQ(s.takeBaudRequest(), 38400);
  EXPECT_FALSE(s.takeBaudRequest());  // asked once
  s.onBaudChanged(38400, true, 0.15);
  EXPECT_EQ(types(sent(s)), (std::vector<int>{PULSE}));
  EXPECT_EQ(s.baudStep(), ArcosClientSession::BaudStep::Switching);
  reply(s, sip(), 0.3);
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.baudStep(), ArcosClientSession::BaudStep::Done);
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_EQ(st.serialBaud, 38400);
}

TEST(ArcosClient, hostBaud_noPacketWithin900ms_revertsTo9600AndCarriesOn) {
  ArcosClientConfig c;
  c.initialBaud = 9600;
  c.hostBaud = 115200;
  ArcosClientSession s(c);
  syncTo(s, 0);
  reply(s, sip(), 0.1);
  sent(s);
  ASSERT_EQ(s.takeBaudRequest(), 115200);
  s.onBaudChanged(115200, true, 0.1);
  sent(s);
  s.tick(0.9);  // 0.8 s: still waiting (a keep-alive PULSE goes out at the new speed)
  EXPECT_FALSE(s.takeBaudRequest());
  sent(s);
  s.tick(1.05);
  EXPECT_EQ(s.takeBaudRequest(), 9600);
  s.onBaudChanged(9600, true, 1.05);
  EXPECT_EQ(types(sent(s)), (std::vector<int>{PULSE}));
  EXPECT_EQ(s.baudStep(), ArcosClientSession::BaudStep::Failed);
  reply(s, sip(), 1.2);
  EXPECT_TRUE(s.ready());
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_EQ(st.serialBaud, 9600);
  EXPECT_NE(st.detail.find("speed-up"), std::string::npos) << st.detail;
}

TEST(ArcosClient, hostBaud_notOnTcp_andNotWhenAlreadyAtTarget) {
  ArcosClientConfig c;  // initialBaud 0: not a serial link
  c.hostBaud = 38400;
  ArcosClientSession s(c);
  syncTo(s, 0);
  sent(s);
  reply(s, sip(), 0.1);
  EXPECT_TRUE(s.ready());
  EXPECT_TRUE(sent(s).empty());
  c.initialBaud = c.hostBaud = 9600;
  ArcosClientSession s2(c);
  syncTo(s2, 0);
  reply(s2, sip(), 0.1);
  EXPECT_TRUE(s2.ready());
}

TEST(LinkFactory, arcosSerialBaud_mustBeAHostBaudSpeed) {
  std::string err;
  EXPECT_FALSE(makeRobotLink("serial:/dev/ttyS0?baud=4800", Protocol::Arcos, {}, {}, err));
  EXPECT_NE(err.find("38400"), std::string::npos) << err;
  EXPECT_TRUE(makeRobotLink("serial:/dev/ttyS0?baud=38400", Protocol::Arcos, {}, {}, err)) << err;
}

// ---- over a pty pair -------------------------------------------------------

namespace {
speed_t speedOf(int fd) {
  termios t{};
  ::tcgetattr(fd, &t);
  return ::cfgetospeed(&t);
}
int baudOf(speed_t s) {
  switch (s) {
    case B9600: return 9600;
    case B19200: return 19200;
    case B38400: return 38400;
    case B57600: return 57600;
    case B115200: return 115200;
    default: return 0;
  }
}

// An ARCOS robot on the master side of a pty. A pty carries bytes at any
// speed, so the robot models the line on its sending side: the client hears
// it only while the slave's configured speed equals the robot's speed. (It
// reads everything, since the client's HOSTBAUD may be read after the client
// has already switched its side.)
class FakeSerialRobot {
 public:
  explicit FakeSerialRobot(bool honoursHostBaud) : honours_(honoursHostBaud) {
    char n[128];
    if (::openpty(&master_, &slaveKeep_, n, nullptr, nullptr) == 0) name_ = n;
    termios t{};
    ::tcgetattr(slaveKeep_, &t);
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, B9600);
    ::cfsetospeed(&t, B9600);
    ::tcsetattr(slaveKeep_, TCSANOW, &t);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeSerialRobot() {
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slaveKeep_);
  }
  const std::string& name() const { return name_; }
  int robotBaud() const { return robotBaud_; }
  std::vector<int> hostBaudCodes() {
    std::lock_guard lk(m_);
    return hostBaud_;
  }
  int packetsHeardAt(int baud) {
    std::lock_guard lk(m_);
    return baud == 9600 ? heard9600_ : heardOther_;
  }

 private:
  bool sameSpeed() const { return baudOf(speedOf(slaveKeep_)) == robotBaud_; }
  void send(const Packet& p) {
    if (!sameSpeed()) return;  // garbage on the line: the client's receiver drops it
    const auto b = encode(p.type, p.data);
    [[maybe_unused]] auto k = ::write(master_, b.data(), b.size());
  }
  void run() {
    PacketReceiver rx;
    bool open = false;
    auto nextSip = std::chrono::steady_clock::now();
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) > 0 && (p.revents & POLLIN)) {
        std::uint8_t b[256];
        const ssize_t k = ::read(master_, b, sizeof b);
        if (k > 0) {
          std::vector<Packet> pk;
          rx.feed(b, static_cast<std::size_t>(k), pk);
          for (const auto& q : pk) {
            {
              std::lock_guard lk(m_);
              (robotBaud_ == 9600 ? heard9600_ : heardOther_)++;
            }
            if (!open && q.type <= SYNC2) {
              if (q.type == SYNC2)
                send(makeSync2Reply({"pty-robot", "Pioneer", "p3dx-sh"}));
              else if (q.type == OPEN && lastSync_ == SYNC2)
                open = true;
              else
                send(Packet{q.type, {}});
              lastSync_ = q.type;
              continue;
            }
            if (q.type == HOSTBAUD) {
              std::lock_guard lk(m_);
              hostBaud_.push_back(decodeIntArg(q).value_or(-1));
              if (honours_) robotBaud_ = baudOfHostBaudCode(decodeIntArg(q).value_or(0));
            } else if (q.type == CLOSE) {
              open = false;
              robotBaud_ = 9600;  // ARCOS returns to 9600 when the client leaves
            }
          }
        }
      }
      if (open && std::chrono::steady_clock::now() >= nextSip) {
        nextSip += 100ms;
        send(sip());
      }
    }
  }
  int master_ = -1, slaveKeep_ = -1;
  std::string name_;
  const bool honours_;
  std::atomic<bool> stop_{false};
  std::atomic<int> robotBaud_{9600};
  int lastSync_ = -1;
  std::mutex m_;
  std::vector<int> hostBaud_;
  int heard9600_ = 0, heardOther_ = 0;
  std::thread thread_;
};

}  // namespace

TEST(ArcosSerial, hostBaudOverPty_switchesPortAndRobotTo38400) {
  FakeSerialRobot robot(true);
  ASSERT_FALSE(robot.name().empty());
  std::string err;
  auto link = makeRobotLink("serial:" + robot.name() + "?baud=38400", Protocol::Arcos, {}, {}, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  EXPECT_EQ(robot.hostBaudCodes(), (std::vector<int>{2}));
  EXPECT_EQ(robot.robotBaud(), 38400);
  EXPECT_EQ(link->status().serialBaud, 38400);
  EXPECT_EQ(link->status().robotName, "pty-robot");
  // The client goes on talking at the new speed: keep-alives are heard there.
  const int before = robot.packetsHeardAt(38400);
  std::this_thread::sleep_for(600ms);
  EXPECT_GT(robot.packetsHeardAt(38400), before);
  EXPECT_EQ(link->status().state, LinkState::Connected);
  link->disconnect();
}

TEST(ArcosSerial, hostBaudOverPty_robotIgnoresIt_clientRevertsTo9600) {
  FakeSerialRobot robot(false);  // old firmware: stays at 9600
  std::string err;
  auto link = makeRobotLink("serial:" + robot.name() + "?baud=57600", Protocol::Arcos, {}, {}, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;  // within the 5 s connect timeout, after ~0.9 s at 57600
  const auto st = link->status();
  EXPECT_EQ(robot.hostBaudCodes(), (std::vector<int>{3}));
  EXPECT_EQ(st.serialBaud, 9600);
  EXPECT_EQ(st.state, LinkState::Connected);
  EXPECT_NE(st.detail.find("speed-up"), std::string::npos) << st.detail;
  EXPECT_EQ(robot.robotBaud(), 9600);
  EXPECT_TRUE(waitFor([&] { return link->latestOdometry().has_value(); }, 1.0));
  link->disconnect();
}
