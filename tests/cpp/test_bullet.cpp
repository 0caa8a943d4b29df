// The Bullet backend against the native one and against analytic values (issue 12): a
// standing body's sag, a hanging chain's shape, legs pushing their nodes, a chain's
// small-oscillation frequency; and its determinism and state blobs. Built only with Bullet.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "scenes.hpp"

using namespace millipede;

namespace {

WorldParams world_of(Backend backend, Integrator integrator = Integrator::implicit) {
  WorldParams w;
  w.backend = backend;
  w.integrator = integrator;
  return w;
}

// Frequency [Hz] of a signal sampled every dt, from its mean period between upward zero
// crossings (linearly interpolated) after the first.
double frequency(const std::vector<double>& s, double dt) {
  std::vector<double> ups;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i - 1] < 0.0 && s[i] >= 0.0) ups.push_back((static_cast<double>(i) - s[i] / (s[i] - s[i - 1])) * dt);
  }
  REQUIRE(ups.size() >= 3);
  return static_cast<double>(ups.size() - 1) / (ups.back() - ups.front());
}

}  // namespace

TEST_CASE("backends: this build lists bullet, and a bad backend is refused", "[bullet]") {
  CHECK(available_backends() == std::vector<std::string>{"native", "bullet"});
  WorldParams w;
  w.backend = static_cast<Backend>(7);
  CHECK_THROWS_WITH(World(w), Catch::Contains("WorldParams.backend"));
}

TEST_CASE("bullet: a standing body sags by its weight over its feet, as the native one", "[bullet]") {
  // legs planted at 0, pushing so slowly that the body stands: each section's weight m g
  // on two feet of stiffness k_foot: z = standing_height - m g / (2 k_foot) = 9.5095 mm
  MillipedeParams p;
  p.push_speed = 1e-6;
  p.leg_coordination = false;
  const double analytic = p.standing_height - p.segment_mass * 9.81 / (2.0 * p.foot_stiffness);
  const double sag = p.standing_height - analytic;
  for (Backend b : {Backend::native, Backend::bullet}) {
    World w(world_of(b));
    Placement at;
    at.brain = false;
    Millipede& m = w.add_millipede(p, at);
    w.step(1000);  // 2 s: settled
    const auto x = m.positions();
    INFO(to_string(b) << ": mean height " << x.col(2).mean() << " m, analytic " << analytic);
    // native: exact; Bullet: within 5% of the sag (its iterative solver holds the hinges
    // against the foot loads only so well: measured 2.8%, 13.5 um of 0.49 mm)
    const double tol = b == Backend::native ? 1e-9 : 0.05 * sag;
    for (int i = 0; i < m.segments(); ++i) CHECK(std::abs(x(i, 2) - analytic) < tol);
    INFO("drift off its line " << x.col(1).cwiseAbs().maxCoeff() << " m");
    // it stays on its line (Bullet within 0.1 mm: its Gauss-Seidel sweeps the left leg
    // before the right; measured 48 um in 2 s)
    CHECK(x.col(1).cwiseAbs().maxCoeff() < (b == Backend::native ? 1e-6 : 1e-4));
  }
}

TEST_CASE("bullet: a hanging chain stretches by the weight below each link, as the native one", "[bullet]") {
  // node 0 pinned, the chain hanging straight down from it: link l carries the weight of
  // the n - 1 - l nodes below it, so it is L + (n - 1 - l) m g / k long
  MillipedeParams p = scenes::body_only();
  p.segments = 10;
  p.spring_damping = 0.5;  // settles in seconds (and stays within Bullet's explicit limit)
  const int n = p.segments;
  std::vector<double> analytic(static_cast<std::size_t>(n));
  double z = 1.0;
  for (int i = 0; i < n; ++i) {
    analytic[static_cast<std::size_t>(i)] = z;
    z -= p.segment_length + (n - 1 - i) * p.segment_mass * 9.81 / p.spring_stiffness;
  }
  const double stretch = 1.0 - (n - 1) * p.segment_length - analytic.back();  // 22 mm
  for (Backend b : {Backend::native, Backend::bullet}) {
    WorldParams wp = world_of(b);
    wp.ground = false;
    wp.dt = 1e-3;
    World w(wp);
    Placement at{0.0, 0.0, 1.0, 0.0};
    at.brain = false;
    Millipede& m = w.add_millipede(p, at);
    std::vector<double> x(static_cast<std::size_t>(3 * n), 0.0);
    for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(3 * i + 2)] = 1.0 - i * p.segment_length;
    m.set_positions(x.data(), x.size());
    m.set_pinned(0);
    w.step(8000);
    const auto pos = m.positions();
    for (int i = 0; i < n; ++i) {
      INFO(to_string(b) << " node " << i);
      CHECK(std::abs(pos(i, 2) - analytic[static_cast<std::size_t>(i)]) < 1e-4 * stretch);
      CHECK(std::abs(pos(i, 0)) < 1e-9);
    }
  }
}

