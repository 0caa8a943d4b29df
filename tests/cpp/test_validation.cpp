// Bad input raises std::invalid_argument naming the field and the value; never a crash.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "scenes.hpp"

using namespace millipede;
using Catch::Contains;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

template <class F>
void check_bad_millipede(F change, const std::string& field, const std::string& value) {
  MillipedeParams p;
  change(p);
  World w;
  CHECK_THROWS_WITH(w.add_millipede(p), Contains(field) && Contains(value));
  CHECK(w.millipede_count() == 0);
}

template <class F>
void check_bad_world(F change, const std::string& field, const std::string& value) {
  WorldParams wp;
  change(wp);
  CHECK_THROWS_WITH(World(wp), Contains(field) && Contains(value));
}
}  // namespace

TEST_CASE("bad millipede parameters are refused, naming field and value", "[validation]") {
  check_bad_millipede([](auto& p) { p.segments = 1; }, "MillipedeParams.segments", "1");
  check_bad_millipede([](auto& p) { p.segments = -5; }, "MillipedeParams.segments", "-5");
  check_bad_millipede([](auto& p) { p.segment_mass = 0.0; }, "MillipedeParams.segment_mass", "0");
  check_bad_millipede([](auto& p) { p.segment_mass = -1.0; }, "MillipedeParams.segment_mass", "-1");
  check_bad_millipede([](auto& p) { p.segment_mass = kNaN; }, "MillipedeParams.segment_mass", "nan");
  check_bad_millipede([](auto& p) { p.spring_stiffness = -3.0; }, "MillipedeParams.spring_stiffness", "-3");
  check_bad_millipede([](auto& p) { p.spring_stiffness = kInf; }, "MillipedeParams.spring_stiffness", "inf");
  check_bad_millipede([](auto& p) { p.spring_damping = -0.5; }, "MillipedeParams.spring_damping", "-0.5");
  check_bad_millipede([](auto& p) { p.spring_damping = kNaN; }, "MillipedeParams.spring_damping", "nan");
  check_bad_millipede([](auto& p) { p.segment_length = -0.01; }, "MillipedeParams.segment_length", "-0.01");
  check_bad_millipede([](auto& p) { p.segment_length = kNaN; }, "MillipedeParams.segment_length", "nan");
  check_bad_millipede([](auto& p) { p.body_width = 0.0; }, "MillipedeParams.body_width", "0");
}

TEST_CASE("bad world parameters are refused, naming field and value", "[validation]") {
  check_bad_world([](auto& w) { w.dt = 0.0; }, "WorldParams.dt", "0");
  check_bad_world([](auto& w) { w.dt = -1e-3; }, "WorldParams.dt", "-0.001");
  check_bad_world([](auto& w) { w.dt = kNaN; }, "WorldParams.dt", "nan");
  check_bad_world([](auto& w) { w.gravity = kNaN; }, "WorldParams.gravity", "nan");
  check_bad_world([](auto& w) { w.ground_stiffness = -1.0; }, "WorldParams.ground_stiffness", "-1");
  check_bad_world([](auto& w) { w.ground_friction = -0.1; }, "WorldParams.ground_friction", "-0.1");
  check_bad_world([](auto& w) { w.backend = Backend::bullet; }, "WorldParams.backend", "bullet");
  check_bad_world([](auto& w) { w.integrator = static_cast<Integrator>(7); }, "WorldParams.integrator", "7");
}

TEST_CASE("unknown integrator and backend names are refused", "[validation]") {
  CHECK_THROWS_WITH(parse_integrator("rk4"), Contains("WorldParams.integrator") && Contains("'rk4'"));
  CHECK_THROWS_WITH(parse_backend("ode"), Contains("WorldParams.backend") && Contains("'ode'"));
  CHECK(parse_integrator("explicit") == Integrator::explicit_euler);
  CHECK(parse_backend("native") == Backend::native);
}

TEST_CASE("bad placements, positions and step counts are refused", "[validation]") {
  World w;
  CHECK_THROWS_WITH(w.add_millipede(MillipedeParams{}, Placement{kNaN, 0.0, {}, 0.0}),
                    Contains("position[0]") && Contains("nan"));
  CHECK_THROWS_WITH(w.add_millipede(MillipedeParams{}, Placement{0.0, 0.0, kInf, 0.0}),
                    Contains("height") && Contains("inf"));
  CHECK_THROWS_WITH(w.add_millipede(MillipedeParams{}, Placement{0.0, 0.0, {}, kNaN}),
                    Contains("heading") && Contains("nan"));
  Millipede& m = w.add_millipede(MillipedeParams{});
  std::vector<double> x(3 * 20, 0.0);
  x[7] = kNaN;
  CHECK_THROWS_WITH(m.set_positions(x.data(), x.size()), Contains("positions[2, 1]") && Contains("nan"));
  CHECK_THROWS_WITH(m.set_positions(x.data(), 5), Contains("positions") && Contains("(20, 3)"));
  CHECK_THROWS_WITH(m.set_pinned(20), Contains("node") && Contains("20"));
  CHECK_THROWS_WITH(w.step(-1), Contains("n") && Contains("-1"));
  CHECK(w.time() == 0.0);
  CHECK(m.positions().allFinite());
}
