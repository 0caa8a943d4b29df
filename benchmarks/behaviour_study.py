"""The paper's behaviours of the brain, measured on random placements (issue 28).

    .venv/bin/python benchmarks/behaviour_study.py [--only priority,open,behind,touch]
                                                   [--trials N] [--seed0 S] [--jobs 2]
                                                   [--params JSON]

Every trial is the default creature (``MillipedeParams()`` updated by ``--params``) from a
random leg start at the origin heading +x, with a brain, at the default dt; the layouts are
drawn from the trial's seed (``--seed0`` + trial), so other seeds give other layouts.

1. ``priority`` (12 trials): a cylinder (radius 2-4 cm) 8-14 cm ahead, off the path by up
   to 1.5 cm, the food 10-16 cm behind it, off the line by up to 6 cm either side. At every
   control tick (20 ms) while an antenna touches, which mode is in control; the paper:
   "the obstacle avoiding mode has the highest priority and can always interrupt other
   modes". Goal: ``avoid_obstacle`` at >= 99% of the touching ticks.
2. ``open`` (16 trials): food in the open 15-30 cm away at 45-90 degrees off the heading
   (either side); reached (an "ate" event) within 90 s. Goal: >= 90%.
3. ``behind``: the priority layout run to the end: the food behind the obstacle reached
   within 180 s; obstacle hits (onsets of contact of a node or a leg, Millipede.obstacle_hits)
   and body knocks (onsets of a node's sphere touching the obstacle, every tick) counted.
   Goal: >= 90%, no knock.
4. ``touch`` (24 trials): a cylinder (radius 2-5 cm) its front 5-9 cm ahead, its edge 0.5-2.5 cm
   inside the head's path on one side, no food: at the first tick at which exactly one
   antenna touches (after none), whether the objective turns away from it (the paper:
   "then let the motion controller turn to the other side"). Goal: >= 95%.

5. ``circle`` (6 starts, brain off, with ``--only circle``): the tightest circle the body
   walks, a 90 degree objective renewed every control tick; the radius fitted to the head's
   path from 12 s to 40 s (what ``turn_radius`` stands for).

Prints markdown tables; nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import millipede as mp


def _creature(seed: int, params: dict):
    w = mp.World(mp.WorldParams(seed=seed))
    return w


def _add(w, params):
    return w.add_millipede(mp.MillipedeParams(**params), random_legs=True)


def _ticks(w):
    return max(1, int(round(w.params.control_period / w.params.dt)))


def _ate(w) -> float | None:
    for e in w.events:
        if e.kind == "ate":
            return e.time
    return None


def _obstacle_layout(rng):
    r = rng.uniform(0.02, 0.04)
    cx, cy = rng.uniform(0.08, 0.14), rng.uniform(-0.015, 0.015)
    fx, fy = cx + r + rng.uniform(0.10, 0.16), rng.uniform(-0.06, 0.06)
    return r, (cx, cy), (fx, fy)


def priority_trial(seed: int, params: dict, seconds: float = 180.0) -> dict:
    """The obstacle between head and food: per-tick modes while touching, and the outcome."""
    rng = np.random.default_rng(seed)
    r, (cx, cy), food = _obstacle_layout(rng)
    w = _creature(seed, params)
    w.add_obstacle(mp.Cylinder(center=(cx, cy, 0.02), radius=r, height=0.04))
    w.add_food(food)
    m = _add(w, params)
    tick = _ticks(w)
    touching = in_control = bumps = 0
    bumping = False
    shape = w.obstacles[0]
    other: dict[str, int] = {}
    ate = None
    while w.time < seconds - 1e-9:
        w.step(tick)
        now = bool(np.any(mp.signed_distances(shape, m.positions)[0] < m.params.body_width / 2))
        bumps += now and not bumping  # onsets of a node's sphere touching the obstacle
        bumping = now
        p = m.perception
        if p.touch[0] or p.touch[1]:
            touching += 1
            if m.brain_mode == "avoid_obstacle":
                in_control += 1
            else:
                other[m.brain_mode] = other.get(m.brain_mode, 0) + 1
        ate = _ate(w)
        if ate is not None:
            break
    return {
        "seed": seed,
        "touching": touching,
        "avoid": in_control,
        "other": other,
        "ate": ate,
        "hits": m.obstacle_hits,
        "bumps": bumps,
    }


def open_trial(seed: int, params: dict, seconds: float = 90.0) -> dict:
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.15, 0.30)
    bearing = rng.choice([-1.0, 1.0]) * math.radians(rng.uniform(45.0, 90.0))
    w = _creature(seed, params)
    w.add_food((d * math.cos(bearing), d * math.sin(bearing)))
    _add(w, params)
    path = 0.0
    last = None
    m = w.millipedes[0]
    while w.time < seconds - 1e-9:
        w.step(_ticks(w) * 5)
        head = m.positions[0, :2].copy()
        if last is not None:
            path += float(np.linalg.norm(head - last))
        last = head
        if _ate(w) is not None:
            break
    return {"seed": seed, "distance": d, "bearing": math.degrees(bearing), "ate": _ate(w), "path": path}


def touch_trial(seed: int, params: dict, seconds: float = 20.0) -> dict:
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.02, 0.05)
    side = rng.choice([-1.0, 1.0])
    inside = rng.uniform(0.005, 0.025)  # the cylinder's edge this far inside the head's path
    cx, cy = r + rng.uniform(0.05, 0.09), side * (r - inside)
    w = _creature(seed, params)
    w.add_obstacle(mp.Cylinder(center=(cx, cy, 0.02), radius=r, height=0.04))
    m = _add(w, params)
    tick = _ticks(w)
    before = (False, False)
    while w.time < seconds - 1e-9:
        w.step(tick)
        p = m.perception
        now = (bool(p.touch[0]), bool(p.touch[1]))
        if not any(before) and sum(now) == 1:
            touched = 0 if now[0] else 1  # 0 left, 1 right
            turn = m.objective_turn
            away = turn < 0 if touched == 0 else turn > 0
            return {"seed": seed, "side": "left" if touched == 0 else "right", "turn": turn, "away": away}
        if any(now):
            return {"seed": seed, "side": "both", "turn": m.objective_turn, "away": None}
        before = now
    return {"seed": seed, "side": "none", "turn": 0.0, "away": None}


def circle_trial(seed: int, params: dict, seconds: float = 40.0) -> dict:
    """The tightest circle the body walks: a 90 degree objective renewed every control tick
    (left on odd seeds), brain off; the radius of the circle fitted (least squares) to the
    head's path after 12 s."""
    w = mp.World(mp.WorldParams(seed=seed))
    m = w.add_millipede(mp.MillipedeParams(**params), random_legs=True, brain=False)
    side = 1.0 if seed % 2 else -1.0
    pts = []
    while w.time < seconds - 1e-9:
        m.set_objective_turn(side * math.pi / 2)
        w.step(_ticks(w))
        if w.time > 12.0:
            pts.append(m.positions[0, :2].copy())
    xy = np.array(pts)
    A = np.c_[2 * xy, np.ones(len(xy))]
    c = np.linalg.lstsq(A, (xy**2).sum(axis=1), rcond=None)[0]
    return {"seed": seed, "radius": math.sqrt(c[2] + c[0] ** 2 + c[1] ** 2)}


