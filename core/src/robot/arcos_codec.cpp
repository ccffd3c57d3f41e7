#include "sightline/robot/arcos_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace sightline::robot::arcos {

std::uint16_t checksum(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0;
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) c = (c + ((static_cast<std::uint32_t>(p[i]) << 8) | p[i + 1])) & 0xFFFFu;
  if (i < n) c ^= p[i];
  return static_cast<std::uint16_t>(c);
}

Bytes encode(std::uint8_t type, const Bytes& data) {
  const std::size_t len = std::min(data.size(), kMaxPayload);
  Bytes out;
  out.reserve(len + 6);
  out.push_back(0xFA);
  out.push_back(0xFB);
  out.push_back(static_cast<std::uint8_t>(len + 3));
  out.push_back(type);
  out.insert(out.end(), data.begin(), data.begin() + static_cast<std::ptrdiff_t>(len));
  const std::uint16_t c = checksum(out.data() + 3, len + 1);
  out.push_back(static_cast<std::uint8_t>(c >> 8));
  out.push_back(static_cast<std::uint8_t>(c & 0xFF));
  return out;
}

Bytes encodeCommand(std::uint8_t cmd) { return encode(cmd); }

Bytes encodeInt(std::uint8_t cmd, int value) {
  const int mag = std::min(std::abs(value), 32767);
  return encode(cmd, {value < 0 ? kArgNegative : kArgPositive, static_cast<std::uint8_t>(mag & 0xFF),
                      static_cast<std::uint8_t>(mag >> 8)});
}

Bytes encodeString(std::uint8_t cmd, const std::string& s) {
  Bytes d{kArgString, static_cast<std::uint8_t>(std::min<std::size_t>(s.size(), kMaxPayload - 2))};
  d.insert(d.end(), s.begin(), s.begin() + d[1]);
  return encode(cmd, d);
}

Bytes encodeVel2(int right, int left) {
  auto sb = [](int v) { return static_cast<std::uint8_t>(static_cast<std::int8_t>(std::clamp(v, -128, 127))); };
  return encode(VEL2, {kArgPositive, sb(right), sb(left)});
}

std::optional<int> decodeIntArg(const Packet& p) {
  if (p.data.size() < 3) return std::nullopt;
  const int mag = p.data[1] | (p.data[2] << 8);
  if (p.data[0] == kArgPositive) return mag;
  if (p.data[0] == kArgNegative) return -mag;
  return std::nullopt;
}

std::optional<std::pair<int, int>> decodeVel2Arg(const Packet& p) {
  if (p.data.size() < 3) return std::nullopt;
  std::uint16_t raw;
  if (p.data[0] == kArgPositive)
    raw = static_cast<std::uint16_t>(p.data[1] | (p.data[2] << 8));
  else if (p.data[0] == kArgNegative)  // ARIA-style: the packed word sent as a negative integer
    raw = static_cast<std::uint16_t>(-(p.data[1] | (p.data[2] << 8)));
  else
    return std::nullopt;
  return std::make_pair(static_cast<int>(static_cast<std::int8_t>(raw & 0xFF)),
                        static_cast<int>(static_cast<std::int8_t>(raw >> 8)));
}

void PacketReceiver::feed(const std::uint8_t* p, std::size_t n, std::vector<Packet>& out) {
  buf_.insert(buf_.end(), p, p + n);
  std::size_t i = 0;
  while (true) {
    // Hunt for FA FB.
    while (i < buf_.size() && buf_[i] != 0xFA) {
      ++i;
      ++skipped_;
    }
    if (i + 3 > buf_.size()) break;
    if (buf_[i + 1] != 0xFB) {
      ++i;
      ++skipped_;
      continue;
    }
    const std::size_t len = buf_[i + 2];
    if (len < 3 || len > kMaxPayload + 3) {  // impossible length: not a header
      ++i;
      ++skipped_;
      continue;
    }
    if (i + 3 + len > buf_.size()) break;  // wait for the rest
    const std::uint8_t* body = buf_.data() + i + 3;
    const std::uint16_t want = static_cast<std::uint16_t>((body[len - 2] << 8) | body[len - 1]);
    if (checksum(body, len - 2) != want) {
      ++badChecksums_;
      ++i;  // resume hunting just after this FA
      continue;
    }
    Packet pk;
    pk.type = body[0];
    pk.data.assign(body + 1, body + len - 2);
    out.push_back(std::move(pk));
    i += 3 + len;
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(std::min(i, buf_.size())));
  if (buf_.size() > kMaxBufferedBytes) {  // cannot happen (see the header), but bound the memory
    skipped_ += buf_.size();
    buf_.clear();
  }
}

ConvFactors factorsForSubclass(const std::string& subclass) {
  ConvFactors f;
  if (subclass == "p3dx") f.dist = 0.485;
  return f;
}

