#pragma once
// A fault-injecting TCP proxy for the link-fault tests (issue 12): one client
// at a time, forwarded to a robot (or rosbridge) on 127.0.0.1. Each direction
// has a reader thread (drop, corrupt, duplicate, slow reader) and a writer
// thread that delivers what was read when it is due (delay, bursts). What goes
// to the robot is decoded by a protocol-specific decoder into motion events,
// from which the test finds when the robot was last told something that keeps
// it moving.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <asio.hpp>
#include <sys/socket.h>

#include "sightline/common/types.hpp"
#include "sightline/robot/arcos_codec.hpp"

namespace sightline::test {

enum class Fault { None, Delay, Duplicate, Burst, SlowReader, Drop, Corrupt, HalfOpen, PeerGone };

inline const char* name(Fault f) {
  switch (f) {
    case Fault::None: return "none";
    case Fault::Delay: return "delay 300 ms";
    case Fault::Duplicate: return "duplicate";
    case Fault::Burst: return "bursts";
    case Fault::SlowReader: return "slow reader";
    case Fault::Drop: return "drop all bytes";
    case Fault::Corrupt: return "corrupt bytes";
    case Fault::HalfOpen: return "half-open";
    case Fault::PeerGone: return "peer gone";
  }
  return "?";
}

// A test-name suffix (gtest: letters and digits only), shared by the TCP proxy suites.
inline std::string testName(Fault f) {
  switch (f) {
    case Fault::Delay: return "delay300ms";
    case Fault::Duplicate: return "duplicate";
    case Fault::Burst: return "bursts";
    case Fault::SlowReader: return "slowReader";
    case Fault::Drop: return "drop";
    case Fault::Corrupt: return "corrupt";
    case Fault::HalfOpen: return "halfOpen";
    case Fault::PeerGone: return "peerGone";
    default: return "other";
  }
}

// The link still works under these (late, doubled, lumped or slow bytes); the
// others break it.
inline bool degradesOnly(Fault f) {
  return f == Fault::Delay || f == Fault::Duplicate || f == Fault::Burst || f == Fault::SlowReader;
}

struct FaultSettings {
  double delay_s = 0.3;         // Delay: each way
  double burstHold_s = 0.3;     // Burst: bytes held this long, then released at once
  std::size_t slowBytes = 8;    // SlowReader: the robot reads this many bytes ...
  double slowPeriod_s = 0.1;    // ... every this often (80 B/s)
  unsigned corruptOneIn = 8;    // Corrupt: about one byte in this many has a bit flipped
};

// How long after a fault's start (after the stick's release for the faults
// the link survives) the robot may still be moving: late or lumped bytes hold
// a stop back by the fault's own hold-up, doubled bytes not at all (0.1 s of
// slack each for a loaded machine); `breaking` is what the faults that break
// the link may take (the link's hold timeout and its peer's period). Suites
// add their own cases (a slow reader's backlog, a lost stop sent again).
inline double stopBound(Fault f, const FaultSettings& fs, double breaking) {
  switch (f) {
    case Fault::Delay: return fs.delay_s + 0.1;
    case Fault::Burst: return fs.burstHold_s + 0.1;
    case Fault::Duplicate: return 0.1;
    default: return breaking;
  }
}

struct MotionEvent {
  double t_s = 0;
  bool motion = false;     // a motion command (velocity, stop)
  bool zero = false;       // ... that stops the robot
  bool keepsAlive = true;  // a non-motion packet that keeps the last command alive (ARCOS PULSE)
};
// An ARCOS robot's commanded velocity, packet by packet: VEL sets the speed,
// RVEL the turn rate, VEL2 both, STOP / ESTOP zero both. Each motion packet
// gives an event that stops the robot when both are zero afterwards; any
// other valid packet (PULSE included) feeds its watchdog and keeps it going.
struct ArcosMotionState {
  long v = 0, w = 0;
  MotionEvent apply(const robot::arcos::Packet& k, double t) {
    using namespace robot::arcos;
    MotionEvent e{t, false, false, true};
    if (k.type == VEL || k.type == RVEL || k.type == VEL2 || k.type == STOP || k.type == ESTOP) {
      e.motion = true;
      if (k.type == VEL) v = decodeIntArg(k).value_or(v);
      if (k.type == RVEL) w = decodeIntArg(k).value_or(w);
      if (k.type == VEL2) {
        const auto lr = decodeVel2Arg(k);
        v = lr ? lr->first + lr->second : 0;
        w = lr ? lr->first - lr->second : 0;
      }
      if (k.type == STOP || k.type == ESTOP) v = w = 0;
      e.zero = v == 0 && w == 0;
    }
    return e;
  }
};

// Feeds bytes going to the robot; appends the commands decoded from them.
using MotionDecoder = std::function<void(const std::uint8_t*, std::size_t, double t_s, std::vector<MotionEvent>&)>;
using DecoderFactory = std::function<MotionDecoder()>;  // a fresh decoder per connection

class FaultProxy {
  using tcp = asio::ip::tcp;
  struct Chunk {
    double due_s;
    std::vector<std::uint8_t> bytes;
  };
  struct Pipe {
    std::mutex m;
    std::condition_variable cv;
    std::deque<Chunk> q;
    bool closed = false;
  };

