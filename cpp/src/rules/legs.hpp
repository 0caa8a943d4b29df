#pragma once
// The legs' rules (MODEL.md 3-4; docs/gait.md has the rules, their reasons and the
// measurements): the initial state, the gear, the coordination rules (stance or swing, the
// swing's angles, touch-downs and lift-offs), and the headings after the mechanics.

#include <vector>

#include "geometry/ground.hpp"
#include "geometry/legs.hpp"
#include "geometry/obstacles.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"
#include "util/rng.hpp"

namespace millipede {

// Sets the gear `duty` (checked: in [kMinGear, kMaxGear], finite; `field` names it in the
// error) into the state: swing = S duty, push = S (1 - duty), S = gear_sum.
void set_gear(const LegModel& legs, double duty, LegState& state, const char* field);

// Puts the legs in their initial state: all planted at theta = 0, or, with rng, each
// leg's angle uniform in [-theta_max, theta_max] and its state stance/swing with
// probability 1/2, independently.
void init_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, Rng* rng, LegState& state);

// Stage "legs": the coordination rules and the swing motion, evaluated synchronously on
// the state at the start of the step; touch-downs place feet, lift-offs release them.
// Obstacles: a leg may not enter one either. A swinging leg that would stalls (and turns
// back if the body carries it in even so); a foot that
// would come down inside one stays up; a planted leg that the body has pushed into one
// lifts off. `near` lists the obstacles near the body (ObstacleSet::query_box). `frames`
// (optional): the body's own FrameCache, read and kept when the scratch's frames are another
// body's (the same numbers either way).
void coordinate_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, double dt,
                     const ObstacleSet& obstacles, const std::vector<int>& near, LegState& state, LegScratch& scratch,
                     FrameCache* frames = nullptr);

// Stage "headings", after any backend's step (MODEL.md 4): swinging sections follow their
// front links, the head turns toward its objective.
void turn_sections(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                   const LegScratch& scratch, BodyState& body, const LegState& state);

}  // namespace millipede
