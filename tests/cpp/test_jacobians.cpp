// The Jacobians the implicit integrators take against central finite differences of the
// forces they linearise: the links (in the assembled system, with their geometric
// stiffness and the dt^2 K v term of the right-hand side), the ground plane, a height
// field, an obstacle's face and the planted legs (Loads::K = -df/dx, Loads::C = -df/dv).
// Bending: its force against the gradient of its energy, as the links' is, and its block
// in the implicit system (the energy's Gauss-Newton Hessian k_b J^T J, r = b^ - a^,
// J = dr/dx) against J by central differences, and against the force's exact Jacobian
// when the body is straight (where the two agree) and bent (where the left-out term is
// bounded).
//
// Central differences with h = 1e-7 (m or m/s): their error here is below 1e-6 of the
// entries (truncation ~ h^2 f''' and round-off ~ 1e-16 |f| / h); the tolerances below are
// 1e-5 relative to the largest entry of the block compared, unless a term is omitted on
// purpose, which the test then states and bounds.
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "geometry/obstacles.hpp"
#include "mechanics/native/contacts.hpp"
#include "mechanics/native/integrators.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "mechanics/native/obstacle_contacts.hpp"
#include "rules/legs.hpp"
#include "state/body.hpp"

using namespace millipede;

namespace {

constexpr double kH = 1e-7;

using Forces = std::function<std::vector<Eigen::Vector3d>(const BodyState&)>;

// d f_i / d x_j (wrt_velocity: d f_i / d v_j) by central differences, 3x3.
Eigen::Matrix3d fd_block(const Forces& force, const BodyState& s0, int i, int j, bool wrt_velocity) {
  Eigen::Matrix3d J;
  for (int c = 0; c < 3; ++c) {
    BodyState sp = s0, sm = s0;
    auto& p = wrt_velocity ? sp.v : sp.x;
    auto& m = wrt_velocity ? sm.v : sm.x;
    p[static_cast<std::size_t>(j)][c] += kH;
    m[static_cast<std::size_t>(j)][c] -= kH;
    J.col(c) = (force(sp)[static_cast<std::size_t>(i)] - force(sm)[static_cast<std::size_t>(i)]) / (2 * kH);
  }
  return J;
}

// Directional derivative sum_j (d f_i / d x_j) v_j of every node i.
std::vector<Eigen::Vector3d> fd_along_velocity(const Forces& force, const BodyState& s0) {
  BodyState sp = s0, sm = s0;
  for (std::size_t i = 0; i < s0.x.size(); ++i) {
    sp.x[i] += kH * s0.v[i];
    sm.x[i] -= kH * s0.v[i];
  }
  const auto fp = force(sp), fm = force(sm);
  std::vector<Eigen::Vector3d> d(fp.size());
  for (std::size_t i = 0; i < fp.size(); ++i) d[i] = (fp[i] - fm[i]) / (2 * kH);
  return d;
}

double rel(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// A 4-node chain, every link stretched 5-15 %, bent and moving, no pinned node.
void stretched_chain(BodyModel& model, BodyState& s) {
  MillipedeParams p;
  p.segments = 4;
  p.legs = false;
  model = BodyModel::from_params(p);
  s.resize(4);
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    s.x[u] = {-1.1 * i * p.segment_length + 1e-3 * std::sin(1.3 * i), 2e-3 * std::cos(2.1 * i), 0.05 + 1e-3 * i * i};
    s.v[u] = {0.03 * std::cos(0.7 * i), 0.02 * std::sin(1.9 * i + 0.4), -0.01 * i};
  }
}

std::vector<Eigen::Vector3d> link_forces(const BodyModel& model, const BodyState& s) {
  std::vector<Eigen::Vector3d> f(s.x.size(), Eigen::Vector3d::Zero());
  add_link_forces(model, s, f.data());
  return f;
}

}  // namespace

