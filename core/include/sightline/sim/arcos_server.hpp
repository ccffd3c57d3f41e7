#pragma once
// The simulator as an ARCOS robot (like MobileSim): a TCP server on 127.0.0.1
// that syncs, streams SIPs every 100 ms, honours the motion commands, and —
// unlike MobileSim — stops the robot by itself when no command arrives for
// its watchdog time. ArcosSimServer also steps the simulation's physics in
// real time, so a GUI or `sightline-cli sim-serve` only has to start it.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "sightline/robot/arcos_codec.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::sim {

struct ArcosServerConfig {
  std::uint16_t port = 8101;     // 0 = any free port (see ArcosSimServer::port())
  double watchdog_s = 1.0;       // no packet from the client for this long → robot stopped
  double sipPeriod_s = 0.1;
  double physicsPeriod_s = 0.01; // 100 Hz
  bool stepPhysics = true;       // false when someone else steps the simulation
  std::string name = "sightline-sim", robotClass = "Pioneer", subclass = "p3dx-sh";
};

// Server side of one ARCOS connection, pure (bytes in, bytes out, time in).
class ArcosServerSession {
 public:
  enum class Phase { Sync0, Sync1, Sync2, Synced, Open };
  struct Limits {
    double maxV_mps = 2.2, maxW_radps = 500.0 * M_PI / 180.0;  // ARCOS maxima (PROTOCOLS.md)
    // SETA (+ accel, − decel) and SETRA; 0 = no profile (the physics' own limit applies).
    double accel_mps2 = 0, decel_mps2 = 0, rotAccel_radps2 = 0;
  };
  explicit ArcosServerSession(const ArcosServerConfig& cfg);

  // Client bytes; replies are appended to the outgoing queue.
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s);
  // The status packet for the current robot state (odometry since OPEN/SETO):
  // stall bits (both wheels) while stalled, a front or rear bumper bit while bumped.
  robot::Bytes makeSip(const Odometry& odom, const BumpState& bump);
  robot::Bytes takeOutgoing();

  Phase phase() const { return phase_; }
  bool open() const { return phase_ == Phase::Open; }
  // What the robot should do now: zero unless open, enabled, commanded and
  // the last packet is younger than the watchdog.
  Twist command(double now_s) const;
  bool watchdogExpired(double now_s) const;
  // command() ramped at the SETA / SETRA rates, as the firmware's velocity
  // profile does; advances the profile to `now_s`. Stops (ESTOP, watchdog,
  // motors off, disconnect) are immediate.
  Twist profiledCommand(double now_s);
  const Limits& limits() const { return limits_; }
  // The 0x20 packet answering CONFIG 1: identity, watchdog time, current limits.
  robot::arcos::RobotConfig config() const;
  bool estopped() const { return estop_; }
  bool motorsEnabled() const { return enabled_; }
  bool wantsOdometryReset() { return std::exchange(resetOdom_, false); }
  double lastPacket_s() const { return lastPacket_; }

 private:
  void onPacket(const robot::arcos::Packet& p, double now_s);
  void reply(const robot::arcos::Packet& p);

  ArcosServerConfig cfg_;
  Phase phase_ = Phase::Sync0;
  robot::arcos::PacketReceiver rx_;
  robot::arcos::ConvFactors f_;
  robot::Bytes out_;
  Limits limits_;
  double v_mps_ = 0, w_radps_ = 0;
  bool enabled_ = false, estop_ = false, resetOdom_ = false;
  double lastPacket_ = -1;
  Twist profile_;
  double lastProfile_ = -1;
};

class ArcosSimServer {
 public:
  ArcosSimServer(std::shared_ptr<Simulation> sim, ArcosServerConfig cfg = {});
  ~ArcosSimServer();
  ArcosSimServer(const ArcosSimServer&) = delete;
  ArcosSimServer& operator=(const ArcosSimServer&) = delete;

  // Binds 127.0.0.1:port and starts the server (and physics) thread.
  bool start(std::string& error);
  void stop();  // joins within a bound; the robot is left stopped
  bool running() const;
  std::uint16_t port() const;   // the bound port, valid after start()
  std::string uri() const;      // "tcp://127.0.0.1:PORT" for makeRobotLink
  bool clientConnected() const;
  int watchdogStops() const;    // times the watchdog stopped a moving robot
  int clientsServed() const;
  Simulation& simulation() { return *sim_; }

 private:
  struct Impl;
  std::shared_ptr<Simulation> sim_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::sim
