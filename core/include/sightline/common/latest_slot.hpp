#pragma once
// Single-slot "latest wins" mailbox between threads: put() replaces any value
// not yet taken (counted as dropped); take() waits with a bound.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>

namespace sightline {

template <typename T>
class LatestSlot {
 public:
  void put(T value) {
    {
      std::lock_guard lk(m_);
      if (value_) ++dropped_;
      value_ = std::move(value);
    }
    cv_.notify_one();
  }
  std::optional<T> tryTake() {
    std::lock_guard lk(m_);
    std::optional<T> out;
    out.swap(value_);
    return out;
  }
  std::optional<T> take(std::chrono::milliseconds timeout) {
    std::unique_lock lk(m_);
    cv_.wait_for(lk, timeout, [&] { return value_.has_value() || closed_; });
    std::optional<T> out;
    out.swap(value_);
    return out;
  }
  void close() {
    {
      std::lock_guard lk(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  std::uint64_t dropped() const {
    std::lock_guard lk(m_);
    return dropped_;
  }

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::optional<T> value_;
  std::uint64_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace sightline