def _run(kind, seed, params):
    trials = {"priority": priority_trial, "open": open_trial, "touch": touch_trial, "circle": circle_trial}
    return trials[kind](seed, params)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", default="priority,open,touch")
    ap.add_argument("--trials", type=int, default=None, help="trials per part (default 12, 16, 24)")
    ap.add_argument("--seed0", type=int, default=28000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--params", default="{}", help="MillipedeParams fields (a JSON object)")
    a = ap.parse_args(argv)
    params = json.loads(a.params)
    parts = a.only.split(",")
    counts = {"priority": 12, "open": 16, "touch": 24, "circle": 6}
    with ProcessPoolExecutor(a.jobs) as pool:
        for kind in parts:
            if kind == "behind":
                continue
            n = a.trials or counts[kind]
            seeds = [a.seed0 + 100 * list(counts).index(kind) + i for i in range(n)]
            rows = list(pool.map(_run, [kind] * n, seeds, [params] * n))
            report(kind, rows)
    sys.stdout.flush()


def report(kind, rows):
    if kind == "priority":
        touching = sum(r["touching"] for r in rows)
        avoid = sum(r["avoid"] for r in rows)
        other: dict[str, int] = {}
        for r in rows:
            for k, v in r["other"].items():
                other[k] = other.get(k, 0) + v
        ate = [r["ate"] for r in rows if r["ate"] is not None]
        print(f"\n### priority and food behind an obstacle, {len(rows)} trials\n")
        print(
            "| touching ticks | avoid_obstacle in control | other modes | food reached in 180 s "
            "| time median / max [s] | obstacle hits, node or leg (trials with any) "
            "| body knocks, a node's sphere (trials with any) |"
        )
        print("|---|---|---|---|---|---|---|")
        med = f"{np.median(ate):.1f} / {max(ate):.1f}" if ate else "-"
        hit = sum(1 for r in rows if r["hits"])
        print(
            f"| {touching} | {avoid} ({100 * avoid / max(touching, 1):.2f}%) | {other or '-'} | {len(ate)}/{len(rows)} "
            f"| {med} | {sum(r['hits'] for r in rows)} ({hit}) | {sum(r['bumps'] for r in rows)} "
            f"({sum(1 for r in rows if r['bumps'])}) |"
        )
        missed = [r["seed"] for r in rows if r["ate"] is None]
        if missed:
            print(f"\nnot reached: seeds {missed}")
    elif kind == "open":
        ate = [r for r in rows if r["ate"] is not None]
        print(f"\n### food in the open, 15-30 cm at 45-90 degrees off the heading, {len(rows)} trials, 90 s\n")
        print("| reached | time median / max [s] | head's path / distance median |")
        print("|---|---|---|")
        t = [r["ate"] for r in ate]
        ratio = [r["path"] / r["distance"] for r in ate]
        print(
            f"| {len(ate)}/{len(rows)} | {np.median(t):.1f} / {max(t):.1f} | {np.median(ratio):.2f} |"
            if ate
            else f"| 0/{len(rows)} | - | - |"
        )
        for r in rows:
            if r["ate"] is None:
                print(f"\nnot reached: seed {r['seed']}, {100 * r['distance']:.1f} cm at {r['bearing']:+.0f} degrees")
    elif kind == "circle":
        radii = ", ".join(f"{100 * r['radius']:.1f}" for r in rows)
        print(f"\n### the tightest circle (90 degree objective every tick), {len(rows)} starts\n")
        print(f"radius of the head's circle [cm]: {radii}")
    elif kind == "touch":
        single = [r for r in rows if r["away"] is not None]
        away = sum(1 for r in single if r["away"])
        print(f"\n### the first single-antenna touch, {len(rows)} approaches\n")
        print("| single-antenna first touches | objective turned away | both at once | no touch |")
        print("|---|---|---|---|")
        both = sum(1 for r in rows if r["side"] == "both")
        none = sum(1 for r in rows if r["side"] == "none")
        print(f"| {len(single)} | {away} ({100 * away / max(len(single), 1):.0f}%) | {both} | {none} |")
        for r in single:
            if not r["away"]:
                print(
                    f"\ntoward: seed {r['seed']}, {r['side']} antenna, objective {math.degrees(r['turn']):+.1f} degrees"
                )


if __name__ == "__main__":
    main()
