#pragma once
// Polling wait shared by the unit tests (one definition: the test programs are
// unity-built, so same-named helpers in two files would collide).
#include <chrono>
#include <thread>

namespace sightline::test {

// Calls cond every 5 ms until it holds or timeout_s has passed; returns cond's last answer.
template <class F>
bool waitFor(F cond, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}

}  // namespace sightline::test
