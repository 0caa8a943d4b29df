#pragma once
// The four body integrators (MODEL.md section 2). Each advances a body from t to t + dt
// under its link forces and the external Loads of the step, writing into BodyState.
//
//   explicit         paper eqs. 6-7, symplectic Euler: v' = v + dt f(x, v) / m; x' = x + dt v'.
//                    Cheap, but stable only while dt < ~sqrt(m / k) (the chain's highest
//                    mode is 2 sqrt(k / m)).
//   implicit_scalar  paper eqs. 8-13: x' = x + dt v + dt^2 f' / m with the link force
//                    f' = a (x'_j - x'_i), a = k_s (1 - L / l) + k_d ldot / l frozen at t
//                    (the paper's (l^t - l^{t-1}) / dt is ldot = (v_j - v_i) . d^ here, the
//                    same to first order without keeping the previous lengths). That is
//                    one scalar tridiagonal matrix for x, y and z (the contact terms add
//                    to its diagonal per coordinate); the paper inverted it densely, here
//                    it is a Thomas solve. Under strong compression a < 0 and the matrix
//                    can lose definiteness: that is the paper's scheme, and it is checked.
//                    Bending is explicit (a force in Loads).
//   implicit         linearised backward Euler with the full spring Jacobian (Baraff &
//                    Witkin 1998): (M + dt C + dt^2 K) dv = dt (f + dt (df/dx) v), with
//                    the link stiffness block k_s [d^d^T + max(0, 1 - L/l)(I - d^d^T)]
//                    (clamped so the matrix stays SPD under compression), damping block
//                    k_d d^d^T; with WorldParams::implicit_bending also the bending
//                    energy's Gauss-Newton Hessian (below), else the bending force is
//                    explicit (a force in Loads). Loads add to the diagonal blocks.
//   bdf2             the same linearisation in the second-order backward differentiation
//                    formula: x' = (4x - x_prev)/3 + h v', v' = (4v - v_prev)/3 + h a',
//                    h = 2 dt / 3. One solve per step with the same matrix as implicit
//                    with the bending in it (dt replaced by h); it keeps the last step's increments of x and v
//                    (BodyHistory, part of the state) and takes a backward Euler step
//                    when it has none (the first step, or after the state was set).
//
// Bending in the solve: the energy k_b (1 - a^.b^) at node i (links a, b) is exactly
// k_b |r|^2 / 2 with r = b^ - a^; its Gauss-Newton Hessian k_b J^T J (J = dr/dx:
// P_a = (I - a^a^T)/|a| on node i-1, -(P_a + P_b) on node i, P_b on node i+1) is positive
// semi-definite, exact when the body is straight, and leaves out k_b r . d^2 r/dx^2, of
// order |r| = 2 sin(angle / 2) of it. It couples nodes i-1 and i+1: the matrix is block
// pentadiagonal (3x3 blocks, symmetric positive definite), solved by block elimination in
// O(N) without fill-in beyond the band. The back substitution keeps, per node, the inverse
// of its Schur complement (6 numbers), its modified coupling to the next node (9), the
// right-hand side (3) and the link's direction and inverse length (4): 176 bytes a node;
// the coupling two nodes on, k_b h^2 P_a P_b, is recomputed from the link directions.
// It costs more than the tridiagonal solve of the links alone (every coupling block a
// general 3x3 instead of alpha d^d^T + beta I: about 1.3 us more a step at 20 nodes), so
// `implicit` takes it only when WorldParams.implicit_bending is set; otherwise the bending
// force is explicit (stable while dt^2 16 k_b / L^2 < 4 m, ~5 ms at the defaults) and the
// system block-tridiagonal (112 bytes a node).
// Pinned nodes keep their position and zero velocity in all of them.
// Nothing here allocates: every buffer lives in a Workspace sized once per body for its
// integrator (Workspace::resize).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "state/body.hpp"

namespace millipede {

// A symmetric 3x3 matrix by its upper triangle: xx xy xz yy yz zz.
using Sym3 = std::array<double, 6>;

struct Workspace {
  std::vector<Eigen::Vector3d> force;      // explicit: total force at t [N] (N)
  std::vector<Eigen::Vector3d> rhs;        // implicit: right-hand side, then solution (N)
  std::vector<Sym3> winv;                  // implicit, bdf2: inverses of the Schur complements (N)
  std::vector<Eigen::Matrix3d> upper;      // implicit, bdf2: row k's coupling to k+1 after elimination (N-1)
  std::vector<Eigen::Vector3d> ldir;       // implicit, bdf2: link directions d^ (N-1)
  std::vector<double> linv;                // implicit, bdf2: inverse link lengths [1/m] (N-1)
  std::vector<double> lalpha, lbeta;       // implicit, bending explicit: link blocks alpha d^d^T + beta I (N-1)
  std::vector<Eigen::Vector3d> sdiag;      // implicit_scalar: diagonal per coordinate (N)
  std::vector<double> soff;                // implicit_scalar: shared off-diagonal (N-1)

  // Sizes the buffers `integrator` uses for n nodes (the others are left empty);
  // bending_in_solve: implicit's pentadiagonal system (bdf2 always has it).
  void resize(int n, Integrator integrator, bool bending_in_solve = true);
  // Heap bytes the buffers hold.
  std::size_t bytes() const;
};

// Each returns false if its linear solve met a singular pivot (the state is then left
// unchanged); true otherwise. They do not check the result for divergence: World does.
bool step_explicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws);
// bending_in_solve: the bending energy's Jacobian in the system (pentadiagonal; ws sized
// so); false: the bending force in `loads` is taken explicitly (tridiagonal, as implicit_scalar).
bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws,
                   bool bending_in_solve = true);
bool step_bdf2(const BodyModel& model, const Loads& loads, double dt, BodyState& state, BodyHistory& history,
               Workspace& ws);
bool step_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws);

// The system of implicit (and of bdf2's backward Euler start) as blocks, for tests and
// benchmarks that solve exactly the same system by other means: A dv = b with
//   diag[i] = A(i, i), off[i] = A(i, i+1) = A(i+1, i)^T, off2[i] = A(i, i+2) = A(i+2, i)^T.
struct BlockSystem {
  std::vector<Eigen::Matrix3d> diag;   // (N)
  std::vector<Eigen::Matrix3d> off;    // (N-1)
  std::vector<Eigen::Matrix3d> off2;   // (N-2)
  std::vector<Eigen::Vector3d> rhs;    // (N)
};
// Fills `sys` (sized here) with implicit's system, dv = v(t+dt) - v(t).
void assemble_implicit(const BodyModel& model, const Loads& loads, double dt, const BodyState& state, BlockSystem& sys,
                       bool bending_in_solve = true);
// implicit_scalar: fills ws.sdiag, ws.soff, ws.rhs with A_c u_c = b_c for each
// coordinate c (u = x(t+dt) - x(t)).
void assemble_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, const BodyState& state,
                              Workspace& ws);

}  // namespace millipede
