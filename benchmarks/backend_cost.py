"""Native against Bullet on the default walking creature (issue 12): cost per simulated
second at the default dt, in one run, and each one's largest stable dt.

    python benchmarks/backend_cost.py [--seconds 10] [--repeats 3] [--quick]

1. Cost: one default millipede (brain off, random leg start, seed 0) walks `--seconds` at
   dt = 2 ms under native implicit, native explicit and Bullet; the best of `--repeats`
   wall times each; prints microseconds per step, simulated seconds per wall second, and
   Bullet's cost over native implicit's (the issue asks >= 10).
2. Stability: the largest dt on a grid (0.25 ms to 1 s) at which the same creature walks 5 s
   without a SimulationError and stays up (its mean node height above half the standing
   height): for native implicit, native explicit and Bullet; and whether native implicit is
   stable at 100 times explicit's limit.
`--quick` (CI: it keeps running): 0.5 s, one repeat, 1 s walks. Prints markdown; nothing
here passes or fails.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import millipede as mp

CONFIGS = [("native implicit", "native", "implicit"), ("native explicit", "native", "explicit")]
if "bullet" in mp.backends():
    CONFIGS.append(("bullet", "bullet", "implicit"))
GRID = [
    2.5e-4,
    5e-4,
    1e-3,
    1.5e-3,
    2e-3,
    3e-3,
    4e-3,
    5e-3,
    6e-3,
    8e-3,
    1e-2,
    1.5e-2,
    2e-2,
    3e-2,
    5e-2,
    0.1,
    0.2,
    0.5,
    1.0,
]


def world(backend, integrator, dt, seed=0):
    w = mp.World(mp.WorldParams(backend=backend, integrator=integrator, dt=dt, seed=seed))
    m = w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
    return w, m


def cost(backend, integrator, seconds, repeats):
    best = np.inf
    for _ in range(repeats):
        w, _m = world(backend, integrator, 2e-3)
        steps = int(round(seconds / 2e-3))
        t = time.perf_counter()
        w.step(steps)
        best = min(best, (time.perf_counter() - t) / steps)
    return best


def stable(backend, integrator, dt, seconds=5.0):
    w, m = world(backend, integrator, dt)
    try:
        w.step(max(1, int(round(seconds / dt))))
    except mp.SimulationError:
        return False
    return bool(np.all(np.isfinite(m.positions))) and m.positions[:, 2].mean() > 0.5 * m.params.standing_height


def largest_stable(backend, integrator, seconds=5.0):
    best = None
    for dt in GRID:
        if backend == "bullet" and dt < 1e-3:
            continue  # Bullet is stable there (2 ms is); skip the long runs
        if stable(backend, integrator, dt, seconds):
            best = dt
        elif best is not None:
            break
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    walk = 5.0
    if a.quick:
        a.seconds, a.repeats, walk = 0.5, 1, 1.0
    print(f"## Cost per simulated second, default walking creature, dt = 2 ms ({a.seconds:g} s, best of {a.repeats})\n")
    print("| mechanics | us per step | simulated s per wall s | cost / native implicit |")
    print("|---|---|---|---|")
    costs = {name: cost(b, i, a.seconds, a.repeats) for name, b, i in CONFIGS}
    base = costs["native implicit"]
    for name, c in costs.items():
        print(f"| {name} | {c * 1e6:.1f} | {2e-3 / c:.1f} | {c / base:.1f} |")
    print(f"\n## Largest stable dt ({walk:g} s walk, no divergence, body up; grid 0.25 ms - 1 s)\n")
    print("| mechanics | largest stable dt [ms] |")
    print("|---|---|")
    limits = {}
    for name, b, i in CONFIGS:
        limits[name] = largest_stable(b, i, walk)
        print(f"| {name} | {limits[name] * 1e3:g} |" if limits[name] else f"| {name} | none on the grid |")
    ex = limits.get("native explicit")
    if ex:
        ok = stable("native", "implicit", 100 * ex, walk)
        print(
            f"\nnative implicit at 100 x explicit's limit (dt = {100 * ex * 1e3:g} ms): "
            f"{'stable' if ok else 'NOT stable'}"
        )


if __name__ == "__main__":
    main()
