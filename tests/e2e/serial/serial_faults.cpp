// Serial link faults (issue 12): the line protocol (ros_arduino_bridge) over a
// pseudo-terminal with a fake board on the master side, through both serial
// back-ends of SerialTransport:
//  - termios: the port is a symlink in a temporary folder to the pty slave;
//  - libserialport: libserialport 0.1.1 only opens "/dev/<name>" when
//    /sys/class/tty/<name> exists, and its sp_open reads the modem lines
//    (TIOCMGET), which a pty does not have. So the test runs in a private
//    mount namespace (root only; skipped otherwise) with the pty slave bound
//    over an existing /dev/ttyS* node, and answers the modem-line ioctls for
//    ptys itself (below). Everything else (open, 8N1 set-up, blocking reads and
//    writes, their errors) is libserialport's own code.
// Faults: the cable pulled (pty closed, the node gone) and plugged back (a new
// pty at the same name); the board going mute while still listening.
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
#include <unistd.h>

#include "sightline/common/types.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/serial_transport.hpp"
#include "sightline/robot/stream_link.hpp"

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

namespace {
double nowS() { return monotonicSeconds(); }

// A ros_arduino_bridge board on the master side of a fresh pty. Records the
// motor commands it receives; mute() stops its replies (it still listens).
class Board {
 public:
  Board() {
    char n[128];
    if (::openpty(&master_, &slave_, n, nullptr, nullptr) == 0) slaveName_ = n;
    thread_ = std::thread([this] { run(); });
  }
  ~Board() {  // the cable pulled: both ends of the pty go away
    stop_ = true;
    thread_.join();
    ::close(master_);
    ::close(slave_);
  }
  const std::string& slaveName() const { return slaveName_; }
  void mute(bool m) { mute_ = m; }
  struct Motor {
    double t_s;
    bool zero;
  };
  std::vector<Motor> motors() {
    std::lock_guard lk(m_);
    return motors_;
  }

 private:
  void run() {
    std::string buf;
    long enc = 0;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      char b[256];
      const ssize_t k = ::read(master_, b, sizeof b);
      if (k <= 0) continue;
      buf.append(b, static_cast<std::size_t>(k));
      std::size_t cr;
      while ((cr = buf.find('\r')) != std::string::npos) {
        const std::string cmd = buf.substr(0, cr);
        buf.erase(0, cr + 1);
        if (cmd.rfind("m ", 0) == 0) {
          std::lock_guard lk(m_);
          motors_.push_back({nowS(), cmd == "m 0 0"});
        }
        if (mute_) continue;
        std::string reply = cmd == "b" ? "57600" : "OK";
        if (cmd == "e") {
          enc += 10;
          reply = std::to_string(enc) + " " + std::to_string(enc);
        }
        reply += "\r\n";
        if (::write(master_, reply.data(), reply.size()) < 0) break;
      }
    }
  }
  int master_ = -1, slave_ = -1;  // the slave is kept open too: no hang-up between the link's opens
  std::string slaveName_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, mute_{false};
  std::mutex m_;
  std::vector<Motor> motors_;
};

// The last time from t0_s on that a board was told something that keeps it
// moving: a non-zero "m" (the board keeps it for 2 s) until an "m 0 0".
double stoppedAt(const std::vector<Board::Motor>& ms, double t0_s) {
  bool moving = true;
  double stop = t0_s;
  for (const auto& m : ms) {
    if (m.t_s < t0_s) continue;
    moving = !m.zero;
    stop = m.t_s;
    if (!moving) break;
  }
  return stop;
}

template <class F>
double secondsUntil(F f, double limit_s) {
  const double t0 = nowS();
  while (nowS() - t0 < limit_s) {
    if (f()) return nowS() - t0;
    std::this_thread::sleep_for(5ms);
  }
  return f() ? nowS() - t0 : -1;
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
}  // namespace

class SerialFaults : public ::testing::TestWithParam<std::string> {};

