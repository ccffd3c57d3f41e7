// Serial link faults (issue 12): the line protocol (ros_arduino_bridge) and
// ARCOS over a pseudo-terminal with a fake robot on the master side (a board;
// the simulator's ARCOS server session), through both serial back-ends of
// SerialTransport:
//  - termios: the port is a symlink in a temporary folder to the pty slave;
//  - libserialport: libserialport 0.1.1 only opens "/dev/<name>" when
//    /sys/class/tty/<name> exists, and its sp_open reads the modem lines
//    (TIOCMGET), which a pty does not have. So the test runs in a private
//    mount namespace (root only; skipped otherwise) with the pty slave bound
//    over an existing /dev/ttyS* node, and answers the modem-line ioctls for
//    ptys itself (below). Everything else (open, 8N1 set-up, blocking reads and
//    writes, their errors) is libserialport's own code.
// Faults: the cable pulled (pty closed, the node gone) and plugged back (a new
// pty at the same name); the robot going mute while still listening. What the
// robot was told is decoded as in the TCP proxy tests (../fault_proxy.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <termios.h>
#include <unistd.h>

#include "../fault_proxy.hpp"
#include "sightline/common/types.hpp"
#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/serial_transport.hpp"
#include "sightline/robot/stream_link.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/sim_robot.hpp"

namespace {
std::atomic<bool> gFakeModemLines{false};
bool isModemLineRequest(unsigned long r) { return r == TIOCMGET || r == TIOCMSET || r == TIOCMBIS || r == TIOCMBIC; }
}  // namespace

// Interposes libc's ioctl for this test program only (libserialport's calls
// resolve to the executable's definition first). A pty has no modem lines:
// while gFakeModemLines is set, those requests on a terminal succeed (DTR, RTS,
// CTS, DSR up) instead of failing with ENOTTY. Every other call is passed on.
extern "C" int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  using Fn = int (*)(int, unsigned long, ...);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "ioctl"));
  const int r = real(fd, request, arg);
  if (r < 0 && errno == ENOTTY && gFakeModemLines && isModemLineRequest(request)) {
    if (request == TIOCMGET) *static_cast<int*>(arg) = TIOCM_DTR | TIOCM_RTS | TIOCM_CTS | TIOCM_DSR;
    return 0;
  }
  return r;
}

using namespace sightline;
using namespace sightline::robot;
using namespace std::chrono_literals;
using sightline::test::secondsUntil;

namespace {
double nowS() { return monotonicSeconds(); }

// A protocol's robot side behind the pty: it hears the link's bytes, notes
// what it is told (motion events, test::MotionEvent) and answers; tick() is
// what it sends unasked.
class RobotEnd {
 public:
  virtual ~RobotEnd() = default;
  virtual void onBytes(const std::uint8_t* p, std::size_t n, double now_s, std::vector<test::MotionEvent>& heard,
                       std::string& reply) = 0;
  virtual void tick(double /*now_s*/, std::string& /*out*/) {}
};

// A ros_arduino_bridge board: every "m" is a motion command (the board keeps
// a non-zero one for 2 s; nothing else feeds that), "e" reports encoders.
class LineBoardEnd : public RobotEnd {
 public:
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s, std::vector<test::MotionEvent>& heard,
               std::string& reply) override {
    buf_.append(reinterpret_cast<const char*>(p), n);
    std::size_t cr;
    while ((cr = buf_.find('\r')) != std::string::npos) {
      const std::string cmd = buf_.substr(0, cr);
      buf_.erase(0, cr + 1);
      if (cmd.rfind("m ", 0) == 0) heard.push_back({now_s, true, cmd == "m 0 0", false});
      std::string r = cmd == "b" ? "57600" : "OK";
      if (cmd == "e") {
        enc_ += 10;
        r = std::to_string(enc_) + " " + std::to_string(enc_);
      }
      reply += r + "\r\n";
    }
  }

 private:
  std::string buf_;
  long enc_ = 0;
};

