#pragma once
// The mechanics seam (design.md, "The step"; MODEL.md 9): one Mechanics object per World owns
// how the bodies, the legs' hinges and the contacts move from t to t + dt, driven by what the
// rules decided. It is handed data, never the world: what it may read of each body (BodyIn),
// where it writes (BodyOut), and, once, the world's fixed geometry (Scene). Above it, knowing
// nothing of which backend runs: the control tick, the near query, the coordination rules, the
// headings, the check and the checkpoint (step/), food, events, recorders, the state blob.
//
// A backend keeps no state of its own that changes from step to step (the native one has
// none; the Bullet one rebuilds every step from the library's state): get_state/set_state
// need nothing from it. It owns its scratch.
//
//   native  the library's own dynamics: loads with their Jacobians (gravity, bending, legs,
//           ground, obstacles, other millipedes), one of four integrators (native/; MODEL.md
//           1-5)
//   bullet  Bullet Physics, double precision (bullet/; MODEL.md 9), in builds that have it

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "geometry/body_index.hpp"
#include "geometry/ground.hpp"
#include "geometry/obstacles.hpp"
#include "millipede/params.hpp"
#include "millipede/shapes.hpp"
#include "millipede/world.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"

namespace millipede {

// The world as every backend sees it, fixed when the backend is made (the objects behind the
// pointers live as long as the world; obstacles may be added, each also through
// Mechanics::add_obstacle).
struct Scene {
  const WorldParams* params = nullptr;
  const GroundModel* ground = nullptr;
  const ObstacleSet* obstacles = nullptr;
  // every body's bounding box at t and the grid over them (before each step: step/)
  const BodyIndex* bodies = nullptr;
  // where the sub-stages' times go while profiling (World::profile): loads, solve, update,
  // resolves
  Profile* profile = nullptr;
  const bool* profiling = nullptr;
};

// What a backend may read of one body in a step: its models, and the rules' commands for the
// legs: stance or swing (LegState::stance), the swing's angles (LegState::theta of the swinging
// legs), touch-downs (LegState::anchor of a leg planted in this step), the push rate of the
// current gear (LegModel::push_speed, which follows the gear: follow_gear), the frames, hips and
// feet the rules worked from and the obstacles near each section's legs (LegScratch).
struct BodyIn {
  const BodyModel* model = nullptr;
  const LegModel* legs = nullptr;
  const LegScratch* commands = nullptr;         // (the rules' scratch of this body's step)
  const std::vector<int>* near = nullptr;       // the obstacles near the body (rules/near.cpp)
  const std::vector<double>* theta_at_t =
      nullptr;  // each leg's angle at t, before the rules moved the swinging ones on
};

// Where a backend writes one body's step: the state (x, v at t in, at t + dt out; the headings
// are read, not written), its legs' pose at t + dt (the angle of each planted leg, its foot,
// slipping; the rules' decisions are kept), bdf2's history, and what the step found.
struct BodyOut {
  BodyState* state = nullptr;
  LegState* legs = nullptr;
  BodyHistory* history = nullptr;  // (bdf2; empty otherwise)
  bool solved = true;              // false: the integrator's system was singular
  bool hit = false;                // a node or leg touched an obstacle
};

class Mechanics {
 public:
  virtual ~Mechanics() = default;
  // An obstacle the world has just added (in id order).
  virtual void add_obstacle(const Shape& shape) = 0;
  // A millipede the world has just added (models and initial state set): body k = count so far.
  virtual void add_body(const BodyIn& in, const BodyOut& out) = 0;
  // Whether body k's step depends on no other body's step but through prepare(): then the
  // stepper runs each body's rules, mechanics and headings one body after the other (each
  // body's data hot in the cache), steps of one body each; else one step of every body.
  virtual bool steps_each_body() const { return false; }
  // What the bodies' steps need of each other at t (native: the contacts between bodies),
  // before any body's rules.
  virtual void prepare(const BodyIn* in, const BodyOut* out, int count) { (void)in, (void)out, (void)count; }
  // The step t -> t + dt of bodies first .. first + count - 1 (in[i], out[i] for each).
  virtual void step(int first, int count, const BodyIn* in, BodyOut* out) = 0;
  // The bytes of the backend's own scratch, for World::memory (not Bullet's own objects).
  virtual std::int64_t scratch_bytes() const { return 0; }
  virtual std::int64_t list_bytes() const { return 0; }
};

// The backend `params.backend` names (a valid, available one), over the scene.
std::unique_ptr<Mechanics> make_mechanics(const Scene& scene);
std::unique_ptr<Mechanics> make_native_mechanics(const Scene& scene);
#ifdef MILLIPEDE_HAS_BULLET
std::unique_ptr<Mechanics> make_bullet_mechanics(const Scene& scene);
#endif

}  // namespace millipede
