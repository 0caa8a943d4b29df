#pragma once
// Who is using a world now: one thread at a time steps or changes it.
//
// A World holds the id of the thread that steps it, or changes it, or reads what a step
// changes (food, events, recorders, the state blob); the default id while nobody does. A
// use takes it with one compare-and-swap and gives it back when done, so two threads
// stepping one world, or a thread changing a world that another steps, get a clear
// WorldInUseError instead of a torn state. Inside a step the same thread may read (a
// brain mode looking at the world) but not step or change it (a re-entrant step).

#include <atomic>
#include <string>
#include <thread>

#include "millipede/errors.hpp"

namespace millipede {

using UseFlag = std::atomic<std::thread::id>;

class UseGuard {
 public:
  enum Kind { change, read };
  UseGuard(UseFlag& flag, const char* what, Kind kind = change) : flag_(flag) {
    std::thread::id none{};
    const std::thread::id me = std::this_thread::get_id();
    if (flag_.compare_exchange_strong(none, me, std::memory_order_acq_rel)) {
      held_ = true;
      return;
    }
    if (none == me) {
      if (kind == read) return;  // a brain mode of this world's own step reads it
      throw WorldInUseError(std::string(what) +
                            ": refused inside a step of this world (a brain mode steers through its "
                            "BrainControl; it may not step or change its own world)");
    }
    throw WorldInUseError(std::string(what) +
                          ": refused while another thread is using this world (a world is stepped "
                          "and changed by one thread at a time; wait for that call to return)");
  }
  ~UseGuard() {
    if (held_) flag_.store(std::thread::id{}, std::memory_order_release);
  }
  UseGuard(const UseGuard&) = delete;
  UseGuard& operator=(const UseGuard&) = delete;

 private:
  UseFlag& flag_;
  bool held_ = false;
};

}  // namespace millipede
