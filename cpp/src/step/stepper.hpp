#pragma once
// The step (design.md, "The step"): the stages of World::step in the order they run, each a
// named function timed into its Stage of World::profile (millipede/world.hpp), over the
// mechanics seam (mechanics/mechanics.hpp). A Stepper lives for one step(n) call.

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "millipede/world.hpp"
#include "util/stopwatch.hpp"

namespace millipede {

// A step that diverged: body k's system was singular (!solved), or its node `bad` reached
// `speed` (or, speed -1, the legs of section `bad` became non-finite). Thrown inside a step
// with the world part way through it, and raised as SimulationError after the rollback.
struct Diverged {
  std::size_t k;
  bool solved;
  int bad;
  double speed;
};

class Stepper {
 public:
  explicit Stepper(World::Impl& w);
  // One step, t -> t + dt. Throws Diverged, or what a user mode raised, with the world part
  // way through the step: the caller rolls back.
  void step();
  // The caller polled its stop() and may have changed the world.
  void polled();
  // Back to the state before the failing step (the checkpoint's restore and replay), then
  // SimulationError saying what diverged.
  [[noreturn]] void fail(const Diverged& d);
  // Back to the state before the failing step (a user mode raised).
  void roll_back();
  // The end of the call: the headings of legless bodies, the call's time.
  void finish();
  // (the checkpoint) the world is back at an earlier state: the bodies' boxes are unknown
  void restored() { boxes_ = false; }

 private:
  // the stages, in the order step() runs them
  void checkpoint(bool tick);
  void index();
  void control();
  void rules(std::size_t k);      // near, legs
  void mechanics(int first, int count);
  void after(std::size_t k);      // headings, check
  void eat();
  void record();
  void legless();
  void lap(Stage s);  // the time since the last lap into stage s (while profiling)

  World::Impl& w_;
  std::chrono::steady_clock::time_point start_;  // (before the first lap starts)
  Stopwatch sw_;
  // the bodies' boxes in the index are those of their states now (the step before put them
  // there; not at the start of a call: the caller may have moved the bodies)
  bool boxes_ = false;
};

}  // namespace millipede
