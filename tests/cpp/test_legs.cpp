// Legs: support, propulsion, swing sag, independence without coordination, validation.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include "mechanics/native/leg_loads.hpp"
#include "rules/legs.hpp"
#include "scenes.hpp"
#include "util/rng.hpp"

using namespace millipede;
using Catch::Contains;

namespace {

// Steps of the world's dt in `seconds`.
std::int64_t steps_of(const World& w, double seconds) {
  return static_cast<std::int64_t>(std::llround(seconds / w.params().dt));
}

double stance_fraction(const Millipede& m) {
  int planted = 0;
  for (int i = 0; i < 2 * m.segments(); ++i) planted += m.leg_stance_data()[i];
  return planted / (2.0 * m.segments());
}

}  // namespace

TEST_CASE("planted legs carry the body at its standing height", "[legs]") {
  World w;
  MillipedeParams p;
  Millipede& m = w.add_millipede(p);  // every leg planted at angle 0
  REQUIRE(stance_fraction(m) == 1.0);
  w.step(steps_of(w, 0.2));  // no leg has reached its rear limit yet
  REQUIRE(stance_fraction(m) == 1.0);
  // two legs per node, each compressed by its share of the weight
  const double expected = p.standing_height - p.segment_mass * w.params().gravity / (2 * p.foot_stiffness);
  for (int i = 0; i < p.segments; ++i) CHECK(m.positions()(i, 2) == Approx(expected).margin(1e-5));
  // and the body is not lying on the ground: no node touches it
  CHECK(m.positions().col(2).minCoeff() > 0.5 * p.body_width + 1e-3);
}

TEST_CASE("stance legs push the body forward at about push_speed times their reach", "[legs]") {
  World w;
  MillipedeParams p;
  Placement at;
  at.brain = false;  // (a brain's random turn would put the legs in the turning gear)
  Millipede& m = w.add_millipede(p, at);
  w.step(steps_of(w, 0.2));
  const double x0 = m.positions()(0, 0);
  w.step(steps_of(w, 0.1));
  const double speed = (m.positions()(0, 0) - x0) / 0.1;
  const double reach = std::sqrt(p.leg_length * p.leg_length - p.standing_height * p.standing_height);
  // the legs sweep from -0.20 to -0.29 rad here, every foot planted. Measured: 0.908
  // push_speed r, i.e. 0.936 push_speed r cos(theta) at the legs' mean cos(theta) of 0.970:
  // the velocity servo's finite gain (motor_gain 1 N s/m) leaves the hips lagging (with
  // motor_gain 10 the same measure gives 1.05 push_speed r cos(theta)). The window is +-2%
  // of the measured speed.
  INFO("speed " << speed << " m/s, push_speed r = " << p.push_speed * reach);
  CHECK(speed > 0.89 * p.push_speed * reach);
  CHECK(speed < 0.926 * p.push_speed * reach);
  CHECK(std::abs(m.positions()(0, 1)) < 1e-9);  // straight on
}

TEST_CASE("a section whose legs both swing sags: lifting costs effort", "[legs]") {
  World w;
  MillipedeParams p;
  Millipede& m = w.add_millipede(p);
  double sum_swinging = 0.0, sum_planted = 0.0;
  int n_swinging = 0, n_planted = 0;
  for (int s = 0; s < 5000; ++s) {
    w.step();
    for (int i = 0; i < p.segments; ++i) {
      const bool swinging = !m.leg_stance_data()[2 * i] && !m.leg_stance_data()[2 * i + 1];
      const bool planted = m.leg_stance_data()[2 * i] && m.leg_stance_data()[2 * i + 1];
      if (swinging) sum_swinging += m.positions()(i, 2), ++n_swinging;
      if (planted) sum_planted += m.positions()(i, 2), ++n_planted;
    }
  }
  REQUIRE(n_swinging > 1000);
  REQUIRE(n_planted > 1000);
  const double swinging = sum_swinging / n_swinging, planted = sum_planted / n_planted;
  INFO("mean height of swinging sections " << swinging << " m, of planted ones " << planted << " m");
  CHECK(swinging < planted - 5e-4);
}

