"""Cost and memory per segment of one long walking millipede, from 10^3 to 10^5 segments.

    .venv/bin/python benchmarks/scaling.py [--segments 1000 10000 100000] [--warm 100] [--steps 50]

Each size runs in a fresh process: the default creature's parameters with `segments`
sections (legs, random start, no brain), warmed up (the same steps for every size), then stepped; it prints the cost per
segment-step by the stepping thread's CPU time, the World.profile per segment-step of the
stages, and the resident memory the world added (RSS after warm-up minus RSS before the
world was made) per segment, beside World.memory's parts per segment (what the library's
arrays reserve: the scratch's records of contacts, reserved for the worst case, are not
resident until a step needs them). Ratios are to the first size, measured in this run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

STAGES = ["near", "legs", "loads", "solve", "update", "headings", "check"]
PARTS = ["state", "backups", "models", "lists", "scratch", "world", "total"]


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def one(n: int, warm: int, steps: int, legs: bool) -> dict:
    import millipede as mp

    before = rss_bytes()
    w = mp.World(mp.WorldParams(seed=1))
    w.add_millipede(mp.MillipedeParams(segments=n, legs=legs), random_legs=legs, brain=False)
    w.step(warm)  # warm: every buffer touched, the random start's first transient past
    memory = rss_bytes() - before
    w.profiling = True
    w.profiling = False
    cpu = float("inf")
    for _ in range(3):  # the best of three batches (the machine is shared)
        t = time.thread_time()
        w.step(steps)
        cpu = min(cpu, time.thread_time() - t)
    w.profiling = True
    w.step(steps)
    p = w.profile.as_dict()
    per = 1e9 / (steps * n)
    parts = w.memory.as_dict()
    return {
        "n": n,
        "ns": 1e9 * cpu / (steps * n),
        "bytes": memory / n,
        "stages": {k: p[k] * per for k in STAGES},
        "parts": {k: parts[k] / n for k in PARTS},
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--segments", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--warm", type=int, default=100, help="steps before the timing")
    ap.add_argument("--steps", type=int, default=50, help="steps timed, for every size (twice: timers off, on)")
    ap.add_argument("--no-legs", action="store_true")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(one(a.one, a.warm, a.steps, not a.no_legs)))
        return
    rows = []
    for n in a.segments:
        cmd = [sys.executable, __file__, "--one", str(n), "--warm", str(a.warm), "--steps", str(a.steps)] + (
            ["--no-legs"] if a.no_legs else []
        )
        rows.append(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout))
    print(f"one millipede, {'no legs' if a.no_legs else 'legs'}; thread CPU time; profile in ns per segment-step")
    print(
        f"{'segments':>9} {'ns/seg-step':>12} {'vs first':>9} {'bytes/seg':>10}  " + " ".join(f"{s:>8}" for s in STAGES)
    )
    for r in rows:
        print(
            f"{r['n']:9d} {r['ns']:12.1f} {r['ns'] / rows[0]['ns']:9.2f} {r['bytes']:10.0f}  "
            + " ".join(f"{r['stages'][s]:8.1f}" for s in STAGES)
        )
    print("World.memory per segment [bytes] (reserved), beside the resident bytes per segment (RSS)")
    print(f"{'segments':>9} {'RSS':>8}  " + " ".join(f"{s:>8}" for s in PARTS))
    for r in rows:
        print(f"{r['n']:9d} {r['bytes']:8.0f}  " + " ".join(f"{r['parts'][s]:8.0f}" for s in PARTS))


if __name__ == "__main__":
    main()
