#pragma once
// The body: mass nodes joined by spring-dampers (MODEL.md section 1).
//
// Three kinds of data, kept apart (as MuJoCo keeps mjModel and mjData apart):
//   BodyModel  what the body is: masses, rest lengths, stiffness; fixed after creation
//   BodyState  what changes on a step: positions, velocities, headings (and nothing else:
//              it is exactly what get_state serialises for a body)
//   Loads      the external loads of this step (gravity, contacts, later the legs), each
//              with its linearisation, which the implicit integrators fold into their
//              system matrix so that stiff contacts stay stable
// Link l joins node l and node l + 1 (l = 0..N-2); node 0 is the head.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "millipede/params.hpp"

namespace millipede {

struct BodyModel {
  int n = 0;                         // number of nodes N
  std::vector<double> mass;          // node masses [kg] (N)
  std::vector<double> rest_length;   // link rest lengths [m] (N-1)
  std::vector<std::uint8_t> pinned;  // 1 = node does not move (N)
  double k_s = 0.0;                  // link stiffness [N/m]
  double k_d = 0.0;                  // link damping [N s/m]
  double k_b = 0.0;                  // bending stiffness at interior nodes [N m]
  double radius = 0.0;               // contact radius of a node [m]

  static BodyModel from_params(const MillipedeParams& p);
};

struct BodyState {
  std::vector<Eigen::Vector3d> x;  // node positions [m] (N)
  std::vector<Eigen::Vector3d> v;  // node velocities [m/s] (N)
  std::vector<double> heading;     // section headings [rad] (N)

  void resize(int n);
};

// What bdf2 remembers of the last step (empty under the other integrators): the
// increments x(t) - x(t - dt) and v(t) - v(t - dt) of every node, and whether they are
// there (0 after placement or after positions, velocities or pins were set).
struct BodyHistory {
  std::vector<Eigen::Vector3d> dx;  // [m] (N, or 0)
  std::vector<Eigen::Vector3d> dv;  // [m/s] (N, or 0)
  std::uint8_t valid = 0;

  void resize(int n);
};

// External loads on the nodes at time t and their linearisation around the state at t:
//   f_i(x + dx, v + dv) ~= f_i - K_i dx_i - C_i dv_i
// K_i and C_i are symmetric positive semi-definite 3x3 blocks of node i alone (a load that
// couples nodes enters only through its diagonal blocks, so the system stays
// block-tridiagonal). They are dense per node (at 2 x 72 bytes a node, cheaper to clear and
// to read than a sparse list, and nothing to size): `has[i]` says whether node i carries
// any, so that the integrators skip the others.
struct Loads {
  std::vector<Eigen::Vector3d> f;   // force [N] (N)
  std::vector<Eigen::Matrix3d> K;   // stiffness -df/dx [N/m] (N)
  std::vector<Eigen::Matrix3d> C;   // damping -df/dv [N s/m] (N)
  std::vector<std::uint8_t> has;    // 1 = node i carries a Jacobian this step (N)

  void resize(int n);
  // Zero forces, no Jacobians (of the first n nodes: a longer Loads can serve a shorter body).
  void clear();
  void clear(int n);
  // Adds K and C to node's blocks.
  void add_jacobian(int node, const Eigen::Matrix3d& K, const Eigen::Matrix3d& C);
  // Number of nodes that carry a Jacobian.
  int jacobian_count() const;
};

// Geometry of one link: d = x_{l+1} - x_l, length, unit direction.
struct LinkGeometry {
  Eigen::Vector3d dir;  // unit vector from node l to node l+1
  double length;        // current length [m]
};

inline LinkGeometry link_geometry(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l = d.norm();
  // a zero-length link has no direction: any unit vector keeps the force finite
  if (!(l > 0.0)) return {Eigen::Vector3d::UnitX(), l};
  return {d * (1.0 / l), l};  // one division, not three
}

// Force of link l on node l (the force on node l + 1 is its negative):
//   k_s (l - L) d^  +  k_d ((v_{l+1} - v_l) . d^) d^
Eigen::Vector3d link_force(const BodyModel& model, const BodyState& state, int link, const LinkGeometry& g);

// Sum of link forces on every node, added to out (N).
void add_link_forces(const BodyModel& model, const BodyState& state, Eigen::Vector3d* out);

// Bending forces of the interior nodes, added to loads.f: energy k_b (1 - a^ . b^) at node
// i, with a, b its back and front links. explicit, implicit_scalar and implicit (by
// default) take this force explicitly, stable while dt^2 16 k_b / L^2 < 4 m (dt < about
// 5 ms at the defaults); implicit with WorldParams::implicit_bending and bdf2 add its
// Gauss-Newton Jacobian, which couples three nodes, to their system (a block-pentadiagonal
// solve, integrators.hpp; its diagonal blocks alone would resist the body's smooth, rigid
// motions too, which costs more accuracy than it buys: docs/MODEL.md 1b). The Bullet
// backend applies this force too.
void add_bending_forces(const BodyModel& model, const BodyState& state, Loads& loads);
// Bending energy sum k_b (1 - a^ . b^) [J].
double bending_energy(const BodyModel& model, const BodyState& state);

// Spring energy sum k_s (l - L)^2 / 2 [J].
double spring_energy(const BodyModel& model, const BodyState& state);
// Kinetic energy sum m |v|^2 / 2 [J].
double kinetic_energy(const BodyModel& model, const BodyState& state);

// Headings: the head keeps its own, every other section takes that of its front link
// (x_{i-1} - x_i), as sections do in swing (MODEL.md 4).
void update_headings(const BodyModel& model, BodyState& state);

}  // namespace millipede
