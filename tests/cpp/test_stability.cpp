// Stability: implicit far beyond the explicit limit, explicit past it diverges and raises.
#include <cstring>

#include <catch2/catch.hpp>

#include "scenes.hpp"

using namespace millipede;

TEST_CASE("implicit stays bounded at 100x the explicit limit", "[stability]") {
  MillipedeParams p = scenes::body_only();
  const double dt = 100.0 * scenes::explicit_limit(p);
  World w(scenes::free_space(Integrator::implicit, dt));
  Millipede& body = scenes::perturbed_chain(w, p, 0.003);
  const double e0 = body.energy().total();
  for (int s = 0; s < 1000; ++s) {
    w.step();
    REQUIRE(body.positions().allFinite());
    REQUIRE(body.energy().total() <= e0 * (1 + 1e-9));
  }
  // the body stays a body: every link within 50% of its rest length
  for (int i = 0; i + 1 < p.segments; ++i) {
    const double l = (body.positions().row(i + 1) - body.positions().row(i)).norm();
    CHECK(std::abs(l / p.segment_length - 1.0) < 0.5);
  }
}

TEST_CASE("implicit stays bounded at 100x the explicit limit with gravity and ground", "[stability]") {
  MillipedeParams p = scenes::body_only();
  WorldParams wp;
  wp.dt = 100.0 * scenes::explicit_limit(p);
  World w(wp);
  Millipede& body = w.add_millipede(p, Placement{0.0, 0.0, 0.02, 0.0});
  w.step(500);  // 353 s in steps of 0.707 s
  REQUIRE(body.positions().allFinite());
  // at rest on the ground, straight, where it was dropped: every node at the penalty's static
  // depth m g / k_g (9.81 um), every link at its rest length, no drift sideways (measured: z
  // exact to the last bit, links within 2e-15, speeds 7e-19 m/s, drift 6e-19 m)
  const double depth = p.segment_mass * wp.gravity / wp.ground_stiffness;
  for (int i = 0; i < p.segments; ++i) {
    INFO("node " << i);
    CHECK(body.positions()(i, 2) == Approx(0.5 * p.body_width - depth).margin(1e-3 * depth));
    CHECK(std::abs(body.positions()(i, 0) + i * p.segment_length) < 1e-12);
    CHECK(std::abs(body.positions()(i, 1)) < 1e-12);
    if (i + 1 < p.segments) {
      const double l = (body.positions().row(i + 1) - body.positions().row(i)).norm();
      CHECK(std::abs(l / p.segment_length - 1.0) < 1e-9);
    }
  }
  CHECK(body.velocities().cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("explicit at 20x its limit diverges, raises, and keeps the last finite state", "[stability]") {
  MillipedeParams p = scenes::body_only();
  const double dt = 20.0 * scenes::explicit_limit(p);
  World w(scenes::free_space(Integrator::explicit_euler, dt));
  Millipede& body = scenes::perturbed_chain(w, p, 0.001);
  std::string before;
  bool raised = false;
  for (int s = 0; s < 10000 && !raised; ++s) {
    before = w.get_state();
    try {
      w.step();
    } catch (const SimulationError& e) {
      raised = true;
      INFO(e.what());
      CHECK(std::string(e.what()).find("diverged") != std::string::npos);
      CHECK(e.millipede() == 0);
      CHECK(e.time() == Approx(w.time()));
    }
  }
  REQUIRE(raised);
  // the world is exactly as it was before the failing step, and finite
  CHECK(w.get_state() == before);
  CHECK(body.positions().allFinite());
  CHECK(body.velocities().allFinite());
  // and it raises again, rather than stepping on from garbage
  CHECK_THROWS_AS(w.step(), SimulationError);
}

TEST_CASE("a failing step rolls back every millipede of the world", "[stability]") {
  MillipedeParams calm = scenes::body_only(), wild = scenes::body_only();
  wild.spring_stiffness = 4.0e4;  // its explicit limit is far below dt
  WorldParams wp = scenes::free_space(Integrator::explicit_euler, 1e-3);
  World w(wp);
  Millipede& a = scenes::perturbed_chain(w, calm, 0.001);
  scenes::perturbed_chain(w, wild, 0.001);
  const Eigen::MatrixXd a_before = a.positions();
  std::int64_t steps_before = 0;
  try {
    for (int s = 0; s < 10000; ++s) {
      steps_before = w.step_count();
      w.step();
    }
    FAIL("no divergence");
  } catch (const SimulationError& e) {
    CHECK(e.millipede() == 1);
  }
  CHECK(w.step_count() == steps_before);
  CHECK(a.positions().allFinite());
  CHECK(a.positions() != a_before);  // it did move in the good steps
}

TEST_CASE("bdf2 and implicit with the bending in the solve stay bounded at 100x the explicit limits", "[stability]") {
  // the default body, bending included: 100x the links' sqrt(m/k), ~140x the bending's limit
  MillipedeParams p = scenes::body_only();
  p.bending_stiffness = MillipedeParams{}.bending_stiffness;
  for (int which = 0; which < 2; ++which) {
    DYNAMIC_SECTION((which == 0 ? "bdf2" : "implicit_bending")) {
      WorldParams wp =
          scenes::free_space(which == 0 ? Integrator::bdf2 : Integrator::implicit, 100.0 * scenes::explicit_limit(p));
      wp.implicit_bending = which == 1;
      World w(wp);
      Millipede& body = scenes::perturbed_chain(w, p, 0.003);
      const double e0 = body.energy().total();
      for (int s = 0; s < 1000; ++s) {
        w.step();
        REQUIRE(body.positions().allFinite());
      }
      CHECK(body.energy().total() < e0);  // it damps, over many steps
      for (int i = 0; i + 1 < p.segments; ++i) {
        const double l = (body.positions().row(i + 1) - body.positions().row(i)).norm();
        CHECK(std::abs(l / p.segment_length - 1.0) < 0.5);
      }
    }
  }
}

namespace {

// The largest node speed of the world's bodies [m/s] (what the step's check compares with
// max_speed).
double fastest_node(const World& w) {
  double v = 0.0;
  for (int k = 0; k < w.millipede_count(); ++k)
    v = std::max(v, w.millipede(k).velocities().rowwise().norm().maxCoeff());
  return v;
}

// Two walking millipedes with brains, random leg starts (every step of the native backend
// body by body, its checkpoints lazy) and an option: the bending in the solve.
World walkers(double max_speed, bool bending) {
  WorldParams wp;
  wp.seed = 17;
  wp.max_speed = max_speed;
  wp.implicit_bending = bending;
  World w(wp);
  Placement pl;
  pl.random_legs = true;
  // brains that turn at random about every control tick (each draws from the world's
  // random stream and sets a new objective): a tick replayed wrongly shows in the state
  MillipedeParams mp;
  mp.random_turn_interval = 0.02;
  w.add_millipede(mp, pl);
  pl.y = 0.3;
  pl.heading = 0.4;
  w.add_millipede(mp, pl);
  return w;
}

}  // namespace

TEST_CASE("a step failing many steps into one call keeps the state before it, bit for bit", "[stability]") {
  // The rollback restores a checkpoint and replays the good steps since (design.md,
  // "Rollback"): a failure far from any checkpoint must leave exactly the state that a world
  // stepped one step a call (a checkpoint every step) had before the same step.
  for (const bool bending : {false, true}) {
    DYNAMIC_SECTION("implicit_bending " << bending) {
      // the node speeds of a run that does not fail; a threshold between two records of the
      // running maximum makes the later record's step the first that fails
      World probe = walkers(1e8, bending);
      const std::int64_t every = std::llround(WorldParams{}.control_period / WorldParams{}.dt);
      double record = 0.0, threshold = 0.0;
      std::int64_t target = -1;
      for (std::int64_t s = 0; s < 1500; ++s) {
        probe.step();
        const double v = fastest_node(probe);
        // the step taken is s: it fails, in the run below, if v > threshold; wanted far from
        // a checkpoint (after a control tick, and 32 steps apart at most)
        if (v > record) {
          if (s > 200 && s % every >= 3 && v > record * (1 + 1e-9)) {
            target = s;
            threshold = 0.5 * (record + v);
          }
          record = v;
        }
      }
      REQUIRE(target > 0);
      // the state before step `target`, one step a call
      World one = walkers(threshold, bending);
      std::string before;
      std::int64_t failed_one = -1;
      for (std::int64_t s = 0; s <= target && failed_one < 0; ++s) {
        before = one.get_state();
        try {
          one.step();
        } catch (const SimulationError&) {
          failed_one = s;
        }
      }
      REQUIRE(failed_one == target);
      // the same run in one call
      World bulk = walkers(threshold, bending);
      bool raised = false;
      try {
        bulk.step(10'000);
      } catch (const SimulationError& e) {
        raised = true;
        CHECK(e.time() == Approx(target * WorldParams{}.dt));
      }
      REQUIRE(raised);
      CHECK(bulk.step_count() == target);
      CHECK(bulk.get_state() == before);
      CHECK(bulk.millipede(1).positions() == one.millipede(1).positions());
      // and it goes on from there as the other does
      CHECK_THROWS_AS(bulk.step(), SimulationError);
      CHECK(bulk.get_state() == before);
      // a call that starts 15 steps before the failing one: its checkpoint is its first step,
      // so the replay holds a control tick (every 10 steps) of the brains (built-in modes, no
      // food: their tick is replayed, not checkpointed)
      REQUIRE(every <= 15);
      World late = walkers(threshold, bending);
      late.step(target - 15);
      CHECK_THROWS_AS(late.step(10'000), SimulationError);
      CHECK(late.step_count() == target);
      CHECK(late.get_state() == before);
    }
  }
}
