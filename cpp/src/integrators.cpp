#include "integrators.hpp"

#include <algorithm>
#include <cmath>

#include "block_tridiagonal.hpp"

// the hot kernels below are small and called once per node: inline them always
#if defined(__GNUC__) || defined(__clang__)
#define MILLIPEDE_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define MILLIPEDE_ALWAYS_INLINE inline
#endif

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
  ldir.assign(links, Eigen::Vector3d::UnitX());
  lalpha.assign(links, 0.0);
  lbeta.assign(links, 0.0);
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

namespace {

// Inverse of a symmetric 3x3 block by cofactors (one division); false if not positive
// definite enough to invert safely.
MILLIPEDE_ALWAYS_INLINE bool invert_symmetric3(const Eigen::Matrix3d& a, Eigen::Matrix3d& inv) {
  const double c00 = a(1, 1) * a(2, 2) - a(1, 2) * a(1, 2);
  const double c01 = a(0, 2) * a(1, 2) - a(0, 1) * a(2, 2);
  const double c02 = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  const double det = a(0, 0) * c00 + a(0, 1) * c01 + a(0, 2) * c02;
  const double scale = a(0, 0) + a(1, 1) + a(2, 2);
  if (!(det > 1e-14 * scale * scale * scale) || !std::isfinite(det)) return false;
  const double r = 1.0 / det;
  inv(0, 0) = c00 * r;
  inv(0, 1) = inv(1, 0) = c01 * r;
  inv(0, 2) = inv(2, 0) = c02 * r;
  inv(1, 1) = (a(0, 0) * a(2, 2) - a(0, 2) * a(0, 2)) * r;
  inv(1, 2) = inv(2, 1) = (a(0, 2) * a(0, 1) - a(0, 0) * a(1, 2)) * r;
  inv(2, 2) = (a(0, 0) * a(1, 1) - a(0, 1) * a(0, 1)) * r;
  return true;
}

// Assembles link l into the system: its off-diagonal block is -B_l, and B_l is added to
// the diagonal blocks l and l+1. With P = d^ d^T and t = max(0, 1 - L/l):
//   Ks = df_l/dx_{l+1} = k_s [P + t (I - P)] = k_s [(1 - t) P + t I]
//   B  = dt k_d P + dt^2 Ks = alpha P + beta I
// B is kept in that form (d^, alpha, beta in ws.ldir, ws.lalpha, ws.lbeta) so that every
// product with it is a rank-one update; the full block goes to ws.off only if asked.
MILLIPEDE_ALWAYS_INLINE void assemble_link(const BodyModel& model, const BodyState& state, double dt, int l, Workspace& ws,
                          bool full_block) {
  const auto i = static_cast<std::size_t>(l);
  const double dt2 = dt * dt;
  const LinkGeometry g = link_geometry(state.x[i], state.x[i + 1]);
  const Eigen::Vector3d dv = state.v[i + 1] - state.v[i];
  const double rate = g.dir.dot(dv);
  const double rest = model.rest_length[i];
  const double f = model.k_s * (g.length - rest) + model.k_d * rate;  // along d^, on node l
  const double t = g.length > 0.0 ? std::max(0.0, 1.0 - rest / g.length) : 0.0;  // clamped: SPD
  const double alpha = dt * model.k_d + dt2 * model.k_s * (1.0 - t);
  const double beta = dt2 * model.k_s * t;
  Eigen::Matrix3d B = alpha * (g.dir * g.dir.transpose());
  B.diagonal().array() += beta;
  ws.diag[i] += B;
  ws.diag[i + 1] += B;
  ws.ldir[i] = g.dir;
  ws.lalpha[i] = alpha;
  ws.lbeta[i] = beta;
  if (full_block) ws.off[i] = -B;
  // dt (f + dt (df/dx) v): (df/dx v)_l = Ks (v_{l+1} - v_l) = -(df/dx v)_{l+1}
  const Eigen::Vector3d kv = (dt2 * model.k_s) * ((1.0 - t) * rate * g.dir + t * dv);
  const Eigen::Vector3d r = (dt * f) * g.dir + kv;
  ws.rhs[i] += r;
  ws.rhs[i + 1] -= r;
}

// Node i's diagonal block and right-hand side before the links: mass and external loads.
MILLIPEDE_ALWAYS_INLINE void assemble_node(const BodyModel& model, const Loads& loads, double dt,
                                           const BodyState& state, std::size_t i, Workspace& ws) {
  if (loads.has[i]) {
    ws.diag[i] = dt * loads.C[i] + (dt * dt) * loads.K[i];
    ws.diag[i].diagonal().array() += model.mass[i];
    ws.rhs[i] = dt * loads.f[i] - (dt * dt) * (loads.K[i] * state.v[i]);
  } else {
    ws.diag[i] = model.mass[i] * Eigen::Matrix3d::Identity();
    ws.rhs[i] = dt * loads.f[i];
  }
}

// The diagonal blocks and right-hand side before the links: mass and external loads.
inline void assemble_nodes(const BodyModel& model, const Loads& loads, double dt, const BodyState& state,
                           Workspace& ws) {
  for (int k = 0; k < model.n; ++k) assemble_node(model, loads, dt, state, static_cast<std::size_t>(k), ws);
}

}  // namespace

