#include "integrators.hpp"

#include <algorithm>

#include "block_tridiagonal.hpp"

namespace millipede {

void Workspace::resize(int n) {
  const auto un = static_cast<std::size_t>(n);
  const auto links = static_cast<std::size_t>(std::max(n - 1, 0));
  force.assign(un, Eigen::Vector3d::Zero());
  diag.assign(un, Eigen::Matrix3d::Zero());
  off.assign(links, Eigen::Matrix3d::Zero());
  rhs.assign(un, Eigen::Vector3d::Zero());
  sdiag.assign(un, Eigen::Vector3d::Zero());
  soff.assign(links, 0.0);
}

namespace {

// force <- link forces + external forces
void total_force(const BodyModel& model, const Loads& loads, const BodyState& state, Workspace& ws) {
  std::copy(loads.f.begin(), loads.f.end(), ws.force.begin());
  add_link_forces(model, state, ws.force.data());
}

}  // namespace

bool step_explicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                   Workspace& ws) {
  total_force(model, loads, state, ws);
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (model.pinned[i]) continue;
    state.v[i] += (dt / model.mass[i]) * ws.force[i];
    state.x[i] += dt * state.v[i];
  }
  return true;
}

void assemble_implicit(const BodyModel& model, const Loads& loads, double dt,
                       const BodyState& state, Workspace& ws) {
  const int n = model.n;
  const double dt2 = dt * dt;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ws.diag[i] = model.mass[i] * Eigen::Matrix3d::Identity();
    ws.rhs[i] = dt * loads.f[i];
  }
  // links: forces, stiffness and damping blocks
  for (int l = 0; l + 1 < n; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const LinkGeometry g = link_geometry(state.x[i], state.x[i + 1]);
    const Eigen::Vector3d f = link_force(model, state, l, g);
    const Eigen::Matrix3d P = g.dir * g.dir.transpose();
    const double transverse =
        g.length > 0.0 ? std::max(0.0, 1.0 - model.rest_length[i] / g.length) : 0.0;
    const Eigen::Matrix3d Ks =
        model.k_s * (P + transverse * (Eigen::Matrix3d::Identity() - P));  // df_i/dx_j
    const Eigen::Matrix3d B = dt * model.k_d * P + dt2 * Ks;
    ws.diag[i] += B;
    ws.diag[i + 1] += B;
    ws.off[i] = -B;
    // dt (f + dt (df/dx) v): (df/dx v)_i = Ks (v_j - v_i), (df/dx v)_j = Ks (v_i - v_j)
    const Eigen::Vector3d kv = dt2 * (Ks * (state.v[i + 1] - state.v[i]));
    ws.rhs[i] += dt * f + kv;
    ws.rhs[i + 1] += -dt * f - kv;
  }
  // external loads' Jacobians on the diagonal
  for (const LoadJacobian& e : loads.jac) {
    const auto i = static_cast<std::size_t>(e.node);
    ws.diag[i] += dt * e.C + dt2 * e.K;
    ws.rhs[i] -= dt2 * (e.K * state.v[i]);
  }
  // pinned nodes: dv = 0, decoupled from their neighbours
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!model.pinned[i]) continue;
    ws.diag[i].setIdentity();
    ws.rhs[i].setZero();
    if (k > 0) ws.off[i - 1].setZero();
    if (k + 1 < n) ws.off[i].setZero();
  }
}

bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                   Workspace& ws) {
  assemble_implicit(model, loads, dt, state, ws);
  // the matrix is symmetric: lower and upper blocks are the same
  if (!solve_block_tridiagonal(model.n, ws.off.data(), ws.diag.data(), ws.off.data(), ws.rhs.data())) {
    return false;
  }
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (model.pinned[i]) continue;
    state.v[i] += ws.rhs[i];
    state.x[i] += dt * state.v[i];
  }
  return true;
}

void assemble_implicit_scalar(const BodyModel& model, const Loads& loads, double dt,
                              const BodyState& state, Workspace& ws) {
  const int n = model.n;
  const double dt2 = dt * dt;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ws.sdiag[i].setConstant(model.mass[i]);
    ws.rhs[i] = model.mass[i] * dt * state.v[i] + dt2 * loads.f[i];
  }
  // links: f = a d with a = k_s (1 - L/l) + k_d ldot / l, frozen at t (paper eq. 11)
  for (int l = 0; l + 1 < n; ++l) {
    const auto i = static_cast<std::size_t>(l);
    const LinkGeometry g = link_geometry(state.x[i], state.x[i + 1]);
    double a = 0.0;
    if (g.length > 0.0) {
      const double rate = g.dir.dot(state.v[i + 1] - state.v[i]);
      a = model.k_s * (1.0 - model.rest_length[i] / g.length) + model.k_d * rate / g.length;
    }
    const Eigen::Vector3d f = a * (state.x[i + 1] - state.x[i]);  // on node i
    ws.sdiag[i].array() += dt2 * a;
    ws.sdiag[i + 1].array() += dt2 * a;
    ws.soff[i] = -dt2 * a;
    ws.rhs[i] += dt2 * f;
    ws.rhs[i + 1] -= dt2 * f;
  }
  // external loads, implicit along each axis (the diagonal of K and C)
  for (const LoadJacobian& e : loads.jac) {
    const auto i = static_cast<std::size_t>(e.node);
    const Eigen::Vector3d kd = e.K.diagonal();
    const Eigen::Vector3d cd = e.C.diagonal();
    ws.sdiag[i] += dt2 * kd + dt * cd;
    ws.rhs[i] += dt2 * cd.cwiseProduct(state.v[i]);
  }
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!model.pinned[i]) continue;
    ws.sdiag[i].setOnes();
    ws.rhs[i].setZero();
    if (k > 0) ws.soff[i - 1] = 0.0;
    if (k + 1 < n) ws.soff[i] = 0.0;
  }
}

bool step_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, BodyState& state,
                          Workspace& ws) {
  assemble_implicit_scalar(model, loads, dt, state, ws);
  if (!solve_tridiagonal3(model.n, ws.soff.data(), ws.sdiag.data(), ws.soff.data(), ws.rhs.data())) {
    return false;
  }
  const double inv_dt = 1.0 / dt;
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (model.pinned[i]) continue;
    state.x[i] += ws.rhs[i];
    state.v[i] = inv_dt * ws.rhs[i];
  }
  return true;
}

}  // namespace millipede
