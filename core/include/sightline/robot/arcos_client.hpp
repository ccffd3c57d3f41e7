#pragma once
// ARCOS client session (ARIA's connection sequence, shared/PROTOCOLS.md §1):
// SYNC0/1/2 with recovery, OPEN, ENABLE, limits, VEL+RVEL or VEL2, keep-alive,
// ESTOP, clean close. Pure: bytes in, bytes out, time passed in.
#include "sightline/robot/arcos_codec.hpp"
#include "sightline/robot/protocol_session.hpp"

namespace sightline::robot {

struct ArcosClientConfig {
  double syncTimeout_s = 0.5;   // no reply within this → restart at SYNC0
  double keepAlive_s = 0.4;     // something is sent at least this often (< 500 ms)
  int maxAccel_mmps2 = 0;       // SETA after connecting; 0 = leave the robot's default
  int maxVel_mmps = 0;          // SETV; 0 = default
  int maxRotVel_degps = 0;      // SETRV; 0 = default
  bool useVel2 = false;         // wheel speeds via VEL2 instead of VEL + RVEL
  bool requestConfig = true;    // CONFIG 1 after OPEN → 0x20 config packet (watchdog time, limits)
  // Serial only (set by makeRobotLink from a serial URI): the speed the port is
  // opened at (ARCOS starts at 9600) and the speed to switch to with HOSTBAUD
  // once the robot is open; 0 = no serial link / no switch.
  int initialBaud = 0;
  int hostBaud = 0;
  double baudSwitchTimeout_s = 0.9;  // no packet at the new speed within this → revert
};

class ArcosClientSession : public ProtocolSession {
 public:
  enum class Phase { Idle, Sync0, Sync1, Sync2, Opening, Ready, Closing };
  explicit ArcosClientSession(ArcosClientConfig cfg = {});

  std::string name() const override { return "arcos"; }
  void start(double now_s) override;
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s) override;
  void tick(double now_s) override;
  void setCommand(const Twist& cmd, double now_s) override;
  void estop(double now_s) override;
  void beginClose(double now_s) override;
  void finishClose(double now_s) override;
  std::vector<Bytes> takeOutgoing() override;
  bool ready() const override { return phase_ == Phase::Ready; }
  double lastPacket_s() const override { return lastPacket_; }
  std::optional<Odometry> odometry() const override { return odom_; }
  void fillStatus(RobotStatus& s) const override;
  std::optional<int> takeBaudRequest() override;
  void onBaudChanged(int baud, bool ok, double now_s) override;

  Phase phase() const { return phase_; }
  const arcos::SyncInfo& robotInfo() const { return info_; }
  const std::optional<arcos::Sip>& lastSip() const { return sip_; }
  int syncRestarts() const { return restarts_; }
  const arcos::PacketReceiver& receiver() const { return rx_; }
  const std::optional<arcos::RobotConfig>& robotConfig() const { return config_; }
  int currentBaud() const { return baud_; }
  // Serial speed-up: None (not asked), Requested (HOSTBAUD queued, port not yet
  // switched), Switching (waiting for a packet at the new speed), Reverting,
  // Done (at the final speed), Failed (reverted to the initial speed).
  enum class BaudStep { None, Requested, Switching, Reverting, Done, Failed };
  BaudStep baudStep() const { return baudStep_; }

 private:
  void send(Bytes b, double now_s);
  void restartSync(double now_s);
  void sendMotion(double now_s);
  void onPacket(const arcos::Packet& p, double now_s);

  ArcosClientConfig cfg_;
  Phase phase_ = Phase::Idle;
  arcos::PacketReceiver rx_;
  arcos::SyncInfo info_;
  arcos::ConvFactors factors_;
  arcos::SipOdometry integ_;
  std::optional<arcos::Sip> sip_;
  std::optional<Odometry> odom_;
  std::vector<Bytes> out_;
  Twist cmd_;
  bool sentMotion_ = false;
  double stopRepeatUntil_ = -1;  // a stop is sent again every 0.1 s until then (a datagram may be lost)
  double phaseStart_ = 0, lastSent_ = -1e9, lastPacket_ = -1;
  int restarts_ = 0;
  std::optional<arcos::RobotConfig> config_;
  int baud_ = 0;
  BaudStep baudStep_ = BaudStep::None;
  std::optional<int> baudRequest_;
  double baudDeadline_ = 0, baudSwitchedAt_ = 0;
};

const char* toString(ArcosClientSession::Phase p);

}  // namespace sightline::robot
