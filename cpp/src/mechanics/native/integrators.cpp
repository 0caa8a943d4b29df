#include "mechanics/native/integrators.hpp"

#include <algorithm>
#include <cmath>

#include "mechanics/native/block_tridiagonal.hpp"
#include "util/reserved.hpp"

// the hot kernels below are small and called once per node: inline them always
#if defined(__GNUC__) || defined(__clang__)
#define MILLIPEDE_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define MILLIPEDE_ALWAYS_INLINE inline
#endif

namespace millipede {

void Workspace::resize(int n, Integrator integrator, bool bending_in_solve) {
  const auto un = static_cast<std::size_t>(std::max(n, 0));
  const auto links = static_cast<std::size_t>(std::max(n - 1, 0));
  // implicit with the bending explicit: the tridiagonal solve's buffers; with the bending
  // in the solve (and bdf2): the pentadiagonal one's
  const bool tri = integrator == Integrator::implicit && !bending_in_solve;
  const bool block = (integrator == Integrator::implicit && bending_in_solve) || integrator == Integrator::bdf2;
  const bool scalar = integrator == Integrator::implicit_scalar;
  auto size = [](auto& v, std::size_t count, const auto& value) {
    v.assign(count, value);
    v.shrink_to_fit();
  };
  size(force, integrator == Integrator::explicit_euler ? un : 0, Eigen::Vector3d::Zero());
  size(rhs, tri || block || scalar ? un : 0, Eigen::Vector3d::Zero());
  size(winv, tri || block ? un : 0, Sym3{});
  size(upper, block ? links : 0, Eigen::Matrix3d::Zero());
  size(ldir, tri || block ? links : 0, Eigen::Vector3d::UnitX());
  size(linv, block ? links : 0, 0.0);
  size(lalpha, tri ? links : 0, 0.0);
  size(lbeta, tri ? links : 0, 0.0);
  size(sdiag, scalar ? un : 0, Eigen::Vector3d::Zero());
  size(soff, scalar ? links : 0, 0.0);
}

std::size_t Workspace::bytes() const {
  auto b = [](const auto& v) { return reserved_bytes(v); };
  return b(force) + b(rhs) + b(winv) + b(upper) + b(ldir) + b(linv) + b(lalpha) + b(lbeta) + b(sdiag) + b(soff);
}

namespace {

// force <- link forces + external forces
void total_force(const BodyModel& model, const Loads& loads, const BodyState& state, Workspace& ws) {
  std::copy(loads.f.begin(), loads.f.end(), ws.force.begin());
  add_link_forces(model, state, ws.force.data());
}

}  // namespace

bool step_explicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws) {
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

// The linearised implicit step, common to implicit and bdf2 (integrators.hpp). With a
// step h, displacements q_i and momentum terms m_i that the scheme gives,
//   (M + h C + h^2 K) dv = h (f - K q) + M m,   K = -df/dx, C = -df/dv,
// over the links, the loads and the bending energy; dv = v(t + dt) - v(t), and the scheme
// then moves each node from dv_i alone.
//   backward Euler:  h = dt,       q = dt v,                  m = 0
//   BDF2:            h = 2 dt / 3, q = dx_prev / 3 + h v,     m = dv_prev / 3
//
// Link l linearised: with P = d^ d^T and t = max(0, 1 - L/l),
//   Ks = df_l/dx_{l+1} = k_s [P + t (I - P)] = k_s [(1 - t) P + t I]
//   B  = h k_d P + h^2 Ks = alpha P + beta I
// B is added to the diagonal blocks l and l+1 and -B is their coupling; node l's
// right-hand side gets r = h (f_l + Ks (q_{l+1} - q_l)) (node l+1 gets -r).
// Bending at node i (links a = i-1, b = i), P_a = (I - a^a^T) / |a|, S = P_a + P_b,
// c = h^2 k_b: blocks (i-1, i-1) += c P_a P_a, (i, i) += c S S, (i+1, i+1) += c P_b P_b,
// (i-1, i) += -c P_a S, (i, i+1) += -c S P_b, (i-1, i+1) = c P_a P_b; and with
// s = P_a (q_{i-1} - q_i) + P_b (q_{i+1} - q_i) (= J q), the right-hand sides
// -h k_b P_a s, +h k_b S s, -h k_b P_b s.
//
// Elimination (symmetric, no pivoting: the matrix is SPD), node by node, fused with the
// assembly: node k is complete once link k+1 and the bending at node k+1 are in. With
// W_k = S_k^{-1}, U_k the coupling of row k to k+1 as modified by the eliminations
// before, F_k = A(k, k+2) (never modified: no fill-in beyond the band),
//   S_{k+1} -= U_k^T W_k U_k,   U_{k+1} -= U_k^T W_k F_k,   S_{k+2} -= F_k^T W_k F_k,
//   y_{k+1} -= U_k^T W_k y_k,   y_{k+2} -= F_k^T W_k y_k,
// then x_k = W_k (y_k - U_k x_{k+1} - F_k x_{k+2}) from the tail.

MILLIPEDE_ALWAYS_INLINE Eigen::Matrix3d sym_matrix(const Sym3& w) {
  Eigen::Matrix3d m;
  m << w[0], w[1], w[2], w[1], w[3], w[4], w[2], w[4], w[5];
  return m;
}

// (I - d d^T) / |link|, applied: inv (x - d (d . x))
MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d project(const Eigen::Vector3d& d, double inv, const Eigen::Vector3d& x) {
  return inv * (x - d * d.dot(x));
}
MILLIPEDE_ALWAYS_INLINE Eigen::Matrix3d projector(const Eigen::Vector3d& d, double inv) {
  Eigen::Matrix3d p = (-inv) * (d * d.transpose());
  p.diagonal().array() += inv;
  return p;
}

// Backward Euler: q = dt v, m = 0, x' = x + dt v'.
struct EulerScheme {
  double dt;
  MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d q(const BodyState& s, std::size_t i) const { return dt * s.v[i]; }
  static constexpr bool has_momentum = false;
  MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d m(std::size_t) const { return Eigen::Vector3d::Zero(); }
  MILLIPEDE_ALWAYS_INLINE void update(BodyState& s, std::size_t i, const Eigen::Vector3d& dv) const {
    s.v[i] += dv;
    s.x[i] += dt * s.v[i];
  }
  MILLIPEDE_ALWAYS_INLINE void hold(std::size_t) const {}  // a pinned node
};

// BDF2 from the last step's increments; each node's increments are replaced by this step's.
struct Bdf2Scheme {
  double h;  // 2 dt / 3
  BodyHistory* history;
  MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d q(const BodyState& s, std::size_t i) const {
    return (1.0 / 3.0) * history->dx[i] + h * s.v[i];
  }
  static constexpr bool has_momentum = true;
  MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d m(std::size_t i) const { return (1.0 / 3.0) * history->dv[i]; }
  MILLIPEDE_ALWAYS_INLINE void update(BodyState& s, std::size_t i, const Eigen::Vector3d& dv) const {
    s.v[i] += dv;
    const Eigen::Vector3d dx = (1.0 / 3.0) * history->dx[i] + h * s.v[i];
    s.x[i] += dx;
    history->dx[i] = dx;
    history->dv[i] = dv;
  }
  MILLIPEDE_ALWAYS_INLINE void hold(std::size_t i) const {
    history->dx[i].setZero();
    history->dv[i].setZero();
  }
};

// Backward Euler that starts a BDF2 history.
struct EulerStartScheme : EulerScheme {
  BodyHistory* history;
  MILLIPEDE_ALWAYS_INLINE void update(BodyState& s, std::size_t i, const Eigen::Vector3d& dv) const {
    s.v[i] += dv;
    history->dx[i] = dt * s.v[i];
    history->dv[i] = dv;
    s.x[i] += history->dx[i];
  }
  MILLIPEDE_ALWAYS_INLINE void hold(std::size_t i) const {
    history->dx[i].setZero();
    history->dv[i].setZero();
  }
};

// The terms of the system as dense blocks, for assemble_implicit: written apart from
// solve_step's (which builds the same terms in its symmetric and rank-one forms), so that
// the tests compare two writings of the system.
template <class Scheme>
struct Terms {
  const BodyModel& model;
  const Loads& loads;
  const BodyState& state;
  const Scheme& scheme;
  double h, h2, cb;  // step, its square, h^2 k_b (0: no bending in the system)

  // node i's own diagonal block and right-hand side: mass and external loads
  MILLIPEDE_ALWAYS_INLINE void node(std::size_t i, Eigen::Matrix3d& d, Eigen::Vector3d& r) const {
    const double m = model.mass[i];
    if (loads.has[i]) {
      d = h * loads.C[i] + h2 * loads.K[i];
      d.diagonal().array() += m;
      r = h * (loads.f[i] - loads.K[i] * scheme.q(state, i));
    } else {
      d = m * Eigen::Matrix3d::Identity();
      r = h * loads.f[i];
    }
    if constexpr (Scheme::has_momentum) r += m * scheme.m(i);
  }
  // link l: its block B (into diag l, l+1; -B their coupling) and node l's right-hand side
  MILLIPEDE_ALWAYS_INLINE void link(std::size_t l, Eigen::Vector3d& dir, double& inv, Eigen::Matrix3d& B,
                                    Eigen::Vector3d& r) const {
    const LinkGeometry g = link_geometry(state.x[l], state.x[l + 1]);
    const Eigen::Vector3d dv = state.v[l + 1] - state.v[l];
    const Eigen::Vector3d dq = scheme.q(state, l + 1) - scheme.q(state, l);
    const double rest = model.rest_length[l];
    const double f = model.k_s * (g.length - rest) + model.k_d * g.dir.dot(dv);  // along d^, on node l
    const double t = g.length > 0.0 ? std::max(0.0, 1.0 - rest / g.length) : 0.0;  // clamped: SPD
    const double alpha = h * model.k_d + h2 * model.k_s * (1.0 - t), beta = h2 * model.k_s * t;
    B = alpha * (g.dir * g.dir.transpose());
    B.diagonal().array() += beta;
    r = (h * f + h * model.k_s * (1.0 - t) * g.dir.dot(dq)) * g.dir + (h * model.k_s * t) * dq;
    dir = g.dir;
    inv = g.length > 0.0 ? 1.0 / g.length : 0.0;
  }
};

// Symmetric 3x3 helpers for the fused solve (upper triangles, Sym3 order xx xy xz yy yz zz).
constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};

