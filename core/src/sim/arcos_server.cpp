#include "sightline/sim/arcos_server.hpp"

#include <algorithm>
#include <cmath>

namespace sightline::sim {

using namespace robot::arcos;

ArcosServerSession::ArcosServerSession(const ArcosServerConfig& cfg)
    : cfg_(cfg), f_(factorsForSubclass(cfg.subclass)) {}

void ArcosServerSession::reply(const Packet& p) {
  const auto b = encode(p.type, p.data);
  out_.insert(out_.end(), b.begin(), b.end());
}

robot::Bytes ArcosServerSession::takeOutgoing() { return std::exchange(out_, {}); }

void ArcosServerSession::onBytes(const std::uint8_t* p, std::size_t n, double now_s) {
  std::vector<Packet> pk;
  rx_.feed(p, n, pk);
  for (const auto& k : pk) onPacket(k, now_s);
}

void ArcosServerSession::onPacket(const Packet& p, double now_s) {
  lastPacket_ = now_s;  // any valid packet feeds the watchdog, as on ARCOS
  if (phase_ != Phase::Open) {
    if (p.type <= SYNC2) {
      const Phase expected[] = {Phase::Sync0, Phase::Sync1, Phase::Sync2};
      if (phase_ == Phase::Synced && p.type == OPEN) {
        phase_ = Phase::Open;
        enabled_ = true;  // like MobileSim; ENABLE 0 turns them off
        estop_ = false;
        v_mps_ = w_radps_ = 0;
        limits_ = Limits{};  // a new connection starts from the firmware defaults
        profile_ = {};
        resetOdom_ = true;  // odometry starts from 0 on every connection
        return;
      }
      if (phase_ == Phase::Synced || expected[p.type] != phase_) {
        // Out of order: start over (only SYNC0 begins a sequence).
        phase_ = Phase::Sync0;
        if (p.type != SYNC0) return;
      }
      if (p.type == SYNC2)
        reply(makeSync2Reply({cfg_.name, cfg_.robotClass, cfg_.subclass}));
      else
        reply(Packet{p.type, {}});
      phase_ = p.type == SYNC0 ? Phase::Sync1 : p.type == SYNC1 ? Phase::Sync2 : Phase::Synced;
    }
    return;
  }
  const auto arg = decodeIntArg(p);
  switch (p.type) {
    case PULSE: break;
    case CLOSE:
      phase_ = Phase::Sync0;
      v_mps_ = w_radps_ = 0;
      enabled_ = false;
      break;
    case ENABLE:
      enabled_ = arg.value_or(0) != 0;
      if (!enabled_) v_mps_ = w_radps_ = 0;
      break;
    case VEL:
      if (arg) v_mps_ = *arg / 1000.0, estop_ = false;
      break;
    case RVEL:
      if (arg) w_radps_ = *arg * M_PI / 180.0, estop_ = false;
      break;
    case VEL2:
      if (const auto w = decodeVel2Arg(p)) {
        const double r = w->first * f_.vel2Divisor * f_.vel, l = w->second * f_.vel2Divisor * f_.vel;
        v_mps_ = (l + r) / 2.0 / 1000.0;
        w_radps_ = (r - l) / 2.0 * f_.diff;
        estop_ = false;
      }
      break;
    case SETV:
      if (arg && *arg > 0) limits_.maxV_mps = *arg / 1000.0;
      break;
    case SETRV:
      if (arg && *arg > 0) limits_.maxW_radps = *arg * M_PI / 180.0;
      break;
    case SETA:
      if (arg && *arg > 0) limits_.accel_mps2 = *arg / 1000.0;
      if (arg && *arg < 0) limits_.decel_mps2 = -*arg / 1000.0;
      break;
    case SETRA:
      if (arg && *arg != 0) limits_.rotAccel_radps2 = std::abs(*arg) * M_PI / 180.0;
      break;
    case CONFIG:
      if (arg.value_or(0) == 1) reply(encodeConfig(config()));
      break;
    case STOP: v_mps_ = w_radps_ = 0; break;
    case ESTOP:
      v_mps_ = w_radps_ = 0;
      estop_ = true;
      break;
    case SETO: resetOdom_ = true; break;
    default: break;  // SONAR, HOSTBAUD (no serial line here), ...: accepted, no effect
  }
}

bool ArcosServerSession::watchdogExpired(double now_s) const {
  return phase_ == Phase::Open && lastPacket_ >= 0 && now_s - lastPacket_ > cfg_.watchdog_s;
}

Twist ArcosServerSession::command(double now_s) const {
  if (phase_ != Phase::Open || !enabled_ || estop_ || watchdogExpired(now_s)) return {};
  return {std::clamp(v_mps_, -limits_.maxV_mps, limits_.maxV_mps),
          std::clamp(w_radps_, -limits_.maxW_radps, limits_.maxW_radps)};
}

Twist ArcosServerSession::profiledCommand(double now_s) {
  const Twist target = command(now_s);
  const double dt = lastProfile_ < 0 ? 0.0 : std::clamp(now_s - lastProfile_, 0.0, 0.1);
  lastProfile_ = now_s;
  if (target.v_mps == 0 && target.w_radps == 0 && (!enabled_ || estop_ || watchdogExpired(now_s) || !open())) {
    profile_ = {};
    return profile_;
  }
  // Speeding up (same sign, larger magnitude) uses the acceleration, anything
  // else the deceleration (falling back to the acceleration when only that is set).
  auto ramp = [dt](double cur, double to, double acc, double dec) {
    const bool faster = std::abs(to) > std::abs(cur) && cur * to >= 0;
    const double rate = faster ? acc : (dec > 0 ? dec : acc);
    if (rate <= 0) return to;
    const double step = rate * dt;
    return cur + std::clamp(to - cur, -step, step);
  };
  profile_.v_mps = ramp(profile_.v_mps, target.v_mps, limits_.accel_mps2, limits_.decel_mps2);
  profile_.w_radps = ramp(profile_.w_radps, target.w_radps, limits_.rotAccel_radps2, limits_.rotAccel_radps2);
  return profile_;
}

RobotConfig ArcosServerSession::config() const {
  RobotConfig c;
  c.type = cfg_.robotClass;
  c.subtype = cfg_.subclass;
  c.serial = "sim";
  c.name = cfg_.name;
  c.transVelTop_mmps = 2200;  // ARCOS maxima (PROTOCOLS.md §1)
  c.rotVelTop_degps = 500;
  c.transAccelTop_mmps2 = 2000;
  c.rotAccelTop_degps2 = 500;
  c.pwmMax = 1000;
  c.sipCycle_ms = static_cast<int>(std::lround(cfg_.sipPeriod_s * 1000));
  c.frontSonar = false;
  c.lowBattery_dV = 110;
  c.watchdog_ms = static_cast<int>(std::lround(cfg_.watchdog_s * 1000));
  c.transVelMax_mmps = static_cast<int>(std::lround(limits_.maxV_mps * 1000));
  c.rotVelMax_degps = static_cast<int>(std::lround(limits_.maxW_radps * 180 / M_PI));
  c.transAccel_mmps2 = static_cast<int>(std::lround(limits_.accel_mps2 * 1000));
  c.transDecel_mmps2 = static_cast<int>(std::lround(limits_.decel_mps2 * 1000));
  c.rotAccel_degps2 = c.rotDecel_degps2 = static_cast<int>(std::lround(limits_.rotAccel_radps2 * 180 / M_PI));
  return c;
}

robot::Bytes ArcosServerSession::makeSip(const Odometry& odom, const BumpState& bump) {
  Sip s;
  const double xu = std::lround(odom.pose.x_m * 1000.0 / f_.dist), yu = std::lround(odom.pose.y_m * 1000.0 / f_.dist);
  s.x = static_cast<std::uint16_t>(static_cast<long>(xu) & 0x7FFF);
  s.y = static_cast<std::uint16_t>(static_cast<long>(yu) & 0x7FFF);
  s.heading = static_cast<std::int16_t>(std::lround(wrapAngle(odom.pose.theta_rad) / f_.angle));
  // w = (R - L)/2 · DiffConvFactor (ARIA), so R, L = v ± w/DiffConvFactor.
  const double v = odom.twist.v_mps * 1000.0, half = odom.twist.w_radps / f_.diff;
  auto s16 = [](double x) { return static_cast<std::int16_t>(std::clamp(std::lround(x), -32767L, 32767L)); };
  s.leftVel = s16((v - half) / f_.vel);
  s.rightVel = s16((v + half) / f_.vel);
  s.battery_dV = 130;
  // PROTOCOLS.md: low byte bit 0 left stall, bits 1-7 rear bumpers; high byte
  // bit 0 right stall, bits 1-7 front bumpers (the middle segment is reported).
  s.stallBumpers = static_cast<std::uint16_t>((bump.stalled ? 0x0101u : 0u) | (bump.front ? 0x0800u : 0u) |
                                              (bump.rear ? 0x0008u : 0u));
  s.flags = static_cast<std::uint16_t>((enabled_ ? 1u : 0u) | (estop_ ? 1u << 5 : 0u));
  s.moving = std::abs(v) > 1 || std::abs(odom.twist.w_radps) > 0.01;
  const auto p = encodeSip(s);
  return encode(p.type, p.data);
}

}  // namespace sightline::sim