 public:
  FaultProxy(std::uint16_t upstream, DecoderFactory decoders, FaultSettings settings = {})
      : upstream_(upstream), decoders_(std::move(decoders)), set_(settings) {
    acc_.open(tcp::v4());
    acc_.set_option(tcp::acceptor::reuse_address(true));
    acc_.bind(tcp::endpoint(asio::ip::address_v4::loopback(), 0));
    acc_.listen();
    port_ = acc_.local_endpoint().port();
    acceptThread_ = std::thread([this] { acceptLoop(); });
  }
  ~FaultProxy() {
    stop_ = true;
    ::shutdown(acc_.native_handle(), SHUT_RDWR);  // wakes the blocking accept
    closeConnection();
    if (acceptThread_.joinable()) acceptThread_.join();
    joinPumps();
    std::error_code ec;
    acc_.close(ec);
  }
  std::uint16_t port() const { return port_; }
  void setFault(Fault f) {
    {
      std::lock_guard lk(m_);
      faultStart_ = monotonicSeconds();
    }
    fault_ = f;
    if (f == Fault::PeerGone) closeConnection();
  }
  int connections() {
    std::lock_guard lk(m_);
    return connections_;
  }
  double lastMotionToRobot_s() {
    std::lock_guard lk(m_);
    return lastMotion_;
  }
  // When the robot was last told something that keeps it moving, from `t0_s`
  // on: a zero motion command stops it; otherwise it keeps the last non-zero
  // one for as long as packets that keep it alive arrive, so the stop is the
  // last of them (silence after it). t0_s if nothing kept it moving after t0_s.
  double robotStoppedAt_s(double t0_s) {
    std::lock_guard lk(m_);
    bool moving = true;  // the tests drive before the fault
    double stop = t0_s;
    for (const auto& e : events_) {
      if (e.t_s < t0_s) continue;
      const bool was = moving;
      if (e.motion) moving = !e.zero;
      if ((moving && (e.motion || e.keepsAlive)) || (was && !moving)) stop = e.t_s;  // kept going, or stopped by it
    }
    return stop;
  }
  // The first non-zero motion command delivered to the robot at or after t0_s; -1 if none.
  double firstMotionAfter_s(double t0_s) {
    std::lock_guard lk(m_);
    for (const auto& e : events_)
      if (e.t_s >= t0_s && e.motion && !e.zero) return e.t_s;
    return -1;
  }

