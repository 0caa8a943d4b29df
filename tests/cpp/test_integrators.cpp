// Cross-checks of the integrator kernels against slower references of the same system.
#include <catch2/catch.hpp>

#include "block_tridiagonal.hpp"
#include "body.hpp"
#include "contacts.hpp"
#include "integrators.hpp"
#include "scenes.hpp"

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
  b.ws.resize(p.segments);
  add_gravity(b.model, 9.81, b.loads);
  add_ground_contacts(GroundModel::from_params(WorldParams{}), b.model, b.state, 1e-3, false, b.loads);
  return b;
}

}  // namespace

TEST_CASE("the fused implicit step equals assembly plus the generic block solve", "[integrators]") {
  for (bool pinned : {false, true}) {
    DYNAMIC_SECTION((pinned ? "with" : "without") << " pinned nodes") {
      Bench a = make_bench(pinned);
      Bench b = make_bench(pinned);
      REQUIRE(a.loads.jacobian_count() > 0);  // the ground contacts are in the system
      const double dt = 1e-3;
      // reference: assemble the full block matrix, solve with the generic block Thomas
      assemble_implicit(a.model, a.loads, dt, a.state, a.ws);
      REQUIRE(solve_block_tridiagonal(a.model.n, a.ws.off.data(), a.ws.diag.data(), a.ws.off.data(), a.ws.rhs.data()));
      // the library's step
      const BodyState before = b.state;
      REQUIRE(step_implicit(b.model, b.loads, dt, b.state, b.ws));
      double worst = 0.0;
      for (int i = 0; i < a.model.n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const Eigen::Vector3d dv = b.state.v[k] - before.v[k];
        worst = std::max(worst, (dv - a.ws.rhs[k]).cwiseAbs().maxCoeff());
      }
      INFO("largest difference in dv " << worst << " m/s");
      CHECK(worst < 1e-13);
      if (pinned) {
        CHECK(b.state.v[17].isZero(0.0));
        CHECK(b.state.x[17] == before.x[17]);
      }
    }
  }
}
