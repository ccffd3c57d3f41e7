#pragma once
// Transports move bytes and know nothing of robots (CONVENTIONS.md "Transport
// apart from protocol"). Serial, TCP, UDP and WebSocket share this interface.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sightline::robot {

using Bytes = std::vector<std::uint8_t>;

enum class TransportState { Closed, Open, Failed };
const char* toString(TransportState s);

class Transport {
 public:
  // Called on the transport's own I/O thread. Message-framed transports (UDP,
  // WebSocket) deliver one datagram / message per call.
  using ReceiveFn = std::function<void(const std::uint8_t* data, std::size_t n)>;
  // Called on the I/O thread when the connection drops (peer closed, device
  // unplugged, I/O error); never called from inside close().
  using StateFn = std::function<void(TransportState state, const std::string& error)>;

  virtual ~Transport() = default;
  // Set both before open().
  void onReceive(ReceiveFn f) { receive_ = std::move(f); }
  void onStateChange(StateFn f) { stateChanged_ = std::move(f); }

  // One bounded attempt; on failure `error` names what went wrong. May be
  // called again after a failure or a drop (this is how links reconnect).
  virtual bool open(std::string& error) = 0;
  // Idempotent. After it returns no callback runs any more.
  virtual void close() = 0;
  // Any thread. Queues or writes the bytes; false if not open. On a
  // message-framed transport one call is one datagram / message.
  virtual bool write(const std::uint8_t* data, std::size_t n) = 0;
  bool write(const Bytes& b) { return write(b.data(), b.size()); }
  virtual TransportState state() const = 0;
  virtual std::string lastError() const = 0;
  virtual std::string describe() const = 0;  // "tcp://127.0.0.1:8101"
  virtual bool messageFramed() const { return false; }
  // Changes the line speed of an open serial port after the bytes already
  // written have left at the old speed. Other transports refuse.
  virtual bool setBaudRate(int /*baud*/, std::string& error) {
    error = "not a serial transport";
    return false;
  }

 protected:
  ReceiveFn receive_;
  StateFn stateChanged_;
};

}  // namespace sightline::robot
