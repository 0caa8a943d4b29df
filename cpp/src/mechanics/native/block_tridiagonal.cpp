#include "mechanics/native/block_tridiagonal.hpp"

#include <cmath>

#include <Eigen/LU>

namespace millipede {

namespace {

// Inverse of a 3x3 block by cofactors; false if it is (numerically) singular.
bool invert3(const Eigen::Matrix3d& a, Eigen::Matrix3d& inv) {
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  bool invertible = false;
  double det = 0.0;
  a.computeInverseAndDetWithCheck(inv, det, invertible, 1e-14 * scale * scale * scale);
  return invertible && std::isfinite(det);
}

}  // namespace

bool solve_block_tridiagonal(int n, const Eigen::Matrix3d* lower, Eigen::Matrix3d* diag, const Eigen::Matrix3d* upper,
                             Eigen::Vector3d* rhs) {
  if (n <= 0) return true;
  // forward elimination: S_0 = D_0, S_i = D_i - L_{i-1} S_{i-1}^{-1} U_{i-1};
  // diag[i] <- S_i^{-1}, rhs[i] <- y_i = r_i - L_{i-1} S_{i-1}^{-1} y_{i-1}
  Eigen::Matrix3d inv;
  if (!invert3(diag[0], inv)) return false;
  diag[0] = inv;
  for (int i = 1; i < n; ++i) {
    const Eigen::Matrix3d w = lower[i - 1] * diag[i - 1];  // L_{i-1} S_{i-1}^{-1}
    const Eigen::Matrix3d s = diag[i] - w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
    if (!invert3(s, inv)) return false;
    diag[i] = inv;
  }
  // back substitution: x_{n-1} = S^{-1} y_{n-1}, x_i = S_i^{-1} (y_i - U_i x_{i+1})
  rhs[n - 1] = diag[n - 1] * rhs[n - 1];
  for (int i = n - 2; i >= 0; --i) {
    rhs[i] = diag[i] * (rhs[i] - upper[i] * rhs[i + 1]);
  }
  return true;
}

bool solve_tridiagonal3(int n, const double* lower, Eigen::Vector3d* diag, const double* upper, Eigen::Vector3d* rhs) {
  if (n <= 0) return true;
  // forward sweep: diag[i] <- pivot_i, rhs[i] <- y_i
  for (int c = 0; c < 3; ++c) {
    const double p = diag[0](c);
    if (!(std::abs(p) > 0.0) || !std::isfinite(p)) return false;
  }
  for (int i = 1; i < n; ++i) {
    const Eigen::Vector3d w = lower[i - 1] * diag[i - 1].cwiseInverse();
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w.cwiseProduct(rhs[i - 1]);
    for (int c = 0; c < 3; ++c) {
      const double p = diag[i](c);
      if (!(std::abs(p) > 1e-300) || !std::isfinite(p)) return false;
    }
  }
  // back substitution
  rhs[n - 1] = rhs[n - 1].cwiseQuotient(diag[n - 1]);
  for (int i = n - 2; i >= 0; --i) {
    rhs[i] = (rhs[i] - upper[i] * rhs[i + 1]).cwiseQuotient(diag[i]);
  }
  return true;
}

}  // namespace millipede
