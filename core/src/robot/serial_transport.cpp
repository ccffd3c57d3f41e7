#include "sightline/robot/serial_transport.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <libserialport.h>

namespace sightline::robot {

std::string SerialPortInfo::vidPid() const {
  if (usbVid < 0) return "";
  char b[16];
  std::snprintf(b, sizeof b, "%04x:%04x", usbVid & 0xFFFF, usbPid & 0xFFFF);
  return b;
}

std::vector<SerialPortInfo> listSerialPorts() {
  std::vector<SerialPortInfo> out;
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK || !list) return out;
  for (int i = 0; list[i]; ++i) {
    SerialPortInfo p;
    p.name = sp_get_port_name(list[i]);
    if (const char* d = sp_get_port_description(list[i])) p.description = d;
    if (sp_get_port_transport(list[i]) == SP_TRANSPORT_USB) {
      int vid = 0, pid = 0;
      if (sp_get_port_usb_vid_pid(list[i], &vid, &pid) == SP_OK) p.usbVid = vid, p.usbPid = pid;
    }
    out.push_back(std::move(p));
  }
  sp_free_port_list(list);
  return out;
}

namespace {

class LibSerialPortDevice : public SerialDevice {
 public:
  explicit LibSerialPortDevice(sp_port* p) : p_(p) {}
  ~LibSerialPortDevice() override {
    sp_close(p_);
    sp_free_port(p_);
  }
  // Not sp_blocking_read: on a hung-up port (adapter pulled, pty closed) read()
  // returns 0 at once, and libserialport 0.1.1 takes that for "no data yet" and
  // spins until the timeout, so the hang-up was never reported (issue 12:
  // noticed only by the link's lost timeout, 0.57 s, at 100 % CPU meanwhile).
  // A port that polls readable and then reads nothing is at its end.
  int read(std::uint8_t* buf, std::size_t n, int timeout_ms) override {
    int fd = -1;
    if (sp_get_port_handle(p_, &fd) != SP_OK || fd < 0) return -1;
    pollfd pfd{fd, POLLIN, 0};
    const int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (r == 0) return 0;
    if (pfd.revents & (POLLERR | POLLNVAL)) return -1;
    const auto k = sp_nonblocking_read(p_, buf, n);
    if (k > 0) return static_cast<int>(k);
    return -1;  // an error, or readable with nothing to read: hung up
  }
  int write(const std::uint8_t* buf, std::size_t n, int timeout_ms) override {
    const auto r = sp_blocking_write(p_, buf, n, static_cast<unsigned>(timeout_ms));
    return r < 0 ? -1 : static_cast<int>(r);
  }
  std::string backendName() const override { return "libserialport"; }
  bool setBaud(int baud, std::string& error) override {
    // Drain: what was written leaves at the old speed; flush input: bytes that
    // arrived at the old speed must not pass for an answer at the new one.
    if (sp_drain(p_) != SP_OK || sp_set_baudrate(p_, baud) != SP_OK || sp_flush(p_, SP_BUF_INPUT) != SP_OK) {
      error = "cannot switch to " + std::to_string(baud) + " baud";
      return false;
    }
    return true;
  }

 private:
  sp_port* p_;
};

speed_t toSpeed(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 1000000: return B1000000;
    default: return B0;
  }
}

