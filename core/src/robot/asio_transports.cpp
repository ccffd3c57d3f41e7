// TCP, WebSocket and UDP transports over standalone Asio. Each open() connects
// synchronously with a deadline on the calling thread; once connected, one
// I/O thread per transport runs the reads and the queued writes.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <random>
#include <thread>

#include <asio.hpp>

#include "sightline/robot/tcp_transport.hpp"
#include "sightline/robot/udp_transport.hpp"
#include "sightline/robot/websocket_codec.hpp"
#include "sightline/robot/websocket_transport.hpp"

namespace sightline::robot {

using asio::ip::tcp;
using asio::ip::udp;

namespace {

constexpr double kHandshakeReplyTimeout_s = 1.0;  // WebSocket upgrade reply, once connected
constexpr std::size_t kMaxQueued = 1 << 20;  // bytes waiting to be written; beyond it writes are refused

// Runs handlers on the calling thread until `done` or the deadline.
bool runUntil(asio::io_context& io, const bool& done, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  io.restart();
  while (!done) {
    if (io.run_one_until(deadline) == 0) break;
  }
  return done;
}

// Cancels whatever is pending and runs the aborted handlers so none outlives its captures.
template <class Sock>
void abandon(asio::io_context& io, Sock& s) {
  std::error_code ec;
  s.close(ec);
  io.restart();
  io.run();
}

std::string endpointText(const std::string& host, std::uint16_t port) { return host + ":" + std::to_string(port); }

// A connected byte stream with its own I/O thread (shared by TCP and WebSocket).
struct StreamCore {
  std::string host;
  std::uint16_t port = 0;
  double timeout_s = 3.0;

  std::unique_ptr<asio::io_context> io;
  std::unique_ptr<tcp::socket> sock;
  std::thread thread;

  mutable std::mutex m;
  TransportState st = TransportState::Closed;
  std::string err;
  std::atomic<bool> closing{false};
  std::size_t queued = 0;
  std::deque<Bytes> q;  // I/O thread only
  bool writing = false;  // I/O thread only
  std::array<std::uint8_t, 4096> rbuf{};

  std::function<void(const std::uint8_t*, std::size_t)> onData;  // I/O thread
  std::function<void(const std::string&)> onDrop;                 // I/O thread

  std::string connect() {
    io = std::make_unique<asio::io_context>();
    sock = std::make_unique<tcp::socket>(*io);
    tcp::resolver res(*io);
    bool done = false;
    std::error_code result;
    res.async_resolve(host, std::to_string(port), [&](const std::error_code& ec, tcp::resolver::results_type r) {
      if (ec) {
        result = ec;
        done = true;
        return;
      }
      asio::async_connect(*sock, r, [&](const std::error_code& ec2, const tcp::endpoint&) {
        result = ec2;
        done = true;
      });
    });
    if (!runUntil(*io, done, timeout_s)) {
      res.cancel();
      abandon(*io, *sock);
      return "timed out connecting to " + endpointText(host, port);
    }
    if (result) return "cannot connect to " + endpointText(host, port) + ": " + result.message();
    std::error_code ec;
    sock->set_option(tcp::no_delay(true), ec);
    return "";
  }

  // Synchronous helpers for a handshake, before start().
  std::string writeAllSync(const std::string& s) {
    bool done = false;
    std::error_code result;
    asio::async_write(*sock, asio::buffer(s), [&](const std::error_code& ec, std::size_t) {
      result = ec;
      done = true;
    });
    if (!runUntil(*io, done, timeout_s)) {
      abandon(*io, *sock);
      return "timed out writing to " + endpointText(host, port);
    }
    return result ? "write failed: " + result.message() : "";
  }
  std::string readUntilSync(asio::streambuf& sb, const std::string& delim, double wait_s) {
    bool done = false;
    std::error_code result;
    asio::async_read_until(*sock, sb, delim, [&](const std::error_code& ec, std::size_t) {
      result = ec;
      done = true;
    });
    if (!runUntil(*io, done, wait_s)) {
      abandon(*io, *sock);
      return "timed out waiting for the server's reply from " + endpointText(host, port);
    }
    if (result == asio::error::not_found)  // the streambuf's max_size was reached first
      return "the server's reply from " + endpointText(host, port) + " has no end within " +
             std::to_string(sb.max_size()) + " bytes";
    return result ? "reading the server's reply failed: " + result.message() : "";
  }

  void start() {
    {
      std::lock_guard lk(m);
      st = TransportState::Open;
      err.clear();
      queued = 0;
    }
    io->restart();
    readLoop();
    thread = std::thread([this] {
      auto work = asio::make_work_guard(*io);
      io->run();
    });
  }

