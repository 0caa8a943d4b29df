#include "contacts.hpp"

#include <algorithm>
#include <cmath>

namespace millipede {

GroundModel GroundModel::from_params(const WorldParams& p) {
  GroundModel g;
  g.enabled = p.ground;
  g.height = p.ground_height;
  g.stiffness = p.ground_stiffness;
  g.damping = p.ground_damping;
  g.friction = p.ground_friction;
  g.slip_speed = p.friction_slip_speed;
  return g;
}

void add_gravity(const BodyModel& model, double gravity, Loads& loads) {
  for (int i = 0; i < model.n; ++i) {
    loads.f[static_cast<std::size_t>(i)].z() -= model.mass[static_cast<std::size_t>(i)] * gravity;
  }
}

void start_loads(const BodyModel& model, double gravity, Loads& loads) {
  for (int i = 0; i < model.n; ++i) {
    loads.f[static_cast<std::size_t>(i)] = Eigen::Vector3d(0.0, 0.0, -model.mass[static_cast<std::size_t>(i)] * gravity);
  }
  loads.jac.clear();
}

void add_ground_contacts(const GroundModel& ground, const BodyModel& model, const BodyState& state,
                         double dt, bool is_explicit, Loads& loads) {
  if (!ground.enabled) return;
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double depth = ground.depth(state.x[i].z(), model.radius);
    const double vn = state.v[i].z();
    const double fn = ground.stiffness * depth - ground.damping * vn;
    double normal = 0.0;  // normal force taken for friction [N]
    if (is_explicit) {
      // explicit: the contact acts while the node is in it and is pushed out
      if (depth <= 0.0 || fn <= 0.0) continue;
      normal = fn;
    } else {
      // implicit: the contact acts in a step at whose end the node would be in it
      // (depth predicted from v and the loads already on the node, gravity). The force is then evaluated, linearised, at the end of
      // the step, where the depth is positive: the penalty does its (negative) work
      // during the step in which the node strikes, rather than appearing, already
      // compressed, one step later and giving the energy back.
      const double vn_free = vn + dt * loads.f[i].z() / model.mass[i];
      const double predicted = depth - dt * vn_free;
      if (predicted <= 0.0) continue;
      // normal force for friction: the end-of-step force of this node's contact alone,
      // solved implicitly in 1D (m g at rest, the impact force when striking)
      const double m = model.mass[i];
      const double vn_end = (m * vn + dt * (loads.f[i].z() + ground.stiffness * depth)) /
                            (m + dt * ground.damping + dt * dt * ground.stiffness);
      normal = std::max(0.0, ground.stiffness * (depth - dt * vn_end) - ground.damping * vn_end);
    }
    Eigen::Matrix3d K = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    loads.f[i].z() += fn;
    K(2, 2) = ground.stiffness;
    C(2, 2) = ground.damping;
    // tangential: regularised Coulomb friction, linearised as a damper
    if (ground.friction > 0.0) {
      const Eigen::Vector2d vt(state.v[i].x(), state.v[i].y());
      double ct = ground.friction * normal / std::max(vt.norm(), ground.slip_speed);
      if (is_explicit) ct = std::min(ct, model.mass[i] / dt);
      loads.f[i].x() -= ct * vt.x();
      loads.f[i].y() -= ct * vt.y();
      C(0, 0) = ct;
      C(1, 1) = ct;
    }
    loads.add_jacobian(k, K, C);
  }
}

double ground_energy(const GroundModel& ground, const BodyModel& model, const BodyState& state) {
  if (!ground.enabled) return 0.0;
  double e = 0.0;
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double depth = ground.depth(state.x[i].z(), model.radius);
    if (depth > 0.0) e += 0.5 * ground.stiffness * depth * depth;
  }
  return e;
}

}  // namespace millipede