TEST_CASE("link forces are minus the gradient of the spring energy, bending forces of the bending energy",
          "[jacobians]") {
  BodyModel model;
  BodyState s;
  stretched_chain(model, s);
  for (std::size_t i = 0; i < s.v.size(); ++i) s.v[i].setZero();  // damping off: forces of position alone
  const auto f = link_forces(model, s);
  Loads loads;
  loads.resize(model.n);
  add_bending_forces(model, s, loads);
  REQUIRE(model.k_b > 0.0);
  for (int i = 0; i < model.n; ++i) {
    for (int c = 0; c < 3; ++c) {
      BodyState sp = s, sm = s;
      sp.x[static_cast<std::size_t>(i)][c] += kH;
      sm.x[static_cast<std::size_t>(i)][c] -= kH;
      const double grad_s = (spring_energy(model, sp) - spring_energy(model, sm)) / (2 * kH);
      const double grad_b = (bending_energy(model, sp) - bending_energy(model, sm)) / (2 * kH);
      CHECK(f[static_cast<std::size_t>(i)][c] == Approx(-grad_s).margin(1e-8));
      CHECK(loads.f[static_cast<std::size_t>(i)][c] == Approx(-grad_b).margin(1e-8));
    }
  }
}

TEST_CASE("implicit: the assembled link blocks are the links' Jacobians, geometric stiffness included",
          "[jacobians][integrators]") {
  BodyModel model;
  BodyState s;
  stretched_chain(model, s);
  model.k_b = 0.0;  // the links alone (bending: its own test below)
  Loads loads;
  loads.resize(model.n);  // no external load: the system holds the links alone
  BlockSystem w1, w2;
  const double dt = 1e-3;
  assemble_implicit(model, loads, dt, s, w1);
  assemble_implicit(model, loads, 2 * dt, s, w2);
  // off-diagonal block of link l: -(dt C_l + dt^2 K_l), K_l = df_l/dx_{l+1}, C_l = df_l/dv_{l+1}
  // (f_l: the link's force on node l); two time steps separate them
  // the stiffness is the spring's Jacobian (the damping force's dependence on the geometry,
  // k_d ldot / l, is left out: body.hpp's damping block is k_d d^d^T), so it is compared with
  // the derivative of the spring force alone
  BodyModel springs = model;
  springs.k_d = 0.0;
  const Forces spring_force = [&](const BodyState& st) { return link_forces(springs, st); };
  const Forces total_force = [&](const BodyState& st) { return link_forces(model, st); };
  for (int l = 0; l + 1 < model.n; ++l) {
    INFO("link " << l);
    const auto u = static_cast<std::size_t>(l);
    const Eigen::Matrix3d B1 = -w1.off[u], B2 = -w2.off[u];
    const Eigen::Matrix3d K = (B2 - 2 * B1) / (2 * dt * dt);
    const Eigen::Matrix3d C = (B1 - dt * dt * K) / dt;
    const Eigen::Matrix3d K_fd = fd_block(spring_force, s, l, l + 1, false);
    const Eigen::Matrix3d C_fd = fd_block(total_force, s, l, l + 1, true);
    // the geometric stiffness k_s (1 - L/l) across the link is a tenth of the axial k_s
    // here: dropping it errs by ~0.1
    INFO("K\n" << K << "\nfinite differences\n" << K_fd);
    CHECK(rel(K, K_fd) < 1e-5);
    CHECK(rel(C, C_fd) < 1e-5);
    // and the diagonal blocks hold the same links (plus the masses)
    const Eigen::Matrix3d D = w1.diag[u] - model.mass[u] * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d Bprev = l > 0 ? Eigen::Matrix3d(-w1.off[u - 1]) : Eigen::Matrix3d::Zero();
    CHECK(rel(D, B1 + Bprev) < 1e-12);
  }
  // the right-hand side is dt (f + dt (df/dx) v): the dt^2 K v term, against the spring
  // force's derivative along v
  const auto f = link_forces(model, s);
  const auto dfv = fd_along_velocity(spring_force, s);
  for (int i = 0; i < model.n; ++i) {
    INFO("node " << i);
    const auto u = static_cast<std::size_t>(i);
    const Eigen::Vector3d expected = dt * f[u] + dt * dt * dfv[u];
    CHECK((w1.rhs[u] - expected).norm() < 1e-6 * (dt * dt * dfv[u]).norm());
    CHECK((dt * dt * dfv[u]).norm() > 1e-3 * (dt * f[u]).norm());  // the term is there to be seen
  }
}

