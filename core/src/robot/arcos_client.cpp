#include "sightline/robot/arcos_client.hpp"

#include <cmath>
#include <utility>

namespace sightline::robot {
namespace {
constexpr double kStopRepeat_s = 0.5, kStopRepeatPeriod_s = 0.1;  // a new stop, sent again (see tick)
}

using namespace arcos;

const char* toString(ArcosClientSession::Phase p) {
  switch (p) {
    case ArcosClientSession::Phase::Idle: return "idle";
    case ArcosClientSession::Phase::Sync0: return "sync0";
    case ArcosClientSession::Phase::Sync1: return "sync1";
    case ArcosClientSession::Phase::Sync2: return "sync2";
    case ArcosClientSession::Phase::Opening: return "opening";
    case ArcosClientSession::Phase::Ready: return "ready";
    case ArcosClientSession::Phase::Closing: return "closing";
  }
  return "?";
}

ArcosClientSession::ArcosClientSession(ArcosClientConfig cfg) : cfg_(cfg) {}

void ArcosClientSession::send(Bytes b, double now_s) {
  out_.push_back(std::move(b));
  lastSent_ = now_s;
}

void ArcosClientSession::start(double now_s) {
  rx_.reset();
  integ_.reset();
  sip_.reset();
  odom_.reset();
  out_.clear();
  info_ = {};
  cmd_ = {};
  sentMotion_ = false;
  stopRepeatUntil_ = -1;
  lastPacket_ = -1;
  restarts_ = 0;
  config_.reset();
  baud_ = cfg_.initialBaud;  // a new connection opens the port at the initial speed again
  baudStep_ = BaudStep::None;
  baudRequest_.reset();
  phase_ = Phase::Sync0;
  phaseStart_ = now_s;
  send(encodeCommand(SYNC0), now_s);
}

void ArcosClientSession::restartSync(double now_s) {
  ++restarts_;
  rx_.reset();
  phase_ = Phase::Sync0;
  phaseStart_ = now_s;
  send(encodeCommand(SYNC0), now_s);
}

void ArcosClientSession::onBytes(const std::uint8_t* p, std::size_t n, double now_s) {
  std::vector<Packet> pk;
  rx_.feed(p, n, pk);
  for (const auto& k : pk) onPacket(k, now_s);
}

void ArcosClientSession::onPacket(const Packet& p, double now_s) {
  const bool isSip = p.type == kSipStopped || p.type == kSipMoving;
  switch (phase_) {
    case Phase::Idle:
    case Phase::Closing: return;
    case Phase::Sync0:
    case Phase::Sync1:
    case Phase::Sync2: {
      if (isSip) {
        // Still open from an earlier client: close it and start over.
        send(encodeCommand(CLOSE), now_s);
        restartSync(now_s);
        return;
      }
      const std::uint8_t expect = phase_ == Phase::Sync0 ? SYNC0 : phase_ == Phase::Sync1 ? SYNC1 : SYNC2;
      if (p.type != expect) {  // out of order reply
        restartSync(now_s);
        return;
      }
      lastPacket_ = now_s;
      if (phase_ == Phase::Sync0) {
        phase_ = Phase::Sync1;
        phaseStart_ = now_s;
        send(encodeCommand(SYNC1), now_s);
      } else if (phase_ == Phase::Sync1) {
        phase_ = Phase::Sync2;
        phaseStart_ = now_s;
        send(encodeCommand(SYNC2), now_s);
      } else {
        info_ = parseSync2(p).value_or(SyncInfo{"?", "", ""});
        factors_ = factorsForSubclass(info_.subclass);
        phase_ = Phase::Opening;
        phaseStart_ = now_s;
        send(encodeCommand(OPEN), now_s);
        send(encodeInt(ENABLE, 1), now_s);
        if (cfg_.maxAccel_mmps2 > 0) {
          send(encodeInt(SETA, cfg_.maxAccel_mmps2), now_s);
          send(encodeInt(SETA, -cfg_.maxAccel_mmps2), now_s);
        }
        if (cfg_.maxVel_mmps > 0) send(encodeInt(SETV, cfg_.maxVel_mmps), now_s);
        if (cfg_.maxRotVel_degps > 0) send(encodeInt(SETRV, cfg_.maxRotVel_degps), now_s);
        // After the limits, so the config packet reports them as the robot applied them.
        if (cfg_.requestConfig) send(encodeInt(CONFIG, 1), now_s);
      }
      return;
    }
    case Phase::Opening:
    case Phase::Ready: {
      // Heard at the new speed. The guard skips a packet that was already on its
      // way at the old speed when the port switched.
      if (baudStep_ == BaudStep::Switching && now_s >= baudSwitchedAt_ + 0.02) baudStep_ = BaudStep::Done;
      if (!isSip) {
        if (p.type == SYNC0 || p.type == SYNC1 || p.type == SYNC2) return;  // late sync echoes
        lastPacket_ = now_s;  // config and other packets still show the robot is alive
        if (auto c = decodeConfig(p)) config_ = std::move(c);
        return;
      }
      const auto sip = decodeSip(p);
      if (!sip) return;
      lastPacket_ = now_s;
      sip_ = sip;
      odom_ = integ_.update(*sip, factors_, now_s);
      if (phase_ != Phase::Opening) return;
      // Serial speed-up once the robot is open and streaming (PROTOCOLS.md §1 step 5):
      // HOSTBAUD, switch the port, PULSE, revert if nothing arrives at the new speed.
      const auto code = hostBaudCode(cfg_.hostBaud);
      if (baudStep_ == BaudStep::None && cfg_.initialBaud > 0 && code && cfg_.hostBaud != baud_) {
        send(encodeInt(HOSTBAUD, *code), now_s);
        baudRequest_ = cfg_.hostBaud;
        baudStep_ = BaudStep::Requested;
        return;
      }
      if (baudStep_ == BaudStep::None || baudStep_ == BaudStep::Done || baudStep_ == BaudStep::Failed)
        phase_ = Phase::Ready;
      return;
    }
  }
}

void ArcosClientSession::sendMotion(double now_s) {
  if (cfg_.useVel2) {
    // Wheel speeds from (v, w): w = (r - l)/2 * DiffConvFactor (ARIA).
    const double v = cmd_.v_mps * 1000.0, half = cmd_.w_radps / factors_.diff;
    const double div = factors_.vel2Divisor * factors_.vel;
    send(encodeVel2(static_cast<int>(std::lround((v + half) / div)), static_cast<int>(std::lround((v - half) / div))),
         now_s);
  } else {
    send(encodeInt(VEL, static_cast<int>(std::lround(cmd_.v_mps * 1000.0))), now_s);
    send(encodeInt(RVEL, static_cast<int>(std::lround(cmd_.w_radps * 180.0 / M_PI))), now_s);
  }
  sentMotion_ = true;
}

void ArcosClientSession::setCommand(const Twist& cmd, double now_s) {
  if (phase_ != Phase::Ready && phase_ != Phase::Opening) return;
  if (!std::isfinite(cmd.v_mps) || !std::isfinite(cmd.w_radps)) return;
  const bool changed = !(cmd == cmd_) || !sentMotion_;
  cmd_ = cmd;
  if (!changed) return;
  sendMotion(now_s);
  if (cmd_.v_mps == 0 && cmd_.w_radps == 0) stopRepeatUntil_ = now_s + kStopRepeat_s;
}

void ArcosClientSession::estop(double now_s) {
  cmd_ = {};
  if (phase_ == Phase::Ready || phase_ == Phase::Opening) send(encodeCommand(ESTOP), now_s);
}

void ArcosClientSession::tick(double now_s) {
  switch (phase_) {
    case Phase::Sync0:
    case Phase::Sync1:
    case Phase::Sync2:
      if (now_s - phaseStart_ > cfg_.syncTimeout_s) restartSync(now_s);
      return;
    case Phase::Opening:
    case Phase::Ready:
      if (baudStep_ == BaudStep::Switching && now_s > baudDeadline_) {
        // Nothing at the new speed: go back to the initial one (the robot
        // keeps its speed if it never switched).
        baudRequest_ = cfg_.initialBaud;
        baudStep_ = BaudStep::Reverting;
        return;
      }
      // ARIA repeats the motion command while moving and sends PULSE otherwise.
      // A stop is repeated too, every 0.1 s for its first 0.5 s: over UDP a
      // lost VEL 0 left the robot driving on the PULSEs that followed (issue
      // 12, link faults on datagrams); the robot's watchdog never fired.
      if (now_s < stopRepeatUntil_ && now_s - lastSent_ >= kStopRepeatPeriod_s)
        sendMotion(now_s);
      else if (now_s - lastSent_ >= cfg_.keepAlive_s) {
        if (cmd_.v_mps != 0 || cmd_.w_radps != 0)
          sendMotion(now_s);
        else
          send(encodeCommand(PULSE), now_s);
      }
      return;
    default: return;
  }
}

void ArcosClientSession::beginClose(double now_s) {
  if (phase_ == Phase::Idle || phase_ == Phase::Closing) return;
  if (phase_ == Phase::Ready || phase_ == Phase::Opening) {
    cmd_ = {};
    sendMotion(now_s);
    send(encodeInt(ENABLE, 0), now_s);
  }
  phase_ = Phase::Closing;
}

void ArcosClientSession::finishClose(double now_s) {
  if (phase_ != Phase::Closing) return;
  send(encodeCommand(CLOSE), now_s);
  phase_ = Phase::Idle;
}

std::vector<Bytes> ArcosClientSession::takeOutgoing() {
  std::vector<Bytes> o;
  o.swap(out_);
  return o;
}

std::optional<int> ArcosClientSession::takeBaudRequest() { return std::exchange(baudRequest_, std::nullopt); }

void ArcosClientSession::onBaudChanged(int baud, bool ok, double now_s) {
  if (baudStep_ != BaudStep::Requested && baudStep_ != BaudStep::Reverting) return;
  const bool reverting = baudStep_ == BaudStep::Reverting;
  if (ok) {
    baud_ = baud;
    rx_.reset();  // bytes around the switch are garbage
  }
  if (reverting || !ok) {
    baudStep_ = BaudStep::Failed;
  } else {
    baudStep_ = BaudStep::Switching;
    baudSwitchedAt_ = now_s;
    baudDeadline_ = now_s + cfg_.baudSwitchTimeout_s;
  }
  send(encodeCommand(PULSE), now_s);
}

void ArcosClientSession::fillStatus(RobotStatus& s) const {
  s.robotName = info_.name;
  s.robotClass = info_.robotClass;
  s.robotSubclass = info_.subclass;
  if (sip_) {
    s.battery_v = sip_->battery_dV / 10.0;
    s.motorsEnabled = sip_->motorsOn();
    s.stalled = sip_->leftStall() || sip_->rightStall();
    s.bumpedFront = sip_->frontBumped();
    s.bumpedRear = sip_->rearBumped();
    s.bumped = s.bumpedFront || s.bumpedRear;
    s.estopped = sip_->estopped();
  }
  if (config_) s.watchdog_ms = config_->watchdog_ms;
  s.serialBaud = baud_;
  s.detail = std::string("arcos ") + toString(phase_);
  if (baudStep_ == BaudStep::Failed) s.detail += " (serial speed-up to " + std::to_string(cfg_.hostBaud) + " failed)";
}

}  // namespace sightline::robot
