"""Throughput of mp.rollout and ForageVector on 2 threads against 1, measured in one run.

    .venv/bin/python benchmarks/rollout_throughput.py [--worlds 64] [--seconds 2] [--repeats 7]
                                                      [--envs 8] [--env-steps 40] [--quick]

1. ``mp.rollout`` of ``--worlds`` forage worlds (scenes.forage) for ``--seconds`` with a
   batched policy (one Python call per 20 ms control tick for all worlds: turn toward the
   food smelled, a gear by distance), on 1 thread and on 2; throughput = worlds x simulated
   seconds per wall second. Goal: 2 threads >= 1.8x 1 thread.
2. ``ForageVector(--envs)`` (its worlds stepped together, 2 threads) against ``--envs``
   single ``Forage`` envs stepped in turn, ``--env-steps`` env steps of 0.25 s each with the
   same actions. Goal: >= 1.6x.
3. The machine's own 2-thread speed-up, measured beside each rollout pair: the same worlds
   stepped by one ``step_all`` call without policy or sampling. A virtual machine whose two
   cores share one physical core (or a host busy elsewhere) gives less than 2x to any
   code; the rollout's share of it is printed.

Each repeat runs both configurations back to back, their order alternating, and a ratio
is the median over the repeats of the pair's ratio (the machine's speed drifts by tens of
per cent within minutes; a pair shares it); the throughputs shown are each configuration's
best. The trajectories are checked bitwise equal across thread counts. The load average is printed before and after: other processes share the cores.
Beside each ratio: the cores the run got (its process CPU time / wall time, best repeat).
With other busy sessions on the machine the kernel's autogroup scheduling gives this
process a share of the cores whatever its thread count, so a ratio near the cores' ratio
says the code parallelises and the machine did not give it the second core.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import millipede as mp
from millipede import envs, scenes


def policy(obs):
    turn = np.where(obs.smells_food, obs.food_bearing, 0.0)
    gear = np.where(obs.smells_food & (obs.food_distance < 0.1), 0.7, 0.5)
    return {"turn": turn, "gear": gear}


def rollout_once(n, seconds, threads):
    worlds = [scenes.forage(seed=s) for s in range(n)]
    t0, c0 = time.perf_counter(), time.process_time()
    r = mp.rollout(worlds, policy=policy, seconds=seconds, threads=threads, every=50)
    wall = time.perf_counter() - t0
    return wall, r, (time.process_time() - c0) / wall


def step_all_once(n, seconds, threads):
    """The machine's own 2-thread speed-up: the same worlds stepped by step_all alone (no
    policy, no sampling, one call)."""
    worlds = [scenes.forage(seed=s) for s in range(n)]
    t0 = time.perf_counter()
    mp.step_all(worlds, seconds, threads=threads)
    return time.perf_counter() - t0


def envs_once(n, steps, vector):
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, n, 3)).astype(np.float32)
    actions[..., 2] = 0.0
    if vector:
        vec = envs.ForageVector(n, threads=2)
        vec.reset(seed=0)
        t0, c0 = time.perf_counter(), time.process_time()
        for a in actions:
            vec.step(a)
        wall = time.perf_counter() - t0
        cores = (time.process_time() - c0) / wall
        states = [e.world.get_state() for e in vec.envs]
    else:
        singles = [envs.Forage() for _ in range(n)]
        for i, e in enumerate(singles):
            e.reset(seed=i)
        t0, c0 = time.perf_counter(), time.process_time()
        for a in actions:
            for i, e in enumerate(singles):
                e.step(a[i])
        wall = time.perf_counter() - t0
        cores = (time.process_time() - c0) / wall
        states = [e.world.get_state() for e in singles]
    return wall, states, cores


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", type=int, default=64)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--env-steps", type=int, default=40)
    ap.add_argument("--quick", action="store_true", help="4 worlds, 0.2 s, 1 repeat, 2 envs x 2 steps")
    a = ap.parse_args(argv)
    if a.quick:
        a.worlds, a.seconds, a.repeats, a.envs, a.env_steps = 4, 0.2, 1, 2, 2
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    # each repeat runs both configurations back to back (their order alternating), and the
    # ratio is the median over repeats of the two runs' ratio: the machine's speed drifts
    # (the same run was seen at 110 and 187 world-s/s minutes apart), a pair shares it
    best = {1: np.inf, 2: np.inf}
    cores = {1: 0.0, 2: 0.0}
    pairs, machine = [], []
    ref = None
    for rep in range(a.repeats):
        walls = {}
        for threads in (1, 2) if rep % 2 == 0 else (2, 1):
            wall, r, got = rollout_once(a.worlds, a.seconds, threads)
            walls[threads] = wall
            if wall < best[threads]:
                best[threads], cores[threads] = wall, got
            if ref is None:
                ref = r
            elif not (np.array_equal(ref.positions, r.positions) and ref.states == r.states):
                sys.exit("rollout: the trajectories differ between thread counts")
        pairs.append(walls[1] / walls[2])
        plain = {th: step_all_once(a.worlds, a.seconds, th) for th in ((1, 2) if rep % 2 else (2, 1))}
        machine.append(plain[1] / plain[2])
    tp = {k: a.worlds * a.seconds / v for k, v in best.items()}
    print(
        f"| rollout, {a.worlds} forage worlds, batched policy | 1 thread {tp[1]:.1f} | 2 threads {tp[2]:.1f} "
        f"world-s/s (best) | ratio {np.median(pairs):.2f}x (median of {len(pairs)} pairs, range "
        f"{min(pairs):.2f}-{max(pairs):.2f}; goal >= 1.8x) | cores got {cores[1]:.2f} / {cores[2]:.2f} |"
    )
    kept = np.median(np.array(pairs) / np.array(machine))
    print(
        f"| step_all alone, the same worlds, one call (the machine's 2-thread speed-up) | ratio "
        f"{np.median(machine):.2f}x (median, range {min(machine):.2f}-{max(machine):.2f}) | the rollout "
        f"keeps {100 * kept:.0f}% of it (median over the pairs) |"
    )
    bestv = {False: np.inf, True: np.inf}
    coresv = {False: 0.0, True: 0.0}
    states = {}
    pairs = []
    for rep in range(a.repeats):
        walls = {}
        for vector in (False, True) if rep % 2 == 0 else (True, False):
            wall, states[vector], got = envs_once(a.envs, a.env_steps, vector)
            walls[vector] = wall
            if wall < bestv[vector]:
                bestv[vector], coresv[vector] = wall, got
        pairs.append(walls[False] / walls[True])
        if states[False] != states[True]:
            sys.exit("ForageVector: its worlds differ from the single envs'")
    print(
        f"| ForageVector({a.envs}), {a.env_steps} env steps | {a.envs} single envs in turn {bestv[False]:.3f} s "
        f"| vector {bestv[True]:.3f} s (best) | ratio {np.median(pairs):.2f}x (median of {len(pairs)} pairs, "
        f"range {min(pairs):.2f}-{max(pairs):.2f}; goal >= 1.6x) | cores got {coresv[False]:.2f} / {coresv[True]:.2f} |"
    )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
