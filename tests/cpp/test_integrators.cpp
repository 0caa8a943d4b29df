// Cross-checks of the integrator kernels against slower references of the same system.
#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "alloc_count.hpp"
#include "mechanics/native/block_tridiagonal.hpp"
#include "mechanics/native/contacts.hpp"
#include "mechanics/native/integrators.hpp"
#include "millipede/millipede.hpp"
#include "scenes.hpp"
#include "state/body.hpp"

using namespace millipede;

namespace {

struct Bench {
  BodyModel model;
  BodyState state;
  Loads loads;
  Workspace ws;
};

// A 50-node chain partly sunk into the ground, moving, with two pinned nodes.
Bench make_bench(bool pinned) {
  MillipedeParams p;
  p.segments = 50;
  Bench b;
  b.model = BodyModel::from_params(p);
  b.state.resize(p.segments);
  for (int i = 0; i < p.segments; ++i) {
    const auto k = static_cast<std::size_t>(i);
    b.state.x[k] = Eigen::Vector3d(-0.0101 * i, 0.002 * std::sin(0.7 * i), 0.0039 + 0.001 * std::cos(1.3 * i));
    b.state.v[k] = Eigen::Vector3d(0.02 * std::cos(0.4 * i), 0.01 * std::sin(i), -0.03 * std::sin(0.9 * i));
  }
  if (pinned) {
    b.model.pinned[0] = 1;
    b.model.pinned[17] = 1;
    b.state.v[0].setZero();
    b.state.v[17].setZero();
  }
  b.loads.resize(p.segments);
  b.ws.resize(p.segments, Integrator::implicit);
  add_gravity(b.model, 9.81, b.loads);
  add_ground_contacts(GroundModel::from_params(WorldParams{}), b.model, b.state, 1e-3, false, b.loads);
  return b;
}

}  // namespace

namespace {

// The dense 3N x 3N matrix and right-hand side of a BlockSystem.
void to_dense(const BlockSystem& sys, Eigen::MatrixXd& a, Eigen::VectorXd& b) {
  const auto n = static_cast<Eigen::Index>(sys.diag.size());
  a.setZero(3 * n, 3 * n);
  b.resize(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    a.block<3, 3>(3 * i, 3 * i) = sys.diag[u];
    b.segment<3>(3 * i) = sys.rhs[u];
    if (i + 1 < n) {
      a.block<3, 3>(3 * i, 3 * i + 3) = sys.off[u];
      a.block<3, 3>(3 * i + 3, 3 * i) = sys.off[u].transpose();
    }
    if (i + 2 < n) {
      a.block<3, 3>(3 * i, 3 * i + 6) = sys.off2[u];
      a.block<3, 3>(3 * i + 6, 3 * i) = sys.off2[u].transpose();
    }
  }
}

}  // namespace

TEST_CASE("the fused implicit step (bending in the solve) equals a dense solve of the assembled system",
          "[integrators]") {
  for (bool pinned : {false, true}) {
    DYNAMIC_SECTION((pinned ? "with" : "without") << " pinned nodes") {
      Bench a = make_bench(pinned);
      Bench b = make_bench(pinned);
      REQUIRE(a.loads.jacobian_count() > 0);  // the ground contacts are in the system
      REQUIRE(a.model.k_b > 0.0);             // and the bending
      const double dt = 4e-3;
      // reference: the block pentadiagonal matrix, assembled, solved densely
      BlockSystem sys;
      assemble_implicit(a.model, a.loads, dt, a.state, sys);
      double coupling = 0.0;  // the bending's coupling two nodes on is in it
      for (const auto& m : sys.off2) coupling = std::max(coupling, m.cwiseAbs().maxCoeff());
      CHECK(coupling > 1e-3 * a.model.mass[0]);
      Eigen::MatrixXd A;
      Eigen::VectorXd rhs;
      to_dense(sys, A, rhs);
      CHECK((A - A.transpose()).cwiseAbs().maxCoeff() < 1e-14 * A.cwiseAbs().maxCoeff());
      Eigen::LLT<Eigen::MatrixXd> llt(A);
      REQUIRE(llt.info() == Eigen::Success);  // symmetric positive definite
      const Eigen::VectorXd dv_ref = A.partialPivLu().solve(rhs);
      // the library's step
      const BodyState before = b.state;
      REQUIRE(step_implicit(b.model, b.loads, dt, b.state, b.ws));
      double worst = 0.0, scale = 0.0;
      for (int i = 0; i < a.model.n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const Eigen::Vector3d dv = b.state.v[k] - before.v[k];
        worst = std::max(worst, (dv - dv_ref.segment<3>(3 * i)).cwiseAbs().maxCoeff());
        scale = std::max(scale, dv.cwiseAbs().maxCoeff());
        CHECK((b.state.x[k] - (before.x[k] + dt * b.state.v[k])).cwiseAbs().maxCoeff() < 1e-15);
      }
      INFO("largest difference in dv " << worst << " m/s, largest dv " << scale << " m/s");
      CHECK(worst < 1e-12 * std::max(scale, 1.0));
      if (pinned) {
        CHECK(b.state.v[17].isZero(0.0));
        CHECK(b.state.x[17] == before.x[17]);
      }
    }
  }
}

