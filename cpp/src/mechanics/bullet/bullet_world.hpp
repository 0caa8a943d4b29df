#pragma once
// The Bullet mechanics backend (WorldParams.backend = "bullet"; MODEL.md 9).
//
// The same MillipedeParams give the same creature, built of Bullet (double precision)
// objects in one btDiscreteDynamicsWorld per World:
//   nodes   a btRigidBody sphere of radius body_width / 2 per section, its mass the
//           section's less its legs'; it does not rotate (angular factor 0): its yaw is set
//           to the section's heading before each step, as the native model takes the
//           section's orientation kinematically (MODEL.md 3)
//   links   spring-dampers k_s, k_d and the bending forces, applied as external forces from
//           the state at t (the native link and bending functions): physically the native
//           model, integrated by Bullet's symplectic Euler. Not btGeneric6DofSpring2
//           Constraint: it clamps a spring's stiffness to m / (16 dt^2), m the two bodies'
//           reduced mass, so that omega dt <= 1/4: at dt = 2 ms and 2 g nodes 15.6 N/m, where
//           the default link is 40 N/m (it keeps 40 N/m only for dt < 1.25 ms); forces of our
//           own keep the stiffness at any dt the explicit step is stable at (omega_max dt < 2)
//   legs    a rigid capsule (leg_radius, hip to foot) per leg, mass 20% of the section's (kLegMassFraction), on a
//           btHingeConstraint about the vertical through the hip, limits +-theta_max (exact:
//           stop ERP 1, bias 1, no bounce), driven by the hinge's velocity motor with an
//           impulse limit motor_torque_limit dt: in stance at -push_speed (held at the rear
//           limit), in swing toward the angle the rules chose for this step (the swing's
//           speed, stalls), rigid up to its cap (the native servo has a gain); the push rate
//           and the torque limit are the body's leg model's at each step (BulletBodyStep::legs), so
//           that they follow the gear (Millipede::set_gear, a brain's, a blob's)
//   feet    the capsule's end on the ground: a soft contact of stiffness foot_stiffness and
//           damping foot_damping (Bullet's per-contact stiffness and damping, an implicit
//           spring-damper through the solver's ERP/CFM), Coulomb friction foot_friction (two
//           friction directions, a friction pyramid); in swing the foot's ground contact is
//           filtered out (the swing lift: the foot passes above the ground)
//   contact nodes with the ground, obstacles and other millipedes' nodes: ground_stiffness,
//           ground_damping, ground_friction, as soft contacts; legs with obstacles alike
//   ground  a btStaticPlaneShape, and the height field as a btHeightfieldTerrainShape
//   shapes  Box, Sphere, Cylinder as Bullet primitives, Mesh as a btBvhTriangleMeshShape
//
// One Bullet step per world step (stepSimulation(dt, 0, dt)); sleeping off. Determinism and
// state. Every step starts from the library's own state: node positions, velocities and
// headings (BodyState) and leg angles (LegState), written into the Bullet bodies; each
// leg's hinge rate is derived from them (the native legs are massless: the state has no
// rate): a swinging leg's the rate the rules command for the step, a planted leg's the
// rate that keeps its foot still over its moving node. Contact manifolds are cleared before
// the collision pass (no point persists from one step to the next) and the constraint
// solver is given every body, contact manifold (sorted by the pair's bodies) and joint in a
// fixed order, without warm starting: a step is a function of the state the World
// serialises, so that get_state/set_state restore a Bullet run bitwise and the same seed
// gives the same run.

#include <cstdint>
#include <memory>

#include "mechanics/native/contacts.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "millipede/params.hpp"
#include "millipede/shapes.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"

namespace millipede {

// One millipede, as a Bullet step reads and writes it.
struct BulletBodyStep {
  const BodyModel* model = nullptr;
  const LegModel* legs = nullptr;   // the body's leg model now: the gear's push rate, the torque limit
  BodyState* state = nullptr;        // in: x, v, headings at t; out: x, v at t + dt
  const std::vector<double>* theta_at_t = nullptr;  // the legs' angles at the start of the step
  LegState* legs_state = nullptr;    // in: the rules' decisions (stance, swing angles);
                                     // out: angles, planted feet, slipping at t + dt
  bool hit = false;                  // out: a node or leg touched an obstacle in the step
};

class BulletMechanics {
 public:
  // The world's parameters and ground (plane and height field), fixed from now on.
  BulletMechanics(const WorldParams& params, const GroundModel& ground);
  ~BulletMechanics();
  BulletMechanics(const BulletMechanics&) = delete;
  BulletMechanics& operator=(const BulletMechanics&) = delete;

  // Adds a static obstacle (a valid shape).
  void add_obstacle(const Shape& shape);
  // Adds a millipede's bodies, posed as `state` places them (its nodes; its legs at theta =
  // 0): returns its index (0, 1, ... in order).
  int add_body(const BodyModel& model, const LegModel& legs, const BodyState& state);
  // One Bullet step of every millipede added (bodies[i] is millipede i, count all of them).
  void step(double dt, BulletBodyStep* bodies, int count);
  // Contact points in the last step (diagnostics).
  int contact_count() const;
  // Leg-steps in the last step whose motor was at its impulse cap (diagnostics).
  std::int64_t motor_capped() const;

  // Mass of a leg as a fraction of its section's mass (the node has the rest: a section
  // weighs segment_mass). The native legs are massless; Bullet's iterative solver needs
  // legs not too light against their node to hold the hinges: a standing body's sag
  // (analytic 0.4905 mm at the defaults) came out 1.09 mm with legs of 5% and 30
  // iterations, 0.55 mm with 15%, 0.5135 mm with 20%, 0.4930 mm with 25% (300 iterations
  // and 5%: 0.4906 mm): solver error, not physics.
  static constexpr double kLegMassFraction = 0.2;
  // Iterations of Bullet's sequential-impulse solver per step (its default is 10).
  static constexpr int kSolverIterations = 30;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace millipede
