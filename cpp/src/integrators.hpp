#pragma once
// The three body integrators (MODEL.md section 2). Each advances a body from t to t + dt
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
//   implicit         linearised backward Euler with the full spring Jacobian (Baraff &
//                    Witkin 1998): (M + dt C + dt^2 K) dv = dt (f + dt (df/dx) v), with
//                    the link stiffness block k_s [d^d^T + max(0, 1 - L/l)(I - d^d^T)]
//                    (clamped so the matrix stays SPD under compression) and damping
//                    block k_d d^d^T. Block-tridiagonal with 3x3 blocks, O(N) block
//                    Thomas solve; loads add to the diagonal blocks.
// Pinned nodes keep their position and zero velocity in all three.
// Nothing here allocates: every buffer lives in a Workspace sized once per body.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "body.hpp"

namespace millipede {

struct Workspace {
  std::vector<Eigen::Vector3d> force;      // total force at t [N] (N)
  std::vector<Eigen::Matrix3d> diag;       // implicit: diagonal blocks (N)
  std::vector<Eigen::Matrix3d> off;        // implicit: off-diagonal blocks A(l, l+1) = A(l+1, l) (N-1)
  std::vector<Eigen::Vector3d> rhs;        // right-hand side, then solution (N)
  std::vector<Eigen::Vector3d> sdiag;      // implicit_scalar: diagonal per coordinate (N)
  std::vector<double> soff;                // implicit_scalar: shared off-diagonal (N-1)
  std::vector<Eigen::Vector3d> ldir;       // implicit: link directions d^ (N-1)
  std::vector<double> lalpha, lbeta;       // implicit: link blocks B = alpha d^d^T + beta I (N-1)
  std::vector<std::array<double, 6>> winv; // implicit: S_k^{-1}, symmetric (xx xy xz yy yz zz) (N)

  void resize(int n);
};

// Each returns false if its linear solve met a singular pivot (the state is then left
// unchanged); true otherwise. They do not check the result for divergence: World does.
bool step_explicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                   Workspace& ws);
bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                   Workspace& ws);
bool step_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                          Workspace& ws);

// Assembly of the two implicit systems, exposed so that tests and benchmarks can solve
// exactly the same system by other means.
// implicit: fills ws.diag, ws.off, ws.rhs with A dv = b (dv = v(t+dt) - v(t)).
void assemble_implicit(const BodyModel& model, const Loads& loads, double dt,
                       const BodyState& state, Workspace& ws);
// implicit_scalar: fills ws.sdiag, ws.soff, ws.rhs with A_c u_c = b_c for each
// coordinate c (u = x(t+dt) - x(t)).
void assemble_implicit_scalar(const BodyModel& model, const Loads& loads, double dt,
                              const BodyState& state, Workspace& ws);

}  // namespace millipede