TEST_CASE("with the bending explicit the implicit system is block-tridiagonal and the generic block Thomas solves it",
          "[integrators]") {
  for (bool no_bending : {false, true}) {
    DYNAMIC_SECTION((no_bending ? "k_b = 0, pentadiagonal solve" : "k_b > 0, bending explicit: tridiagonal solve")) {
      Bench a = make_bench(true);
      Bench b = make_bench(true);
      if (no_bending) a.model.k_b = b.model.k_b = 0.0;
      const bool in_solve = no_bending;  // k_b = 0 through the pentadiagonal kernel; else the tridiagonal one
      b.ws.resize(b.model.n, Integrator::implicit, in_solve);
      const double dt = 1e-3;
      BlockSystem sys;
      assemble_implicit(a.model, a.loads, dt, a.state, sys, in_solve);
      for (const auto& m : sys.off2) CHECK(m.isZero(0.0));
      std::vector<Eigen::Matrix3d> lower(sys.off.size());
      for (std::size_t i = 0; i < lower.size(); ++i) lower[i] = sys.off[i].transpose();
      REQUIRE(solve_block_tridiagonal(a.model.n, lower.data(), sys.diag.data(), sys.off.data(), sys.rhs.data()));
      const BodyState before = b.state;
      REQUIRE(step_implicit(b.model, b.loads, dt, b.state, b.ws, in_solve));
      double worst = 0.0;
      for (int i = 0; i < a.model.n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        worst = std::max(worst, (b.state.v[k] - before.v[k] - sys.rhs[k]).cwiseAbs().maxCoeff());
      }
      CHECK(worst < 1e-13);
    }
  }
}

