#pragma once
// Scenes shared by the C++ tests and benchmarks (one place, as in Box2D's samples).

#include <cmath>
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

}  // namespace millipede::scenes
