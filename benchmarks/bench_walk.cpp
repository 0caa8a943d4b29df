// Walking benchmark: the default creature (20 segments, legs, no perception) from a random
// leg start, in steps per wall second and simulated seconds per wall second, for the
// integrators and a few time steps. Measured within one run; nothing passes or fails.
//
//   bench_walk [--quick] [--only INTEGRATOR DT] [--lever-only INTEGRATOR DT [midstep]] [--crowd]
//              [--crowd-of N [TOTAL]]
//     --only: one run, e.g. for a profiler; --lever-only: one run with implicit_bending and
//     foot_slip "coulomb" (and rule_timing "midstep"), and its profile; --crowd: only the many-creatures table;
//     --crowd-of N [TOTAL]: N creatures a world, ~TOTAL (1000) in all, steps 250-350 (crowd_cost), e.g. for a
//     profiler
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include <cmath>
#include <random>

#include <millipede/millipede.hpp>

using namespace millipede;
using Clock = std::chrono::steady_clock;

namespace {

double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Result {
  double steps_per_s, real_time_factor, head_x;
  double cpu_steps_per_s = 0.0, cpu_real_time_factor = 0.0;  // by the stepping thread's CPU time
  Profile profile{};
};

// The accuracy lever (docs/gait.md, "Time step with foot_slip"): the bending in the solve
// and the feet's Coulomb slide, with which the walking speed holds within 2% to dt = 10 ms
// (12 ms: +2.1% in body lengths a cycle); rule_timing "midstep" as an option.
struct Lever {
  bool bending = false;  // WorldParams::implicit_bending
  bool coulomb = false;  // MillipedeParams::foot_slip = coulomb
  bool midstep = false;  // MillipedeParams::rule_timing = midstep
};

Result run(Integrator integrator, double dt, double seconds, bool legs = true, bool coordination = true,
           bool profiling = false, Lever lever = {}) {
  WorldParams wp;
  wp.integrator = integrator;
  wp.implicit_bending = lever.bending;
  wp.dt = dt;
  wp.seed = 1;
  World w(wp);
  Placement pl;
  pl.random_legs = legs;
  pl.brain = false;  // no perception: it walks straight on
  MillipedeParams p;
  p.legs = legs;
  p.leg_coordination = coordination;
  if (lever.coulomb) p.foot_slip = FootSlip::coulomb;
  if (lever.midstep) p.rule_timing = RuleTiming::midstep;
  Millipede& m = w.add_millipede(p, pl);
  const auto steps = static_cast<std::int64_t>(seconds / dt);
  w.step(steps / 10);  // warm up
  w.set_profiling(profiling);
  const auto t0 = Clock::now();
  const double c0 = thread_seconds();
  w.step(steps);
  const double cpu = thread_seconds() - c0;
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  Result r{static_cast<double>(steps) / wall, seconds / wall, m.positions()(0, 0)};
  r.cpu_steps_per_s = static_cast<double>(steps) / cpu;
  r.cpu_real_time_factor = seconds / cpu;
  r.profile = w.profile();
  return r;
}

// Many creatures in one world: `count` default millipedes with brains, their heads on a
// square lattice 0.4 m apart (the 20 cm bodies do not reach each other), random headings
// and leg starts; CPU time of the stepping thread per creature-step [us], and its profile
// (summed). Every count is timed over the same part of the walk, steps `warm` to
// `warm + steps` after the random start (the first steps, out of random leg states, cost
// more than the walk that follows), in as many worlds, one after the other, as make about
// 1000 creatures in all: so one creature alone and 1000 together are measured over the same
// creature-steps, differing only in how many share the world.
double crowd_cost(int count, std::int64_t warm, std::int64_t steps, Profile* profile = nullptr, int total = 1000) {
  const int worlds = std::max(1, (total + count - 1) / count);
  std::mt19937_64 gen(1);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  double cpu = 0.0;
  if (profile) *profile = Profile{};
  for (int r = 0; r < worlds; ++r) {
    WorldParams wp;
    wp.seed = static_cast<std::uint64_t>(1 + r);
    World w(wp);
    const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
    for (int k = 0; k < count; ++k) {
      Placement pl;
      pl.x = 0.4 * (k % side);
      pl.y = 0.4 * (k / side);
      pl.heading = heading(gen);
      pl.random_legs = true;
      w.add_millipede(MillipedeParams{}, pl);
    }
    w.step(warm);
    w.set_profiling(profile != nullptr);
    const double c0 = thread_seconds();
    w.step(steps);
    cpu += thread_seconds() - c0;
    if (profile) {
      const Profile& q = w.profile();
      Profile& t = *profile;
      t.control += q.control, t.near += q.near, t.legs += q.legs, t.mechanics += q.mechanics;
      t.loads += q.loads, t.solve += q.solve, t.update += q.update, t.headings += q.headings;
      t.check += q.check, t.legless += q.legless, t.other += q.other, t.step += q.step, t.steps += q.steps;
    }
  }
  return 1e6 * cpu / static_cast<double>(steps * count * worlds);
}

// The profile of a run, stage by stage: us per step and share of the step; with `vs`, a
// second run's beside it (us per step) and the ratio of the first to it.
void print_profile(const Profile& p, const Profile* vs = nullptr, const char* vs_name = nullptr) {
  struct Row {
    const char* name;
    double s;
  };
  auto rows_of = [](const Profile& q) {
    return std::vector<Row>{{"0 control", q.control},
                            {"1 near", q.near},
                            {"2 legs", q.legs},
                            {"3 mechanics", q.mechanics},
                            {"  3a loads", q.loads},
                            {"  3b solve", q.solve},
                            {"  3c update", q.update},
                            {"  (3 between bodies, rest)", q.mechanics - q.loads - q.solve - q.update},
                            {"4 headings", q.headings},
                            {"5 check and backups", q.check},
                            {"6 legless headings", q.legless},
                            {"eating, recorders", q.other},
                            {"(loop, not in a stage)", q.step - q.control - q.near - q.legs - q.mechanics - q.headings -
                                                           q.check - q.legless - q.other},
                            {"step", q.step}};
  };
  const double per = 1e6 / static_cast<double>(std::max<std::int64_t>(p.steps, 1));
  const auto rows = rows_of(p);
  std::vector<Row> other;
  double vper = 0.0;
  if (vs) {
    other = rows_of(*vs);
    vper = 1e6 / static_cast<double>(std::max<std::int64_t>(vs->steps, 1));
    std::printf("    %-30s %8s %8s %10s %8s\n", "", "us/step", "share", vs_name, "ratio");
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const bool last = i + 1 == rows.size();
    if (last && !vs) {
      std::printf("    %-30s %8.3f us/step (wall, %lld steps)\n", "step", p.step * per,
                  static_cast<long long>(p.steps));
    } else if (!vs) {
      std::printf("    %-30s %8.3f us/step %6.1f%%\n", rows[i].name, rows[i].s * per, 100.0 * rows[i].s / p.step);
    } else {
      const double a = rows[i].s * per, b = other[i].s * vper;
      std::printf("    %-30s %8.3f %7.1f%% %10.3f %8.2f\n", rows[i].name, a, 100.0 * rows[i].s / p.step, b,
                  b > 0.0 ? a / b : 0.0);
    }
  }
}

}  // namespace

