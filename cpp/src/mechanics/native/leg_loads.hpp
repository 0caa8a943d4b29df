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

// One planted leg's loads before its friction law: support along z, rigidity and motor in
// the horizontal plane (add_leg_loads).
struct LegTerms {
  Eigen::Vector2d H = Eigen::Vector2d::Zero();   // horizontal force on the node [N]
  Eigen::Matrix2d Kh = Eigen::Matrix2d::Zero();  // its stiffness Jacobian (of -H) [N/m]
  Eigen::Matrix2d Ch = Eigen::Matrix2d::Zero();  // its damping Jacobian (of -H) [N s/m]
  double Fz = 0.0;              // support force [N]
  double normal = 0.0;          // the normal force that caps friction [N]
  bool support = false;         // the foot carries its node
  bool planar = false;          // the hip is off the foot horizontally (H, Kh, Ch defined)
};

// One foot's return onto the friction cone, as a lane of an interleaved batch (leg_loads.cpp).
struct ReturnLane {
  Eigen::Vector2d T, e0, e1, F;
  double cap, b0, b1, t0, t1, lo, hi, l, f0, f1, d0, d1;
  bool free0, free1, done, known;  // known: the force was found without Newton steps
};

// The native legs' own scratch of a step: foot_slip = "coulomb"'s linearised feet (empty
// otherwise: resize).
struct SlipScratch {
  // foot_slip = "coulomb" only (empty otherwise: resize_slip): each planted foot's stuck force at
  // the end of the step as the loads linearise it, F(dv) = slip_a - slip_B dv for the change dv
  // of its node's horizontal velocity in the step, its friction limit mu N, and each node's
  // horizontal velocity at the start of the step
  std::vector<Eigen::Vector2d> slip_a;     // (N x 2) [N]
  std::vector<Eigen::Matrix2d> slip_B;     // (N x 2) [N s/m], symmetric positive semi-definite
  std::vector<double> slip_cap;            // (N x 2) [N]
  std::vector<Eigen::Vector2d> slip_v0;    // (N) [m/s]
  // which law the loads took for each planted foot: 0 the stuck one, F(dv) above; a foot that
  // slides on, its return onto the cone, F = slip_F - slip_S dv: 1 with both of B's directions
  // holding (update_planted_legs slides it by B^-1 (F - T)), 2 with one free (it returns T afresh)
  std::vector<Eigen::Vector2d> slip_F;     // (N x 2) [N]
  std::vector<Eigen::Matrix2d> slip_S;     // (N x 2) [N s/m]
  std::vector<std::uint8_t> slip_law;      // (N x 2)
  bool slip_loads = false;                 // add_leg_loads filled them in this step (update_planted_legs clears)
  // the solve's step is backward Euler's, whose linearisation F(dv) is (the mechanics sets it:
  // not under bdf2, whose step the legs' a and B do not follow): a slide that reverses ends held
  bool slip_euler = true;
  // the loads of the planted legs before their sum (N x 2), and the returns of the feet that
  // slide on, solved together (their count: slip_returns)
  std::vector<LegTerms> slip_terms;
  std::vector<ReturnLane> slip_lanes;      // (N x 2)
  std::vector<int> slip_lane_leg;          // (N x 2) the leg of each lane

  // Sizes the arrays for n sections.
  void resize(int n);
  bool empty() const { return slip_v0.empty(); }
};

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
void add_leg_loads(const LegModel& legs, const BodyModel& model, const BodyState& body, double dt, bool is_explicit,
                   const LegScratch& scratch, SlipScratch& slip, LegState& state, Loads& loads);

// After the integration: planted legs' angles from their anchors, slipping feet slid.
// Obstacles: those coordinate_legs sorted by section (LegScratch::section_near).
void update_planted_legs(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                         const LegScratch& scratch, SlipScratch& slip, const BodyState& body, LegState& state);

}  // namespace millipede