class TermiosDevice : public SerialDevice {
 public:
  explicit TermiosDevice(int fd) : fd_(fd) {}
  ~TermiosDevice() override { ::close(fd_); }
  int read(std::uint8_t* buf, std::size_t n, int timeout_ms) override {
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0) return errno == EINTR ? 0 : -1;
    if (r == 0) return 0;
    if (pfd.revents & (POLLERR | POLLNVAL)) return -1;
    const ssize_t k = ::read(fd_, buf, n);
    if (k > 0) return static_cast<int>(k);
    if (k < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    return -1;  // EOF or EIO: the other end went away (pty master closed, device unplugged)
  }
  int write(const std::uint8_t* buf, std::size_t n, int timeout_ms) override {
    std::size_t done = 0;
    while (done < n) {
      pollfd pfd{fd_, POLLOUT, 0};
      const int r = ::poll(&pfd, 1, timeout_ms);
      if (r <= 0 || (pfd.revents & (POLLERR | POLLHUP | POLLNVAL))) return done ? static_cast<int>(done) : -1;
      const ssize_t k = ::write(fd_, buf + done, n - done);
      if (k < 0) {
        if (errno == EAGAIN || errno == EINTR) continue;
        return -1;
      }
      done += static_cast<std::size_t>(k);
    }
    return static_cast<int>(done);
  }
  std::string backendName() const override { return "termios"; }
  bool setBaud(int baud, std::string& error) override {
    const speed_t sp = toSpeed(baud);
    termios t{};
    if (sp == B0) {
      error = "unsupported baud rate " + std::to_string(baud);
      return false;
    }
    // TCSADRAIN: the bytes already written (e.g. HOSTBAUD) leave at the old speed;
    // input that arrived at the old speed is discarded.
    if (::tcgetattr(fd_, &t) != 0 || ::cfsetispeed(&t, sp) != 0 || ::cfsetospeed(&t, sp) != 0 ||
        ::tcsetattr(fd_, TCSADRAIN, &t) != 0 || ::tcflush(fd_, TCIFLUSH) != 0) {
      error = "cannot switch to " + std::to_string(baud) + " baud: " + std::strerror(errno);
      return false;
    }
    return true;
  }

 private:
  int fd_;
};

std::unique_ptr<SerialDevice> openTermios(const std::string& device, int baud, std::string& error) {
  const speed_t sp = toSpeed(baud);
  if (sp == B0) {
    error = "unsupported baud rate " + std::to_string(baud);
    return nullptr;
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = "cannot open " + device + ": " + std::strerror(errno);
    return nullptr;
  }
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    error = device + " is not a serial port: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  ::cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  t.c_cflag |= CS8 | CLOCAL | CREAD;  // 8N1, no flow control
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  ::cfsetispeed(&t, sp);
  ::cfsetospeed(&t, sp);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    error = "cannot configure " + device + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  return std::make_unique<TermiosDevice>(fd);
}

}  // namespace

std::unique_ptr<SerialDevice> openSerialDevice(const std::string& device, int baud, std::string& error) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(device.c_str(), &p) == SP_OK) {
    if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
      const char* m = sp_last_error_message();
      error = "cannot open " + device + ": " + (m ? m : "unknown error");
      if (m) sp_free_error_message(const_cast<char*>(m));
      sp_free_port(p);
      return nullptr;
    }
    if (sp_set_baudrate(p, baud) != SP_OK || sp_set_bits(p, 8) != SP_OK || sp_set_parity(p, SP_PARITY_NONE) != SP_OK ||
        sp_set_stopbits(p, 1) != SP_OK || sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) != SP_OK) {
      error = "cannot configure " + device + " for " + std::to_string(baud) + " 8N1";
      sp_close(p);
      sp_free_port(p);
      return nullptr;
    }
    return std::make_unique<LibSerialPortDevice>(p);
  }
  // libserialport only knows ports it can find in sysfs; others (ptys) via termios.
  struct stat st{};
  if (::stat(device.c_str(), &st) != 0) {
    error = "no such serial port: " + device;
    return nullptr;
  }
  return openTermios(device, baud, error);
}

struct SerialTransport::Impl {
  std::string device;
  int baud = 9600;
  SerialDeviceFactory factory;
  std::unique_ptr<SerialDevice> dev;
  std::thread reader;
  std::atomic<bool> stop{false};
  mutable std::mutex m;  // state, error
  std::mutex writeM;     // one writer at a time; also guards `dev` against close
  TransportState st = TransportState::Closed;
  std::string err;
  int currentBaud = 0;  // of the open device (after setBaudRate)
};