void print_crowd(bool quick) {
  // every count over the same steps of the walk, ~1000 creatures in all (crowd_cost)
  const std::int64_t warm = quick ? 60 : 250, steps = quick ? 30 : 100;
  std::printf(
      "\nmany creatures in one world (brains on, 0.4 m apart; steps %lld-%lld of the walk, ~1000 "
      "creatures a count; thread CPU time, best of %d, this run):\n",
      static_cast<long long>(warm), static_cast<long long>(warm + steps), quick ? 1 : 3);
  std::printf("%10s %22s %14s\n", "creatures", "us per creature-step", "vs one alone");
  double one = 0.0;
  const int repeats = quick ? 1 : 3;  // the best of: the same work each time, slowed only by what else runs
  for (int count : {1, 16, 256, 1000}) {
    double us = 1e300;
    for (int r = 0; r < repeats; ++r) us = std::min(us, crowd_cost(count, warm, steps));
    if (count == 1) one = us;
    std::printf("%10d %22.3f %14.2f\n", count, us, us / one);
    std::fflush(stdout);
  }
  Profile p, alone;
  crowd_cost(1000, warm, steps, &p);
  crowd_cost(1, warm, steps, &alone);
  std::printf("  World::profile at 1000 creatures (per creature-step, wall clock), beside one alone:\n");
  p.steps *= 1000;
  print_profile(p, &alone, "one alone");
}

