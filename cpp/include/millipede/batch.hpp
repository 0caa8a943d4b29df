#pragma once
/// \file batch.hpp
/// Many worlds at once: step_all advances every world of a batch by the same simulated
/// time on a pool of threads.
///
/// Each world is taken by one worker thread, which runs it for the whole `seconds` before
/// taking the next: a world is never touched by two threads, and worlds share nothing
/// (each owns its random stream, obstacles and scratch), so every world ends bitwise where
/// it would have ended stepped alone, whatever the number of threads and whatever order
/// the threads take the worlds in. Worlds are handed out in index order (an atomic
/// counter), so with fewer threads than worlds the long ones do not hold up the rest.
///
/// A world that fails (it diverges, a user brain mode throws, ...) does not stop the
/// others: every world still runs its `seconds`, and the failures are reported together
/// afterwards (BatchError from step_all, BatchResult::failures from run_batch). A failed
/// world is left where its own step left it (a diverged world at its last finite state).

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "millipede/world.hpp"

namespace millipede {

/// One world's failure in a batch.
struct BatchFailure {
  int index = -1;            ///< the world's index in the batch
  std::exception_ptr error;  ///< what it threw
  std::string message;       ///< the error's what() (or "unknown error")
};

/// How a batch runs.
struct BatchOptions {
  /// Worker threads (>= 0); 0 (the default) takes std::thread::hardware_concurrency().
  /// Never more than there are worlds.
  int threads = 0;
  /// Called on the calling thread every `poll_interval` while the workers run (unset: never);
  /// returning true cancels the batch: no further world is started, and the worlds being
  /// stepped stop within 1000 steps, at a step boundary (World::step_until: as if step(k)
  /// had been called with the k steps taken). The Python binding answers Ctrl-C with it.
  std::function<bool()> cancel;
  /// Wall time between calls of `cancel` [s] (> 0). Default 0.05.
  double poll_interval = 0.05;
};

/// What a batch did.
struct BatchResult {
  /// Per world (in batch order): 1 if it ran its `seconds` to the end, else 0 (it failed,
  /// or the batch was cancelled before it started or while it ran).
  std::vector<std::uint8_t> completed;
  /// The worlds that failed, in batch order.
  std::vector<BatchFailure> failures;
  /// Whether `cancel` stopped the batch.
  bool cancelled = false;
  /// Worker threads used.
  int threads = 0;
};

/// Some worlds of a batch failed; all the others ran their time. what() lists each failed
/// world ("step_all: 1 of 16 worlds failed: world 3: ...").
class BatchError : public std::runtime_error {
 public:
  /// `worlds`: how many worlds the batch had (for the message).
  BatchError(std::vector<BatchFailure> failures, std::size_t worlds);
  /// The failures, in batch order.
  const std::vector<BatchFailure>& failures() const noexcept { return failures_; }

 private:
  std::vector<BatchFailure> failures_;
};

/// Advances every world of `worlds` by `seconds` of simulated time (World::run: its
/// steps_for(seconds) steps) on a pool of worker threads (see the file's notes). Never
/// throws for a single world's failure: those are in the result (a world another thread
/// is stepping fails with WorldInUseError, untouched). Throws std::invalid_argument
/// (nothing stepped) if `seconds` is negative, not finite or too many steps of a world's
/// dt, a pointer is null, a world appears twice, threads < 0 or poll_interval <= 0.
BatchResult run_batch(const std::vector<World*>& worlds, double seconds, const BatchOptions& options = {});

/// Advances every world of `worlds` by `seconds` [s] of simulated time on `threads` worker
/// threads (0: hardware_concurrency()); each world ends bitwise where World::run(seconds)
/// alone would have left it. Throws BatchError after every world has run if any failed,
/// std::invalid_argument on bad input (as run_batch).
void step_all(const std::vector<World*>& worlds, double seconds, int threads = 0);

}  // namespace millipede
