// The O(N) solvers against Eigen's own solvers on the same systems.
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <catch2/catch.hpp>

#include "mechanics/native/block_tridiagonal.hpp"

using millipede::solve_block_tridiagonal;
using millipede::solve_tridiagonal3;

namespace {

struct BlockSystem {
  std::vector<Eigen::Matrix3d> lower, diag, upper;
  std::vector<Eigen::Vector3d> rhs;
};

// Random, well-conditioned (block diagonally dominant), not symmetric.
BlockSystem random_block_system(int n, std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rand3 = [&] {
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m.data()[i] = u(gen);
    return m;
  };
  BlockSystem s;
  s.lower.resize(static_cast<std::size_t>(std::max(n - 1, 0)));
  s.upper.resize(s.lower.size());
  s.diag.resize(static_cast<std::size_t>(n));
  s.rhs.resize(static_cast<std::size_t>(n));
  for (auto& m : s.lower) m = rand3();
  for (auto& m : s.upper) m = rand3();
  for (auto& m : s.diag) m = rand3() + 8.0 * Eigen::Matrix3d::Identity();
  for (auto& r : s.rhs) r = Eigen::Vector3d(u(gen), u(gen), u(gen));
  return s;
}

Eigen::SparseMatrix<double> to_sparse(const BlockSystem& s) {
  const int n = static_cast<int>(s.diag.size());
  std::vector<Eigen::Triplet<double>> t;
  auto put = [&](int bi, int bj, const Eigen::Matrix3d& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.emplace_back(3 * bi + r, 3 * bj + c, m(r, c));
  };
  for (int i = 0; i < n; ++i) put(i, i, s.diag[static_cast<std::size_t>(i)]);
  for (int i = 0; i + 1 < n; ++i) {
    put(i + 1, i, s.lower[static_cast<std::size_t>(i)]);
    put(i, i + 1, s.upper[static_cast<std::size_t>(i)]);
  }
  Eigen::SparseMatrix<double> a(3 * n, 3 * n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

Eigen::VectorXd stack(const std::vector<Eigen::Vector3d>& v) {
  Eigen::VectorXd out(3 * static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out.segment<3>(3 * static_cast<Eigen::Index>(i)) = v[i];
  return out;
}

}  // namespace

TEST_CASE("block Thomas solve matches Eigen on random block-tridiagonal systems", "[solver]") {
  std::mt19937_64 gen(42);
  // dense LU up to N = 1000 (a 3000 x 3000 matrix); at N = 10^4 a dense matrix would take
  // 7.2 GB, so the reference there is Eigen's sparse LU of the same matrix
  for (int n : {2, 3, 5, 10, 100, 1000, 10000}) {
    DYNAMIC_SECTION("N = " << n) {
      BlockSystem s = random_block_system(n, gen);
      const Eigen::SparseMatrix<double> a = to_sparse(s);
      const Eigen::VectorXd b = stack(s.rhs);
      Eigen::VectorXd reference;
      if (n <= 1000) {
        reference = Eigen::MatrixXd(a).partialPivLu().solve(b);
      } else {
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(a);
        REQUIRE(lu.info() == Eigen::Success);
        reference = lu.solve(b);
      }
      REQUIRE(solve_block_tridiagonal(n, s.lower.data(), s.diag.data(), s.upper.data(), s.rhs.data()));
      const double err = (stack(s.rhs) - reference).cwiseAbs().maxCoeff();
      INFO("max abs error " << err << ", |x|_inf " << reference.cwiseAbs().maxCoeff());
      CHECK(err < 1e-10);
      // and the residual of our solution in the original system
      CHECK((a * stack(s.rhs) - b).cwiseAbs().maxCoeff() < 1e-10);
    }
  }
}

TEST_CASE("block Thomas solve reports a singular pivot instead of dividing by zero", "[solver]") {
  std::vector<Eigen::Matrix3d> lower(1, Eigen::Matrix3d::Zero()), upper(1, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Matrix3d> diag(2, Eigen::Matrix3d::Identity());
  diag[1](2, 2) = 0.0;  // singular second block
  std::vector<Eigen::Vector3d> rhs(2, Eigen::Vector3d::Ones());
  CHECK_FALSE(solve_block_tridiagonal(2, lower.data(), diag.data(), upper.data(), rhs.data()));
}

TEST_CASE("scalar Thomas solve matches a dense solve per coordinate", "[solver]") {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {2, 10, 100, 1000}) {
    DYNAMIC_SECTION("N = " << n) {
      std::vector<double> lower(static_cast<std::size_t>(n - 1)), upper(lower.size());
      std::vector<Eigen::Vector3d> diag(static_cast<std::size_t>(n)), rhs(diag.size());
      for (auto& x : lower) x = u(gen);
      for (auto& x : upper) x = u(gen);
      for (auto& d : diag) d = Eigen::Vector3d(4 + u(gen), 4 + u(gen), 4 + u(gen));
      for (auto& r : rhs) r = Eigen::Vector3d(u(gen), u(gen), u(gen));
      std::vector<Eigen::VectorXd> reference;
      for (int c = 0; c < 3; ++c) {
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
        Eigen::VectorXd b(n);
        for (int i = 0; i < n; ++i) {
          a(i, i) = diag[static_cast<std::size_t>(i)](c);
          b(i) = rhs[static_cast<std::size_t>(i)](c);
          if (i + 1 < n) {
            a(i + 1, i) = lower[static_cast<std::size_t>(i)];
            a(i, i + 1) = upper[static_cast<std::size_t>(i)];
          }
        }
        reference.push_back(a.partialPivLu().solve(b));
      }
      REQUIRE(solve_tridiagonal3(n, lower.data(), diag.data(), upper.data(), rhs.data()));
      double err = 0.0;
      for (int c = 0; c < 3; ++c)
        for (int i = 0; i < n; ++i)
          err =
              std::max(err, std::abs(rhs[static_cast<std::size_t>(i)](c) - reference[static_cast<std::size_t>(c)](i)));
      CHECK(err < 1e-10);
    }
  }
}
