#pragma once
// The rollback's checkpoint (design.md, "Rollback"): a copy of every creature's state and of
// the random stream, taken before a step, so that a step that fails (diverges, or a user mode
// raises) leaves the world as it was before it. Not a copy every step: a failing step
// restores the checkpoint and replays the good steps since, which gives their states bit for
// bit (the step is deterministic and reads nothing else that changes).
//
// When one is taken (before_step, the one decision): at the first step of a step(n) call
// and after each poll of its stop() (the caller may have changed the world: invalidate());
// at every step under a backend that steps all bodies at once (Bullet's world is not
// replayed); after every control tick that a replay could not repeat (one that calls a user
// mode, or with food to eat: so no user mode is called twice and no food eaten twice; the
// built-in modes' tick is a function of the state and the random stream, restored with the
// checkpoint, and is replayed like the rest of a step); and at most kMaxReplay steps apart,
// preferably in a step without a tick, whose copies are then taken body by body
// (before_body), each while its data come into the cache for its own stages anyway.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "millipede/world.hpp"
#include "state/creature.hpp"
#include "util/rng.hpp"

namespace millipede {

class Stepper;

class Checkpoint {
 public:
  static constexpr std::int64_t kMaxReplay = 32;

  // A new step(n) call: the next step takes a checkpoint. `ticks_act`: a control tick can do
  // what a replay must not repeat (food to eat, or a brain with a user mode).
  void begin_call(bool ticks_act) {
    valid_ = false;
    ticks_act_ = ticks_act;
  }
  // The caller may have changed the world (a poll): the next step takes a checkpoint.
  void invalidate() { valid_ = false; }
  // Before step `step` (of the world `w`, whose control tick comes every `control_every`
  // steps; `tick`: this step has one; `each_body`: the backend steps body by body): takes the
  // checkpoint if one is due, every body's copy now unless it can wait for before_body.
  void before_step(World::Impl& w, bool tick, bool each_body);
  // Before body k's own stages: its copy, if this step takes the checkpoint body by body.
  void before_body(World::Impl& w, std::size_t k) {
    if (lazy_) copy_body(w, k);
  }
  // After a step that did not fail.
  void after_step() {
    if (take_) valid_ = true;
    take_ = lazy_ = false;
  }
  bool replaying() const { return replaying_; }
  // Back to the state before the failing step: the checkpoint, then the good steps since
  // (none fails: they did not; were one to, the world stays at the checkpoint, a good state
  // too), by `stepper`.
  void restore_and_replay(World::Impl& w, Stepper& stepper);

  // A body added to the world (its copy's arrays sized like its state: no allocation later).
  void add_body(const CreatureState& state) { saved_.push_back(state); }
  // The saved copy of body k (World::memory; tests).
  const CreatureState& saved(std::size_t k) const { return saved_[k]; }
  std::size_t bodies() const { return saved_.size(); }

 private:
  void copy_body(World::Impl& w, std::size_t k);
  void restore(World::Impl& w);

  std::vector<CreatureState> saved_;  // every body's state before step_ (bodies 0 .. backed_ - 1 while it runs)
  Rng rng_;                           // the random stream before step_
  std::int64_t step_ = 0;             // the step before which it was taken
  std::size_t backed_ = 0;            // the bodies whose copies are taken
  bool valid_ = false;                // it holds a checkpoint of this call
  bool take_ = false, lazy_ = false;  // the step running takes it (body by body)
  bool replaying_ = false;
  bool ticks_act_ = false;
};

}  // namespace millipede
