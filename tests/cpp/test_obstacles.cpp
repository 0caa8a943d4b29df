// Obstacles: exact signed distances (checked against FCL), contact forces that keep
// bodies out, validation, and obstacles in the state blob's configuration.
#include <random>

#include <cstdint>

#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <catch2/catch.hpp>

#include "geometry/obstacles.hpp"
#include "scenes.hpp"

using namespace millipede;
using Catch::Contains;

TEST_CASE("signed distances of the shapes agree with FCL's distance queries", "[obstacles][mesh]") {
  // a mesh's distance is unsigned, to its nearest triangle; FCL measures it on its BVH model
  const Shape shapes[] = {
      Box{Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(0.05, 0.02, 0.03), 0.7},
      Sphere{Eigen::Vector3d(-0.02, 0.03, 0.01), 0.04}, Cylinder{Eigen::Vector3d(0.0, 0.0, 0.05), 0.03, 0.1},
      scenes::box_mesh(Box{Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(0.05, 0.02, 0.03), 0.7}),
      scenes::roof_mesh()};
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (const Shape& shape : shapes) {
    const auto object = make_collision_object(shape);  // the library's FCL object of it
    const double probe = 1e-4;
    auto sphere = std::make_shared<fcl::Sphered>(probe);
    int outside = 0;
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d p(u(gen), u(gen), u(gen));
      Eigen::Vector3d n;
      const double sd = signed_distance(shape, p, n);
      if (std::holds_alternative<Mesh>(shape)) CHECK(sd >= 0.0);
      CHECK(n.norm() == Approx(1.0));
      // the normal points away from the shape: stepping along it increases the distance
      Eigen::Vector3d n2;
      CHECK(signed_distance(shape, p + 1e-6 * n, n2) > sd);
      if (sd < 2 * probe) continue;
      ++outside;
      fcl::Transform3d at = fcl::Transform3d::Identity();
      at.translation() = p;
      fcl::CollisionObjectd point(sphere, at);
      fcl::DistanceRequestd request;
      request.gjk_solver_type = fcl::GST_LIBCCD;
      fcl::DistanceResultd result;
      fcl::distance(&point, object.get(), request, result);
      CHECK(result.min_distance + probe == Approx(sd).margin(1e-6));
    }
    CHECK(outside > 100);
  }
}

TEST_CASE("a body sliding into a wall is stopped by contact forces, not let through", "[obstacles][mesh]") {
  // outside a box its mesh has the box's distance and normal (above), so a body sliding
  // into a wall moves the same, to rounding, whether the wall is a Box or its 12 triangles
  const Box wall{Eigen::Vector3d(0.025, 0.0, 0.05), Eigen::Vector3d(0.01, 0.2, 0.05), 0.0};
  auto run = [&](const Shape& shape) {
    World w;
    MillipedeParams p = scenes::body_only();
    Millipede& m = w.add_millipede(p, Placement{0.0, 0.0, {}, 0.0});
    w.add_obstacle(shape);
    std::vector<double> v(3 * p.segments, 0.0);
    for (int i = 0; i < p.segments; ++i) v[3 * i] = 0.6;  // toward the wall at x = 0.015
    m.set_velocities(v.data(), v.size());
    double deepest = 0.0;
    for (int s = 0; s < 1000; ++s) {
      w.step();
      for (int i = 0; i < p.segments; ++i) {
        Eigen::Vector3d n;
        deepest = std::max(deepest, 0.5 * p.body_width - signed_distance(wall, m.positions().row(i).transpose(), n));
      }
    }
    return std::make_pair(Eigen::MatrixXd(m.positions()), deepest);
  };
  const auto [box_x, box_deepest] = run(wall);
  const auto [mesh_x, mesh_deepest] = run(scenes::box_mesh(wall));
  INFO("box: deepest " << box_deepest << " m; mesh: deepest " << mesh_deepest << " m; largest difference "
                       << (box_x - mesh_x).cwiseAbs().maxCoeff() << " m");
  CHECK(mesh_deepest > 0.0);     // it hit the mesh
  CHECK(mesh_deepest < 1.5e-3);  // and was held out
  CHECK(mesh_x.col(0).maxCoeff() < 0.015);
  CHECK((box_x - mesh_x).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("bad shapes are refused, naming field and value", "[obstacles][validation]") {
  World w;
  const double nan = std::nan("");
  CHECK_THROWS_WITH(w.add_obstacle(Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, -0.1, 0.1), 0.0}),
                    Contains("Box.half_extents[1]") && Contains("-0.1"));
  CHECK_THROWS_WITH(w.add_obstacle(Box{Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Ones(), 0.0}),
                    Contains("Box.center[0]") && Contains("nan"));
  CHECK_THROWS_WITH(w.add_obstacle(Sphere{Eigen::Vector3d::Zero(), 0.0}), Contains("Sphere.radius") && Contains("0"));
  CHECK_THROWS_WITH(w.add_obstacle(Cylinder{Eigen::Vector3d::Zero(), 0.1, -1.0}),
                    Contains("Cylinder.height") && Contains("-1"));
  CHECK(w.obstacle_count() == 0);
}