namespace {

// r_i = b^ - a^ at every interior node i, stacked (3 (N-2)): the bending energy is
// k_b sum |r_i|^2 / 2.
Eigen::VectorXd bend_residual(const BodyState& s) {
  const int n = static_cast<int>(s.x.size());
  Eigen::VectorXd r(3 * (n - 2));
  for (int i = 1; i + 1 < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    r.segment<3>(3 * (i - 1)) = (s.x[u + 1] - s.x[u]).normalized() - (s.x[u] - s.x[u - 1]).normalized();
  }
  return r;
}

// The bending part of the assembled implicit system, as a dense stiffness matrix
// (3N x 3N): (A - M) / dt^2 with the links' stiffness and damping switched off.
Eigen::MatrixXd bending_block(BodyModel model, const BodyState& s, double dt, BlockSystem& sys) {
  model.k_s = model.k_d = 0.0;
  Loads loads;
  loads.resize(model.n);
  add_bending_forces(model, s, loads);
  assemble_implicit(model, loads, dt, s, sys);
  const auto n = static_cast<Eigen::Index>(model.n);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    K.block<3, 3>(3 * i, 3 * i) = sys.diag[u] - model.mass[u] * Eigen::Matrix3d::Identity();
    if (i + 1 < n)
      K.block<3, 3>(3 * i, 3 * i + 3) = sys.off[u], K.block<3, 3>(3 * i + 3, 3 * i) = sys.off[u].transpose();
    if (i + 2 < n)
      K.block<3, 3>(3 * i, 3 * i + 6) = sys.off2[u], K.block<3, 3>(3 * i + 6, 3 * i) = sys.off2[u].transpose();
  }
  return K / (dt * dt);
}

// -d(bending force)/dx by central differences (3N x 3N).
Eigen::MatrixXd bending_hessian_fd(const BodyModel& model, const BodyState& s) {
  const auto n = static_cast<Eigen::Index>(model.n);
  Eigen::MatrixXd H(3 * n, 3 * n);
  for (Eigen::Index j = 0; j < 3 * n; ++j) {
    BodyState sp = s, sm = s;
    sp.x[static_cast<std::size_t>(j / 3)][j % 3] += kH;
    sm.x[static_cast<std::size_t>(j / 3)][j % 3] -= kH;
    Loads lp, lm;
    lp.resize(model.n);
    lm.resize(model.n);
    add_bending_forces(model, sp, lp);
    add_bending_forces(model, sm, lm);
    for (Eigen::Index i = 0; i < n; ++i) {
      H.block<3, 1>(3 * i, j) = -(lp.f[static_cast<std::size_t>(i)] - lm.f[static_cast<std::size_t>(i)]) / (2 * kH);
    }
  }
  return H;
}

double rel_dense(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

}  // namespace