TEST_CASE("without coordination every leg cycles on its own", "[legs]") {
  WorldParams wp;
  wp.seed = 5;
  World w(wp);
  MillipedeParams p;
  p.leg_coordination = false;
  Placement pl;
  pl.random_legs = true;
  Millipede& m = w.add_millipede(p, pl);
  // each leg's touch-downs come at its own free period 2 theta_max (1/push + 1/swing)
  std::vector<std::vector<double>> touchdowns(2 * static_cast<std::size_t>(p.segments));
  std::vector<std::uint8_t> prev(m.leg_stance_data(), m.leg_stance_data() + 2 * p.segments);
  for (int s = 0; s < 6000; ++s) {
    w.step();
    for (int j = 0; j < 2 * p.segments; ++j) {
      if (!prev[j] && m.leg_stance_data()[j]) touchdowns[j].push_back(w.time());
      prev[j] = m.leg_stance_data()[j];
    }
  }
  const double period = 2 * p.leg_swing_limit * (1 / p.push_speed + 1 / p.swing_speed);
  int checked = 0;
  for (const auto& t : touchdowns) {
    if (t.size() < 3) continue;
    const double measured = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    // stance is driven by the body, not by the leg alone: the period is near, not at, the free one
    CHECK(measured == Approx(period).epsilon(0.15));
    ++checked;
  }
  CHECK(checked >= p.segments);
  CHECK(m.leg_collisions_data()[0] + m.leg_collisions_data()[2] > 0);  // they pass through each other
}

TEST_CASE("a diverging run with legs rolls back the legs too", "[legs][stability]") {
  WorldParams wp;
  wp.integrator = Integrator::explicit_euler;
  wp.dt = 0.02;
  wp.seed = 2;
  World w(wp);
  Placement pl;
  pl.random_legs = true;
  w.add_millipede(MillipedeParams{}, pl);
  std::string before;
  bool raised = false;
  for (int s = 0; s < 2000 && !raised; ++s) {
    before = w.get_state();
    try {
      w.step();
    } catch (const SimulationError&) {
      raised = true;
    }
  }
  REQUIRE(raised);
  CHECK(w.get_state() == before);
}

TEST_CASE("bad leg parameters are refused, naming field and value", "[legs][validation]") {
  auto bad = [](auto change, const char* field, const char* value) {
    MillipedeParams p;
    change(p);
    World w;
    CHECK_THROWS_WITH(w.add_millipede(p), Contains(field) && Contains(value));
  };
  bad([](auto& p) { p.leg_swing_limit = 0.0; }, "MillipedeParams.leg_swing_limit", "0");
  bad([](auto& p) { p.leg_swing_limit = -0.1; }, "MillipedeParams.leg_swing_limit", "-0.1");
  bad([](auto& p) { p.leg_swing_limit = M_PI / 2; }, "MillipedeParams.leg_swing_limit", "1.57");
  bad([](auto& p) { p.leg_swing_limit = 2.0; }, "MillipedeParams.leg_swing_limit", "2");
  bad([](auto& p) { p.push_speed = -1.0; }, "MillipedeParams.push_speed", "-1");
  bad([](auto& p) { p.swing_speed = 0.0; }, "MillipedeParams.swing_speed", "0");
  bad([](auto& p) { p.leg_length = -0.03; }, "MillipedeParams.leg_length", "-0.03");
  bad([](auto& p) { p.standing_height = 0.05; }, "MillipedeParams.standing_height", "0.05");
  bad([](auto& p) { p.leg_radius = 0.0; }, "MillipedeParams.leg_radius", "0");
  bad([](auto& p) { p.motor_torque_limit = -1.0; }, "MillipedeParams.motor_torque_limit", "-1");
  bad([](auto& p) { p.foot_friction = std::nan(""); }, "MillipedeParams.foot_friction", "nan");
  bad([](auto& p) { p.bending_stiffness = -1.0; }, "MillipedeParams.bending_stiffness", "-1");
  World w;
  Millipede& m = w.add_millipede(MillipedeParams{});
  CHECK_THROWS_WITH(m.set_objective_turn(std::nan("")), Contains("angle") && Contains("nan"));
}

