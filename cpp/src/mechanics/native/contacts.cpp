#include "mechanics/native/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace millipede {

void add_gravity(const BodyModel& model, double gravity, Loads& loads) {
  for (int i = 0; i < model.n; ++i) {
    loads.f[static_cast<std::size_t>(i)].z() -= model.mass[static_cast<std::size_t>(i)] * gravity;
  }
}

void start_loads(const BodyModel& model, double gravity, Loads& loads) {
  loads.clear(model.n);
  for (int i = 0; i < model.n; ++i) {
    loads.f[static_cast<std::size_t>(i)].z() = -model.mass[static_cast<std::size_t>(i)] * gravity;
  }
}

namespace {

// add_ground_contacts on a plane (no height field): the same formulas with n = +z written
// out, so that each product with a zero component of n (and each zero block of n n^T) is
// not computed: the same numbers (benchmarks/state_hashes.py), a third of the work.
void add_plane_contacts(const GroundModel& ground, const BodyModel& model, const BodyState& state, double dt,
                        bool is_explicit, Loads& loads) {
  const double h = ground.height;
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& x = state.x[i];
    const Eigen::Vector3d& v = state.v[i];
    const double depth = model.radius - (x.z() - h);
    if (depth < -model.radius) continue;  // far above
    const double vn = v.z();
    const double fn = ground.stiffness * depth - ground.damping * vn;
    double normal = 0.0;
    Eigen::Vector3d& f = loads.f[i];
    if (is_explicit) {
      if (depth <= 0.0 || fn <= 0.0) continue;
      normal = fn;
    } else {
      const double vn_free = vn + dt * f.z() / model.mass[i];
      if (depth - dt * vn_free <= 0.0) continue;
      const double m = model.mass[i];
      const double vn_end =
          (m * vn + dt * (f.z() + ground.stiffness * depth)) / (m + dt * ground.damping + dt * dt * ground.stiffness);
      normal = std::max(0.0, ground.stiffness * (depth - dt * vn_end) - ground.damping * vn_end);
    }
    f.z() += fn;
    Eigen::Matrix3d& K = loads.K[i];
    Eigen::Matrix3d& C = loads.C[i];
    K(2, 2) += ground.stiffness;
    C(2, 2) += ground.damping;
    if (ground.friction > 0.0) {
      double ct = ground.friction * normal / std::max(std::sqrt(v.x() * v.x() + v.y() * v.y()), ground.slip_speed);
      if (is_explicit) ct = std::min(ct, model.mass[i] / dt);
      f.x() -= ct * v.x();
      f.y() -= ct * v.y();
      C(0, 0) += ct;
      C(1, 1) += ct;
    }
    loads.has[i] = 1;
  }
}

}  // namespace

void add_ground_contacts(const GroundModel& ground, const BodyModel& model, const BodyState& state, double dt,
                         bool is_explicit, Loads& loads) {
  if (!ground.enabled) return;
  if (!ground.has_field()) {
    add_plane_contacts(ground, model, state, dt, is_explicit, loads);
    return;
  }
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& x = state.x[i];
    const double h = ground.height_at(x.x(), x.y());
    // the ground as its tangent plane under the node: depth of the sphere along the normal
    const Eigen::Vector3d n = ground.has_field() ? ground.normal_at(x.x(), x.y()) : Eigen::Vector3d::UnitZ();
    const double depth = model.radius - (x.z() - h) * n.z();
    if (depth < -model.radius) continue;  // far above
    const double vn = state.v[i].dot(n);
    const double fn = ground.stiffness * depth - ground.damping * vn;
    double normal = 0.0;  // normal force taken for friction [N]
    if (is_explicit) {
      // explicit: the contact acts while the node is in it and is pushed out
      if (depth <= 0.0 || fn <= 0.0) continue;
      normal = fn;
    } else {
      // implicit: the contact acts in a step at whose end the node would be in it
      // (depth predicted from v and the loads already on the node, gravity). The force
      // is then evaluated, linearised, at the end of the step, where the depth is
      // positive: the penalty does its (negative) work during the step in which the node
      // strikes, rather than appearing, already compressed, one step later and giving the
      // energy back.
      const double vn_free = vn + dt * loads.f[i].dot(n) / model.mass[i];
      const double predicted = depth - dt * vn_free;
      if (predicted <= 0.0) continue;
      // normal force for friction: the end-of-step force of this node's contact alone,
      // solved implicitly in 1D (m g at rest, the impact force when striking)
      const double m = model.mass[i];
      const double vn_end = (m * vn + dt * (loads.f[i].dot(n) + ground.stiffness * depth)) /
                            (m + dt * ground.damping + dt * dt * ground.stiffness);
      normal = std::max(0.0, ground.stiffness * (depth - dt * vn_end) - ground.damping * vn_end);
    }
    const Eigen::Matrix3d P = n * n.transpose();
    Eigen::Matrix3d K = ground.stiffness * P;
    Eigen::Matrix3d C = ground.damping * P;
    loads.f[i] += fn * n;
    // tangential: regularised Coulomb friction, linearised as a damper
    if (ground.friction > 0.0) {
      const Eigen::Vector3d vt = state.v[i] - vn * n;
      double ct = ground.friction * normal / std::max(vt.norm(), ground.slip_speed);
      if (is_explicit) ct = std::min(ct, model.mass[i] / dt);
      loads.f[i] -= ct * vt;
      C += ct * (Eigen::Matrix3d::Identity() - P);
    }
    loads.add_jacobian(k, K, C);
  }
}

double ground_energy(const GroundModel& ground, const BodyModel& model, const BodyState& state) {
  if (!ground.enabled) return 0.0;
  double e = 0.0;
  for (int k = 0; k < model.n; ++k) {
    const Eigen::Vector3d& x = state.x[static_cast<std::size_t>(k)];
    const double depth = ground.height_at(x.x(), x.y()) + model.radius - x.z();
    if (depth > 0.0) e += 0.5 * ground.stiffness * depth * depth;
  }
  return e;
}

}  // namespace millipede