  void readLoop() {
    sock->async_read_some(asio::buffer(rbuf), [this](const std::error_code& ec, std::size_t n) {
      if (ec) {
        drop(ec == asio::error::eof ? "peer closed the connection" : ec.message());
        return;
      }
      if (onData) onData(rbuf.data(), n);
      if (sock->is_open()) readLoop();
    });
  }

  void drop(const std::string& why) {
    if (closing) return;
    {
      std::lock_guard lk(m);
      if (st != TransportState::Open) return;
      st = TransportState::Closed;
      err = why;
    }
    std::error_code ec;
    sock->close(ec);
    if (onDrop) onDrop(why);
  }

  bool post(Bytes b) {
    std::lock_guard lk(m);
    if (st != TransportState::Open || closing) return false;
    if (queued + b.size() > kMaxQueued) return false;
    queued += b.size();
    asio::post(*io, [this, b = std::move(b)]() mutable {
      q.push_back(std::move(b));
      if (!writing) writeNext();
    });
    return true;
  }

  void writeNext() {
    writing = true;
    asio::async_write(*sock, asio::buffer(q.front()), [this](const std::error_code& ec, std::size_t) {
      {
        std::lock_guard lk(m);
        queued -= std::min(queued, q.front().size());
      }
      q.pop_front();
      if (ec) {
        writing = false;
        q.clear();
        drop("write failed: " + ec.message());
        return;
      }
      if (q.empty())
        writing = false;
      else
        writeNext();
    });
  }

