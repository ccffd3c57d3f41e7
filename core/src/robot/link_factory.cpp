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
      session = std::make_unique<ArcosClientSession>(cfg.arcos);
      defaultBaud = 9600;  // ARCOS starts at 9600 (PROTOCOLS.md §1)
      break;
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
