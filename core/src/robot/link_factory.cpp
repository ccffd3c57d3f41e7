#include "sightline/robot/link_factory.hpp"

#include "sightline/robot/link_uri.hpp"

namespace sightline::robot {

std::optional<Protocol> parseProtocol(const std::string& name) {
  if (name == "arcos") return Protocol::Arcos;
  if (name == "line") return Protocol::Line;
  if (name == "rosbridge") return Protocol::Rosbridge;
  return std::nullopt;
}

const char* toString(Protocol p) {
  switch (p) {
    case Protocol::Arcos: return "arcos";
    case Protocol::Line: return "line";
    case Protocol::Rosbridge: return "rosbridge";
  }
  return "?";
}

std::unique_ptr<StreamRobotLink> makeRobotLink(const std::string& uriText, Protocol protocol,
                                               const ProtocolConfig& cfg, const LinkOptions& options,
                                               std::string& error) {
  const auto uri = parseLinkUri(uriText, error);
  if (!uri) return nullptr;
  const bool framed = uri->scheme == LinkScheme::Udp || uri->scheme == LinkScheme::WebSocket;
  std::unique_ptr<ProtocolSession> session;
  int defaultBaud = 9600;
  switch (protocol) {
    case Protocol::Arcos:
      if (uri->scheme == LinkScheme::WebSocket) {
        error = "ARCOS runs over serial, tcp or udp, not " + uriText;
        return nullptr;
      }
    {
      ArcosClientConfig ac = cfg.arcos;
      defaultBaud = 9600;  // ARCOS starts at 9600 (PROTOCOLS.md §1)
      if (uri->scheme == LinkScheme::Serial) {
        // The URI's baud is the HOSTBAUD target: open at 9600, then switch.
        if (uri->baud != 0 && !arcos::hostBaudCode(uri->baud)) {
          error = "ARCOS serial speeds are 9600, 19200, 38400, 57600 or 115200, not " + std::to_string(uri->baud) +
                  " (in " + uriText + ")";
          return nullptr;
        }
        ac.initialBaud = 9600;
        ac.hostBaud = uri->baud != 0 ? uri->baud : 0;
        LinkUri opening = *uri;
        opening.baud = 9600;
        return std::make_unique<StreamRobotLink>(makeTransport(opening, 9600),
                                                 std::make_unique<ArcosClientSession>(ac), options);
      }
      session = std::make_unique<ArcosClientSession>(ac);
      break;
    }
    case Protocol::Line:
      if (framed) {
        error = "the line protocol runs over serial or tcp, not " + uriText;
        return nullptr;
      }
      session = std::make_unique<LineProtocolSession>(cfg.line);
      defaultBaud = 57600;
      break;
    case Protocol::Rosbridge:
      if (uri->scheme != LinkScheme::WebSocket) {
        error = "rosbridge needs a ws:// link, not " + uriText;
        return nullptr;
      }
      session = std::make_unique<RosbridgeSession>(cfg.rosbridge);
      break;
  }
  return std::make_unique<StreamRobotLink>(makeTransport(*uri, defaultBaud), std::move(session), options);
}

}  // namespace sightline::robot