std::optional<SyncInfo> parseSync2(const Packet& p) {
  if (p.type != SYNC2) return std::nullopt;
  SyncInfo s;
  std::string* fields[3] = {&s.name, &s.robotClass, &s.subclass};
  std::size_t k = 0;
  for (std::uint8_t c : p.data) {
    if (k >= 3) break;
    if (c == 0) {
      ++k;
      continue;
    }
    fields[k]->push_back(static_cast<char>(c));
  }
  if (s.name.empty()) return std::nullopt;
  return s;
}

Packet makeSync2Reply(const SyncInfo& info) {
  Packet p;
  p.type = SYNC2;
  for (const std::string* s : {&info.name, &info.robotClass, &info.subclass}) {
    p.data.insert(p.data.end(), s->begin(), s->end());
    p.data.push_back(0);
  }
  return p;
}

namespace {
std::uint16_t u16(const Bytes& d, std::size_t o) { return static_cast<std::uint16_t>(d[o] | (d[o + 1] << 8)); }
void put16(Bytes& d, std::uint16_t v) {
  d.push_back(static_cast<std::uint8_t>(v & 0xFF));
  d.push_back(static_cast<std::uint8_t>(v >> 8));
}
}  // namespace

std::optional<Sip> decodeSip(const Packet& p) {
  if (p.type != kSipStopped && p.type != kSipMoving) return std::nullopt;
  const Bytes& d = p.data;
  if (d.size() < 19) return std::nullopt;
  Sip s;
  s.moving = p.type == kSipMoving;
  s.x = u16(d, 0) & 0x7FFF;
  s.y = u16(d, 2) & 0x7FFF;
  s.heading = static_cast<std::int16_t>(u16(d, 4));
  s.leftVel = static_cast<std::int16_t>(u16(d, 6));
  s.rightVel = static_cast<std::int16_t>(u16(d, 8));
  s.battery_dV = d[10];
  s.stallBumpers = u16(d, 11);
  s.control = static_cast<std::int16_t>(u16(d, 13));
  s.flags = u16(d, 15);
  s.compass = d[17];
  const std::size_t n = d[18];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t o = 19 + 3 * i;
    if (o + 3 > d.size()) break;  // truncated sonar list: keep what is there
    s.sonar.emplace_back(d[o], u16(d, o + 1));
  }
  return s;
}

Packet encodeSip(const Sip& s) {
  Packet p;
  p.type = s.moving ? kSipMoving : kSipStopped;
  Bytes& d = p.data;
  put16(d, s.x & 0x7FFF);
  put16(d, s.y & 0x7FFF);
  put16(d, static_cast<std::uint16_t>(s.heading));
  put16(d, static_cast<std::uint16_t>(s.leftVel));
  put16(d, static_cast<std::uint16_t>(s.rightVel));
  d.push_back(s.battery_dV);
  put16(d, s.stallBumpers);
  put16(d, static_cast<std::uint16_t>(s.control));
  put16(d, s.flags);
  d.push_back(s.compass);
  const std::size_t n = std::min<std::size_t>(s.sonar.size(), 32);
  d.push_back(static_cast<std::uint8_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    d.push_back(s.sonar[i].first);
    put16(d, s.sonar[i].second);
  }
  return p;
}

std::optional<int> hostBaudCode(int baud) {
  switch (baud) {
    case 9600: return 0;
    case 19200: return 1;
    case 38400: return 2;
    case 57600: return 3;
    case 115200: return 4;
    default: return std::nullopt;
  }
}

int baudOfHostBaudCode(int code) {
  static constexpr int kBauds[] = {9600, 19200, 38400, 57600, 115200};
  return code >= 0 && code < 5 ? kBauds[code] : 0;
}

namespace {
// Sequential reader over a packet's data; any read past the end sets `bad`.
struct Reader {
  const Bytes& d;
  std::size_t o = 0;
  bool bad = false;
  bool has(std::size_t n) const { return !bad && o + n <= d.size(); }
  int u8() {
    if (!has(1)) return bad = true, 0;
    return d[o++];
  }
  int u16() {
    if (!has(2)) return bad = true, 0;
    const int v = d[o] | (d[o + 1] << 8);
    o += 2;
    return v;
  }
  std::string str() {
    std::string s;
    while (o < d.size() && d[o] != 0) s.push_back(static_cast<char>(d[o++]));
    if (o >= d.size()) return bad = true, s;  // no terminating NUL
    ++o;
    return s;
  }
};
void putStr(Bytes& d, const std::string& s) {
  d.insert(d.end(), s.begin(), s.end());
  d.push_back(0);
}
}  // namespace

