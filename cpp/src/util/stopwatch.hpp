#pragma once
// The per-stage timers of World::profile: lap(into) adds the time since the last lap to
// `into`. Off, a lap is a test of one flag: no clock is read.

#include <chrono>

namespace millipede {

class Stopwatch {
 public:
  explicit Stopwatch(bool on) : on_(on) {
    if (on_) last_ = Clock::now();
  }
  void lap(double& into) {
    if (!on_) return;
    const Clock::time_point now = Clock::now();
    into += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  bool on() const { return on_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool on_;
  Clock::time_point last_{};
};

}  // namespace millipede
