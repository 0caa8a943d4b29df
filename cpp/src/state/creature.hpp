#pragma once
// A creature's state: every part of it that a step changes, as one struct of named parts with
// one visit(). The checkpoint (step/checkpoint.hpp) copies it, the state blob (World::get_state,
// set_state: util/state_io.hpp) writes and reads its parts in visit()'s order, World::memory
// counts it, and set_state parses a blob into a temporary one before any part changes.

#include <cstdint>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "state/body.hpp"
#include "state/legs.hpp"
#include "util/reserved.hpp"

namespace millipede {

// The brain's own state (serialised with the world's).
struct BrainState {
  std::int32_t mode = -1;     // index of the mode in control (built-ins 0..2, then user modes)
  double next_random = 0.0;   // time of the random walk's next turn [s]
  std::int32_t avoiding = 0;  // +1 turning left away from a right contact, -1 right, 0 none
  double last_touch = -1e300; // time an antenna last touched [s]
  double back_until = -1e300; // backing up until then [s]
  std::int32_t backing = 0;   // 1 while the brain has the millipede walking backward
  std::int32_t last_side = 0; // side (avoiding) of the last encounter
  double home[2] = {0.0, 0.0}; // home in the ground plane: where placed, then where it last ate [m]
  double check_time = 0.0;     // time of the last progress check [s]
  double check_at[2] = {0.0, 0.0};  // where the head was then [m]

  // Calls f(field) for every field above, in a fixed order (the state blob).
  template <class Self, class F>
  static void each(Self& b, F&& f) {
    f(b.mode), f(b.next_random), f(b.avoiding), f(b.last_touch), f(b.back_until), f(b.backing), f(b.last_side);
    f(b.home[0]), f(b.home[1]), f(b.check_time), f(b.check_at[0]), f(b.check_at[1]);
  }
};

struct CreatureState {
  BodyState body;       // node positions, velocities, headings
  LegState legs;        // the legs (and the head's objective, the gear)
  BodyHistory history;  // bdf2's memory of the last step (empty under the other integrators)
  BrainState brain;
  bool touching_obstacle = false;  // a node or leg in contact with an obstacle in the last step
  std::int64_t obstacle_hits = 0;  // onsets of such contact

  // f(name, part) for every part, in the blob's order (the name prefixes the part's fields in
  // the blob's errors). Self: CreatureState or const CreatureState.
  template <class Self, class F>
  static void visit(Self& s, F&& f) {
    f("", s.body);
    f("legs.", s.legs);
    f("history.", s.history);
    f("brain.", s.brain);
    f("touching_obstacle", s.touching_obstacle);
    f("obstacle_hits", s.obstacle_hits);
  }
  // f(name, a_part, b_part) for the parts of two states side by side (copies: equal sizes,
  // no allocation).
  template <class A, class B, class F>
  static void visit2(A& a, B& b, F&& f) {
    f("", a.body, b.body);
    f("legs.", a.legs, b.legs);
    f("history.", a.history, b.history);
    f("brain.", a.brain, b.brain);
    f("touching_obstacle", a.touching_obstacle, b.touching_obstacle);
    f("obstacle_hits", a.obstacle_hits, b.obstacle_hits);
  }
};

// The bytes a state's arrays reserve (capacity), its fixed-size parts at their size.
inline std::int64_t held_bytes(const CreatureState& s) {
  std::int64_t total = 0;
  auto vectors = [&](const auto&... v) { ((total += static_cast<std::int64_t>(reserved_bytes(v))), ...); };
  CreatureState::visit(s, [&](const char*, const auto& part) {
    using T = std::decay_t<decltype(part)>;
    if constexpr (std::is_same_v<T, BodyState>) {
      vectors(part.x, part.v, part.heading);
    } else if constexpr (std::is_same_v<T, LegState>) {
      LegState::visit(part, [&](auto& v) { vectors(v); });
    } else if constexpr (std::is_same_v<T, BodyHistory>) {
      vectors(part.dx, part.dv);
    } else {
      total += static_cast<std::int64_t>(sizeof(T));
    }
  });
  return total;
}

}  // namespace millipede
