#pragma once
// The data of a World and of its millipedes (private; world.cpp, the stages and the
// mechanics backends share it). Hot state (what a step changes and get_state serialises)
// sits next to its backup (the state before the current step, for rollback) and the
// scratch the stages fill; parameters and models are fixed once a millipede is added.

#include <chrono>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "state/body.hpp"
#include "geometry/body_grid.hpp"
#include "rules/brain.hpp"
#include "mechanics/native/contacts.hpp"
#include "util/in_use.hpp"
#include "mechanics/native/integrators.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "rules/legs.hpp"
#include "mechanics/mechanics.hpp"
#include "mechanics/native/obstacle_contacts.hpp"
#include "geometry/obstacles.hpp"
#include "millipede/world.hpp"
#include "util/rng.hpp"

namespace millipede {

// How far the box of a body's broadphase query reaches beyond what one step needs [m]: the
// tree is asked again once the body has moved about this far (every ~1-2 s of walking).
constexpr double kNearMargin = 0.02;
// How much more the boxes of the bodies' grid are grown than the tests on its candidates
// need [m]: far above the rounding of coordinates within 1e6 m (~1e-10 m), so that the grid
// never drops a pair that the tests would keep.
constexpr double kGridMargin = 1e-6;
// The largest coordinate of a placement or food [m]: a world is at most 2000 km across,
// where a double still resolves 0.2 nm.
struct Millipede::Impl {
  int index = 0;
  MillipedeParams params;
  const WorldParams* world = nullptr;  // the owning world's parameters
  UseFlag* user = nullptr;             // the owning world's use flag (in_use.hpp)
  const GroundModel* ground = nullptr;
  BodyModel model;
  LegModel legs;
  BodyState state;   // hot: what a step changes
  LegState leg_state;
  BodyState backup;  // the state before the current step, for rollback
  LegState leg_backup;
  // the legs' scratch of a backend that steps every body at once (Bullet: stages 1-2 of
  // every body, then 3, then 4-5); empty under the native one, whose bodies, stepped one
  // after the other, share World::Impl::leg_scratch
  BodyHistory history;  // bdf2's memory of the last step (empty under the other integrators)
  BodyHistory history_backup;
  LegScratch leg_scratch;
  // its section frames by heading, under the native backend in a world of two or more bodies
  // (the shared scratch then holds the last body's; empty otherwise: the scratch keeps them)
  FrameCache frames;
  std::vector<int> near_obstacles;  // obstacles near the body this step (capacity reserved)
  // the broadphase's answer for a box grown by kNearMargin around the body's (a Verlet
  // list): reused, filtered, while the box a step needs stays inside it (capacity reserved)
  std::vector<int> near_cache;
  Eigen::Vector3d cache_lo = Eigen::Vector3d::Zero(), cache_hi = Eigen::Vector3d::Zero();
  int cache_obstacles = -1;  // obstacles in the world when near_cache was found (-1: none)
  // contacts with other millipedes' nodes found at the start of the step: node, the
  // other node's position and velocity
  struct Touch {
    int node;
    Eigen::Vector3d other_x, other_v;
    double reach;  // sum of the two radii [m]
  };
  std::vector<Touch> touches;  // capacity reserved
  bool touching_obstacle = false;  // a node or leg in contact with an obstacle in the last step
  std::int64_t obstacle_hits = 0;  // onsets of such contact
  bool touching_backup = false;
  std::int64_t hits_backup = 0;
  // what the mechanics said of this body's last step (stages 2-4)
  bool step_solved = true;  // false: the integrator's system was singular
  bool step_hit = false;    // a node or leg touched an obstacle
  BrainModel brain;
  BrainState brain_state, brain_backup;
  std::vector<std::shared_ptr<BrainMode>> user_modes;
  Perception perception;
  std::vector<int> antenna_near;  // broadphase buffer of the antennas
  Placement placement;            // as given to World::add_millipede

