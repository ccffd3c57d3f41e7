#pragma once
// ARCOS (Pioneer-family robots, MobileSim): packet framing, arguments, SIP
// decoding and encoding. Pure functions over bytes — see shared/PROTOCOLS.md §1.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/robot/transport.hpp"

namespace sightline::robot::arcos {

// Command numbers (client → robot).
enum Command : std::uint8_t {
  PULSE = 0, SYNC0 = 0, OPEN = 1, SYNC1 = 1, CLOSE = 2, SYNC2 = 2, ENABLE = 4, SETA = 5, SETV = 6,
  SETO = 7, SETRV = 10, VEL = 11, HEAD = 12, DHEAD = 13, CONFIG = 18, RVEL = 21, SETRA = 23,
  SONAR = 28, STOP = 29, VEL2 = 32, BUMPSTALL = 44, HOSTBAUD = 50, ESTOP = 55,
};
constexpr std::uint8_t kArgPositive = 0x3B, kArgNegative = 0x1B, kArgString = 0x2B;
constexpr std::uint8_t kSipStopped = 0x32, kSipMoving = 0x33, kConfigPacket = 0x20;
constexpr std::size_t kMaxPayload = 200;

struct Packet {
  std::uint8_t type = 0;  // command number or packet type (byte 3)
  Bytes data;             // bytes after the type, checksum excluded
};

// Pairs of bytes as big-endian words summed mod 2^16; an odd last byte XORed in.
std::uint16_t checksum(const std::uint8_t* p, std::size_t n);

Bytes encode(std::uint8_t type, const Bytes& data = {});
Bytes encodeCommand(std::uint8_t cmd);
// Integer argument in sign-and-magnitude form; |value| is clamped to 32767.
Bytes encodeInt(std::uint8_t cmd, int value);
Bytes encodeString(std::uint8_t cmd, const std::string& s);
// VEL2: low byte right wheel, high byte left, each in units of Vel2Divisor mm/s.
Bytes encodeVel2(int right, int left);

// Integer argument of a received command packet, if it has one.
std::optional<int> decodeIntArg(const Packet& p);
// VEL2 argument: (right, left) in divisor units.
std::optional<std::pair<int, int>> decodeVel2Arg(const Packet& p);

// Finds packets in a byte stream: hunts FA FB, reads the length, drops a bad
// checksum and resumes hunting right after the FA it had started from.
// Between feeds at most one incomplete packet is kept (kMaxPayload + 5 bytes);
// kMaxBufferedBytes is the hard bound behind that (issue 12), never reached
// unless the framing logic is broken, and then the buffer is discarded.
class PacketReceiver {
 public:
  static constexpr std::size_t kMaxBufferedBytes = 4 * (kMaxPayload + 6);
  void feed(const std::uint8_t* p, std::size_t n, std::vector<Packet>& out);
  std::uint64_t badChecksums() const { return badChecksums_; }
  std::uint64_t skippedBytes() const { return skipped_; }
  std::size_t bufferedBytes() const { return buf_.size(); }
  void reset() { buf_.clear(); }

 private:
  Bytes buf_;
  std::uint64_t badChecksums_ = 0, skipped_ = 0;
};

// Unit conversion factors of a robot model (ARIA parameter files).
struct ConvFactors {
  double dist = 1.0;       // mm per position unit
  double angle = 0.001534; // rad per heading unit (4096 a turn)
  double vel = 1.0;        // mm/s per wheel-speed unit
  double range = 1.0;      // mm per sonar unit
  double diff = 0.0056;    // (right-left)/2 * diff = rad/s
  int vel2Divisor = 20;
};
// "p3dx" → DistConvFactor 0.485; "p3dx-sh" and the -sh family → 1.0.
// Unknown subclasses get 1.0 (what the -sh firmware reports in mm).
ConvFactors factorsForSubclass(const std::string& subclass);

struct SyncInfo {
  std::string name, robotClass, subclass;
};
// SYNC2 reply: three NUL-terminated strings.
std::optional<SyncInfo> parseSync2(const Packet& p);
Packet makeSync2Reply(const SyncInfo& info);

struct Sip {
  std::uint16_t x = 0, y = 0;  // 15-bit wrapping counters
  std::int16_t heading = 0;
  std::int16_t leftVel = 0, rightVel = 0;
  std::uint8_t battery_dV = 0;
  std::uint16_t stallBumpers = 0;
  std::int16_t control = 0;
  std::uint16_t flags = 0;
  std::uint8_t compass = 0;
  std::vector<std::pair<std::uint8_t, std::uint16_t>> sonar;
  bool moving = false;  // packet type 0x33 (never trust it: MobileSim always sends 0x32)

  bool motorsOn() const { return flags & 1u; }
  bool estopped() const { return flags & (1u << 5); }
  bool leftStall() const { return stallBumpers & 1u; }
  bool rightStall() const { return stallBumpers & 0x100u; }
  bool rearBumped() const { return stallBumpers & 0xFEu; }
  bool frontBumped() const { return stallBumpers & 0xFE00u; }
};
std::optional<Sip> decodeSip(const Packet& p);
Packet encodeSip(const Sip& s);

// HOSTBAUD codes: 0=9600, 1=19200, 2=38400, 3=57600, 4=115200 (PROTOCOLS.md §1).
std::optional<int> hostBaudCode(int baud);
int baudOfHostBaudCode(int code);  // 0 for an unknown code

// The 0x20 config packet, answer to CONFIG (18) with argument 1. PROTOCOLS.md
// states that it carries the robot's watchdog time (u16, ms); the field order
// is ARIA's ArRobotConfigPacketReader: three NUL-terminated strings (type,
// subtype, serial), a byte, the "top" limits, the name, SIP cycle, host baud,
// ... watchdog, then the current ("max") limits. Fields after the watchdog are
// optional (older firmware sends fewer): -1 when absent.
struct RobotConfig {
  std::string type, subtype, serial, name;
  int rotVelTop_degps = 0, transVelTop_mmps = 0, rotAccelTop_degps2 = 0, transAccelTop_mmps2 = 0, pwmMax = 0;
  int sipCycle_ms = 100, hostBaudCode = 0, aux1BaudCode = 0;
  bool hasGripper = false, frontSonar = false, rearSonar = false;
  int lowBattery_dV = 0, revCount = 0;
  int watchdog_ms = 0;
  // Current settings (after SETV / SETRV / SETA / SETRA); -1 = not in the packet.
  int rotVelMax_degps = -1, transVelMax_mmps = -1, rotAccel_degps2 = -1, rotDecel_degps2 = -1;
  int transAccel_mmps2 = -1, transDecel_mmps2 = -1;
};
// nullopt if the packet is not 0x20 or ends before the watchdog field.
std::optional<RobotConfig> decodeConfig(const Packet& p);
Packet encodeConfig(const RobotConfig& c);

// Integrates SIP positions with the 15-bit wraparound into a running pose.
class SipOdometry {
 public:
  void reset() { have_ = false; }
  Odometry update(const Sip& s, const ConvFactors& f, double t_s);

 private:
  bool have_ = false;
  std::uint16_t lastX_ = 0, lastY_ = 0;
  double x_mm_ = 0, y_mm_ = 0;
};

// Signed delta between two 15-bit counters.
int wrapDelta15(std::uint16_t now, std::uint16_t last);

}  // namespace sightline::robot::arcos