TEST_CASE("segment distance is exact, in 3D and in the plane", "[legs][geometry]") {
  // against a brute-force minimum over a fine grid of both parameters: the exact distance
  // is never above it, and below it by no more than the grid's resolution
  std::uint64_t state = 12345;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  };
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d p0(uniform(), uniform(), uniform()), p1(uniform(), uniform(), uniform());
    Eigen::Vector3d q0(uniform(), uniform(), uniform()), q1(uniform(), uniform(), uniform());
    if (trial % 10 == 0) q1 = q0 + 0.3 * (p1 - p0);  // parallel segments
    if (trial % 17 == 0) p1 = p0;                     // a degenerate one
    const int grid = 400;
    double brute3 = 1e300, brute2 = 1e300;
    for (int a = 0; a <= grid; ++a) {
      for (int b = 0; b <= grid; ++b) {
        const Eigen::Vector3d d = (p0 + (p1 - p0) * (a / double(grid))) - (q0 + (q1 - q0) * (b / double(grid)));
        brute3 = std::min(brute3, d.norm());
        brute2 = std::min(brute2, d.head<2>().norm());
      }
    }
    const double exact3 = segment_distance(p0, p1, q0, q1);
    const double exact2 = segment_distance(Eigen::Vector2d(p0.head<2>()), Eigen::Vector2d(p1.head<2>()),
                                           Eigen::Vector2d(q0.head<2>()), Eigen::Vector2d(q1.head<2>()));
    const double resolution = 2.0 * 2.0 * std::sqrt(3.0) / grid;  // both points within a grid step
    CHECK(exact3 <= brute3 + 1e-12);
    CHECK(brute3 - exact3 <= resolution);
    CHECK(exact2 <= brute2 + 1e-12);
    CHECK(brute2 - exact2 <= resolution);
    CHECK(leg_gap(p0, p1, q0, q1) == exact2);
  }
}

// foot_slip = "coulomb" (MODEL.md 3): the force on the friction disc nearest the stuck trial T
// in the metric B^-1, checked against a search over the disc's rim, with its tangent against
// finite differences of F(a - B dv).
TEST_CASE("friction_return: the nearest point of the cone in B^-1, and its consistent tangent", "[legs][slip]") {
  Rng rng(7);
  auto normal = [&] { return rng.uniform(-1.5, 1.5); };
  int outside = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Matrix2d M;
    M << normal(), normal(), normal(), normal();
    Eigen::Matrix2d B = M * M.transpose() + 0.05 * Eigen::Matrix2d::Identity();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(B);
    if (es.eigenvalues()(0) < 0.02 * es.eigenvalues()(1)) continue;  // (a free direction: below)
    const Eigen::Vector2d T(normal(), normal());
    const double cap = 0.2 + 0.5 * std::abs(normal());
    Eigen::Matrix2d S;
    const Eigen::Vector2d F = friction_return(T, B, cap, &S);
    if (T.norm() <= cap) {
      CHECK(F == T);
      CHECK(S.isZero());
      continue;
    }
    ++outside;
    CHECK(F.norm() == Approx(cap).epsilon(1e-12));
    // the rim's nearest point in the metric B^-1 (a fine search)
    const Eigen::Matrix2d Bi = B.inverse();
    double best = 1e300, best_angle = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const double angle = 2.0 * M_PI * k / 20000.0;
      const Eigen::Vector2d f(cap * std::cos(angle), cap * std::sin(angle));
      const double d = (T - f).dot(Bi * (T - f));
      if (d < best) best = d, best_angle = angle;
    }
    CHECK((F - cap * Eigen::Vector2d(std::cos(best_angle), std::sin(best_angle))).norm() < 1e-3 * cap);
    // the tangent: F(T(dv)) with T(dv) = T - B dv has dF/d(dv) = -S, S symmetric PSD
    CHECK((S - S.transpose()).norm() <= 1e-12 * (1.0 + S.norm()));
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues().minCoeff() >= -1e-12 * (1.0 + S.norm()));
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d dv = Eigen::Vector2d::Zero();
      dv[c] = 1e-6;
      // dF/d(dv) by central differences: F at T - B dv and at T + B dv
      const Eigen::Vector2d fd = (friction_return(T - B * dv, B, cap) - friction_return(T + B * dv, B, cap)) / 2e-6;
      CHECK((fd + S.col(c)).norm() < 1e-5 * (1.0 + S.norm()));
    }
  }
  CHECK(outside > 100);
  // a direction B does not resist keeps its part of T: past the cap, the force is that part on the cone
  const Eigen::Matrix2d B1 = (Eigen::Matrix2d() << 2.0, 0.0, 0.0, 1e-9).finished();
  const Eigen::Vector2d F1 = friction_return(Eigen::Vector2d(3.0, 0.5), B1, 0.4);
  CHECK(F1.x() == Approx(0.0).margin(1e-12));
  CHECK(F1.y() == Approx(0.4));
}