TEST_CASE("implicit: the bending blocks are k_b J^T J, the pentadiagonal Gauss-Newton Hessian of the bending energy",
          "[jacobians][integrators][bending]") {
  MillipedeParams p;
  p.segments = 6;
  BodyModel model = BodyModel::from_params(p);
  BodyState s;
  s.resize(6);
  for (int i = 0; i < 6; ++i) {
    const auto u = static_cast<std::size_t>(i);
    s.x[u] = {-1.05 * i * p.segment_length + 1e-3 * std::sin(1.3 * i), 2e-3 * std::cos(2.1 * i), 0.05 + 1e-3 * i * i};
    s.v[u] = {0.03 * std::cos(0.7 * i), 0.02 * std::sin(1.9 * i + 0.4), -0.01 * i};
  }
  const double dt = 2e-3;
  BlockSystem sys;
  const Eigen::MatrixXd K = bending_block(model, s, dt, sys);
  // J by central differences of r
  const auto n = static_cast<Eigen::Index>(model.n);
  Eigen::MatrixXd J(3 * (n - 2), 3 * n);
  for (Eigen::Index j = 0; j < 3 * n; ++j) {
    BodyState sp = s, sm = s;
    sp.x[static_cast<std::size_t>(j / 3)][j % 3] += kH;
    sm.x[static_cast<std::size_t>(j / 3)][j % 3] -= kH;
    J.col(j) = (bend_residual(sp) - bend_residual(sm)) / (2 * kH);
  }
  const Eigen::MatrixXd K_gn = model.k_b * J.transpose() * J;
  INFO("assembled\n" << K << "\nk_b J^T J\n" << K_gn);
  CHECK(rel_dense(K, K_gn) < 1e-5);
  // it couples i-1 and i+1 (the pentadiagonal band) and nothing farther
  CHECK(K.block<3, 3>(0, 6).cwiseAbs().maxCoeff() > 0.1 * K.cwiseAbs().maxCoeff());
  CHECK(K_gn.block<3, 3>(0, 9).cwiseAbs().maxCoeff() < 1e-6 * K.cwiseAbs().maxCoeff());
  // the right-hand side: dt f_bending - dt^2 (k_b J^T J) v
  Eigen::VectorXd v(3 * n), f(3 * n), b(3 * n);
  BodyModel bend = model;
  bend.k_s = bend.k_d = 0.0;
  Loads loads;
  loads.resize(model.n);
  add_bending_forces(bend, s, loads);
  for (Eigen::Index i = 0; i < n; ++i) {
    v.segment<3>(3 * i) = s.v[static_cast<std::size_t>(i)];
    f.segment<3>(3 * i) = loads.f[static_cast<std::size_t>(i)];
    b.segment<3>(3 * i) = sys.rhs[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd expected = dt * f - dt * dt * (K_gn * v);
  CHECK((b - expected).cwiseAbs().maxCoeff() < 1e-6 * (dt * dt * (K_gn * v)).cwiseAbs().maxCoeff());
  // and the force is -k_b J^T r
  CHECK((f + model.k_b * J.transpose() * bend_residual(s)).cwiseAbs().maxCoeff() < 1e-6 * f.cwiseAbs().maxCoeff());
}

TEST_CASE(
    "implicit: the bending blocks are the force's exact Jacobian on a straight body, bent they leave out k_b r . "
    "d2r/dx2",
    "[jacobians][integrators][bending]") {
  MillipedeParams p;
  p.segments = 5;
  const BodyModel model = BodyModel::from_params(p);
  BodyState s;
  s.resize(5);
  const Eigen::Vector3d dir = Eigen::Vector3d(-0.8, 0.5, 0.2).normalized();
  const double lengths[] = {0.0, 0.9, 1.1, 1.0, 0.95};
  double along = 0.0;
  for (int i = 0; i < 5; ++i) {
    along += lengths[i] * p.segment_length;
    s.x[static_cast<std::size_t>(i)] = Eigen::Vector3d(0.0, 0.0, 0.05) + along * dir;
  }
  BlockSystem sys;
  const double dt = 2e-3;
  {
    INFO("straight");
    const Eigen::MatrixXd K = bending_block(model, s, dt, sys), H = bending_hessian_fd(model, s);
    CHECK(rel_dense(K, H) < 1e-5);
  }
  // bent by 0.05-0.2 rad at each interior node: the omitted term is of order |r| of the block
  for (double amp : {0.5e-3, 2e-3}) {
    BodyState b = s;
    for (int i = 0; i < 5; ++i)
      b.x[static_cast<std::size_t>(i)] += amp * Eigen::Vector3d(std::sin(2.1 * i), std::cos(1.7 * i), 0.3 * i);
    const Eigen::MatrixXd K = bending_block(model, b, dt, sys), H = bending_hessian_fd(model, b);
    const double r = bend_residual(b).cwiseAbs().maxCoeff();
    INFO("amplitude " << amp << " m, largest |r| component " << r << ", relative difference " << rel_dense(K, H));
    CHECK(rel_dense(K, H) > 0.1 * r);  // the term is there
    CHECK(rel_dense(K, H) < 3.0 * r);  // and no more than that
  }
}

TEST_CASE("implicit: a compressed link's stiffness is clamped to the axial one (SPD), not the exact Jacobian",
          "[jacobians][integrators]") {
  MillipedeParams p;
  p.segments = 2;
  p.legs = false;
  const BodyModel model = BodyModel::from_params(p);
  BodyState s;
  s.resize(2);
  s.x[1] = {-0.8 * p.segment_length, 1e-3, 0.0};  // compressed 19 %
  Loads loads;
  loads.resize(2);
  BlockSystem w1, w2;
  assemble_implicit(model, loads, 1e-3, s, w1);
  assemble_implicit(model, loads, 2e-3, s, w2);
  const Eigen::Matrix3d K = (-w2.off[0] + 2 * w1.off[0]) / (2e-6);
  const Eigen::Vector3d d = (s.x[1] - s.x[0]).normalized();
  CHECK(rel(K, model.k_s * d * d.transpose()) < 1e-6);
  // the exact Jacobian has k_s (1 - L/l) = -0.25 k_s across the link: indefinite
  BodyModel springs = model;
  springs.k_d = 0.0;
  const Eigen::Matrix3d K_fd = fd_block([&](const BodyState& st) { return link_forces(springs, st); }, s, 0, 1, false);
  const Eigen::Matrix3d across = K_fd - model.k_s * d * d.transpose();
  const double len = (s.x[1] - s.x[0]).norm();
  CHECK(across.trace() == Approx(2 * model.k_s * (1.0 - p.segment_length / len)).epsilon(1e-5));
}

namespace {

// One node of a body resting in a contact: the loads of the step (gravity, then the
// contact's), as a function of the state.
struct Node {
  BodyModel model;
  double dt = 2e-3;
  bool is_explicit = false;
  Node() {
    MillipedeParams p;
    p.segments = 1;
    p.legs = false;
    model = BodyModel::from_params(p);
  }
  template <class AddContacts>
  Loads loads(const BodyState& s, AddContacts&& add) const {
    Loads l;
    l.resize(model.n);
    start_loads(model, 9.81, l);
    add(s, l);
    return l;
  }
};

GroundModel ground_with_friction() {
  WorldParams wp;
  GroundModel g = GroundModel::from_params(wp);
  REQUIRE(g.friction > 0.0);
  return g;
}

// Checks loads' K and C of node 0 against finite differences in state s.
template <class AddContacts>
void check_node_jacobian(const Node& node, const BodyState& s, AddContacts&& add, double tol) {
  const Loads l = node.loads(s, add);
  REQUIRE(l.has[0]);
  const Forces f = [&](const BodyState& st) { return node.loads(st, add).f; };
  const Eigen::Matrix3d K_fd = -fd_block(f, s, 0, 0, false), C_fd = -fd_block(f, s, 0, 0, true);
  INFO("K\n" << l.K[0] << "\nfinite differences\n" << K_fd);
  INFO("C\n" << l.C[0] << "\nfinite differences\n" << C_fd);
  CHECK(rel(l.K[0], K_fd) < tol);
  CHECK(rel(l.C[0], C_fd) < tol);
}

}  // namespace

TEST_CASE("ground plane: K and C of a resting node are the contact's exact Jacobians", "[jacobians][ground]") {
  Node node;
  const GroundModel g = ground_with_friction();
  BodyState s;
  s.resize(1);
  s.x[0] = {0.01, -0.02, node.model.radius - 2e-5};  // 20 um deep
  s.v[0] = {0.0, 0.0, -1e-3};                        // pressing in, no tangential speed
  for (bool is_explicit : {false, true}) {
    INFO("explicit " << is_explicit);
    node.is_explicit = is_explicit;
    auto add = [&](const BodyState& st, Loads& l) { add_ground_contacts(g, node.model, st, node.dt, is_explicit, l); };
    check_node_jacobian(node, s, add, 1e-5);
    const Loads l = node.loads(s, add);
    CHECK(l.K[0](2, 2) == g.stiffness);
    // the friction's block is there: mu N / v_slip, capped at m / dt under the explicit step
    const double ct = is_explicit ? node.model.mass[0] / node.dt : 10 * g.damping;
    if (is_explicit)
      CHECK(l.C[0](0, 0) == Approx(ct).epsilon(1e-12));
    else
      CHECK(l.C[0](0, 0) > ct);
  }
}

TEST_CASE("ground: friction's damping is exact across the sliding direction, frozen along it", "[jacobians][ground]") {
  Node node;
  const GroundModel g = ground_with_friction();
  BodyState s;
  s.resize(1);
  s.x[0] = {0.0, 0.0, node.model.radius - 2e-5};
  for (double speed : {0.3 * g.slip_speed, 20 * g.slip_speed}) {
    INFO("tangential speed " << speed);
    s.v[0] = {speed, 0.0, 0.0};
    auto add = [&](const BodyState& st, Loads& l) { add_ground_contacts(g, node.model, st, node.dt, false, l); };
    const Loads l = node.loads(s, add);
    const Forces f = [&](const BodyState& st) { return node.loads(st, add).f; };
    const Eigen::Matrix3d C_fd = -fd_block(f, s, 0, 0, true);
    // across the sliding direction (y): exact in both regimes
    CHECK(l.C[0](1, 1) == Approx(C_fd(1, 1)).epsilon(1e-5));
    if (speed < g.slip_speed) {
      CHECK(l.C[0](0, 0) == Approx(C_fd(0, 0)).epsilon(1e-5));  // viscous: exact
    } else {
      // Coulomb: the force's size mu N does not change along the slip, the damper
      // mu N / |v_t| stands in for it (stable for any dt, docs/MODEL.md)
      CHECK(std::abs(C_fd(0, 0)) < 1e-6 * l.C[0](0, 0));
    }
  }
}

TEST_CASE("height field: K and C on a slope are the contact's exact Jacobians, friction included",
          "[jacobians][ground][terrain]") {
  Node node;
  GroundModel g = ground_with_friction();
  // a planar slope h = 0.2 x - 0.1 y on a 9 x 9 grid 1 cm apart, origin (-0.04, -0.04):
  // bilinear reproduces it, so the normal is the same everywhere on it
  g.nx = g.ny = 9;
  g.spacing = 0.01;
  g.x0 = g.y0 = -0.04;
  g.field.resize(81);
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i)
      g.field[static_cast<std::size_t>(j * 9 + i)] = 0.2 * (g.x0 + 0.01 * i) - 0.1 * (g.y0 + 0.01 * j);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, 0.1, 1.0).normalized();
  REQUIRE((g.normal_at(0.003, 0.004) - n).norm() < 1e-12);
  BodyState s;
  s.resize(1);
  const double x = 0.003, y = 0.004;
  // 20 um deep along the normal, moving into the slope along its normal
  s.x[0] = Eigen::Vector3d(x, y, g.height_at(x, y)) + (node.model.radius - 2e-5) / n.z() * Eigen::Vector3d::UnitZ();
  s.v[0] = -1e-3 * n;
  for (bool is_explicit : {false, true}) {
    INFO("explicit " << is_explicit);
    auto add = [&](const BodyState& st, Loads& l) { add_ground_contacts(g, node.model, st, node.dt, is_explicit, l); };
    check_node_jacobian(node, s, add, 1e-5);
    // the tangential (friction) block: what the implicit step takes the friction with
    const Loads l = node.loads(s, add);
    const Eigen::Vector3d t = Eigen::Vector3d::UnitY().cross(n).normalized();
    if (is_explicit)
      CHECK(t.dot(l.C[0] * t) == Approx(node.model.mass[0] / node.dt).epsilon(1e-9));
    else
      CHECK(t.dot(l.C[0] * t) > 10 * g.damping);
  }
}