int main(int argc, char** argv) {
  bool quick = false;
  bool crowd_only = false;
  const char* only = nullptr;
  double only_dt = 0.0;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[a], "--crowd") == 0) {
      crowd_only = true;
    } else if (std::strcmp(argv[a], "--crowd-of") == 0 && a + 1 < argc) {
      // one crowd of that many creatures, e.g. for a profiler
      const int count = std::atoi(argv[++a]);
      const int total = a + 1 < argc && argv[a + 1][0] != '-' ? std::atoi(argv[++a]) : 1000;
      std::printf("%d creatures a world, %d in all: %.3f us per creature-step\n", count, total,
                  crowd_cost(count, 250, 100, nullptr, total));
      return 0;
    } else if (std::strcmp(argv[a], "--only") == 0 && a + 2 < argc) {
      only = argv[a + 1];
      only_dt = std::atof(argv[a + 2]);
      a += 2;
    } else if (std::strcmp(argv[a], "--lever-only") == 0 && a + 2 < argc) {
      // one run with the accuracy lever, e.g. for a profiler: INTEGRATOR DT, implicit_bending
      // and foot_slip coulomb; its World::profile
      const Integrator integrator = parse_integrator(argv[a + 1]);
      const double dt = std::atof(argv[a + 2]);
      a += 2;
      const bool midstep = a + 1 < argc && std::strcmp(argv[a + 1], "midstep") == 0;
      if (midstep) ++a;
      const Result r = run(integrator, dt, quick ? 5.0 : 30.0, true, true, true, Lever{true, true, midstep});
      std::printf(
          "%s, implicit_bending, foot_slip coulomb%s, dt %g: %.0fx real time (CPU), %.3f us/step, "
          "head x %.17g m\n",
          to_string(integrator), midstep ? ", rule_timing midstep" : "", dt, r.cpu_real_time_factor,
          1e6 / r.cpu_steps_per_s, r.head_x);
      print_profile(r.profile);
      return 0;
    } else {
      std::fprintf(
          stderr,
          "usage: bench_walk [--quick] [--only INTEGRATOR DT] [--lever-only INTEGRATOR DT [midstep]] [--crowd] "
          "[--crowd-of N [TOTAL]]\n");
      return 2;
    }
  }
  if (crowd_only) {
    print_crowd(quick);
    return 0;
  }
  const double seconds = quick ? 5.0 : 30.0;
  std::printf("millipede %s walking benchmark: default millipede (20 segments, 40 legs), random start, %g s\n\n",
              version, seconds);
  std::printf("%16s %8s %14s %22s %21s %14s\n", "integrator", "dt [s]", "steps / s", "simulated s / wall s",
              "simulated s / CPU s", "head x [m]");
  const Integrator all[] = {Integrator::implicit, Integrator::bdf2, Integrator::implicit_scalar,
                            Integrator::explicit_euler};
  for (Integrator integrator : all) {
    if (only && std::strcmp(only, to_string(integrator)) != 0) continue;
    for (double dt : {5e-4, 1e-3, 2e-3, 4e-3}) {
      if (only && dt != only_dt) continue;
      try {
        const Result r = run(integrator, dt, seconds);
        std::printf("%16s %8g %14.0f %22.0f %21.0f %14.3f\n", to_string(integrator), dt, r.steps_per_s,
                    r.real_time_factor, r.cpu_real_time_factor, r.head_x);
      } catch (const SimulationError& e) {
        std::printf("%16s %8g %14s %22s %21s %14s\n", to_string(integrator), dt, "diverged", "-", "-", "-");
      }
      std::fflush(stdout);
    }
  }
  if (only) return 0;
  // The accuracy lever (docs/gait.md, "Time step with foot_slip"): with the bending in the
  // solve and the feet's Coulomb slide the walking speed holds within 2% of its dt -> 0 value
  // to dt = 10 ms (50 starts; 12 ms +2.1% in body lengths a cycle). Each row the best of 5
  // runs, thread CPU time, in this run.
  std::printf(
      "\nthe accuracy lever: implicit_bending and foot_slip \"coulomb\" (speed within 2%% to 10 ms; "
      "docs/gait.md); best of 5, thread CPU:\n");
  auto best = [&](Integrator integrator, double dt, Lever lever) {
    Result b{};
    for (int rep = 0; rep < 5; ++rep) {
      const Result r = run(integrator, dt, seconds, true, true, false, lever);
      if (r.cpu_steps_per_s > b.cpu_steps_per_s) b = r;
    }
    return b;
  };
  const Result base = best(Integrator::implicit, WorldParams{}.dt, Lever{});
  std::printf("  %-44s %8.3f us/step %8.0fx real time\n", "default (implicit, foot_slip motor), 2 ms",
              1e6 / base.cpu_steps_per_s, base.cpu_real_time_factor);
  const struct {
    Integrator integrator;
    double dt;
    Lever lever;
    const char* name;
  } rows[] = {{Integrator::implicit, 4e-3, {true, true}, "implicit, bending, coulomb, 4 ms"},
              {Integrator::implicit, 6e-3, {true, true}, "implicit, bending, coulomb, 6 ms"},
              {Integrator::implicit, 8e-3, {true, true}, "implicit, bending, coulomb, 8 ms"},
              {Integrator::bdf2, 8e-3, {true, true}, "bdf2, coulomb, 8 ms"},
              {Integrator::implicit, 10e-3, {true, true}, "implicit, bending, coulomb, 10 ms"},
              {Integrator::implicit, 12e-3, {true, true}, "implicit, bending, coulomb, 12 ms"},
              {Integrator::implicit, 12e-3, {true, true, true}, "implicit, bending, coulomb, midstep, 12 ms"},
              {Integrator::implicit, 8e-3, {true, false}, "implicit, bending, motor, 8 ms (speed -13%)"}};
  for (const auto& row : rows) {
    try {
      const Result r = best(row.integrator, row.dt, row.lever);
      std::printf("  %-44s %8.3f us/step %8.0fx real time, %.2fx the default\n", row.name, 1e6 / r.cpu_steps_per_s,
                  r.cpu_real_time_factor, r.cpu_real_time_factor / base.cpu_real_time_factor);
    } catch (const SimulationError&) {
      std::printf("  %-44s diverged\n", row.name);
    }
    std::fflush(stdout);
  }
  // Where a step's time goes, at the default dt, in this run: the same 20-node body with
  // no legs (the implicit solve, ground contacts and friction, bending: a floor under any
  // work on the legs), and with legs that cycle without the coordination rules.
  const double dt = WorldParams{}.dt;
  const Result walk = run(Integrator::implicit, dt, seconds);
  const Result free_legs = run(Integrator::implicit, dt, seconds, true, false);
  const Result body = run(Integrator::implicit, dt, seconds, false);
  std::printf("\nwhere the time goes (implicit, dt = %g s, this run):\n", dt);
  std::printf("  (thread CPU time)\n");
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "walking (default)", 1e6 / walk.cpu_steps_per_s,
              walk.cpu_real_time_factor);
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "legs without coordination rules",
              1e6 / free_legs.cpu_steps_per_s, free_legs.cpu_real_time_factor);
  std::printf("  %-44s %8.2f us/step %8.0fx real time\n", "the same body without legs", 1e6 / body.cpu_steps_per_s,
              body.cpu_real_time_factor);
  std::printf("  the body alone takes %.0f%% of a walking step; 1000x real time needs %.2f us per step\n",
              100.0 * walk.cpu_steps_per_s / body.cpu_steps_per_s, 1e6 * dt / 1000.0);
  // World::profile of the walking run, and what its clock reads cost: the same run with
  // the timers off and on, by the stepping thread's CPU time
  const Result off = run(Integrator::implicit, dt, seconds);
  const Result on = run(Integrator::implicit, dt, seconds, true, true, true);
  std::printf("\nWorld::profile of the walking run (implicit, dt = %g s):\n", dt);
  print_profile(on.profile);
  std::printf(
      "  timers off: %.3f us/step (%.0fx real time), on: %.3f us/step (%.0fx), by thread CPU time: "
      "the timers cost %+.1f%%\n",
      1e6 / off.cpu_steps_per_s, off.cpu_real_time_factor, 1e6 / on.cpu_steps_per_s, on.cpu_real_time_factor,
      100.0 * (off.cpu_steps_per_s / on.cpu_steps_per_s - 1.0));
  print_crowd(quick);
  return 0;
}
