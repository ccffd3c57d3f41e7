// ArcosSimServer: one Asio thread that accepts ARCOS clients on loopback,
// steps the physics at ~100 Hz and streams SIPs every 100 ms.
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>

#include <asio.hpp>

#include "sightline/sim/arcos_server.hpp"

namespace sightline::sim {

using asio::ip::tcp;

namespace {
// Pose `p` expressed in the frame whose origin is `o` (both in the odometry frame).
Pose2D relativeTo(const Pose2D& o, const Pose2D& p) {
  const double dx = p.x_m - o.x_m, dy = p.y_m - o.y_m, c = std::cos(o.theta_rad), s = std::sin(o.theta_rad);
  return {c * dx + s * dy, -s * dx + c * dy, wrapAngle(p.theta_rad - o.theta_rad)};
}
}  // namespace

struct ArcosSimServer::Impl {
  ArcosServerConfig cfg;
  std::shared_ptr<Simulation> sim;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::shared_ptr<tcp::socket> client;
  std::unique_ptr<ArcosServerSession> session;
  std::deque<robot::Bytes> outq;
  std::size_t outBytes = 0;
  bool writing = false;
  std::array<std::uint8_t, 2048> rbuf{};
  asio::steady_timer physicsTimer{io}, sipTimer{io};
  std::thread thread;
  std::uint16_t port = 0;
  Pose2D origin;
  bool wasMoving = false;
  std::chrono::steady_clock::time_point lastStep;

  mutable std::mutex m;  // the counters below, read from other threads
  bool connected = false, isRunning = false;
  int watchdogStops = 0, served = 0;

  static double now() { return monotonicSeconds(); }

  void accept() {
    acceptor.async_accept([this](const std::error_code& ec, tcp::socket s) {
      if (ec) {
        if (ec != asio::error::operation_aborted) accept();
        return;
      }
      if (client) {
        // One client per robot, like MobileSim: refuse the second.
        std::error_code e;
        s.close(e);
      } else {
        std::error_code e;
        s.set_option(tcp::no_delay(true), e);
        client = std::make_shared<tcp::socket>(std::move(s));
        session = std::make_unique<ArcosServerSession>(cfg);
        outq.clear();
        outBytes = 0;
        writing = false;
        {
          std::lock_guard lk(m);
          connected = true;
          ++served;
        }
        read(client);
      }
      accept();
    });
  }

  void dropClient() {
    if (!client) return;
    std::error_code e;
    client->close(e);
    client.reset();
    session.reset();
    outq.clear();
    outBytes = 0;
    sim->setCommand(Twist{});  // a client that goes away leaves the robot stopped
    std::lock_guard lk(m);
    connected = false;
  }

  void read(std::shared_ptr<tcp::socket> sock) {
    sock->async_read_some(asio::buffer(rbuf), [this, sock](const std::error_code& ec, std::size_t n) {
      if (sock != client) return;  // a dropped client's late completion
      if (ec) {
        dropClient();
        return;
      }
      session->onBytes(rbuf.data(), n, now());
      if (session->wantsOdometryReset()) origin = sim->odometry().pose;
      applyCommand();
      send(session->takeOutgoing());
      read(sock);
    });
  }

  void send(robot::Bytes b) {
    if (b.empty() || !client) return;
    if (outBytes + b.size() > 64 * 1024) return;  // client not reading: drop rather than grow
    outBytes += b.size();
    outq.push_back(std::move(b));
    if (!writing) writeNext();
  }

  void writeNext() {
    writing = true;
    auto sock = client;
    asio::async_write(*sock, asio::buffer(outq.front()), [this, sock](const std::error_code& ec, std::size_t) {
      if (sock != client) return;
      outBytes -= outq.front().size();
      outq.pop_front();
      if (ec) {
        dropClient();
        return;
      }
      if (outq.empty())
        writing = false;
      else
        writeNext();
    });
  }