TEST_CASE("a state blob from a world with other obstacles is refused", "[obstacles][determinism]") {
  World a, b;
  a.add_millipede(MillipedeParams{});
  b.add_millipede(MillipedeParams{});
  a.add_obstacle(Sphere{Eigen::Vector3d(0.2, 0.0, 0.0), 0.05});
  b.add_obstacle(Sphere{Eigen::Vector3d(0.2, 0.0, 0.0), 0.06});
  CHECK_THROWS_WITH(b.set_state(a.get_state()), Contains("obstacles"));
  World c;
  c.add_millipede(MillipedeParams{});
  c.add_obstacle(Sphere{Eigen::Vector3d(0.2, 0.0, 0.0), 0.05});
  a.step(100);
  c.set_state(a.get_state());
  c.step(100);
  a.step(100);
  CHECK(a.get_state() == c.get_state());
}

TEST_CASE("the nearest point of a segment to a shape is found exactly, corners included", "[obstacles]") {
  // against 20001 samples along the segment: within 2e-5 of the segment's length of the
  // best sample (the search's resolution), and the samples never find a point nearer by
  // more than their spacing allows
  const Shape shapes[] = {Box{Eigen::Vector3d(0.1, 0.0, 0.02), Eigen::Vector3d(0.01, 0.08, 0.02), 0.3},
                          Sphere{Eigen::Vector3d(0.0, 0.05, 0.01), 0.025},
                          Cylinder{Eigen::Vector3d(-0.05, 0.0, 0.02), 0.02, 0.04}};
  std::uint64_t state = 99;
  auto uniform = [&state](double lo, double hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (static_cast<double>(state >> 11) / 9007199254740992.0);
  };
  int corners = 0;
  for (const Shape& shape : shapes) {
    for (int trial = 0; trial < 100; ++trial) {
      const Eigen::Vector3d a(uniform(-0.1, 0.2), uniform(-0.1, 0.1), uniform(0.0, 0.05));
      const Eigen::Vector3d b(uniform(-0.1, 0.2), uniform(-0.1, 0.1), uniform(0.0, 0.05));
      Eigen::Vector3d n;
      const double exact = nearest_along(shape, a, b, n);
      double sampled = 1e300;
      int argmin = 0;
      for (int k = 0; k <= 20000; ++k) {
        Eigen::Vector3d nk;
        const double d = signed_distance(shape, a + (k / 20000.0) * (b - a), nk);
        if (d < sampled) sampled = d, argmin = k;
      }
      CHECK(exact <= sampled + 2e-5 * (b - a).norm());  // t found to 2e-5
      CHECK(sampled - exact <= (b - a).norm() / 20000.0 + 1e-12);
      CHECK(n.norm() == Approx(1.0).margin(1e-9));
      corners += argmin > 0 && argmin < 20000;  // the nearest point between the ends
    }
  }
  CHECK(corners > 20);  // the interior case was exercised
}