  void close() {
    {
      std::lock_guard lk(m);  // post() checks `closing` under the same lock
      closing = true;
    }
    if (io) {
      // Let queued writes go out briefly (e.g. ARCOS CLOSE) before stopping.
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
      while (std::chrono::steady_clock::now() < until) {
        {
          std::lock_guard lk(m);
          if (queued == 0 || st != TransportState::Open) break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      asio::post(*io, [this] {
        std::error_code ec;
        sock->shutdown(tcp::socket::shutdown_both, ec);
        sock->close(ec);
      });
      io->stop();
    }
    if (thread.joinable()) thread.join();
    sock.reset();
    io.reset();
    q.clear();
    writing = false;
    {
      std::lock_guard lk(m);
      st = TransportState::Closed;
      queued = 0;
    }
    closing = false;
  }

  void fail(const std::string& why) {
    std::lock_guard lk(m);
    st = TransportState::Failed;
    err = why;
  }
};

}  // namespace

// ---------------------------------------------------------------- TCP

struct TcpTransport::Impl {
  StreamCore core;
};

TcpTransport::TcpTransport(std::string host, std::uint16_t port, double connectTimeout_s)
    : impl_(std::make_unique<Impl>()) {
  impl_->core.host = std::move(host);
  impl_->core.port = port;
  impl_->core.timeout_s = connectTimeout_s;
}
TcpTransport::~TcpTransport() { close(); }

bool TcpTransport::open(std::string& error) {
  close();
  auto& c = impl_->core;
  error = c.connect();
  if (!error.empty()) {
    c.sock.reset();
    c.io.reset();
    c.fail(error);
    return false;
  }
  c.onData = [this](const std::uint8_t* p, std::size_t n) {
    if (receive_) receive_(p, n);
  };
  c.onDrop = [this](const std::string& why) {
    if (stateChanged_) stateChanged_(TransportState::Closed, why);
  };
  c.start();
  return true;
}
void TcpTransport::close() { impl_->core.close(); }
bool TcpTransport::write(const std::uint8_t* data, std::size_t n) { return impl_->core.post(Bytes(data, data + n)); }
TransportState TcpTransport::state() const {
  std::lock_guard lk(impl_->core.m);
  return impl_->core.st;
}
std::string TcpTransport::lastError() const {
  std::lock_guard lk(impl_->core.m);
  return impl_->core.err;
}
std::string TcpTransport::describe() const { return "tcp://" + endpointText(impl_->core.host, impl_->core.port); }

// ---------------------------------------------------------------- WebSocket

struct WebSocketTransport::Impl {
  StreamCore core;
  std::string path;
  ws::FrameDecoder decoder;
  std::mt19937 rng{std::random_device{}()};
  std::mutex rngM;
  std::uint32_t maskKey() {
    std::lock_guard lk(rngM);
    return static_cast<std::uint32_t>(rng());
  }
};

WebSocketTransport::WebSocketTransport(std::string host, std::uint16_t port, std::string path,
                                       double connectTimeout_s)
    : impl_(std::make_unique<Impl>()) {
  impl_->core.host = std::move(host);
  impl_->core.port = port;
  impl_->core.timeout_s = connectTimeout_s;
  impl_->path = std::move(path);
}
WebSocketTransport::~WebSocketTransport() { close(); }

bool WebSocketTransport::open(std::string& error) {
  close();
  auto& c = impl_->core;
  auto failWith = [&](const std::string& e) {
    error = e;
    c.sock.reset();
    c.io.reset();
    c.fail(e);
    return false;
  };
  error = c.connect();
  if (!error.empty()) return failWith(error);
  // Opening handshake (RFC 6455 §4.1): a random 16-byte key, base64.
  std::array<std::uint8_t, 16> nonce{};
  for (auto& b : nonce) b = static_cast<std::uint8_t>(impl_->maskKey());
  const std::string key = ws::base64(nonce.data(), nonce.size());
  if (auto e = c.writeAllSync(ws::handshakeRequest(c.host, c.port, impl_->path, key)); !e.empty()) return failWith(e);
  asio::streambuf sb(ws::kMaxHandshakeBytes);  // a reply head that never ends cannot grow without bound
  // The upgrade reply is one small HTTP head: a server that has not sent it
  // within a second is not going to, and the attempt must not hold the link's
  // next try back for the whole connect timeout (issue 12: bytes lost while
  // the request went out delayed the reconnection to 2.3 s after the loss).
  if (auto e = c.readUntilSync(sb, "\r\n\r\n", std::min(c.timeout_s, kHandshakeReplyTimeout_s)); !e.empty())
    return failWith(e);
  std::string all(asio::buffers_begin(sb.data()), asio::buffers_end(sb.data()));
  const auto end = all.find("\r\n\r\n") + 4;
  if (auto e = ws::checkHandshakeResponse(all.substr(0, end), key); !e.empty()) {
    abandon(*c.io, *c.sock);
    return failWith("ws://" + endpointText(c.host, c.port) + ": " + e);
  }
  const Bytes leftover(all.begin() + static_cast<std::ptrdiff_t>(end), all.end());
  impl_->decoder = ws::FrameDecoder();
  c.onData = [this](const std::uint8_t* p, std::size_t n) {
    std::vector<ws::Message> msgs;
    const bool ok = impl_->decoder.feed(p, n, msgs);
    for (auto& msg : msgs) {
      switch (msg.op) {
        case ws::Opcode::Text:
        case ws::Opcode::Binary:
          if (receive_) receive_(reinterpret_cast<const std::uint8_t*>(msg.payload.data()), msg.payload.size());
          break;
        case ws::Opcode::Ping:
          impl_->core.post(ws::encodeFrame(ws::Opcode::Pong, reinterpret_cast<const std::uint8_t*>(msg.payload.data()),
                                           msg.payload.size(), true, impl_->maskKey()));
          break;
        case ws::Opcode::Close:
          impl_->core.post(ws::encodeFrame(ws::Opcode::Close, nullptr, 0, true, impl_->maskKey()));
          impl_->core.drop("server closed the WebSocket");
          return;
        default: break;
      }
    }
    if (!ok) impl_->core.drop("WebSocket protocol error: " + impl_->decoder.error());
  };
  c.onDrop = [this](const std::string& why) {
    if (stateChanged_) stateChanged_(TransportState::Closed, why);
  };
  // Bytes that came with the handshake reply go first: posted before start()
  // runs the I/O thread, so no later read can overtake them (a server that
  // sends at once after the handshake would otherwise corrupt the frame stream).
  if (!leftover.empty())
    asio::post(*c.io, [this, leftover] { impl_->core.onData(leftover.data(), leftover.size()); });
  c.start();
  return true;
}

void WebSocketTransport::close() {
  auto& c = impl_->core;
  if (state() == TransportState::Open)
    c.post(ws::encodeFrame(ws::Opcode::Close, nullptr, 0, true, impl_->maskKey()));  // polite close
  c.close();
}
bool WebSocketTransport::write(const std::uint8_t* data, std::size_t n) {
  return impl_->core.post(ws::encodeFrame(ws::Opcode::Text, data, n, true, impl_->maskKey()));
}
TransportState WebSocketTransport::state() const {
  std::lock_guard lk(impl_->core.m);
  return impl_->core.st;
}
std::string WebSocketTransport::lastError() const {
  std::lock_guard lk(impl_->core.m);
  return impl_->core.err;
}
std::string WebSocketTransport::describe() const {
  return "ws://" + endpointText(impl_->core.host, impl_->core.port) + impl_->path;
}

// ---------------------------------------------------------------- UDP

struct UdpTransport::Impl {
  std::string host;
  std::uint16_t port = 0, bindPort = 0, localPort = 0;
  std::unique_ptr<asio::io_context> io;
  std::unique_ptr<udp::socket> sock;
  std::thread thread;
  mutable std::mutex m;
  TransportState st = TransportState::Closed;
  std::string err;
  std::array<std::uint8_t, 65536> rbuf{};
  std::atomic<bool> closing{false};
};

UdpTransport::UdpTransport(std::string host, std::uint16_t port, std::uint16_t bindPort)
    : impl_(std::make_unique<Impl>()) {
  impl_->host = std::move(host);
  impl_->port = port;
  impl_->bindPort = bindPort;
}
UdpTransport::~UdpTransport() { close(); }

bool UdpTransport::open(std::string& error) {
  close();
  auto& d = *impl_;
  d.io = std::make_unique<asio::io_context>();
  d.sock = std::make_unique<udp::socket>(*d.io);
  auto failWith = [&](const std::string& e) {
    error = e;
    d.sock.reset();
    d.io.reset();
    std::lock_guard lk(d.m);
    d.st = TransportState::Failed;
    d.err = e;
    return false;
  };
  std::error_code ec;
  udp::resolver res(*d.io);
  const auto results = res.resolve(d.host, std::to_string(d.port), ec);
  if (ec || results.empty()) return failWith("cannot resolve " + d.host + ": " + ec.message());
  const udp::endpoint remote = *results.begin();
  // Nothing listens beyond the machine needlessly (issue 12): a local remote
  // binds loopback; a remote robot binds the wildcard only when a local port
  // was asked for, otherwise connect() binds the one address that routes to it.
  const bool loopback = remote.address().is_loopback();
  const auto localAddr = loopback
                             ? (remote.address().is_v4() ? asio::ip::address(asio::ip::address_v4::loopback())
                                                         : asio::ip::address(asio::ip::address_v6::loopback()))
                             : (remote.address().is_v4() ? asio::ip::address(asio::ip::address_v4::any())
                                                         : asio::ip::address(asio::ip::address_v6::any()));
  d.sock->open(remote.protocol(), ec);
  if (!ec && (loopback || d.bindPort != 0)) d.sock->bind(udp::endpoint(localAddr, d.bindPort), ec);
  if (ec) return failWith("cannot bind UDP port " + std::to_string(d.bindPort) + ": " + ec.message());
  d.sock->connect(remote, ec);  // datagrams from the remote only
  if (ec) return failWith("cannot reach udp://" + endpointText(d.host, d.port) + ": " + ec.message());
  d.localPort = d.sock->local_endpoint(ec).port();
  {
    std::lock_guard lk(d.m);
    d.st = TransportState::Open;
    d.err.clear();
  }
  std::shared_ptr<std::function<void()>> loop = std::make_shared<std::function<void()>>();
  *loop = [this, loop] {
    impl_->sock->async_receive(asio::buffer(impl_->rbuf), [this, loop](const std::error_code& e, std::size_t n) {
      if (e == asio::error::operation_aborted || impl_->closing) return;
      // ICMP "port unreachable" surfaces as connection_refused: the peer may come later.
      if (!e && receive_) receive_(impl_->rbuf.data(), n);
      if (e && e != asio::error::connection_refused) {
        {
          std::lock_guard lk(impl_->m);
          impl_->st = TransportState::Closed;
          impl_->err = e.message();
        }
        if (stateChanged_) stateChanged_(TransportState::Closed, e.message());
        return;
      }
      (*loop)();
    });
  };
  (*loop)();
  d.thread = std::thread([this, loop] {
    auto work = asio::make_work_guard(*impl_->io);
    impl_->io->run();
    *loop = nullptr;  // break the self-reference
  });
  return true;
}

void UdpTransport::close() {
  auto& d = *impl_;
  {
    std::lock_guard lk(d.m);
    d.closing = true;
  }
  if (d.io) {
    asio::post(*d.io, [&d] {
      std::error_code ec;
      d.sock->close(ec);
    });
    d.io->stop();
  }
  if (d.thread.joinable()) d.thread.join();
  d.sock.reset();
  d.io.reset();
  {
    std::lock_guard lk(d.m);
    d.st = TransportState::Closed;
  }
  d.closing = false;
}

bool UdpTransport::write(const std::uint8_t* data, std::size_t n) {
  auto& d = *impl_;
  std::lock_guard lk(d.m);
  if (d.st != TransportState::Open || d.closing) return false;
  auto b = std::make_shared<Bytes>(data, data + n);
  asio::post(*d.io, [&d, b] {
    d.sock->async_send(asio::buffer(*b), [b](const std::error_code&, std::size_t) {});
  });
  return true;
}
TransportState UdpTransport::state() const {
  std::lock_guard lk(impl_->m);
  return impl_->st;
}
std::string UdpTransport::lastError() const {
  std::lock_guard lk(impl_->m);
  return impl_->err;
}
std::string UdpTransport::describe() const { return "udp://" + endpointText(impl_->host, impl_->port); }
std::uint16_t UdpTransport::localPort() const { return impl_->localPort; }

}  // namespace sightline::robot
