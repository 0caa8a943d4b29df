// Integrator benchmark: cost per node-step of each integrator from N = 10 to 10^5, the
// paper's dense-inverse implicit step as the reference, and where each integrator stops
// being stable. Ratios are measured within one run (the machines are noisy); nothing
// here passes or fails.
//
//   bench_integrators [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mechanics/native/contacts.hpp"
#include "mechanics/native/integrators.hpp"
#include "scenes.hpp"
#include "state/body.hpp"

using namespace millipede;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Time World::step (the real path: loads, integrate, headings, checks) per node-step [ns].
// bending: the default bending stiffness (else the paper's body, k_b = 0), taken into the
// solve if implicit_bending (bdf2 always does).
double ns_per_node_step(Integrator integrator, int n, bool on_ground, double budget_s, bool bending = false,
                        bool implicit_bending = false) {
  MillipedeParams p = scenes::body_only();
  p.segments = n;
  if (bending) p.bending_stiffness = MillipedeParams{}.bending_stiffness;
  WorldParams wp = on_ground ? WorldParams{} : scenes::free_space(integrator, 1e-3);
  wp.integrator = integrator;
  wp.implicit_bending = implicit_bending;
  wp.dt = 1e-3;  // both cases at 1 ms: within the explicit integrator's ground limit
  World w(wp);
  if (on_ground) {
    Millipede& m = w.add_millipede(p);
    w.step(20);  // settle: every node in ground contact
    (void)m;
  } else {
    scenes::perturbed_chain(w, p, 0.001);
  }
  std::int64_t steps = 1;
  double elapsed = 0.0;
  // grow the batch until it lasts long enough to time; the best of three batches
  for (;;) {
    const auto t0 = Clock::now();
    w.step(steps);
    elapsed = seconds_since(t0);
    if (elapsed > budget_s / 4) break;
    steps *= 2;
  }
  double best = elapsed;
  for (int r = 0; r < 2; ++r) {
    const auto t0 = Clock::now();
    w.step(steps);
    best = std::min(best, seconds_since(t0));
  }
  return best * 1e9 / (static_cast<double>(steps) * n);
}

// The paper's step: the scalar implicit system, solved by a dense inverse (eq. 13),
// x' = A^{-1} b. Free space, so that x, y and z share one matrix as in the paper.
// Returns ns per node-step and the largest difference from the Thomas solve [m].
double dense_inverse_ns(int n, double budget_s, double& max_diff) {
  MillipedeParams p = scenes::body_only();
  p.segments = n;
  World w(scenes::free_space(Integrator::implicit_scalar, 1e-3));
  scenes::perturbed_chain(w, p, 0.001);
  const BodyModel model = BodyModel::from_params(p);
  BodyState state;
  state.resize(n);
  const auto& m = w.millipede(0);
  for (int i = 0; i < n; ++i) {
    state.x[static_cast<std::size_t>(i)] = m.positions().row(i).transpose();
    state.v[static_cast<std::size_t>(i)] = m.velocities().row(i).transpose();
  }
  Loads loads;
  loads.resize(n);
  Workspace ws;
  ws.resize(n, Integrator::implicit_scalar);
  const double dt = 1e-3;
  Eigen::MatrixXd a(n, n);
  Eigen::MatrixXd b(n, 3);
  auto dense_step = [&](BodyState& s) {
    assemble_implicit_scalar(model, loads, dt, s, ws);
    a.setZero();
    for (int i = 0; i < n; ++i) {
      a(i, i) = ws.sdiag[static_cast<std::size_t>(i)](0);  // x, y, z share it here
      b.row(i) = ws.rhs[static_cast<std::size_t>(i)].transpose();
      if (i + 1 < n) a(i, i + 1) = a(i + 1, i) = ws.soff[static_cast<std::size_t>(i)];
    }
    const Eigen::MatrixXd u = a.inverse() * b;
    for (int i = 0; i < n; ++i) {
      s.x[static_cast<std::size_t>(i)] += u.row(i).transpose();
      s.v[static_cast<std::size_t>(i)] = u.row(i).transpose() / dt;
    }
  };
  // check it against the library's Thomas solve, one step
  BodyState thomas = state;
  Workspace ws2;
  ws2.resize(n, Integrator::implicit_scalar);
  step_implicit_scalar(model, loads, dt, thomas, ws2);
  BodyState dense = state;
  dense_step(dense);
  max_diff = 0.0;
  for (int i = 0; i < n; ++i) {
    max_diff = std::max(
        max_diff, (dense.x[static_cast<std::size_t>(i)] - thomas.x[static_cast<std::size_t>(i)]).cwiseAbs().maxCoeff());
  }
  int steps = 0;
  const auto t0 = Clock::now();
  do {
    dense_step(state);
    ++steps;
  } while (seconds_since(t0) < budget_s);
  return seconds_since(t0) * 1e9 / (static_cast<double>(steps) * n);
}