TEST_CASE("obstacle face: K and C of a node pressing on a box's side are the contact's exact Jacobians",
          "[jacobians][obstacles]") {
  Node node;
  const GroundModel g = ground_with_friction();
  ObstacleSet obstacles;
  Box b;
  b.center = {0.05, 0.0, 0.02};
  b.half_extents = {0.01, 0.03, 0.02};
  b.yaw = 0.3;
  obstacles.add(Shape(b));
  std::vector<int> ids;
  obstacles.query_box(Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), ids);
  REQUIRE(!ids.empty());
  // the face at local x = -0.01, its normal -(cos yaw, sin yaw, 0); the node 20 um into it,
  // moving into it along the normal, mid-face
  const Eigen::Vector3d n(-std::cos(b.yaw), -std::sin(b.yaw), 0.0);
  const Eigen::Vector3d face = b.center + 0.01 * n + Eigen::Vector3d(0.0, 0.0, 0.005);
  BodyState s;
  s.resize(1);
  s.x[0] = face + (node.model.radius - 2e-5) * n;
  s.v[0] = -1e-3 * n;
  for (bool is_explicit : {false, true}) {
    INFO("explicit " << is_explicit);
    auto add = [&](const BodyState& st, Loads& l) {
      add_obstacle_contacts(obstacles, ids, g, node.model, st, node.dt, is_explicit, l);
    };
    check_node_jacobian(node, s, add, 1e-5);
  }
}

