// Perception benchmark: the cost of a control tick (antennas against the obstacles, smell,
// brain) and of the per-step obstacle broadphase, against the number of obstacles, at a
// constant density of obstacles (the field grows with their number, so the millipede's
// surroundings stay alike and only the broadphase sees the difference). Then the default
// scene: 50 obstacles and 10 food sources. Ratios within one run; nothing passes or fails.
//
//   bench_perception [--quick] [--scene]   (--scene: the default scene alone, e.g. for a profiler)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include <millipede/millipede.hpp>

#include "scenes.hpp"

using namespace millipede;
using Clock = std::chrono::steady_clock;

namespace {

// A field of `count` random boxes, spheres and cylinders, 1 per 0.04 m^2, none within
// 0.3 m of the origin (where the millipede starts); `meshes`: the same shapes as triangle
// meshes (a box 12 triangles, a sphere 320, a cylinder 128). Returns the triangles added.
int add_field(World& w, int count, unsigned seed, bool meshes = false) {
  std::mt19937_64 gen(seed);
  const double half = 0.5 * std::sqrt(count * 0.04);
  std::uniform_real_distribution<double> pos(-half, half), size(0.01, 0.04), angle(0.0, M_PI);
  int added = 0;
  while (added < count) {
    const double x = pos(gen), y = pos(gen);
    if (std::hypot(x, y) < 0.3) continue;
    const double s = size(gen);
    switch (added % 3) {
      case 0: {
        const Box b{Eigen::Vector3d(x, y, s), Eigen::Vector3d(s, 0.6 * s, s), angle(gen)};
        w.add_obstacle(meshes ? Shape(scenes::box_mesh(b)) : Shape(b));
        break;
      }
      case 1: {
        const Sphere b{Eigen::Vector3d(x, y, 0.5 * s), s};
        w.add_obstacle(meshes ? Shape(scenes::icosphere_mesh(b.center, b.radius)) : Shape(b));
        break;
      }
      default: {
        const Cylinder b{Eigen::Vector3d(x, y, s), 0.7 * s, 2 * s};
        w.add_obstacle(meshes ? Shape(scenes::prism_mesh(b)) : Shape(b));
        break;
      }
    }
    ++added;
  }
  int triangles = 0;
  for (int id = 0; id < w.obstacle_count(); ++id) {
    if (const auto* m = std::get_if<Mesh>(&w.obstacle(id))) triangles += static_cast<int>(m->triangles.rows());
  }
  return triangles;
}

double seconds_of(World& w, std::int64_t steps) {
  const auto t0 = Clock::now();
  w.step(steps);
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Scene {
  double real_time, slowest, fastest;
  std::size_t eaten;
  int triangles;
};

// The default scene: 50 obstacles, 10 food, default control period, a brain; over several
// fields (one trajectory's cost depends on how long it spends against obstacles).
// lever_dt > 0: the accuracy lever (implicit_bending, foot_slip coulomb: docs/gait.md) at that
// dt [s], with rule_timing midstep if `midstep`.
Scene default_scene(int fields, double seconds, bool meshes, double lever_dt = 0.0, bool midstep = false) {
  const bool lever = lever_dt > 0.0;
  double total_wall = 0.0;
  Scene r{0.0, 1e300, 0.0, 0, 0};
  for (int f = 0; f < fields; ++f) {
    WorldParams wp;
    wp.seed = static_cast<std::uint64_t>(3 + f);
    if (lever) {
      wp.dt = lever_dt;
      wp.implicit_bending = true;
    }
    World w(wp);
    r.triangles += add_field(w, 50, 11 + f, meshes);
    std::mt19937_64 gen(static_cast<std::uint64_t>(5 + f));
    std::uniform_real_distribution<double> pos(-0.6, 0.6);
    for (int i = 0; i < 10; ++i) w.add_food(pos(gen), pos(gen));
    Placement pl;
    pl.random_legs = true;
    MillipedeParams p;
    if (lever) p.foot_slip = FootSlip::coulomb;
    if (midstep) p.rule_timing = RuleTiming::midstep;
    w.add_millipede(p, pl);
    const double wall = seconds_of(w, static_cast<std::int64_t>(std::llround(seconds / wp.dt)));
    total_wall += wall;
    r.slowest = std::min(r.slowest, seconds / wall);
    r.fastest = std::max(r.fastest, seconds / wall);
    r.eaten += w.events().size();
  }
  r.real_time = fields * seconds / total_wall;
  r.triangles /= fields;
  return r;
}

// Wall time per step [us] of a millipede among `count` obstacles; brain ticking every step
// or no brain.
double us_per_step(int count, bool brain, std::int64_t steps) {
  WorldParams wp;
  wp.seed = 1;
  wp.control_period = wp.dt;  // a control tick every step
  World w(wp);
  add_field(w, count, 7);
  Placement pl;
  pl.random_legs = true;
  pl.brain = brain;
  w.add_millipede(MillipedeParams{}, pl);
  w.step(steps / 10);
  double best = 1e300;
  for (int r = 0; r < 3; ++r) best = std::min(best, seconds_of(w, steps));
  return best / static_cast<double>(steps) * 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, scene_only = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[a], "--scene") == 0) {
      scene_only = true;
    } else {
      std::fprintf(stderr, "usage: bench_perception [--quick] [--scene]\n");
      return 2;
    }
  }
  const std::int64_t steps = quick ? 500 : 3000;
  std::printf("millipede %s perception benchmark (one thread)\n\n", version);
  std::printf("%10s %22s %22s %22s\n", "obstacles", "step, no brain [us]", "step, brain [us]", "control tick [us]");
  for (int count : {0, 10, 100, 1000, 10000}) {
    if (scene_only) break;
    const double without = us_per_step(count, false, steps);
    const double with = us_per_step(count, true, steps);
    std::printf("%10d %22.2f %22.2f %22.2f\n", count, without, with, with - without);
    std::fflush(stdout);
  }
  const int fields = quick ? 2 : 8;
  const double seconds = quick ? 5.0 : 30.0;
  const Scene scene = default_scene(fields, seconds, false);
  std::printf(
      "\ndefault scene (50 obstacles, 10 food, control period %g s), %d fields x %g s: %.0fx real time "
      "(fields %.0fx-%.0fx), %zu food eaten\n",
      WorldParams{}.control_period, fields, seconds, scene.real_time, scene.slowest, scene.fastest, scene.eaten);
  // the accuracy lever (implicit_bending, foot_slip coulomb; docs/gait.md)
  const struct {
    double dt;
    bool midstep;
  } levers[] = {{8e-3, false}, {10e-3, false}, {12e-3, false}, {12e-3, true}};
  for (const auto& l : levers) {
    const Scene lever = default_scene(fields, seconds, false, l.dt, l.midstep);
    std::printf(
        "the same scene with the accuracy lever (implicit_bending, foot_slip coulomb%s) at dt %g ms: %.0fx "
        "real time (fields %.0fx-%.0fx), %zu food eaten; %.2fx the default, this run\n",
        l.midstep ? ", rule_timing midstep" : "", 1e3 * l.dt, lever.real_time, lever.slowest, lever.fastest,
        lever.eaten, lever.real_time / scene.real_time);
    std::fflush(stdout);
  }
  // the same millipedes walking in the open, no brain: what the scene costs beyond the walk
  double open_wall = 0.0;
  for (int f = 0; f < fields; ++f) {
    WorldParams wp;
    wp.seed = static_cast<std::uint64_t>(3 + f);
    World w(wp);
    Placement pl;
    pl.random_legs = true;
    pl.brain = false;
    w.add_millipede(MillipedeParams{}, pl);
    open_wall += seconds_of(w, static_cast<std::int64_t>(seconds / wp.dt));
  }
  std::printf(
      "the same starts walking in the open (no obstacles, no brain): %.0fx real time; the scene costs "
      "%.2fx the walk\n",
      fields * seconds / open_wall, fields * seconds / scene.real_time / open_wall);
  if (scene_only) return 0;
  // the same fields with every obstacle a triangle mesh of it: the pieces' broadphase
  const Scene meshes = default_scene(fields, seconds, true);
  std::printf(
      "the same scene, its obstacles as triangle meshes (%d triangles a field): %.0fx real time (fields "
      "%.0fx-%.0fx), %zu food eaten; %.2fx the cost of the shapes\n",
      meshes.triangles, meshes.real_time, meshes.slowest, meshes.fastest, meshes.eaten,
      scene.real_time / meshes.real_time);
  return 0;
}