TEST_CASE("an obstacle added while the world runs is felt at once", "[obstacles][determinism]") {
  // the body's broadphase list is kept between steps (renewed when the body leaves its
  // grown box): adding an obstacle must renew it, so a running world and a fresh copy of
  // it (restored from its state, no list kept) go on with the same numbers
  auto make = [] {
    auto w = std::make_unique<World>();
    Placement no_brain;  // it walks straight on, into what is put in its way
    no_brain.brain = false;
    w->add_millipede(MillipedeParams{}, no_brain);
    w->add_obstacle(Sphere{Eigen::Vector3d(0.0, 0.5, 0.0), 0.02});  // far: the list is kept, empty
    return w;
  };
  auto running = make();
  running->step(200);
  auto fresh = make();
  fresh->set_state(running->get_state());
  auto untouched = make();
  untouched->set_state(running->get_state());
  const double head_x = running->millipede(0).positions()(0, 0);
  const Box wall{Eigen::Vector3d(head_x + 0.008, 0.0, 0.02), Eigen::Vector3d(0.003, 0.05, 0.02), 0.0};
  running->add_obstacle(wall);
  fresh->add_obstacle(wall);
  running->step(500);
  fresh->step(500);
  untouched->step(500);
  CHECK(running->get_state() == fresh->get_state());
  CHECK(running->millipede(0).obstacle_hits() > 0);
  CHECK(untouched->millipede(0).obstacle_hits() == 0);
}

TEST_CASE("the legs' touch test agrees with FCL's capsule narrowphase", "[obstacles]") {
  // legs decide touch by the exact distance along their axis (ObstacleSet::segment_within,
  // the distance their contact force uses); antennas ask FCL (capsule_touches). On random
  // capsules around the three shapes both say the same, but within a hair of touching
  ObstacleSet set;
  set.add(Box{Eigen::Vector3d(0.1, 0.0, 0.02), Eigen::Vector3d(0.01, 0.08, 0.02), 0.3});
  set.add(Sphere{Eigen::Vector3d(0.0, 0.05, 0.01), 0.025});
  set.add(Cylinder{Eigen::Vector3d(-0.05, 0.0, 0.02), 0.02, 0.04});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(-0.1, 0.15), y(-0.1, 0.12), z(0.0, 0.05), dir(-0.03, 0.03);
  int touching = 0, apart = 0, disagree = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::Vector3d a(x(rng), y(rng), z(rng));
    const Eigen::Vector3d b = a + Eigen::Vector3d(dir(rng), dir(rng), 0.3 * dir(rng));
    const double r = 0.0005;
    for (int id = 0; id < set.size(); ++id) {
      const bool mine = set.segment_within(id, a, b, r);
      const bool fcl = set.capsule_touches(id, a, b, r);
      Eigen::Vector3d n;
      const double gap = set.nearest_along(id, a, b, n) - r;
      if (std::abs(gap) < 1e-6) continue;  // within a micrometre of touching: either answer
      disagree += mine != fcl;
      (mine ? touching : apart) += 1;
    }
  }
  INFO(touching << " touching, " << apart << " apart, " << disagree << " disagree");
  CHECK(disagree == 0);
  CHECK(touching > 100);  // both cases were exercised
  CHECK(apart > 100);
}

TEST_CASE("the broadphase finds exactly the obstacles whose boxes overlap the query", "[obstacles]") {
  // FCL keeps a shape's local bounding box from its construction; a query box resized
  // without recomputing it answered for a 1.7 m cube (most of the field) whatever its size
  ObstacleSet set;
  std::mt19937_64 g(21);
  std::uniform_real_distribution<double> u(-0.6, 0.6), size(0.005, 0.04);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d c(u(g), u(g), 0.02);
    if (k % 4 == 0) set.add(Box{c, Eigen::Vector3d(size(g), size(g), size(g)), u(g)});
    if (k % 4 == 1) set.add(Sphere{c, size(g)});
    if (k % 4 == 2) set.add(Cylinder{c, size(g), size(g)});
    if (k % 4 == 3) set.add(scenes::box_mesh(Box{c, Eigen::Vector3d(size(g), size(g), size(g)), u(g)}));
  }
  std::vector<int> found;
  int total = 0;
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d lo(u(g), u(g), -0.01);
    const Eigen::Vector3d hi = lo + Eigen::Vector3d(size(g), size(g), size(g)) * (q % 2 ? 1.0 : 5.0);
    set.query_box(lo, hi, found);
    std::vector<int> brute;
    for (int id = 0; id < set.pieces(); ++id)
      if (set.overlaps_box(id, lo, hi)) brute.push_back(id);
    CHECK(found == brute);
    total += static_cast<int>(brute.size());
  }
  CHECK(total > 100);  // queries that found something, and (above) nothing more
}
