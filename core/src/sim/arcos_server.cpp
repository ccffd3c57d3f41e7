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
    case STOP: v_mps_ = w_radps_ = 0; break;
    case ESTOP:
      v_mps_ = w_radps_ = 0;
      estop_ = true;
      break;
    case SETO: resetOdom_ = true; break;
    default: break;  // SETA, SONAR, CONFIG, ...: accepted, no effect in the simulator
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

robot::Bytes ArcosServerSession::makeSip(const Odometry& odom, bool colliding) {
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
  if (colliding) s.stallBumpers = 0x0101 | 0x0200;  // both wheels stalled, front bumper
  s.flags = static_cast<std::uint16_t>((enabled_ ? 1u : 0u) | (estop_ ? 1u << 5 : 0u));
  s.moving = std::abs(v) > 1 || std::abs(odom.twist.w_radps) > 0.01;
  const auto p = encodeSip(s);
  return encode(p.type, p.data);
}

}  // namespace sightline::sim
