// Physics anchors of MODEL.md section 2: analytic frequency, decay rate, static shape,
// first-order agreement of the integrators, and energy behaviour of implicit Euler.
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "scenes.hpp"

using namespace millipede;

namespace {

const Integrator kAll[] = {Integrator::implicit, Integrator::bdf2, Integrator::implicit_scalar,
                           Integrator::explicit_euler};

double stretch(const Millipede& m) {
  return (m.positions().row(1) - m.positions().row(0)).norm() - m.params().segment_length;
}

// Times of upward zero crossings of the link stretch, linearly interpolated.
std::vector<double> upward_crossings(World& w, const Millipede& m, std::int64_t steps) {
  std::vector<double> t;
  double prev = stretch(m);
  for (std::int64_t s = 0; s < steps; ++s) {
    w.step();
    const double now = stretch(m);
    if (prev < 0.0 && now >= 0.0) t.push_back(w.time() - w.params().dt * now / (now - prev));
    prev = now;
  }
  return t;
}

// Local maxima of the stretch: (time, value).
std::vector<std::pair<double, double>> peaks(World& w, const Millipede& m, std::int64_t steps) {
  std::vector<std::pair<double, double>> out;
  double a = stretch(m), b = a;
  for (std::int64_t s = 0; s < steps; ++s) {
    w.step();
    const double c = stretch(m);
    if (b > a && b >= c && b > 0.0) out.emplace_back(w.time() - w.params().dt, b);
    a = b;
    b = c;
  }
  return out;
}

}  // namespace

TEST_CASE("an undamped two-node spring oscillates at sqrt(2k/m)", "[physics]") {
  const double k = 40.0, m = 0.002, dt = 1e-5;
  const double omega = std::sqrt(2.0 * k / m);
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      World w(scenes::free_space(integrator, dt));
      Millipede& body = scenes::two_nodes(w, k, m, 0.0, 1e-3);
      const auto t = upward_crossings(w, body, static_cast<std::int64_t>(10 * 2 * M_PI / omega / dt));
      REQUIRE(t.size() >= 8);
      const double period = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
      const double measured = 2 * M_PI / period;
      INFO("measured omega " << measured << " rad/s, analytic " << omega);
      CHECK(std::abs(measured / omega - 1.0) < 0.01);
    }
  }
}

TEST_CASE("a damped two-node spring decays at the analytic rate k_d / m", "[physics]") {
  // reduced mass m/2, axial damping k_d: envelope exp(-sigma t), sigma = k_d / m
  const double k = 40.0, m = 0.002, kd = 0.02, dt = 1e-6;
  const double sigma = kd / m;
  const double omega_d = std::sqrt(2.0 * k / m - sigma * sigma);
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      World w(scenes::free_space(integrator, dt));
      Millipede& body = scenes::two_nodes(w, k, m, kd, 1e-3);
      const auto p = peaks(w, body, static_cast<std::int64_t>(6 * 2 * M_PI / omega_d / dt));
      REQUIRE(p.size() >= 5);
      const double measured = std::log(p.front().second / p.back().second) / (p.back().first - p.front().first);
      const double period = (p.back().first - p.front().first) / static_cast<double>(p.size() - 1);
      INFO("measured decay " << measured << " 1/s, analytic " << sigma);
      CHECK(std::abs(measured / sigma - 1.0) < 0.01);
      CHECK(std::abs(2 * M_PI / period / omega_d - 1.0) < 0.01);
    }
  }
}

TEST_CASE("implicit and explicit converge to each other at first order as dt -> 0", "[physics]") {
  // a chain pinned at its head swings down under gravity from horizontal: large, nonlinear
  // rotations of the links; the two integrators differ by O(dt)
  auto run = [](Integrator integrator, double dt) {
    WorldParams wp;
    wp.dt = dt;
    wp.integrator = integrator;
    wp.ground = false;
    World w(wp);
    MillipedeParams p = scenes::body_only();
    p.segments = 10;
    Millipede& body = w.add_millipede(p, Placement{0.0, 0.0, 1.0, 0.0});
    body.set_pinned(0);
    w.step(static_cast<std::int64_t>(std::llround(0.05 / dt)));
    return Eigen::MatrixXd(body.positions());
  };
  for (Integrator other : {Integrator::explicit_euler, Integrator::implicit_scalar}) {
    DYNAMIC_SECTION("implicit vs " << to_string(other)) {
      std::vector<double> diff;
      for (double dt : {2e-4, 1e-4, 5e-5, 2.5e-5}) {
        diff.push_back((run(Integrator::implicit, dt) - run(other, dt)).cwiseAbs().maxCoeff());
      }
      for (std::size_t i = 1; i < diff.size(); ++i) {
        const double ratio = diff[i - 1] / diff[i];
        INFO("difference " << diff[i - 1] << " -> " << diff[i] << " m, ratio " << ratio);
        CHECK(ratio > 1.8);
        CHECK(ratio < 2.2);
      }
      CHECK(diff.back() < 1e-3);
    }
  }
}

