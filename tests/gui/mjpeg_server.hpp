#pragma once
// A tiny HTTP MJPEG server on 127.0.0.1 for the network-camera tests: every
// client gets multipart/x-mixed-replace JPEG frames (the given images in turn)
// until stop(). start() again on the same port stands for a camera coming back.
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <asio.hpp>
#include <opencv2/imgcodecs.hpp>

namespace sightline::test {

class MjpegServer {
 public:
  explicit MjpegServer(std::vector<cv::Mat> frames, int period_ms = 40) : period_ms_(period_ms) {
    for (const cv::Mat& f : frames) {
      std::vector<uchar> jpg;
      cv::imencode(".jpg", f, jpg);
      jpegs_.emplace_back(jpg.begin(), jpg.end());
    }
  }
  ~MjpegServer() { stop(); }

  // Listens on `port` (0 = any free one); returns the port, or 0 if it could not bind.
  int start(int port = 0) {
    stop();
    asio::error_code ec;
    acceptor_ = std::make_unique<asio::ip::tcp::acceptor>(io_);
    const asio::ip::tcp::endpoint ep(asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
    acceptor_->open(ep.protocol(), ec);
    acceptor_->set_option(asio::socket_base::reuse_address(true), ec);
    acceptor_->bind(ep, ec);
    if (ec) return 0;
    acceptor_->listen(4, ec);
    acceptor_->non_blocking(true, ec);
    port_ = acceptor_->local_endpoint().port();
    stop_ = false;
    thread_ = std::thread([this] { serve(); });
    return port_;
  }
  // Closes the listening socket and every client: the stream dies.
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    acceptor_.reset();
  }
  int port() const { return port_; }
  int clientsServed() const { return clients_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/stream.mjpg"; }

 private:
  void serve() {
    std::vector<std::thread> clients;
    while (!stop_) {
      asio::ip::tcp::socket s(io_);
      asio::error_code ec;
      acceptor_->accept(s, ec);
      if (ec) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      ++clients_;
      clients.emplace_back([this, sock = std::move(s)]() mutable { stream(sock); });
    }
    for (auto& t : clients) t.join();
  }
  void stream(asio::ip::tcp::socket& s) {
    asio::error_code ec;
    asio::streambuf request;
    asio::read_until(s, request, "\r\n\r\n", ec);
    if (ec) return;
    const std::string head =
        "HTTP/1.0 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=sightlineframe\r\n"
        "Cache-Control: no-cache\r\nConnection: close\r\n\r\n";
    asio::write(s, asio::buffer(head), ec);
    for (std::size_t i = 0; !stop_ && !ec; ++i) {
      const std::string& jpg = jpegs_[i % jpegs_.size()];
      const std::string part = "--sightlineframe\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                               std::to_string(jpg.size()) + "\r\n\r\n";
      asio::write(s, asio::buffer(part), ec);
      if (!ec) asio::write(s, asio::buffer(jpg), ec);
      if (!ec) asio::write(s, asio::buffer(std::string("\r\n")), ec);
      std::this_thread::sleep_for(std::chrono::milliseconds(period_ms_));
    }
    s.close(ec);
  }

  asio::io_context io_;
  std::unique_ptr<asio::ip::tcp::acceptor> acceptor_;
  std::vector<std::string> jpegs_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> clients_{0};
  int port_ = 0, period_ms_;
};

}  // namespace sightline::test
