#include "sightline/robot/line_protocol.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace sightline::robot {
namespace line {

std::pair<int, int> wheelTicksPerStep(const Twist& t, const LineConfig& c) {
  const double vl = t.v_mps - t.w_radps * c.trackWidth_m / 2.0;
  const double vr = t.v_mps + t.w_radps * c.trackWidth_m / 2.0;
  const double k = c.ticksPerRev / (2.0 * M_PI * c.wheelRadius_m) / c.pidRate_hz;  // ticks per metre per step
  auto conv = [&](double v) {
    const double ticks = v * k;
    if (!std::isfinite(ticks)) return 0;
    return static_cast<int>(std::lround(std::clamp(ticks, -30000.0, 30000.0)));
  };
  return {conv(vl), conv(vr)};
}

std::string encodeMotor(const Twist& t, const LineConfig& c) {
  const auto [l, r] = wheelTicksPerStep(t, c);
  return "m " + std::to_string(l) + " " + std::to_string(r) + "\r";
}

void LineReceiver::feed(const std::uint8_t* p, std::size_t n, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < n; ++i) {
    const char c = static_cast<char>(p[i]);
    if (c == '\r' || c == '\n') {
      if (!overflow_ && !cur_.empty()) out.push_back(cur_);
      cur_.clear();
      overflow_ = false;
      continue;
    }
    if (!overflow_ && cur_.size() >= kMaxLineBytes) {
      overflow_ = true;
      ++dropped_;
      cur_.clear();
    }
    if (!overflow_) cur_.push_back(c);
  }
}

namespace {
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t') {
      if (!cur.empty()) w.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) w.push_back(cur);
  return w;
}
std::optional<long long> toInt(const std::string& s) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}
}  // namespace

std::optional<std::pair<long long, long long>> parseEncoders(const std::string& line) {
  const auto w = words(line);
  if (w.size() != 2) return std::nullopt;
  const auto l = toInt(w[0]), r = toInt(w[1]);
  if (!l || !r) return std::nullopt;
  return std::make_pair(*l, *r);
}

std::optional<long long> parseSingleInt(const std::string& line) {
  const auto w = words(line);
  if (w.size() != 1) return std::nullopt;
  return toInt(w[0]);
}

Odometry EncoderOdometry::update(long long left, long long right, double t_s, const LineConfig& c) {
  odom_.t_s = t_s;
  if (!have_) {
    have_ = true;
  } else {
    // Counts are whatever the board (or line noise) sent: a difference that
    // does not fit in 64 bits is a reset too, not undefined behaviour.
    long long dl = 0, dr = 0;
    const bool overflow = __builtin_sub_overflow(left, lastL_, &dl) || __builtin_sub_overflow(right, lastR_, &dr);
    const long long maxTicks = static_cast<long long>(c.ticksPerRev) * 50;
    if (overflow || dl > maxTicks || dl < -maxTicks || dr > maxTicks || dr < -maxTicks) {
      odom_.twist = {};  // board reset or garbage: re-base
    } else {
      const double mPerTick = 2.0 * M_PI * c.wheelRadius_m / c.ticksPerRev;
      const double sl = dl * mPerTick, sr = dr * mPerTick;
      const double ds = (sl + sr) / 2.0, dth = (sr - sl) / c.trackWidth_m;
      const double mid = odom_.pose.theta_rad + dth / 2.0;  // midpoint integration
      odom_.pose.x_m += ds * std::cos(mid);
      odom_.pose.y_m += ds * std::sin(mid);
      odom_.pose.theta_rad = wrapAngle(odom_.pose.theta_rad + dth);
      const double dt = t_s - lastT_;
      if (dt > 1e-4) odom_.twist = {ds / dt, dth / dt};
    }
  }
  lastL_ = left;
  lastR_ = right;
  lastT_ = t_s;
  return odom_;
}

}  // namespace line

LineProtocolSession::LineProtocolSession(LineConfig cfg) : cfg_(cfg) {}

void LineProtocolSession::send(const std::string& s, double) { out_.emplace_back(s.begin(), s.end()); }

void LineProtocolSession::start(double now_s) {
  rx_ = {};
  integ_.reset();
  odom_.reset();
  out_.clear();
  cmd_ = {};
  lastPacket_ = -1;
  baud_ = 0;
  lastGarbled_ = distrustUntil_ = -1e9;
  lastMotor_ = lastPoll_ = -1e9;
  phase_ = Phase::Waiting;
  phaseStart_ = now_s;
}

