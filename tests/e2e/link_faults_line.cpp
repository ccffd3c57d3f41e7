// Link faults on the line protocol over TCP (issue 12): the real
// ros_arduino_bridge client (makeRobotLink "line" on tcp://, default options)
// through the fault-injecting proxy (fault_proxy.hpp) to a board behind a TCP
// serial bridge (ser2net, an ESP-Link), played by the test. The proxy decodes
// what reaches the board as the board would and finds when it was last told
// something that keeps it moving: a non-zero "m" (the board keeps it until
// its own auto-stop, 2 s after the last "m"; "e", "b", "r" do not feed that)
// until an "m 0 0". Same rules and faults as link_faults.cpp (ARCOS over TCP).
//
// Slow reader: driving with a held stick, the link sends "e\r" every poll
// (pollPeriod_s 0.05 s, on the 20 ms tick: every 60 ms, 33 B/s) and repeats
// "m 36 36\r" every keepAlive_s (0.4 s, 20 B/s): ~50 B/s (48 B/s measured,
// printed before each fault). The robot end reads 10 bytes every 100 ms
// (100 B/s), about twice that, as ARCOS's 80 B/s is to its ~45 B/s.
//
// Corruption: the line protocol has no checksum. A corrupted reply that still
// reads as "OK" or two numbers would count as one from the board, and a
// corrupted "m" is obeyed at whatever speed it now says; the test counts those.
// The link notices the replies that do not parse (LineConfig::garbleWindow_s),
// stops the board and sends nothing else until the line is clean (before that:
// it went on driving for the whole fault, 2 corrupted "m"s obeyed).
//
// Bound on the stop for the breaking faults: the last reply came at most one
// poll before the fault; the command is held at zero holdTimeout_s after it,
// plus a link tick: holdTimeout_s + pollPeriod_s + 2 tick_s = 0.39 s.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "fault_proxy.hpp"
#include "sightline/common/types.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/link_factory.hpp"

using namespace sightline;
using namespace sightline::test;
using namespace std::chrono_literals;

namespace {
double nowS() { return monotonicSeconds(); }

// One command as a board's firmware reads it: the bytes up to a CR; the
// letter is the last character of the first word (the firmware overwrites it
// with each character until the first space), the arguments are the next
// words read as atoi reads them (leading sign and digits; none is 0).
struct LineCommand {
  char letter = 0;
  long arg1 = 0, arg2 = 0;
};

class BoardCommandReader {
 public:
  void feed(const std::uint8_t* p, std::size_t n, std::vector<LineCommand>& out) {
    for (std::size_t i = 0; i < n; ++i) {
      const char c = static_cast<char>(p[i]);
      if (c == '\r') {
        if (!cur_.empty()) out.push_back(parse(cur_));
        cur_.clear();
      } else if (cur_.size() < 64) {  // the firmware's buffers are short: the rest of a long line is lost
        cur_.push_back(c);
      }
    }
  }

 private:
  static LineCommand parse(const std::string& s) {
    LineCommand c;
    const std::size_t sp = s.find(' ');
    const std::string first = s.substr(0, sp);
    if (!first.empty()) c.letter = first.back();
    if (sp == std::string::npos) return c;
    const std::string rest = s.substr(sp + 1);
    const std::size_t sp2 = rest.find(' ');
    c.arg1 = std::atol(rest.substr(0, sp2).c_str());
    if (sp2 != std::string::npos) c.arg2 = std::atol(rest.substr(sp2 + 1).c_str());
    return c;
  }
  std::string cur_;
};

constexpr double kSpeed_mps = 0.2;  // the held stick

// What reaches the board: the bytes, and the motor commands not sent by the
// link (neither the stick's speed nor a stop: corrupted on the way).
struct BoardTally {
  std::atomic<std::size_t> bytes{0};
  std::atomic<int> wrongSpeeds{0};
};

// What reaches the board, as motion events.
DecoderFactory lineDecoder(std::shared_ptr<BoardTally> tally) {
  return [tally] {
    auto rx = std::make_shared<BoardCommandReader>();
    return [rx, tally](const std::uint8_t* p, std::size_t n, double t, std::vector<MotionEvent>& out) {
      tally->bytes += n;
      std::vector<LineCommand> cmds;
      rx->feed(p, n, cmds);
      const auto [l, r] = robot::line::wheelTicksPerStep({kSpeed_mps, 0}, robot::LineConfig{});
      for (const auto& c : cmds) {
        if (c.letter != 'm') continue;
        const bool zero = c.arg1 == 0 && c.arg2 == 0;
        if (!zero && (c.arg1 != l || c.arg2 != r)) ++tally->wrongSpeeds;
        out.push_back({t, true, zero, true});
      }
    };
  };
}

// A ros_arduino_bridge board behind a TCP serial bridge on 127.0.0.1: one
// client at a time (a new one replaces the old), answers b, e, m, r, u.
class LineBoardServer {
 public:
  LineBoardServer() {
    listen_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (::bind(listen_, reinterpret_cast<sockaddr*>(&a), len) == 0 && ::listen(listen_, 4) == 0 &&
        ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len) == 0)
      port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~LineBoardServer() {
    stop_ = true;
    thread_.join();
    if (client_ >= 0) ::close(client_);
    ::close(listen_);
  }
  std::uint16_t port() const { return port_; }

