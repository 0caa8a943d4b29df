#include "state/body.hpp"

#include <cmath>
#include <stdexcept>

namespace millipede {

BodyModel BodyModel::from_params(const MillipedeParams& p) {
  BodyModel m;
  m.n = p.segments;
  m.mass.assign(static_cast<std::size_t>(p.segments), p.segment_mass);
  m.rest_length.assign(static_cast<std::size_t>(p.segments - 1), p.segment_length);
  m.pinned.assign(static_cast<std::size_t>(p.segments), 0);
  m.k_s = p.spring_stiffness;
  m.k_d = p.spring_damping;
  m.k_b = p.bending_stiffness;
  m.radius = 0.5 * p.body_width;
  return m;
}

void BodyState::resize(int n) {
  x.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  v.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  heading.assign(static_cast<std::size_t>(n), 0.0);
}

void Loads::resize(int n) {
  const auto un = static_cast<std::size_t>(n);
  f.assign(un, Eigen::Vector3d::Zero());
  K.assign(un, Eigen::Matrix3d::Zero());
  C.assign(un, Eigen::Matrix3d::Zero());
  has.assign(un, 0);
}

void Loads::clear() { clear(static_cast<int>(f.size())); }

void Loads::clear(int n) {
  const auto un = static_cast<std::size_t>(n);
  for (std::size_t i = 0; i < un; ++i) f[i].setZero();
  for (std::size_t i = 0; i < un; ++i) {
    if (!has[i]) continue;
    K[i].setZero();
    C[i].setZero();
    has[i] = 0;
  }
}

void Loads::add_jacobian(int node, const Eigen::Matrix3d& k, const Eigen::Matrix3d& c) {
  const auto i = static_cast<std::size_t>(node);
  K[i] += k;
  C[i] += c;
  has[i] = 1;
}

int Loads::jacobian_count() const {
  int count = 0;
  for (std::uint8_t h : has) count += h;
  return count;
}

Eigen::Vector3d link_force(const BodyModel& model, const BodyState& state, int link, const LinkGeometry& g) {
  const auto l = static_cast<std::size_t>(link);
  const double stretch = g.length - model.rest_length[l];
  const double rate = g.dir.dot(state.v[l + 1] - state.v[l]);
  return (model.k_s * stretch + model.k_d * rate) * g.dir;
}

void add_link_forces(const BodyModel& model, const BodyState& state, Eigen::Vector3d* out) {
  for (int l = 0; l + 1 < model.n; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const Eigen::Vector3d f = link_force(model, state, l, link_geometry(state.x[i], state.x[i + 1]));
    out[i] += f;
    out[i + 1] -= f;
  }
}

void add_bending_forces(const BodyModel& model, const BodyState& state, Loads& loads) {
  if (model.k_b <= 0.0 || model.n < 3) return;
  // link geometry walked along the body: link k - 1 is node k's back link
  LinkGeometry a = link_geometry(state.x[0], state.x[1]);
  for (int k = 1; k + 1 < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const LinkGeometry b = link_geometry(state.x[i], state.x[i + 1]);
    if (a.length > 0.0 && b.length > 0.0) {
      const double c = a.dir.dot(b.dir);
      const double inv_a = 1.0 / a.length, inv_b = 1.0 / b.length;
      // gradients of c = a^ . b^ with respect to the links a and b
      const Eigen::Vector3d ga = (b.dir - c * a.dir) * inv_a;
      const Eigen::Vector3d gb = (a.dir - c * b.dir) * inv_b;
      // F = -dE/dx = k_b dc/dx; a = x_i - x_{i-1}, b = x_{i+1} - x_i
      loads.f[i - 1] -= model.k_b * ga;
      loads.f[i] += model.k_b * (ga - gb);
      loads.f[i + 1] += model.k_b * gb;
    }
    a = b;
  }
}

double bending_energy(const BodyModel& model, const BodyState& state) {
  double e = 0.0;
  for (int k = 1; k + 1 < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const LinkGeometry a = link_geometry(state.x[i - 1], state.x[i]);
    const LinkGeometry b = link_geometry(state.x[i], state.x[i + 1]);
    e += model.k_b * (1.0 - a.dir.dot(b.dir));
  }
  return e;
}

double spring_energy(const BodyModel& model, const BodyState& state) {
  double e = 0.0;
  for (int l = 0; l + 1 < model.n; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const double s = (state.x[i + 1] - state.x[i]).norm() - model.rest_length[i];
    e += 0.5 * model.k_s * s * s;
  }
  return e;
}

double kinetic_energy(const BodyModel& model, const BodyState& state) {
  double e = 0.0;
  for (std::size_t i = 0; i < state.v.size(); ++i) e += 0.5 * model.mass[i] * state.v[i].squaredNorm();
  return e;
}

void update_headings(const BodyModel& model, BodyState& state) {
  for (int k = 1; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d d = state.x[i - 1] - state.x[i];
    if (d.x() != 0.0 || d.y() != 0.0) state.heading[i] = std::atan2(d.y(), d.x());
  }
}

void BodyHistory::resize(int n) {
  dx.assign(static_cast<std::size_t>(std::max(n, 0)), Eigen::Vector3d::Zero());
  dv.assign(dx.size(), Eigen::Vector3d::Zero());
  valid = 0;
}

}  // namespace millipede
