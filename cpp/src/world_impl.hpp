#pragma once
// The data of a World and of its millipedes (private: the public API, the step's stages and
// the rules share it; no mechanics backend reads it: they see mechanics.hpp's BodyIn, BodyOut
// and Scene). Hot state (what a step changes and get_state serialises: CreatureState) sits
// next to the scratch the stages fill; parameters and models are fixed once a millipede is
// added.

#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geometry/body_index.hpp"
#include "geometry/ground.hpp"
#include "geometry/obstacles.hpp"
#include "mechanics/mechanics.hpp"
#include "millipede/world.hpp"
#include "rules/brain.hpp"
#include "rules/legs.hpp"
#include "state/body.hpp"
#include "state/creature.hpp"
#include "step/checkpoint.hpp"
#include "util/in_use.hpp"
#include "util/rng.hpp"

namespace millipede {

// How far the box of a body's broadphase query reaches beyond what one step needs [m]: the
// tree is asked again once the body has moved about this far (every ~1-2 s of walking).
constexpr double kNearMargin = 0.02;

struct Millipede::Impl {
  int index = 0;
  MillipedeParams params;
  const WorldParams* world = nullptr;  // the owning world's parameters
  UseFlag* user = nullptr;             // the owning world's use flag (in_use.hpp)
  const GroundModel* ground = nullptr;
  BodyModel model;
  LegModel legs;  // (its leg speeds follow the gear: follow_gear)
  // Every part of the creature's state that a step changes, in one struct of named parts
  // (state/creature.hpp); the names below are its parts.
  CreatureState now;
  BodyState& state = now.body;
  LegState& leg_state = now.legs;
  BodyHistory& history = now.history;
  BrainState& brain_state = now.brain;
  bool& touching_obstacle = now.touching_obstacle;
  std::int64_t& obstacle_hits = now.obstacle_hits;
  // the legs' rules scratch of a backend that steps every body at once (Bullet: the rules of
  // every body, then one step, then the headings); empty under the native one, whose bodies,
  // stepped one after the other, share World::Impl::leg_scratch
  LegScratch leg_scratch;
  std::vector<double> theta_at_t;  // (Bullet) each leg's angle at t, before the rules move the swinging ones on
  // its section frames by heading, under the native backend in a world of two or more bodies
  // (the shared scratch then holds the last body's; empty otherwise: the scratch keeps them)
  FrameCache frames;
  std::vector<int> near_obstacles;  // obstacles near the body this step (capacity reserved)
  // the broadphase's answer for a box grown by kNearMargin around the body's (a Verlet
  // list): reused, filtered, while the box a step needs stays inside it (capacity reserved)
  std::vector<int> near_cache;
  Eigen::Vector3d cache_lo = Eigen::Vector3d::Zero(), cache_hi = Eigen::Vector3d::Zero();
  int cache_obstacles = -1;  // obstacles in the world when near_cache was found (-1: none)
  BrainModel brain;
  std::vector<std::shared_ptr<BrainMode>> user_modes;
  Perception perception;
  std::vector<int> antenna_near;  // broadphase buffer of the antennas
  Placement placement;            // as given to World::add_millipede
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
  // the bodies' boxes at t and the grid over them (stage index; rebuilt every step when there
  // are two or more bodies), and a query's answer (capacity reserved: K)
  BodyIndex bodies;
  std::vector<int> neighbours;
  std::int64_t control_every = 1;  // steps per control tick
  mutable UseFlag user{};          // the thread stepping or changing the world now (in_use.hpp)
  // the mechanics backend (WorldParams.backend), made with the first millipede (the
  // terrain is fixed then), over the scene (the world's geometry, as the backend sees it)
  std::unique_ptr<Mechanics> mechanics;
  Scene scene;
  // what the backend reads and writes of each body (mechanics.hpp), body k at k
  std::vector<BodyIn> in;
  std::vector<BodyOut> out;
  // The rules' scratch of the body being stepped under the native backend (the stages run
  // body by body, so one set serves them all and stays in the cache; sized to the longest
  // body, the frames' cache of LegScratch keyed by the heading it was computed for, so that
  // a body reads only what it or, for the same heading, another body computed: the same
  // numbers).
  LegScratch leg_scratch;
  int scratch_n = 0;  // sections the shared scratch is sized for
  Checkpoint checkpoint;  // the rollback's (step/checkpoint.hpp)

  // The legs' scratch of body c in this world's backend.
  LegScratch& scratch_of(Millipede::Impl& c) {
    return mechanics && mechanics->steps_each_body() ? leg_scratch : c.leg_scratch;
  }

  bool profiling = false;  // World::profiling: the stages' timers (Stopwatch) run
  Profile profile;         // what they measured

  Millipede::Impl& body(std::size_t i) { return creatures[i]->internal(); }
};

}  // namespace millipede
