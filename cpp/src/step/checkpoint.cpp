#include "step/checkpoint.hpp"

#include "step/stepper.hpp"
#include "world_impl.hpp"

namespace millipede {

void Checkpoint::before_step(World::Impl& w, bool tick, bool each_body) {
  if (replaying_) return;
  const std::int64_t since = w.steps - step_;
  take_ = !valid_ || !each_body || since >= kMaxReplay || (since >= kMaxReplay - 1 && !tick) ||
          (ticks_act_ && (w.steps - 1) % w.control_every == 0);
  if (!take_) return;
  // every body's copy now, before the control tick changes a brain's state; or, in a step
  // without a tick under a backend that steps body by body, each body's just before its own
  // stages, while its data are coming into the cache anyway
  lazy_ = each_body && !tick;
  valid_ = false;  // (until this step is done)
  step_ = w.steps;
  rng_ = w.rng;
  backed_ = 0;
  if (!lazy_) {
    for (std::size_t k = 0; k < w.creatures.size(); ++k) copy_body(w, k);
  }
}

void Checkpoint::copy_body(World::Impl& w, std::size_t k) {
  // (vectors of equal sizes: copies, no allocation)
  CreatureState::visit2(w.body(k).now, saved_[k], [](const char*, const auto& part, auto& saved) { saved = part; });
  backed_ = k + 1;
}

void Checkpoint::restore(World::Impl& w) {
  for (std::size_t k = 0; k < backed_; ++k) {
    CreatureState::visit2(w.body(k).now, saved_[k], [](const char*, auto& part, const auto& saved) { part = saved; });
  }
  w.rng = rng_;  // the random stream too: a retry draws what the failed step drew
  w.steps = step_;
}

void Checkpoint::restore_and_replay(World::Impl& w, Stepper& stepper) {
  const std::int64_t failed = w.steps;
  take_ = lazy_ = false;
  restore(w);
  stepper.restored();
  replaying_ = true;
  try {
    while (w.steps < failed) stepper.step();
  } catch (...) {
    restore(w);
    stepper.restored();
  }
  replaying_ = false;
}

}  // namespace millipede