 private:
  void run() {
    BoardCommandReader rx;
    while (!stop_) {
      pollfd p[2] = {{listen_, POLLIN, 0}, {client_, POLLIN, 0}};
      if (::poll(p, client_ >= 0 ? 2 : 1, 10) <= 0) continue;
      if (p[0].revents & POLLIN) {
        const int c = ::accept(listen_, nullptr, nullptr);
        if (c >= 0) {
          if (client_ >= 0) ::close(client_);
          client_ = c;
          rx = {};
        }
        continue;
      }
      if (client_ < 0 || !(p[1].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      std::uint8_t b[512];
      const ssize_t k = ::read(client_, b, sizeof b);
      if (k <= 0) {
        ::close(client_);
        client_ = -1;
        continue;
      }
      std::vector<LineCommand> cmds;
      rx.feed(b, static_cast<std::size_t>(k), cmds);
      std::string out;
      for (const auto& c : cmds) out += reply(c) + "\r\n";
      if (!out.empty() && ::send(client_, out.data(), out.size(), MSG_NOSIGNAL) < 0) {
        ::close(client_);
        client_ = -1;
      }
    }
  }
  std::string reply(const LineCommand& c) {
    switch (c.letter) {
      case 'b': return "57600";
      case 'e':  // the wheels turn a PID step's worth between polls
        left_ += speedL_;
        right_ += speedR_;
        return std::to_string(left_) + " " + std::to_string(right_);
      case 'm':
        speedL_ = c.arg1;  // ticks per PID step
        speedR_ = c.arg2;
        return "OK";
      case 'r': left_ = right_ = 0; return "OK";
      case 'u': return "OK";
      default: return "Invalid Command";
    }
  }
  int listen_ = -1, client_ = -1;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  long long left_ = 0, right_ = 0;
  long speedL_ = 0, speedR_ = 0;
};

struct Outcome {
  double toZero_s = -1;     // fault start (or stick release) → the board's last command that kept it moving
  double recovered_s = -1;  // fault cleared → link Connected (new epoch for a broken link) and the board driven again
  bool dropped = false;     // the link started over during the fault
  double fromFault_s = -1;  // as toZero_s, from the fault's start (the link may stop it before the release)
  double sendRate_Bps = 0;  // bytes reaching the board per second while driving, before the fault
  int wrongSpeeds = 0;      // motor commands the board obeyed that the link did not send
};

constexpr double kStickRelease_s = 0.6;  // into a degrading fault
constexpr double kFault_s = 1.6;
constexpr double kDriveBefore_s = 1.0;   // long enough to see the keep-alive "m"s in the send rate

// A broken link must have reconnected once the fault is cleared. Not after
// corruption: the line protocol has no checksum, so a link that notices it
// (by replies that make no sense) may stop the robot and keep its connection.
bool mustReconnect(Fault f) { return !degradesOnly(f) && f != Fault::Corrupt; }

FaultSettings lineFaultSettings() {
  FaultSettings s;
  s.slowBytes = 10;  // 100 B/s, see the top of the file
  return s;
}

Outcome runFault(Fault f) {
  std::string err;
  LineBoardServer board;
  auto tally = std::make_shared<BoardTally>();
  FaultProxy proxy(board.port(), lineDecoder(tally), lineFaultSettings());
  auto link = robot::makeRobotLink("tcp://127.0.0.1:" + std::to_string(proxy.port()), robot::Protocol::Line, {},
                                   robot::LinkOptions{}, err);
  EXPECT_TRUE(link) << err;
  if (!link || !link->connect(err)) {
    ADD_FAILURE() << "connect: " << err;
    return {};
  }
  std::atomic<double> stick{kSpeed_mps};
  std::atomic<bool> driving{true};
  std::thread operatorStick([&] {  // the control loop keeps commanding, as a held stick would
    while (driving) {
      link->sendVelocity({stick.load(), 0});
      std::this_thread::sleep_for(50ms);
    }
  });
  Outcome o;
  EXPECT_GT(secondsUntil([&] { return proxy.lastMotionToRobot_s() > 0; }, 2.0), 0) << "never drove";
  const std::size_t bytes0 = tally->bytes;
  const double tb = nowS();
  std::this_thread::sleep_for(std::chrono::duration<double>(kDriveBefore_s));
  o.sendRate_Bps = static_cast<double>(tally->bytes - bytes0) / (nowS() - tb);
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
  o.fromFault_s = proxy.robotStoppedAt_s(t0) - t0;
  o.dropped = link->status().connectEpoch > epoch0 || link->status().state != LinkState::Connected;
  stick = kSpeed_mps;
  const double cleared = nowS();
  proxy.setFault(Fault::None);
  o.recovered_s = secondsUntil(
      [&] {
        const auto st = link->status();
        return st.state == LinkState::Connected && (!mustReconnect(f) || st.connectEpoch > epoch0) &&
               proxy.firstMotionAfter_s(cleared) > 0;
      },
      6.0);
  o.wrongSpeeds = tally->wrongSpeeds;
  driving = false;
  operatorStick.join();
  link->disconnect();
  std::printf("line fault %-15s: robot stopped or silent %.3f s after the %s, driven again %.3f s after it "
              "cleared%s\n    (from the fault's start: %.3f s; %d motor commands corrupted on the way; the link sent "
              "%.0f B/s while driving)\n",
              name(f), o.toZero_s, degradesOnly(f) ? "stick release" : "fault", o.recovered_s,
              o.dropped ? " (the link started over)" : "", o.fromFault_s, o.wrongSpeeds, o.sendRate_Bps);
  return o;
}

}  // namespace

class LineLinkFaults : public ::testing::TestWithParam<Fault> {};

TEST_P(LineLinkFaults, robotStopsInTime_andIsDrivenAgainWithin2s) {
  const Fault f = GetParam();
  const Outcome o = runFault(f);
  const robot::LinkOptions d;
  const robot::LineConfig lc;
  const FaultSettings fs = lineFaultSettings();
  // What each fault may add to the stop, on top of a 0.1 s slack for a loaded machine.
  // Breaking faults: held at zero by the hold timeout.
  double bound = stopBound(f, fs, d.holdTimeout_s + lc.pollPeriod_s + 2 * d.tick_s);
  // "m 0 0\r" (6 bytes) behind at most one "m 36 36\r" and one "e\r" not read yet, and the proxy
  // forwards a read only after its pause (one read's worth more): 26 bytes at 100 B/s.
  if (f == Fault::SlowReader) bound = (6.0 + 10.0 + static_cast<double>(fs.slowBytes)) /
                                          static_cast<double>(fs.slowBytes) * fs.slowPeriod_s + 0.1;
  EXPECT_GE(o.recovered_s, 0.0) << name(f) << ": never driven again";
  EXPECT_LE(o.recovered_s, 2.0) << name(f);
  // Bytes late, doubled, lumped or slow, or none at all: the board obeys no speed the link did not send.
  if (f != Fault::Corrupt) {
    EXPECT_EQ(o.wrongSpeeds, 0) << name(f);
  }
  EXPECT_GE(o.toZero_s, 0.0) << name(f);
  // Corruption: garbled replies make the link distrust the board (LineConfig::garbleWindow_s),
  // so it holds zero and stops sending what a corrupted byte could turn into motion.
  EXPECT_LE(o.toZero_s, bound) << name(f);
}

INSTANTIATE_TEST_SUITE_P(Faults, LineLinkFaults,
                         ::testing::Values(Fault::Delay, Fault::Duplicate, Fault::Burst, Fault::SlowReader, Fault::Drop,
                                           Fault::Corrupt, Fault::HalfOpen, Fault::PeerGone),
                         [](const auto& info) { return testName(info.param); });