TEST_CASE(
    "obstacle sphere: K leaves out only the curvature term -(f_n / rho)(I - n n^T), which would make it indefinite",
    "[jacobians][obstacles]") {
  Node node;
  const GroundModel g = ground_with_friction();
  ObstacleSet obstacles;
  Sphere sp;
  sp.center = {0.0, 0.0, 0.05};
  sp.radius = 0.02;
  obstacles.add(Shape(sp));
  std::vector<int> ids;
  obstacles.query_box(Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), ids);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.4, 0.2).normalized();
  const double depth = 2e-5, rho = sp.radius + node.model.radius - depth;  // node centre to sphere centre
  BodyState s;
  s.resize(1);
  s.x[0] = sp.center + rho * n;  // at rest: the damping and friction have no position derivative
  for (bool is_explicit : {false, true}) {
    INFO("explicit " << is_explicit);
    auto add = [&](const BodyState& st, Loads& l) {
      add_obstacle_contacts(obstacles, ids, g, node.model, st, node.dt, is_explicit, l);
    };
    const Loads l = node.loads(s, add);
    REQUIRE(l.has[0]);
    const Forces f = [&](const BodyState& st) { return node.loads(st, add).f; };
    const Eigen::Matrix3d K_fd = -fd_block(f, s, 0, 0, false), C_fd = -fd_block(f, s, 0, 0, true);
    const Eigen::Matrix3d curvature = -(g.stiffness * depth / rho) * (Eigen::Matrix3d::Identity() - n * n.transpose());
    INFO("K\n" << l.K[0] << "\nfinite differences\n" << K_fd);
    CHECK(rel(l.K[0] + curvature, K_fd) < 1e-5);
    CHECK(rel(l.C[0], C_fd) < 1e-5);
  }
}

