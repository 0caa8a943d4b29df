#pragma once
// External loads of the body: gravity and the ground.
//
// The ground is a penalty contact (a stiff spring-damper along the normal that only
// pushes) with regularised Coulomb friction. Why penalty and not a velocity constraint:
// every load then enters the integrators the same way, as a force with its Jacobians
// (Loads::K, Loads::C), and the implicit integrators treat the contact implicitly, so a
// stiff ground stays stable at any dt the springs allow; the depth it allows is
// m g / k_g at rest (0.01 mm for a 2 g node at the default 2000 N/m).
//
// Friction: f_t = -c_t v_t with c_t = mu N / max(|v_t|, v_slip): Coulomb (|f_t| = mu N)
// while sliding faster than v_slip, viscous below it (so a resting body is held, not
// jittered). The implicit integrators take c_t into their damping block (stable for any
// c_t); the explicit one caps c_t at m / dt so that friction can stop a node in one step
// but never reverse it.

#include <vector>

#include "geometry/ground.hpp"
#include "millipede/params.hpp"
#include "state/body.hpp"

namespace millipede {

// Adds gravity (-g z^ per unit mass) to loads.f.
void add_gravity(const BodyModel& model, double gravity, Loads& loads);
// Starts the loads of a step: loads.f = gravity alone, no Jacobian entries (one pass).
void start_loads(const BodyModel& model, double gravity, Loads& loads);

// Adds the ground contacts of the nodes (after the other loads: an implicit contact
// predicts the depth at the end of the step from the loads already in `loads`): normal force, friction, and their Jacobians.
// is_explicit: cap the friction coefficient at m / dt (for the explicit integrator).
void add_ground_contacts(const GroundModel& ground, const BodyModel& model, const BodyState& state, double dt,
                         bool is_explicit, Loads& loads);

// Penalty energy sum k_g depth^2 / 2 of the nodes in contact [J].
double ground_energy(const GroundModel& ground, const BodyModel& model, const BodyState& state);

}  // namespace millipede
