// A flat height field (all heights zero) is the plane: the general contact path (normal,
// tangent plane, friction's Jacobian) gives bitwise the numbers of the plane's own path
// (contacts.cpp, add_plane_contacts), for a walking millipede and for bodies sliding to rest
// under friction, under each integrator. Any term the field's path drops or adds (its
// friction Jacobian, say) shows here as a difference in the last bit or more.
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "scenes.hpp"

using namespace millipede;

namespace {

// Positions, velocities, headings, leg angles and states of every millipede, as bytes.
std::string snapshot(const World& w) {
  std::string out;
  auto put = [&](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  for (int k = 0; k < w.millipede_count(); ++k) {
    const Millipede& m = w.millipede(k);
    const auto n = static_cast<std::size_t>(m.segments());
    put(m.positions_data(), sizeof(double) * 3 * n);
    put(m.velocities_data(), sizeof(double) * 3 * n);
    put(m.headings_data(), sizeof(double) * n);
    if (m.has_legs()) {
      put(m.leg_angles_data(), sizeof(double) * 2 * n);
      put(m.leg_stance_data(), 2 * n);
    }
  }
  return out;
}

// The field covers [-1, 1]^2 m, 5 cm apart, at ground_height.
void flat_field(World& w) {
  const int n = 41;
  w.set_height_field(std::vector<double>(static_cast<std::size_t>(n * n), 0.0), n, n, 0.05, -1.0, -1.0);
}

}  // namespace

TEST_CASE("a flat height field walks a millipede bitwise as the plane does", "[terrain][ground]") {
  for (Integrator integ : {Integrator::implicit, Integrator::implicit_scalar, Integrator::explicit_euler}) {
    INFO("integrator " << static_cast<int>(integ));
    WorldParams wp;
    wp.seed = 4;
    wp.integrator = integ;
    wp.ground_height = 0.003;
    World plane(wp), field(wp);
    flat_field(field);
    MillipedeParams p;
    Placement at;
    at.heading = 0.3;
    at.brain = false;
    at.random_legs = true;
    plane.add_millipede(p, at);
    field.add_millipede(p, at);
    REQUIRE(snapshot(plane) == snapshot(field));
    const std::string start = snapshot(plane);
    plane.step(2500);  // 5 s: swings, sags onto the ground, touch-downs
    field.step(2500);
    CHECK(snapshot(plane) != start);
    CHECK(snapshot(plane) == snapshot(field));
  }
}

TEST_CASE("a flat height field slides a body to rest under friction bitwise as the plane does", "[terrain][ground]") {
  for (Integrator integ : {Integrator::implicit, Integrator::implicit_scalar, Integrator::explicit_euler}) {
    INFO("integrator " << static_cast<int>(integ));
    WorldParams wp;
    wp.integrator = integ;
    wp.dt = 5e-4;  // the explicit step's ground contact needs dt < sqrt(m / k_g) = 1 ms
    World plane(wp), field(wp);
    flat_field(field);
    MillipedeParams p = scenes::body_only();
    p.segments = 5;
    for (World* w : {&plane, &field}) {
      Placement at;
      at.brain = false;
      Millipede& m = w->add_millipede(p, at);
      std::vector<double> v(15, 0.0);
      for (int i = 0; i < 5; ++i) v[3 * i] = 0.2, v[3 * i + 1] = 0.05;  // sliding at 0.21 m/s
      m.set_velocities(v.data(), v.size());
    }
    const double x0 = plane.millipede(0).positions()(0, 0);
    for (int chunk = 0; chunk < 10; ++chunk) {  // 0.2 s: from sliding (Coulomb) to rest (viscous)
      plane.step(40);
      field.step(40);
      REQUIRE(snapshot(plane) == snapshot(field));
    }
    // it slid, and friction stopped it
    CHECK(plane.millipede(0).positions()(0, 0) - x0 > 1e-3);
    CHECK(plane.millipede(0).velocities().cwiseAbs().maxCoeff() < 1e-3);
  }
}