SerialTransport::SerialTransport(std::string device, int baud, SerialDeviceFactory factory)
    : impl_(std::make_unique<Impl>()) {
  impl_->device = std::move(device);
  impl_->baud = baud;
  impl_->factory = std::move(factory);
}
SerialTransport::~SerialTransport() { close(); }

bool SerialTransport::open(std::string& error) {
  close();
  auto& d = *impl_;
  error.clear();
  auto dev = d.factory(d.device, d.baud, error);
  if (!dev) {
    if (error.empty()) error = "cannot open " + d.device;
    std::lock_guard lk(d.m);
    d.st = TransportState::Failed;
    d.err = error;
    return false;
  }
  {
    std::lock_guard wl(d.writeM);
    d.dev = std::move(dev);
    d.currentBaud = d.baud;
  }
  {
    std::lock_guard lk(d.m);
    d.st = TransportState::Open;
    d.err.clear();
  }
  d.stop = false;
  d.reader = std::thread([this] {
    auto& d = *impl_;
    std::uint8_t buf[512];
    int idle_ms = 0;
    while (!d.stop) {
      const int n = d.dev->read(buf, sizeof buf, 50);
      std::string why;
      if (n > 0) {
        idle_ms = 0;
        if (receive_) receive_(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0) {
        why = d.device + " disconnected (I/O error)";
      } else if ((idle_ms += 50) >= 500) {
        // A USB adapter pulled out may just go silent: check the node still exists.
        idle_ms = 0;
        struct stat st{};
        if (::stat(d.device.c_str(), &st) != 0) why = d.device + " was unplugged";
      }
      if (why.empty()) continue;
      if (d.stop) break;
      {
        std::lock_guard lk(d.m);
        d.st = TransportState::Closed;
        d.err = why;
      }
      if (stateChanged_) stateChanged_(TransportState::Closed, why);
      break;
    }
  });
  return true;
}

void SerialTransport::close() {
  auto& d = *impl_;
  d.stop = true;
  if (d.reader.joinable()) d.reader.join();
  {
    std::lock_guard wl(d.writeM);
    d.dev.reset();
  }
  std::lock_guard lk(d.m);
  if (d.st == TransportState::Open) d.st = TransportState::Closed;
}

bool SerialTransport::write(const std::uint8_t* data, std::size_t n) {
  auto& d = *impl_;
  std::lock_guard wl(d.writeM);
  {
    std::lock_guard lk(d.m);
    if (d.st != TransportState::Open || !d.dev) return false;
  }
  // 9 bytes at 9600 baud take ~10 ms; bound the wait so a stuck port cannot block callers.
  return d.dev->write(data, n, 200) == static_cast<int>(n);
}

bool SerialTransport::setBaudRate(int baud, std::string& error) {
  auto& d = *impl_;
  std::lock_guard wl(d.writeM);  // no write interleaves with the switch
  if (!d.dev) {
    error = d.device + " is not open";
    return false;
  }
  if (!d.dev->setBaud(baud, error)) return false;
  d.currentBaud = baud;
  return true;
}

int SerialTransport::currentBaud() const {
  std::lock_guard wl(impl_->writeM);
  return impl_->dev ? impl_->currentBaud : 0;
}

TransportState SerialTransport::state() const {
  std::lock_guard lk(impl_->m);
  return impl_->st;
}
std::string SerialTransport::lastError() const {
  std::lock_guard lk(impl_->m);
  return impl_->err;
}
std::string SerialTransport::describe() const {
  return "serial:" + impl_->device + "?baud=" + std::to_string(impl_->baud);
}
std::string SerialTransport::backendName() const {
  std::lock_guard wl(impl_->writeM);
  return impl_->dev ? impl_->dev->backendName() : "";
}

}  // namespace sightline::robot
