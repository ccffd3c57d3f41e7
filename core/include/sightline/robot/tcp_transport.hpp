#pragma once
// TCP client (ARCOS over Wi-Fi, MobileSim, the simulator's server).
#include <cstdint>
#include <memory>
#include <string>

#include "sightline/robot/transport.hpp"

namespace sightline::robot {

class TcpTransport : public Transport {
 public:
  TcpTransport(std::string host, std::uint16_t port, double connectTimeout_s = 3.0);
  ~TcpTransport() override;
  bool open(std::string& error) override;
  void close() override;
  bool write(const std::uint8_t* data, std::size_t n) override;
  using Transport::write;
  TransportState state() const override;
  std::string lastError() const override;
  std::string describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::robot