// 2000 steps of a perturbed free chain at dt = dt_multiple * sqrt(m/k): "ok", "raised"
// (SimulationError: non-finite or runaway) or "bent" (finite, but a link off its rest
// length by more than 50%: a numerically wrecked body).
const char* stability(Integrator integrator, double dt_multiple) {
  MillipedeParams p = scenes::body_only();
  World w(scenes::free_space(integrator, dt_multiple * scenes::explicit_limit(p)));
  Millipede& m = scenes::perturbed_chain(w, p, 0.002);
  try {
    w.step(2000);
  } catch (const SimulationError&) {
    return "raised";
  }
  for (int i = 0; i + 1 < p.segments; ++i) {
    const double l = (m.positions().row(i + 1) - m.positions().row(i)).norm();
    if (std::abs(l / p.segment_length - 1.0) > 0.5) return "bent";
  }
  return "ok";
}

// The largest stable multiple, by bisection between lo (stable) and hi (not).
double stability_limit(Integrator integrator, double lo, double hi) {
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::strcmp(stability(integrator, mid), "ok") == 0 ? lo : hi) = mid;
  }
  return lo;
}

std::string machine() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  const char* dense_csv = nullptr;  // --dense-csv FILE: the dense inverse's column alone, as CSV (benchmarks/suite.py)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    if (std::strcmp(argv[i], "--dense-csv") == 0 && i + 1 < argc) dense_csv = argv[++i];
  }
  if (dense_csv) {
    std::FILE* f = std::fopen(dense_csv, "w");
    if (!f) {
      std::fprintf(stderr, "bench_integrators: cannot write %s\n", dense_csv);
      return 1;
    }
    std::fprintf(f, "N,ns_per_node_step,max_diff_m\n");
    for (int n : {10, 100, 1000}) {
      if (quick && n > 10) break;
      double diff = 0.0;
      const double ns = dense_inverse_ns(n, quick ? 0.05 : 1.0, diff);
      std::fprintf(f, "%d,%.6g,%.3g\n", n, ns, diff);
    }
    std::fclose(f);
    return 0;
  }
  const double budget = quick ? 0.05 : 0.4;
  std::printf("millipede %s integrator benchmark\n", version);
  std::printf("machine: %s; compiler: %s; one thread\n\n", machine().c_str(), __VERSION__);

  const Integrator all[] = {Integrator::implicit, Integrator::implicit_scalar, Integrator::explicit_euler};
  const int sizes[] = {10, 100, 1000, 10000, 100000};
  std::map<std::pair<int, int>, double> free_ns;
  for (bool on_ground : {false, true}) {
    std::printf("%s\n", on_ground
                            ? "body resting on the ground (gravity, contacts and friction at every node), dt = 1 ms"
                            : "free chain (no gravity, no ground), dt = 1 ms");
    std::printf("%8s %14s %16s %12s %16s\n", "N", "implicit", "implicit_scalar", "explicit",
                on_ground ? "" : "dense inverse");
    std::printf("%8s %14s %16s %12s %16s\n", "", "ns/node-step", "ns/node-step", "ns/node-step",
                on_ground ? "" : "ns/node-step");
    for (int n : sizes) {
      std::printf("%8d", n);
      for (Integrator integrator : all) {
        const double ns = ns_per_node_step(integrator, n, on_ground, budget);
        if (!on_ground) free_ns[{static_cast<int>(integrator), n}] = ns;
        std::printf(" %*.1f",
                    integrator == Integrator::implicit_scalar ? 16 : (integrator == Integrator::implicit ? 14 : 12),
                    ns);
        std::fflush(stdout);
      }
      if (!on_ground && n <= 1000) {
        double diff = 0.0;
        const double ns = dense_inverse_ns(n, quick ? 0.2 : 1.0, diff);
        free_ns[{-1, n}] = ns;
        std::printf(" %16.1f   (dense vs Thomas: %.1e m)", ns, diff);
      }
      std::printf("\n");
    }
    std::printf("\n");
  }
  // the bending stiffness in the system: the pentadiagonal solve against the tridiagonal
  // one with the bending explicit, free chain (every coupling block a general 3x3)
  std::printf("free chain with the default bending stiffness (k_b = %g N m), dt = 1 ms\n",
              MillipedeParams{}.bending_stiffness);
  std::printf("%8s %22s %22s %14s %10s\n", "N", "implicit (explicit k_b)", "implicit_bending", "bdf2", "ratio");
  std::printf("%8s %22s %22s %14s %10s\n", "", "ns/node-step", "ns/node-step", "ns/node-step", "pent/tri");
  std::map<int, double> tri, pent;
  for (int n : sizes) {
    tri[n] = ns_per_node_step(Integrator::implicit, n, false, budget, true, false);
    pent[n] = ns_per_node_step(Integrator::implicit, n, false, budget, true, true);
    const double bdf2 = ns_per_node_step(Integrator::bdf2, n, false, budget, true);
    std::printf("%8d %22.1f %22.1f %14.1f %10.2f\n", n, tri[n], pent[n], bdf2, pent[n] / tri[n]);
    std::fflush(stdout);
  }
  std::printf("  implicit_bending cost per node, N = 1e5 / N = 1e3: %.2f\n\n", pent[100000] / pent[1000]);

  const double imp3 = free_ns[{0, 1000}], imp5 = free_ns[{0, 100000}], dense3 = free_ns[{-1, 1000}];
  std::printf("ratios (free chain, this run):\n");
  std::printf("  implicit at N = 1e5: %.1f ns per node-step (goal <= 100)\n", imp5);
  std::printf("  implicit cost per node, N = 1e5 / N = 1e3: %.2f (goal <= 1.5)\n", imp5 / imp3);
  std::printf("  dense inverse / implicit at N = 1000: %.0fx (goal >= 1000x)\n", dense3 / imp3);
  std::printf("  implicit / explicit at N = 1e5: %.2f\n\n", imp5 / free_ns[{2, 100000}]);

  std::printf("stability: 2000 steps of a perturbed free 20-node chain at dt = c * sqrt(m/k) = c * %.2e s\n",
              scenes::explicit_limit());
  const double multiples[] = {0.25, 0.5, 0.9, 1.0, 1.5, 2.0, 5.0, 10.0, 20.0, 100.0, 300.0, 1000.0};
  std::printf("%18s", "c =");
  for (double c : multiples) std::printf(" %7g", c);
  std::printf("\n");
  for (Integrator integrator :
       {Integrator::implicit, Integrator::bdf2, Integrator::implicit_scalar, Integrator::explicit_euler}) {
    std::printf("%18s", to_string(integrator));
    for (double c : multiples) std::printf(" %7s", stability(integrator, c));
    std::printf("\n");
  }
  std::printf("largest stable c (bisection): explicit %.3f, implicit_scalar %.3f\n",
              stability_limit(Integrator::explicit_euler, 0.25, 20.0),
              stability_limit(Integrator::implicit_scalar, 0.25, 20.0));
  return 0;
}
