#pragma once
// Scenes shared by the C++ tests and benchmarks (one place, as in Box2D's samples).

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include <millipede/millipede.hpp>

namespace millipede::scenes {

// The paper's body alone: nodes and spring-dampers, no bending stiffness, no legs.
inline MillipedeParams body_only() {
  MillipedeParams p;
  p.legs = false;
  p.bending_stiffness = 0.0;
  return p;
}

// A world with no gravity and no ground: springs alone.
inline WorldParams free_space(Integrator integrator, double dt) {
  WorldParams w;
  w.dt = dt;
  w.integrator = integrator;
  w.gravity = 0.0;
  w.ground = false;
  return w;
}

// Two nodes joined by one link, stretched by `stretch` along x, at rest.
inline Millipede& two_nodes(World& world, double k, double m, double damping, double stretch) {
  MillipedeParams p = body_only();
  p.segments = 2;
  p.segment_mass = m;
  p.spring_stiffness = k;
  p.spring_damping = damping;
  Millipede& body = world.add_millipede(p, Placement{0.0, 0.0, 0.5, 0.0});
  const double x[6] = {0.0, 0.0, 0.5, -(p.segment_length + stretch), 0.0, 0.5};
  body.set_positions(x, 6);
  return body;
}

// The explicit stability limit sqrt(m / k) of a chain [s].
inline double explicit_limit(const MillipedeParams& p = body_only()) {
  return std::sqrt(p.segment_mass / p.spring_stiffness);
}

// A chain of n nodes, in free space, with a smooth deterministic perturbation of the
// positions (amplitude `amp` [m]) and velocities so that every mode is excited.
inline Millipede& perturbed_chain(World& world, const MillipedeParams& p, double amp) {
  Millipede& body = world.add_millipede(p, Placement{0.0, 0.0, 1.0, 0.0});
  const int n = p.segments;
  std::vector<double> x(3 * n), v(3 * n, 0.0);
  for (int i = 0; i < n; ++i) {
    x[3 * i + 0] = -i * p.segment_length + amp * std::sin(1.7 * i);
    x[3 * i + 1] = amp * std::cos(2.3 * i);
    x[3 * i + 2] = 1.0 + amp * std::sin(0.9 * i + 0.3);
    v[3 * i + 0] = 0.01 * std::cos(1.1 * i);
    v[3 * i + 1] = 0.01 * std::sin(0.7 * i);
  }
  body.set_positions(x.data(), x.size());
  body.set_velocities(v.data(), v.size());
  return body;
}

// The surface of a box as a triangle mesh: 8 corners, 12 triangles (outward winding).
inline Mesh box_mesh(const Box& b) {
  Mesh m;
  m.vertices.resize(8, 3);
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  for (int v = 0; v < 8; ++v) {
    const double x = (v & 1 ? 1 : -1) * b.half_extents.x(), y = (v & 2 ? 1 : -1) * b.half_extents.y();
    const double z = (v & 4 ? 1 : -1) * b.half_extents.z();
    m.vertices.row(v) << b.center.x() + c * x - s * y, b.center.y() + s * x + c * y, b.center.z() + z;
  }
  m.triangles.resize(12, 3);
  m.triangles << 0, 2, 1, 1, 2, 3,  // bottom (z-)
      4, 5, 6, 5, 7, 6,             // top (z+)
      0, 1, 4, 1, 5, 4,             // y-
      2, 6, 3, 3, 6, 7,             // y+
      0, 4, 2, 2, 4, 6,             // x-
      1, 3, 5, 3, 7, 5;             // x+
  return m;
}

// A sphere as a geodesic mesh: an icosahedron subdivided `subdivisions` times (20 * 4^s
// triangles), its vertices on the sphere, wound outward.
inline Mesh icosphere_mesh(const Eigen::Vector3d& center, double radius, int subdivisions = 2) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto middle = [&](int i, int j) {
      const auto key = std::minmax(i, j);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(i)] + v[static_cast<std::size_t>(j)]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& [a, b, c] : t) {
      const int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
      next.insert(next.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    t = std::move(next);
  }
  Mesh m;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    m.vertices.row(static_cast<Eigen::Index>(i)) = (center + radius * v[i]).transpose();
  m.triangles.resize(static_cast<Eigen::Index>(t.size()), 3);
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.row(static_cast<Eigen::Index>(i)) << t[i][0], t[i][1], t[i][2];
  return m;
}

// An upright cylinder (axis z) as a prism of `sides` sides with its two caps: 4 * sides
// triangles.
inline Mesh prism_mesh(const Cylinder& c, int sides = 32) {
  Mesh m;
  m.vertices.resize(2 * sides + 2, 3);
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * M_PI * k / sides;
    const double x = c.center.x() + c.radius * std::cos(a), y = c.center.y() + c.radius * std::sin(a);
    m.vertices.row(k) << x, y, c.center.z() - 0.5 * c.height;
    m.vertices.row(sides + k) << x, y, c.center.z() + 0.5 * c.height;
  }
  m.vertices.row(2 * sides) << c.center.x(), c.center.y(), c.center.z() - 0.5 * c.height;
  m.vertices.row(2 * sides + 1) << c.center.x(), c.center.y(), c.center.z() + 0.5 * c.height;
  m.triangles.resize(4 * sides, 3);
  for (int k = 0; k < sides; ++k) {
    const int n = (k + 1) % sides;
    m.triangles.row(4 * k) << k, n, sides + n;
    m.triangles.row(4 * k + 1) << k, sides + n, sides + k;
    m.triangles.row(4 * k + 2) << 2 * sides, n, k;
    m.triangles.row(4 * k + 3) << 2 * sides + 1, sides + k, sides + n;
  }
  return m;
}

// A surface that is not convex: a roof of two slopes over a square, and a floating
// triangle beside it (a mesh need not be connected, nor closed).
inline Mesh roof_mesh() {
  Mesh m;
  m.vertices.resize(9, 3);
  m.vertices << -0.05, -0.05, 0.0, 0.05, -0.05, 0.0, 0.05, 0.05, 0.0, -0.05, 0.05, 0.0,  // eaves
      -0.05, 0.0, 0.04, 0.05, 0.0, 0.04,                                                  // ridge
      0.08, -0.02, 0.01, 0.12, 0.0, 0.02, 0.09, 0.04, 0.03;                               // a loose one
  m.triangles.resize(5, 3);
  m.triangles << 0, 1, 5, 0, 5, 4, 3, 4, 5, 3, 5, 2, 6, 7, 8;
  return m;
}

}  // namespace millipede::scenes
