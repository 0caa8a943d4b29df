// The broadphase between creatures (body_grid.hpp): its candidates against brute force,
// and steps of crowded worlds that allocate nothing once warm.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include <catch2/catch.hpp>

#include "../common/alloc_count.hpp"
#include "geometry/body_grid.hpp"
#include "millipede/millipede.hpp"

using namespace millipede;

TEST_CASE("the bodies' grid proposes exactly the boxes that overlap a query, in order", "[grid]") {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), size(0.0, 0.2);
  for (int round = 0; round < 4; ++round) {
    const int count = round == 0 ? 1 : 50 * round * round;
    std::vector<Eigen::Vector3d> lo(static_cast<std::size_t>(count)), hi(lo.size());
    for (std::size_t b = 0; b < lo.size(); ++b) {
      lo[b] = Eigen::Vector3d(u(gen), u(gen), 0.0);
      hi[b] = lo[b] + Eigen::Vector3d(size(gen), size(gen), 0.01);
    }
    if (round == 3) hi[7] = lo[7] + Eigen::Vector3d(1.5, 0.3, 0.0);  // one body far larger than the rest
    BodyGrid grid;
    grid.reserve(lo.size());
    grid.build(lo.data(), hi.data(), count);
    std::vector<int> found;
    found.reserve(lo.size());
    int total = 0;
    for (int q = 0; q < 300; ++q) {
      const Eigen::Vector3d qlo(u(gen), u(gen), 0.0);
      const double s = q % 3 == 0 ? 3.0 * size(gen) : q % 3 == 1 ? size(gen) : 0.0;  // larger, alike, a point
      const Eigen::Vector3d qhi = qlo + Eigen::Vector3d(s, s, 0.0);
      grid.query(qlo, qhi, found);
      std::vector<int> brute;
      for (int b = 0; b < count; ++b) {
        const auto ub = static_cast<std::size_t>(b);
        if (!(lo[ub].x() > qhi.x() || lo[ub].y() > qhi.y() || hi[ub].x() < qlo.x() || hi[ub].y() < qlo.y())) {
          brute.push_back(b);
        }
      }
      CHECK(found == brute);
      total += static_cast<int>(brute.size());
    }
    if (count > 1) CHECK(total > 100);  // queries that found something, and (above) nothing more
  }
}

// Steps `steps` steps of a warm world and returns how many allocations they made.
long allocations_in(World& w, std::int64_t steps) {
  const std::int64_t before = test_alloc::count();
  w.step(steps);
  return static_cast<long>(test_alloc::count() - before);
}

TEST_CASE("a step of crowded worlds allocates nothing once warm", "[grid][alloc]") {
  // creatures that touch and see each other (no obstacles: FCL's narrowphase, which the
  // antennas use near an obstacle, allocates inside libccd), and a legless body
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  WorldParams wp;
  wp.seed = 2;
  World crowd(wp);
  crowd.add_food(0.3, 0.3);
  for (int k = 0; k < 12; ++k) {
    Placement p;
    p.x = 0.1 * (k % 4);
    p.y = 0.1 * (k / 4);
    p.heading = heading(gen);
    p.random_legs = true;
    p.brain = k % 3 != 0;
    crowd.add_millipede(MillipedeParams{}, p);
  }
  MillipedeParams legless;
  legless.legs = false;
  Placement away;
  away.x = 1.0;
  crowd.add_millipede(legless, away);
  // brainless walkers among obstacles (legs and nodes in contact with them)
  World field(wp);
  for (int k = 0; k < 8; ++k) {
    field.add_obstacle(Box{Eigen::Vector3d(0.03 * k - 0.1, 0.012 * (k % 2 ? 1 : -1), 0.01),
                           Eigen::Vector3d(0.006, 0.004, 0.01), 0.3 * k});
  }
  for (int k = 0; k < 3; ++k) {
    Placement p;
    p.x = 0.1 * k;
    p.random_legs = true;
    p.brain = false;
    field.add_millipede(MillipedeParams{}, p);
  }
  for (World* w : {&crowd, &field}) {
    w->step(500);  // warm: every grow-only buffer at its size
    CHECK(allocations_in(*w, 1500) == 0);
    w->set_profiling(true);
    w->step(10);
    CHECK(allocations_in(*w, 200) == 0);
    CHECK(w->profile().steps == 210);
  }
  // they did meet: bodies and obstacles in contact
  std::int64_t hits = 0;
  for (int k = 0; k < field.millipede_count(); ++k) hits += field.millipede(k).obstacle_hits();
  CHECK(hits > 0);
}