TEST_CASE("bullet: a free chain under Bullet is the native explicit integrator's, step for step", "[bullet]") {
  // no ground, no legs: Bullet integrates the same link and bending forces by the same
  // symplectic Euler step (v += dt f / m, x += dt v): the same trajectory to round-off
  MillipedeParams p;
  p.legs = false;
  p.segments = 12;
  const auto run = [&](Backend b, Integrator i) {
    WorldParams wp = world_of(b, i);
    wp.ground = false;
    World w(wp);
    Millipede& m = scenes::perturbed_chain(w, p, 1e-3);
    w.step(500);
    return std::vector<double>(m.positions_data(), m.positions_data() + 3 * p.segments);
  };
  const auto bullet = run(Backend::bullet, Integrator::implicit);
  const auto expl = run(Backend::native, Integrator::explicit_euler);
  const auto impl = run(Backend::native, Integrator::implicit);
  double d_expl = 0.0, d_impl = 0.0;
  for (std::size_t k = 0; k < bullet.size(); ++k) {
    d_expl = std::max(d_expl, std::abs(bullet[k] - expl[k]));
    d_impl = std::max(d_impl, std::abs(bullet[k] - impl[k]));
  }
  INFO("Bullet - native explicit " << d_expl << " m, Bullet - native implicit " << d_impl << " m");
  CHECK(d_expl < 1e-12);
  CHECK(d_impl < 1e-3);  // another integrator: O(dt) apart after a second
}

TEST_CASE("bullet: a chain's small-oscillation frequencies are the analytic ones", "[bullet]") {
  // a free chain of n nodes: longitudinal mode q has omega_q = 2 sqrt(k / m) sin(q pi / (2n))
  MillipedeParams p = scenes::body_only();
  p.spring_damping = 0.0;
  for (int n : {2, 8}) {
    p.segments = n;
    const double analytic =
        2.0 * std::sqrt(p.spring_stiffness / p.segment_mass) * std::sin(M_PI / (2.0 * n)) / (2.0 * M_PI);
    for (Backend b : {Backend::native, Backend::bullet}) {
      WorldParams wp = scenes::free_space(Integrator::implicit, 2.5e-4);
      wp.backend = b;
      World w(wp);
      Placement at{0.0, 0.0, 1.0, 0.0};
      at.brain = false;
      Millipede& m = w.add_millipede(p, at);
      // the first mode's shape, 0.1 mm
      std::vector<double> x(static_cast<std::size_t>(3 * n), 1.0);
      for (int i = 0; i < n; ++i) {
        x[static_cast<std::size_t>(3 * i)] = -i * p.segment_length + 1e-4 * std::cos(M_PI * (i + 0.5) / n);
        x[static_cast<std::size_t>(3 * i + 1)] = 0.0;
      }
      m.set_positions(x.data(), x.size());
      std::vector<double> s;
      const int steps = static_cast<int>(6.0 / analytic / wp.dt);  // six periods
      for (int k = 0; k < steps; ++k) {
        w.step(1);
        s.push_back(m.positions()(0, 0) - m.positions()(n - 1, 0) - (n - 1) * p.segment_length);
      }
      const double f = frequency(s, wp.dt);
      INFO(to_string(b) << ", n = " << n << ": " << f << " Hz, analytic " << analytic << " Hz");
      CHECK(std::abs(f - analytic) < 5e-3 * analytic);
    }
  }
}

TEST_CASE("bullet: legs push their nodes at the stance speed, as the native ones", "[bullet]") {
  // every foot planted at 0 and held (friction 5: no slip), every leg turning back at
  // push_speed for 0.2 s: the hips, so the body, move forward by reach sin(0.2)
  MillipedeParams p;
  p.leg_coordination = false;
  p.foot_friction = 5.0;
  const double reach = std::sqrt(p.leg_length * p.leg_length - p.standing_height * p.standing_height);
  const double analytic = reach * std::sin(0.2);  // 5.56 mm
  double native_dx = 0.0;
  for (Backend b : {Backend::native, Backend::bullet}) {
    World w(world_of(b));
    Placement at;
    at.brain = false;
    Millipede& m = w.add_millipede(p, at);
    const double x0 = m.positions()(0, 0);
    w.step(100);
    const double dx = m.positions()(0, 0) - x0;
    const double theta = m.leg_angles_data()[0];
    INFO(to_string(b) << ": moved " << dx << " m (analytic " << analytic << "), leg at " << theta);
    CHECK(std::abs(dx - analytic) < 0.1 * analytic);
    CHECK(std::abs(theta + 0.2) < 0.02);
    if (b == Backend::native) native_dx = dx;
    // the native motor is a servo of finite gain (motor_gain), Bullet's of infinite gain
    // up to its torque limit: the native legs lag their target a little more
    if (b == Backend::bullet) CHECK(std::abs(dx - native_dx) < 0.15 * analytic);
  }
}