namespace {

// A straight section pair standing on planted legs, for add_leg_loads: the legs' scratch
// (frames, hips) recomputed from the body as coordinate_legs would.
struct Stand {
  MillipedeParams p;
  LegModel legs;
  BodyModel model;
  GroundModel ground;
  mutable LegState st;
  mutable LegScratch sc;
  mutable SlipScratch slip;
  BodyState body;
  double dt = 2e-3;
  Stand() {
    p.segments = 2;
    legs = LegModel::from_params(p);
    model = BodyModel::from_params(p);
    body.resize(2);
    body.x[0] = {0.0, 0.0, p.standing_height};
    body.x[1] = {-p.segment_length, 0.0, p.standing_height};
    sc.resize(2);
    init_legs(legs, body, ground, nullptr, st);
  }
  // Leg (0, s) planted at angle theta with the hip held `stretch` beyond its reach, the node
  // `sink` below its standing height.
  void plant(int s, double theta, double stretch, double sink) {
    const auto j = static_cast<std::size_t>(s);
    const double sigma = s == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d hip = body.x[0] + Eigen::Vector3d(0.0, sigma * legs.half_width, 0.0);
    st.theta[j] = theta;
    st.stance[j] = 1;
    st.anchor[j] = hip + (legs.reach + stretch) * Eigen::Vector3d(std::sin(theta), sigma * std::cos(theta), 0.0);
    st.anchor[j].z() = 0.0;
    body.x[0].z() = p.standing_height - sink;
  }
  std::vector<Eigen::Vector3d> forces(const BodyState& b, Loads* out = nullptr) const {
    for (int k = 0; k < 2; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double c = std::cos(b.heading[i]), sn = std::sin(b.heading[i]);
      sc.fwd[i] = {c, sn, 0.0};
      sc.lft[i] = {-sn, c, 0.0};
      for (int s = 0; s < 2; ++s)
        sc.hip[static_cast<std::size_t>(2 * k + s)] = b.x[i] + ((s == 0 ? 1.0 : -1.0) * legs.half_width) * sc.lft[i];
    }
    Loads l;
    l.resize(2);
    start_loads(model, 9.81, l);
    add_leg_loads(legs, model, b, dt, false, sc, slip, st, l);
    if (out) *out = l;
    return l.f;
  }
};

}  // namespace

