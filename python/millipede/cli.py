"""The ``millipede`` command line.

    millipede run [--scene walk|drop|forage|rocks] [--out DIR] [--integrator NAME] [--seconds T] [--dt DT] [--seed S]
        runs a scene (default: walk, a millipede from a random leg start) and writes
        DIR/summary.json, DIR/summary.txt and DIR/scene.png
    millipede version
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

import millipede as mp
from millipede import plots, scenes


def _write(out: str, summary: dict) -> list[str]:
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    lines = [f"{k:34s} {v}" for k, v in summary.items()]
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return lines


def _run_walk(args: argparse.Namespace) -> int:
    """The default scene: a millipede from a random leg start walks straight on; its legs
    find the metachronal wave on their own."""
    from millipede import gait, gait_plots

    params = mp.MillipedeParams()
    start = time.perf_counter()
    run = gait.run_gait(params, seed=args.seed, seconds=args.seconds,
                        world=mp.WorldParams(dt=args.dt, integrator=args.integrator))
    wall = time.perf_counter() - start
    summary = {
        "scene": "walk (random leg start, brain off)",
        "version": mp.__version__,
        "integrator": args.integrator,
        "dt_s": args.dt,
        "seed": args.seed,
        "simulated_s": args.seconds,
        "wall_s_with_recording": wall,
        **run.summary,
    }
    lines = _write(args.out, summary)
    png = gait_plots.gait_figure(
        run.history,
        os.path.join(args.out, "scene.png"),
        title=(f"millipede {mp.__version__}: {params.segments} sections from a random leg start (seed {args.seed}); "
               f"R = {run.summary['R_left']:.2f} / {run.summary['R_right']:.2f}, "
               f"{run.summary['direction_left']} wave, converged in {run.summary['convergence_cycles']} cycles"),
    )
    print("\n".join(lines))
    print(f"wrote {os.path.join(args.out, 'summary.json')}, {os.path.join(args.out, 'summary.txt')}, {png}")
    return 0


def _run_drop(args: argparse.Namespace) -> int:
    """The body alone (no legs), dropped tail first onto the ground."""
    params = mp.MillipedeParams(legs=False)
    world = scenes.drop_on_ground(integrator=args.integrator, dt=args.dt, params=params)
    start = time.perf_counter()
    rec = scenes.record(world, args.seconds, every=max(1, int(round(0.005 / args.dt))))
    wall = time.perf_counter() - start
    m = world.millipedes[0]
    radius = params.body_width / 2
    depth = radius - rec.positions[..., 2]
    summary = {
        "scene": "drop (the body alone, dropped from 5 cm tail first)",
        "version": mp.__version__,
        "integrator": args.integrator,
        "dt_s": args.dt,
        "simulated_s": world.time,
        "wall_s_with_recording": wall,
        "segments": m.segments,
        "final_head_height_m": float(m.positions[0, 2]),
        "resting_height_m": radius - params.segment_mass * world.params.gravity / world.params.ground_stiffness,
        "max_penetration_m": float(depth.max()),
        "final_max_speed_m_s": float(np.abs(m.velocities).max()),
        "energy_start_J": float(rec.energies[0].sum()),
        "energy_end_J": float(rec.energies[-1].sum()),
    }
    lines = _write(args.out, summary)
    png = plots.drop_figure(
        rec,
        os.path.join(args.out, "scene.png"),
        title=f"millipede {mp.__version__}: a {m.segments}-node body dropped from 5 cm, tail first ({args.integrator}, dt = {args.dt:g} s)",
        body_width=params.body_width,
    )
    print("\n".join(lines))
    print(f"wrote {os.path.join(args.out, 'summary.json')}, {os.path.join(args.out, 'summary.txt')}, {png}")
    return 0


def _run_forage(args: argparse.Namespace) -> int:
    """A millipede with a brain in a field of obstacles and food (issue 4)."""
    from millipede import world_plots

    rocks = args.scene == "rocks"
    world = scenes.forage(seed=args.seed, dt=args.dt, integrator=args.integrator, rocks=rocks)
    where = {f.id: f.position for f in world.food}
    start = time.perf_counter()
    tr = world_plots.trace(world, args.seconds)
    wall = time.perf_counter() - start
    modes = {mode: tr.modes.count(mode) / len(tr.modes) for mode in sorted(set(tr.modes))}
    summary = {
        "scene": "forage among 30 rock meshes (80 triangles each), 8 food, brain on" if rocks
                 else "forage (30 obstacles, 8 food, brain on)",
        "integrator": args.integrator,
        "dt_s": args.dt,
        "version": mp.__version__,
        "seed": args.seed,
        "simulated_s": world.time,
        "wall_s_with_tracing": wall,
        "food_eaten": len(world.events),
        "eaten_at_s": [round(e.time, 3) for e in world.events],
        "time_fraction_per_mode": modes,
        "antenna_touch_fraction": float(np.mean([t.any() for t in tr.touch])),
    }
    lines = _write(args.out, summary)
    png = world_plots.top_view(world, tr, os.path.join(args.out, "scene.png"), [where[e.food] for e in world.events],
                               title=f"millipede {mp.__version__}: foraging{' among rocks' if rocks else ''}, seed {args.seed}, "
                                     f"{len(world.events)} food eaten")
    print("\n".join(lines))
    print(f"wrote {os.path.join(args.out, 'summary.json')}, {os.path.join(args.out, 'summary.txt')}, {png}")
    return 0


def _run(args: argparse.Namespace) -> int:
    os.makedirs(args.out, exist_ok=True)
    if args.seconds is None:
        args.seconds = {"walk": 20.0, "drop": 1.5, "forage": 300.0, "rocks": 300.0}[args.scene]
    if args.dt is None:
        args.dt = mp.WorldParams().dt
    return {"walk": _run_walk, "drop": _run_drop, "forage": _run_forage, "rocks": _run_forage}[args.scene](args)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="millipede", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the default scene, write a summary and a picture")
    run.add_argument("--out", default="results", help="output folder (default: results)")
    run.add_argument("--integrator", default="implicit", choices=["implicit", "implicit_scalar", "explicit"])
    run.add_argument("--scene", default="walk", choices=["walk", "drop", "forage", "rocks"],
                     help="walk: a millipede from a random leg start (default); drop: the body alone "
                          "dropped; forage: with a brain among obstacles and food; rocks: the same among "
                          "random rock meshes")
    run.add_argument("--seconds", type=float, default=None,
                     help="simulated seconds (default 20 walk, 1.5 drop, 300 forage and rocks: in the foraging study half the fields need more than 160 s to reach their one food)")
    run.add_argument("--seed", type=int, default=0, help="seed of the world's random stream (default 0)")
    run.add_argument("--dt", type=float, default=None,
                     help="time step [s] (default: WorldParams' default, 2e-3)")
    run.set_defaults(func=_run)
    ver = sub.add_parser("version", help="print the version")
    ver.set_defaults(func=lambda a: print(mp.__version__) or 0)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, mp.SimulationError) as e:
        print(f"millipede: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