// An ARCOS robot (the simulator's server session: sync, OPEN, SIPs every
// 100 ms). Motion as the proxy tests decode it (test::ArcosMotionState): any
// valid packet keeps a non-zero command alive (PULSE feeds the watchdog).
class ArcosRobotEnd : public RobotEnd {
 public:
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s, std::vector<test::MotionEvent>& heard,
               std::string& reply) override {
    std::vector<arcos::Packet> pk;
    rx_.feed(p, n, pk);
    for (const auto& k : pk) {
      if (k.type == arcos::OPEN || k.type == arcos::CLOSE) motion_ = {};  // a connection starts and ends at rest
      heard.push_back(motion_.apply(k, now_s));
    }
    session_.onBytes(p, n, now_s);
    take(reply);
  }
  void tick(double now_s, std::string& out) override {
    if (session_.open() && now_s >= nextSip_) {
      nextSip_ = now_s + sim::ArcosServerConfig{}.sipPeriod_s;
      const auto sip = session_.makeSip(Odometry{}, sim::BumpState{});
      out.append(sip.begin(), sip.end());
    }
    take(out);
  }

 private:
  void take(std::string& out) {
    const auto b = session_.takeOutgoing();
    out.append(b.begin(), b.end());
  }
  sim::ArcosServerSession session_{sim::ArcosServerConfig{}};
  arcos::PacketReceiver rx_;
  test::ArcosMotionState motion_;
  double nextSip_ = 0;
};

// A robot on the master side of a fresh pty (the cable). Records what the
// robot end hears; mute() stops its replies (it still listens). The robot
// end outlives the cable when handed over (release()): an ARCOS robot stays
// open while unplugged, a board resets when its port opens.
class Board {
 public:
  explicit Board(std::shared_ptr<RobotEnd> end) : end_(std::move(end)) {
    char n[128];
    if (::openpty(&master_, &slave_, n, nullptr, nullptr) == 0) slaveName_ = n;
    // A serial line, not a terminal: no echo, no line editing, no XON/XOFF in
    // what the robot sends before the link has opened (and set) the port.
    termios t{};
    ::tcgetattr(slave_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave_, TCSANOW, &t);
    thread_ = std::thread([this] { run(); });
  }
  ~Board() {  // the cable pulled: both ends of the pty go away
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  const std::string& slaveName() const { return slaveName_; }
  const std::shared_ptr<RobotEnd>& robot() const { return end_; }
  void mute(bool m) { mute_ = m; }
  std::vector<test::MotionEvent> heard() {
    std::lock_guard lk(m_);
    return heard_;
  }

 private:
  void run() {
    while (!stop_) {
      std::string out;
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) > 0) {
        std::uint8_t b[256];
        const ssize_t k = ::read(master_, b, sizeof b);
        if (k > 0) {
          std::lock_guard lk(m_);
          end_->onBytes(b, static_cast<std::size_t>(k), nowS(), heard_, out);
        }
      }
      {
        std::lock_guard lk(m_);
        end_->tick(nowS(), out);
      }
      if (!mute_ && !out.empty() && ::write(master_, out.data(), out.size()) < 0) break;
    }
  }
  std::shared_ptr<RobotEnd> end_;
  int master_ = -1, slave_ = -1;  // the slave is kept open too: no hang-up between the link's opens
  std::string slaveName_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, mute_{false};
  std::mutex m_;
  std::vector<test::MotionEvent> heard_;
};