// a += s m (m symmetric, read from its upper triangle)
MILLIPEDE_ALWAYS_INLINE void add_sym(Sym3& a, double s, const Eigen::Matrix3d& m) {
  for (int e = 0; e < 6; ++e) a[e] += s * m(kRow[e], kCol[e]);
}
// a += alpha d d^T + beta I
MILLIPEDE_ALWAYS_INLINE void add_rank_one(Sym3& a, const Eigen::Vector3d& d, double alpha, double beta) {
  a[0] += alpha * d.x() * d.x() + beta;
  a[1] += alpha * d.x() * d.y();
  a[2] += alpha * d.x() * d.z();
  a[3] += alpha * d.y() * d.y() + beta;
  a[4] += alpha * d.y() * d.z();
  a[5] += alpha * d.z() * d.z() + beta;
}
// a -= (p q), the product known to be symmetric: its upper triangle only
MILLIPEDE_ALWAYS_INLINE void sub_product_sym(Sym3& a, const Eigen::Matrix3d& p, const Eigen::Matrix3d& q) {
  for (int e = 0; e < 6; ++e) a[e] -= p.row(kRow[e]).dot(q.col(kCol[e]));
}
MILLIPEDE_ALWAYS_INLINE Eigen::Vector3d mul_sym(const Sym3& w, const Eigen::Vector3d& x) {
  return {w[0] * x.x() + w[1] * x.y() + w[2] * x.z(), w[1] * x.x() + w[3] * x.y() + w[4] * x.z(),
          w[2] * x.x() + w[4] * x.y() + w[5] * x.z()};
}
// W = S^{-1} by cofactors (one division); false if S is not positive definite enough.
MILLIPEDE_ALWAYS_INLINE bool invert_sym3(const Sym3& a, Sym3& w) {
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

#if defined(__GNUC__)
#define SOLVE_INLINE __attribute__((always_inline)) inline
#else
#define SOLVE_INLINE inline
#endif

// The banded system of one implicit step (the nodes' blocks, the links' couplings, the
// bending's second band), assembled node by node into a ring of three diagonal blocks and
// eliminated as it goes (eliminate), then solved back with the update of each node
// (back_substitute): O(N) (integrators.hpp).
template <class Scheme>
struct BandedStep {
  const BodyModel& model;
  const Loads& loads;
  const double h;
  BodyState& state;
  const Scheme& scheme;
  Workspace& ws;
  const int n = model.n;
  const double h2 = h * h;
  const double cb = (model.k_b > 0.0 && n >= 3) ? h2 * model.k_b : 0.0;
  const double hkb = h * model.k_b;
  Sym3 D[3]{};          // the diagonal blocks of nodes k, k+1, k+2 being built (a ring)
  Eigen::Matrix3d F[2]{};  // A(k, k+2) and A(k+1, k+3) as the bending at k+1, k+2 made them (a ring)
  // (the ring's slots are passed in: D[k % 3] with the modulo out of the inner code)

  // node i's own block and right-hand side: mass and external loads
  SOLVE_INLINE void add_node(int k, Sym3& d) {
    const auto i = static_cast<std::size_t>(k);
    const double m = model.mass[i];
    Eigen::Vector3d r = h * loads.f[i];
    if (loads.has[i]) {
      const Eigen::Matrix3d& K = loads.K[i];
      const Eigen::Matrix3d& C = loads.C[i];
      for (int e = 0; e < 6; ++e) d[e] = h * C(kRow[e], kCol[e]) + h2 * K(kRow[e], kCol[e]);
      d[0] += m, d[3] += m, d[5] += m;
      r -= h * (K * scheme.q(state, i));
    } else {
      d = {m, 0.0, 0.0, m, 0.0, m};
    }
    if constexpr (Scheme::has_momentum) r += m * scheme.m(i);
    ws.rhs[i] = r;
  }
  // link l (integrators.hpp): B = alpha d^d^T + beta I into both diagonal blocks, -B their coupling
  SOLVE_INLINE void add_link(int l, Sym3& dl, Sym3& dl1) {
    const auto u = static_cast<std::size_t>(l);
    const LinkGeometry g = link_geometry(state.x[u], state.x[u + 1]);
    const Eigen::Vector3d dv = state.v[u + 1] - state.v[u];
    const Eigen::Vector3d dq = scheme.q(state, u + 1) - scheme.q(state, u);
    const double rest = model.rest_length[u];
    const double f = model.k_s * (g.length - rest) + model.k_d * g.dir.dot(dv);  // along d^, on node l
    const double t = g.length > 0.0 ? std::max(0.0, 1.0 - rest / g.length) : 0.0;  // clamped: SPD
    const double alpha = h * model.k_d + h2 * model.k_s * (1.0 - t), beta = h2 * model.k_s * t;
    const Eigen::Vector3d r = (h * f + h * model.k_s * (1.0 - t) * g.dir.dot(dq)) * g.dir + (h * model.k_s * t) * dq;
    add_rank_one(dl, g.dir, alpha, beta);
    add_rank_one(dl1, g.dir, alpha, beta);
    Eigen::Matrix3d& U = ws.upper[u];
    U = (-alpha) * (g.dir * g.dir.transpose());
    U.diagonal().array() -= beta;
    ws.rhs[u] += r;
    ws.rhs[u + 1] -= r;
    ws.ldir[u] = g.dir;
    ws.linv[u] = g.length > 0.0 ? 1.0 / g.length : 0.0;
  }
  // bending at interior node i (links a = i-1, b = i): with Qa = P_a P_a = (I - a^a^T)/|a|^2,
  // X = P_a P_b: (i-1,i-1) += c Qa, (i+1,i+1) += c Qb, (i,i) += c (Qa + Qb + X + X^T),
  // (i-1,i) -= c (Qa + X), (i,i+1) -= c (X + Qb), (i-1,i+1) = c X
  SOLVE_INLINE void add_bend(int i, Sym3& dprev, Sym3& di, Sym3& dnext) {
    const auto u = static_cast<std::size_t>(i);
    const Eigen::Vector3d& da = ws.ldir[u - 1];
    const Eigen::Vector3d& db = ws.ldir[u];
    const double ia = ws.linv[u - 1], ib = ws.linv[u];
    const double caa = cb * ia * ia, cbb = cb * ib * ib, cab = cb * ia * ib;
    // c X = cab (I - a a^T - b b^T + (a.b) a b^T)
    Eigen::Matrix3d& X = F[static_cast<std::size_t>((i - 1) & 1)];
    X = (cab * da.dot(db)) * (da * db.transpose()) - cab * (da * da.transpose() + db * db.transpose());
    X.diagonal().array() += cab;
    add_rank_one(dprev, da, -caa, caa);
    add_rank_one(dnext, db, -cbb, cbb);
    add_rank_one(di, da, -caa, caa);
    add_rank_one(di, db, -cbb, cbb);
    for (int e = 0; e < 6; ++e) di[e] += X(kRow[e], kCol[e]) + X(kCol[e], kRow[e]);
    Eigen::Matrix3d& U0 = ws.upper[u - 1];
    Eigen::Matrix3d& U1 = ws.upper[u];
    U0 -= X;
    U0 += caa * (da * da.transpose());
    U0.diagonal().array() -= caa;
    U1 -= X;
    U1 += cbb * (db * db.transpose());
    U1.diagonal().array() -= cbb;
    const Eigen::Vector3d qi = scheme.q(state, u);
    const Eigen::Vector3d s =
        project(da, ia, scheme.q(state, u - 1) - qi) + project(db, ib, scheme.q(state, u + 1) - qi);
    const Eigen::Vector3d sa = project(da, ia, s), sb = project(db, ib, s);
    ws.rhs[u - 1] -= hkb * sa;
    ws.rhs[u] += hkb * (sa + sb);
    ws.rhs[u + 1] -= hkb * sb;
  }
  // assembly and forward elimination; false: a singular pivot
  bool eliminate() {
    add_node(0, D[0]);
    if (n > 1) {
      add_node(1, D[1]);
      add_link(0, D[0], D[1]);
    }
    std::size_t s0 = 0, s1 = 1, s2 = 2;  // the slots of nodes k, k+1, k+2
    auto rotate = [&] {
      const std::size_t t = s0;
      s0 = s1;
      s1 = s2;
      s2 = t;
    };
    for (int k = 0; k < n; ++k, rotate()) {
      const auto i = static_cast<std::size_t>(k);
      const bool band = cb > 0.0 && k + 2 < n;  // node k couples node k+2
      if (k + 2 < n) {
        add_node(k + 2, D[s2]);
        add_link(k + 1, D[s1], D[s2]);
        if (cb > 0.0) add_bend(k + 1, D[s0], D[s1], D[s2]);
      }
      // node k is complete
      if (model.pinned[i]) {
        // dv = 0 there: the node no longer couples its neighbours
        ws.winv[i] = {1.0, 0.0, 0.0, 1.0, 0.0, 1.0};
        ws.rhs[i].setZero();
        if (k + 1 < n) ws.upper[i].setZero();
        if (band) F[i & 1].setZero();
        continue;
      }
      Sym3& w = ws.winv[i];
      if (!invert_sym3(D[s0], w)) return false;
      if (k + 1 == n) break;
      const Eigen::Matrix3d W = sym_matrix(w);
      const Eigen::Matrix3d& U = ws.upper[i];
      const Eigen::Matrix3d UW = U.transpose() * W;  // U_k^T W_k
      const Eigen::Vector3d& y = ws.rhs[i];
      sub_product_sym(D[s1], UW, U);
      ws.rhs[i + 1] -= UW * y;
      if (band) {
        const Eigen::Matrix3d& Fk = F[i & 1];
        const Eigen::Matrix3d FW = Fk.transpose() * W;  // F_k^T W_k
        ws.upper[i + 1] -= UW * Fk;
        sub_product_sym(D[s2], FW, Fk);
        ws.rhs[i + 2] -= FW * y;
      }
    }
    return true;
  }
  // back substitution, and the update in the same pass (dv_k needs only dv_{k+1}, dv_{k+2});
  // F_k x_{k+2} = c P_k P_{k+1} x_{k+2} from the link directions
  void back_substitute() {
    for (int k = n - 1; k >= 0; --k) {
      const auto i = static_cast<std::size_t>(k);
      if (model.pinned[i]) {
        ws.rhs[i].setZero();
        scheme.hold(i);
        continue;
      }
      Eigen::Vector3d y = ws.rhs[i];
      if (k + 1 < n) y -= ws.upper[i] * ws.rhs[i + 1];
      if (cb > 0.0 && k + 2 < n) {
        y -= cb * project(ws.ldir[i], ws.linv[i], project(ws.ldir[i + 1], ws.linv[i + 1], ws.rhs[i + 2]));
      }
      ws.rhs[i] = mul_sym(ws.winv[i], y);
      scheme.update(state, i, ws.rhs[i]);
    }
  }
};

template <class Scheme>
bool solve_step(const BodyModel& model, const Loads& loads, double h, BodyState& state, const Scheme& scheme,
                Workspace& ws) {
  if (model.n <= 0) return true;
  BandedStep<Scheme> step{model, loads, h, state, scheme, ws};
  if (!step.eliminate()) return false;
  step.back_substitute();
  return true;
}

// ---------------------------------------------------------------------------------------
// implicit with the bending explicit: the system is block-tridiagonal, each coupling block
// of the form alpha d^d^T + beta I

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

// (invert_sym3 and mul_sym above serve this solve too: the same arithmetic)

// a += c (alpha d d^T + beta I)
MILLIPEDE_ALWAYS_INLINE void add_link_block(Sym3& a, const Eigen::Vector3d& d, double alpha, double beta) {
  a[0] += alpha * d.x() * d.x() + beta;
  a[1] += alpha * d.x() * d.y();
  a[2] += alpha * d.x() * d.z();
  a[3] += alpha * d.y() * d.y() + beta;
  a[4] += alpha * d.y() * d.z();
  a[5] += alpha * d.z() * d.z() + beta;
}

bool step_implicit_tridiagonal(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws) {
  // The links-only system (bending explicit), solved by symmetric block elimination fused with the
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
  auto node_block = [&](std::size_t i, Sym3& a) {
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
  Sym3 a{}, next{};  // S_k being built, and D_{k+1}'s part so far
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
      const Sym3& w = ws.winv[i - 1];
      const Eigen::Vector3d wd = mul_sym(w, d);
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
    if (!invert_sym3(a, ws.winv[i])) return false;
    ws.rhs[i] = mul_sym(ws.winv[i], ws.rhs[i]);
    a = next;
  }
  // back substitution, and the update in the same pass (dv_k needs only dv_{k+1})
  for (int k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (k + 1 < n) {
      const Eigen::Vector3d& x = ws.rhs[i + 1];
      const Eigen::Vector3d& d = ws.ldir[i];
      ws.rhs[i] += mul_sym(ws.winv[i], (ws.lalpha[i] * d.dot(x)) * d + ws.lbeta[i] * x);
    }
    if (model.pinned[i]) continue;
    state.v[i] += ws.rhs[i];
    state.x[i] += dt * state.v[i];
  }
  return true;
}

}  // namespace

