#include "sightline/robot/websocket_codec.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>

namespace sightline::robot::ws {

std::string base64(const std::uint8_t* p, std::size_t n) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = (p[i] << 16) | ((i + 1 < n ? p[i + 1] : 0) << 8) | (i + 2 < n ? p[i + 2] : 0);
    out.push_back(t[(v >> 18) & 63]);
    out.push_back(t[(v >> 12) & 63]);
    out.push_back(i + 1 < n ? t[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < n ? t[v & 63] : '=');
  }
  return out;
}

// FIPS 180-4 SHA-1 (only for the handshake's accept key, not for security).
std::array<std::uint8_t, 20> sha1(const std::string& s) {
  std::uint32_t h[5] = {0x67452301, 0xEFCDAB89, 0x98BADCFE, 0x10325476, 0xC3D2E1F0};
  std::vector<std::uint8_t> m(s.begin(), s.end());
  const std::uint64_t bits = static_cast<std::uint64_t>(m.size()) * 8;
  m.push_back(0x80);
  while (m.size() % 64 != 56) m.push_back(0);
  for (int i = 7; i >= 0; --i) m.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  auto rol = [](std::uint32_t x, int k) { return (x << k) | (x >> (32 - k)); };
  for (std::size_t c = 0; c < m.size(); c += 64) {
    std::uint32_t w[80];
    for (int i = 0; i < 16; ++i)
      w[i] = (m[c + 4 * i] << 24) | (m[c + 4 * i + 1] << 16) | (m[c + 4 * i + 2] << 8) | m[c + 4 * i + 3];
    for (int i = 16; i < 80; ++i) w[i] = rol(w[i - 3] ^ w[i - 8] ^ w[i - 14] ^ w[i - 16], 1);
    std::uint32_t a = h[0], b = h[1], cc = h[2], d = h[3], e = h[4];
    for (int i = 0; i < 80; ++i) {
      std::uint32_t f, k;
      if (i < 20) f = (b & cc) | (~b & d), k = 0x5A827999;
      else if (i < 40) f = b ^ cc ^ d, k = 0x6ED9EBA1;
      else if (i < 60) f = (b & cc) | (b & d) | (cc & d), k = 0x8F1BBCDC;
      else f = b ^ cc ^ d, k = 0xCA62C1D6;
      const std::uint32_t tmp = rol(a, 5) + f + e + k + w[i];
      e = d;
      d = cc;
      cc = rol(b, 30);
      b = a;
      a = tmp;
    }
    h[0] += a, h[1] += b, h[2] += cc, h[3] += d, h[4] += e;
  }
  std::array<std::uint8_t, 20> out{};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) out[4 * i + j] = static_cast<std::uint8_t>(h[i] >> (24 - 8 * j));
  return out;
}

std::string acceptKey(const std::string& clientKey) {
  const auto d = sha1(clientKey + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11");
  return base64(d.data(), d.size());
}

std::string handshakeRequest(const std::string& host, std::uint16_t port, const std::string& path,
                             const std::string& key) {
  return "GET " + (path.empty() ? std::string("/") : path) + " HTTP/1.1\r\nHost: " + host + ":" +
         std::to_string(port) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: " + key +
         "\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}
// Header value (case-insensitive name) from an HTTP head.
std::optional<std::string> header(const std::string& head, const std::string& name) {
  std::size_t pos = head.find("\r\n");
  while (pos != std::string::npos && pos + 2 < head.size()) {
    const std::size_t start = pos + 2;
    const std::size_t end = head.find("\r\n", start);
    const std::string line = head.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const auto colon = line.find(':');
    if (colon != std::string::npos && lower(trim(line.substr(0, colon))) == name)
      return trim(line.substr(colon + 1));
    pos = end;
  }
  return std::nullopt;
}
}  // namespace

std::string checkHandshakeResponse(const std::string& head, const std::string& key) {
  const std::string first = head.substr(0, head.find("\r\n"));
  if (first.rfind("HTTP/1.1 101", 0) != 0)
    return "server refused the WebSocket upgrade: '" + first.substr(0, 80) + "'";
  const auto up = header(head, "upgrade");
  if (!up || lower(*up) != "websocket") return "server reply lacks 'Upgrade: websocket'";
  const auto acc = header(head, "sec-websocket-accept");
  if (!acc || *acc != acceptKey(key)) return "server sent a wrong Sec-WebSocket-Accept";
  return "";
}

std::optional<std::string> parseHandshakeRequest(const std::string& head) {
  if (head.rfind("GET ", 0) != 0) return std::nullopt;
  const auto up = header(head, "upgrade");
  const auto key = header(head, "sec-websocket-key");
  if (!up || lower(*up) != "websocket" || !key || key->empty()) return std::nullopt;
  return *key;
}

std::string handshakeResponse(const std::string& clientKey) {
  return "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: " +
         acceptKey(clientKey) + "\r\n\r\n";
}

Bytes encodeFrame(Opcode op, const std::uint8_t* p, std::size_t n, bool mask, std::uint32_t maskKey) {
  Bytes f;
  f.reserve(n + 14);
  f.push_back(static_cast<std::uint8_t>(0x80 | static_cast<std::uint8_t>(op)));
  const std::uint8_t m = mask ? 0x80 : 0;
  if (n < 126) {
    f.push_back(static_cast<std::uint8_t>(m | n));
  } else if (n <= 0xFFFF) {
    f.push_back(m | 126);
    f.push_back(static_cast<std::uint8_t>(n >> 8));
    f.push_back(static_cast<std::uint8_t>(n & 0xFF));
  } else {
    f.push_back(m | 127);
    for (int i = 7; i >= 0; --i) f.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(n) >> (8 * i)));
  }
  std::uint8_t k[4] = {static_cast<std::uint8_t>(maskKey >> 24), static_cast<std::uint8_t>(maskKey >> 16),
                       static_cast<std::uint8_t>(maskKey >> 8), static_cast<std::uint8_t>(maskKey)};
  if (mask) f.insert(f.end(), k, k + 4);
  for (std::size_t i = 0; i < n; ++i) f.push_back(mask ? p[i] ^ k[i % 4] : p[i]);
  return f;
}

