#pragma once
// RFC 6455 pieces as pure functions: opening handshake and frames. Used by the
// WebSocket client transport (and by test peers acting as a server).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sightline/robot/transport.hpp"

namespace sightline::robot::ws {

// Limits against a hostile or broken peer (issue 12): a frame or a reassembled
// message longer than kMaxMessageBytes, or a handshake reply head longer than
// kMaxHandshakeBytes, is a protocol error and the connection is dropped. A
// rosbridge odometry message is a few kB; 1 MiB leaves room for large topics.
constexpr std::size_t kMaxMessageBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxHandshakeBytes = 16 * 1024;

enum class Opcode : std::uint8_t { Continuation = 0, Text = 1, Binary = 2, Close = 8, Ping = 9, Pong = 10 };

std::string base64(const std::uint8_t* p, std::size_t n);
std::array<std::uint8_t, 20> sha1(const std::string& s);
// Sec-WebSocket-Accept for a client key (RFC 6455 §4.2.2).
std::string acceptKey(const std::string& clientKey);

std::string handshakeRequest(const std::string& host, std::uint16_t port, const std::string& path,
                             const std::string& key);
// Checks the server's reply head (up to and including the blank line); returns
// an error message, empty when the upgrade was accepted.
std::string checkHandshakeResponse(const std::string& head, const std::string& key);
// Server side (test peers): extracts the client key; nullopt if not an upgrade.
std::optional<std::string> parseHandshakeRequest(const std::string& head);
std::string handshakeResponse(const std::string& clientKey);

// One final frame; clients must mask (mask = true with a key), servers must not.
Bytes encodeFrame(Opcode op, const std::uint8_t* p, std::size_t n, bool mask, std::uint32_t maskKey = 0);
inline Bytes encodeText(const std::string& s, bool mask, std::uint32_t key = 0) {
  return encodeFrame(Opcode::Text, reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), mask, key);
}

struct Message {
  Opcode op = Opcode::Text;  // Text, Binary (reassembled), Close, Ping or Pong
  std::string payload;
};

class FrameDecoder {
 public:
  explicit FrameDecoder(std::size_t maxMessage = kMaxMessageBytes) : max_(maxMessage) {}
  // Appends complete messages. Returns false on a protocol violation (then
  // error() says which and the connection should be closed). A frame that
  // announces more than the limit fails as soon as its header is read, before
  // any of its payload is buffered.
  bool feed(const std::uint8_t* p, std::size_t n, std::vector<Message>& out);
  const std::string& error() const { return error_; }
  std::size_t bufferedBytes() const { return buf_.size() + partial_.size(); }

 private:
  Bytes buf_;
  std::string partial_;
  bool inFragmented_ = false;
  Opcode fragOp_ = Opcode::Text;
  std::size_t max_;
  std::string error_;
};

}  // namespace sightline::robot::ws
