// Walking benchmark: the default creature (20 segments, legs, no perception) from a random
// leg start, in steps per wall second and simulated seconds per wall second, for the
// integrators and a few time steps. Measured within one run; nothing passes or fails.
//
//   bench_walk [--quick]
#include <chrono>
#include <cstdio>
#include <cstring>

#include <millipede/millipede.hpp>

using namespace millipede;
using Clock = std::chrono::steady_clock;

namespace {

struct Result {
  double steps_per_s, real_time_factor, head_x;
};

Result run(Integrator integrator, double dt, double seconds) {
  WorldParams wp;
  wp.integrator = integrator;
  wp.dt = dt;
  wp.seed = 1;
  World w(wp);
  Placement pl;
  pl.random_legs = true;
  pl.brain = false;  // no perception: it walks straight on
  Millipede& m = w.add_millipede(MillipedeParams{}, pl);
  const auto steps = static_cast<std::int64_t>(seconds / dt);
  w.step(steps / 10);  // warm up
  const auto t0 = Clock::now();
  w.step(steps);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  return {static_cast<double>(steps) / wall, seconds / wall, m.positions()(0, 0)};
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double seconds = quick ? 5.0 : 30.0;
  std::printf("millipede %s walking benchmark: default millipede (20 segments, 40 legs), random start, %g s\n\n",
              version, seconds);
  std::printf("%16s %8s %14s %22s %14s\n", "integrator", "dt [s]", "steps / s", "simulated s / wall s", "head x [m]");
  const Integrator all[] = {Integrator::implicit, Integrator::implicit_scalar, Integrator::explicit_euler};
  for (Integrator integrator : all) {
    for (double dt : {5e-4, 1e-3, 2e-3}) {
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
  return 0;
}
