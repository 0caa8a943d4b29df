// step_all / run_batch: worker threads, each taking the next world by an atomic counter and
// running it for the whole time (World::step_until, World::run's steps); the calling thread
// waits (and polls `cancel`). The workers are kept between calls (a process-wide pool that
// grows to what the calls ask at once): a rollout calls run_batch once per 20 ms control tick,
// and making two threads each time was ~2% of a 64-world tick.
#include "millipede/batch.hpp"

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "util/validate.hpp"

namespace millipede {

namespace {

std::string describe(const std::vector<BatchFailure>& failures, std::size_t worlds) {
  std::string s = "step_all: " + std::to_string(failures.size()) + " of " + std::to_string(worlds) +
                  (worlds == 1 ? " world failed" : " worlds failed");
  for (const auto& f : failures) s += "; world " + std::to_string(f.index) + ": " + f.message;
  return s;
}

// Threads kept for run_batch. run(job, k) hands `job` to k workers (making new ones while
// fewer than k are idle) and returns at once; the job itself reports when it is done. The
// pool belongs to the process that made it: after a fork (Dask's and multiprocessing's
// workers) the child's copy has no threads, so a new pool is made and the old one left as
// it is. Never destroyed (its idle workers block until the process ends).
class Pool {
 public:
  static Pool& get() {
    static std::mutex made;
    static Pool* pool = nullptr;
    std::lock_guard<std::mutex> lock(made);
    if (!pool || pool->pid_ != ::getpid()) pool = new Pool();  // NOLINT: kept for the process
    return *pool;
  }

  // Returns how many workers took it (k, or fewer if no more threads could be made); throws
  // std::system_error if no thread can be made and none is idle.
  int run(const std::function<void()>* job, int k) {
    std::lock_guard<std::mutex> lock(mutex_);
    while (idle_ < k) {
      try {
        std::thread(&Pool::work, this).detach();
        ++idle_;
      } catch (...) {
        if (idle_ == 0) throw;
        k = idle_;  // as many as there are
      }
    }
    idle_ -= k;
    jobs_.push_back({job, k});
    wake_.notify_all();
    return k;
  }

 private:
  Pool() : pid_(::getpid()) {}
  struct Job {
    const std::function<void()>* job;
    int takers;  // workers still to take it
  };
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return !jobs_.empty(); });
      const std::function<void()>* job = jobs_.front().job;
      if (--jobs_.front().takers == 0) jobs_.pop_front();
      lock.unlock();
      (*job)();
      lock.lock();
      ++idle_;
    }
  }
  const pid_t pid_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  int idle_ = 0;  // workers not promised to a job
};

}  // namespace

BatchError::BatchError(std::vector<BatchFailure> failures, std::size_t worlds)
    : std::runtime_error(describe(failures, worlds)), failures_(std::move(failures)) {}

BatchResult run_batch(const std::vector<World*>& worlds, double seconds, const BatchOptions& options) {
  check::non_negative("step_all: seconds", seconds);
  if (options.threads < 0) check::fail("step_all: threads", "must be >= 0", std::to_string(options.threads));
  check::positive("step_all: poll_interval", options.poll_interval);
  std::unordered_map<const World*, std::size_t> seen;
  for (std::size_t i = 0; i < worlds.size(); ++i) {
    if (!worlds[i]) check::fail("step_all: worlds[" + std::to_string(i) + "]", "must be a World", "null");
    auto [it, fresh] = seen.emplace(worlds[i], i);
    if (!fresh) {
      check::fail("step_all: worlds[" + std::to_string(i) + "]",
                  "must be a world not already in the batch (a world is stepped by one thread at a time)",
                  "the same World as worlds[" + std::to_string(it->second) + "]");
    }
  }

  const std::size_t n = worlds.size();
  std::vector<std::int64_t> steps(n);  // World::run's steps: round(seconds / dt) of each world
  for (std::size_t i = 0; i < n; ++i) steps[i] = worlds[i]->steps_for(seconds);
  BatchResult result;
  result.completed.assign(n, 0);
  int threads = options.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), n));
  result.threads = threads;
  if (n == 0) return result;

  std::vector<std::exception_ptr> errors(n);  // slot i written only by the thread that ran world i
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable finished;
  int running = threads;

  const std::function<bool()> stopped = [&stop] { return stop.load(std::memory_order_relaxed); };
  auto work = [&] {
    while (!stop.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) break;
      try {
        // as World::run(seconds), asking every 1000 steps whether the batch is cancelled
        const std::int64_t done = worlds[i]->step_until(steps[i], stopped, 1000);
        result.completed[i] = done == steps[i];
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (--running == 0) finished.notify_all();
  };

  const std::function<void()> job = work;
  {
    // the workers count down `running` under `mutex`: set it to the workers the pool gave
    // (fewer than asked if it could not make them) before any can finish
    std::lock_guard<std::mutex> lock(mutex);
    running = Pool::get().run(&job, threads);  // throws (nothing stepped) if it has no thread at all
    result.threads = running;
  }
  if (options.cancel) {
    const auto interval = std::chrono::duration<double>(options.poll_interval);
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      if (finished.wait_for(lock, interval, [&] { return running == 0; })) break;
      lock.unlock();
      const bool cancel = !stop && options.cancel();
      lock.lock();
      if (cancel) {
        stop = true;
        result.cancelled = true;
      }
    }
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    finished.wait(lock, [&] { return running == 0; });
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (!errors[i]) continue;
    BatchFailure f;
    f.index = static_cast<int>(i);
    f.error = errors[i];
    try {
      std::rethrow_exception(errors[i]);
    } catch (const std::exception& e) {
      f.message = e.what();
    } catch (...) {
      f.message = "unknown error";
    }
    result.failures.push_back(std::move(f));
  }
  return result;
}

void step_all(const std::vector<World*>& worlds, double seconds, int threads) {
  BatchOptions options;
  options.threads = threads;
  BatchResult r = run_batch(worlds, seconds, options);
  if (!r.failures.empty()) throw BatchError(std::move(r.failures), worlds.size());
}

}  // namespace millipede