// The loads solve many feet's returns at once (interleaved, two at a time with SSE2): the same
// numbers as one foot alone, bit for bit, whatever mix of inside, free-direction, isotropic and
// far-outside trials, and for every count (an odd one leaves a lane alone).
TEST_CASE("friction_return_batch: bit for bit the returns of friction_return", "[legs][slip]") {
  Rng rng(11);
  auto normal = [&] { return rng.uniform(-2.0, 2.0); };
  for (int count : {1, 2, 3, 7, 40}) {
    std::vector<Eigen::Vector2d> T(count), F(count);
    std::vector<Eigen::Matrix2d> B(count), S(count);
    std::vector<double> cap(count);
    std::vector<ReturnLane> lanes(count);
    for (int trial = 0; trial < 200; ++trial) {
      for (int q = 0; q < count; ++q) {
        Eigen::Matrix2d M;
        M << normal(), normal(), normal(), normal();
        const int kind = static_cast<int>(rng.uniform(0.0, 4.0));
        B[q] = kind == 0   ? Eigen::Matrix2d(M * M.transpose())                                // any
               : kind == 1 ? Eigen::Matrix2d(std::abs(normal()) * Eigen::Matrix2d::Identity())  // isotropic
               : kind == 2 ? Eigen::Matrix2d((Eigen::Matrix2d() << 1.0 + std::abs(normal()), 0.0, 0.0,
                                              1e-6)
                                                 .finished())                            // a free direction
                           : Eigen::Matrix2d(M * M.transpose() + 1e-3 * Eigen::Matrix2d::Identity());
        T[q] = Eigen::Vector2d(normal(), normal()) * (kind == 3 ? 100.0 : 1.0);
        cap[q] = trial % 17 == 0 ? 0.0 : 0.05 + std::abs(normal());
      }
      friction_return_batch(count, T.data(), B.data(), cap.data(), F.data(), S.data(), lanes.data());
      for (int q = 0; q < count; ++q) {
        Eigen::Matrix2d S1;
        const Eigen::Vector2d F1 = friction_return(T[q], B[q], cap[q], &S1);
        INFO("count " << count << " trial " << trial << " lane " << q);
        CHECK(F[q].x() == F1.x());
        CHECK(F[q].y() == F1.y());
        CHECK((S[q].array() == S1.array()).all());
      }
    }
  }
}

TEST_CASE("foot_slip coulomb: the pushing stance converges in dt, and its sliding feet are state", "[legs][slip]") {
  // every leg planted from rest, no touch-down or lift-off in the window: the body's speed over
  // 0.1-0.2 s at dt = 4 ms within 1% of dt = 0.5 ms (foot_slip "motor": -4.6% at 4 ms,
  // docs/benchmarks.md), with most feet sliding. No brain: a random turn would put the legs in
  // the turning gear at a control tick, which falls at a different time at each dt
  auto speed = [](double dt, int& sliding) {
    WorldParams wp;
    wp.dt = dt;
    World w(wp);
    MillipedeParams p;
    p.foot_slip = FootSlip::coulomb;
    Placement at;
    at.brain = false;
    Millipede& m = w.add_millipede(p, at);
    w.step(static_cast<std::int64_t>(std::llround(0.1 / dt)));
    double x0 = 0.0, x1 = 0.0;
    for (int i = 0; i < m.segments(); ++i) x0 += m.positions_data()[3 * i];
    w.step(static_cast<std::int64_t>(std::llround(0.1 / dt)));
    for (int i = 0; i < m.segments(); ++i) x1 += m.positions_data()[3 * i];
    sliding = 0;
    for (int j = 0; j < 2 * m.segments(); ++j) sliding += m.leg_slipping_data()[j];
    return (x1 - x0) / m.segments() / 0.1;
  };
  int sliding_fine = 0, sliding_coarse = 0;
  const double fine = speed(0.0005, sliding_fine), coarse = speed(0.004, sliding_coarse);
  CHECK(fine > 0.02);
  CHECK(std::abs(coarse / fine - 1.0) < 0.01);
  CHECK(sliding_fine > 20);
  CHECK(sliding_coarse > 20);
  // the state blob carries which feet slide: a world restored mid-walk steps as the original
  WorldParams wp;
  wp.dt = 0.004;
  wp.seed = 3;
  MillipedeParams p;
  p.foot_slip = FootSlip::coulomb;
  World a(wp), b(wp);
  Placement start;
  start.random_legs = true;
  a.add_millipede(p, start);
  b.add_millipede(p, start);
  a.step(300);
  b.set_state(a.get_state());
  a.step(200);
  b.step(200);
  CHECK(a.get_state() == b.get_state());
}
