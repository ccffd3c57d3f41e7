#pragma once
// WebSocket client (RFC 6455) for rosbridge: text frames, ping/pong, close.
// Message-framed: one write() is one text message; one receive is one message.
#include <cstdint>
#include <memory>
#include <string>

#include "sightline/robot/transport.hpp"

namespace sightline::robot {

class WebSocketTransport : public Transport {
 public:
  WebSocketTransport(std::string host, std::uint16_t port, std::string path = "/", double connectTimeout_s = 3.0);
  ~WebSocketTransport() override;
  bool open(std::string& error) override;
  void close() override;
  bool write(const std::uint8_t* data, std::size_t n) override;
  using Transport::write;
  TransportState state() const override;
  std::string lastError() const override;
  std::string describe() const override;
  bool messageFramed() const override { return true; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::robot