TEST_CASE("bullet: the same inputs give the same run, and a state blob continues it bitwise", "[bullet]") {
  auto populate = [](World& w) {
    w.add_obstacle(Box{Eigen::Vector3d(0.12, 0.0, 0.02), Eigen::Vector3d(0.01, 0.05, 0.02), 0.3});
    MillipedeParams a;
    Placement pa{0.0, 0.0, {}, 0.0};
    pa.random_legs = true;
    w.add_millipede(a, pa);
    MillipedeParams b;
    b.segments = 6;
    Placement pb{0.0, 0.03, {}, 0.0};
    pb.random_legs = true;
    pb.brain = false;
    w.add_millipede(b, pb);
  };
  WorldParams wp = world_of(Backend::bullet);
  wp.seed = 99;
  World a(wp), b(wp), c(wp);
  populate(a), populate(b), populate(c);
  a.step(300);
  b.step(300);
  const std::string blob = a.get_state();
  CHECK(blob == b.get_state());
  a.step(400);
  c.set_state(blob);  // a world that never ran, put at step 300
  c.step(400);
  CHECK(a.get_state() == c.get_state());
  b.step(400);
  CHECK(a.get_state() == b.get_state());
}

TEST_CASE("bullet: a body diverging under it raises and keeps the last finite state", "[bullet]") {
  // links far past Bullet's explicit limit (dt > sqrt(m / k))
  MillipedeParams p = scenes::body_only();
  p.spring_stiffness = 4e4;
  WorldParams wp = scenes::free_space(Integrator::implicit, 2e-3);
  wp.backend = Backend::bullet;
  World w(wp);
  Millipede& m = scenes::perturbed_chain(w, p, 1e-3);
  CHECK_THROWS_AS(w.step(2000), SimulationError);
  CHECK(m.positions().allFinite());
  CHECK_THROWS_WITH(w.step(2000), Catch::Contains("Bullet"));
}

TEST_CASE("bullet: the walking creature's speed converges in dt, near the native one", "[bullet]") {
  // issue 27, the mean speed from 4 s to 10 s of seeds 1-3 (the gait settles by ~4 s; at 2 ms
  // the speed still beats by +-2 mm/s from one second to the next, and one start's speed under
  // Bullet is 2-10% above native's: seed 2 25.10 against 22.72 mm/s). Measured, seeds 1-3
  // (mm/s): Bullet 24.85 at 1 ms, 24.61 at 2 ms (+1.0%), native 23.18 at 2 ms (Bullet +6.2%);
  // the 50-start study (docs/gait.md): Bullet +2.5% at 2 ms. Bullet drifts 3-6% per halving of dt in one start
  // (its rigid velocity motor against friction at its cap), hence the tolerances
  const auto speed = [](Backend b, double dt) {
    double sum = 0.0;
    for (int seed = 1; seed <= 3; ++seed) {
      WorldParams wp = world_of(b);
      wp.dt = dt;
      wp.seed = static_cast<std::uint64_t>(seed);
      World w(wp);
      Placement at;
      at.brain = false;
      at.random_legs = true;
      Millipede& m = w.add_millipede(MillipedeParams{}, at);
      w.step(static_cast<int>(std::lround(4.0 / dt)));
      const Eigen::Vector3d x0 = m.positions().colwise().mean().transpose();
      w.step(static_cast<int>(std::lround(6.0 / dt)));
      const Eigen::Vector3d x1 = m.positions().colwise().mean().transpose();
      sum += (x1 - x0).head<2>().norm() / 6.0;
    }
    return sum / 3.0;
  };
  const double fine = speed(Backend::bullet, 1e-3), coarse = speed(Backend::bullet, 2e-3);
  const double native = speed(Backend::native, 2e-3);
  INFO("Bullet " << fine << " m/s at 1 ms, " << coarse << " at 2 ms; native " << native << " at 2 ms");
  CHECK(std::abs(fine / coarse - 1.0) < 0.08);
  CHECK(std::abs(coarse / native - 1.0) < 0.08);
}
