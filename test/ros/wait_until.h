#pragma once
// Waiting in wall time for a condition another thread (a spinner, a child process) makes true.
#include <chrono>
#include <functional>
#include <mutex>
#include <thread>

// Polls `done` every poll_s until it holds or `seconds` have passed; false on timeout.
inline bool waitUntil(const std::function<bool()>& done, double seconds, double poll_s = 0.05) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return true;
}

// waitUntil for state that callbacks update under `m`: `done` runs with m locked, every 10 ms.
template <class Done>
bool waitLocked(std::mutex& m, double seconds, Done&& done) {
  return waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(m);
        return done();
      },
      seconds, 0.01);
}