// The cable pulled while driving, plugged back 1 s later.
TEST_P(SerialFaults, unplugWhileDriving_linkLost_replugReconnectsWithin2s) {
  std::string why;
  auto port = makePort(GetParam(), why);
  if (!port) GTEST_SKIP() << why;
  auto board = std::make_unique<Board>();
  std::string err;
  ASSERT_TRUE(port->plug(*board, err)) << err;
  StreamRobotLink link(std::make_unique<SerialTransport>(port->path(), 57600),
                       std::make_unique<LineProtocolSession>(LineConfig{}), LinkOptions{});
  ASSERT_TRUE(link.connect(err)) << err;
  EXPECT_EQ(link.status().link, "serial:" + port->path() + "?baud=57600");
  std::atomic<bool> driving{true};
  std::thread stick([&] {
    while (driving) {
      link.sendVelocity({0.1, 0});
      std::this_thread::sleep_for(50ms);
    }
  });
  ASSERT_GT(secondsUntil([&] { return !board->motors().empty(); }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link.status().connectEpoch;

  board.reset();  // unplugged: the pty is gone (the board hears nothing more)
  port->unplug();
  const double lost_s = secondsUntil([&] { return link.status().state == LinkState::Lost; }, 3.0);
  std::this_thread::sleep_for(1s);
  board = std::make_unique<Board>();
  ASSERT_TRUE(port->plug(*board, err)) << err;
  const double replugged = nowS();
  const double back_s = secondsUntil(
      [&] {
        const auto st = link.status();
        return st.state == LinkState::Connected && st.connectEpoch > epoch0 && !board->motors().empty();
      },
      6.0);
  const auto st = link.status();
  driving = false;
  stick.join();
  // Nothing was replayed: the new board's first motor command came after the replug.
  const auto ms = board->motors();
  link.disconnect();
  std::printf("serial %-13s unplugged: link Lost after %.3f s; replugged: driven again after %.3f s (%s)\n",
              GetParam().c_str(), lost_s, back_s, st.error.c_str());
  EXPECT_GE(lost_s, 0.0) << "the link never noticed the unplug";
  // The hang-up itself, not the lost timeout (libserialport's read used to
  // spin on it unnoticed: 0.57 s, the lost timeout).
  EXPECT_LE(lost_s, 0.25);
  EXPECT_GE(back_s, 0.0) << "never reconnected: " << st.error;
  EXPECT_LE(back_s, 2.0);
  ASSERT_FALSE(ms.empty());
  EXPECT_GE(ms.front().t_s, replugged);
}

// The board stops answering but still listens: the link must stop it.
TEST_P(SerialFaults, muteBoard_isToldToStopWithinTheLostTimeout_andReconnects) {
  std::string why;
  auto port = makePort(GetParam(), why);
  if (!port) GTEST_SKIP() << why;
  Board board;
  std::string err;
  ASSERT_TRUE(port->plug(board, err)) << err;
  StreamRobotLink link(std::make_unique<SerialTransport>(port->path(), 57600),
                       std::make_unique<LineProtocolSession>(LineConfig{}), LinkOptions{});
  ASSERT_TRUE(link.connect(err)) << err;
  std::atomic<bool> driving{true};
  std::thread stick([&] {
    while (driving) {
      link.sendVelocity({0.1, 0});
      std::this_thread::sleep_for(50ms);
    }
  });
  ASSERT_GT(secondsUntil([&] { return !board.motors().empty(); }, 2.0), 0) << "never drove";
  std::this_thread::sleep_for(300ms);
  const auto epoch0 = link.status().connectEpoch;
  const double t0 = nowS();
  board.mute(true);
  std::this_thread::sleep_for(1500ms);
  const double stop_s = stoppedAt(board.motors(), t0) - t0;
  const bool toldZero = [&] {
    for (const auto& m : board.motors())
      if (m.t_s >= t0 && m.zero) return true;
    return false;
  }();
  board.mute(false);
  const double back_s = secondsUntil(
      [&] {
        const auto s = link.status();
        return s.state == LinkState::Connected && s.connectEpoch > epoch0;
      },
      6.0);
  driving = false;
  stick.join();
  link.disconnect();
  std::printf("serial %-13s board mute: told to stop %.3f s after it fell silent; reconnected %.3f s after it "
              "answered again\n",
              GetParam().c_str(), stop_s, back_s);
  EXPECT_TRUE(toldZero) << "no \"m 0 0\" reached the board";
  // The last reply came at most one poll period (50 ms) before the mute, plus a link tick.
  EXPECT_LE(stop_s, LinkOptions{}.holdTimeout_s + 0.05 + 2 * LinkOptions{}.tick_s);
  EXPECT_GE(back_s, 0.0);
  EXPECT_LE(back_s, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, SerialFaults, ::testing::Values("termios", "libserialport"),
                         [](const auto& info) { return info.param; });

// The test really goes through libserialport when it says so.
TEST(SerialFaultsSetup, boundDevPort_opensThroughLibserialport) {
  std::string why;
  auto port = makePort("libserialport", why);
  if (!port) GTEST_SKIP() << why;
  Board board;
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