std::optional<RobotConfig> decodeConfig(const Packet& p) {
  if (p.type != kConfigPacket) return std::nullopt;
  Reader r{p.data};
  RobotConfig c;
  c.type = r.str();
  c.subtype = r.str();
  c.serial = r.str();
  r.u8();  // "4mots"
  c.rotVelTop_degps = r.u16();
  c.transVelTop_mmps = r.u16();
  c.rotAccelTop_degps2 = r.u16();
  c.transAccelTop_mmps2 = r.u16();
  c.pwmMax = r.u16();
  c.name = r.str();
  c.sipCycle_ms = r.u8();
  c.hostBaudCode = r.u8();
  c.aux1BaudCode = r.u8();
  c.hasGripper = r.u16() != 0;
  c.frontSonar = r.u16() != 0;
  c.rearSonar = r.u8() != 0;
  c.lowBattery_dV = r.u16();
  c.revCount = r.u16();
  c.watchdog_ms = r.u16();
  if (r.bad) return std::nullopt;
  // Optional tail: normalMPacs, stallVal, stallCount, joyVel, joyRotVel, then the current limits.
  if (!r.has(1 + 2 * 4 + 2 * 4)) return c;
  r.u8();
  for (int i = 0; i < 4; ++i) r.u16();
  c.rotVelMax_degps = r.u16();
  c.transVelMax_mmps = r.u16();
  c.rotAccel_degps2 = r.u16();
  c.rotDecel_degps2 = r.u16();
  if (!r.has(2 * 5)) return c;
  for (int i = 0; i < 3; ++i) r.u16();  // rotation PID
  c.transAccel_mmps2 = r.u16();
  c.transDecel_mmps2 = r.u16();
  return c;
}

Packet encodeConfig(const RobotConfig& c) {
  Packet p{kConfigPacket, {}};
  auto& d = p.data;
  auto w16 = [&](int v) { put16(d, static_cast<std::uint16_t>(std::clamp(v, 0, 0xFFFF))); };
  auto w8 = [&](int v) { d.push_back(static_cast<std::uint8_t>(std::clamp(v, 0, 0xFF))); };
  putStr(d, c.type);
  putStr(d, c.subtype);
  putStr(d, c.serial);
  w8(0);
  w16(c.rotVelTop_degps);
  w16(c.transVelTop_mmps);
  w16(c.rotAccelTop_degps2);
  w16(c.transAccelTop_mmps2);
  w16(c.pwmMax);
  putStr(d, c.name);
  w8(c.sipCycle_ms);
  w8(c.hostBaudCode);
  w8(c.aux1BaudCode);
  w16(c.hasGripper);
  w16(c.frontSonar);
  w8(c.rearSonar);
  w16(c.lowBattery_dV);
  w16(c.revCount);
  w16(c.watchdog_ms);
  w8(1);  // normalMPacs
  for (int i = 0; i < 4; ++i) w16(0);  // stallVal, stallCount, joyVel, joyRotVel
  w16(c.rotVelMax_degps);
  w16(c.transVelMax_mmps);
  w16(c.rotAccel_degps2);
  w16(c.rotDecel_degps2);
  for (int i = 0; i < 3; ++i) w16(0);  // rotation PID
  w16(c.transAccel_mmps2);
  w16(c.transDecel_mmps2);
  return p;
}

int wrapDelta15(std::uint16_t now, std::uint16_t last) {
  int d = (static_cast<int>(now & 0x7FFF) - static_cast<int>(last & 0x7FFF)) & 0x7FFF;
  if (d >= 0x4000) d -= 0x8000;  // sign-extend the 15-bit difference
  return d;
}

Odometry SipOdometry::update(const Sip& s, const ConvFactors& f, double t_s) {
  if (!have_) {
    // The first packet fixes the origin of the running counters at its value.
    x_mm_ = (s.x & 0x7FFF) * f.dist;
    y_mm_ = (s.y & 0x7FFF) * f.dist;
    if (x_mm_ >= 0x4000 * f.dist) x_mm_ -= 0x8000 * f.dist;
    if (y_mm_ >= 0x4000 * f.dist) y_mm_ -= 0x8000 * f.dist;
    have_ = true;
  } else {
    x_mm_ += wrapDelta15(s.x, lastX_) * f.dist;
    y_mm_ += wrapDelta15(s.y, lastY_) * f.dist;
  }
  lastX_ = s.x;
  lastY_ = s.y;
  Odometry o;
  o.t_s = t_s;
  o.pose.x_m = x_mm_ / 1000.0;
  o.pose.y_m = y_mm_ / 1000.0;
  o.pose.theta_rad = wrapAngle(s.heading * f.angle);
  const double l = s.leftVel * f.vel, r = s.rightVel * f.vel;
  o.twist.v_mps = (l + r) / 2.0 / 1000.0;
  o.twist.w_radps = (r - l) / 2.0 * f.diff;
  return o;
}

}  // namespace sightline::robot::arcos
