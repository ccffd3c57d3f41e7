#include "sightline/pipeline/control_loop.hpp"

#include <chrono>

namespace sightline {

ControlLoop::ControlLoop(double rate_hz) : period_s_(1.0 / std::max(1.0, rate_hz)) {}
ControlLoop::~ControlLoop() { stop(); }

void ControlLoop::setLink(std::shared_ptr<RobotLink> link) {
  // The connection the link has now is the baseline; later epochs are reconnections.
  const std::uint64_t epoch = link ? link->status().connectEpoch : 0;
  std::lock_guard lk(m_);
  link_ = std::move(link);
  lastEpoch_ = epoch;
  odometry_.clear();  // another robot's odometry frame
  arbiter_.forgetCommands();  // a new robot never inherits an old command
}
std::shared_ptr<RobotLink> ControlLoop::link() const {
  std::lock_guard lk(m_);
  return link_;
}

void ControlLoop::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void ControlLoop::stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  thread_.join();
  std::shared_ptr<RobotLink> l = link();
  if (l) l->sendVelocity({});
}

void ControlLoop::run() {
  auto next = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period_s_));
  while (!stop_) {
    tick(monotonicSeconds());
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // never try to catch up with a burst
    std::this_thread::sleep_until(next);
  }
}

ArbiterOutput ControlLoop::tick(double now_s) {
  std::shared_ptr<RobotLink> l;
  ArbiterOutput out;
  {
    std::lock_guard lk(m_);
    l = link_;
  }
  // Status outside our lock: a link may block briefly on its own.
  const RobotStatus st = l ? l->status() : RobotStatus{};
  if (l && !st.odometryStale) {
    if (auto o = l->latestOdometry()) odometry_.push(*o);  // older or repeated samples are ignored
  }
  {
    std::lock_guard lk(m_);
    if (l && st.connectEpoch != lastEpoch_) {
      // (Re)connected: no stale command is replayed; nothing moves until commanded again.
      arbiter_.forgetCommands();
      lastEpoch_ = st.connectEpoch;
    }
    out = arbiter_.update(now_s);
    const bool contact = l && (st.bumped || st.stalled);
    Twist rec;
    if (arbiter_.mode() == DriveMode::Autonomous && out.reason == "autonomous" &&
        recovery_.update(contact, last_.command, turnAway_, now_s, rec)) {
      out.command = rec;  // the planner's command is overridden until the recovery ends
      out.reason = recovery_.describe();
    } else if (arbiter_.mode() != DriveMode::Autonomous) {
      recovery_.reset();
      // Assisted: after a contact, forward motion stays refused until the
      // operator stops asking for it (lets go or reverses): no pushing on.
      if (arbiter_.mode() != DriveMode::Assisted || out.command.v_mps <= 0) assistContact_ = false;
      if (contact && arbiter_.mode() == DriveMode::Assisted) assistContact_ = true;
      if (assistContact_ && out.command.v_mps > 0) {
        out.command.v_mps = 0;
        out.reason = "assisted (contact: no forward until released)";
      }
    }
    if (l && st.state != LinkState::Connected && out.command != Twist{}) {
      out.command = {};
      out.reason = std::string("link ") + toString(st.state);
    }
    last_ = out;
  }
  if (l) l->sendVelocity(out.command);
  return out;
}

void ControlLoop::setMode(DriveMode m) {
  std::lock_guard lk(m_);
  arbiter_.setMode(m);
  recovery_.reset();
}
DriveMode ControlLoop::mode() const {
  std::lock_guard lk(m_);
  return arbiter_.mode();
}
void ControlLoop::operatorCommand(const Twist& t) { operatorCommand(t, monotonicSeconds()); }
void ControlLoop::operatorCommand(const Twist& t, double now_s) {
  std::lock_guard lk(m_);
  arbiter_.operatorCommand(t, now_s);
}
void ControlLoop::engageEstop() {
  std::lock_guard lk(m_);
  arbiter_.engageEstop();
}
EstopState ControlLoop::releaseEstop() {
  std::lock_guard lk(m_);
  return arbiter_.releaseEstop();
}
bool ControlLoop::estopped() const {
  std::lock_guard lk(m_);
  return arbiter_.estopped();
}
EstopState ControlLoop::estopState() const {
  std::lock_guard lk(m_);
  return arbiter_.estopState();
}
BumpRecovery::Phase ControlLoop::recoveryPhase() const {
  std::lock_guard lk(m_);
  return recovery_.phase();
}
int ControlLoop::recoveries() const {
  std::lock_guard lk(m_);
  return recovery_.recoveries();
}
void ControlLoop::setLimits(const Arbiter::Limits& l) {
  std::lock_guard lk(m_);
  arbiter_.setLimits(l);
}
void ControlLoop::perceptionResult(const FrameResult& r) {
  std::lock_guard lk(m_);
  // Stamped with the frame's capture time so a stalled pipeline goes stale.
  if (r.assist.valid) arbiter_.perceptionCommand(r.plannerCommand, r.assist, r.frame.t_s);
  else arbiter_.perceptionCommand(r.plannerCommand, r.brakeScale, r.frame.t_s);
  turnAway_ = r.planner.freerSide;
}
std::optional<Odometry> ControlLoop::odometryAt(double t_s) const { return odometry_.at(t_s); }

ArbiterOutput ControlLoop::lastOutput() const {
  std::lock_guard lk(m_);
  return last_;
}

}  // namespace sightline