bool FrameDecoder::feed(const std::uint8_t* p, std::size_t n, std::vector<Message>& out) {
  if (!error_.empty()) return false;
  buf_.insert(buf_.end(), p, p + n);
  std::size_t i = 0;
  auto fail = [&](const std::string& e) {
    error_ = e;
    buf_.clear();
    return false;
  };
  while (buf_.size() - i >= 2) {
    const std::uint8_t b0 = buf_[i], b1 = buf_[i + 1];
    const bool fin = b0 & 0x80;
    if (b0 & 0x70) return fail("reserved bits set in a frame");
    const auto op = static_cast<Opcode>(b0 & 0x0F);
    const bool masked = b1 & 0x80;
    std::uint64_t len = b1 & 0x7F;
    std::size_t hdr = 2;
    if (len == 126) {
      if (buf_.size() - i < 4) break;
      len = (buf_[i + 2] << 8) | buf_[i + 3];
      hdr = 4;
    } else if (len == 127) {
      if (buf_.size() - i < 10) break;
      len = 0;
      for (int k = 0; k < 8; ++k) len = (len << 8) | buf_[i + 2 + k];
      hdr = 10;
    }
    if (len > max_)
      return fail("frame of " + std::to_string(len) + " bytes exceeds the " + std::to_string(max_) + "-byte limit");
    const bool control = static_cast<std::uint8_t>(op) & 0x08;
    if (control && (len > 125 || !fin)) return fail("invalid control frame");
    if (!control && op != Opcode::Continuation && op != Opcode::Text && op != Opcode::Binary)
      return fail("unknown opcode " + std::to_string(static_cast<int>(op)));
    if (control && op != Opcode::Close && op != Opcode::Ping && op != Opcode::Pong)
      return fail("unknown control opcode " + std::to_string(static_cast<int>(op)));
    const std::size_t maskLen = masked ? 4 : 0;
    if (buf_.size() - i < hdr + maskLen + len) break;
    const std::uint8_t* key = buf_.data() + i + hdr;
    const std::uint8_t* data = key + maskLen;
    std::string payload(static_cast<std::size_t>(len), '\0');
    for (std::size_t k = 0; k < len; ++k) payload[k] = static_cast<char>(masked ? data[k] ^ key[k % 4] : data[k]);
    i += hdr + maskLen + static_cast<std::size_t>(len);
    if (control) {
      out.push_back({op, std::move(payload)});
      continue;
    }
    if (op == Opcode::Continuation) {
      if (!inFragmented_) return fail("continuation frame without a start");
    } else {
      if (inFragmented_) return fail("new message inside a fragmented one");
      fragOp_ = op;
      partial_.clear();
    }
    if (partial_.size() + payload.size() > max_)
      return fail("fragmented message of more than " + std::to_string(max_) + " bytes exceeds the limit");
    partial_ += payload;
    inFragmented_ = !fin;
    if (fin) {
      out.push_back({fragOp_, std::move(partial_)});
      partial_.clear();
    }
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(i));
  return true;
}

}  // namespace sightline::robot::ws