TEST_CASE("bdf2: its first step is backward Euler's, later steps solve its own equations", "[integrators]") {
  Bench a = make_bench(true);
  Bench b = make_bench(true);
  Workspace wb;
  wb.resize(b.model.n, Integrator::bdf2);
  BodyHistory h;
  h.resize(b.model.n);
  const double dt = 2e-3;
  const BodyState x0 = b.state;
  REQUIRE(step_implicit(a.model, a.loads, dt, a.state, a.ws));
  REQUIRE(step_bdf2(b.model, b.loads, dt, b.state, h, wb));
  CHECK(h.valid == 1);
  for (std::size_t k = 0; k < b.state.x.size(); ++k) {
    CHECK(b.state.x[k] == a.state.x[k]);
    CHECK(b.state.v[k] == a.state.v[k]);
    CHECK((h.dx[k] - (b.state.x[k] - x0.x[k])).cwiseAbs().maxCoeff() < 1e-15);
  }
  // a second step: x2 = (4 x1 - x0) / 3 + h v2 and v2 = (4 v1 - v0) / 3 + h a(x2, v2),
  // linearised at (x1, v1): (M + h C + h^2 K) dv = h (f - K q) + M (v1 - v0) / 3 with
  // q = (x1 - x0) / 3 + h v1. Reference: implicit's assembled system at step h (whose
  // right-hand side has q = h v1), corrected by -h K (x1 - x0) / 3 + M (v1 - v0) / 3, with K
  // read off the systems at h and 2 h, solved densely.
  const BodyState x1 = b.state;
  const double hh = 2.0 * dt / 3.0;
  BlockSystem s1, s2;
  assemble_implicit(b.model, b.loads, hh, x1, s1);
  assemble_implicit(b.model, b.loads, 2.0 * hh, x1, s2);
  Eigen::MatrixXd A1, A2;
  Eigen::VectorXd r1, r2;
  to_dense(s1, A1, r1);
  to_dense(s2, A2, r2);
  const auto n3 = A1.rows();
  Eigen::VectorXd mass(n3), dx(n3), dvp(n3);
  for (Eigen::Index i = 0; i < n3; ++i) {
    const auto k = static_cast<std::size_t>(i / 3);
    mass(i) = b.model.pinned[k] ? 0.0 : b.model.mass[k];
    dx(i) = x1.x[k][i % 3] - x0.x[k][i % 3];
    dvp(i) = x1.v[k][i % 3] - x0.v[k][i % 3];
  }
  Eigen::MatrixXd M = mass.asDiagonal();
  for (Eigen::Index i = 0; i < n3; ++i)
    if (mass(i) == 0.0) M(i, i) = 1.0;  // pinned rows: identity
  const Eigen::MatrixXd K = (A2 - 2.0 * A1 + M) / (2.0 * hh * hh);
  Eigen::VectorXd rhs = r1 - hh * (K * dx) / 3.0 + mass.asDiagonal() * dvp / 3.0;
  for (Eigen::Index i = 0; i < n3; ++i)
    if (mass(i) == 0.0) rhs(i) = 0.0;
  const Eigen::VectorXd dv_ref = A1.partialPivLu().solve(rhs);
  REQUIRE(step_bdf2(b.model, b.loads, dt, b.state, h, wb));
  double worst = 0.0, scale = 0.0;
  for (Eigen::Index i = 0; i < n3; ++i) {
    const auto k = static_cast<std::size_t>(i / 3);
    const double dv = b.state.v[k][i % 3] - x1.v[k][i % 3];
    worst = std::max(worst, std::abs(dv - dv_ref(i)));
    scale = std::max(scale, std::abs(dv));
  }
  INFO("largest difference in dv " << worst << " m/s, largest dv " << scale << " m/s");
  CHECK(worst < 1e-9 * std::max(scale, 1e-3));
  for (std::size_t k = 0; k < b.state.x.size(); ++k) {
    const Eigen::Vector3d expected = (4.0 * x1.x[k] - x0.x[k]) / 3.0 + hh * b.state.v[k];
    CHECK((b.state.x[k] - expected).cwiseAbs().maxCoeff() < 1e-15);
    if (b.model.pinned[k]) CHECK(b.state.v[k].isZero(0.0));
  }
}

TEST_CASE("the step allocates nothing, under every integrator", "[integrators][memory]") {
  for (int which = 0; which < 5; ++which) {
    const Integrator integrator = which == 4 ? Integrator::implicit : static_cast<Integrator>(which);
    DYNAMIC_SECTION(to_string(integrator) << (which == 4 ? " (implicit_bending)" : "")) {
      WorldParams wp;
      wp.integrator = integrator;
      wp.implicit_bending = which == 4;
      wp.dt = integrator == Integrator::explicit_euler ? 5e-4 : 2e-3;
      const std::int64_t start = test_alloc::count();
      World w(wp);
      Placement pl;
      pl.random_legs = true;
      pl.brain = false;
      w.add_millipede(MillipedeParams{}, pl);
      REQUIRE(test_alloc::count() > start);  // the count sees the world's allocations
      w.step(50);  // first steps may size what they keep (the near list's first answer)
      const std::int64_t before = test_alloc::count();
      w.step(200);
      CHECK(test_alloc::count() - before == 0);
    }
  }
}
