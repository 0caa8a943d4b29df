"""The ``millipede`` command line.

    millipede run [--out DIR] [--integrator NAME] [--seconds T] [--dt DT]
        runs the default scene and writes DIR/summary.json, DIR/summary.txt and DIR/scene.png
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


def _run(args: argparse.Namespace) -> int:
    os.makedirs(args.out, exist_ok=True)
    params = mp.MillipedeParams(legs=False)
    world = scenes.drop_on_ground(integrator=args.integrator, dt=args.dt, params=params)
    start = time.perf_counter()
    rec = scenes.record(world, args.seconds, every=max(1, int(round(0.005 / args.dt))))
    wall = time.perf_counter() - start
    m = world.millipedes[0]
    radius = params.body_width / 2
    depth = radius - rec.positions[..., 2]
    summary = {
        "scene": "drop_on_ground",
        "version": mp.__version__,
        "integrator": args.integrator,
        "dt_s": args.dt,
        "simulated_s": world.time,
        "wall_s_with_recording": wall,
        "real_time_factor": world.time / wall if wall > 0 else None,
        "segments": m.segments,
        "drop_height_m": 0.05,
        "final_head_height_m": float(m.positions[0, 2]),
        "resting_height_m": radius - params.segment_mass * world.params.gravity / world.params.ground_stiffness,
        "max_penetration_m": float(depth.max()),
        "final_max_speed_m_s": float(np.abs(m.velocities).max()),
        "energy_start_J": float(rec.energies[0].sum()),
        "energy_end_J": float(rec.energies[-1].sum()),
    }
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    lines = [f"{k:24s} {v}" for k, v in summary.items()]
    with open(os.path.join(args.out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    png = plots.drop_figure(
        rec,
        os.path.join(args.out, "scene.png"),
        title=f"millipede {mp.__version__}: a {m.segments}-node body dropped from 5 cm, tail first ({args.integrator}, dt = {args.dt:g} s)",
        body_width=params.body_width,
    )
    print("\n".join(lines))
    print(f"wrote {os.path.join(args.out, 'summary.json')}, {os.path.join(args.out, 'summary.txt')}, {png}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="millipede", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the default scene, write a summary and a picture")
    run.add_argument("--out", default="results", help="output folder (default: results)")
    run.add_argument("--integrator", default="implicit", choices=["implicit", "implicit_scalar", "explicit"])
    run.add_argument("--seconds", type=float, default=1.5, help="simulated seconds (default 1.5)")
    run.add_argument("--dt", type=float, default=1e-3, help="time step [s] (default 1e-3)")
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