TEST_CASE("planted legs: K and C are the legs' exact Jacobians at the rear limit, held still", "[jacobians][legs]") {
  Stand stand;
  // both legs of section 0 at the rear limit (the motor holds: no target speed), the hips
  // 20 um beyond their reach, the node 2 mm down on its legs: support, rigidity and a
  // holding motor, within the friction cone (no slip)
  for (int s = 0; s < 2; ++s) stand.plant(s, -stand.legs.theta_max, 2e-5, 2e-3);
  Loads l;
  stand.forces(stand.body, &l);
  REQUIRE(l.has[0]);
  REQUIRE(!stand.st.slipping[0]);
  REQUIRE(!stand.st.slipping[1]);
  const Forces f = [&](const BodyState& b) { return stand.forces(b); };
  const Eigen::Matrix3d K_fd = -fd_block(f, stand.body, 0, 0, false);
  const Eigen::Matrix3d C_fd = -fd_block(f, stand.body, 0, 0, true);
  INFO("K\n" << l.K[0] << "\nfinite differences\n" << K_fd);
  INFO("C\n" << l.C[0] << "\nfinite differences\n" << C_fd);
  CHECK(rel(l.K[0], K_fd) < 1e-5);
  CHECK(rel(l.C[0], C_fd) < 1e-5);
  CHECK(l.K[0](2, 2) == Approx(2 * stand.p.foot_stiffness).epsilon(1e-12));
}

TEST_CASE("planted legs mid-stroke: C exact, K leaves out only the motor's target, of order motor_gain push_speed",
          "[jacobians][legs]") {
  Stand stand;
  for (int s = 0; s < 2; ++s) stand.plant(s, 0.1, 2e-5, 2e-3);
  stand.body.v[0] = {0.01, 0.002, 0.0};
  Loads l;
  stand.forces(stand.body, &l);
  REQUIRE(!stand.st.slipping[0]);
  REQUIRE(!stand.st.slipping[1]);
  const Forces f = [&](const BodyState& b) { return stand.forces(b); };
  const Eigen::Matrix3d C_fd = -fd_block(f, stand.body, 0, 0, true);
  INFO("C\n" << l.C[0] << "\nfinite differences\n" << C_fd);
  CHECK(rel(l.C[0], C_fd) < 1e-5);
  // the motor's force motor_gain (push_speed r - v . e_t) e_t turns with the leg and grows
  // with r: the Jacobian freezes r and e_t (measured here: 0.070 N/m in the largest entry,
  // against motor_gain push_speed = 1 N/m and 2 x 500 N/m of rigidity)
  const Eigen::Matrix3d K_fd = -fd_block(f, stand.body, 0, 0, false);
  const double omitted = (l.K[0] - K_fd).cwiseAbs().maxCoeff();
  INFO("K\n" << l.K[0] << "\nfinite differences\n" << K_fd);
  CHECK(omitted < stand.p.motor_gain * stand.p.push_speed);
  CHECK(omitted < 3e-3 * l.K[0].cwiseAbs().maxCoeff());
}
