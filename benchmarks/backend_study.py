"""The gait under each mechanics backend, from the same random starts (issue 12).

    python benchmarks/backend_study.py [--starts 50] [--seconds 28] [--jobs 2]
                                       [--backends native,bullet] [--dt 0.002]
                                       [--json results/backend_study.json] [--quick]

Every run: one millipede (default MillipedeParams), brain off, walking straight on, from a
random leg start drawn from the world's stream (seed = run number), at the default dt (or
`--dt`, s), as in gait_study.py. "Success" = R >= 0.9 on both sides over the last 8 cycles, the wave direct,
and converged within 20 cycles. Prints a markdown table per backend side by side; nothing
here passes or fails. `--quick` (CI: it keeps running): 2 starts of 6 s, one job.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from multiprocessing import Pool

import numpy as np

import millipede as mp
from millipede import gait


def _one(job):
    backend, seed, seconds, dt = job
    t0 = time.perf_counter()
    world = mp.WorldParams(backend=backend)
    if dt is not None:
        world.dt = dt
    r = gait.run_gait(mp.MillipedeParams(), seed=seed, seconds=seconds, world=world)
    s = r.summary
    return {
        "backend": backend,
        "seed": seed,
        "coherent": bool(r.coherent),
        "converged_cycles": float(r.converged_within),
        "R": min(s["R_left"] or 0.0, s["R_right"] or 0.0),
        "direct": s["direction_left"] == "direct" and s["direction_right"] == "direct",
        "lag": float(np.nanmean([s["lag_left"] or np.nan, s["lag_right"] or np.nan])),
        "duty": s["duty_factor"],
        "freq": s["frequency_hz"],
        "speed_bl_s": s["speed_body_lengths_per_s"],
        "coll_all": s["collisions_per_leg_per_cycle"],
        "wall_s": time.perf_counter() - t0,
    }


def _median(rows, key):
    v = [r[key] for r in rows if r[key] is not None and np.isfinite(r[key])]
    return float(np.median(v)) if v else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=28.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--backends", default=",".join(mp.backends()))
    ap.add_argument("--dt", type=float, default=None, help="time step, s (default: WorldParams().dt)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    if a.quick:
        a.starts, a.seconds, a.jobs = 2, 6.0, 1
    backends = a.backends.split(",")
    jobs = [(b, seed, a.seconds, a.dt) for b in backends for seed in range(a.starts)]
    with Pool(a.jobs) as pool:
        rows = pool.map(_one, jobs, chunksize=1)
    dt = a.dt if a.dt is not None else mp.WorldParams().dt
    print(f"{a.starts} random starts, {a.seconds:g} s each, default MillipedeParams, dt = {dt * 1e3:g} ms\n")
    print("| | " + " | ".join(backends) + " |")
    print("|---|" + "---|" * len(backends))
    by = {b: [r for r in rows if r["backend"] == b] for b in backends}

    def line(name, f):
        print(f"| {name} | " + " | ".join(f(by[b]) for b in backends) + " |")

    line(
        "success (R >= 0.9, direct, within 20 cycles)",
        lambda rs: f"{sum(r['coherent'] and r['direct'] and r['converged_cycles'] <= 20 for r in rs)}/{len(rs)}",
    )
    line("median cycles to converge", lambda rs: f"{_median(rs, 'converged_cycles'):.2f}")
    line("median R (worse side, last 8 cycles)", lambda rs: f"{_median(rs, 'R'):.3f}")
    line("median lag (fraction of a cycle)", lambda rs: f"{_median(rs, 'lag'):.3f}")
    line("median duty factor", lambda rs: f"{_median(rs, 'duty'):.3f}")
    line("median stepping frequency [Hz]", lambda rs: f"{_median(rs, 'freq'):.3f}")
    line("median speed [body lengths/s]", lambda rs: f"{_median(rs, 'speed_bl_s'):.4f}")
    line("median leg-leg contacts per leg per cycle", lambda rs: f"{_median(rs, 'coll_all'):.3f}")
    line("median wall time per run [s]", lambda rs: f"{_median(rs, 'wall_s'):.2f}")
    if a.json:
        os.makedirs(os.path.dirname(a.json) or ".", exist_ok=True)
        with open(a.json, "w") as f:
            json.dump({"argv": sys.argv, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
