"""Throughput of the C++ batch: worlds x simulated seconds per wall second, mp.step_all on
1 thread and on 2 (or --threads) threads, the ratio measured in one run.

    .venv/bin/python benchmarks/batch_throughput.py [--worlds 16] [--seconds 10] [--repeats 3]
                                                    [--scene walk|forage] [--threads 1,2] [--quick]

Each repeat makes --worlds fresh worlds (walk: one 20-section millipede from a random leg
start, brain off, in the open; forage: scenes.forage, a forager with a brain among 30
obstacles) and steps them all --seconds with step_all; the configurations alternate within
each repeat (so a load that comes and goes is shared) and the best repeat of each counts.
It also checks that every world ends with the same state blob whatever the thread count.
Prints one markdown line per configuration (with the cores it kept busy: CPU seconds of
this process per wall second), and the machine's load average before and after (other
processes share the cores).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import millipede as mp
from millipede import scenes


def make(scene: str, seed: int) -> mp.World:
    if scene == "walk":
        w = mp.World(mp.WorldParams(seed=seed))
        w.add_millipede(mp.MillipedeParams(), random_legs=True, brain=False)
        return w
    if scene == "forage":
        return scenes.forage(seed=seed)
    raise SystemExit(f"--scene must be walk or forage (got {scene!r})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", type=int, default=16)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scene", default="walk")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--quick", action="store_true", help="4 worlds x 1 s, one repeat (a smoke run)")
    a = ap.parse_args(argv)
    if a.quick:
        a.worlds, a.seconds, a.repeats = 4, 1.0, 1
    counts = [int(t) for t in a.threads.split(",")]
    load0 = os.getloadavg()
    print(
        f"millipede {mp.__version__} batch throughput: {a.worlds} {a.scene} worlds x {a.seconds:g} s, "
        f"{os.cpu_count()} cores ({platform.processor() or platform.machine()}), load average before "
        f"{load0[0]:.2f} / {load0[1]:.2f} / {load0[2]:.2f}"
    )
    best = {t: float("inf") for t in counts}
    cpu = {t: 0.0 for t in counts}
    states = {}
    for r in range(a.repeats):
        for t in counts:
            worlds = [make(a.scene, seed) for seed in range(a.worlds)]
            start, cpu0 = time.perf_counter(), time.process_time()
            mp.step_all(worlds, a.seconds, threads=t)
            wall = time.perf_counter() - start
            if wall < best[t]:
                best[t], cpu[t] = wall, time.process_time() - cpu0
            blobs = [w.get_state() for w in worlds]
            if states.setdefault(t, blobs) != blobs or states[counts[0]] != blobs:
                raise SystemExit(f"threads={t}: the worlds' states differ from the first run's")
            print(f"  repeat {r + 1}, {t} thread(s): {wall:.2f} s", flush=True)
    load1 = os.getloadavg()
    print()
    print(
        "| threads | wall [s] (best of repeats) | worlds x simulated s per wall s | vs 1 thread "
        "| cores busy (CPU s / wall s) |"
    )
    print("|---|---|---|---|---|")
    base = best[counts[0]]
    for t in counts:
        print(
            f"| {t} | {best[t]:.2f} | {a.worlds * a.seconds / best[t]:.1f} | {base / best[t]:.2f}x "
            f"| {cpu[t] / best[t]:.2f} |"
        )
    print(
        f"\nevery world's state bitwise the same on {', '.join(map(str, counts))} thread(s); "
        f"load average after {load1[0]:.2f} / {load1[1]:.2f} / {load1[2]:.2f}"
    )


if __name__ == "__main__":
    main()
