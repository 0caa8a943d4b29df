"""Soak: memory and state over a long run, measured in one process.

    .venv/bin/python scripts/soak.py [--hours 2] [--round-trips 10000]

1. A foraging millipede (brain on, food, obstacles, a recorder kept cleared) walks for
   `--hours` simulated hours; the resident set size (RSS) is printed every simulated 10 min.
   The step allocates nothing, so RSS stays flat after the first minutes.
2. `--round-trips` get_state/set_state round trips, each followed by a step: RSS flat, and
   the trajectory bitwise that of a twin world never restored.
Prints the figures; exits 1 if RSS grew by more than 5 MB after warm-up or a round trip
changed the trajectory.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time

import numpy as np

import millipede as mp


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def world(seed=1):
    w = mp.World(mp.WorldParams(seed=seed))
    w.add_millipede(mp.MillipedeParams(), position=(0.0, 0.0), random_legs=True)
    for i in range(6):
        w.add_food((0.3 * np.cos(i), 0.3 * np.sin(i)), amount=1.0)
    w.add_obstacle(mp.Box(center=(0.15, 0.05, 0.02), half_extents=(0.01, 0.05, 0.02)))
    return w


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=2.0)
    ap.add_argument("--round-trips", type=int, default=10_000)
    args = ap.parse_args(argv)
    ok = True

    w = world()
    rec = w.add_recorder(0, every=50, seconds=600.0)
    steps_per_10min = int(round(600.0 / w.params.dt))
    t0 = time.time()
    samples = []
    diverged = 0
    for _ in range(int(round(args.hours * 6))):
        try:
            w.step(steps_per_10min)
        except mp.SimulationError:
            diverged += 1
        rec.clear()
        samples.append(rss_mb())
        print(f"  t = {w.time / 60:6.0f} min  RSS {samples[-1]:7.1f} MB  food left {len(w.food)}", flush=True)
    growth = samples[-1] - samples[min(1, len(samples) - 1)]
    print(
        f"soak: {args.hours:g} simulated h in {time.time() - t0:.0f} s; RSS {samples[0]:.1f} -> {samples[-1]:.1f} MB "
        f"({growth:+.1f} MB after the first 10 min); SimulationErrors {diverged}"
    )
    ok &= growth <= 5.0

    a, b = world(2), world(2)
    a.step(100), b.step(100)
    before = rss_mb()
    t0 = time.time()
    for _ in range(args.round_trips):
        a.set_state(a.get_state())
        a.step(1)
        b.step(1)
    same = a.get_state() == b.get_state()
    growth = rss_mb() - before
    print(
        f"round trips: {args.round_trips} in {time.time() - t0:.0f} s; RSS {growth:+.1f} MB; "
        f"trajectory bitwise that of the twin never restored: {same}"
    )
    ok &= same and growth <= 5.0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