 private:
  void acceptLoop() {
    while (!stop_) {
      std::error_code ec;
      tcp::socket client(io_);
      acc_.accept(client, ec);
      if (ec || stop_) return;
      if (fault_ == Fault::PeerGone) {  // the robot is not there: refuse
        client.close(ec);
        continue;
      }
      // A new client replaces the old path: its robot side is closed first (as
      // the robot's TCP keep-alive would eventually do), or the robot, which
      // serves one client, would refuse the new one.
      closeConnection();
      joinPumps();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      auto robot = std::make_shared<tcp::socket>(io_);
      robot->connect(tcp::endpoint(asio::ip::address_v4::loopback(), upstream_), ec);
      if (ec) continue;
      auto c = std::make_shared<tcp::socket>(std::move(client));
      auto up = std::make_shared<Pipe>(), down = std::make_shared<Pipe>();
      {
        std::lock_guard lk(m_);
        client_ = c;
        robot_ = robot;
        decoder_ = decoders_();
        ++connections_;
      }
      threads_.emplace_back([this, c, robot, up] { readSide(*c, *up, true, c, robot); });
      threads_.emplace_back([this, c, robot, up] { writeSide(*robot, *up, true, c, robot); });
      threads_.emplace_back([this, c, robot, down] { readSide(*robot, *down, false, c, robot); });
      threads_.emplace_back([this, c, robot, down] { writeSide(*c, *down, false, c, robot); });
    }
  }
  using Sock = std::shared_ptr<tcp::socket>;
  void shutBoth(const Sock& a, const Sock& b) {
    if (fault_ == Fault::HalfOpen) return;  // half-open: no FIN travels on
    ::shutdown(a->native_handle(), SHUT_RDWR);
    ::shutdown(b->native_handle(), SHUT_RDWR);
  }
  void readSide(tcp::socket& from, Pipe& p, bool toRobot, Sock a, Sock b) {
    std::array<std::uint8_t, 2048> buf{};
    std::mt19937 rng(toRobot ? 1 : 2);
    for (;;) {
      const bool slow = toRobot && fault_ == Fault::SlowReader;
      std::error_code ec;
      const std::size_t n = from.read_some(asio::buffer(buf.data(), slow ? set_.slowBytes : buf.size()), ec);
      if (ec) break;
      if (slow) std::this_thread::sleep_for(std::chrono::duration<double>(set_.slowPeriod_s));
      const Fault f = fault_;
      if (f == Fault::Drop || f == Fault::HalfOpen) continue;  // bytes vanish; sockets stay open
      if (f == Fault::Corrupt)
        for (std::size_t i = 0; i < n; ++i)
          if (rng() % set_.corruptOneIn == 0) buf[i] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      const double now = monotonicSeconds();
      double due = f == Fault::Delay ? now + set_.delay_s : now;
      if (f == Fault::Burst) {  // released at the end of the current hold period
        std::lock_guard lk(m_);
        const double k = std::floor((now - faultStart_) / set_.burstHold_s) + 1;
        due = faultStart_ + k * set_.burstHold_s;
      }
      std::lock_guard lk(p.m);
      const double last = p.q.empty() ? 0 : p.q.back().due_s;
      Chunk c{std::max(due, last), std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(n))};
      if (f == Fault::Duplicate) p.q.push_back(c);
      p.q.push_back(std::move(c));
      p.cv.notify_all();
    }
    {
      std::lock_guard lk(p.m);
      p.closed = true;
      p.cv.notify_all();
    }
    shutBoth(a, b);
  }
  void writeSide(tcp::socket& to, Pipe& p, bool toRobot, Sock a, Sock b) {
    for (;;) {
      Chunk c;
      {
        std::unique_lock lk(p.m);
        p.cv.wait(lk, [&] { return p.closed || !p.q.empty(); });
        if (p.q.empty()) break;  // closed and delivered
        const double wait = p.q.front().due_s - monotonicSeconds();
        if (wait > 0) {
          p.cv.wait_for(lk, std::chrono::duration<double>(std::min(wait, 0.01)));
          continue;
        }
        c = std::move(p.q.front());
        p.q.pop_front();
      }
      if (toRobot) noteMotion(c.bytes.data(), c.bytes.size());
      std::error_code ec;
      asio::write(to, asio::buffer(c.bytes), ec);
      if (ec) break;
    }
    shutBoth(a, b);
  }
  void noteMotion(const std::uint8_t* p, std::size_t n) {
    std::lock_guard lk(m_);
    const std::size_t before = events_.size();
    decoder_(p, n, monotonicSeconds(), events_);
    for (std::size_t i = before; i < events_.size(); ++i)
      if (events_[i].motion && !events_[i].zero) lastMotion_ = events_[i].t_s;
  }
  // Wakes the blocking reads (shutdown is safe while another thread reads;
  // the sockets are closed when the last thread lets go of them).
  void closeConnection() {
    std::lock_guard lk(m_);
    for (auto* s : {&client_, &robot_})
      if (*s) ::shutdown((*s)->native_handle(), SHUT_RDWR);
  }
  void joinPumps() {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
    threads_.clear();
  }

  std::uint16_t upstream_, port_ = 0;
  DecoderFactory decoders_;
  FaultSettings set_;
  asio::io_context io_;
  tcp::acceptor acc_{io_};
  std::thread acceptThread_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_{false};
  std::atomic<Fault> fault_{Fault::None};
  std::mutex m_;
  Sock client_, robot_;
  MotionDecoder decoder_;
  double faultStart_ = 0;
  int connections_ = 0;
  std::vector<MotionEvent> events_;  // every command to the robot
  double lastMotion_ = -1;
};

// Polls `f` every 5 ms; seconds until it held, or -1 after `limit_s`.
template <class F>
double secondsUntil(F f, double limit_s) {
  const double t0 = monotonicSeconds();
  while (monotonicSeconds() - t0 < limit_s) {
    if (f()) return monotonicSeconds() - t0;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return f() ? monotonicSeconds() - t0 : -1;
}

}  // namespace sightline::test