void assemble_implicit(const BodyModel& model, const Loads& loads, double dt, const BodyState& state, BlockSystem& sys,
                       bool bending_in_solve) {
  const int n = model.n;
  const auto un = static_cast<std::size_t>(n);
  sys.diag.assign(un, Eigen::Matrix3d::Zero());
  sys.off.assign(n > 1 ? un - 1 : 0, Eigen::Matrix3d::Zero());
  sys.off2.assign(n > 2 ? un - 2 : 0, Eigen::Matrix3d::Zero());
  sys.rhs.assign(un, Eigen::Vector3d::Zero());
  const EulerScheme scheme{dt};
  const double cb = (bending_in_solve && model.k_b > 0.0 && n >= 3) ? dt * dt * model.k_b : 0.0;
  const Terms<EulerScheme> T{model, loads, state, scheme, dt, dt * dt, cb};
  for (std::size_t i = 0; i < un; ++i) T.node(i, sys.diag[i], sys.rhs[i]);
  std::vector<Eigen::Vector3d> dir(sys.off.size());
  std::vector<double> inv(sys.off.size());
  for (std::size_t l = 0; l + 1 < un; ++l) {
    Eigen::Matrix3d B;
    Eigen::Vector3d r;
    T.link(l, dir[l], inv[l], B, r);
    sys.diag[l] += B;
    sys.diag[l + 1] += B;
    sys.off[l] -= B;
    sys.rhs[l] += r;
    sys.rhs[l + 1] -= r;
  }
  if (cb > 0.0) {
    // bending at node i as k_b J^T J, J = (P_a, -(P_a + P_b), P_b) on nodes (i-1, i, i+1)
    for (std::size_t i = 1; i + 1 < un; ++i) {
      const Eigen::Matrix3d Pa = projector(dir[i - 1], inv[i - 1]), Pb = projector(dir[i], inv[i]);
      const Eigen::Matrix3d J[3] = {Pa, -(Pa + Pb), Pb};
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      for (int a = 0; a < 3; ++a) s += J[a] * scheme.q(state, i - 1 + static_cast<std::size_t>(a));
      for (int a = 0; a < 3; ++a) {
        const std::size_t p = i - 1 + static_cast<std::size_t>(a);
        sys.rhs[p] -= (dt * model.k_b) * (J[a].transpose() * s);
        sys.diag[p] += cb * (J[a].transpose() * J[a]);
        if (a + 1 < 3) sys.off[p] += cb * (J[a].transpose() * J[a + 1]);
        if (a == 0) sys.off2[p] += cb * (J[0].transpose() * J[2]);
      }
    }
  }
  // pinned nodes: dv = 0, decoupled from their neighbours
  for (std::size_t i = 0; i < un; ++i) {
    if (!model.pinned[i]) continue;
    sys.diag[i].setIdentity();
    sys.rhs[i].setZero();
    if (i > 0) sys.off[i - 1].setZero();
    if (i + 1 < un) sys.off[i].setZero();
    if (i > 1) sys.off2[i - 2].setZero();
    if (i + 2 < un) sys.off2[i].setZero();
  }
}

bool step_implicit(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws,
                   bool bending_in_solve) {
  if (!bending_in_solve) return step_implicit_tridiagonal(model, loads, dt, state, ws);
  return solve_step(model, loads, dt, state, EulerScheme{dt}, ws);
}

bool step_bdf2(const BodyModel& model, const Loads& loads, double dt, BodyState& state, BodyHistory& history,
               Workspace& ws) {
  if (!history.valid) {
    EulerStartScheme start;
    start.dt = dt;
    start.history = &history;
    if (!solve_step(model, loads, dt, state, start, ws)) return false;
    history.valid = 1;
    return true;
  }
  return solve_step(model, loads, (2.0 / 3.0) * dt, state, Bdf2Scheme{(2.0 / 3.0) * dt, &history}, ws);
}

void assemble_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, const BodyState& state,
                              Workspace& ws) {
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

bool step_implicit_scalar(const BodyModel& model, const Loads& loads, double dt, BodyState& state, Workspace& ws) {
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
