#pragma once
// One process-wide value shared between threads: a mutex-guarded
// shared_ptr<const T> that callers set and copy out (the ground lookup table,
// the four-spot calibration). Readers keep the object they got alive even if
// it is replaced meanwhile.
#include <memory>
#include <mutex>
#include <utility>

namespace sightline {

template <class T>
class SharedSlot {
 public:
  void set(std::shared_ptr<const T> value) {
    std::lock_guard lk(m_);
    value_ = std::move(value);
  }
  std::shared_ptr<const T> get() const {
    std::lock_guard lk(m_);
    return value_;
  }

 private:
  mutable std::mutex m_;
  std::shared_ptr<const T> value_;
};

}  // namespace sightline
