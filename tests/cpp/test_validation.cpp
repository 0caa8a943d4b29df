// Bad input raises std::invalid_argument naming the field and the value; never a crash.
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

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
  if (!backend_available(Backend::bullet)) {  // a build without Bullet says how to get it
    check_bad_world([](auto& w) { w.backend = Backend::bullet; }, "WorldParams.backend", "bullet");
    WorldParams w;
    w.backend = Backend::bullet;
    CHECK_THROWS_WITH(w.validate(), Contains("libbullet-dev"));
  }
  check_bad_world([](auto& w) { w.backend = static_cast<Backend>(5); }, "WorldParams.backend", "5");
  check_bad_world([](auto& w) { w.integrator = static_cast<Integrator>(7); }, "WorldParams.integrator", "7");
}

TEST_CASE("unknown integrator and backend names are refused", "[validation]") {
  CHECK_THROWS_WITH(parse_integrator("rk4"), Contains("WorldParams.integrator") && Contains("'rk4'"));
  CHECK_THROWS_WITH(parse_backend("ode"), Contains("WorldParams.backend") && Contains("'ode'"));
  CHECK(parse_integrator("explicit") == Integrator::explicit_euler);
  CHECK(parse_backend("native") == Backend::native);
}

TEST_CASE("wave, pairing, the new rule numbers and the gear are checked", "[validation]") {
  CHECK_THROWS_WITH(parse_wave("sideways"), Contains("MillipedeParams.wave") && Contains("'sideways'"));
  CHECK_THROWS_WITH(parse_pairing("alternate"), Contains("MillipedeParams.pairing") && Contains("'alternate'"));
  CHECK(parse_wave("retrograde") == Wave::retrograde);
  CHECK(parse_pairing("antiphase") == Pairing::antiphase);
  CHECK(std::string(to_string(Wave::direct)) == "direct");
  CHECK(std::string(to_string(Pairing::in_phase)) == "in_phase");
  check_bad_millipede([](auto& p) { p.wave = static_cast<Wave>(3); }, "MillipedeParams.wave", "3");
  check_bad_millipede([](auto& p) { p.pairing = static_cast<Pairing>(-1); }, "MillipedeParams.pairing", "-1");
  check_bad_millipede([](auto& p) { p.foot_slip = static_cast<FootSlip>(2); }, "MillipedeParams.foot_slip", "2");
  check_bad_millipede([](auto& p) { p.rule_timing = static_cast<RuleTiming>(2); }, "MillipedeParams.rule_timing", "2");
  CHECK_THROWS_WITH(parse_rule_timing("mid"), Contains("MillipedeParams.rule_timing") && Contains("'mid'"));
  CHECK(parse_rule_timing("midstep") == RuleTiming::midstep);
  CHECK(std::string(to_string(RuleTiming::start)) == "start");
  check_bad_millipede([](auto& p) { p.sense_fraction = 1.0; }, "MillipedeParams.sense_fraction", "1");
  check_bad_millipede([](auto& p) { p.pair_window = 0.0; }, "MillipedeParams.pair_window", "0");
  check_bad_millipede([](auto& p) { p.antiphase_window = 0.5; }, "MillipedeParams.antiphase_window", "0.5");
  World w;
  Millipede& m = w.add_millipede(MillipedeParams{});
  CHECK_THROWS_WITH(m.set_gear(0.9), Contains("set_gear") && Contains("0.9"));
  CHECK_THROWS_WITH(m.set_gear(kNaN), Contains("set_gear") && Contains("nan"));
  m.set_gear(0.3);  // faster: shifted into at gear_shift_rate
  CHECK(m.gear_set() == 0.3);
  CHECK(m.gear() == Approx(0.75));
  w.step(1);
  CHECK(m.gear() == Approx(0.75 - 0.17 * w.params().dt));
  w.step(2000);
  CHECK(m.gear() == Approx(0.3));
  CHECK(m.gear_speeds().first == Approx(2.8));
  check_bad_millipede([](auto& p) { p.gear_shift_rate = -1.0; }, "MillipedeParams.gear_shift_rate", "-1");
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

TEST_CASE("a world is used by one thread at a time: a second one is refused, nothing torn", "[validation][threads]") {
  World w;
  w.add_millipede(MillipedeParams{}, Placement{0, 0, {}, 0.0, false, true});
  World twin;
  twin.add_millipede(MillipedeParams{}, Placement{0, 0, {}, 0.0, false, true});
  std::atomic<int> refused{0};
  std::thread other([&] {
    while (!w.stepping()) std::this_thread::yield();
    try {
      w.step(1);
    } catch (const WorldInUseError& e) {
      CHECK_THAT(e.what(), Contains("another thread"));
      ++refused;
    }
    try {
      w.add_food(0.1, 0.1);
    } catch (const WorldInUseError&) {
      ++refused;
    }
  });
  w.step(4000);
  other.join();
  twin.step(4000);
  CHECK(refused == 2);
  CHECK(w.get_state() == twin.get_state());
  CHECK(w.food().empty());
}

namespace {
struct Reentrant : BrainMode {
  World* world = nullptr;
  std::string name() const override { return "reentrant"; }
  int priority() const override { return 99; }
  bool wants_control(const Perception&) override { return true; }
  void control(const Perception&, BrainControl&) override { world->step(1); }
};
}  // namespace

TEST_CASE("a brain mode that steps its own world is refused and the world rolled back", "[validation]") {
  World w;
  Millipede& m = w.add_millipede(MillipedeParams{});
  auto mode = std::make_shared<Reentrant>();
  mode->world = &w;
  m.add_brain_mode(mode);
  const std::string before = w.get_state();
  CHECK_THROWS_AS(w.step(3), WorldInUseError);
  CHECK(w.get_state() == before);
  CHECK_FALSE(w.stepping());
}

TEST_CASE("step_until stops at a step boundary, as step(k) would", "[validation]") {
  World a, b;
  a.add_millipede(MillipedeParams{}, Placement{0, 0, {}, 0.0, false, true});
  b.add_millipede(MillipedeParams{}, Placement{0, 0, {}, 0.0, false, true});
  int polls = 0;
  const auto k = a.step_until(10000, [&] { return ++polls == 3; }, 700);
  CHECK(k == 2100);
  b.step(2100);
  CHECK(a.get_state() == b.get_state());
  CHECK(a.steps_for(1.0) == 500);
  CHECK_THROWS_WITH(a.steps_for(-1.0), Contains("seconds"));
  CHECK_THROWS_WITH(a.steps_for(kNaN), Contains("seconds"));
}

TEST_CASE("a blob with a flipped bit is refused by its checksum, and counts cannot size memory",
          "[validation][state]") {
  World w;
  w.add_millipede(MillipedeParams{}, Placement{0, 0, {}, 0.0, true, true});
  w.add_food(0.2, 0.1);
  w.step(50);
  const std::string good = w.get_state();
  for (std::size_t bit = 0; bit < good.size() * 8; bit += 7) {
    std::string bad = good;
    bad[bit / 8] = static_cast<char>(bad[bit / 8] ^ (1 << (bit % 8)));
    CHECK_THROWS_AS(w.set_state(bad), std::invalid_argument);
  }
  CHECK(w.get_state() == good);
  CHECK_THROWS_WITH(w.set_state(good.substr(0, 15)), Contains("not a millipede state blob"));
}
