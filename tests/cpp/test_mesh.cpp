// Triangle-mesh obstacles: exact distances (against the box's and against sampling),
// contacts that act as the solid's on bodies outside it, no extra push along shared
// edges, touch tests that agree with FCL, validation and the state blob.
#include <cmath>
#include <random>

#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <catch2/catch.hpp>

#include "geometry/obstacles.hpp"
#include "scenes.hpp"

using namespace millipede;
using Catch::Contains;

TEST_CASE("outside a box, its mesh has the box's distance and normal", "[mesh]") {
  // (a mesh's distance against FCL's: with the other shapes, test_obstacles.cpp)
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  const Box box{Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(0.05, 0.02, 0.03), 0.7};
  const Shape as_mesh = scenes::box_mesh(box);
  int outside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(u(gen), u(gen), u(gen));
    Eigen::Vector3d nb, nm;
    const double db = signed_distance(box, p, nb);
    if (db <= 0.0) continue;
    ++outside;
    CHECK(signed_distance(as_mesh, p, nm) == Approx(db).margin(1e-15));
    CHECK((nm - nb).norm() < 1e-9);
  }
  CHECK(outside > 1000);
}

TEST_CASE("the nearest point of a triangle, and of a segment to a mesh, against sampling", "[mesh]") {
  std::mt19937_64 gen(12);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  int features[3] = {0, 0, 0};
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a(u(gen), u(gen), u(gen)), b(u(gen), u(gen), u(gen)), c(u(gen), u(gen), u(gen));
    const Eigen::Vector3d p(2 * u(gen), 2 * u(gen), 2 * u(gen));
    int feature = -1;
    const Eigen::Vector3d q = closest_on_triangle(p, a, b, c, feature);
    REQUIRE(feature >= 0);
    ++features[feature];
    // q is on the triangle (barycentric coordinates in [0, 1]) and no sample is nearer
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.squaredNorm();
    const double beta = (q - a).cross(c - a).dot(n) / area2, gamma = (b - a).cross(q - a).dot(n) / area2;
    CHECK(beta >= -1e-9);
    CHECK(gamma >= -1e-9);
    CHECK(beta + gamma <= 1.0 + 1e-9);
    CHECK(std::abs((q - a).dot(n)) <= 1e-9 * std::sqrt(area2));
    double sampled = 1e300;
    const int grid = 200;
    for (int i = 0; i <= grid; ++i)
      for (int j = 0; i + j <= grid; ++j) {
        const Eigen::Vector3d s = a + (double(i) / grid) * (b - a) + (double(j) / grid) * (c - a);
        sampled = std::min(sampled, (p - s).norm());
      }
    CHECK((p - q).norm() <= sampled + 1e-12);
    // where it lies: inside the face, the nearest point's direction is the face's normal
    if (feature == 0) CHECK(std::abs(n.normalized().dot((p - q).normalized())) == Approx(1.0));
  }
  INFO("face " << features[0] << ", edge " << features[1] << ", vertex " << features[2]);
  CHECK(features[0] > 10);  // every case exercised
  CHECK(features[1] > 10);
  CHECK(features[2] > 10);

  // a segment's deepest point over a mesh (the legs' contact and intrusion query), in
  // closed form per triangle: against 20001 samples along the segment, and against the
  // generic convex search (bisection on the slope, nearest_along of a one-triangle shape)
  ObstacleSet set;
  set.add(scenes::roof_mesh());
  std::uniform_real_distribution<double> x(-0.08, 0.14), z(0.0, 0.06);
  int through = 0, inner = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d s0(x(gen), x(gen), z(gen)), s1(x(gen), x(gen), z(gen));
    const double length = (s1 - s0).norm();
    double exact = 1e300;
    for (int id = 0; id < set.pieces(); ++id) {
      Eigen::Vector3d n;
      const double d = set.nearest_along(id, s0, s1, n);
      CHECK(n.norm() == Approx(1.0));
      Mesh one;
      one.vertices.resize(3, 3);
      one.vertices << set.triangle(id).a.transpose(), set.triangle(id).b.transpose(), set.triangle(id).c.transpose();
      one.triangles.resize(1, 3);
      one.triangles << 0, 1, 2;
      Eigen::Vector3d nb;
      const double bisected = nearest_along(Shape(one), s0, s1, nb);
      CHECK(d <= bisected + 1e-15);
      CHECK(bisected - d <= 2e-5 * length);
      through += d == 0.0;
      exact = std::min(exact, d);
    }
    double sampled = 1e300;
    int argmin = 0;
    for (int k = 0; k <= 20000; ++k) {
      Eigen::Vector3d n;
      const double d = signed_distance(set.shape(0), s0 + (k / 20000.0) * (s1 - s0), n);
      if (d < sampled) sampled = d, argmin = k;
    }
    inner += argmin > 0 && argmin < 20000;
    CHECK(exact <= sampled + 1e-15);
    CHECK(sampled - exact <= length / 20000.0 + 1e-12);
  }
  INFO(through << " segments through a triangle, " << inner << " nearest between the ends");
  CHECK(through > 10);  // both cases exercised
  CHECK(inner > 10);
}