// The last time from t0_s on that the robot was told something that keeps it
// moving: a non-zero motion command, and (ARCOS) any packet that keeps it
// alive while it moves, until a zero one. t0_s if nothing did.
double stoppedAt(const std::vector<test::MotionEvent>& ev, double t0_s) {
  bool moving = true;
  double stop = t0_s;
  for (const auto& e : ev) {
    if (e.t_s < t0_s) continue;
    const bool was = moving;
    if (e.motion) moving = !e.zero;
    if ((moving && (e.motion || e.keepsAlive)) || (was && !moving)) stop = e.t_s;
  }
  return stop;
}
// The first motion command from t0_s on (a non-zero one if `nonZero`); -1 if none.
double firstMotion(const std::vector<test::MotionEvent>& ev, double t0_s, bool nonZero) {
  for (const auto& e : ev)
    if (e.t_s >= t0_s && e.motion && (!nonZero || !e.zero)) return e.t_s;
  return -1;
}

// Where the link opens the port, and how a board is put behind that name.
class Port {
 public:
  virtual ~Port() = default;
  virtual std::string path() const = 0;
  virtual bool plug(const Board& b, std::string& error) = 0;  // the board behind path()
  virtual void unplug() = 0;                                   // the node gone
};

class SymlinkPort : public Port {
 public:
  SymlinkPort() {
    dir_ = std::filesystem::temp_directory_path() / ("sightline-serial-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  ~SymlinkPort() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string path() const override { return (dir_ / "ttyROBOT").string(); }
  bool plug(const Board& b, std::string& error) override {
    std::error_code ec;
    std::filesystem::create_symlink(b.slaveName(), path(), ec);
    if (ec) error = ec.message();
    return !ec;
  }
  void unplug() override {
    std::error_code ec;
    std::filesystem::remove(path(), ec);
  }

 private:
  std::filesystem::path dir_;
};

// A /dev/ttyS* node with a sysfs entry, in a private mount namespace; the pty
// slave is bound over it.
class BoundDevPort : public Port {
 public:
  static std::unique_ptr<BoundDevPort> make(std::string& why) {
    if (::geteuid() != 0) {
      why = "needs root (a private mount namespace)";
      return nullptr;
    }
    std::string node;
    for (int i = 0; i < 32 && node.empty(); ++i) {
      const std::string n = "ttyS" + std::to_string(i);
      if (std::filesystem::exists("/dev/" + n) && std::filesystem::exists("/sys/class/tty/" + n)) node = "/dev/" + n;
    }
    if (node.empty()) {
      why = "no /dev/ttyS* node with a /sys/class/tty entry to bind the pty over";
      return nullptr;
    }
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
      why = std::string("no private mount namespace: ") + std::strerror(errno);
      return nullptr;
    }
    return std::unique_ptr<BoundDevPort>(new BoundDevPort(node));
  }
  ~BoundDevPort() override {
    while (mounts_-- > 0) ::umount2(node_.c_str(), MNT_DETACH);
  }
  std::string path() const override { return node_; }
  bool plug(const Board& b, std::string& error) override { return bind(b.slaveName(), error); }
  // The node stays (a mount point cannot vanish) but is no port any more:
  // opening it fails, as opening a pulled adapter's name does.
  void unplug() override {
    std::string error;
    bind("/dev/null", error);
  }

 private:
  explicit BoundDevPort(std::string node) : node_(std::move(node)) {}
  bool bind(const std::string& what, std::string& error) {
    if (mounts_ > 0 && ::umount2(node_.c_str(), MNT_DETACH) == 0) --mounts_;
    if (::mount(what.c_str(), node_.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      error = "bind mount of " + what + ": " + std::strerror(errno);
      return false;
    }
    ++mounts_;
    return true;
  }
  std::string node_;
  int mounts_ = 0;
};

std::unique_ptr<Port> makePort(const std::string& backend, std::string& why) {
  if (backend == "termios") return std::make_unique<SymlinkPort>();
  gFakeModemLines = true;
  return BoundDevPort::make(why);
}

// A protocol on the serial line: its robot end and the link the robot app opens.
struct RobotKind {
  const char* protocol;
  int baud;
  double reportPeriod_s;      // the robot's last report came at most this long before it fell silent
  bool survivesUnplug;        // the robot keeps its state while the cable is out (ARCOS), or resets (a board)
  std::shared_ptr<RobotEnd> (*makeEnd)();
  std::unique_ptr<StreamRobotLink> (*makeLink)(const std::string& path, std::string& error);
};

const RobotKind kLine{"line", 57600, LineConfig{}.pollPeriod_s, false,
                      [] { return std::shared_ptr<RobotEnd>(std::make_shared<LineBoardEnd>()); },
                      [](const std::string& path, std::string&) {
                        return std::make_unique<StreamRobotLink>(std::make_unique<SerialTransport>(path, 57600),
                                                                 std::make_unique<LineProtocolSession>(LineConfig{}),
                                                                 LinkOptions{});
                      }};
// ARCOS over serial as the app opens it: makeRobotLink at 9600 (no HOSTBAUD speed-up).
const RobotKind kArcos{"arcos", 9600, sim::ArcosServerConfig{}.sipPeriod_s, true,
                       [] { return std::shared_ptr<RobotEnd>(std::make_shared<ArcosRobotEnd>()); },
                       [](const std::string& path, std::string& error) {
                         return makeRobotLink("serial:" + path, Protocol::Arcos, {}, LinkOptions{}, error);
                       }};

// The held stick of the robot app: 0.1 m/s every 50 ms until stopped.
class Stick {
 public:
  explicit Stick(StreamRobotLink& link)
      : thread_([this, &link] {
          while (driving_) {
            link.sendVelocity({0.1, 0});
            std::this_thread::sleep_for(50ms);
          }
        }) {}
  ~Stick() { release(); }
  void release() {
    driving_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::atomic<bool> driving_{true};
  std::thread thread_;
};

// The cable pulled while driving, plugged back 1 s later.
void unplugAndReplug(const std::string& backend, const RobotKind& kind) {
  std::string why;
  auto port = makePort(backend, why);
  if (!port) GTEST_SKIP() << why;
  auto board = std::make_unique<Board>(kind.makeEnd());
  std::string err;
  ASSERT_TRUE(port->plug(*board, err)) << err;
  auto link = kind.makeLink(port->path(), err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  EXPECT_EQ(link->status().link, "serial:" + port->path() + "?baud=" + std::to_string(kind.baud));
  Stick stick(*link);
  ASSERT_GT(secondsUntil([&] { return firstMotion(board->heard(), 0, true) > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link->status().connectEpoch;

  const auto robot = board->robot();
  board.reset();  // unplugged: the pty is gone (the robot hears nothing more)
  port->unplug();
  const double lost_s = secondsUntil([&] { return link->status().state == LinkState::Lost; }, 3.0);
  std::this_thread::sleep_for(1s);
  board = std::make_unique<Board>(kind.survivesUnplug ? robot : kind.makeEnd());
  ASSERT_TRUE(port->plug(*board, err)) << err;
  const double replugged = nowS();
  const double back_s = secondsUntil(
      [&] {
        const auto st = link->status();
        return st.state == LinkState::Connected && st.connectEpoch > epoch0 && firstMotion(board->heard(), 0, true) > 0;
      },
      6.0);
  const auto st = link->status();
  stick.release();
  // Nothing was replayed: the first motion command on the new cable came after the replug.
  const double first = firstMotion(board->heard(), 0, false);
  link->disconnect();
  std::printf("serial %-5s %-13s unplugged: link Lost after %.3f s; replugged: driven again after %.3f s (%s)\n",
              kind.protocol, backend.c_str(), lost_s, back_s, st.error.c_str());
  EXPECT_GE(lost_s, 0.0) << "the link never noticed the unplug";
  // The hang-up itself, not the lost timeout (libserialport's read used to
  // spin on it unnoticed: 0.57 s, the lost timeout).
  EXPECT_LE(lost_s, 0.25);
  EXPECT_GE(back_s, 0.0) << "never reconnected: " << st.error;
  EXPECT_LE(back_s, 2.0);
  ASSERT_GE(first, 0.0);
  EXPECT_GE(first, replugged);
}

// The robot stops answering but still listens: the link must stop it.
void muteRobot(const std::string& backend, const RobotKind& kind) {
  std::string why;
  auto port = makePort(backend, why);
  if (!port) GTEST_SKIP() << why;
  Board board(kind.makeEnd());
  std::string err;
  ASSERT_TRUE(port->plug(board, err)) << err;
  auto link = kind.makeLink(port->path(), err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  Stick stick(*link);
  ASSERT_GT(secondsUntil([&] { return firstMotion(board.heard(), 0, true) > 0; }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link->status().connectEpoch;
  const double t0 = nowS();
  board.mute(true);
  std::this_thread::sleep_for(1500ms);
  const auto heard = board.heard();
  const double stop_s = stoppedAt(heard, t0) - t0;
  const bool toldZero = [&] {
    for (const auto& e : heard)
      if (e.t_s >= t0 && e.motion && e.zero) return true;
    return false;
  }();
  board.mute(false);
  const double back_s = secondsUntil(
      [&] {
        const auto s = link->status();
        return s.state == LinkState::Connected && s.connectEpoch > epoch0;
      },
      6.0);
  stick.release();
  link->disconnect();
  std::printf("serial %-5s %-13s robot mute: told to stop %.3f s after it fell silent; reconnected %.3f s after it "
              "answered again\n",
              kind.protocol, backend.c_str(), stop_s, back_s);
  EXPECT_TRUE(toldZero) << "no stop reached the robot";
  // The last report came at most one report period before the mute, plus a link tick.
  EXPECT_LE(stop_s, LinkOptions{}.holdTimeout_s + kind.reportPeriod_s + 2 * LinkOptions{}.tick_s);
  EXPECT_GE(back_s, 0.0);
  EXPECT_LE(back_s, 2.0);
}
}  // namespace

// The line protocol (ros_arduino_bridge board).
class SerialFaults : public ::testing::TestWithParam<std::string> {};

TEST_P(SerialFaults, unplugWhileDriving_linkLost_replugReconnectsWithin2s) { unplugAndReplug(GetParam(), kLine); }

TEST_P(SerialFaults, muteBoard_isToldToStopWithinTheLostTimeout_andReconnects) { muteRobot(GetParam(), kLine); }

INSTANTIATE_TEST_SUITE_P(Backends, SerialFaults, ::testing::Values("termios", "libserialport"),
                         [](const auto& info) { return info.param; });

// ARCOS (a Pioneer's serial port). Unplugged, the robot stays open: the link
// finds it streaming SIPs on the new cable and closes it before syncing.
class ArcosSerialFaults : public ::testing::TestWithParam<std::string> {};

TEST_P(ArcosSerialFaults, unplugWhileDriving_linkLost_replugReconnectsWithin2s) {
  unplugAndReplug(GetParam(), kArcos);
}

TEST_P(ArcosSerialFaults, muteRobot_isToldToStopWithinTheLostTimeout_andReconnects) {
  muteRobot(GetParam(), kArcos);
}

INSTANTIATE_TEST_SUITE_P(Backends, ArcosSerialFaults, ::testing::Values("termios", "libserialport"),
                         [](const auto& info) { return info.param; });

// The test really goes through libserialport when it says so.
TEST(SerialFaultsSetup, boundDevPort_opensThroughLibserialport) {
  std::string why;
  auto port = makePort("libserialport", why);
  if (!port) GTEST_SKIP() << why;
  Board board(kLine.makeEnd());
  std::string err;
  ASSERT_TRUE(port->plug(board, err)) << err;
  SerialTransport t(port->path(), 57600);
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_EQ(t.backendName(), "libserialport");
  t.close();
  SymlinkPort sym;
  ASSERT_TRUE(sym.plug(board, err)) << err;
  SerialTransport u(sym.path(), 57600);
  ASSERT_TRUE(u.open(err)) << err;
  EXPECT_EQ(u.backendName(), "termios");
}
