// World::memory: the bytes the world's arrays reserve, part by part (world.hpp).
#include <catch2/catch.hpp>

#include "../common/alloc_count.hpp"
#include "millipede/millipede.hpp"

using namespace millipede;

namespace {

World walkers(int segments, int count, Backend backend = Backend::native) {
  WorldParams wp;
  wp.seed = 4;
  wp.backend = backend;
  World w(wp);
  MillipedeParams p;
  p.segments = segments;
  Placement pl;
  pl.random_legs = true;
  pl.brain = false;
  for (int k = 0; k < count; ++k) {
    pl.y = 0.4 * k;
    w.add_millipede(p, pl);
  }
  return w;
}

}  // namespace

TEST_CASE("World::memory: the state by the section, its checkpoint a copy, the scratch shared", "[memory]") {
  const Memory a = walkers(30, 1).memory(), b = walkers(70, 1).memory();
  // a section: its node (position, velocity: 3 doubles each; heading) and two legs (angle,
  // anchor of 3 doubles, wait, lift, collision count; stance, slipping, contact: a byte each)
  CHECK(b.state - a.state == 40 * (7 * 8 + 2 * (7 * 8 + 3)));
  CHECK(a.backups == a.state);
  CHECK(a.total() == a.state + a.backups + a.models + a.lists + a.scratch + a.world + a.recorders);
  // the native backend's scratch is one set for the world, sized to the longest body
  const Memory two = walkers(30, 2).memory();
  CHECK(two.scratch == a.scratch);
  CHECK(two.state == 2 * a.state);
}

TEST_CASE("World::memory: a step changes it not, nor does asking allocate", "[memory]") {
  World w = walkers(20, 3);
  w.step(5);
  const Memory before = w.memory();
  const std::int64_t allocations = test_alloc::count();
  const Memory again = w.memory();
  CHECK(test_alloc::count() == allocations);
  w.step(200);
  const Memory after = w.memory();
  CHECK(after.total() == before.total());
  CHECK(after.scratch == again.scratch);
}

TEST_CASE("World::memory: room for contacts with other bodies comes with the second body", "[memory]") {
  const Memory one = walkers(20, 1).memory(), two = walkers(20, 2).memory();
  // one body alone can touch no other: no room; two: 4 contacts a node each (a contact holds
  // at least the other node's position and velocity, 48 B)
  CHECK(one.lists < 20 * 48);
  CHECK(two.lists - 2 * one.lists >= 2 * 4 * 20 * 48);
}

TEST_CASE("World::memory: the lists of near obstacles come with the obstacles", "[memory]") {
  World w = walkers(20, 2);
  const Memory open = w.memory();
  Box box;
  box.center = Eigen::Vector3d(0.3, 0.2, 0.02);
  box.half_extents = Eigen::Vector3d(0.025, 0.025, 0.02);
  w.add_obstacle(box);
  const Memory one = w.memory();
  // each body: room for one piece near its legs (two lists of ints) and its antennas
  CHECK(one.lists - open.lists == 2 * 3 * static_cast<std::int64_t>(sizeof(int)));
  for (int k = 0; k < 300; ++k) {
    box.center.x() += 0.01;
    w.add_obstacle(box);
  }
  const Memory many = w.memory();
  CHECK(many.lists - open.lists == 2 * (256 + 256 + 64) * static_cast<std::int64_t>(sizeof(int)));
  // a body added later gets the same room; stepping among them allocates nothing
  w.add_millipede(MillipedeParams{});
  w.step(5);
  const std::int64_t allocations = test_alloc::count();
  w.step(100);
  CHECK(test_alloc::count() == allocations);
}

#if defined(MILLIPEDE_HAS_BULLET)
TEST_CASE("World::memory: under Bullet each body keeps its legs' scratch", "[memory][bullet]") {
  const Memory one = walkers(30, 1, Backend::bullet).memory(), two = walkers(30, 2, Backend::bullet).memory();
  CHECK(two.scratch > one.scratch);
  CHECK(two.backups == two.state);
}
#endif
