// RFC 6455 frame decoder and handshake parsers.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sightline/robot/websocket_codec.hpp"

using namespace sightline::robot;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ws::FrameDecoder d(1 << 16);
  std::vector<ws::Message> out;
  d.feed(data, size / 2, out);
  d.feed(data + size / 2, size - size / 2, out);
  const std::string text(reinterpret_cast<const char*>(data), size);
  ws::checkHandshakeResponse(text, "dGhlIHNhbXBsZSBub25jZQ==");
  ws::parseHandshakeRequest(text);
  return 0;
}