TEST_CASE("a body resting on a mesh feels no extra push along its triangles' shared edges", "[mesh]") {
  // a raised plate of four triangles whose shared edge runs under the body's axis (y = 0):
  // every node is over that edge. Each face the node presses on pushes once; the triangle
  // beyond the edge (whose nearest point is the edge) does not push again. The body
  // settles at the height it settles at on a Box plate with the same top.
  constexpr double top = 0.02;
  Mesh plate;
  plate.vertices.resize(6, 3);
  plate.vertices << -0.5, -0.2, top, 0.5, -0.2, top, 0.5, 0.0, top, -0.5, 0.0, top, 0.5, 0.2, top, -0.5, 0.2, top;
  plate.triangles.resize(4, 3);
  plate.triangles << 0, 1, 2, 0, 2, 3, 3, 2, 4, 3, 4, 5;
  auto settle = [top](const Shape& shape, double y) {
    World w;
    MillipedeParams p = scenes::body_only();
    Millipede& m = w.add_millipede(p, Placement{-0.2, y, top + 0.5 * p.body_width + 0.003, 0.0});  // 3 mm above
    w.add_obstacle(shape);
    w.step(1500);  // 3 s: it falls onto the plate and comes to rest
    return Eigen::VectorXd(m.positions().col(2));
  };
  const Box slab{Eigen::Vector3d(0.0, 0.0, top - 0.01), Eigen::Vector3d(0.5, 0.2, 0.01), 0.0};
  for (double y : {0.0, 1e-7, -3e-4}) {
    const Eigen::VectorXd on_box = settle(slab, y), on_mesh = settle(plate, y);
    INFO("y = " << y << ": node heights on the box " << on_box.minCoeff() << "-" << on_box.maxCoeff()
                << " m, on the mesh " << on_mesh.minCoeff() << "-" << on_mesh.maxCoeff() << " m");
    CHECK(on_box.minCoeff() > top);  // on the plate, not fallen to the ground
    CHECK((on_mesh - on_box).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("the touch tests of a mesh agree with FCL's mesh-capsule collision", "[mesh]") {
  // legs (segment_within) and antennas (capsule_touches) decide a triangle's touch by the
  // exact distance along their axis; FCL, asked about the whole mesh (its BVH model and
  // GJK per triangle), agrees but within a micrometre of touching
  ObstacleSet set;
  const Shape shape = scenes::roof_mesh();
  set.add(shape);
  const auto object = make_collision_object(shape);
  auto capsule = std::make_shared<fcl::Capsuled>(1.0, 1.0);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> x(-0.08, 0.14), y(-0.08, 0.08), z(-0.01, 0.06), dir(-0.03, 0.03);
  int touching = 0, apart = 0, disagree = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3d a(x(rng), y(rng), z(rng));
    const Eigen::Vector3d b = a + Eigen::Vector3d(dir(rng), dir(rng), dir(rng));
    const double r = 0.0005;
    bool legs = false, antennas = false;
    double gap = 1e300;
    for (int id = 0; id < set.pieces(); ++id) {
      legs = legs || set.segment_within(id, a, b, r);
      antennas = antennas || set.capsule_touches(id, a, b, r);
      Eigen::Vector3d n;
      gap = std::min(gap, set.nearest_along(id, a, b, n) - r);
    }
    capsule->radius = r;
    capsule->lz = (b - a).norm();
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = 0.5 * (a + b);
    pose.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized()).toRotationMatrix();
    fcl::CollisionObjectd c(capsule, pose);
    fcl::CollisionRequestd request;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd result;
    fcl::collide(&c, object.get(), request, result);
    CHECK(legs == antennas);
    if (std::abs(gap) < 1e-6) continue;  // within a micrometre of touching: either answer
    disagree += legs != result.isCollision();
    (legs ? touching : apart) += 1;
  }
  INFO(touching << " touching, " << apart << " apart, " << disagree << " disagree");
  CHECK(disagree == 0);
  CHECK(touching > 100);
  CHECK(apart > 100);
}

TEST_CASE("bad meshes are refused, naming field and value", "[mesh][validation]") {
  World w;
  Mesh m = scenes::roof_mesh();
  m.vertices(3, 1) = std::nan("");
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.vertices[3][1]") && Contains("nan"));
  m = scenes::roof_mesh();
  m.triangles(2, 2) = 9;
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.triangles[2][2]") && Contains("[0, 8]") && Contains("9"));
  m = scenes::roof_mesh();
  m.triangles(1, 2) = -1;
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.triangles[1][2]") && Contains("-1"));
  m = scenes::roof_mesh();
  m.triangles.row(4) << 6, 7, 6;  // a corner twice
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.triangles[4]") && Contains("non-zero area"));
  m = scenes::roof_mesh();
  m.vertices.row(8) = 2 * m.vertices.row(7) - m.vertices.row(6);  // collinear corners
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.triangles[4]") && Contains("non-zero area"));
  m = scenes::roof_mesh();
  m.triangles.resize(0, 3);
  CHECK_THROWS_WITH(w.add_obstacle(m), Contains("Mesh.triangles") && Contains("at least one"));
  CHECK(w.obstacle_count() == 0);
}

TEST_CASE("a world with a mesh restores from its state and refuses another mesh's", "[mesh][determinism]") {
  auto make = [](double lift) {
    auto w = std::make_unique<World>();
    Placement no_brain;
    no_brain.brain = false;
    w->add_millipede(MillipedeParams{}, no_brain);
    Mesh m = scenes::roof_mesh();
    m.vertices.col(0).swap(m.vertices.col(1));  // the ridge across its way,
    m.vertices.col(0).array() += 0.07;          // the eaves 2 cm ahead of the head
    m.vertices.col(2).array() += lift;
    w->add_obstacle(m);
    w->add_obstacle(Sphere{Eigen::Vector3d(0.3, 0.2, 0.0), 0.02});
    return w;
  };
  auto a = make(0.0), b = make(0.0), other = make(1e-3);
  CHECK(a->obstacle_count() == 2);
  CHECK(std::get<Mesh>(a->obstacle(0)).triangles.rows() == 5);
  a->step(400);
  b->set_state(a->get_state());
  a->step(600);
  b->step(600);
  CHECK(a->get_state() == b->get_state());
  CHECK(a->millipede(0).obstacle_hits() > 0);  // it met the roof
  CHECK_THROWS_WITH(other->set_state(a->get_state()), Contains("obstacles"));
}

TEST_CASE("a closed mesh has an inside: a leg in it is seen in, as deep as it is from the surface", "[mesh]") {
  // a shell alone would let a leg that crossed its surface slide all the way in without
  // going "deeper" (its distance saturates at the surface): the forage study over rock
  // meshes found legs 7 mm inside. A closed mesh's triangles see the inside instead.
  const Box box{Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(0.05, 0.02, 0.03), 0.7};
  ObstacleSet set;
  set.add(scenes::box_mesh(box));
  set.add(scenes::roof_mesh());
  CHECK(set.closed(0));
  CHECK_FALSE(set.closed(1));  // the roof is open: a shell
  std::mt19937_64 gen(14);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p = box.center + Eigen::Vector3d(u(gen), u(gen), u(gen));
    Eigen::Vector3d n, q;
    const double sd = signed_distance(box, p, n);
    const double depth = set.inside_depth(0, p, q);
    if (sd < 0.0) {
      ++inside;
      CHECK(depth == Approx(-sd).margin(1e-12));
      CHECK((q - (p - sd * n)).norm() < 1e-9);  // the nearest surface point
    } else {
      CHECK(depth == -1.0);
    }
    CHECK(set.inside_depth(1, p, q) == -1.0);
  }
  CHECK(inside > 50);
  // a leg wholly inside: touching, and deeper the farther in
  const Eigen::Vector3d across(-std::sin(box.yaw), std::cos(box.yaw), 0.0);  // the box's thinnest way
  const Eigen::Vector3d hip = box.center + 0.018 * across, foot = box.center + 0.015 * across;  // 2 and 5 mm in
  const Eigen::Vector3d deeper_foot = box.center;                                               // 20 mm in
  double d_in = HUGE_VAL, d_deeper = HUGE_VAL;
  bool touching = false;
  int seen = 0;
  Eigen::Vector3d normal;
  for (int id = 0; id < 12; ++id) {
    double mid;
    // every triangle whose box the leg's meets sees it (not only those within reach)
    if (set.overlaps_box(id, hip.cwiseMin(foot).array() - 0.001, hip.cwiseMax(foot).array() + 0.001)) {
      CHECK_FALSE(set.apart(id, hip, foot, 0.001, mid));
      ++seen;
    }
    touching = touching || set.segment_within(id, hip, foot, 0.001);
    Eigen::Vector3d n;
    const double d = set.nearest_along(id, hip, foot, n);
    if (d < d_in) d_in = d, normal = n;
    d_deeper = std::min(d_deeper, set.nearest_along(id, hip, deeper_foot, n));
  }
  CHECK(seen > 0);
  CHECK(touching);
  CHECK(d_in == Approx(-0.005).margin(1e-12));     // the foot, 5 mm from the nearest face
  CHECK(d_deeper == Approx(-0.02).margin(1e-12));  // farther in is deeper
  CHECK((normal - across).norm() < 1e-9);           // pushed out through the nearest face
}
