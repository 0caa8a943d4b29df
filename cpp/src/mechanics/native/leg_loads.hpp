#pragma once
// The planted legs' mechanics under the native backend (MODEL.md 3): their loads on the nodes
// with their Jacobians (support, rigidity, motor, friction), the feet's return onto the
// friction cone, and the planted legs after the solve (angles from the feet, slipping feet slid).

#include <Eigen/Core>

#include "geometry/ground.hpp"
#include "geometry/obstacles.hpp"
#include "state/body.hpp"
#include "state/legs.hpp"

namespace millipede {

// The force F on the friction disc |F| <= cap nearest T in the metric B^-1 (B symmetric positive
// semi-definite): T itself inside the disc, else F = (I + lambda B)^-1 T with lambda > 0 such that
// |F| = cap (an associated return mapping: the foot slides by dt B^-1 (F - T) = -dt lambda F,
// along the force). `tangent` (optional): dF/d(dv) = -S with F = T(dv) = a - B dv, S symmetric
// positive semi-definite (zero if T is inside: the caller's stuck Jacobian applies).
Eigen::Vector2d friction_return(const Eigen::Vector2d& T, const Eigen::Matrix2d& B, double cap,
                                Eigen::Matrix2d* tangent = nullptr);
// The returns of many feet at once, as the loads solve them (interleaved, two lanes at a time
// where the machine has SSE2): F[q] = friction_return(T[q], B[q], cap[q], &tangent[q]), bit
// for bit. `lanes`: count lanes of scratch.
void friction_return_batch(int count, const Eigen::Vector2d* T, const Eigen::Matrix2d* B, const double* cap,
                           Eigen::Vector2d* F, Eigen::Matrix2d* tangent, ReturnLane* lanes);
// Stage "loads": the forces of the planted legs on their nodes, with their Jacobians.
// Uses the frames and hips that coordinate_legs left in `scratch` (same state).
// The planted foot's height is its anchor's.
void add_leg_loads(const LegModel& legs, const BodyModel& model, const BodyState& body, double dt, bool is_explicit, LegScratch& scratch, LegState& state, Loads& loads);

// After the integration: planted legs' angles from their anchors, slipping feet slid.
// Obstacles: those coordinate_legs sorted by section (LegScratch::section_near).
void update_planted_legs(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                         LegScratch& scratch, const BodyState& body, LegState& state);

}  // namespace millipede
