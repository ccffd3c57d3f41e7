#pragma once
// Builds a RobotLink from a URI and a protocol name.
#include <memory>
#include <string>

#include "sightline/robot/arcos_client.hpp"
#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/rosbridge.hpp"
#include "sightline/robot/stream_link.hpp"

namespace sightline::robot {

enum class Protocol { Arcos, Line, Rosbridge };
// "arcos" | "line" | "rosbridge"; nullopt otherwise.
std::optional<Protocol> parseProtocol(const std::string& name);
const char* toString(Protocol p);

struct ProtocolConfig {
  ArcosClientConfig arcos;
  LineConfig line;
  RosbridgeConfig rosbridge;
};

// nullptr and `error` set when the URI is malformed or does not fit the
// protocol (rosbridge needs ws://; ARCOS and the line protocol need a byte
// stream: serial or tcp).
std::unique_ptr<StreamRobotLink> makeRobotLink(const std::string& uri, Protocol protocol, const ProtocolConfig& cfg,
                                               const LinkOptions& options, std::string& error);

}  // namespace sightline::robot
