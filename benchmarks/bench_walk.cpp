// Walking benchmark: the default creature (20 segments, legs, no perception) from a random
// leg start, in steps per wall second and simulated seconds per wall second, for the
// integrators and a few time steps. Measured within one run; nothing passes or fails.
//
//   bench_walk [--quick] [--only INTEGRATOR DT]   (--only: one run, e.g. for a profiler)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <millipede/millipede.hpp>

using namespace millipede;
using Clock = std::chrono::steady_clock;

namespace {

struct Result {
  double steps_per_s, real_time_factor, head_x;
};

Result run(Integrator integrator, double dt, double seconds, bool legs = true, bool coordination = true) {
  WorldParams wp;
  wp.integrator = integrator;
  wp.dt = dt;
  wp.seed = 1;
  World w(wp);
  Placement pl;
  pl.random_legs = legs;
  pl.brain = false;  // no perception: it walks straight on
  MillipedeParams p;
  p.legs = legs;
  p.leg_coordination = coordination;
  Millipede& m = w.add_millipede(p, pl);
  const auto steps = static_cast<std::int64_t>(seconds / dt);
  w.step(steps / 10);  // warm up
  const auto t0 = Clock::now();
  w.step(steps);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  return {static_cast<double>(steps) / wall, seconds / wall, m.positions()(0, 0)};
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  const char* only = nullptr;
  double only_dt = 0.0;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[a], "--only") == 0 && a + 2 < argc) {
      only = argv[a + 1];
      only_dt = std::atof(argv[a + 2]);
      a += 2;
    } else {
      std::fprintf(stderr, "usage: bench_walk [--quick] [--only INTEGRATOR DT]\n");
      return 2;
    }
  }
  const double seconds = quick ? 5.0 : 30.0;
  std::printf("millipede %s walking benchmark: default millipede (20 segments, 40 legs), random start, %g s\n\n",
              version, seconds);
  std::printf("%16s %8s %14s %22s %14s\n", "integrator", "dt [s]", "steps / s", "simulated s / wall s", "head x [m]");
  const Integrator all[] = {Integrator::implicit, Integrator::bdf2, Integrator::implicit_scalar,
                            Integrator::explicit_euler};
  for (Integrator integrator : all) {
    if (only && std::strcmp(only, to_string(integrator)) != 0) continue;
    for (double dt : {5e-4, 1e-3, 2e-3, 4e-3}) {
      if (only && dt != only_dt) continue;
      try {
        const Result r = run(integrator, dt, seconds);
        std::printf("%16s %8g %14.0f %22.0f %14.3f\n", to_string(integrator), dt, r.steps_per_s, r.real_time_factor,
                    r.head_x);
      } catch (const SimulationError& e) {
        std::printf("%16s %8g %14s %22s %14s\n", to_string(integrator), dt, "diverged", "-", "-");
      }
      std::fflush(stdout);
    }
  }
  if (only) return 0;
  // Where a step's time goes, at the default dt, in this run: the same 20-node body with
  // no legs (the implicit solve, ground contacts and friction, bending: a floor under any
  // work on the legs), and with legs that cycle without the coordination rules.
  const double dt = WorldParams{}.dt;
  const Result walk = run(Integrator::implicit, dt, seconds);
  const Result free_legs = run(Integrator::implicit, dt, seconds, true, false);
  const Result body = run(Integrator::implicit, dt, seconds, false);
  std::printf("\nwhere the time goes (implicit, dt = %g s, this run):\n", dt);
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "walking (default)", 1e6 / walk.steps_per_s,
              walk.real_time_factor);
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "legs without coordination rules", 1e6 / free_legs.steps_per_s,
              free_legs.real_time_factor);
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "the same body without legs", 1e6 / body.steps_per_s,
              body.real_time_factor);
  std::printf("  the body alone takes %.0f%% of a walking step; 1000x real time needs %.2f us per step\n",
              100.0 * walk.steps_per_s / body.steps_per_s, 1e6 * dt / 1000.0);
  return 0;
}
