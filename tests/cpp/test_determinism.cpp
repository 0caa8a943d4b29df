// Determinism: the same inputs give bitwise the same trajectory; a state blob restored
// in a new world continues bitwise as if never stopped.
#include <catch2/catch.hpp>

#include "scenes.hpp"

using namespace millipede;

namespace {

const Integrator kAll[] = {Integrator::implicit, Integrator::bdf2, Integrator::implicit_scalar,
                           Integrator::explicit_euler};

void populate(World& w) {
  // one walking on legs from a random start, one legless body dropped
  MillipedeParams a;
  MillipedeParams b;
  b.legs = false;
  b.segments = 7;
  b.spring_stiffness = 25.0;
  Placement pa{0.0, 0.0, {}, 0.4};
  pa.random_legs = true;
  w.add_millipede(a, pa);
  w.add_millipede(b, Placement{0.1, -0.2, 0.05, -1.0});
}

WorldParams params(Integrator integrator) {
  WorldParams wp;
  wp.integrator = integrator;
  wp.seed = 1234;
  wp.dt = 1e-3;  // within the explicit integrator's ground limit, about sqrt(m / k_g) = 1 ms
  return wp;
}

}  // namespace

TEST_CASE("two runs with the same inputs are bitwise identical", "[determinism]") {
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      World a(params(integrator)), b(params(integrator));
      populate(a);
      populate(b);
      a.step(1500);
      b.step(1500);
      CHECK(a.get_state() == b.get_state());
    }
  }
}

TEST_CASE("get_state, set_state in a new world, step on: bitwise identical", "[determinism]") {
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      World original(params(integrator));
      populate(original);
      original.step(700);
      const std::string saved = original.get_state();
      original.step(800);

      World restored(params(integrator));
      populate(restored);
      restored.set_state(saved);
      CHECK(restored.time() == Approx(700 * 1e-3));
      restored.step(800);
      CHECK(restored.get_state() == original.get_state());
      CHECK(restored.millipede(0).positions() == original.millipede(0).positions());
    }
  }
}

TEST_CASE("a state blob from another configuration is refused, naming the difference", "[determinism]") {
  World a(params(Integrator::implicit));
  populate(a);
  const std::string blob = a.get_state();

  SECTION("other world parameters") {
    WorldParams other = params(Integrator::implicit);
    other.dt = 2e-3;
    World b(other);
    populate(b);
    CHECK_THROWS_WITH(b.set_state(blob), Catch::Contains("WorldParams.dt"));
  }
  SECTION("other millipede parameters") {
    World b(params(Integrator::implicit));
    MillipedeParams p;
    p.segments = 11;
    b.add_millipede(p);
    b.add_millipede(p);
    CHECK_THROWS_WITH(b.set_state(blob), Catch::Contains("MillipedeParams.segments"));
  }
  SECTION("another number of millipedes") {
    World b(params(Integrator::implicit));
    b.add_millipede(MillipedeParams{});
    CHECK_THROWS_WITH(b.set_state(blob), Catch::Contains("2 millipedes"));
  }
  SECTION("truncated or foreign bytes") {
    World b(params(Integrator::implicit));
    populate(b);
    CHECK_THROWS_AS(b.set_state(blob.substr(0, blob.size() - 3)), std::invalid_argument);
    CHECK_THROWS_AS(b.set_state("not a state"), std::invalid_argument);
    CHECK_THROWS_AS(b.set_state(blob + "x"), std::invalid_argument);
    // and nothing was changed by the failed attempts
    CHECK(b.time() == 0.0);
  }
}
