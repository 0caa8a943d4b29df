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
  winv.assign(un, std::array<double, 6>{});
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

// Link l linearised: its off-diagonal block is -B_l, and B_l is added to the diagonal
// blocks l and l+1. With P = d^ d^T and t = max(0, 1 - L/l):
//   Ks = df_l/dx_{l+1} = k_s [P + t (I - P)] = k_s [(1 - t) P + t I]
//   B  = dt k_d P + dt^2 Ks = alpha P + beta I
// (step_implicit keeps B in that form: every product with it is a rank-one update), and
// r = dt (f + dt (df/dx) v) on node l (its negative on node l+1), where
// (df/dx v)_l = Ks (v_{l+1} - v_l).
struct LinkTerms {
  Eigen::Vector3d dir;  // d^
  double alpha, beta;   // B = alpha d^d^T + beta I
  Eigen::Vector3d r;    // right-hand side on node l
};

MILLIPEDE_ALWAYS_INLINE LinkTerms link_terms(const BodyModel& model, const BodyState& state, double dt, std::size_t i) {
  const double dt2 = dt * dt;
  const LinkGeometry g = link_geometry(state.x[i], state.x[i + 1]);
  const Eigen::Vector3d dv = state.v[i + 1] - state.v[i];
  const double rate = g.dir.dot(dv);
  const double rest = model.rest_length[i];
  const double f = model.k_s * (g.length - rest) + model.k_d * rate;  // along d^, on node l
  const double t = g.length > 0.0 ? std::max(0.0, 1.0 - rest / g.length) : 0.0;  // clamped: SPD
  return {g.dir, dt * model.k_d + dt2 * model.k_s * (1.0 - t), dt2 * model.k_s * t,
          (dt * f + dt2 * model.k_s * (1.0 - t) * rate) * g.dir + (dt2 * model.k_s * t) * dv};
}

// Assembles link l into the full block system (ws.diag, ws.off, ws.rhs).
inline void assemble_link(const BodyModel& model, const BodyState& state, double dt, int l, Workspace& ws) {
  const auto i = static_cast<std::size_t>(l);
  const LinkTerms lt = link_terms(model, state, dt, i);
  Eigen::Matrix3d B = lt.alpha * (lt.dir * lt.dir.transpose());
  B.diagonal().array() += lt.beta;
  ws.diag[i] += B;
  ws.diag[i + 1] += B;
  ws.off[i] = -B;
  ws.rhs[i] += lt.r;
  ws.rhs[i + 1] -= lt.r;
}

