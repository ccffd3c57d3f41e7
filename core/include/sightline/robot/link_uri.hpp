#pragma once
// Link URIs: serial:/dev/ttyUSB0?baud=38400, tcp://127.0.0.1:8101,
// udp://127.0.0.1:9000?bind=9001, ws://127.0.0.1:9090[/path].
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "sightline/robot/transport.hpp"

namespace sightline::robot {

enum class LinkScheme { Serial, Tcp, Udp, WebSocket };

struct LinkUri {
  LinkScheme scheme = LinkScheme::Tcp;
  std::string device;        // serial: device path or name
  int baud = 0;              // serial: 0 = protocol default
  std::string host;          // tcp/udp/ws
  std::uint16_t port = 0;
  std::uint16_t bindPort = 0;  // udp: local port, 0 = any free port
  std::string path = "/";    // ws: request path
  std::string text;          // the URI as given
};

// Parses `text`; on failure returns nullopt and `error` says what is wrong.
std::optional<LinkUri> parseLinkUri(const std::string& text, std::string& error);

// A transport for the URI; `defaultBaud` is used when a serial URI has none.
std::unique_ptr<Transport> makeTransport(const LinkUri& uri, int defaultBaud = 9600);

}  // namespace sightline::robot