  // Every part of the creature's state that a step changes, listed once, each beside its
  // backup: f(name, part, backup). The step's backup and rollback, get_state and set_state
  // walk this list, and a state blob holds the parts in its order (set_state reads a blob
  // into the backups, checks it whole, then copies them in: a refused blob changes no
  // state, only backups, which the first step of every step(n) call rewrites before a
  // rollback can read them).
  template <class Self, class F>
  static void each_state(Self& c, F&& f) {
    f("", c.state, c.backup);
    f("legs.", c.leg_state, c.leg_backup);
    f("history.", c.history, c.history_backup);
    f("brain.", c.brain_state, c.brain_backup);
    f("touching_obstacle", c.touching_obstacle, c.touching_backup);
    f("obstacle_hits", c.obstacle_hits, c.hits_backup);
  }
};

struct World::Impl {
  WorldParams params;
  GroundModel ground;
  std::vector<std::unique_ptr<Millipede>> creatures;
  std::int64_t steps = 0;
  Rng rng;
  std::vector<std::unique_ptr<Recorder>> recorders;
  ObstacleSet obstacles;
  std::vector<Food> food;
  std::vector<Food> food_added;  // every food ever added (World::to_spec needs the eaten ones)
  int next_food_id = 0;
  std::vector<Event> events;
  std::vector<BodyView> others;  // scratch of perception: the other bodies
  // the bodies near each body (stage 1, near.cpp; rebuilt every step when there are two or
  // more): each body's bounding box at t (K), the grid over them grown by their radius,
  // and a query's answer (capacities reserved: K)
  std::vector<Eigen::Vector3d> body_lo, body_hi, grid_lo, grid_hi;
  BodyGrid grid;
  std::vector<int> neighbours;
  // each body's node radius (K; fixed once added), beside the boxes: the grid and the
  // contacts' box tests read it without touching every body's own data [m]
  std::vector<double> body_radius;
  // the bodies given contacts with others in this step (their Millipede::Impl::touches
  // non-empty; capacity reserved: K): the next step clears only theirs
  std::vector<int> touched;
  std::int64_t control_every = 1;  // steps per control tick
  Rng rng_backup;                  // the random stream before the current step, for rollback
  mutable UseFlag user{};          // the thread stepping or changing the world now (in_use.hpp)
  // the mechanics backend (WorldParams.backend), made with the first millipede (the
  // terrain is fixed then)
  std::unique_ptr<Mechanics> mechanics;
  // The scratch of the body being stepped (native backend: stages 1-5 run body by body, so
  // one set serves them all and stays in the cache; sized to the longest body, the frames'
  // cache of LegScratch keyed by the heading it was computed for, so that a body reads only
  // what it or, for the same heading, another body computed: the same numbers).
  // Hot/cold: a body keeps its state and its backup (what a step changes), its models
  // (fixed) and its lists; what a stage fills and the next reads lives here.
  LegScratch leg_scratch;
  Loads loads;
  Workspace ws;
  // the step's speculative contacts (obstacles.hpp), and the body's state before its solve,
  // to solve again without those that would pull (native backend, implicit integrators)
  SpeculativeContacts speculative;
  BodyState presolve;
  BodyHistory presolve_history;
  int scratch_n = 0;  // sections the shared scratch is sized for

  // The legs' scratch of body c in this world's backend.
  LegScratch& scratch_of(Millipede::Impl& c) {
    return mechanics && mechanics->steps_each_body() ? leg_scratch : c.leg_scratch;
  }

  bool profiling = false;  // World::profiling: the stages' timers (Stopwatch) run
  Profile profile;         // what they measured

  Millipede::Impl& body(std::size_t i) { return creatures[i]->internal(); }
};

// The per-stage timers of World::profile: lap(into) adds the time since the last lap to
// `into`. Off, a lap is a test of one flag: no clock is read.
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