void assemble_implicit(const BodyModel& model, const Loads& loads, double dt, const BodyState& state,
                       Workspace& ws) {
  assemble_nodes(model, loads, dt, state, ws);
  for (int l = 0; l + 1 < model.n; ++l) assemble_link(model, state, dt, l, ws, true);
  // pinned nodes: dv = 0, decoupled from their neighbours
  for (int k = 0; k < model.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!model.pinned[i]) continue;
    ws.diag[i].setIdentity();
    ws.rhs[i].setZero();
    if (k > 0) ws.off[i - 1].setZero();
    if (k + 1 < model.n) ws.off[i].setZero();
  }
}

bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws) {
  // The same system as assemble_implicit, solved by symmetric block elimination fused
  // with the assembly: link k is assembled just before node k is eliminated, so the
  // (independent) assembly work overlaps the serial dependency chain of the
  // elimination. The off-diagonal blocks are -B_k with B_k = alpha_k P_k + beta_k I.
  // With G_k = S_k^{-1} B_k and u_k = S_k^{-1} y_k:
  //   S_0 = D_0,  S_k = D_k - B_{k-1} G_{k-1},  y_k = r_k + B_{k-1} u_{k-1}
  //   x_{n-1} = u_{n-1},  x_k = u_k + G_k x_{k+1}
  // (signs: the off-diagonal block is -B). ws.diag[k] ends as G_k, ws.rhs[k] as x_k.
  const int n = model.n;
  if (n > 0) assemble_node(model, loads, dt, state, 0, ws);
  Eigen::Matrix3d inv;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k + 1 < n) {
      assemble_node(model, loads, dt, state, i + 1, ws);  // before link k adds to it
      assemble_link(model, state, dt, k, ws, false);
      // a pinned end: dv = 0 there, so the link no longer couples the two nodes
      if (model.pinned[i] || model.pinned[i + 1]) ws.lalpha[i] = ws.lbeta[i] = 0.0;
    }
    if (model.pinned[i]) {
      ws.diag[i].setIdentity();
      ws.rhs[i].setZero();
    }
    if (k > 0) {
      // B G = alpha d (d^T G) + beta G;  B u = alpha d (d . u) + beta u
      const Eigen::Vector3d& d = ws.ldir[i - 1];
      const double alpha = ws.lalpha[i - 1], beta = ws.lbeta[i - 1];
      const Eigen::RowVector3d dG = d.transpose() * ws.diag[i - 1];
      ws.diag[i].noalias() -= (alpha * d) * dG;
      ws.diag[i] -= beta * ws.diag[i - 1];
      ws.rhs[i] += (alpha * d.dot(ws.rhs[i - 1])) * d + beta * ws.rhs[i - 1];
    }
    if (!invert_symmetric3(ws.diag[i], inv)) return false;
    ws.rhs[i] = inv * ws.rhs[i];
    if (k + 1 < n) {
      // G = S^{-1} B = alpha (S^{-1} d) d^T + beta S^{-1}
      const Eigen::Vector3d& d = ws.ldir[i];
      const Eigen::Vector3d sd = inv * d;
      ws.diag[i].noalias() = (ws.lalpha[i] * sd) * d.transpose();
      ws.diag[i] += ws.lbeta[i] * inv;
    }
  }
  // back substitution, and the update in the same pass (dv_k needs only dv_{k+1})
  for (int k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (k + 1 < n) ws.rhs[i].noalias() += ws.diag[i] * ws.rhs[i + 1];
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
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!loads.has[i]) continue;
    const Eigen::Vector3d kd = loads.K[i].diagonal();
    const Eigen::Vector3d cd = loads.C[i].diagonal();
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