// Node i's diagonal block and right-hand side before the links: mass and external loads.
inline void assemble_node(const BodyModel& model, const Loads& loads, double dt,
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
  for (int l = 0; l + 1 < model.n; ++l) assemble_link(model, state, dt, l, ws);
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

namespace {

// A symmetric 3x3 matrix by its upper triangle: xx xy xz yy yz zz.
using Sym = std::array<double, 6>;

// W = S^{-1} by cofactors (one division); false if S is not positive definite enough.
MILLIPEDE_ALWAYS_INLINE bool invert_sym(const Sym& a, Sym& w) {
  const double c00 = a[3] * a[5] - a[4] * a[4];
  const double c01 = a[2] * a[4] - a[1] * a[5];
  const double c02 = a[1] * a[4] - a[2] * a[3];
  const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
  const double scale = a[0] + a[3] + a[5];
  if (!(det > 1e-14 * scale * scale * scale) || !std::isfinite(det)) return false;
  const double r = 1.0 / det;
  w[0] = c00 * r;
  w[1] = c01 * r;
  w[2] = c02 * r;
  w[3] = (a[0] * a[5] - a[2] * a[2]) * r;
  w[4] = (a[2] * a[1] - a[0] * a[4]) * r;
  w[5] = (a[0] * a[3] - a[1] * a[1]) * r;
  return true;
}

MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d mul(const Sym& w, const Eigen::Vector3d& x) {
  return {w[0] * x.x() + w[1] * x.y() + w[2] * x.z(), w[1] * x.x() + w[3] * x.y() + w[4] * x.z(),
          w[2] * x.x() + w[4] * x.y() + w[5] * x.z()};
}

// a += c (alpha d d^T + beta I)
MILLIPEDE_ALWAYS_INLINE void add_link_block(Sym& a, const Eigen::Vector3d& d, double alpha, double beta) {
  a[0] += alpha * d.x() * d.x() + beta;
  a[1] += alpha * d.x() * d.y();
  a[2] += alpha * d.x() * d.z();
  a[3] += alpha * d.y() * d.y() + beta;
  a[4] += alpha * d.y() * d.z();
  a[5] += alpha * d.z() * d.z() + beta;
}

}  // namespace

bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws) {
  // The system of assemble_implicit, solved by symmetric block elimination fused with the
  // assembly, every block symmetric (6 numbers). The off-diagonal blocks are -B_k with
  // B_k = alpha_k P_k + beta_k I, P_k = d_k d_k^T. With W_k = S_k^{-1}:
  //   S_0 = D_0,  S_k = D_k - B_{k-1} W_{k-1} B_{k-1},  y_k = r_k + B_{k-1} u_{k-1},  u_k = W_k y_k
  //   x_{n-1} = u_{n-1},  x_k = u_k + W_k B_k x_{k+1}
  // and, with w = W d and s = d . w,
  //   B W B = alpha^2 s d d^T + alpha beta (d w^T + w d^T) + beta^2 W.
  // ws.rhs[k] holds r_k, then u_k, then x_k = dv_k.
  const int n = model.n;
  const double dt2 = dt * dt;
  // node k's own diagonal block and right-hand side: mass and external loads
  auto node_block = [&](std::size_t i, Sym& a) {
    const double m = model.mass[i];
    if (loads.has[i]) {
      const Eigen::Matrix3d& K = loads.K[i];
      const Eigen::Matrix3d& C = loads.C[i];
      a = {m + dt * C(0, 0) + dt2 * K(0, 0), dt * C(0, 1) + dt2 * K(0, 1), dt * C(0, 2) + dt2 * K(0, 2),
           m + dt * C(1, 1) + dt2 * K(1, 1), dt * C(1, 2) + dt2 * K(1, 2), m + dt * C(2, 2) + dt2 * K(2, 2)};
      ws.rhs[i] += dt * loads.f[i] - dt2 * (K * state.v[i]);
    } else {
      a = {m, 0.0, 0.0, m, 0.0, m};
      ws.rhs[i] += dt * loads.f[i];
    }
  };
  for (int k = 0; k < n; ++k) ws.rhs[static_cast<std::size_t>(k)].setZero();
  Sym a{}, next{};  // S_k being built, and D_{k+1}'s part so far
  if (n > 0) node_block(0, a);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k + 1 < n) {
      node_block(i + 1, next);
      // link k: B into both diagonal blocks, its force into both right-hand sides
      const LinkTerms lt = link_terms(model, state, dt, i);
      add_link_block(a, lt.dir, lt.alpha, lt.beta);
      add_link_block(next, lt.dir, lt.alpha, lt.beta);
      ws.rhs[i] += lt.r;
      ws.rhs[i + 1] -= lt.r;
      ws.ldir[i] = lt.dir;
      // a pinned end: dv = 0 there, so the link no longer couples the two nodes
      const bool decoupled = model.pinned[i] || model.pinned[i + 1];
      ws.lalpha[i] = decoupled ? 0.0 : lt.alpha;
      ws.lbeta[i] = decoupled ? 0.0 : lt.beta;
    }
    if (model.pinned[i]) {
      a = {1.0, 0.0, 0.0, 1.0, 0.0, 1.0};
      ws.rhs[i].setZero();
    } else if (k > 0) {
      // eliminate node k - 1
      const Eigen::Vector3d& d = ws.ldir[i - 1];
      const double al = ws.lalpha[i - 1], be = ws.lbeta[i - 1];
      const Sym& w = ws.winv[i - 1];
      const Eigen::Vector3d wd = mul(w, d);
      const double s = d.dot(wd);
      const double a2s = al * al * s, ab = al * be, b2 = be * be;
      a[0] -= a2s * d.x() * d.x() + 2.0 * ab * d.x() * wd.x() + b2 * w[0];
      a[1] -= a2s * d.x() * d.y() + ab * (d.x() * wd.y() + wd.x() * d.y()) + b2 * w[1];
      a[2] -= a2s * d.x() * d.z() + ab * (d.x() * wd.z() + wd.x() * d.z()) + b2 * w[2];
      a[3] -= a2s * d.y() * d.y() + 2.0 * ab * d.y() * wd.y() + b2 * w[3];
      a[4] -= a2s * d.y() * d.z() + ab * (d.y() * wd.z() + wd.y() * d.z()) + b2 * w[4];
      a[5] -= a2s * d.z() * d.z() + 2.0 * ab * d.z() * wd.z() + b2 * w[5];
      const Eigen::Vector3d& u = ws.rhs[i - 1];
      ws.rhs[i] += (al * d.dot(u)) * d + be * u;
    }
    if (!invert_sym(a, ws.winv[i])) return false;
    ws.rhs[i] = mul(ws.winv[i], ws.rhs[i]);
    a = next;
  }
  // back substitution, and the update in the same pass (dv_k needs only dv_{k+1})
  for (int k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (k + 1 < n) {
      const Eigen::Vector3d& x = ws.rhs[i + 1];
      const Eigen::Vector3d& d = ws.ldir[i];
      ws.rhs[i] += mul(ws.winv[i], (ws.lalpha[i] * d.dot(x)) * d + ws.lbeta[i] * x);
    }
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
