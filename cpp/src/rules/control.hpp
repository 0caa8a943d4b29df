#pragma once
// The rules' stages of a step that read the world as a whole (world_impl.hpp): the control
// tick, the obstacles near a body, eating.

#include "millipede/world.hpp"

namespace millipede {

class ObstacleSet;

// Stage "control" (every control_period): perception, then the brain, for every millipede
// with one, on the state at the start of the step.
void control_tick(World::Impl& world);
// Stage "near": the obstacles near body `c` (one broadphase query for its bounding box, grown
// by the legs' reach and by what a node can travel in a step dt) into c.near_obstacles.
void find_near(const ObstacleSet& obstacles, double dt, Millipede::Impl& c);
// Eating, once a step with a control tick is known good (at time t [s]): a head within its
// eating radius of food eats it (an "ate" event; home is where it last ate).
void eat_food(World::Impl& world, double t);

}  // namespace millipede
