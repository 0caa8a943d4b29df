#pragma once
// The mechanics seam (design.md, "A step"; MODEL.md 9): one Mechanics object per World owns
// how the bodies, the legs' hinges and the contacts move, and is driven by what the rules
// decided. Above it, knowing nothing of which backend runs: the control tick (perception,
// brain), the near query (stage 1), the coordination rules (stage 2: stance or swing, the
// swing's angles, touch-downs and lift-offs, legs kept out of obstacles), the headings
// (stage 4), the check and rollback (stage 5), food, events, recorders, the state blob.
//
// A backend reads each body's BodyState and the rules' LegState at t and writes the state
// at t + dt: node positions and velocities, the planted legs' angles, feet and slipping, and
// the step's result (solved, obstacle hit). It keeps no state of its own that changes from
// step to step (the native one has none; the Bullet one rebuilds every step from the
// library's state): get_state/set_state need nothing from it.
//
//   native  the library's own dynamics: loads with their Jacobians (gravity, bending, legs,
//           ground, obstacles, other millipedes), one of four integrators
//           (mechanics_native.cpp; MODEL.md 1-5)
//   bullet  Bullet Physics, double precision (mechanics_bullet.cpp over bullet_backend.hpp;
//           MODEL.md 9), in builds that have it

#include <memory>

#include "mechanics/native/contacts.hpp"
#include "millipede/params.hpp"
#include "millipede/shapes.hpp"
#include "millipede/world.hpp"

namespace millipede {

class ObstacleSet;

class Mechanics {
 public:
  virtual ~Mechanics() = default;
  // An obstacle the world has just added (in id order).
  virtual void add_obstacle(const Shape& shape) = 0;
  // A millipede the world has just added (models and initial state set).
  virtual void add_body(Millipede::Impl& body) = 0;
  // Stage 3 of a step for every millipede, after stage 2: loads and contacts at t,
  // integration to t + dt, planted legs at t + dt; each body's step_solved and step_hit.
  virtual void step(World::Impl& world) = 0;
  // Whether stage 3 of one body depends on no other body's stage 1-3 of the same step but
  // through what prepare() found at t: then World runs stages 1-5 body by body (prepare,
  // then for each body 1, 2, step_body, 4, 5), each body's data staying in the cache from
  // one stage to the next, with the same numbers as step() after stages 1-2 of every body.
  virtual bool steps_each_body() const { return false; }
  // What stage 3 of every body needs of the others at t (native: the contacts between
  // bodies), before any body's stage 1.
  virtual void prepare(World::Impl&) {}
  // Stage 3 of body k alone (after prepare and body k's stages 1-2).
  virtual void step_body(World::Impl&, std::size_t) {}
};

// The backend `params.backend` names (a valid, available one), over `ground`.
std::unique_ptr<Mechanics> make_mechanics(const WorldParams& params, const GroundModel& ground);
std::unique_ptr<Mechanics> make_native_mechanics();
#ifdef MILLIPEDE_HAS_BULLET
std::unique_ptr<Mechanics> make_bullet_mechanics(const WorldParams& params, const GroundModel& ground);
#endif

// Stage 1: the obstacles near the body (near.cpp).
void find_near(const ObstacleSet& obstacles, double dt, Millipede::Impl& body);
// Stage 1: the bodies' bounding boxes at t and the grid over them (World::Impl::grid;
// near.cpp), for perception (stage 0) and the contacts between bodies (stage 3). With
// `boxes_known` the boxes are those that box_body put in world.body_lo/hi at the end of
// each body's last step (the same numbers: its state has not changed since).
void index_bodies(World::Impl& world, bool boxes_known = false);
// Body k's bounding box now into world.body_lo/hi[k] (its nodes' positions).
void box_body(World::Impl& world, std::size_t k);
// The bodies whose boxes may come within `grow` [m] of body k's (a superset, in increasing
// order, k among them) into world.neighbours: the candidates of the contacts between bodies.
void bodies_near(World::Impl& world, std::size_t k);

}  // namespace millipede