void LineProtocolSession::onBytes(const std::uint8_t* p, std::size_t n, double now_s) {
  std::vector<std::string> lines;
  rx_.feed(p, n, lines);
  for (const auto& l : lines) {
    if (phase_ == Phase::Checking) {
      if (const auto b = line::parseSingleInt(l); b && *b > 0) {
        baud_ = *b;
        lastPacket_ = now_s;
        send("r\r", now_s);  // encoders to zero: odometry starts at the origin
        phase_ = Phase::Ready;
        lastPoll_ = -1e9;
      }
      continue;
    }
    if (phase_ != Phase::Ready) continue;
    const auto e = line::parseEncoders(l);
    if (!e && l != "OK") {
      if (!line::parseSingleInt(l)) onGarbled(now_s);  // one integer: a late answer to a repeated "b"
      continue;
    }
    if (distrusted(now_s)) continue;  // it may be a garbled reply that happens to parse
    lastPacket_ = now_s;
    if (e) odom_ = integ_.update(e->first, e->second, now_s, cfg_);
  }
}

void LineProtocolSession::onGarbled(double now_s) {
  ++garbled_;
  if (cfg_.garbleWindow_s > 0 && now_s - lastGarbled_ <= cfg_.garbleWindow_s) {
    // Distrust begins: stop the board now, not at the link's hold timeout. The
    // command is kept and resumes (keep-alive) once the replies are clean again.
    if (!distrusted(now_s) && (cmd_.v_mps != 0 || cmd_.w_radps != 0)) {
      send("m 0 0\r", now_s);
      lastMotor_ = now_s;
    }
    distrustUntil_ = now_s + cfg_.garbleWindow_s;
  }
  lastGarbled_ = now_s;
}

bool LineProtocolSession::distrusted(double now_s) const { return now_s < distrustUntil_; }

void LineProtocolSession::tick(double now_s) {
  switch (phase_) {
    case Phase::Waiting:
      if (now_s - phaseStart_ >= cfg_.startupWait_s) {
        send("b\r", now_s);
        phase_ = Phase::Checking;
        phaseStart_ = now_s;
      }
      return;
    case Phase::Checking:
      if (now_s - phaseStart_ > cfg_.replyTimeout_s) {
        send("b\r", now_s);
        phaseStart_ = now_s;
      }
      return;
    case Phase::Ready:
      if (distrusted(now_s)) return;  // nothing a corrupted byte could turn into a motion command
      if (now_s - lastPoll_ >= cfg_.pollPeriod_s) {
        send("e\r", now_s);
        lastPoll_ = now_s;
      }
      if ((cmd_.v_mps != 0 || cmd_.w_radps != 0) && now_s - lastMotor_ >= cfg_.keepAlive_s) {
        send(line::encodeMotor(cmd_, cfg_), now_s);
        lastMotor_ = now_s;
      }
      return;
    default: return;
  }
}

void LineProtocolSession::setCommand(const Twist& cmd, double now_s) {
  if (phase_ != Phase::Ready) return;
  if (!std::isfinite(cmd.v_mps) || !std::isfinite(cmd.w_radps)) return;
  if (cmd == cmd_ && lastMotor_ > -1e8) return;
  cmd_ = cmd;
  // Distrusted: a stop is still sent (the board's own stop is 2 s away), motion waits.
  if (distrusted(now_s) && (cmd.v_mps != 0 || cmd.w_radps != 0)) return;
  send(line::encodeMotor(cmd_, cfg_), now_s);
  lastMotor_ = now_s;
}

void LineProtocolSession::estop(double now_s) {
  cmd_ = {};
  if (phase_ == Phase::Ready) send("m 0 0\r", now_s);  // stops at once
}

void LineProtocolSession::beginClose(double now_s) {
  if (phase_ == Phase::Ready) send("m 0 0\r", now_s);
  cmd_ = {};
  phase_ = Phase::Closing;
}

void LineProtocolSession::finishClose(double) { phase_ = Phase::Idle; }

std::vector<Bytes> LineProtocolSession::takeOutgoing() {
  std::vector<Bytes> o;
  o.swap(out_);
  return o;
}

void LineProtocolSession::fillStatus(RobotStatus& s) const {
  s.robotName = "ros_arduino_bridge";
  s.motorsEnabled = phase_ == Phase::Ready;
  static const char* names[] = {"idle", "waiting for board reset", "checking (b)", "ready", "closing"};
  s.detail = std::string("line ") + names[static_cast<int>(phase_)];
  if (garbled_ > 0) s.detail += " (" + std::to_string(garbled_) + " garbled reply lines)";
  if (rx_.droppedLines() > 0)
    s.detail += " (" + std::to_string(rx_.droppedLines()) + " reply lines over " + std::to_string(line::kMaxLineBytes) +
                " bytes discarded)";
}

}  // namespace sightline::robot