  void applyCommand() {
    const double t = now();
    Twist cmd;
    if (session) {
      cmd = session->profiledCommand(t);  // SETV/SETRV clamp, SETA/SETRA ramp
      if (session->watchdogExpired(t) && wasMoving) {
        std::lock_guard lk(m);
        ++watchdogStops;
      }
    }
    wasMoving = cmd.v_mps != 0 || cmd.w_radps != 0;
    sim->setCommand(cmd);
  }

  void physicsTick() {
    physicsTimer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(cfg.physicsPeriod_s)));
    physicsTimer.async_wait([this](const std::error_code& ec) {
      if (ec) return;
      applyCommand();  // also enforces the watchdog between packets
      const auto t = std::chrono::steady_clock::now();
      const double dt = std::min(std::chrono::duration<double>(t - lastStep).count(), 0.05);
      lastStep = t;
      if (cfg.stepPhysics && dt > 0) sim->step(dt);
      physicsTick();
    });
  }

  void sipTick() {
    sipTimer.expires_after(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(cfg.sipPeriod_s)));
    sipTimer.async_wait([this](const std::error_code& ec) {
      if (ec) return;
      if (session && session->open()) {
        Odometry o = sim->odometry();
        o.pose = relativeTo(origin, o.pose);
        send(session->makeSip(o, sim->bumpState()));
      }
      sipTick();
    });
  }
};

ArcosSimServer::ArcosSimServer(std::shared_ptr<Simulation> sim, ArcosServerConfig cfg)
    : sim_(std::move(sim)), impl_(std::make_unique<Impl>()) {
  impl_->cfg = std::move(cfg);
  impl_->sim = sim_;
}

ArcosSimServer::~ArcosSimServer() { stop(); }

bool ArcosSimServer::start(std::string& error) {
  stop();
  auto& d = *impl_;
  std::error_code ec;
  const tcp::endpoint ep(asio::ip::address_v4::loopback(), d.cfg.port);  // loopback only
  d.io.restart();
  d.acceptor = tcp::acceptor(d.io);
  d.acceptor.open(ep.protocol(), ec);
  if (!ec) d.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) d.acceptor.bind(ep, ec);
  if (!ec) d.acceptor.listen(4, ec);
  if (ec) {
    error = "cannot listen on 127.0.0.1:" + std::to_string(d.cfg.port) + ": " + ec.message();
    std::error_code e2;
    d.acceptor.close(e2);
    return false;
  }
  d.port = d.acceptor.local_endpoint(ec).port();
  d.lastStep = std::chrono::steady_clock::now();
  d.accept();
  d.physicsTick();
  d.sipTick();
  {
    std::lock_guard lk(d.m);
    d.isRunning = true;
  }
  d.thread = std::thread([&d] {
    auto work = asio::make_work_guard(d.io);
    d.io.run();
  });
  return true;
}

void ArcosSimServer::stop() {
  auto& d = *impl_;
  if (!d.thread.joinable()) return;
  asio::post(d.io, [&d] {
    std::error_code e;
    d.acceptor.close(e);
    d.physicsTimer.cancel();
    d.sipTimer.cancel();
    d.dropClient();
  });
  // Give the posted clean-up a moment, then stop regardless.
  for (int i = 0; i < 50; ++i) {
    {
      std::lock_guard lk(d.m);
      if (!d.connected) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  d.io.stop();
  d.thread.join();
  d.client.reset();
  d.session.reset();
  sim_->setCommand(Twist{});
  std::lock_guard lk(d.m);
  d.isRunning = false;
  d.connected = false;
}

bool ArcosSimServer::running() const {
  std::lock_guard lk(impl_->m);
  return impl_->isRunning;
}
std::uint16_t ArcosSimServer::port() const { return impl_->port; }
std::string ArcosSimServer::uri() const { return "tcp://127.0.0.1:" + std::to_string(impl_->port); }
bool ArcosSimServer::clientConnected() const {
  std::lock_guard lk(impl_->m);
  return impl_->connected;
}
int ArcosSimServer::watchdogStops() const {
  std::lock_guard lk(impl_->m);
  return impl_->watchdogStops;
}
int ArcosSimServer::clientsServed() const {
  std::lock_guard lk(impl_->m);
  return impl_->served;
}

}  // namespace sightline::sim
