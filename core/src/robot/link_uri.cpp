#include "sightline/robot/link_uri.hpp"

#include <array>
#include <cctype>
#include <charconv>

#include "sightline/robot/serial_transport.hpp"
#include "sightline/robot/tcp_transport.hpp"
#include "sightline/robot/udp_transport.hpp"
#include "sightline/robot/websocket_transport.hpp"

namespace sightline::robot {

const char* toString(TransportState s) {
  switch (s) {
    case TransportState::Closed: return "closed";
    case TransportState::Open: return "open";
    case TransportState::Failed: return "failed";
  }
  return "?";
}

namespace {

std::optional<long> parseNumber(const std::string& s) {
  if (s.empty() || s.size() > 9) return std::nullopt;
  long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

bool parsePort(const std::string& s, const char* what, std::uint16_t& out, std::string& error, bool allowZero) {
  const auto v = parseNumber(s);
  if (!v || *v < (allowZero ? 0 : 1) || *v > 65535) {
    error = std::string(what) + " '" + s + "' is not a number in " + (allowZero ? "0" : "1") + "..65535";
    return false;
  }
  out = static_cast<std::uint16_t>(*v);
  return true;
}

// host:port with optional [v6] brackets.
bool splitHostPort(const std::string& hp, LinkUri& u, bool portOptional, std::string& error) {
  std::string host, port;
  if (!hp.empty() && hp[0] == '[') {
    const auto close = hp.find(']');
    if (close == std::string::npos) {
      error = "unterminated '[' in host";
      return false;
    }
    host = hp.substr(1, close - 1);
    if (close + 1 < hp.size()) {
      if (hp[close + 1] != ':') {
        error = "expected ':' after ']'";
        return false;
      }
      port = hp.substr(close + 2);
    }
  } else {
    const auto colon = hp.rfind(':');
    if (colon == std::string::npos) {
      host = hp;
    } else {
      host = hp.substr(0, colon);
      port = hp.substr(colon + 1);
    }
  }
  if (host.empty()) {
    error = "missing host (expected HOST:PORT)";
    return false;
  }
  for (char c : host)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '_')) {
      error = "invalid character '" + std::string(1, c) + "' in host '" + host + "'";
      return false;
    }
  u.host = host;
  if (port.empty()) {
    if (portOptional) return true;
    error = "missing port (expected HOST:PORT)";
    return false;
  }
  return parsePort(port, "port", u.port, error, false);
}

}  // namespace

std::optional<LinkUri> parseLinkUri(const std::string& text, std::string& error) {
  error.clear();
  LinkUri u;
  u.text = text;
  const auto colon = text.find(':');
  if (text.empty() || colon == std::string::npos) {
    error = "link URI '" + text + "' has no scheme (expected serial:, tcp://, udp:// or ws://)";
    return std::nullopt;
  }
  const std::string scheme = text.substr(0, colon);
  std::string rest = text.substr(colon + 1);
  std::string query;
  if (const auto q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  auto fail = [&](const std::string& why) -> std::optional<LinkUri> {
    error = "link URI '" + text + "': " + why;
    return std::nullopt;
  };
  std::string err;
  if (scheme == "serial") {
    u.scheme = LinkScheme::Serial;
    if (rest.rfind("//", 0) == 0) rest = rest.substr(2);  // serial:///dev/ttyUSB0
    if (rest.empty()) return fail("missing device (e.g. serial:/dev/ttyUSB0?baud=38400)");
    u.device = rest;
  } else if (scheme == "tcp" || scheme == "udp" || scheme == "ws") {
    u.scheme = scheme == "tcp" ? LinkScheme::Tcp : scheme == "udp" ? LinkScheme::Udp : LinkScheme::WebSocket;
    if (rest.rfind("//", 0) != 0) return fail("expected '" + scheme + "://HOST:PORT'");
    rest = rest.substr(2);
    std::string hostPort = rest;
    if (const auto slash = rest.find('/'); slash != std::string::npos) {
      if (u.scheme != LinkScheme::WebSocket) return fail("a path is not allowed for " + scheme);
      hostPort = rest.substr(0, slash);
      u.path = rest.substr(slash);
    }
    if (!splitHostPort(hostPort, u, u.scheme == LinkScheme::WebSocket, err)) return fail(err);
    if (u.scheme == LinkScheme::WebSocket && u.port == 0) u.port = 9090;  // rosbridge's default
  } else {
    return fail("unknown scheme '" + scheme + "' (expected serial, tcp, udp or ws)");
  }
  // Query: key=value&key=value
  std::size_t pos = 0;
  while (!query.empty() && pos <= query.size()) {
    auto amp = query.find('&', pos);
    if (amp == std::string::npos) amp = query.size();
    const std::string kv = query.substr(pos, amp - pos);
    pos = amp + 1;
    if (kv.empty()) continue;
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    const std::string val = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (key == "baud" && u.scheme == LinkScheme::Serial) {
      static constexpr std::array<long, 12> kBauds{1200, 2400, 4800, 9600, 19200, 38400, 57600,
                                                   115200, 230400, 460800, 500000, 1000000};
      const auto b = parseNumber(val);
      bool ok = false;
      for (long s : kBauds) ok = ok || (b && *b == s);
      if (!ok) return fail("baud '" + val + "' is not a standard rate (1200..1000000)");
      u.baud = static_cast<int>(*b);
    } else if (key == "bind" && u.scheme == LinkScheme::Udp) {
      if (!parsePort(val, "bind port", u.bindPort, err, true)) return fail(err);
    } else {
      return fail("unknown option '" + key + "' for " + scheme);
    }
  }
  return u;
}

std::unique_ptr<Transport> makeTransport(const LinkUri& uri, int defaultBaud) {
  switch (uri.scheme) {
    case LinkScheme::Serial: return std::make_unique<SerialTransport>(uri.device, uri.baud ? uri.baud : defaultBaud);
    case LinkScheme::Tcp: return std::make_unique<TcpTransport>(uri.host, uri.port);
    case LinkScheme::Udp: return std::make_unique<UdpTransport>(uri.host, uri.port, uri.bindPort);
    case LinkScheme::WebSocket: return std::make_unique<WebSocketTransport>(uri.host, uri.port, uri.path);
  }
  return nullptr;
}

}  // namespace sightline::robot