TEST_CASE("a chain hanging from a fixed node settles to its analytic static shape", "[physics]") {
  // link l carries the weight of the nodes below it: stretch (N - 1 - l) m g / k
  const int n = 10;
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      WorldParams wp;
      wp.dt = integrator == Integrator::explicit_euler ? 1e-4 : 1e-3;
      wp.integrator = integrator;
      wp.ground = false;
      World w(wp);
      MillipedeParams p = scenes::body_only();
      p.segments = n;
      p.spring_damping = 0.2;
      Millipede& body = w.add_millipede(p, Placement{0.0, 0.0, 1.0, 0.0});
      std::vector<double> x(3 * n, 0.0);
      for (int i = 0; i < n; ++i) x[3 * i + 2] = 1.0 - i * p.segment_length;  // vertical, unstretched
      body.set_positions(x.data(), x.size());
      body.set_pinned(0);
      w.step(static_cast<std::int64_t>(std::llround(30.0 / wp.dt)));
      double z = 1.0, worst = 0.0;
      for (int i = 1; i < n; ++i) {
        z -= p.segment_length + (n - i) * p.segment_mass * wp.gravity / p.spring_stiffness;
        worst = std::max(worst, std::abs(body.positions()(i, 2) - z));
        CHECK(std::abs(body.positions()(i, 0)) < 1e-12);
      }
      INFO("largest deviation from the analytic shape " << worst << " m");
      CHECK(worst < 1e-8);
      CHECK(body.velocities().cwiseAbs().maxCoeff() < 1e-7);
    }
  }
}

TEST_CASE("energy never grows under implicit Euler", "[physics][energy]") {
  SECTION("undamped free chain, large nonlinear motion") {
    World w(scenes::free_space(Integrator::implicit, 2e-3));
    MillipedeParams p = scenes::body_only();
    p.spring_damping = 0.0;
    Millipede& body = scenes::perturbed_chain(w, p, 0.004);
    double e = body.energy().total();
    const double e0 = e;
    for (int s = 0; s < 5000; ++s) {
      w.step();
      const double now = body.energy().total();
      REQUIRE(now <= e + 1e-12 * e0);
      e = now;
    }
    CHECK(e < e0);
  }
  SECTION("damped chain dropped onto the ground under gravity") {
    WorldParams wp;
    World w(wp);
    MillipedeParams p = scenes::body_only();
    Millipede& body = w.add_millipede(p, Placement{0.0, 0.0, 0.05, 0.3});
    double e = body.energy().total();
    const double e0 = std::abs(e);
    for (int s = 0; s < 3000; ++s) {
      w.step();
      const double now = body.energy().total();
      REQUIRE(now <= e + 1e-12 * e0);
      e = now;
    }
  }
}

TEST_CASE("a body dropped onto the ground comes to rest on it", "[physics][ground]") {
  for (Integrator integrator : kAll) {
    DYNAMIC_SECTION(to_string(integrator)) {
      WorldParams wp;
      wp.integrator = integrator;
      wp.dt = 1e-3;  // within the explicit integrator's ground limit, about sqrt(m / k_g) = 1 ms
      World w(wp);
      MillipedeParams p = scenes::body_only();
      Millipede& body = w.add_millipede(p, Placement{0.0, 0.0, 0.05, 0.0});
      const double r = 0.5 * p.body_width;
      double deepest = 0.0;
      for (int s = 0; s < 3000; ++s) {
        w.step();
        deepest = std::max(deepest, r - body.positions().col(2).minCoeff());
      }
      // resting depth m g / k_g for every node
      const double rest = p.segment_mass * wp.gravity / wp.ground_stiffness;
      INFO("deepest penetration " << deepest << " m; resting depth " << rest << " m");
      CHECK(deepest < 2e-3);
      for (int i = 0; i < p.segments; ++i) CHECK(body.positions()(i, 2) == Approx(r - rest).margin(1e-6));
      CHECK(body.velocities().cwiseAbs().maxCoeff() < 1e-4);
    }
  }
}

TEST_CASE("friction stops a sliding body at the Coulomb rate mu g", "[physics][ground]") {
  WorldParams wp;
  wp.dt = 1e-3;  // the slide lasts 64 ms: a first-order error dt / T below 2%
  World w(wp);
  MillipedeParams p = scenes::body_only();
  Millipede& body = w.add_millipede(p, Placement{});
  w.step(200);  // settle onto the ground
  const double v0 = 0.5;
  std::vector<double> v(3 * p.segments, 0.0);
  for (int i = 0; i < p.segments; ++i) v[3 * i] = v0;
  body.set_velocities(v.data(), v.size());
  const double x0 = body.positions()(0, 0);
  w.step(1000);
  // sliding distance v0^2 / (2 mu g) for Coulomb friction (the viscous regularisation
  // below the slip speed adds a negligible tail)
  const double distance = body.positions()(0, 0) - x0;
  const double analytic = v0 * v0 / (2.0 * wp.ground_friction * wp.gravity);
  INFO("slid " << distance << " m; Coulomb " << analytic << " m");
  CHECK(distance == Approx(analytic).epsilon(0.02));
  CHECK(body.velocities().cwiseAbs().maxCoeff() < 1e-6);
}
