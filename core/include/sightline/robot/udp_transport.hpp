#pragma once
// UDP: a local port (0 = any) and a remote host:port. Message-framed: one
// write() is one datagram; datagrams are accepted only from the remote.
#include <cstdint>
#include <memory>
#include <string>

#include "sightline/robot/transport.hpp"

namespace sightline::robot {

class UdpTransport : public Transport {
 public:
  UdpTransport(std::string host, std::uint16_t port, std::uint16_t bindPort = 0);
  ~UdpTransport() override;
  bool open(std::string& error) override;
  void close() override;
  bool write(const std::uint8_t* data, std::size_t n) override;
  using Transport::write;
  TransportState state() const override;
  std::string lastError() const override;
  std::string describe() const override;
  bool messageFramed() const override { return true; }
  std::uint16_t localPort() const;  // after open()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::robot
