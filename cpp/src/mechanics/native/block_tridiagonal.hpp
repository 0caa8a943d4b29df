#pragma once
// O(N) solvers for the two linear systems of the implicit integrators.
//
// Why these and not Eigen's sparse solvers: the systems are (block-)tridiagonal by
// construction (each node is linked to its two neighbours only), so the Thomas
// algorithm (a block LU without pivoting) solves them in O(N) with no fill-in and no
// allocation: the factor overwrites the diagonal and the solution overwrites the
// right-hand side, in buffers sized once per millipede. The systems of `implicit` are
// symmetric positive definite (mass plus clamped spring Jacobians), for which block
// elimination without pivoting is stable; the paper's scalar scheme can lose
// definiteness under strong compression, so both solvers check every pivot and report
// failure instead of dividing by ~0.

#include <Eigen/Core>

namespace millipede {

// Solves A x = r for a block-tridiagonal A with 3x3 blocks, in place.
//   lower[i] = A(i+1, i), upper[i] = A(i, i+1)   for i = 0..n-2
//   diag[i]  = A(i, i)                           for i = 0..n-1 (overwritten: inverses of
//                                                 the Schur complements)
//   rhs[i]                                       (overwritten: the solution x)
// Returns false (leaving the buffers undefined) if a pivot block is singular or not finite.
bool solve_block_tridiagonal(int n, const Eigen::Matrix3d* lower, Eigen::Matrix3d* diag, const Eigen::Matrix3d* upper,
                             Eigen::Vector3d* rhs);

// Solves three scalar tridiagonal systems at once, one per coordinate, in place. The
// systems share their off-diagonals (lower[i] = A(i+1, i), upper[i] = A(i, i+1)); their
// diagonals may differ per coordinate: diag[i](c) is A_c(i, i) (overwritten: scratch).
// rhs[i](c) is overwritten by the solution. Returns false on a zero or non-finite pivot.
bool solve_tridiagonal3(int n, const double* lower, Eigen::Vector3d* diag, const double* upper, Eigen::Vector3d* rhs);

}  // namespace millipede
