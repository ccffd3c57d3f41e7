#pragma once
// Serial port transport, 8N1, no flow control. Hardware ports are opened with
// libserialport; devices libserialport cannot describe (pseudo-terminals,
// socat virtual ports — libserialport 0.1.1 refuses them) fall back to plain
// POSIX termios, so the same transport also runs over a pty pair in tests.
// Unplugging is detected (I/O error, hang-up, or the device node vanishing)
// and reported through the state callback; StreamRobotLink then reopens with
// backoff.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sightline/robot/transport.hpp"

namespace sightline::robot {

struct SerialPortInfo {
  std::string name;         // "/dev/ttyUSB0"
  std::string description;  // "FT232R USB UART"
  int usbVid = -1, usbPid = -1;  // -1 when not a USB device
  std::string vidPid() const;    // "0403:6001" or ""
};
std::vector<SerialPortInfo> listSerialPorts();

// The byte-level device under the transport; a seam tests can replace.
class SerialDevice {
 public:
  virtual ~SerialDevice() = default;
  // > 0 bytes read, 0 timeout, < 0 device gone / I/O error.
  virtual int read(std::uint8_t* buf, std::size_t n, int timeout_ms) = 0;
  // Bytes written, < 0 on error.
  virtual int write(const std::uint8_t* buf, std::size_t n, int timeout_ms) = 0;
  virtual std::string backendName() const = 0;  // "libserialport" / "termios"
  // Waits until written bytes have left, then switches the speed.
  virtual bool setBaud(int /*baud*/, std::string& error) {
    error = "this serial device cannot change its speed";
    return false;
  }
};
using SerialDeviceFactory =
    std::function<std::unique_ptr<SerialDevice>(const std::string& device, int baud, std::string& error)>;
// The default factory: libserialport, falling back to termios.
std::unique_ptr<SerialDevice> openSerialDevice(const std::string& device, int baud, std::string& error);

class SerialTransport : public Transport {
 public:
  SerialTransport(std::string device, int baud, SerialDeviceFactory factory = openSerialDevice);
  ~SerialTransport() override;
  bool open(std::string& error) override;
  void close() override;
  bool write(const std::uint8_t* data, std::size_t n) override;
  using Transport::write;
  TransportState state() const override;
  std::string lastError() const override;
  std::string describe() const override;
  bool setBaudRate(int baud, std::string& error) override;  // the open port only; a reopen uses `baud` again
  int currentBaud() const;
  std::string backendName() const;  // of the open device

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::robot
